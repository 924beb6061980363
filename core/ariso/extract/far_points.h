// The exact check of the error bound (`--max-error E`, docs/adaptive.md)
// for one isovalue without cleanup: where an adaptive surface and the
// full-resolution one lie more than E apart, in the measure `--error`
// reports (mesh_distance.h): the vertices of either surface farther than E
// from the other surface. Conform (conform.h) halves the boxes around those
// points until there are none, so that the bound holds in that measure.
//
// With a band or a cleanup the adaptive surface may leave the
// full-resolution one by design (topology simplifies there), so only the
// first-order estimate of box_error.h applies (ChecksErrorExactly). In 4D
// there is no distance between tetrahedral meshes to check.
//
// Cost: the full-resolution surface (12 bytes per vertex and per triangle)
// and its SurfaceDistance cells (4 bytes per triangle and cell it overlaps,
// about two triangles per cell), for as long as the check is kept. Each
// check indexes the adaptive surface the same way for the time of the call.
//
//   ARISO_ASSIGN_OR_RETURN(auto full, FullResolutionSurface::Make(grid, flags.lo, 64.5));
//   std::vector<Point<3>> far = full->FarPoints(adaptive_mesh, 0.5, [](const Point<3>&) { return true; });
#pragma once

#include <memory>
#include <optional>
#include <vector>

#include "absl/functional/function_ref.h"
#include "absl/status/statusor.h"
#include "ariso/analysis/mesh_distance.h"
#include "ariso/base/grid.h"
#include "ariso/base/mesh.h"
#include "ariso/base/monitor.h"
#include "ariso/base/sign_labels.h"

namespace ariso {

class FullResolutionSurface {
 public:
  // `labels` must be ComputeSignLabels(grid, isovalue). Errors: as
  // ExtractFull (extract_full.h).
  static absl::StatusOr<std::unique_ptr<FullResolutionSurface>> Make(const Grid<3>& grid, const SignLabels<3>& labels,
                                                                     double isovalue, const Monitor* monitor = nullptr);

  // The vertices of `mesh` farther than `e` from the full-resolution
  // surface, then those of the full-resolution surface farther than `e`
  // from `mesh`'s (all of them when one surface is empty and the other is
  // not), among the vertices for which `where` holds (called from several
  // threads). Parallel (TBB); the order does not depend on the thread count.
  std::vector<Point<3>> FarPoints(const Mesh<3>& mesh, double e, absl::FunctionRef<bool(const Point<3>&)> where) const;

 private:
  FullResolutionSurface() = default;

  Mesh<3> mesh_;
  std::optional<SurfaceDistance> distance_;  // to mesh_; none when it has no triangles
};

}  // namespace ariso
