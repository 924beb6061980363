#include "ariso/extract/bricked.h"

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "ariso/base/status_macros.h"
#include "ariso/extract/weld_bricks.h"

namespace ariso {
namespace {

// Passes cancellation through and keeps a brick's own stage progress from
// the caller, who sees the bricks.
class CancelOnly : public Monitor {
 public:
  explicit CancelOnly(const Monitor* monitor) : monitor_(monitor) {}
  bool Cancelled() const override { return IsCancelled(monitor_); }

 private:
  const Monitor* monitor_;
};

// True when some isovalue of `band` can cross the brick.
bool Crossed(const ValueRange& range, const Band& band) {
  return range.non_finite > 0 || (range.max > band.lo && range.min <= band.hi);
}

void AddSeconds(const StageSeconds& brick, StageSeconds& total) {
  for (const auto& [stage, s] : brick) {
    auto it = std::find_if(total.begin(), total.end(), [&](const auto& t) { return t.first == stage; });
    if (it == total.end()) {
      total.emplace_back(stage, s);
    } else {
      it->second += s;
    }
  }
}

void AddCounts(const AdaptiveCounts& brick, AdaptiveCounts& total) {
  total.overlay_vertices += brick.overlay_vertices;
  total.boxes += brick.boxes;
  total.balanced_boxes += brick.balanced_boxes;
  total.elements += brick.elements;
  total.all_elements += brick.all_elements;
  total.hanging_moved += brick.hanging_moved;
  total.refinements += brick.refinements;
}

}  // namespace

template <int D>
BrickSource<D> SourceOf(const Grid<D>& grid) {
  return {.dims = grid.dims,
          .type = grid.type(),
          .spacing = grid.spacing,
          .origin = grid.origin,
          .index_to_world = grid.index_to_world,
          .read = [&grid](const std::array<int64_t, D>& lo, const std::array<int64_t, D>& hi, const Monitor*) {
            return CopyRegion<D>(grid, lo, hi);
          }};
}

template <int D>
std::array<int64_t, D> BrickDims(const std::array<int64_t, D>& dims, int brick) {
  std::array<int64_t, D> out{};
  for (int a = 0; a < D; ++a) out[a] = std::min<int64_t>(brick, dims[a] - 1) + 1;
  return out;
}

template <int D>
int64_t BrickVertices(const std::array<int64_t, D>& dims, int brick) {
  int64_t vertices = 1;
  for (const int64_t d : BrickDims<D>(dims, brick)) vertices *= d;
  return vertices;
}

template <int D>
int64_t BrickBytes(const BrickSource<D>& source, int brick) {
  return BrickVertices<D>(source.dims, brick) * (static_cast<int64_t>(ScalarSize(source.type)) + kBrickStageBytes);
}

template <int D>
int64_t BricksInFlight(const BrickSource<D>& source, int brick, const BrickedOptions& options) {
  const int64_t threads =
      std::min<int64_t>(tbb::this_task_arena::max_concurrency(),
                        tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism));
  return std::clamp<int64_t>(options.memory_bytes / std::max<int64_t>(1, BrickBytes(source, brick)), 1,
                             std::max<int64_t>(1, threads));
}

namespace {

// One brick of the volume: where it lies and which faces it shares.
template <int D>
struct BrickPlace {
  std::array<int64_t, D> lo{}, hi{};  // vertices lo..hi-1
  std::array<std::array<bool, 2>, D> seams{};
};

// What meshing one brick gave, for the welder.
template <int D>
struct MeshedBrick {
  bool skipped = false;
  Mesh<D> mesh;
  std::vector<std::array<int64_t, 2>> edges;  // per vertex (ElementExtractOptions::vertex_edges)
  StageSeconds seconds;
  AdaptiveCounts counts;
};

// Reads the brick and runs the adaptive stages on it, its shared faces cut
// into unit squares and the region of interest clipped to it.
template <int D>
absl::StatusOr<MeshedBrick<D>> MeshBrick(const BrickSource<D>& source, const IsosurfaceRequest& request,
                                         const PartitionOptions<D>& volume_options, const BrickPlace<D>& place,
                                         const Monitor* monitor) {
  MeshedBrick<D> out;
  Stopwatch watch;
  // With normals, the brick's samples and one more on each side (where the
  // volume has them), so that its border gets central differences.
  std::array<int64_t, D> halo_lo = place.lo, halo_hi = place.hi, inner{};
  if (request.normals) {
    for (int a = 0; a < D; ++a) {
      halo_lo[a] = std::max<int64_t>(0, place.lo[a] - 1);
      halo_hi[a] = std::min(source.dims[a], place.hi[a] + 1);
      inner[a] = place.lo[a] - halo_lo[a];
    }
  }
  auto read = source.read(halo_lo, halo_hi, monitor);
  if (!read.ok()) {
    return absl::Status(read.status().code(),
                        absl::StrCat("brick ", absl::StrJoin(place.lo, ","), ":", absl::StrJoin(place.hi, ","), ": ",
                                     read.status().message()));
  }
  std::optional<Grid<D>> halo;
  if (request.normals) halo = *std::move(read);
  std::array<int64_t, D> inner_hi{};
  for (int a = 0; a < D; ++a) inner_hi[a] = inner[a] + place.hi[a] - place.lo[a];
  ARISO_ASSIGN_OR_RETURN(const Grid<D> grid, halo ? CopyRegion<D>(*halo, inner, inner_hi) : std::move(read));
  out.seconds.emplace_back(Stage::kLoad, watch.Lap());
  for (int a = 0; a < D; ++a) {
    if (grid.dims[a] != place.hi[a] - place.lo[a]) return absl::InternalError("a brick's region came with other dims");
  }
  if (!Crossed(grid.range, request.band.value_or(Band::Of(request.isovalue)))) {
    out.skipped = true;
    return out;
  }
  IsosurfaceRequest brick_request = request;
  brick_request.brick = 0;
  brick_request.roi_lo.clear();
  brick_request.roi_hi.clear();
  if (volume_options.roi) {
    std::vector<int64_t> roi_lo(D), roi_hi(D);
    bool inside = true;
    for (int a = 0; a < D; ++a) {
      roi_lo[a] = std::max<int64_t>(volume_options.roi->lo[a], place.lo[a]) - place.lo[a];
      roi_hi[a] = std::min<int64_t>(volume_options.roi->hi[a], place.hi[a] - 1) - place.lo[a];
      inside &= roi_lo[a] < roi_hi[a];
    }
    if (inside) {
      brick_request.roi_lo = std::move(roi_lo);
      brick_request.roi_hi = std::move(roi_hi);
    }
  }
  ARISO_ASSIGN_OR_RETURN(PartitionOptions<D> options, ValidateRequest(grid, brick_request));
  options.unit_faces = place.seams;
  ARISO_ASSIGN_OR_RETURN(const AdaptiveStages<D> stages,
                         PrepareStages(grid, brick_request, options, {}, &out.seconds, monitor));
  ARISO_ASSIGN_OR_RETURN(out.mesh, ExtractAdaptive(grid, *stages.flags, *stages.partition, request.isovalue,
                                                   {.normals = request.normals,
                                                    .vertex_edges = &out.edges,
                                                    .gradient_grid = halo ? &*halo : nullptr,
                                                    .gradient_offset = inner},
                                                   &out.seconds, monitor));
  out.counts = CountsOf(brick_request, *stages.flags, *stages.partition);
  return out;
}

}  // namespace

template <int D>
absl::StatusOr<Isosurface<D>> ExtractBricked(const BrickSource<D>& source, const IsosurfaceRequest& request,
                                             const BrickedOptions& options, const Monitor* monitor,
                                             const MeshParts<D>& parts) {
  ARISO_ASSIGN_OR_RETURN(const PartitionOptions<D> volume_options, ValidateRequest<D>(source.dims, request));
  if (request.brick <= 0) return absl::InvalidArgumentError("a bricked extraction needs a brick > 0");
  const int64_t side = request.brick;
  std::array<int64_t, D> bricks{};
  int64_t total = 1;
  for (int a = 0; a < D; ++a) {
    bricks[a] = (source.dims[a] - 1 + side - 1) / side;
    total *= bricks[a];
  }
  const auto place_of = [&](int64_t b) {
    BrickPlace<D> place;
    for (int a = 0; a < D; ++a) {
      place.lo[a] = b % bricks[a] * side;
      b /= bricks[a];
      place.hi[a] = std::min(place.lo[a] + side, source.dims[a] - 1) + 1;
      place.seams[a] = {place.lo[a] > 0, place.hi[a] < source.dims[a]};
    }
    return place;
  };
  const int64_t in_flight = BricksInFlight(source, request.brick, options);
  Isosurface<D> result;
  result.bricks = BrickCounts{.brick = request.brick, .bricks = total};
  AdaptiveCounts counts;
  counts.band = request.band.value_or(Band::Of(request.isovalue));
  counts.max_box = request.max_box;
  counts.ratio = request.ratio;
  BrickWelder<D> welder(source.dims, source.spacing, source.origin, request.brick, parts);
  const CancelOnly inner(monitor);
  StageProgress progress(monitor, "bricks", total);
  result.seconds.emplace_back(Stage::kLoad, 0.0);
  std::vector<absl::StatusOr<MeshedBrick<D>>> window;
  for (int64_t first = 0; first < total; first += in_flight) {
    ARISO_RETURN_IF_ERROR(CheckCancelled(monitor, "bricked extraction"));
    const int64_t n = std::min(in_flight, total - first);
    window.assign(static_cast<size_t>(n), absl::UnknownError("not meshed"));
    tbb::parallel_for(int64_t{0}, n, [&](int64_t k) {
      window[static_cast<size_t>(k)] = MeshBrick(source, request, volume_options, place_of(first + k), &inner);
    });
    for (int64_t k = 0; k < n; ++k) {
      auto& meshed = window[static_cast<size_t>(k)];
      if (!meshed.ok()) return std::move(meshed).status();
      AddSeconds(meshed->seconds, result.seconds);
      if (meshed->skipped) {
        ++result.bricks->skipped;
      } else {
        AddCounts(meshed->counts, counts);
        const BrickPlace<D> place = place_of(first + k);
        ARISO_RETURN_IF_ERROR(welder.Add(std::move(meshed->mesh), meshed->edges, place.lo, place.seams));
      }
      meshed = absl::UnknownError("welded");  // frees the brick
      progress.Add(1);
    }
  }
  result.bricks->seam_vertices = welder.seam_vertices();
  result.mesh = std::move(welder).Finish();
  result.adaptive = counts;
  return result;
}

#define ARISO_INSTANTIATE(D)                                                                                        \
  template BrickSource<D> SourceOf<D>(const Grid<D>&);                                                              \
  template absl::StatusOr<Isosurface<D>> ExtractBricked<D>(                                                         \
      const BrickSource<D>&, const IsosurfaceRequest&, const BrickedOptions&, const Monitor*, const MeshParts<D>&); \
  template int64_t BrickBytes<D>(const BrickSource<D>&, int);                                                       \
  template int64_t BrickVertices<D>(const std::array<int64_t, D>&, int);                                            \
  template std::array<int64_t, D> BrickDims<D>(const std::array<int64_t, D>&, int);                                 \
  template int64_t BricksInFlight<D>(const BrickSource<D>&, int, const BrickedOptions&);
ARISO_INSTANTIATE(3)
ARISO_INSTANTIATE(4)
#undef ARISO_INSTANTIATE

}  // namespace ariso
