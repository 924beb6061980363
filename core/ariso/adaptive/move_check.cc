#include "ariso/adaptive/move_check.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <numeric>
#include <span>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include "ariso/base/concatenate.h"
#include "ariso/base/cube.h"
#include "ariso/base/grid_index.h"
#include "ariso/base/iso_table.h"
#include "ariso/base/status_macros.h"
#include "ariso/base/vertex_set.h"

namespace ariso {
namespace {

// An edge key (extract_elements.cc): the grid vertices u < w of an element
// edge, in 8 bytes (elements name vertices by 32-bit slots, elements.h),
// ordered by u, then w.
struct Key {
  uint64_t bits;
  int64_t u() const { return static_cast<int64_t>(bits >> 32); }
  int64_t w() const { return static_cast<int64_t>(bits & 0xffffffffu); }
  auto operator<=>(const Key&) const = default;
};
Key MakeKey(uint32_t a, uint32_t b) { return {uint64_t{std::min(a, b)} << 32 | std::max(a, b)}; }

// Sorts `k` (n entries) and returns the parity of the permutation.
template <size_t N>
bool SortParity(std::array<Key, N>& k, int n) {
  bool odd = false;
  for (int a = 1; a < n; ++a) {
    for (int b = a; b > 0 && k[b] < k[b - 1]; --b) {
      std::swap(k[b - 1], k[b]);
      odd = !odd;
    }
  }
  return odd;
}

// Whether every grid vertex of a face lies on one border hyperplane of the
// grid (then the face may be in one simplex only).
template <int D>
bool OnGridBorder(const std::array<int64_t, D>& dims, const std::array<Key, D - 1>& face) {
  for (int a = 0; a < D; ++a) {
    for (const int64_t end : {int64_t{0}, dims[a] - 1}) {
      bool all = true;
      for (const Key& k : face)
        all &= CoordsOf<int64_t>(dims, k.u())[a] == end && CoordsOf<int64_t>(dims, k.w())[a] == end;
      if (all) return true;
    }
  }
  return false;
}

// A patch simplex as the edge keys of its vertices, sorted, with its
// orientation relative to that order, and the element that made it: 32
// bytes in 3D, 40 in 4D.
template <int D>
struct KeyedSimplex {
  std::array<Key, D> sorted;
  int32_t element;
  bool odd;
};
// A face of one, with the orientation it induces: 24 bytes in 3D, 32 in 4D.
template <int D>
struct KeyedFace {
  std::array<Key, D - 1> sorted;
  int32_t element;
  int8_t sign;
};

// Simplex s of `patch` in the element with corners `e`, as extraction welds
// it; false when two of its vertices weld into one (extraction drops it).
template <int D>
bool PatchSimplex(const ElementCorners<D>& e, const IsoPatch<D>& patch, uint32_t s, int32_t element,
                  KeyedSimplex<D>& out) {
  for (int j = 0; j < D; ++j) {
    const CubeEdge& edge = CubeEdges<D>()[patch.simplex(s)[j]];
    out.sorted[static_cast<size_t>(j)] = MakeKey(e[edge.lo], e[edge.hi]);
  }
  out.odd = SortParity(out.sorted, D);
  out.element = element;
  for (int j = 1; j < D; ++j) {
    if (out.sorted[static_cast<size_t>(j)] == out.sorted[static_cast<size_t>(j - 1)]) return false;
  }
  return true;
}

// Calls emit(face) for the faces that `keep` accepts of the simplices left
// after folds cancel in pairs, as extraction cancels them
// (extract_elements.cc): of each set of equal simplices (`simplices` sorted
// by keys) |even - odd| of the majority orientation stay.
template <int D, class Keep, class Emit>
void FacesAfterFolds(std::span<const KeyedSimplex<D>> simplices, const Keep& keep, Emit&& emit) {
  for (size_t i = 0; i < simplices.size();) {
    size_t j = i;
    int net = 0;
    for (; j < simplices.size() && simplices[j].sorted == simplices[i].sorted; ++j) net += simplices[j].odd ? -1 : 1;
    for (size_t k = i; k < j && net != 0; ++k) {
      if (simplices[k].odd != (net < 0)) continue;
      net += simplices[k].odd ? 1 : -1;
      for (int f = 0; f < D; ++f) {
        KeyedFace<D> face;
        for (int a = 0, b = 0; a < D; ++a) {
          if (a != f) face.sorted[static_cast<size_t>(b++)] = simplices[k].sorted[static_cast<size_t>(a)];
        }
        if (!keep(face.sorted)) continue;
        face.element = simplices[k].element;
        // The face opposite vertex f has orientation (-1)^f; its keys stay sorted.
        face.sign = static_cast<int8_t>(((f & 1) != 0) != simplices[k].odd ? -1 : 1);
        emit(face);
      }
    }
    i = j;
  }
}

// Over `faces` sorted by keys, calls bad(first, last) for each run of equal
// faces that is neither in two simplices of opposite orientations nor in one
// on the grid border, until bad returns false; true when there was none.
template <int D, class Bad>
bool AllFacesManifold(const std::array<int64_t, D>& dims, const std::vector<KeyedFace<D>>& faces, const Bad& bad) {
  bool all = true;
  for (size_t i = 0; i < faces.size();) {
    size_t j = i;
    int sum = 0;
    for (; j < faces.size() && faces[j].sorted == faces[i].sorted; ++j) sum += faces[j].sign;
    const size_t count = j - i;
    if (!(count == 2 && sum == 0) && !(count == 1 && OnGridBorder<D>(dims, faces[i].sorted))) {
      all = false;
      if (!bad(i, j)) return false;
    }
    i = j;
  }
  return all;
}

// The corners of the elements `ids`.
template <int D>
VertexSet CornersOf(int64_t vertices, const Elements<D>& elements, const std::vector<int32_t>& ids) {
  VertexSet corners(vertices);
  for (int32_t id : ids) {
    for (int64_t v : elements.corners[static_cast<size_t>(id)]) corners.Insert(v);
  }
  return corners;
}

// Of each vertex of `marked` (by its rank), the elements having it as a
// corner, among those with D distinct corners marked (the others share
// fewer than D corners with any element whose corners are all marked), in
// no particular order: 4 bytes per such corner and per marked vertex.
// Counted, then filled, in parallel.
class Incidences {
 public:
  template <int D>
  Incidences(const Elements<D>& elements, const VertexSet& marked, int64_t vertices) : marked_(marked) {
    const auto each = [&](size_t k, auto&& f) {
      const ElementCorners<D>& e = elements.corners[k];
      if (DistinctCornersIn<D>(e, marked) < D) return;
      for (size_t i = 0; i < e.size(); ++i) {
        if (marked.Contains(e[i]) && std::find(e.begin(), e.begin() + static_cast<std::ptrdiff_t>(i), e[i]) ==
                                         e.begin() + static_cast<std::ptrdiff_t>(i))
          f(marked.Rank(e[i]));
      }
    };
    std::vector<std::atomic<uint32_t>> cursor(static_cast<size_t>(marked.Rank(vertices)) + 1);
    const size_t n = elements.corners.size();
    tbb::parallel_for(size_t{0}, n, [&](size_t k) {
      each(k, [&](int64_t r) { cursor[static_cast<size_t>(r) + 1].fetch_add(1, std::memory_order_relaxed); });
    });
    offsets_.resize(cursor.size());
    uint32_t total = 0;
    for (size_t r = 0; r < cursor.size(); ++r) {
      total += cursor[r].load(std::memory_order_relaxed);
      offsets_[r] = total;
      cursor[r].store(total, std::memory_order_relaxed);
    }
    elements_.resize(total);
    tbb::parallel_for(size_t{0}, n, [&](size_t k) {
      each(k, [&](int64_t r) {
        elements_[cursor[static_cast<size_t>(r)].fetch_add(1, std::memory_order_relaxed)] = static_cast<int32_t>(k);
      });
    });
  }
  // The elements at marked vertex v.
  std::span<const int32_t> At(int64_t v) const {
    const auto r = static_cast<size_t>(marked_.Rank(v));
    return {elements_.data() + offsets_[r], offsets_[r + 1] - offsets_[r]};
  }

 private:
  const VertexSet& marked_;
  std::vector<uint32_t> offsets_;
  std::vector<int32_t> elements_;
};

template <int D, class Samples>
class ElementChecker {
 public:
  ElementChecker(const Grid<D>& grid, const Samples& samples, const ValueOverlay& overlay, const Band& band,
                 const Elements<D>& elements, const Incidences& incidences)
      : grid_(grid), samples_(samples), overlay_(overlay), band_(band), elements_(elements), incidences_(incidences) {}

  bool Passes(int32_t id) {
    corners_ = elements_.corners[static_cast<size_t>(id)];
    std::sort(corners_.begin(), corners_.end());
    distinct_ = static_cast<int>(std::unique(corners_.begin(), corners_.end()) - corners_.begin());
    if (distinct_ < D) return true;  // spans no face
    std::fill(corners_.begin() + distinct_, corners_.end(), corners_[0]);
    // The elements sharing at least D corners with E (E among them).
    around_.clear();
    for (int i = 0; i < distinct_; ++i) {
      const std::span<const int32_t> at = incidences_.At(corners_[static_cast<size_t>(i)]);
      around_.insert(around_.end(), at.begin(), at.end());
    }
    std::sort(around_.begin(), around_.end());
    size_t kept = 0;
    for (size_t i = 0; i < around_.size();) {
      size_t j = i;
      while (j < around_.size() && around_[j] == around_[i]) ++j;
      if (j - i >= static_cast<size_t>(D)) around_[kept++] = around_[i];
      i = j;
    }
    around_.resize(kept);
    // Their corners' values and which corners are E's, then the isovalues
    // where a label around E changes (those of E's corners once).
    near_.resize(around_.size());
    thresholds_.assign(1, band_.lo);
    const auto threshold = [&](double value) {
      if (value > band_.lo && value <= band_.hi) thresholds_.push_back(value);
    };
    for (int i = 0; i < distinct_; ++i) threshold(overlay_.Value(samples_, corners_[static_cast<size_t>(i)]));
    for (size_t i = 0; i < around_.size(); ++i) {
      Near& x = near_[i];
      x.corners = &elements_.corners[static_cast<size_t>(around_[i])];
      x.inside = 0;
      for (int c = 0; c < (1 << D); ++c) {
        const int64_t v = (*x.corners)[static_cast<size_t>(c)];
        x.value[static_cast<size_t>(c)] = overlay_.Value(samples_, v);
        if (InCorners(v)) {
          x.inside |= 1u << c;
        } else {
          threshold(x.value[static_cast<size_t>(c)]);
        }
      }
    }
    std::sort(thresholds_.begin(), thresholds_.end());
    thresholds_.erase(std::unique(thresholds_.begin(), thresholds_.end()), thresholds_.end());
    for (Near& x : near_) x.labels = ~0u;  // none yet
    for (double t : thresholds_) {
      if (!PassesAt(t)) return false;
    }
    return true;
  }

 private:
  using Simplex = KeyedSimplex<D>;
  using Face = KeyedFace<D>;
  struct Near {
    const ElementCorners<D>* corners;
    std::array<double, (1 << D)> value;
    uint32_t inside;                 // bit c: corner c is one of E's
    uint32_t labels;                 // at the last threshold
    std::vector<Simplex> simplices;  // then: those with a face on E's corners
  };

  // Compared with all 2^D slots at once, no branch (faster than a binary
  // search of the few distinct ones).
  bool InCorners(int64_t v) const {
    bool in = false;
    for (int64_t u : corners_) in |= u == v;
    return in;
  }

  // The simplices of x's patch at `labels` with a face on E's corners: D - 1
  // of their vertices on edges between E's corners.
  static void NearSimplices(Near& x, uint32_t labels) {
    x.labels = labels;
    x.simplices.clear();
    const IsoPatch<D> patch = LookupPatch<D>(labels);
    for (uint32_t s = 0; s < patch.size; ++s) {
      int inside = 0;
      for (int j = 0; j < D; ++j) {
        const CubeEdge& edge = CubeEdges<D>()[patch.simplex(s)[j]];
        inside += (x.inside >> edge.lo & x.inside >> edge.hi & 1) != 0;
      }
      if (inside < D - 1) continue;
      Simplex simplex;
      if (PatchSimplex<D>(*x.corners, patch, s, -1, simplex)) x.simplices.push_back(simplex);
    }
  }

  bool PassesAt(double t) {
    // Between thresholds only some elements change; the faces are counted
    // again only when the simplices on E's corners of one of them changed.
    bool changed = false;
    for (Near& x : near_) {
      uint32_t labels = 0;
      for (int c = 0; c < (1 << D); ++c) labels |= static_cast<uint32_t>(x.value[static_cast<size_t>(c)] > t) << c;
      if (labels == x.labels) continue;
      const bool first = x.labels == ~0u;
      previous_.swap(x.simplices);
      NearSimplices(x, labels);
      changed |= first || previous_.size() != x.simplices.size() ||
                 !std::equal(previous_.begin(), previous_.end(), x.simplices.begin(),
                             [](const Simplex& a, const Simplex& b) { return a.sorted == b.sorted && a.odd == b.odd; });
    }
    if (!changed) return true;
    simplices_.clear();
    for (const Near& x : near_) simplices_.insert(simplices_.end(), x.simplices.begin(), x.simplices.end());
    std::sort(simplices_.begin(), simplices_.end(),
              [](const Simplex& a, const Simplex& b) { return a.sorted < b.sorted; });
    faces_.clear();
    // The faces whose grid vertices are all corners of E.
    FacesAfterFolds<D>(
        std::span<const Simplex>(simplices_),
        [&](const std::array<Key, D - 1>& face) {
          for (const Key& k : face) {
            if (!InCorners(k.u()) || !InCorners(k.w())) return false;
          }
          return true;
        },
        [&](const Face& face) { faces_.push_back(face); });
    std::sort(faces_.begin(), faces_.end(), [](const Face& a, const Face& b) { return a.sorted < b.sorted; });
    return AllFacesManifold<D>(grid_.dims, faces_, [](size_t, size_t) { return false; });
  }

  const Grid<D>& grid_;
  const Samples& samples_;
  const ValueOverlay& overlay_;
  const Band& band_;
  const Elements<D>& elements_;
  const Incidences& incidences_;
  ElementCorners<D> corners_;  // E's distinct corners, sorted, then repeats of the first
  int distinct_ = 0;
  std::vector<int32_t> around_;
  std::vector<Near> near_;
  std::vector<double> thresholds_;
  std::vector<Simplex> simplices_, previous_;
  std::vector<Face> faces_;
};

// One threshold: every element's simplices once, faces counted over all of
// them (as the mesh check does), and the checked elements on a bad face.
template <int D>
std::vector<int32_t> FailingElementsAt(const Grid<D>& grid, const ValueOverlay& overlay, double threshold,
                                       const Elements<D>& elements, const std::vector<int32_t>& check,
                                       std::span<const int64_t> order, const Monitor* monitor) {
  using Simplex = KeyedSimplex<D>;
  using Face = KeyedFace<D>;
  // A face of a checked element spans at least D of its corners, so only
  // elements with D corners among the checked ones' can share it.
  const VertexSet marked = CornersOf(grid.num_vertices(), elements, check);
  const size_t n = elements.corners.size();
  constexpr size_t kChunk = 1 << 14;
  std::vector<std::vector<Simplex>> parts((n + kChunk - 1) / kChunk);
  grid.Visit([&](const auto& samples) {
    tbb::parallel_for(size_t{0}, parts.size(), [&](size_t p) {
      if (IsCancelled(monitor)) return;
      for (size_t k = p * kChunk; k < std::min(n, (p + 1) * kChunk); ++k) {
        const ElementCorners<D>& e = elements.corners[k];
        if (DistinctCornersIn<D>(e, marked) < D) continue;
        uint32_t labels = 0;
        for (int c = 0; c < (1 << D); ++c) {
          labels |= static_cast<uint32_t>(overlay.Value(samples, e[static_cast<size_t>(c)]) > threshold) << c;
        }
        const IsoPatch<D> patch = LookupPatch<D>(labels);
        for (uint32_t s = 0; s < patch.size; ++s) {
          Simplex simplex;
          if (!PatchSimplex<D>(e, patch, s, static_cast<int32_t>(k), simplex)) continue;
          // A face kept below needs D - 1 vertices on checked corners.
          int on_marked = 0;
          for (const Key& key : simplex.sorted) on_marked += marked.Contains(key.u()) && marked.Contains(key.w());
          if (on_marked >= D - 1) parts[p].push_back(simplex);
        }
      }
    });
  });
  if (IsCancelled(monitor)) return {};
  std::vector<Simplex> simplices = Concatenate(parts);
  tbb::parallel_sort(simplices.begin(), simplices.end(), [&](const Simplex& a, const Simplex& b) {
    return a.sorted != b.sorted ? a.sorted < b.sorted
                                : order[static_cast<size_t>(a.element)] < order[static_cast<size_t>(b.element)];
  });
  // Only faces on checked corners can hold a checked element's face. In
  // parallel over chunks of the simplices that start where a run of equal
  // ones does: counted, then written in place (the faces of one pass, in
  // one array of their size: faces are what a slab's check peaks with).
  constexpr size_t kRun = size_t{1} << 16;
  const auto run_start = [&](size_t i) {
    i = std::min(i, simplices.size());
    while (i > 0 && i < simplices.size() && simplices[i].sorted == simplices[i - 1].sorted) ++i;
    return i;
  };
  const auto keep = [&](const std::array<Key, D - 1>& face) {
    for (const Key& k : face) {
      if (!marked.Contains(k.u()) || !marked.Contains(k.w())) return false;
    }
    return true;
  };
  const auto chunk = [&](size_t p) {
    const size_t first = run_start(p * kRun);
    return std::span<const Simplex>(simplices).subspan(first, run_start((p + 1) * kRun) - first);
  };
  std::vector<size_t> offsets((simplices.size() + kRun - 1) / kRun + 1, 0);
  tbb::parallel_for(size_t{0}, offsets.size() - 1,
                    [&](size_t p) { FacesAfterFolds<D>(chunk(p), keep, [&](const Face&) { ++offsets[p + 1]; }); });
  std::partial_sum(offsets.begin(), offsets.end(), offsets.begin());
  std::vector<Face> faces(offsets.back());
  tbb::parallel_for(size_t{0}, offsets.size() - 1, [&](size_t p) {
    size_t at = offsets[p];
    FacesAfterFolds<D>(chunk(p), keep, [&](const Face& face) { faces[at++] = face; });
  });
  std::vector<Simplex>().swap(simplices);
  tbb::parallel_sort(faces.begin(), faces.end(), [](const Face& a, const Face& b) { return a.sorted < b.sorted; });
  std::vector<int32_t> bad;
  AllFacesManifold<D>(grid.dims, faces, [&](size_t first, size_t last) {
    for (size_t k = first; k < last; ++k) bad.push_back(faces[k].element);
    return true;
  });
  std::sort(bad.begin(), bad.end());
  std::vector<int32_t> out;
  std::set_intersection(bad.begin(), bad.end(), check.begin(), check.end(), std::back_inserter(out));
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

}  // namespace

template <int D>
absl::StatusOr<std::vector<int32_t>> FailingElements(const Grid<D>& grid, const ValueOverlay& overlay, const Band& band,
                                                     const Elements<D>& elements,
                                                     const std::vector<int32_t>& all_checks,
                                                     std::span<const int64_t> order, const Monitor* monitor) {
  // An element with every corner above hi, or every one at or below lo,
  // spans no face at any isovalue (a face's vertices pair a + corner with
  // a - one): it passes.
  std::vector<int32_t> check;
  grid.Visit([&](const auto& samples) {
    for (int32_t id : all_checks) {
      int above_lo = 0, above_hi = 0;
      for (int64_t v : elements.corners[static_cast<size_t>(id)]) {
        const double value = overlay.Value(samples, v);
        above_lo += value > band.lo;
        above_hi += value > band.hi;
      }
      if (above_lo != 0 && above_hi != (1 << D)) check.push_back(id);
    }
  });
  if (check.empty()) return std::vector<int32_t>{};
  if (band.single()) {
    std::sort(check.begin(), check.end());
    std::vector<int32_t> out = FailingElementsAt(grid, overlay, band.lo, elements, check, order, monitor);
    ARISO_RETURN_IF_ERROR(CheckCancelled(monitor, "the move check"));
    return out;
  }
  // The corners of the checked elements, and the elements at each.
  VertexSet marked = CornersOf(grid.num_vertices(), elements, check);
  marked.Index();
  const Incidences incidences(elements, marked, grid.num_vertices());

  std::vector<uint8_t> failed(check.size(), 0);
  std::atomic<bool> stop = false;
  grid.Visit([&](const auto& samples) {
    tbb::parallel_for(tbb::blocked_range<size_t>(0, check.size(), 256), [&](const tbb::blocked_range<size_t>& r) {
      if (stop.load(std::memory_order_relaxed)) return;
      if (IsCancelled(monitor)) {
        stop = true;
        return;
      }
      ElementChecker<D, std::decay_t<decltype(samples)>> checker(grid, samples, overlay, band, elements, incidences);
      for (size_t k = r.begin(); k < r.end(); ++k) failed[k] = !checker.Passes(check[k]);
    });
  });
  std::vector<int32_t> out;
  for (size_t k = 0; k < check.size(); ++k) {
    if (failed[k]) out.push_back(check[k]);
  }
  ARISO_RETURN_IF_ERROR(CheckCancelled(monitor, "the move check"));
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

template absl::StatusOr<std::vector<int32_t>> FailingElements<3>(const Grid<3>&, const ValueOverlay&, const Band&,
                                                                 const Elements<3>&, const std::vector<int32_t>&,
                                                                 std::span<const int64_t>, const Monitor*);
template absl::StatusOr<std::vector<int32_t>> FailingElements<4>(const Grid<4>&, const ValueOverlay&, const Band&,
                                                                 const Elements<4>&, const std::vector<int32_t>&,
                                                                 std::span<const int64_t>, const Monitor*);

}  // namespace ariso
