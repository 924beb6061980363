// Geometric error between two triangle meshes (docs/design.md §2.7): for every
// vertex of one mesh, the distance to the nearest point of the other's
// surface; both directions, summarized as mean, 99th percentile and max.
// Distances are in the meshes' position units (grid index units for meshes
// from the pipeline, i.e. voxels).
//
// Method: a uniform grid of cells over both meshes' bounds (about two
// triangles per cell); each query searches rings of cells outwards until no
// unsearched cell can be closer. Parallel over query points (TBB). Memory:
// 4 bytes per (triangle, cell) overlap plus 4 per cell.
//
//   ARISO_ASSIGN_OR_RETURN(MeshDistance d, CompareMeshes(full, adaptive));
//   // d.to_mesh.mean: from full-resolution vertices to the adaptive surface
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "absl/status/statusor.h"
#include "ariso/base/mesh.h"

namespace ariso {

struct DistanceSummary {
  double mean = 0;
  double p99 = 0;
  double max = 0;
  int64_t samples = 0;
};

struct MeshDistance {
  DistanceSummary to_mesh;       // reference vertices -> mesh surface
  DistanceSummary to_reference;  // mesh vertices -> reference surface
};

// The distance from any point to the surface of one mesh, by the method
// above; many queries, from any number of threads. It keeps a reference to
// `mesh`, which must outlive it and have triangles. The cells cover [lo, hi]
// (points outside are answered too).
class SurfaceDistance {
 public:
  using Vec = std::array<double, 3>;

  SurfaceDistance(const Mesh<3>& mesh, const Vec& lo, const Vec& hi);

  // The distance; or, once a triangle within `enough` is found, that
  // triangle's distance (for "is p within e?" asks).
  double operator()(const Vec& p, double enough = 0) const;
  double operator()(const Point<3>& p, double enough = 0) const { return (*this)(Vec{p[0], p[1], p[2]}, enough); }

 private:
  int64_t Cell(double v, int k) const;

  const Mesh<3>& mesh_;
  Vec lo_;
  double cell_ = 1;
  std::array<int64_t, 3> n_{};
  std::vector<uint32_t> start_;
  std::vector<uint32_t> items_;
};

// Errors: InvalidArgument when a mesh has no triangles.
absl::StatusOr<MeshDistance> CompareMeshes(const Mesh<3>& reference, const Mesh<3>& mesh);

// The distance from each point to the surface of `mesh`. Errors:
// InvalidArgument when the mesh has no triangles.
absl::StatusOr<std::vector<double>> DistancesToSurface(const Mesh<3>& mesh, const std::vector<Point<3>>& points);

}  // namespace ariso
