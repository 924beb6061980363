#include "ariso/extract/extract_elements.h"

#include <cmath>
#include <limits>

#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include "absl/strings/str_cat.h"
#include "ariso/base/cube.h"
#include "ariso/base/grid_index.h"
#include "ariso/base/iso_table.h"
#include "ariso/base/radix_sort.h"
#include "ariso/extract/edge_vertex.h"

namespace ariso {
namespace {

// The key of a patch vertex: the grid vertices u < w of its element edge.
// Grids of up to 2^32 vertices pack both into 8 bytes (sorting them is
// about twice as fast as sorting pairs); larger grids use the pair.
struct PackedKeys {
  using Key = uint64_t;
  static Key Make(int64_t a, int64_t b) {
    return static_cast<uint64_t>(std::min(a, b)) << 32 | static_cast<uint64_t>(std::max(a, b));
  }
  static std::pair<int64_t, int64_t> Split(Key k) {
    return {static_cast<int64_t>(k >> 32), static_cast<int64_t>(k & 0xFFFFFFFFu)};
  }
};
struct PairKeys {
  struct Key {
    int64_t u, w;
    bool operator==(const Key&) const = default;
    bool operator<(const Key& o) const { return u != o.u ? u < o.u : w < o.w; }
  };
  static Key Make(int64_t a, int64_t b) { return {std::min(a, b), std::max(a, b)}; }
  static std::pair<int64_t, int64_t> Split(Key k) { return {k.u, k.w}; }
};

// Removes pairs of simplices with the same vertices and opposite orientation.
template <int D>
void CancelFolds(std::vector<Simplex<D>>& simplices) {
  struct Entry {
    Simplex<D> sorted;
    uint32_t index;
    bool odd;  // orientation relative to the sorted order
  };
  std::vector<Entry> entries(simplices.size());
  tbb::parallel_for(size_t{0}, simplices.size(), [&](size_t i) {
    Entry& e = entries[i];
    e.sorted = simplices[i];
    e.index = static_cast<uint32_t>(i);
    e.odd = false;
    for (int a = 1; a < D; ++a) {  // insertion sort, counting swaps
      for (int b = a; b > 0 && e.sorted[b - 1] > e.sorted[b]; --b) {
        std::swap(e.sorted[b - 1], e.sorted[b]);
        e.odd = !e.odd;
      }
    }
  });
  // Element by element: std::array's == and != call memcmp, which made this
  // sort a sixth of a cached band query's time on the cranium CT.
  const auto same = [](const Simplex<D>& x, const Simplex<D>& y) {
    for (int k = 0; k < D; ++k) {
      if (x[k] != y[k]) return false;
    }
    return true;
  };
  tbb::parallel_sort(entries.begin(), entries.end(), [](const Entry& x, const Entry& y) {
    for (int k = 0; k < D; ++k) {
      if (x.sorted[k] != y.sorted[k]) return x.sorted[k] < y.sorted[k];
    }
    return x.index < y.index;
  });
  std::vector<uint8_t> drop(simplices.size(), 0);
  bool any = false;
  for (size_t i = 0; i < entries.size();) {
    size_t j = i;
    while (j < entries.size() && same(entries[j].sorted, entries[i].sorted)) ++j;
    if (j - i > 1) {
      // Pair up opposite orientations in index order.
      std::vector<uint32_t> even, odd;
      for (size_t k = i; k < j; ++k) (entries[k].odd ? odd : even).push_back(entries[k].index);
      for (size_t k = 0; k < std::min(even.size(), odd.size()); ++k) {
        drop[even[k]] = drop[odd[k]] = 1;
        any = true;
      }
    }
    i = j;
  }
  if (!any) return;
  size_t out = 0;
  for (size_t i = 0; i < simplices.size(); ++i) {
    if (!drop[i]) simplices[out++] = simplices[i];
  }
  simplices.resize(out);
}

// Sorts `keys` in slices sorted in parallel, then merged pairwise, looking
// at the monitor between steps (tbb::parallel_sort cannot be stopped, and
// takes 0.2 s on the 2.9 M keys of embryo). False when cancelled.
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

// Sorts `keys` by key, carrying `places` along; false when cancelled.
// Packed keys go through the radix sort (linear: with the one numbering scan
// it took embryo's extract stage from 271 to 220 ms, against a parallel
// comparison sort and a binary search per corner); pairs (grids past 2^32
// vertices) through SortCancellably.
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

}  // namespace

template <int D>
absl::StatusOr<Mesh<D>> ExtractElements(const Grid<D>& grid, const ValueOverlay& overlay, const Elements<D>& elements,
                                        double isovalue, const ElementExtractOptions& options, const Monitor* monitor) {
  if (!std::isfinite(isovalue)) return absl::InvalidArgumentError("the isovalue must be a finite number");
  if (elements.dims != grid.dims) return absl::InvalidArgumentError("the elements do not belong to this grid");
  Mesh<D> mesh;
  mesh.grid_dims = grid.dims;
  mesh.spacing = grid.spacing;
  mesh.origin = grid.origin;
  const auto strides = grid.strides();
  const int64_t n = static_cast<int64_t>(elements.corners.size());
  constexpr int64_t kChunk = 4096;
  const int64_t chunks = (n + kChunk - 1) / kChunk;
  StageProgress progress(monitor, "extract", chunks + 2);
  bool too_many = false;

  const auto extract = [&](const auto& samples, auto keys_of) {
    using Keys = decltype(keys_of);
    using EdgeKey = typename Keys::Key;
    auto value = [&](int64_t i) { return overlay.Value(samples, i); };
    auto plus = [&](int64_t i) { return value(i) > isovalue; };

    // 1. Patch simplices of every element, as D edge keys each.
    std::vector<std::vector<EdgeKey>> keys(static_cast<size_t>(chunks));
    tbb::parallel_for(int64_t{0}, chunks, [&](int64_t chunk) {
      if (progress.Cancelled()) return;
      auto& out = keys[static_cast<size_t>(chunk)];
      for (int64_t k = chunk * kChunk; k < std::min(n, (chunk + 1) * kChunk); ++k) {
        const ElementCorners<D>& e = elements.corners[static_cast<size_t>(k)];
        uint32_t labels = 0;
        for (int c = 0; c < (1 << D); ++c) labels |= static_cast<uint32_t>(plus(e[static_cast<size_t>(c)])) << c;
        const IsoPatch<D> patch = LookupPatch<D>(labels);
        for (uint32_t s = 0; s < patch.size; ++s) {
          std::array<EdgeKey, D> simplex{};
          bool degenerate = false;
          for (int j = 0; j < D; ++j) {
            const CubeEdge& edge = CubeEdges<D>()[patch.simplex(s)[j]];
            const int64_t a = e[edge.lo], b = e[edge.hi];
            simplex[static_cast<size_t>(j)] = Keys::Make(a, b);
            for (int i = 0; i < j; ++i)
              degenerate |= simplex[static_cast<size_t>(i)] == simplex[static_cast<size_t>(j)];
          }
          if (!degenerate) out.insert(out.end(), simplex.begin(), simplex.end());
        }
      }
      progress.Add(1);
    });
    if (progress.Cancelled()) return;
    std::vector<EdgeKey> corners;
    size_t total = 0;
    for (const auto& k : keys) total += k.size();
    corners.reserve(total);
    for (auto& k : keys) {
      corners.insert(corners.end(), k.begin(), k.end());
      std::vector<EdgeKey>().swap(k);
    }

    // 2. One vertex per distinct key, in key order: the corners sorted by
    // key with their places, then numbered in one scan.
    if (corners.size() > std::numeric_limits<uint32_t>::max()) {
      too_many = true;
      return;
    }
    std::vector<uint32_t> places(corners.size());
    for (size_t i = 0; i < places.size(); ++i) places[i] = static_cast<uint32_t>(i);
    if (!SortWithPlaces(corners, places, progress)) return;
    progress.Add(1);
    std::vector<EdgeKey> unique;
    mesh.simplices.resize(corners.size() / D);
    for (size_t i = 0; i < corners.size(); ++i) {
      if (i == 0 || corners[i] != corners[i - 1]) unique.push_back(corners[i]);
      mesh.simplices[places[i] / D][places[i] % D] = static_cast<uint32_t>(unique.size() - 1);
    }
    std::vector<EdgeKey>().swap(corners);
    std::vector<uint32_t>().swap(places);
    if (unique.size() > std::numeric_limits<uint32_t>::max()) {
      too_many = true;
      return;
    }

    // 3. A simplex made twice with opposite orientations (by two degenerate
    // elements folding onto each other) is a zero-volume fold: drop both.
    CancelFolds<D>(mesh.simplices);
    if (progress.Cancelled()) return;

    // 4. Positions (and normals) from the key alone.
    mesh.positions.resize(unique.size());
    if (options.normals) mesh.normals.resize(unique.size());
    tbb::parallel_for(size_t{0}, unique.size(), [&](size_t v) {
      const auto [u, w] = Keys::Split(unique[v]);
      auto pu = CoordsOf<int64_t>(grid.dims, u);
      const auto pw = CoordsOf<int64_t>(grid.dims, w);
      int axis = -1, differing = 0;
      for (int a = 0; a < D; ++a) {
        if (pu[a] != pw[a]) {
          axis = a;
          ++differing;
        }
      }
      int64_t i0 = u, i1 = w;
      std::array<int64_t, D> p0 = pu, p1 = pw;
      if (differing == 1 && pw[axis] - pu[axis] > 1) {
        // The first sign change on the grid line from u towards w.
        const bool first = plus(u);
        int64_t step = 0;
        while (step + 1 < pw[axis] - pu[axis] && plus(u + (step + 1) * strides[axis]) == first) ++step;
        i0 = u + step * strides[axis];
        i1 = i0 + strides[axis];
        p0[axis] = pu[axis] + step;
        p1 = p0;
        ++p1[axis];
      }
      const double t = EdgeInterpolant(value(i0), value(i1), isovalue);
      Point<D>& pos = mesh.positions[v];
      for (int a = 0; a < D; ++a) {
        pos[a] = static_cast<float>(static_cast<double>(p0[a]) + t * static_cast<double>(p1[a] - p0[a]));
      }
      if (options.normals) {
        mesh.normals[v] = BlendNormal<D>(Gradient<D>(value, grid.dims, strides, p0, i0),
                                         Gradient<D>(value, grid.dims, strides, p1, i1), t);
      }
    });
    progress.Add(1);
  };
  grid.Visit([&](const auto& samples) {
    if (grid.num_vertices() <= (int64_t{1} << 32)) {
      extract(samples, PackedKeys{});
    } else {
      extract(samples, PairKeys{});
    }
  });
  if (progress.Cancelled()) return absl::CancelledError("extraction cancelled");
  if (too_many) {
    return absl::ResourceExhaustedError("the isosurface has more than 2^32 - 1 vertices");
  }
  return mesh;
}

template absl::StatusOr<Mesh<3>> ExtractElements<3>(const Grid<3>&, const ValueOverlay&, const Elements<3>&, double,
                                                    const ElementExtractOptions&, const Monitor*);
template absl::StatusOr<Mesh<4>> ExtractElements<4>(const Grid<4>&, const ValueOverlay&, const Elements<4>&, double,
                                                    const ElementExtractOptions&, const Monitor*);

}  // namespace ariso
