#include "ariso/move_check.h"

#include <algorithm>
#include <array>
#include <atomic>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include "ariso/cube.h"
#include "ariso/iso_table.h"

namespace ariso {
namespace {

// An edge key (extract_elements.cc): the grid vertices u < w of an element edge.
struct Key {
  int64_t u, w;
  auto operator<=>(const Key&) const = default;
};
Key MakeKey(int64_t a, int64_t b) { return {std::min(a, b), std::max(a, b)}; }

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
      for (const Key& k : face) all &= IndexCoords<D>(dims, k.u)[a] == end && IndexCoords<D>(dims, k.w)[a] == end;
      if (all) return true;
    }
  }
  return false;
}

template <int D, class Samples>
class ElementChecker {
 public:
  ElementChecker(const Grid<D>& grid, const Samples& samples, const ValueOverlay& overlay, const Band& band,
                 const Elements<D>& elements, const std::vector<std::pair<int64_t, int32_t>>& incidences)
      : grid_(grid), samples_(samples), overlay_(overlay), band_(band), elements_(elements), incidences_(incidences) {}

  bool Passes(int32_t id) {
    const ElementCorners<D>& e = elements_.corners[static_cast<size_t>(id)];
    corners_.assign(e.begin(), e.end());
    std::sort(corners_.begin(), corners_.end());
    corners_.erase(std::unique(corners_.begin(), corners_.end()), corners_.end());
    if (corners_.size() < static_cast<size_t>(D)) return true;  // spans no face
    // The elements sharing at least D corners with E (E among them).
    around_.clear();
    for (int64_t v : corners_) {
      auto it = std::lower_bound(incidences_.begin(), incidences_.end(), std::make_pair(v, int32_t{-1}));
      for (; it != incidences_.end() && it->first == v; ++it) around_.push_back(it->second);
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
    // where a label around E changes.
    near_.resize(around_.size());
    thresholds_.assign(1, band_.lo);
    for (size_t i = 0; i < around_.size(); ++i) {
      Near& x = near_[i];
      x.corners = &elements_.corners[static_cast<size_t>(around_[i])];
      x.inside = 0;
      for (int c = 0; c < (1 << D); ++c) {
        const int64_t v = (*x.corners)[static_cast<size_t>(c)];
        x.value[static_cast<size_t>(c)] = overlay_.Value(samples_, v);
        if (InCorners(v)) x.inside |= 1u << c;
        const double value = x.value[static_cast<size_t>(c)];
        if (value > band_.lo && value <= band_.hi) thresholds_.push_back(value);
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
  struct Simplex {
    std::array<Key, D> sorted;
    bool odd;  // orientation relative to `sorted`
  };
  struct Face {
    std::array<Key, D - 1> sorted;
    int sign;
    bool operator<(const Face& o) const { return sorted < o.sorted; }
  };
  struct Near {
    const ElementCorners<D>* corners;
    std::array<double, (1 << D)> value;
    uint32_t inside;  // bit c: corner c is one of E's
    uint32_t labels;  // at the last threshold
    std::vector<Simplex> simplices;  // then: those with a face on E's corners
  };

  bool InCorners(int64_t v) const { return std::binary_search(corners_.begin(), corners_.end(), v); }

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
      for (int j = 0; j < D; ++j) {
        const CubeEdge& edge = CubeEdges<D>()[patch.simplex(s)[j]];
        simplex.sorted[static_cast<size_t>(j)] = MakeKey((*x.corners)[edge.lo], (*x.corners)[edge.hi]);
      }
      simplex.odd = SortParity(simplex.sorted, D);
      bool degenerate = false;
      for (int j = 1; j < D; ++j) degenerate |= simplex.sorted[j] == simplex.sorted[j - 1];
      if (!degenerate) x.simplices.push_back(simplex);
    }
  }

  bool PassesAt(double t) {
    // Between thresholds only some elements change; the faces are counted
    // again only when one of them had or has a simplex on E's corners.
    bool changed = false;
    for (Near& x : near_) {
      uint32_t labels = 0;
      for (int c = 0; c < (1 << D); ++c) labels |= static_cast<uint32_t>(x.value[static_cast<size_t>(c)] > t) << c;
      if (labels == x.labels) continue;
      const bool had = !x.simplices.empty() || x.labels == ~0u;
      NearSimplices(x, labels);
      changed |= had || !x.simplices.empty();
    }
    if (!changed) return true;
    simplices_.clear();
    for (const Near& x : near_) simplices_.insert(simplices_.end(), x.simplices.begin(), x.simplices.end());
    // Folds cancel in pairs (extract_elements.cc).
    std::sort(simplices_.begin(), simplices_.end(),
              [](const Simplex& a, const Simplex& b) { return a.sorted < b.sorted; });
    faces_.clear();
    for (size_t i = 0; i < simplices_.size();) {
      size_t j = i;
      int even = 0, odd = 0;
      for (; j < simplices_.size() && simplices_[j].sorted == simplices_[i].sorted; ++j) (simplices_[j].odd ? odd : even)++;
      const int net = even - odd;  // what is left after cancelling: |net| copies of one orientation
      for (int copy = 0; copy < std::abs(net); ++copy) AddFaces(simplices_[i].sorted, net < 0);
      i = j;
    }
    std::sort(faces_.begin(), faces_.end());
    for (size_t i = 0; i < faces_.size();) {
      size_t j = i;
      int sum = 0;
      for (; j < faces_.size() && faces_[j].sorted == faces_[i].sorted; ++j) sum += faces_[j].sign;
      const size_t count = j - i;
      if (!(count == 2 && sum == 0) && !(count == 1 && OnGridBorder<D>(grid_.dims, faces_[i].sorted))) return false;
      i = j;
    }
    return true;
  }

  // The faces of a simplex (keys sorted, orientation `odd` relative to that
  // order) whose grid vertices are all corners of E, with induced signs.
  void AddFaces(const std::array<Key, D>& sorted, bool odd) {
    for (int i = 0; i < D; ++i) {
      Face f;
      bool inside = true;
      for (int j = 0, k = 0; j < D; ++j) {
        if (j == i) continue;
        f.sorted[static_cast<size_t>(k++)] = sorted[static_cast<size_t>(j)];
        inside &= InCorners(sorted[static_cast<size_t>(j)].u) && InCorners(sorted[static_cast<size_t>(j)].w);
      }
      if (!inside) continue;
      // The face opposite vertex i has orientation (-1)^i; its keys stay sorted.
      f.sign = ((i & 1) != 0) != odd ? -1 : 1;
      faces_.push_back(f);
    }
  }

  const Grid<D>& grid_;
  const Samples& samples_;
  const ValueOverlay& overlay_;
  const Band& band_;
  const Elements<D>& elements_;
  const std::vector<std::pair<int64_t, int32_t>>& incidences_;
  std::vector<int64_t> corners_;
  std::vector<int32_t> around_;
  std::vector<Near> near_;
  std::vector<double> thresholds_;
  std::vector<Simplex> simplices_;
  std::vector<Face> faces_;
};

// One threshold: every element's simplices once, faces counted over all of
// them (as the mesh check does), and the checked elements on a bad face.
template <int D>
std::vector<int32_t> FailingElementsAt(const Grid<D>& grid, const ValueOverlay& overlay, double threshold,
                                       const Elements<D>& elements, const std::vector<int32_t>& check,
                                       const Monitor* monitor) {
  struct Simplex {
    std::array<Key, D> sorted;
    int32_t element;
    bool odd;
  };
  const size_t n = elements.corners.size();
  constexpr size_t kChunk = 1 << 14;
  std::vector<std::vector<Simplex>> parts((n + kChunk - 1) / kChunk);
  grid.Visit([&](const auto& samples) {
    tbb::parallel_for(size_t{0}, parts.size(), [&](size_t p) {
      if (IsCancelled(monitor)) return;
      for (size_t k = p * kChunk; k < std::min(n, (p + 1) * kChunk); ++k) {
        const ElementCorners<D>& e = elements.corners[k];
        uint32_t labels = 0;
        for (int c = 0; c < (1 << D); ++c) {
          labels |= static_cast<uint32_t>(overlay.Value(samples, e[static_cast<size_t>(c)]) > threshold) << c;
        }
        const IsoPatch<D> patch = LookupPatch<D>(labels);
        for (uint32_t s = 0; s < patch.size; ++s) {
          Simplex simplex;
          for (int j = 0; j < D; ++j) {
            const CubeEdge& edge = CubeEdges<D>()[patch.simplex(s)[j]];
            simplex.sorted[static_cast<size_t>(j)] = MakeKey(e[edge.lo], e[edge.hi]);
          }
          simplex.odd = SortParity(simplex.sorted, D);
          simplex.element = static_cast<int32_t>(k);
          bool degenerate = false;
          for (int j = 1; j < D; ++j) degenerate |= simplex.sorted[j] == simplex.sorted[j - 1];
          if (!degenerate) parts[p].push_back(simplex);
        }
      }
    });
  });
  if (IsCancelled(monitor)) return {};
  std::vector<Simplex> simplices;
  for (auto& p : parts) {
    simplices.insert(simplices.end(), p.begin(), p.end());
    std::vector<Simplex>().swap(p);
  }
  tbb::parallel_sort(simplices.begin(), simplices.end(), [](const Simplex& a, const Simplex& b) {
    return a.sorted != b.sorted ? a.sorted < b.sorted : a.element < b.element;
  });
  struct Face {
    std::array<Key, D - 1> sorted;
    int32_t element;
    int8_t sign;
  };
  std::vector<Face> faces;
  for (size_t i = 0; i < simplices.size();) {
    size_t j = i;
    int net = 0;
    for (; j < simplices.size() && simplices[j].sorted == simplices[i].sorted; ++j) net += simplices[j].odd ? -1 : 1;
    // Folds cancel in pairs (extract_elements.cc); what is left is |net|
    // copies of one orientation, from the elements that made them.
    for (size_t k = i; k < j; ++k) {
      const bool keep = (net > 0 && !simplices[k].odd) || (net < 0 && simplices[k].odd);
      if (!keep) continue;
      if (net > 0) --net; else ++net;
      for (int f = 0; f < D; ++f) {
        Face face;
        for (int a = 0, b = 0; a < D; ++a) {
          if (a != f) face.sorted[static_cast<size_t>(b++)] = simplices[k].sorted[static_cast<size_t>(a)];
        }
        face.element = simplices[k].element;
        face.sign = static_cast<int8_t>(((f & 1) != 0) != simplices[k].odd ? -1 : 1);
        faces.push_back(face);
      }
    }
    i = j;
  }
  std::vector<Simplex>().swap(simplices);
  tbb::parallel_sort(faces.begin(), faces.end(), [](const Face& a, const Face& b) { return a.sorted < b.sorted; });
  std::vector<int32_t> bad;
  for (size_t i = 0; i < faces.size();) {
    size_t j = i;
    int sum = 0;
    for (; j < faces.size() && faces[j].sorted == faces[i].sorted; ++j) sum += faces[j].sign;
    const size_t count = j - i;
    if (!(count == 2 && sum == 0) && !(count == 1 && OnGridBorder<D>(grid.dims, faces[i].sorted))) {
      for (size_t k = i; k < j; ++k) bad.push_back(faces[k].element);
    }
    i = j;
  }
  std::sort(bad.begin(), bad.end());
  std::vector<int32_t> out;
  std::set_intersection(bad.begin(), bad.end(), check.begin(), check.end(), std::back_inserter(out));
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

}  // namespace

template <int D>
std::vector<int32_t> FailingElements(const Grid<D>& grid, const ValueOverlay& overlay, const Band& band,
                                     const Elements<D>& elements, const std::vector<int32_t>& check,
                                     const Monitor* monitor) {
  if (check.empty()) return {};
  if (band.single()) {
    std::vector<int32_t> sorted = check;
    std::sort(sorted.begin(), sorted.end());
    return FailingElementsAt(grid, overlay, band.lo, elements, sorted, monitor);
  }
  // The corners of the checked elements, and every (corner, element) pair
  // among them, sorted.
  std::vector<uint64_t> marked(static_cast<size_t>(grid.num_vertices() / 64 + 1), 0);
  for (int32_t id : check) {
    for (int64_t v : elements.corners[static_cast<size_t>(id)]) marked[static_cast<size_t>(v >> 6)] |= uint64_t{1} << (v & 63);
  }
  const auto is_marked = [&](int64_t v) { return (marked[static_cast<size_t>(v >> 6)] >> (v & 63) & 1) != 0; };
  const size_t n = elements.corners.size();
  constexpr size_t kChunk = 1 << 14;
  std::vector<std::vector<std::pair<int64_t, int32_t>>> parts((n + kChunk - 1) / kChunk);
  tbb::parallel_for(size_t{0}, parts.size(), [&](size_t p) {
    for (size_t k = p * kChunk; k < std::min(n, (p + 1) * kChunk); ++k) {
      ElementCorners<D> c = elements.corners[k];
      std::sort(c.begin(), c.end());
      for (size_t i = 0; i < c.size(); ++i) {
        if ((i == 0 || c[i] != c[i - 1]) && is_marked(c[i])) parts[p].emplace_back(c[i], static_cast<int32_t>(k));
      }
    }
  });
  std::vector<std::pair<int64_t, int32_t>> incidences;
  for (auto& p : parts) incidences.insert(incidences.end(), p.begin(), p.end());
  tbb::parallel_sort(incidences.begin(), incidences.end());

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
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

template std::vector<int32_t> FailingElements<3>(const Grid<3>&, const ValueOverlay&, const Band&, const Elements<3>&,
                                                 const std::vector<int32_t>&, const Monitor*);
template std::vector<int32_t> FailingElements<4>(const Grid<4>&, const ValueOverlay&, const Band&, const Elements<4>&,
                                                 const std::vector<int32_t>&, const Monitor*);

}  // namespace ariso
