#include "ariso/extract/element_edges.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <limits>

#include <tbb/parallel_for.h>

#include "absl/strings/str_cat.h"
#include "ariso/base/concatenate.h"
#include "ariso/base/radix_sort.h"
#include "ariso/base/status_macros.h"

namespace ariso {
namespace {

// The key of an edge: its grid vertices u < w. Grids of up to 2^32 vertices
// pack both into 8 bytes (sorting them is about twice as fast as sorting
// pairs); larger grids use the pair.
struct PackedKeys {
  using Key = uint64_t;
  static Key Make(int64_t a, int64_t b) {
    return static_cast<uint64_t>(std::min(a, b)) << 32 | static_cast<uint64_t>(std::max(a, b));
  }
};
struct PairKeys {
  struct Key {
    int64_t u, w;
    bool operator==(const Key&) const = default;
    bool operator<(const Key& o) const { return u != o.u ? u < o.u : w < o.w; }
  };
  static Key Make(int64_t a, int64_t b) { return {std::min(a, b), std::max(a, b)}; }
};

// Sorts `keys` in slices sorted in parallel, then merged pairwise, looking
// at the monitor between steps (tbb::parallel_sort cannot be stopped).
// False when cancelled.
template <class Key>
bool SortCancellably(std::vector<Key>& keys, const StageProgress& progress) {
  constexpr size_t kSlice = size_t{1} << 16;
  const size_t n = keys.size();
  const size_t slices = (n + kSlice - 1) / kSlice;
  tbb::parallel_for(size_t{0}, slices, [&](size_t i) {
    if (progress.Cancelled()) return;
    std::sort(keys.begin() + static_cast<std::ptrdiff_t>(i * kSlice),
              keys.begin() + static_cast<std::ptrdiff_t>(std::min(n, (i + 1) * kSlice)));
  });
  for (size_t width = kSlice; width < n; width *= 2) {
    if (progress.Cancelled()) return false;
    const size_t pairs = (n + 2 * width - 1) / (2 * width);
    tbb::parallel_for(size_t{0}, pairs, [&](size_t p) {
      const size_t lo = p * 2 * width, mid = std::min(n, lo + width), hi = std::min(n, lo + 2 * width);
      std::inplace_merge(keys.begin() + static_cast<std::ptrdiff_t>(lo),
                         keys.begin() + static_cast<std::ptrdiff_t>(mid),
                         keys.begin() + static_cast<std::ptrdiff_t>(hi));
    });
  }
  return !progress.Cancelled();
}

// Sorts `keys` by key, carrying `places` along (equal keys in place order);
// false when cancelled. Packed keys go through the radix sort, pairs (grids
// past 2^32 vertices) through SortCancellably.
bool SortWithPlaces(std::vector<uint64_t>& keys, std::vector<uint32_t>& places, const StageProgress& progress) {
  return RadixSortByKey(keys, places, [&] { return progress.Cancelled(); });
}
bool SortWithPlaces(std::vector<PairKeys::Key>& keys, std::vector<uint32_t>& places, const StageProgress& progress) {
  std::vector<std::pair<PairKeys::Key, uint32_t>> pairs(keys.size());
  for (size_t i = 0; i < keys.size(); ++i) pairs[i] = {keys[i], places[i]};
  if (!SortCancellably(pairs, progress)) return false;
  for (size_t i = 0; i < pairs.size(); ++i) std::tie(keys[i], places[i]) = pairs[i];
  return true;
}

// A value as the labels see it: NaN is never above an isovalue.
double Labelled(double v) { return std::isnan(v) ? -std::numeric_limits<double>::infinity() : v; }

// Whether some isovalue t of the band has min <= t < max, i.e. gives values
// in [min, max] different labels.
bool Cut(const Band& band, double min, double max) { return min < max && min <= band.hi && max > band.lo; }

}  // namespace

template <int D>
absl::StatusOr<ElementEdges<D>> IndexElementEdges(const Grid<D>& grid, const ValueOverlay& overlay,
                                                  const Elements<D>& elements, const Band& band, const Monitor* monitor,
                                                  size_t slab_slots) {
  ARISO_RETURN_IF_ERROR(CheckBand(band));
  if (elements.dims != grid.dims) return absl::InvalidArgumentError("the elements do not belong to this grid");
  constexpr int kEdges = kCubeEdges<D>;
  constexpr size_t kChunk = 4096;
  ElementEdges<D> out;
  out.band = band;
  const size_t n = elements.corners.size();
  const size_t chunks = (n + kChunk - 1) / kChunk;
  StageProgress progress(monitor, "edges", static_cast<int64_t>(2 * chunks + 2));
  bool too_many = false;
  // Bins of 2^shift consecutive vertex ids, at most 2^kBinBits of them: a
  // slab is a run of bins, and an edge's bin is that of its lower vertex.
  constexpr int kBinBits = 8;
  const int shift =
      std::max(0, static_cast<int>(std::bit_width(static_cast<uint64_t>(grid.num_vertices()))) - kBinBits);
  const size_t bins = static_cast<size_t>(std::max<int64_t>(grid.num_vertices() - 1, 0) >> shift) + 1;

  const auto index = [&](const auto& samples, auto keys_of) {
    using Key = typename decltype(keys_of)::Key;
    const auto value = [&](int64_t i) { return Labelled(overlay.Value(samples, i)); };

    // 1. The active elements and their cuttable edges. An element is active
    // exactly when one of its edges is cuttable: an isovalue that gives its
    // corners two labels gives them to the two ends of some edge.
    using EdgeMask = typename ElementEdges<D>::EdgeMask;
    std::vector<std::vector<uint32_t>> active(chunks);
    std::vector<std::vector<EdgeMask>> masks(chunks);
    std::vector<size_t> entries_before(chunks + 1, 0);   // cuttable slots of the chunks before
    std::vector<uint32_t> chunk_bins(chunks * bins, 0);  // per chunk, its cuttable slots by bin
    tbb::parallel_for(size_t{0}, chunks, [&](size_t chunk) {
      if (progress.Cancelled()) return;
      for (size_t k = chunk * kChunk; k < std::min(n, (chunk + 1) * kChunk); ++k) {
        const ElementCorners<D>& e = elements.corners[k];
        std::array<double, (1 << D)> v;
        for (size_t c = 0; c < v.size(); ++c) v[c] = value(e[c]);
        EdgeMask mask = 0;
        for (int j = 0; j < kEdges; ++j) {
          const CubeEdge& edge = CubeEdges<D>()[static_cast<size_t>(j)];
          if (e[edge.lo] != e[edge.hi] &&
              Cut(band, std::min(v[edge.lo], v[edge.hi]), std::max(v[edge.lo], v[edge.hi]))) {
            mask = static_cast<EdgeMask>(mask | EdgeMask{1} << j);
            ++chunk_bins[chunk * bins + static_cast<size_t>(std::min(e[edge.lo], e[edge.hi]) >> shift)];
          }
        }
        if (mask == 0) continue;
        active[chunk].push_back(static_cast<uint32_t>(k));
        masks[chunk].push_back(mask);
        entries_before[chunk + 1] += static_cast<size_t>(std::popcount(static_cast<uint32_t>(mask)));
      }
      progress.Add(1);
    });
    if (progress.Cancelled()) return;
    std::vector<size_t> active_before(chunks + 1, 0);
    for (size_t c = 0; c < chunks; ++c) {
      active_before[c + 1] = active_before[c] + active[c].size();
      entries_before[c + 1] += entries_before[c];
    }
    const size_t entries = entries_before[chunks];
    if (n > std::numeric_limits<uint32_t>::max() ||
        active_before[chunks] * kEdges > std::numeric_limits<uint32_t>::max() ||
        entries > std::numeric_limits<uint32_t>::max()) {
      too_many = true;
      return;
    }
    out.active = Concatenate(active);
    out.cuttable = Concatenate(masks);

    // 2. Where each active element's entries of `numbers` start.
    out.first.resize(out.active.size());
    tbb::parallel_for(size_t{0}, chunks, [&](size_t chunk) {
      auto at = static_cast<uint32_t>(entries_before[chunk]);
      for (size_t k = active_before[chunk]; k < active_before[chunk + 1]; ++k) {
        out.first[k] = at;
        at += static_cast<uint32_t>(std::popcount(static_cast<uint32_t>(out.cuttable[k])));
      }
    });

    // 3. Numbers by key rank, slab by slab: keys order by their lower vertex
    // first, so a slab of consecutive bins holds every key of its range, and
    // its ranks follow those of the slabs before. A slab's keys are sorted
    // with their slots, equal keys in slot order: an edge's slot is where its
    // key first appears.
    std::vector<size_t> bin_slots(bins, 0);
    for (size_t c = 0; c < chunks; ++c) {
      for (size_t b = 0; b < bins; ++b) bin_slots[b] += chunk_bins[c * bins + b];
    }
    out.numbers.resize(entries);
    std::vector<Key> keys;
    std::vector<uint32_t> places, slot_of;
    std::vector<size_t> start(chunks + 1);
    int64_t reported = 0;
    for (size_t b0 = 0, done = 0; b0 < bins;) {
      size_t b1 = b0, count = 0;
      while (b1 < bins && (b1 == b0 || count + bin_slots[b1] <= slab_slots)) count += bin_slots[b1++];
      for (size_t c = 0; c < chunks; ++c) {
        start[c + 1] = start[c];
        for (size_t b = b0; b < b1; ++b) start[c + 1] += chunk_bins[c * bins + b];
      }
      keys.resize(count);
      places.resize(count);
      slot_of.resize(count);
      tbb::parallel_for(size_t{0}, chunks, [&](size_t chunk) {
        size_t at = start[chunk];
        for (size_t k = active_before[chunk]; at < start[chunk + 1] && k < active_before[chunk + 1]; ++k) {
          const ElementCorners<D>& e = elements.corners[out.active[k]];
          for (int j = 0; j < kEdges; ++j) {
            if ((out.cuttable[k] >> j & 1) == 0) continue;
            const CubeEdge& edge = CubeEdges<D>()[static_cast<size_t>(j)];
            const auto bin = static_cast<size_t>(std::min(e[edge.lo], e[edge.hi]) >> shift);
            if (bin < b0 || bin >= b1) continue;
            keys[at] = keys_of.Make(e[edge.lo], e[edge.hi]);
            places[at] = static_cast<uint32_t>(at);
            slot_of[at] = static_cast<uint32_t>(k * kEdges + static_cast<size_t>(j));
            ++at;
          }
        }
      });
      if (progress.Cancelled()) return;
      if (!SortWithPlaces(keys, places, progress)) return;
      for (size_t i = 0; i < count; ++i) {
        const uint32_t slot = slot_of[places[i]];
        if (i == 0 || !(keys[i] == keys[i - 1])) out.slots.push_back(slot);
        const size_t k = slot / kEdges;
        const uint32_t below = static_cast<uint32_t>(out.cuttable[k]) & ((uint32_t{1} << (slot % kEdges)) - 1);
        out.numbers[out.first[k] + static_cast<uint32_t>(std::popcount(below))] =
            static_cast<uint32_t>(out.slots.size() - 1);
      }
      b0 = b1;
      done += count;
      const auto now = static_cast<int64_t>(done * chunks / std::max<size_t>(entries, 1));
      progress.Add(now - reported);
      reported = now;
    }
    progress.Add(2);
  };
  grid.Visit([&](const auto& samples) {
    if (grid.num_vertices() <= (int64_t{1} << 32)) {
      index(samples, PackedKeys{});
    } else {
      index(samples, PairKeys{});
    }
  });
  if (progress.Cancelled()) return absl::CancelledError("extraction cancelled");
  if (too_many) {
    return absl::ResourceExhaustedError(absl::StrCat("the band cuts more elements than 2^32 / ", kEdges,
                                                     " or edge slots than 2^32: their edges cannot be numbered"));
  }
  return out;
}

template absl::StatusOr<ElementEdges<3>> IndexElementEdges<3>(const Grid<3>&, const ValueOverlay&, const Elements<3>&,
                                                              const Band&, const Monitor*, size_t);
template absl::StatusOr<ElementEdges<4>> IndexElementEdges<4>(const Grid<4>&, const ValueOverlay&, const Elements<4>&,
                                                              const Band&, const Monitor*, size_t);

}  // namespace ariso
