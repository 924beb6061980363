#include "openvdb_mesher.h"

#include <openvdb/openvdb.h>
#include <openvdb/tools/Dense.h>
#include <openvdb/tools/VolumeToMesh.h>

namespace bench {

struct VdbMesher::Impl {
  openvdb::FloatGrid::Ptr grid;
};

VdbMesher::VdbMesher(const float* samples, const int64_t dims[3]) : impl_(new Impl) {
  openvdb::initialize();
  const openvdb::CoordBBox box(
      openvdb::Coord(0, 0, 0),
      openvdb::Coord(static_cast<int>(dims[0] - 1), static_cast<int>(dims[1] - 1), static_cast<int>(dims[2] - 1)));
  // LayoutXYZ: x varies fastest, as in ariso's grids.
  openvdb::tools::Dense<const float, openvdb::tools::LayoutXYZ> dense(box, samples);
  impl_->grid = openvdb::FloatGrid::create(0.0f);
  openvdb::tools::copyFromDense(dense, *impl_->grid, 0.0f);
}

VdbMesher::~VdbMesher() = default;

ReferenceMesh VdbMesher::Mesh(double isovalue, double adaptivity) const {
  std::vector<openvdb::Vec3s> points;
  std::vector<openvdb::Vec3I> triangles;
  std::vector<openvdb::Vec4I> quads;
  openvdb::tools::volumeToMesh(*impl_->grid, points, triangles, quads, isovalue, adaptivity);
  ReferenceMesh mesh;
  mesh.points.reserve(3 * points.size());
  for (const auto& p : points) mesh.points.insert(mesh.points.end(), {p.x(), p.y(), p.z()});
  mesh.triangles.reserve(3 * triangles.size() + 6 * quads.size());
  for (const auto& t : triangles) mesh.triangles.insert(mesh.triangles.end(), {t[0], t[1], t[2]});
  for (const auto& q : quads) mesh.triangles.insert(mesh.triangles.end(), {q[0], q[1], q[2], q[0], q[2], q[3]});
  return mesh;
}

}  // namespace bench
