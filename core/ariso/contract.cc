#include "ariso/contract.h"

#include <algorithm>
#include <bit>

#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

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
      const unsigned axes = q.InteriorAxes(v);
      const int dim = std::popcount(axes);
      int64_t cubes = 1;
      for (int a = 0; a < D; ++a) {
        if (axes >> a & 1) cubes *= q.size(a);
      }
      if (dim == 0 || dim < best_dim || (dim == best_dim && cubes <= best_cubes)) continue;
      best_dim = dim;
      best_cubes = cubes;
      host = around[k];
    }
    if (host < 0) return -1;
    const Box<D>& q = pieces_.boxes[static_cast<size_t>(host)];
    const unsigned axes = q.InteriorAxes(v);
    target = v;
    for (int a = 0; a < D; ++a) {
      if (axes >> a & 1) target[a] = q.lo[a];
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

  Contraction<D> Run() const {
    constexpr int kCorners = 1 << D;
    const auto& boxes = pieces_.boxes;
    Contraction<D> out;
    out.elements.dims = pieces_.dims;
    out.elements.corners.resize(boxes.size());
    // Every distinct box corner once.
    std::vector<int64_t> vertices(boxes.size() * kCorners);
    tbb::parallel_for(size_t{0}, boxes.size(), [&](size_t i) {
      for (int c = 0; c < kCorners; ++c) vertices[i * kCorners + static_cast<size_t>(c)] = Linear(boxes[i].corner(c));
    });
    tbb::parallel_sort(vertices.begin(), vertices.end());
    vertices.erase(std::unique(vertices.begin(), vertices.end()), vertices.end());
    // Where each goes, following chained moves.
    std::vector<int64_t> target(vertices.size());
    std::vector<int32_t> host(vertices.size());
    tbb::parallel_for(size_t{0}, vertices.size(), [&](size_t k) {
      Coord<D> at = Unlinear(vertices[k]), next{};
      int32_t first = -1;
      for (int32_t h = Step(at, next); h >= 0; h = Step(at, next)) {
        if (first < 0) first = h;
        at = next;
      }
      target[k] = Linear(at);
      host[k] = first;
    });
    tbb::parallel_for(size_t{0}, boxes.size(), [&](size_t i) {
      for (int c = 0; c < kCorners; ++c) {
        const int64_t v = Linear(boxes[i].corner(c));
        const size_t k = static_cast<size_t>(std::lower_bound(vertices.begin(), vertices.end(), v) - vertices.begin());
        out.elements.corners[i][static_cast<size_t>(c)] = target[k];
      }
    });
    for (size_t k = 0; k < vertices.size(); ++k) {
      if (host[k] >= 0) out.moves.push_back({Unlinear(vertices[k]), Unlinear(target[k]), host[k]});
    }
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
