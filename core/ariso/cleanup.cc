#include "ariso/cleanup.h"

#include <cmath>
#include <limits>
#include <unordered_map>

#include "ariso/status_macros.h"

namespace ariso {
namespace {

// Neighbour offsets: all 3^D - 1 (`full`) or the 2D axis neighbours.
template <int D>
std::vector<std::array<int, D>> NeighbourOffsets(bool full) {
  std::vector<std::array<int, D>> out;
  int total = 1;
  for (int a = 0; a < D; ++a) total *= 3;
  for (int code = 0; code < total; ++code) {
    std::array<int, D> d{};
    int c = code, nonzero = 0;
    for (int a = 0; a < D; ++a) {
      d[a] = c % 3 - 1;
      c /= 3;
      nonzero += d[a] != 0;
    }
    if (nonzero == 0 || (!full && nonzero != 1)) continue;
    out.push_back(d);
  }
  return out;
}

template <int D>
class ComponentRemover {
 public:
  ComponentRemover(const Grid<D>& grid, int64_t min_size, const Monitor* monitor)
      : grid_(grid),
        min_size_(min_size),
        monitor_(monitor),
        strides_(grid.strides()),
        replaced_bits_(static_cast<size_t>((grid.num_vertices() + 63) / 64), 0) {}

  // Replaces the small components of {v : inside(value(v))} by `fill` of
  // their outside neighbours' values (max for `take_max`, else min).
  template <class Inside>
  absl::Status Run(Inside inside, bool full, bool take_max, double fallback, std::string_view stage) {
    const auto offsets = NeighbourOffsets<D>(full);
    const int64_t n = grid_.num_vertices();
    std::vector<uint64_t> seen(static_cast<size_t>((n + 63) / 64), 0);
    auto test_and_set = [&](int64_t i) {
      uint64_t& w = seen[static_cast<size_t>(i >> 6)];
      const uint64_t bit = uint64_t{1} << (i & 63);
      const bool was = w & bit;
      w |= bit;
      return was;
    };
    std::vector<int64_t> queue;
    std::vector<int64_t> component;
    StageProgress progress(monitor_, std::string(stage), n);
    for (int64_t start = 0; start < n; ++start) {
      if ((start & 0xFFFFF) == 0) {
        progress.Add(start == 0 ? 0 : 0x100000);
        if (progress.Cancelled()) return absl::CancelledError("cleanup cancelled");
      }
      if ((seen[static_cast<size_t>(start >> 6)] >> (start & 63) & 1) || !inside(Value(start))) continue;
      test_and_set(start);
      queue.assign(1, start);
      component.clear();
      bool small = true, has_outside = false;
      double fill = take_max ? -std::numeric_limits<double>::infinity() : std::numeric_limits<double>::infinity();
      for (size_t head = 0; head < queue.size(); ++head) {
        const int64_t i = queue[head];
        if (small) component.push_back(i);
        if (static_cast<int64_t>(component.size()) >= min_size_) small = false;
        const auto p = IndexCoords<D>(grid_.dims, i);
        for (const auto& d : offsets) {
          int64_t j = i;
          bool ok = true;
          for (int a = 0; a < D && ok; ++a) {
            const int64_t q = p[a] + d[a];
            ok = q >= 0 && q < grid_.dims[a];
            j += d[a] * strides_[a];
          }
          if (!ok) continue;
          const double v = Value(j);
          if (inside(v)) {
            if (!test_and_set(j)) queue.push_back(j);
          } else if (small) {
            has_outside = true;
            if (std::isfinite(v)) fill = take_max ? std::max(fill, v) : std::min(fill, v);
          }
        }
        if (!small) component.clear();
      }
      if (!small || !has_outside) continue;
      if (!std::isfinite(fill)) fill = fallback;
      for (int64_t i : component) {
        replaced_[i] = fill;
        replaced_bits_[static_cast<size_t>(i >> 6)] |= uint64_t{1} << (i & 63);
      }
    }
    return absl::OkStatus();
  }

  ValueOverlay TakeOverlay() {
    ValueOverlay overlay;
    overlay.index.reserve(replaced_.size());
    for (const auto& [i, v] : replaced_) overlay.index.push_back(i);
    std::sort(overlay.index.begin(), overlay.index.end());
    for (int64_t i : overlay.index) overlay.value.push_back(replaced_[i]);
    return overlay;
  }

 private:
  double Value(int64_t i) const {
    if (replaced_bits_[static_cast<size_t>(i >> 6)] >> (i & 63) & 1) return replaced_.at(i);
    return grid_.Value(i);
  }

  const Grid<D>& grid_;
  int64_t min_size_;
  const Monitor* monitor_;
  std::array<int64_t, D> strides_;
  std::unordered_map<int64_t, double> replaced_;
  std::vector<uint64_t> replaced_bits_;  // 1 bit per vertex: has an entry in replaced_
};

}  // namespace

template <int D>
absl::StatusOr<ValueOverlay> RemoveSmallComponents(const Grid<D>& grid, const Band& band, int64_t min_size,
                                                   const Monitor* monitor) {
  ARISO_RETURN_IF_ERROR(CheckBand(band));
  if (min_size <= 1) return ValueOverlay{};
  ComponentRemover<D> remover(grid, min_size, monitor);
  // NaN compares false: it is `-` (inside the second pass, never the first).
  ARISO_RETURN_IF_ERROR(remover.Run([&](double v) { return v > band.lo; }, /*full=*/true, /*take_max=*/true,
                                    band.lo, "cleanup +"));
  ARISO_RETURN_IF_ERROR(remover.Run([&](double v) { return !(v > band.hi); }, /*full=*/false,
                                    /*take_max=*/false, std::nextafter(band.hi, INFINITY), "cleanup -"));
  return remover.TakeOverlay();
}

template absl::StatusOr<ValueOverlay> RemoveSmallComponents<3>(const Grid<3>&, const Band&, int64_t,
                                                               const Monitor*);
template absl::StatusOr<ValueOverlay> RemoveSmallComponents<4>(const Grid<4>&, const Band&, int64_t,
                                                               const Monitor*);

}  // namespace ariso
