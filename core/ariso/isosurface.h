// The pipeline entry point: an isosurface of a grid, with per-stage timings.
//
// Full resolution (the only mode so far) is one stage, "extract", of two steps:
//   1. sign labels      ComputeSignLabels  (value > isovalue, one bit a vertex)
//   2. extraction       ExtractFull        (table patch per cube, welded by edge)
// The adaptive mode of DESIGN.md §2 (cleanup, band flags, partition,
// conforming mesh, extraction from contracted elements) plugs in here.
//
//   IsosurfaceRequest request{.isovalue = 1150};
//   ARISO_ASSIGN_OR_RETURN(Isosurface<3> iso, ExtractIsosurface(grid, request, &progress));
//   // iso.mesh, iso.seconds = {{"extract", 0.08}}
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "absl/status/statusor.h"
#include "ariso/grid.h"
#include "ariso/mesh.h"
#include "ariso/monitor.h"

namespace ariso {

struct IsosurfaceRequest {
  double isovalue = 0;
  bool normals = false;  // vertex normals from the field's gradient
};

// Wall-clock seconds per stage, in pipeline order.
using StageSeconds = std::vector<std::pair<std::string, double>>;

template <int D>
struct Isosurface {
  Mesh<D> mesh;
  StageSeconds seconds;
};

// Errors: InvalidArgument for a non-finite isovalue; ResourceExhausted for
// meshes beyond 2^32 - 1 vertices; Cancelled when the monitor asks.
template <int D>
absl::StatusOr<Isosurface<D>> ExtractIsosurface(const Grid<D>& grid, const IsosurfaceRequest& request,
                                                const Monitor* monitor = nullptr);

}  // namespace ariso
