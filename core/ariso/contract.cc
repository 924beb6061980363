#include "ariso/contract.h"

#include <algorithm>

#include "ariso/box_index.h"

namespace ariso {
namespace {

template <int D>
class Contractor {
 public:
  explicit Contractor(const Partition<D>& pieces) : pieces_(pieces), index_(pieces.dims) {
    for (size_t i = 0; i < pieces.boxes.size(); ++i) index_.Assign(pieces.boxes[i], static_cast<int32_t>(i));
    int64_t s = 1;
    for (int a = 0; a < D; ++a) {
      stride_[a] = s;
      s *= pieces.dims[a];
    }
  }

  int64_t Linear(const Coord<D>& v) const {
    int64_t i = 0;
    for (int a = 0; a < D; ++a) i += v[a] * stride_[a];
    return i;
  }

  // One move of v: the lowest corner of the largest face holding v in its
  // interior, and that face's box; host -1 when v does not hang.
  int32_t Step(const Coord<D>& v, Coord<D>& target) const {
    std::array<int32_t, (1 << D)> around{};
    const int n = index_.BoxesAt(v, around);
    int32_t host = -1;
    int best_dim = 0;
    int64_t best_cubes = 0;
    for (int k = 0; k < n; ++k) {
      const Box<D>& q = pieces_.boxes[static_cast<size_t>(around[k])];
      int dim = 0;
      int64_t cubes = 1;
      for (int a = 0; a < D; ++a) {
        if (q.lo[a] < v[a] && v[a] < q.hi[a]) {
          ++dim;
          cubes *= q.size(a);
        }
      }
      if (dim == 0 || dim < best_dim || (dim == best_dim && cubes <= best_cubes)) continue;
      best_dim = dim;
      best_cubes = cubes;
      host = around[k];
    }
    if (host < 0) return -1;
    const Box<D>& q = pieces_.boxes[static_cast<size_t>(host)];
    target = v;
    for (int a = 0; a < D; ++a) {
      if (q.lo[a] < v[a] && v[a] < q.hi[a]) target[a] = q.lo[a];
    }
    return host;
  }

  Contraction<D> Run() const {
    Contraction<D> out;
    out.elements.dims = pieces_.dims;
    out.elements.corners.resize(pieces_.boxes.size());
    for (size_t i = 0; i < pieces_.boxes.size(); ++i) {
      const Box<D>& box = pieces_.boxes[i];
      for (int c = 0; c < (1 << D); ++c) {
        const Coord<D> v = box.corner(c);
        Coord<D> at = v, next{};
        int32_t first = -1;
        for (int32_t host = Step(at, next); host >= 0; host = Step(at, next)) {
          if (first < 0) first = host;
          at = next;
        }
        out.elements.corners[i][static_cast<size_t>(c)] = Linear(at);
        if (first >= 0) out.moves.push_back({v, at, first});
      }
    }
    auto key = [&](const Move<D>& m) { return Linear(m.from); };
    std::sort(out.moves.begin(), out.moves.end(), [&](const auto& x, const auto& y) { return key(x) < key(y); });
    out.moves.erase(std::unique(out.moves.begin(), out.moves.end(),
                                [&](const auto& x, const auto& y) { return key(x) == key(y); }),
                    out.moves.end());
    return out;
  }

 private:
  const Partition<D>& pieces_;
  BoxIndex<D> index_;
  std::array<int64_t, D> stride_{};
};

}  // namespace

template <int D>
Contraction<D> ContractHangingVertices(const Partition<D>& pieces) {
  return Contractor<D>(pieces).Run();
}

template Contraction<3> ContractHangingVertices<3>(const Partition<3>&);
template Contraction<4> ContractHangingVertices<4>(const Partition<4>&);

}  // namespace ariso
