#include "ariso/extract/bricked.h"

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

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

// Copies the samples of vertices lo..hi-1 of `grid`, x-rows at a time.
template <int D>
absl::StatusOr<Grid<D>> CopyRegion(const Grid<D>& grid, const std::array<int64_t, D>& lo,
                                   const std::array<int64_t, D>& hi) {
  std::array<int64_t, D> dims{};
  std::array<double, D> origin{};
  int64_t count = 1;
  for (int a = 0; a < D; ++a) {
    if (lo[a] < 0 || hi[a] > grid.dims[a] || lo[a] >= hi[a]) {
      return absl::InvalidArgumentError(absl::StrCat("the region ", absl::StrJoin(lo, ","), ":", absl::StrJoin(hi, ","),
                                                     " is empty or outside the grid"));
    }
    dims[a] = hi[a] - lo[a];
    origin[a] = grid.origin[a] + grid.spacing[a] * static_cast<double>(lo[a]);
    count *= dims[a];
  }
  Samples samples = grid.Visit([&](const auto& v) -> Samples {
    using T = typename std::decay_t<decltype(v)>::value_type;
    std::vector<T> out(static_cast<size_t>(count));
    const int64_t rows = count / dims[0];
    for (int64_t r = 0; r < rows; ++r) {
      std::array<int64_t, D> p = lo;
      int64_t rest = r;
      for (int a = 1; a < D; ++a) {
        p[a] += rest % dims[a];
        rest /= dims[a];
      }
      const auto first = v.begin() + grid.Index(p);
      std::copy(first, first + dims[0], out.begin() + r * dims[0]);
    }
    return out;
  });
  ARISO_ASSIGN_OR_RETURN(Grid<D> region, MakeGrid<D>(dims, std::move(samples), grid.spacing, origin));
  region.index_to_world = grid.index_to_world;
  return region;
}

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
          .spacing = grid.spacing,
          .origin = grid.origin,
          .read = [&grid](const std::array<int64_t, D>& lo, const std::array<int64_t, D>& hi) {
            return CopyRegion<D>(grid, lo, hi);
          }};
}

template <int D>
absl::StatusOr<Isosurface<D>> ExtractBricked(const BrickSource<D>& source, const IsosurfaceRequest& request,
                                             const Monitor* monitor) {
  ARISO_ASSIGN_OR_RETURN(const PartitionOptions<D> volume_options, ValidateRequest<D>(source.dims, request));
  if (request.brick <= 0) return absl::InvalidArgumentError("a bricked extraction needs a brick > 0");
  const int64_t side = request.brick;
  std::array<int64_t, D> bricks{};
  int64_t total = 1;
  for (int a = 0; a < D; ++a) {
    bricks[a] = (source.dims[a] - 1 + side - 1) / side;
    total *= bricks[a];
  }
  Isosurface<D> result;
  result.bricks = BrickCounts{.brick = request.brick, .bricks = total};
  AdaptiveCounts counts;
  counts.band = request.band.value_or(Band::Of(request.isovalue));
  counts.max_box = request.max_box;
  counts.ratio = request.ratio;
  BrickWelder<D> welder(source.dims, source.spacing, source.origin);
  const CancelOnly inner(monitor);
  StageProgress progress(monitor, "bricks", total);
  IsosurfaceRequest brick_request = request;
  brick_request.brick = 0;
  result.seconds.emplace_back(Stage::kLoad, 0.0);
  for (int64_t b = 0; b < total; ++b) {
    ARISO_RETURN_IF_ERROR(CheckCancelled(monitor, "bricked extraction"));
    std::array<int64_t, D> lo{}, hi{};
    std::array<std::array<bool, 2>, D> seams{};
    int64_t rest = b;
    for (int a = 0; a < D; ++a) {
      lo[a] = rest % bricks[a] * side;
      rest /= bricks[a];
      hi[a] = std::min(lo[a] + side, source.dims[a] - 1) + 1;
      seams[a] = {lo[a] > 0, hi[a] < source.dims[a]};
    }
    Stopwatch watch;
    ARISO_ASSIGN_OR_RETURN(const Grid<D> grid, source.read(lo, hi));
    result.seconds.front().second += watch.Lap();
    for (int a = 0; a < D; ++a) {
      if (grid.dims[a] != hi[a] - lo[a]) return absl::InternalError("a brick's region came with other dims");
    }
    if (!Crossed(grid.range, counts.band)) {
      ++result.bricks->skipped;
      progress.Add(1);
      continue;
    }
    // The region of interest in the brick's indices, when it has a cube there.
    brick_request.roi_lo.clear();
    brick_request.roi_hi.clear();
    if (volume_options.roi) {
      std::vector<int64_t> roi_lo(D), roi_hi(D);
      bool inside = true;
      for (int a = 0; a < D; ++a) {
        roi_lo[a] = std::max<int64_t>(volume_options.roi->lo[a], lo[a]) - lo[a];
        roi_hi[a] = std::min<int64_t>(volume_options.roi->hi[a], hi[a] - 1) - lo[a];
        inside &= roi_lo[a] < roi_hi[a];
      }
      if (inside) {
        brick_request.roi_lo = std::move(roi_lo);
        brick_request.roi_hi = std::move(roi_hi);
      }
    }
    ARISO_ASSIGN_OR_RETURN(PartitionOptions<D> options, ValidateRequest(grid, brick_request));
    options.unit_faces = seams;
    StageSeconds seconds;
    ARISO_ASSIGN_OR_RETURN(const AdaptiveStages<D> stages,
                           PrepareStages(grid, brick_request, options, {}, &seconds, &inner));
    std::vector<std::array<int64_t, 2>> edges;
    ARISO_ASSIGN_OR_RETURN(Mesh<D> mesh,
                           ExtractAdaptive(grid, *stages.flags, *stages.partition, request.isovalue,
                                           {.normals = request.normals, .vertex_edges = &edges}, &seconds, &inner));
    AddSeconds(seconds, result.seconds);
    AddCounts(CountsOf(brick_request, *stages.flags, *stages.partition), counts);
    ARISO_RETURN_IF_ERROR(welder.Add(std::move(mesh), edges, lo, seams));
    progress.Add(1);
  }
  result.bricks->seam_vertices = welder.seam_vertices();
  result.mesh = std::move(welder).Finish();
  result.adaptive = counts;
  return result;
}

#define ARISO_INSTANTIATE(D)                                                                                \
  template BrickSource<D> SourceOf<D>(const Grid<D>&);                                                      \
  template absl::StatusOr<Isosurface<D>> ExtractBricked<D>(const BrickSource<D>&, const IsosurfaceRequest&, \
                                                           const Monitor*);
ARISO_INSTANTIATE(3)
ARISO_INSTANTIATE(4)
#undef ARISO_INSTANTIATE

}  // namespace ariso
