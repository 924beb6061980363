// Bricked extraction (docs/bricks.md): the adaptive isosurface of a volume
// meshed brick by brick, each brick read on its own, the seams welded.
//
// The volume's cubes are cut into aligned bricks of `request.brick` cubes a
// side (a multiple of the maximum box, so the partition's blocks stay the
// unbricked ones; the last brick on an axis is shorter). A brick's grid is
// its cubes' vertices: neighbours share the samples of their common face.
// Each brick runs the adaptive stages (isosurface.h) on its own grid with
//   - the faces it shares with a neighbour kept at unit cubes
//     (PartitionOptions::unit_faces), so both sides make the same vertices
//     there, and its adaptive inside keeps its topology against those fixed
//     curves: welded, the mesh is crack-free and without a band has the
//     full-resolution topology, like the unbricked one;
//   - the region of interest clipped to the brick;
// and its mesh is welded into the volume's (weld_bricks.h). A brick that no
// isovalue of the band crosses (its finite samples all at or below the
// band's low end, or all above its high end, and no NaN or infinity) is
// read but not meshed. Cleanup (min_component) is refused: a component may
// cross bricks, and no brick sees it whole.
//
// Bricks are meshed one at a time in volume order (x fastest), each stage
// parallel inside (TBB); the mesh is the same for any thread count. Memory:
// one brick's samples and adaptive stages (a 256^3 uint8 brick: about 17 MB
// of samples and 4-20 bytes per sample of stages), plus the welded mesh and
// its seam table (weld_bricks.h). Stage seconds are summed over the bricks
// ("load" is the reading); progress is reported as stage "bricks".
//
//   BrickSource<3> source = SourceOf(grid);   // or a reader of a file's regions
//   ARISO_ASSIGN_OR_RETURN(Isosurface<3> iso, ExtractBricked(source, {.isovalue = 60.5, .brick = 64}));
#pragma once

#include <array>
#include <cstdint>
#include <functional>

#include "absl/status/statusor.h"
#include "ariso/base/grid.h"
#include "ariso/base/monitor.h"
#include "ariso/extract/isosurface.h"

namespace ariso {

// A volume that gives its samples by region.
template <int D>
struct BrickSource {
  std::array<int64_t, D> dims{};
  std::array<double, D> spacing = UnitSpacing<D>();
  std::array<double, D> origin{};
  // The samples of vertices lo..hi-1 on each axis as a grid of dims hi - lo.
  std::function<absl::StatusOr<Grid<D>>(const std::array<int64_t, D>& lo, const std::array<int64_t, D>& hi)> read;
};

// Regions of a grid in memory, copied out; the grid must outlive the source.
template <int D>
BrickSource<D> SourceOf(const Grid<D>& grid);

// `request.brick` > 0 and the request valid for a grid of `source.dims`
// (ValidateRequest). Errors: ValidateRequest's; `read`'s; a region whose
// grid has other dims; ExtractIsosurface's of a brick; ResourceExhausted for
// a welded mesh beyond 2^32 - 1 vertices; Cancelled.
template <int D>
absl::StatusOr<Isosurface<D>> ExtractBricked(const BrickSource<D>& source, const IsosurfaceRequest& request,
                                             const Monitor* monitor = nullptr);

}  // namespace ariso
