#include "ariso/extract/far_points.h"

#include <tbb/parallel_for.h>

#include "ariso/base/status_macros.h"
#include "ariso/extract/extract_full.h"

namespace ariso {
namespace {

SurfaceDistance::Vec GridCorner(const std::array<int64_t, 3>& dims) {
  return {static_cast<double>(dims[0] - 1), static_cast<double>(dims[1] - 1), static_cast<double>(dims[2] - 1)};
}

// The vertices of `from` used by a triangle, where `where` holds, that lie
// farther than `e` from the surface `to` (every one when `to` is null).
void AppendFar(const Mesh<3>& from, const SurfaceDistance* to, double e, absl::FunctionRef<bool(const Point<3>&)> where,
               std::vector<Point<3>>& out) {
  std::vector<uint8_t> far(from.positions.size(), 0);
  for (const Simplex<3>& t : from.simplices) {
    for (uint32_t v : t) far[v] = 1;
  }
  tbb::parallel_for(size_t{0}, far.size(), [&](size_t v) {
    if (far[v] == 0) return;
    const Point<3>& p = from.positions[v];
    far[v] = where(p) && (to == nullptr || (*to)(p, e) > e) ? 1 : 0;
  });
  for (size_t v = 0; v < far.size(); ++v) {
    if (far[v] != 0) out.push_back(from.positions[v]);
  }
}

}  // namespace

absl::StatusOr<std::unique_ptr<FullResolutionSurface>> FullResolutionSurface::Make(const Grid<3>& grid,
                                                                                   const SignLabels<3>& labels,
                                                                                   double isovalue,
                                                                                   const Monitor* monitor) {
  std::unique_ptr<FullResolutionSurface> out(new FullResolutionSurface);
  ARISO_ASSIGN_OR_RETURN(out->mesh_, ExtractFull(grid, labels, isovalue, {}, monitor));
  if (!out->mesh_.simplices.empty()) out->distance_.emplace(out->mesh_, SurfaceDistance::Vec{}, GridCorner(grid.dims));
  return out;
}

std::vector<Point<3>> FullResolutionSurface::FarPoints(const Mesh<3>& mesh, double e,
                                                       absl::FunctionRef<bool(const Point<3>&)> where) const {
  std::vector<Point<3>> out;
  if (mesh.simplices.empty() && !distance_) return out;
  AppendFar(mesh, distance_ ? &*distance_ : nullptr, e, where, out);
  std::optional<SurfaceDistance> to_mesh;
  if (!mesh.simplices.empty()) to_mesh.emplace(mesh, SurfaceDistance::Vec{}, GridCorner(mesh_.grid_dims));
  AppendFar(mesh_, to_mesh ? &*to_mesh : nullptr, e, where, out);
  return out;
}

}  // namespace ariso
