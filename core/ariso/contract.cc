#include "ariso/contract.h"

#include <algorithm>
#include <bit>
#include <optional>

#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include "ariso/box_index.h"

namespace ariso {
namespace {

template <int D>
class Contractor {
 public:
  Contractor(const Partition<D>& pieces, BoxIndex<D>* scratch)
      : pieces_(pieces), index_(scratch != nullptr ? *scratch : own_.emplace(pieces.dims)), scratch_(scratch) {
    for (size_t i = 0; i < pieces.boxes.size(); ++i) index_.Assign(pieces.boxes[i], static_cast<int32_t>(i));
    int64_t s = 1;
    for (int a = 0; a < D; ++a) {
      stride_[a] = s;
      s *= pieces.dims[a];
    }
  }
  ~Contractor() {
    if (scratch_ == nullptr) return;
    for (const Box<D>& box : pieces_.boxes) index_.Assign(box, -1);
  }

  int64_t Linear(const Coord<D>& v) const {
    int64_t i = 0;
    for (int a = 0; a < D; ++a) i += v[a] * stride_[a];
    return i;
  }

  // One move of v: the lowest corner of the largest face holding v in its
  // interior, and that face's box; host -1 when v does not hang. Ties go to
  // the lower box index, so the result does not depend on the scan order.
  int32_t Step(const Coord<D>& v, Coord<D>& target) const {
    int32_t host = -1, last = -1;
    int best_dim = 0;
    int64_t best_cubes = 0;
    unsigned best_axes = 0;
    for (int d = 0; d < (1 << D); ++d) {
      Coord<D> c = v;
      for (int a = 0; a < D; ++a) c[a] -= d >> a & 1;
      const int32_t id = index_.Owner(c);
      if (id < 0 || id == last) continue;  // neighbouring cubes often share a box
      last = id;
      const Box<D>& q = pieces_.boxes[static_cast<size_t>(id)];
      const unsigned axes = q.InteriorAxes(v);
      if (axes == 0) continue;
      const int dim = std::popcount(axes);
      int64_t cubes = 1;
      for (int a = 0; a < D; ++a) {
        if (axes >> a & 1) cubes *= q.size(a);
      }
      if (dim < best_dim || (dim == best_dim && (cubes < best_cubes || (cubes == best_cubes && id > host)))) continue;
      best_dim = dim;
      best_cubes = cubes;
      best_axes = axes;
      host = id;
    }
    if (host < 0) return -1;
    const Box<D>& q = pieces_.boxes[static_cast<size_t>(host)];
    target = v;
    for (int a = 0; a < D; ++a) {
      if (best_axes >> a & 1) target[a] = q.lo[a];
    }
    return host;
  }

  Coord<D> Unlinear(int64_t i) const {
    Coord<D> v{};
    for (int a = 0; a < D; ++a) {
      v[a] = static_cast<int32_t>(i % pieces_.dims[a]);
      i /= pieces_.dims[a];
    }
    return v;
  }

  // Every box corner follows its chain of moves on its own. A vertex shared
  // by several boxes is resolved once per box: that is cheaper than finding
  // the distinct vertices first (Step is a few cache-resident lookups).
  Contraction<D> Run() const {
    constexpr int kCorners = 1 << D;
    const auto& boxes = pieces_.boxes;
    Contraction<D> out;
    out.elements.dims = pieces_.dims;
    out.elements.corners.resize(boxes.size());
    std::vector<std::array<int32_t, kCorners>> first_host(boxes.size());
    tbb::parallel_for(size_t{0}, boxes.size(), [&](size_t i) {
      for (int c = 0; c < kCorners; ++c) {
        Coord<D> at = boxes[i].corner(c), next{};
        int32_t first = -1;
        for (int32_t h = Step(at, next); h >= 0; h = Step(at, next)) {
          if (first < 0) first = h;
          at = next;
        }
        out.elements.corners[i][static_cast<size_t>(c)] = Linear(at);
        first_host[i][static_cast<size_t>(c)] = first;
      }
    });
    struct Moved {
      int64_t from, to;
      int32_t host;
    };
    std::vector<Moved> moved;
    for (size_t i = 0; i < boxes.size(); ++i) {
      for (int c = 0; c < kCorners; ++c) {
        const int32_t host = first_host[i][static_cast<size_t>(c)];
        if (host >= 0) moved.push_back({Linear(boxes[i].corner(c)), out.elements.corners[i][static_cast<size_t>(c)], host});
      }
    }
    tbb::parallel_sort(moved.begin(), moved.end(), [](const Moved& a, const Moved& b) { return a.from < b.from; });
    moved.erase(std::unique(moved.begin(), moved.end(), [](const Moved& a, const Moved& b) { return a.from == b.from; }),
                moved.end());
    out.moves.reserve(moved.size());
    for (const Moved& m : moved) out.moves.push_back({Unlinear(m.from), Unlinear(m.to), m.host});
    return out;
  }

 private:
  const Partition<D>& pieces_;
  std::optional<BoxIndex<D>> own_;
  BoxIndex<D>& index_;
  BoxIndex<D>* scratch_;
  std::array<int64_t, D> stride_{};
};

}  // namespace

template <int D>
Contraction<D> ContractHangingVertices(const Partition<D>& pieces, BoxIndex<D>* scratch) {
  return Contractor<D>(pieces, scratch).Run();
}

template Contraction<3> ContractHangingVertices<3>(const Partition<3>&, BoxIndex<3>*);
template Contraction<4> ContractHangingVertices<4>(const Partition<4>&, BoxIndex<4>*);

}  // namespace ariso
