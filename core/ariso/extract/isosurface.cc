#include "ariso/extract/isosurface.h"

#include <cmath>

#include "absl/strings/str_cat.h"
#include "ariso/base/elements.h"
#include "ariso/base/sign_labels.h"
#include "ariso/base/status_macros.h"
#include "ariso/extract/bricked.h"
#include "ariso/extract/extract_full.h"

namespace ariso {

template <int D>
absl::StatusOr<PartitionOptions<D>> PartitionOptionsOf(const IsosurfaceRequest& request) {
  PartitionOptions<D> options{.max_box = request.max_box,
                              .ratio = request.ratio,
                              .move_rule = request.move_rule,
                              .max_error = request.max_error};
  if (!request.roi_lo.empty() || !request.roi_hi.empty()) {
    if (request.roi_lo.size() != D || request.roi_hi.size() != D) {
      return absl::InvalidArgumentError(
          absl::StrCat("the region of interest of a ", D, "D volume needs ", D, " coordinates per corner"));
    }
    Box<D> roi;
    for (int a = 0; a < D; ++a) {
      const auto clamp = [](int64_t v) {
        return static_cast<int32_t>(std::clamp<int64_t>(v, -1, std::numeric_limits<int32_t>::max()));
      };
      roi.lo[a] = clamp(request.roi_lo[static_cast<size_t>(a)]);
      roi.hi[a] = clamp(request.roi_hi[static_cast<size_t>(a)]);
    }
    options.roi = roi;
  }
  return options;
}

template <int D>
absl::StatusOr<PartitionOptions<D>> ValidateRequest(const std::array<int64_t, D>& dims,
                                                    const IsosurfaceRequest& request) {
  if (!std::isfinite(request.isovalue)) return absl::InvalidArgumentError("the isovalue must be a finite number");
  if (request.brick < 0) return absl::InvalidArgumentError(absl::StrCat("brick ", request.brick, " must be >= 0"));
  if (request.full) {
    if (request.brick > 0) return absl::InvalidArgumentError("bricks apply to adaptive extraction only, not to full");
    return PartitionOptions<D>{};
  }
  if (request.brick > 0) {
    if (request.max_box < 1 || request.brick % request.max_box != 0) {
      return absl::InvalidArgumentError(
          absl::StrCat("brick ", request.brick, " must be a multiple of max box ", request.max_box));
    }
    if (request.min_component > 1) {
      return absl::InvalidArgumentError(
          "cleanup (min_component) does not work on bricks: a component may cross bricks and no brick sees it "
          "whole; use brick 0");
    }
  }
  // Every brick's grid (the whole grid unbricked) must fit the elements' vertex ids.
  ARISO_RETURN_IF_ERROR(CheckElementGrid<D>(request.brick > 0 ? BrickDims<D>(dims, request.brick) : dims));
  const Band band = request.band.value_or(Band::Of(request.isovalue));
  ARISO_RETURN_IF_ERROR(CheckBand(band));
  ARISO_RETURN_IF_ERROR(CheckIsovalueInBand(band, request.isovalue));
  if (request.min_component < 0) return absl::InvalidArgumentError("min_component must be >= 0");
  ARISO_ASSIGN_OR_RETURN(const PartitionOptions<D> options, PartitionOptionsOf<D>(request));
  ARISO_RETURN_IF_ERROR(CheckPartitionOptions<D>(dims, options));
  return options;
}

template <int D>
AdaptiveCounts CountsOf(const IsosurfaceRequest& request, const BandFlags<D>& flags, const AdaptiveMesh<D>& elements) {
  AdaptiveCounts counts;
  counts.band = flags.band;
  counts.min_component = request.min_component;
  counts.max_box = request.max_box;
  counts.ratio = request.ratio;
  counts.overlay_vertices = static_cast<int64_t>(flags.overlay.size());
  counts.boxes = elements.boxes;
  counts.balanced_boxes = elements.mesh.balanced_boxes;
  counts.elements = static_cast<int64_t>(elements.mesh.elements.corners.size());
  counts.all_elements = elements.mesh.pieces;
  counts.hanging_moved = elements.mesh.hanging_moved;
  counts.refinements = elements.mesh.refinements;
  counts.rounds = elements.mesh.rounds;
  return counts;
}

template <int D>
absl::StatusOr<AdaptiveStages<D>> PrepareStages(const Grid<D>& grid, const IsosurfaceRequest& request,
                                                const PartitionOptions<D>& options, const StageSeams<D>& seams,
                                                StageSeconds* seconds, const Monitor* monitor) {
  const Band band = request.band.value_or(Band::Of(request.isovalue));
  AdaptiveStages<D> stages;
  ARISO_ASSIGN_OR_RETURN(stages.flags, ThroughSeam(seams.flags, [&] {
                           return PrepareBand(grid, band, request.min_component, seconds, monitor);
                         }));
  ARISO_ASSIGN_OR_RETURN(stages.partition, ThroughSeam(seams.partition, [&] {
                           return PreparePartition(grid, *stages.flags, options, seconds, monitor);
                         }));
  return stages;
}

template <int D>
absl::StatusOr<Isosurface<D>> ExtractIsosurface(const Grid<D>& grid, const IsosurfaceRequest& request,
                                                const Monitor* monitor, const StageSeams<D>& seams) {
  ARISO_ASSIGN_OR_RETURN(const PartitionOptions<D> options, ValidateRequest(grid, request));  // before any work
  return ExtractIsosurface(grid, request, options, monitor, seams);
}

template <int D>
absl::StatusOr<Isosurface<D>> ExtractIsosurface(const Grid<D>& grid, const IsosurfaceRequest& request,
                                                const PartitionOptions<D>& options, const Monitor* monitor,
                                                const StageSeams<D>& seams) {
  // A brick that holds the whole grid: the unbricked run, without a copy.
  if (request.brick > 0 && !IsOneBrick<D>(grid.dims, request.brick)) {
    return ExtractBricked(SourceOf(grid), request, {}, monitor);
  }
  Isosurface<D> result;
  if (request.brick > 0) result.bricks = BrickCounts{.brick = request.brick, .bricks = 1};
  if (request.full) {
    Stopwatch watch;
    ARISO_ASSIGN_OR_RETURN(const SignLabels<D> labels, ComputeSignLabels(grid, request.isovalue, monitor));
    ARISO_ASSIGN_OR_RETURN(result.mesh,
                           ExtractFull(grid, labels, request.isovalue, {.normals = request.normals}, monitor));
    result.seconds.emplace_back(Stage::kExtract, watch.Lap());
    return result;
  }
  ARISO_ASSIGN_OR_RETURN(const AdaptiveStages<D> stages,
                         PrepareStages(grid, request, options, seams, &result.seconds, monitor));
  ARISO_ASSIGN_OR_RETURN(result.mesh, ExtractAdaptive(grid, *stages.flags, *stages.partition, request.isovalue,
                                                      {.normals = request.normals}, &result.seconds, monitor));
  result.adaptive = CountsOf(request, *stages.flags, *stages.partition);
  return result;
}

template absl::StatusOr<Isosurface<3>> ExtractIsosurface<3>(const Grid<3>&, const IsosurfaceRequest&, const Monitor*,
                                                            const StageSeams<3>&);
template absl::StatusOr<Isosurface<4>> ExtractIsosurface<4>(const Grid<4>&, const IsosurfaceRequest&, const Monitor*,
                                                            const StageSeams<4>&);
template absl::StatusOr<Isosurface<3>> ExtractIsosurface<3>(const Grid<3>&, const IsosurfaceRequest&,
                                                            const PartitionOptions<3>&, const Monitor*,
                                                            const StageSeams<3>&);
template absl::StatusOr<Isosurface<4>> ExtractIsosurface<4>(const Grid<4>&, const IsosurfaceRequest&,
                                                            const PartitionOptions<4>&, const Monitor*,
                                                            const StageSeams<4>&);
template absl::StatusOr<AdaptiveStages<3>> PrepareStages<3>(const Grid<3>&, const IsosurfaceRequest&,
                                                            const PartitionOptions<3>&, const StageSeams<3>&,
                                                            StageSeconds*, const Monitor*);
template absl::StatusOr<AdaptiveStages<4>> PrepareStages<4>(const Grid<4>&, const IsosurfaceRequest&,
                                                            const PartitionOptions<4>&, const StageSeams<4>&,
                                                            StageSeconds*, const Monitor*);
template absl::StatusOr<PartitionOptions<3>> PartitionOptionsOf<3>(const IsosurfaceRequest&);
template absl::StatusOr<PartitionOptions<4>> PartitionOptionsOf<4>(const IsosurfaceRequest&);
template absl::StatusOr<PartitionOptions<3>> ValidateRequest<3>(const std::array<int64_t, 3>&,
                                                                const IsosurfaceRequest&);
template absl::StatusOr<PartitionOptions<4>> ValidateRequest<4>(const std::array<int64_t, 4>&,
                                                                const IsosurfaceRequest&);
template AdaptiveCounts CountsOf<3>(const IsosurfaceRequest&, const BandFlags<3>&, const AdaptiveMesh<3>&);
template AdaptiveCounts CountsOf<4>(const IsosurfaceRequest&, const BandFlags<4>&, const AdaptiveMesh<4>&);

}  // namespace ariso
