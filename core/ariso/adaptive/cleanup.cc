#include "ariso/adaptive/cleanup.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <numeric>

#include <tbb/parallel_for.h>

#include "ariso/base/grid_index.h"
#include "ariso/base/sign_labels.h"
#include "ariso/base/status_macros.h"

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

// Grid rows (all vertices with the same coordinates on axes 1..D-1, as in
// sign_labels.h) as runs of consecutive set bits, joined into components by
// union-find over the runs: a linear pass over the rows, each merged with
// the rows before it that it touches.
template <int D>
class RunComponents {
 public:
  struct Run {
    int32_t x0, x1;  // inclusive
  };

  // `bits`: one word row per grid row, as SignLabels::bits. `full`: joined
  // across every cube (3^D - 1 neighbours), else along grid edges only.
  RunComponents(const std::array<int64_t, D>& dims, int64_t words_per_row, const std::vector<uint64_t>& bits, bool full)
      : dims_(dims) {
    rows_ = 1;
    for (int a = 1; a < D; ++a) rows_ *= dims[a];
    // Runs per row, counted and filled in parallel.
    std::vector<int64_t> count(static_cast<size_t>(rows_) + 1, 0);
    const auto scan = [&](int64_t r, auto&& emit) {
      const uint64_t* row = bits.data() + r * words_per_row;
      int64_t start = -1;
      for (int64_t w = 0; w < words_per_row; ++w) {
        const uint64_t word = row[w];
        int pos = 0;
        while (pos < 64) {
          // Looking for the next one, or, inside a run, for the next zero.
          const uint64_t rest = (start < 0 ? word : ~word) >> pos;
          if (rest == 0) break;  // none in this word
          pos += std::countr_zero(rest);
          if (start < 0) {
            start = w * 64 + pos;
          } else {
            emit(static_cast<int32_t>(start), static_cast<int32_t>(w * 64 + pos - 1));
            start = -1;
          }
        }
      }
      if (start >= 0) emit(static_cast<int32_t>(start), static_cast<int32_t>(dims_[0] - 1));
    };
    tbb::parallel_for(int64_t{0}, rows_, [&](int64_t r) {
      int64_t n = 0;
      scan(r, [&](int32_t, int32_t) { ++n; });
      count[static_cast<size_t>(r) + 1] = n;
    });
    row_start_.resize(count.size());
    std::partial_sum(count.begin(), count.end(), row_start_.begin());
    runs_.resize(static_cast<size_t>(row_start_.back()));
    tbb::parallel_for(int64_t{0}, rows_, [&](int64_t r) {
      int64_t at = row_start_[static_cast<size_t>(r)];
      scan(r, [&](int32_t x0, int32_t x1) { runs_[static_cast<size_t>(at++)] = {x0, x1}; });
    });
    parent_.resize(runs_.size());
    std::iota(parent_.begin(), parent_.end(), 0);
    // The neighbouring rows that come before a row: offsets (in y, z, ...)
    // whose last nonzero coordinate is -1.
    std::vector<std::array<int, D - 1>> earlier;
    for (const auto& o : NeighbourOffsets<D - 1>(full)) {
      int last = 0;
      for (int a = 0; a < D - 1; ++a) last = o[a] != 0 ? o[a] : last;
      if (last < 0) earlier.push_back(o);
    }
    const int32_t slack = full ? 1 : 0;
    std::array<int64_t, D - 1> p{};
    for (int64_t r = 0; r < rows_; ++r) {
      for (const auto& o : earlier) {
        int64_t q = 0, stride = 1;
        bool inside = true;
        for (int a = 0; a < D - 1; ++a) {
          const int64_t c = p[a] + o[a];
          inside &= c >= 0 && c < dims_[a + 1];
          q += c * stride;
          stride *= dims_[a + 1];
        }
        if (!inside) continue;
        // Merge-walk the two sorted run lists.
        int64_t i = row_start_[static_cast<size_t>(r)], j = row_start_[static_cast<size_t>(q)];
        const int64_t ie = row_start_[static_cast<size_t>(r) + 1], je = row_start_[static_cast<size_t>(q) + 1];
        while (i < ie && j < je) {
          const Run& a = runs_[static_cast<size_t>(i)];
          const Run& b = runs_[static_cast<size_t>(j)];
          if (b.x0 <= a.x1 + slack && a.x0 <= b.x1 + slack) Union(i, j);
          if (a.x1 < b.x1) {
            ++i;
          } else {
            ++j;
          }
        }
      }
      for (int a = 0; a < D - 1; ++a) {
        if (++p[a] < dims_[a + 1]) break;
        p[a] = 0;
      }
    }
  }

  int64_t num_runs() const { return static_cast<int64_t>(runs_.size()); }
  const Run& run(int64_t i) const { return runs_[static_cast<size_t>(i)]; }
  int64_t Find(int64_t i) {
    while (parent_[static_cast<size_t>(i)] != i) {
      parent_[static_cast<size_t>(i)] = parent_[static_cast<size_t>(parent_[static_cast<size_t>(i)])];
      i = parent_[static_cast<size_t>(i)];
    }
    return i;
  }
  // The row of run i.
  int64_t RowOf(int64_t i) const {
    return static_cast<int64_t>(std::upper_bound(row_start_.begin(), row_start_.end(), i) - row_start_.begin()) - 1;
  }

 private:
  void Union(int64_t a, int64_t b) {
    a = Find(a);
    b = Find(b);
    if (a != b) parent_[static_cast<size_t>(std::max(a, b))] = std::min(a, b);
  }

  std::array<int64_t, D> dims_;
  int64_t rows_ = 1;
  std::vector<int64_t> row_start_;
  std::vector<Run> runs_;
  std::vector<int64_t> parent_;
};

template <int D>
class ComponentRemover {
 public:
  ComponentRemover(const Grid<D>& grid, int64_t min_size) : grid_(grid), min_size_(min_size) {}

  // Replaces the components of the set bits of `inside` (a SignLabels
  // layout) smaller than min_size by the largest (`take_max`) or smallest
  // value of their outside neighbours; `fallback` where none is finite.
  void Run(const SignLabels<D>& inside, bool full, bool take_max, double fallback) {
    RunComponents<D> components(grid_.dims, inside.words_per_row, inside.bits, full);
    // Component sizes at their roots.
    std::vector<int64_t> size(static_cast<size_t>(components.num_runs()), 0);
    for (int64_t i = 0; i < components.num_runs(); ++i) {
      size[static_cast<size_t>(components.Find(i))] += components.run(i).x1 - components.run(i).x0 + 1;
    }
    // The small ones' runs, grouped by root.
    std::vector<std::pair<int64_t, int64_t>> small;  // (root, run)
    for (int64_t i = 0; i < components.num_runs(); ++i) {
      const int64_t root = components.Find(i);
      if (size[static_cast<size_t>(root)] < min_size_) small.emplace_back(root, i);
    }
    std::sort(small.begin(), small.end());
    const auto offsets = NeighbourOffsets<D>(full);
    const auto strides = grid_.strides();
    const auto is_inside = [&](int64_t id) {
      const int64_t row = id / grid_.dims[0], x = id % grid_.dims[0];
      return inside.Get(row, x);
    };
    std::vector<int64_t> members;
    for (size_t k = 0; k < small.size();) {
      size_t e = k;
      while (e < small.size() && small[e].first == small[k].first) ++e;
      members.clear();
      double fill = take_max ? -std::numeric_limits<double>::infinity() : std::numeric_limits<double>::infinity();
      bool has_outside = false;
      for (size_t m = k; m < e; ++m) {
        const int64_t run = small[m].second;
        const int64_t row = components.RowOf(run);
        for (int64_t x = components.run(run).x0; x <= components.run(run).x1; ++x) {
          const int64_t id = row * grid_.dims[0] + x;
          members.push_back(id);
          const auto p = CoordsOf<int64_t>(grid_.dims, id);
          for (const auto& d : offsets) {
            int64_t j = id;
            bool ok = true;
            for (int a = 0; a < D && ok; ++a) {
              const int64_t q = p[a] + d[a];
              ok = q >= 0 && q < grid_.dims[a];
              j += d[a] * strides[a];
            }
            if (!ok || is_inside(j)) continue;
            has_outside = true;
            const double v = grid_.Value(j);
            if (std::isfinite(v)) fill = take_max ? std::max(fill, v) : std::min(fill, v);
          }
        }
      }
      if (has_outside) {
        if (!std::isfinite(fill)) fill = fallback;
        for (int64_t id : members) replaced_.emplace_back(id, fill);
      }
      k = e;
    }
  }

  const std::vector<std::pair<int64_t, double>>& replaced() const { return replaced_; }

  ValueOverlay TakeOverlay() {
    std::stable_sort(replaced_.begin(), replaced_.end(),
                     [](const auto& a, const auto& b) { return a.first < b.first; });
    ValueOverlay overlay;
    for (const auto& [i, v] : replaced_) {
      if (!overlay.index.empty() && overlay.index.back() == i) {
        overlay.value.back() = v;  // the second pass's value wins
        continue;
      }
      overlay.index.push_back(i);
      overlay.value.push_back(v);
    }
    return overlay;
  }

 private:
  const Grid<D>& grid_;
  int64_t min_size_;
  std::vector<std::pair<int64_t, double>> replaced_;  // (vertex, value), in the order replaced
};

}  // namespace

template <int D>
absl::StatusOr<ValueOverlay> RemoveSmallComponents(const Grid<D>& grid, const Band& band, int64_t min_size,
                                                   const Monitor* monitor) {
  ARISO_RETURN_IF_ERROR(CheckBand(band));
  if (min_size <= 1) return ValueOverlay{};
  if (monitor != nullptr) monitor->Progress("cleanup", 0.0);
  ComponentRemover<D> remover(grid, min_size);
  // 1. `value > lo` (NaN is `-`: never in this pass), joined across cubes.
  ARISO_ASSIGN_OR_RETURN(const SignLabels<D> above_lo, ComputeSignLabels(grid, band.lo, monitor));
  remover.Run(above_lo, /*full=*/true, /*take_max=*/true, band.lo);
  if (IsCancelled(monitor)) return absl::CancelledError("cleanup cancelled");
  if (monitor != nullptr) monitor->Progress("cleanup", 0.5);
  // 2. `value <= hi` after pass 1 (which only lowered values to <= lo),
  // joined along edges: the complement of `value > hi`, plus the replaced.
  ARISO_ASSIGN_OR_RETURN(SignLabels<D> at_most_hi, ComputeSignLabels(grid, band.hi, monitor));
  const int64_t nx = grid.dims[0];
  const int64_t words = at_most_hi.words_per_row;
  for (int64_t r = 0; r < at_most_hi.num_rows(); ++r) {
    uint64_t* row = at_most_hi.bits.data() + r * words;
    for (int64_t w = 0; w < words; ++w)
      row[w] = ~row[w] & LowBits(static_cast<int>(std::min<int64_t>(64, nx - w * 64)));
  }
  for (const auto& [id, value] : remover.replaced()) {
    at_most_hi.bits[static_cast<size_t>(id / nx * words + id % nx / 64)] |= uint64_t{1} << (id % nx % 64);
  }
  remover.Run(at_most_hi, /*full=*/false, /*take_max=*/false, std::nextafter(band.hi, INFINITY));
  if (IsCancelled(monitor)) return absl::CancelledError("cleanup cancelled");
  return remover.TakeOverlay();
}

template absl::StatusOr<ValueOverlay> RemoveSmallComponents<3>(const Grid<3>&, const Band&, int64_t, const Monitor*);
template absl::StatusOr<ValueOverlay> RemoveSmallComponents<4>(const Grid<4>&, const Band&, int64_t, const Monitor*);

}  // namespace ariso
