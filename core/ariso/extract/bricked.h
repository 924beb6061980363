// Bricked extraction (docs/bricks.md): the adaptive isosurface of a volume
// meshed brick by brick, each brick read on its own, the seams welded.
//
// The volume's cubes are cut into aligned bricks of `request.brick` cubes a
// side (a multiple of the maximum box, so the partition's blocks stay the
// unbricked ones; the last brick on an axis is shorter). A brick's grid is
// its cubes' vertices: neighbours share the samples of their common face.
// Each brick runs the adaptive stages (isosurface.h) on its own grid with
//   - the faces it shares with a neighbour cut into unit squares
//     (PartitionOptions::unit_faces), so both sides make the same vertices
//     there, and its adaptive inside keeps its topology against those fixed
//     curves: welded, the mesh is crack-free and without a band has the
//     full-resolution topology, like the unbricked one;
//   - the region of interest clipped to the brick;
//   - with normals, its samples read with a halo of one sample on each side
//     (where the volume has one), which the normals' gradients use: every
//     normal, on seams and beside them, is the unbricked one;
// and its mesh is welded into the volume's (weld_bricks.h). A brick that no
// isovalue of the band crosses (its finite samples all at or below the
// band's low end, or all above its high end, and no NaN or infinity) is
// read but not meshed. Cleanup (min_component) is refused: a component may
// cross bricks, and no brick sees it whole.
//
// Bricks are meshed in volume order (x fastest), as many at once as
// BrickedOptions::memory_bytes holds by BrickBytes (at least one, at most
// one per thread), each stage parallel inside (TBB), and welded in that
// order: the mesh is the same for any thread count and budget. Memory: the
// bricks in flight (BrickBytes each), plus the welded mesh (unless handed
// on in parts) and its seam table (weld_bricks.h). Stage seconds are
// summed over the bricks ("load" is the reading); progress is reported as
// stage "bricks".
//
//   BrickSource<3> source = SourceOf(grid);   // or a reader of a file's regions
//   ARISO_ASSIGN_OR_RETURN(Isosurface<3> iso, ExtractBricked(source, {.isovalue = 60.5, .brick = 64}));
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <optional>

#include "absl/status/statusor.h"
#include "ariso/base/grid.h"
#include "ariso/base/monitor.h"
#include "ariso/base/scalar_type.h"
#include "ariso/extract/isosurface.h"
#include "ariso/extract/weld_bricks.h"

namespace ariso {

// A volume that gives its samples by region.
template <int D>
struct BrickSource {
  std::array<int64_t, D> dims{};
  ScalarType type = ScalarType::kFloat32;
  std::array<double, D> spacing = UnitSpacing<D>();
  std::array<double, D> origin{};
  std::optional<std::array<double, 12>> index_to_world;  // as Grid's, for the writers
  // The samples of vertices lo..hi-1 on each axis as a grid of dims hi - lo;
  // called from several threads at once; `monitor` may cancel.
  std::function<absl::StatusOr<Grid<D>>(const std::array<int64_t, D>& lo, const std::array<int64_t, D>& hi,
                                        const Monitor* monitor)>
      read;
};

// Regions of a grid in memory, copied out; the grid must outlive the source.
template <int D>
BrickSource<D> SourceOf(const Grid<D>& grid);

// What one brick in flight holds: its samples, and its adaptive stages at
// kBrickStageBytes a sample. Whole volumes measured 4-21 bytes a voxel
// beyond the samples (docs/adaptive.md), most of it near the surface, which
// few bricks are full of; docs/bricks.md compares this with peak RSS.
inline constexpr int64_t kBrickStageBytes = 16;
template <int D>
int64_t BrickBytes(const BrickSource<D>& source, int brick);
// The vertices of the largest brick of `brick` cubes a side of a grid.
template <int D>
int64_t BrickVertices(const std::array<int64_t, D>& dims, int brick);
// The dims of that brick.
template <int D>
std::array<int64_t, D> BrickDims(const std::array<int64_t, D>& dims, int brick);
// True when one brick holds the whole grid.
template <int D>
bool IsOneBrick(const std::array<int64_t, D>& dims, int brick) {
  return BrickDims<D>(dims, brick) == dims;
}

struct BrickedOptions {
  int64_t memory_bytes = int64_t{1} << 30;  // for the bricks in flight
};
// How many bricks ExtractBricked meshes at once: as many as the budget
// holds by BrickBytes, at least one, at most one per thread (the TBB
// global_control limit, as --threads sets it, or the arena's).
template <int D>
int64_t BricksInFlight(const BrickSource<D>& source, int brick, const BrickedOptions& options);

// `request.brick` > 0 and the request valid for a grid of `source.dims`
// (ValidateRequest). With `parts`, the mesh is handed to it brick by brick
// as each is welded (weld_bricks.h; a mesh_parts.h writer writes them) and
// the result's mesh holds the frame alone. Errors: ValidateRequest's;
// `read`'s; a region whose grid has other dims; ExtractIsosurface's of a
// brick; ResourceExhausted for a welded mesh beyond 2^32 - 1 vertices;
// those of `parts`; Cancelled.
template <int D>
absl::StatusOr<Isosurface<D>> ExtractBricked(const BrickSource<D>& source, const IsosurfaceRequest& request,
                                             const BrickedOptions& options = {}, const Monitor* monitor = nullptr,
                                             const MeshParts<D>& parts = {});

}  // namespace ariso
