// The pipeline entry point: an isosurface of a grid, with per-stage timings
// and counts. It reads like the paper's six steps (its §6):
//
//   adaptive (the default)
//     1. topological cleanup        RemoveSmallComponents  (cleanup.h)
//        + band labels              ComputeBandFlags       (band_flags.h)
//     2. partition into MP boxes    ComputePartition       (partition.h)
//     3. balance                    Balance                (balance.h)
//     4. preprocessing split        PreprocessSplit        (preprocess_split.h)
//     5. hanging-vertex contraction ContractHangingVertices (contract.h)
//        (3-5 with the topology fix of docs/design.md §2.3.1: Conform, conform.h)
//     6. extraction                 ExtractElements        (extract_elements.h)
//   full resolution (`full = true`)
//        sign labels + ExtractFull (extract_full.h), one stage "extract".
//
// The flags and the partition are cacheable on their own (adaptive.h): they
// pass through the seams of StageSeams (seam.h), which a cache fills; with
// no seams this function runs every stage, cold.
//
//   IsosurfaceRequest request{.isovalue = 1150, .band = Band{1100, 1200}};
//   ARISO_ASSIGN_OR_RETURN(Isosurface<3> iso, ExtractIsosurface(grid, request, &progress));
//   // iso.mesh; iso.seconds = {{"cleanup", ..}, {"flags", ..}, {"partition", ..}, {"conform", ..}, {"extract", ..}}
#pragma once

#include <memory>
#include <optional>
#include <vector>

#include "absl/status/statusor.h"
#include "ariso/base/band.h"
#include "ariso/base/grid.h"
#include "ariso/base/mesh.h"
#include "ariso/base/monitor.h"
#include "ariso/base/seam.h"
#include "ariso/extract/adaptive.h"

namespace ariso {

struct IsosurfaceRequest {
  double isovalue = 0;
  bool normals = false;  // vertex normals from the field's gradient
  bool full = false;     // full resolution instead of adaptive
  // Adaptive only.
  std::optional<Band> band = std::nullopt;  // none: lo = hi = isovalue (topology is kept)
  int64_t min_component = 0;                // cleanup: components smaller than this change sign
  int max_box = 8;
  int ratio = 4;
  MoveRule move_rule = MoveRule::kChecked;  // kStrict and kPaper are for comparison (move_rule.h)
  double max_error = 0;                     // voxels: the partition's error bound (partition.h); 0: none
  // Region of interest, grid vertex coordinates (D values each), or empty.
  std::vector<int64_t> roi_lo = {}, roi_hi = {};
  // Cubes a side of the bricks the volume is meshed in, one at a time
  // (bricked.h): a multiple of max_box; 0: the whole grid at once.
  int brick = 0;
};

// What the adaptive stages did.
struct AdaptiveCounts {
  Band band;
  int64_t min_component = 0;
  int max_box = 0;
  int ratio = 0;
  int64_t overlay_vertices = 0;  // vertices whose sign the cleanup changed
  int64_t boxes = 0;             // initial partition
  int64_t balanced_boxes = 0;
  int64_t elements = 0;      // kept (not uniform over the band)
  int64_t all_elements = 0;  // after the preprocessing split
  int64_t hanging_moved = 0;
  int64_t refinements = 0;
  std::vector<ConformRound> rounds;  // Conform's, in order (cached partitions keep theirs)
};

// What a bricked extraction did (bricked.h).
struct BrickCounts {
  int brick = 0;              // cubes a side
  int64_t bricks = 0;         // of the volume
  int64_t skipped = 0;        // that no isovalue of the band crosses
  int64_t seam_vertices = 0;  // on faces that bricks share
};

template <int D>
struct Isosurface {
  Mesh<D> mesh;
  StageSeconds seconds;
  std::optional<AdaptiveCounts> adaptive;  // bricked: summed over the bricks, no rounds
  std::optional<BrickCounts> bricks;
};

// The cacheable stages of an adaptive extraction, and where they come from.
template <int D>
struct StageSeams {
  Seam<BandFlags<D>> flags;         // keyed by the band and the cleanup
  Seam<AdaptiveMesh<D>> partition;  // keyed by those and the partition options
};
template <int D>
struct AdaptiveStages {
  std::shared_ptr<const BandFlags<D>> flags;
  std::shared_ptr<const AdaptiveMesh<D>> partition;
};

// The flags and the partition of an adaptive request whose partition
// options ValidateRequest gave; the stages computed add their seconds.
template <int D>
absl::StatusOr<AdaptiveStages<D>> PrepareStages(const Grid<D>& grid, const IsosurfaceRequest& request,
                                                const PartitionOptions<D>& options, const StageSeams<D>& seams,
                                                StageSeconds* seconds, const Monitor* monitor = nullptr);

// With request.brick > 0 the grid is meshed in bricks (bricked.h) and the
// seams are not used (bricks are not cached).
// Errors: InvalidArgument for a non-finite isovalue, an isovalue outside the
// band, bad partition options, ROI or brick; ResourceExhausted for meshes beyond
// 2^32 - 1 vertices; Cancelled when the monitor asks.
template <int D>
absl::StatusOr<Isosurface<D>> ExtractIsosurface(const Grid<D>& grid, const IsosurfaceRequest& request,
                                                const Monitor* monitor = nullptr, const StageSeams<D>& seams = {});
// The same for a request already validated: `options` are ValidateRequest's
// for this grid and request (the product path checks a query once).
template <int D>
absl::StatusOr<Isosurface<D>> ExtractIsosurface(const Grid<D>& grid, const IsosurfaceRequest& request,
                                                const PartitionOptions<D>& options, const Monitor* monitor,
                                                const StageSeams<D>& seams);

// The partition options of a request (validates the ROI's length).
template <int D>
absl::StatusOr<PartitionOptions<D>> PartitionOptionsOf(const IsosurfaceRequest& request);

// Checks a request against a grid before any work, with the errors of
// ExtractIsosurface, and gives its partition options (defaults when full).
// A brick must be a multiple of max_box, adaptive, without cleanup.
template <int D>
absl::StatusOr<PartitionOptions<D>> ValidateRequest(const std::array<int64_t, D>& dims,
                                                    const IsosurfaceRequest& request);
template <int D>
absl::StatusOr<PartitionOptions<D>> ValidateRequest(const Grid<D>& grid, const IsosurfaceRequest& request) {
  return ValidateRequest<D>(grid.dims, request);
}

// The counts of an adaptive extraction from its stages.
template <int D>
AdaptiveCounts CountsOf(const IsosurfaceRequest& request, const BandFlags<D>& flags, const AdaptiveMesh<D>& elements);

}  // namespace ariso
