#include "ariso/analysis/mesh_check.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <bit>
#include <functional>
#include <memory>
#include <new>
#include <numeric>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "tbb/blocked_range.h"
#include "tbb/parallel_for.h"
#include "tbb/parallel_reduce.h"

namespace ariso {
namespace {

constexpr size_t kSimplexGrain = size_t{1} << 14;
constexpr size_t kVertexGrain = size_t{1} << 13;
// FaceEntry::tag of a face that came from a degenerate simplex: it exists in
// the complex but has no orientation and no incidence.
constexpr uint32_t kUnoriented = 2;

template <class T>
std::atomic_ref<T> Atomic(T& x) {
  return std::atomic_ref<T>(x);
}

template <int D>
bool IsValid(const Simplex<D>& s, uint64_t num_positions) {
  for (uint32_t v : s) {
    if (v >= num_positions) return false;
  }
  return true;
}

template <int D>
bool IsDegenerate(const Simplex<D>& s) {
  for (int i = 0; i < D; ++i) {
    for (int j = i + 1; j < D; ++j) {
      if (s[i] == s[j]) return true;
    }
  }
  return false;
}

// Sorts a few ids ascending; returns the parity of the permutation applied
// (true = odd).
template <size_t N>
bool SortWithParity(std::array<uint32_t, N>& a) {
  bool odd = false;
  for (size_t i = 1; i < N; ++i) {
    for (size_t j = i; j > 0 && a[j - 1] > a[j]; --j) {
      std::swap(a[j - 1], a[j]);
      odd = !odd;
    }
  }
  return odd;
}

// Concurrent union-find over vertex ids. A root is only ever linked under a
// smaller id, so parent[x] <= x, there are no cycles, and once all unions are
// done each root is the smallest vertex of its component whatever the order
// the unions ran in. Relaxed atomics suffice: every update is a CAS on one
// word that moves a pointer to an ancestor, and the parallel_for join
// publishes the final state.
class ConcurrentUnionFind {
 public:
  explicit ConcurrentUnionFind(std::vector<uint32_t>& parent) : parent_(parent) {}

  uint32_t Find(uint32_t x) const {
    for (;;) {
      uint32_t p = Atomic(parent_[x]).load(std::memory_order_relaxed);
      if (p == x) return x;
      const uint32_t g = Atomic(parent_[p]).load(std::memory_order_relaxed);
      if (g == p) return p;
      Atomic(parent_[x]).compare_exchange_weak(p, g, std::memory_order_relaxed);  // path halving
      x = g;
    }
  }

  void Unite(uint32_t a, uint32_t b) const {
    for (;;) {
      a = Find(a);
      b = Find(b);
      if (a == b) return;
      if (a < b) std::swap(a, b);
      uint32_t expected = a;
      if (Atomic(parent_[a]).compare_exchange_strong(expected, b, std::memory_order_relaxed)) return;
    }
  }

 private:
  std::vector<uint32_t>& parent_;
};

// One occurrence of a K-vertex face, stored in the bucket of its smallest
// vertex: the other K - 1 vertices ascending, and its induced orientation
// (0 or 1) or kUnoriented.
template <int K>
struct FaceEntry {
  std::array<uint32_t, K - 1> rest;
  uint32_t tag;
  auto operator<=>(const FaceEntry&) const = default;
};

// Number of set bits of 0 .. 15 (subsets of a simplex's <= 4 vertices).
constexpr std::array<int, 16> kBitCount = [] {
  std::array<int, 16> c{};
  for (unsigned m = 0; m < 16; ++m) c[m] = std::popcount(m);
  return c;
}();

template <int K>
bool SameRest(const FaceEntry<K>& a, const FaceEntry<K>& b) {
  for (int k = 0; k < K - 1; ++k) {
    if (a.rest[k] != b.rest[k]) return false;
  }
  return true;
}

// Calls emit(smallest_vertex, entry) for every K-vertex face of `s`. With
// K == D - 1 and a non-degenerate simplex these are its codimension-1 faces
// with their induced orientations; otherwise all K-subsets of its distinct
// vertices, unoriented.
template <int D, int K, class Emit>
void ForEachFace(const Simplex<D>& s, bool degenerate, Emit&& emit) {
  static_assert(K >= 2 && K <= D);
  if constexpr (K == D - 1) {
    if (!degenerate) {
      for (int i = 0; i < D; ++i) {
        std::array<uint32_t, D - 1> f;
        for (int j = 0, k = 0; j < D; ++j) {
          if (j != i) f[k++] = s[j];
        }
        const bool odd = SortWithParity(f);
        FaceEntry<K> e;
        std::copy(f.begin() + 1, f.end(), e.rest.begin());
        e.tag = static_cast<uint32_t>((i & 1) != 0) ^ static_cast<uint32_t>(odd);
        emit(f[0], e);
      }
      return;
    }
  }
  std::array<uint32_t, D> v = s;
  std::sort(v.begin(), v.end());
  const int distinct = static_cast<int>(std::unique(v.begin(), v.end()) - v.begin());
  for (unsigned mask = 0; mask < (1u << distinct); ++mask) {
    if (kBitCount[mask] != K) continue;
    std::array<uint32_t, K> c;
    for (int j = 0, k = 0; j < distinct; ++j) {
      if ((mask >> j) & 1u) c[k++] = v[j];
    }
    FaceEntry<K> e;
    std::copy(c.begin() + 1, c.end(), e.rest.begin());
    e.tag = kUnoriented;
    emit(c[0], e);
  }
}

struct FaceCounts {
  int64_t boundary = 0;
  int64_t border = 0;
  int64_t nonmanifold = 0;
  int64_t inconsistent = 0;

  void Add(const FaceCounts& o) {
    boundary += o.boundary;
    border += o.border;
    nonmanifold += o.nonmanifold;
    inconsistent += o.inconsistent;
  }
};

template <int D>
class Analyzer {
 public:
  explicit Analyzer(const Mesh<D>& mesh)
      : mesh_(mesh),
        num_simplices_(mesh.simplices.size()),
        num_vertices_(std::min<uint64_t>(mesh.positions.size(), uint64_t{1} << 32)) {}

  MeshTopology Run() {
    MeshTopology t;
    t.simplices = static_cast<int64_t>(num_simplices_);
    tally_.assign(num_vertices_, 0);
    parent_.resize(num_vertices_);
    std::iota(parent_.begin(), parent_.end(), uint32_t{0});
    ScanSimplices(t);
    const std::vector<int64_t> component_simplices = LabelComponents(t);

    // The largest pass needs at most 48 bytes per simplex (see the header);
    // its buffer and the bucket offsets are reused by every pass.
    offsets_.resize(num_vertices_ + 1);
    storage_bytes_ = 0;
    AddPassBytes<2>();
    AddPassBytes<3>();
    if constexpr (D == 4) AddPassBytes<4>();
    storage_ = std::make_unique_for_overwrite<std::byte[]>(storage_bytes_);
    FaceCounts faces;
    RunPass<2>(faces);
    RunPass<3>(faces);
    if constexpr (D == 4) RunPass<4>(faces);
    t.boundary_faces = faces.boundary;
    t.border_boundary_faces = faces.border;
    t.nonmanifold_faces = faces.nonmanifold;
    t.inconsistent_faces = faces.inconsistent;
    t.orientation_consistent = faces.inconsistent == 0;

    std::vector<std::pair<int64_t, int64_t>> comps(component_simplices.size());
    for (size_t c = 0; c < comps.size(); ++c) comps[c].first = component_simplices[c];
    for (uint64_t v = 0; v < num_vertices_; ++v) {
      if (parent_[v] != kNoComponent) comps[parent_[v]].second += tally_[v];
    }
    std::sort(comps.begin(), comps.end(), std::greater<>());
    for (const auto& [simplices, euler] : comps) {
      t.component_simplices.push_back(simplices);
      t.euler_per_component.push_back(euler);
      t.euler += euler;
    }
    return t;
  }

 private:
  static constexpr uint32_t kNoComponent = UINT32_MAX;

  // Counts invalid and degenerate simplices, marks used vertices (tally 1)
  // and unites the vertices of each valid simplex.
  void ScanSimplices(MeshTopology& t) {
    const ConcurrentUnionFind uf(parent_);
    using Counts = std::pair<int64_t, int64_t>;
    const Counts counts = tbb::parallel_reduce(
        tbb::blocked_range<size_t>(0, num_simplices_, kSimplexGrain), Counts{0, 0},
        [&](const tbb::blocked_range<size_t>& r, Counts c) {
          for (size_t i = r.begin(); i != r.end(); ++i) {
            const Simplex<D>& s = mesh_.simplices[i];
            if (!IsValid<D>(s, num_vertices_)) {
              ++c.first;
              continue;
            }
            if (IsDegenerate<D>(s)) ++c.second;
            for (int j = 0; j < D; ++j) Atomic(tally_[s[j]]).store(1, std::memory_order_relaxed);
            for (int j = 1; j < D; ++j) uf.Unite(s[0], s[j]);
          }
          return c;
        },
        [](Counts a, const Counts& b) {
          return Counts{a.first + b.first, a.second + b.second};
        });
    t.invalid_simplices = counts.first;
    t.degenerate_simplices = counts.second;
  }

  // Replaces parent_[v] by the component index of v (kNoComponent for unused
  // vertices), numbering components by their smallest vertex; returns the
  // simplex count of each component.
  std::vector<int64_t> LabelComponents(MeshTopology& t) {
    uint32_t next = 0;
    for (uint64_t v = 0; v < num_vertices_; ++v) {
      const uint32_t p = parent_[v];
      if (p == v) {
        parent_[v] = tally_[v] != 0 ? next++ : kNoComponent;
      } else {
        parent_[v] = parent_[p];  // p < v, so slot p already holds the label of p's component
      }
    }
    t.components = next;
    for (const uint32_t tally : tally_) t.vertices += tally;
    std::vector<int64_t> simplices(next, 0);
    for (const Simplex<D>& s : mesh_.simplices) {
      if (IsValid<D>(s, num_vertices_)) ++simplices[parent_[s[0]]];
    }
    return simplices;
  }

  uint32_t BorderMask(uint32_t v) const {
    uint32_t mask = 0;
    const Point<D>& p = mesh_.positions[v];
    for (int a = 0; a < D; ++a) {
      if (mesh_.grid_dims[a] < 1) continue;
      if (p[a] == 0.0f) mask |= 1u << (2 * a);
      if (p[a] == static_cast<float>(mesh_.grid_dims[a] - 1)) mask |= 1u << (2 * a + 1);
    }
    return mask;
  }

  // Buckets every K-vertex face by its smallest vertex, then sorts and scans
  // each bucket: distinct faces go into the Euler tally of their smallest
  // vertex; for K == D - 1 faces are also classified by incidence.
  template <int K>
  void RunPass(FaceCounts& total) {
    using Entry = FaceEntry<K>;
    std::vector<uint64_t>& offsets = offsets_;
    std::fill(offsets.begin(), offsets.end(), uint64_t{0});
    auto for_each_face = [&](auto&& emit) {
      tbb::parallel_for(tbb::blocked_range<size_t>(0, num_simplices_, kSimplexGrain),
                        [&](const tbb::blocked_range<size_t>& r) {
                          for (size_t i = r.begin(); i != r.end(); ++i) {
                            const Simplex<D>& s = mesh_.simplices[i];
                            if (!IsValid<D>(s, num_vertices_)) continue;
                            ForEachFace<D, K>(s, IsDegenerate<D>(s), emit);
                          }
                        });
    };
    for_each_face([&](uint32_t v, const Entry&) { Atomic(offsets[v]).fetch_add(1, std::memory_order_relaxed); });
    uint64_t sum = 0;
    for (uint64_t v = 0; v < num_vertices_; ++v) {
      sum += offsets[v];
      offsets[v] = sum;  // end of bucket v; filling moves it back to the start
    }
    offsets[num_vertices_] = sum;
    Entry* const entries = std::launder(reinterpret_cast<Entry*>(storage_.get()));
    std::uninitialized_default_construct_n(entries, sum);  // starts lifetimes; no code
    for_each_face([&](uint32_t v, const Entry& e) {
      entries[Atomic(offsets[v]).fetch_sub(1, std::memory_order_relaxed) - 1] = e;
    });

    constexpr int32_t kSign = (K % 2 == 0) ? -1 : 1;  // a K-vertex face is a (K-1)-simplex
    constexpr bool kClassify = (K == D - 1);
    const FaceCounts counts = tbb::parallel_reduce(
        tbb::blocked_range<uint64_t>(0, num_vertices_, kVertexGrain), FaceCounts{},
        [&](const tbb::blocked_range<uint64_t>& r, FaceCounts c) {
          for (uint64_t v = r.begin(); v != r.end(); ++v) {
            Entry* const begin = entries + offsets[v];
            Entry* const end = entries + offsets[v + 1];
            if (begin == end) continue;
            std::sort(begin, end);
            int32_t distinct = 0;
            for (Entry* g = begin; g != end;) {
              Entry* h = g;
              int oriented = 0, positive = 0;
              for (; h != end && SameRest(*h, *g); ++h) {
                if (h->tag != kUnoriented) ++oriented;
                if (h->tag == 1) ++positive;
              }
              ++distinct;
              if constexpr (kClassify) {
                if (oriented == 1) {
                  uint32_t mask = BorderMask(static_cast<uint32_t>(v));
                  for (uint32_t w : g->rest) mask &= BorderMask(w);
                  ++(mask != 0 ? c.border : c.boundary);
                } else if (oriented == 2) {
                  if (positive != 1) ++c.inconsistent;
                } else if (oriented >= 3) {
                  ++c.nonmanifold;
                }
              }
              g = h;
            }
            tally_[v] += kSign * distinct;
          }
          return c;
        },
        [](FaceCounts a, const FaceCounts& b) {
          a.Add(b);
          return a;
        });
    total.Add(counts);
  }

  // Grows storage_bytes_ to hold the faces of pass K for every simplex.
  template <int K>
  void AddPassBytes() {
    constexpr uint64_t kFacesPerSimplex = K == 2 ? D * (D - 1) / 2 : K == 3 ? D * (D - 1) * (D - 2) / 6 : 1;
    storage_bytes_ = std::max<uint64_t>(storage_bytes_, num_simplices_ * kFacesPerSimplex * sizeof(FaceEntry<K>));
  }

  const Mesh<D>& mesh_;
  const uint64_t num_simplices_;
  const uint64_t num_vertices_;
  // Per vertex: 1 when used, then the Euler contribution of the faces whose
  // smallest vertex it is.
  std::vector<int32_t> tally_;
  // Per vertex: union-find parent, then component label.
  std::vector<uint32_t> parent_;
  // Per vertex + 1: bucket offsets of the current pass.
  std::vector<uint64_t> offsets_;
  // The face entries of the current pass.
  uint64_t storage_bytes_ = 0;
  std::unique_ptr<std::byte[]> storage_;
};

}  // namespace

template <int D>
MeshTopology AnalyzeMesh(const Mesh<D>& mesh) {
  return Analyzer<D>(mesh).Run();
}

template MeshTopology AnalyzeMesh<3>(const Mesh<3>&);
template MeshTopology AnalyzeMesh<4>(const Mesh<4>&);

std::vector<int64_t> SortedEuler(const MeshTopology& t) {
  std::vector<int64_t> e = t.euler_per_component;
  std::sort(e.begin(), e.end());
  return e;
}

std::string ToString(const MeshTopology& t) {
  return absl::StrCat("vertices ", t.vertices, ", simplices ", t.simplices, ", components ", t.components, ", euler ",
                      t.euler, " (per component: ", absl::StrJoin(t.euler_per_component, " "),
                      "; simplices per component: ", absl::StrJoin(t.component_simplices, " "), "), boundary faces ",
                      t.boundary_faces, ", border faces ", t.border_boundary_faces, ", non-manifold faces ",
                      t.nonmanifold_faces, ", inconsistent faces ", t.inconsistent_faces, ", degenerate ",
                      t.degenerate_simplices, ", invalid ", t.invalid_simplices);
}

}  // namespace ariso
