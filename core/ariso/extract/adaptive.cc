#include "ariso/extract/adaptive.h"

#include <memory>
#include <utility>

#include "ariso/adaptive/box_error.h"
#include "ariso/adaptive/cleanup.h"
#include "ariso/base/status_macros.h"
#include "ariso/extract/far_points.h"

namespace ariso {

template <int D>
absl::StatusOr<BandFlags<D>> PrepareBand(const Grid<D>& grid, const Band& band, int64_t min_component,
                                         StageSeconds* seconds, const Monitor* monitor) {
  ARISO_RETURN_IF_ERROR(CheckBand(band));
  Stopwatch watch;
  ARISO_ASSIGN_OR_RETURN(ValueOverlay overlay, RemoveSmallComponents(grid, band, min_component, monitor));
  seconds->emplace_back(Stage::kCleanup, watch.Lap());
  ARISO_ASSIGN_OR_RETURN(BandFlags<D> flags, ComputeBandFlags(grid, band, min_component, std::move(overlay), monitor));
  seconds->emplace_back(Stage::kFlags, watch.Lap());
  return flags;
}

template <int D>
absl::StatusOr<AdaptiveMesh<D>> PreparePartition(const Grid<D>& grid, const BandFlags<D>& flags,
                                                 const PartitionOptions<D>& options, StageSeconds* seconds,
                                                 const Monitor* monitor) {
  Stopwatch watch;
  AdaptiveMesh<D> out;
  out.options = options;
  // The error bound: checked against the full-resolution surface where it
  // can be (far_points.h, by Conform), estimated otherwise (box_error.h, by
  // the partition and Conform).
  const bool checked = ChecksErrorExactly(flags, options.max_error);
  PartitionOptions<D> estimated = options;
  if (checked) estimated.max_error = 0;
  ARISO_ASSIGN_OR_RETURN(Partition<D> partition, ComputePartition(grid, flags, estimated, monitor));
  out.boxes = static_cast<int64_t>(partition.boxes.size());
  seconds->emplace_back(Stage::kPartition, watch.Lap());
  std::unique_ptr<FullResolutionSurface> full;
  FarPointsCheck<D> far;
  if constexpr (D == 3) {
    if (checked) {
      ARISO_ASSIGN_OR_RETURN(full, FullResolutionSurface::Make(grid, flags.lo, flags.band.lo, monitor));
      far = [&](const Elements<3>& elements,
                absl::FunctionRef<bool(const Point<3>&)> where) -> absl::StatusOr<std::vector<Point<3>>> {
        ARISO_ASSIGN_OR_RETURN(const ElementEdges<3> edges,
                               IndexElementEdges(grid, flags.overlay, elements, Band::Of(flags.band.lo), monitor));
        ARISO_ASSIGN_OR_RETURN(const Mesh<3> mesh,
                               ExtractElements(grid, flags.overlay, elements, edges, flags.band.lo, {}, monitor));
        return full->FarPoints(mesh, options.max_error, where);
      };
    }
  }
  ARISO_ASSIGN_OR_RETURN(
      out.mesh, Conform(grid, std::move(partition), flags, options.move_rule, estimated.max_error, monitor, far));
  seconds->emplace_back(Stage::kConform, watch.Lap());
  ARISO_ASSIGN_OR_RETURN(out.edges, IndexElementEdges(grid, flags.overlay, out.mesh.elements, flags.band, monitor));
  seconds->emplace_back(Stage::kEdges, watch.Lap());
  return out;
}

template <int D>
absl::StatusOr<Mesh<D>> ExtractAdaptive(const Grid<D>& grid, const BandFlags<D>& flags, const AdaptiveMesh<D>& elements,
                                        double isovalue, const ElementExtractOptions<D>& options, StageSeconds* seconds,
                                        const Monitor* monitor) {
  ARISO_RETURN_IF_ERROR(CheckIsovalueInBand(flags.band, isovalue));
  Stopwatch watch;
  ARISO_ASSIGN_OR_RETURN(Mesh<D> mesh, ExtractElements(grid, flags.overlay, elements.mesh.elements, elements.edges,
                                                       isovalue, options, monitor));
  seconds->emplace_back(Stage::kExtract, watch.Lap());
  return mesh;
}

#define ARISO_INSTANTIATE(D)                                                                                       \
  template absl::StatusOr<BandFlags<D>> PrepareBand<D>(const Grid<D>&, const Band&, int64_t, StageSeconds*,        \
                                                       const Monitor*);                                            \
  template absl::StatusOr<AdaptiveMesh<D>> PreparePartition<D>(                                                    \
      const Grid<D>&, const BandFlags<D>&, const PartitionOptions<D>&, StageSeconds*, const Monitor*);             \
  template absl::StatusOr<Mesh<D>> ExtractAdaptive<D>(const Grid<D>&, const BandFlags<D>&, const AdaptiveMesh<D>&, \
                                                      double, const ElementExtractOptions<D>&, StageSeconds*,      \
                                                      const Monitor*);
ARISO_INSTANTIATE(3)
ARISO_INSTANTIATE(4)
#undef ARISO_INSTANTIATE

}  // namespace ariso
