#include "ariso/adaptive/band_flags.h"

#include "ariso/base/status_macros.h"

namespace ariso {
namespace {

template <int D>
void ApplyOverlay(const ValueOverlay& overlay, double threshold, SignLabels<D>& labels) {
  const int64_t nx = labels.dims[0];
  for (size_t k = 0; k < overlay.size(); ++k) {
    const int64_t i = overlay.index[k], x = i % nx;
    uint64_t& word = labels.bits[static_cast<size_t>((i / nx) * labels.words_per_row + x / 64)];
    const uint64_t bit = uint64_t{1} << (x % 64);
    word = overlay.value[k] > threshold ? word | bit : word & ~bit;
  }
}

}  // namespace

template <int D>
absl::StatusOr<BandFlags<D>> ComputeBandFlags(const Grid<D>& grid, const Band& band, int64_t min_component,
                                              ValueOverlay overlay, const Monitor* monitor) {
  BandFlags<D> flags;
  flags.band = band;
  flags.min_component = min_component;
  flags.overlay = std::move(overlay);
  ARISO_ASSIGN_OR_RETURN(flags.lo, ComputeSignLabels(grid, band.lo, monitor));
  ApplyOverlay(flags.overlay, band.lo, flags.lo);
  if (!band.single()) {
    ARISO_ASSIGN_OR_RETURN(flags.hi, ComputeSignLabels(grid, band.hi, monitor));
    ApplyOverlay(flags.overlay, band.hi, *flags.hi);
  }
  return flags;
}

template absl::StatusOr<BandFlags<3>> ComputeBandFlags<3>(const Grid<3>&, const Band&, int64_t, ValueOverlay,
                                                          const Monitor*);
template absl::StatusOr<BandFlags<4>> ComputeBandFlags<4>(const Grid<4>&, const Band&, int64_t, ValueOverlay,
                                                          const Monitor*);

}  // namespace ariso
