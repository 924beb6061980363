#include "ariso/adaptive/contract.h"

#include <algorithm>
#include <atomic>
#include <bit>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include "ariso/base/box_index.h"
#include "ariso/base/status_macros.h"
#include "ariso/base/vertex_set.h"

namespace ariso {
namespace {

// Which piece owns each cube, from the index of the boxes the pieces were
// cut from (a split's pieces of one box are consecutive).
template <int D>
class PieceIndex {
 public:
  PieceIndex(const SplitPartition<D>& split, const BoxIndex<D>& boxes) : split_(split), boxes_(boxes) {
    const auto& parent = split.parent;
    for (size_t k = parent.size(); k-- > 0;) {
      const auto b = static_cast<size_t>(parent[k]);
      if (b >= first_.size()) first_.resize(b + 1, -1);
      first_[b] = static_cast<int32_t>(k);
    }
  }
  int32_t OwnerAround(const Coord<D>& v, int d) const {
    Coord<D> c = v;
    for (int a = 0; a < D; ++a) c[a] -= d >> a & 1;
    const int32_t b = boxes_.Owner(c);
    if (b < 0 || static_cast<size_t>(b) >= first_.size() || first_[static_cast<size_t>(b)] < 0) return -1;
    const auto& pieces = split_.pieces.boxes;
    const auto first = static_cast<size_t>(first_[static_cast<size_t>(b)]);
    if (first + 1 == pieces.size() || split_.parent[first + 1] != b) return static_cast<int32_t>(first);  // not split
    for (size_t k = first; k < pieces.size() && split_.parent[k] == b; ++k) {
      bool inside = true;
      for (int a = 0; a < D && inside; ++a) inside = pieces[k].lo[a] <= c[a] && c[a] < pieces[k].hi[a];
      if (inside) return static_cast<int32_t>(k);
    }
    return -1;
  }

 private:
  const SplitPartition<D>& split_;
  const BoxIndex<D>& boxes_;
  std::vector<int32_t> first_;  // per box: its first piece, -1 if not split here
};

// `index` names the piece owning each cube (OwnerAround, as BoxIndex).
template <int D, class Index>
class Contractor {
 public:
  Contractor(const Partition<D>& pieces, const Index& index, const Monitor* monitor)
      : pieces_(pieces), index_(index), monitor_(monitor) {}

  // One move of v: the lowest corner of the largest face holding v in its
  // interior, and that face's box; host -1 when v does not hang. Ties go to
  // the lower box index, so the result does not depend on the scan order.
  int32_t Step(const Coord<D>& v, Coord<D>& target) const {
    int32_t host = -1, last = -1;
    int best_dim = 0;
    int64_t best_cubes = 0;
    unsigned best_axes = 0;
    for (int d = 0; d < (1 << D); ++d) {
      const int32_t id = index_.OwnerAround(v, d);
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

  // Resolves each candidate vertex's chain of moves once; box corners are
  // then mapped through the moves found (a bit per grid vertex marks them).
  // Cancelled: an empty result.
  Contraction<D> Run(const std::vector<int64_t>* candidates) const {
    constexpr int kCorners = 1 << D;
    if (IsCancelled(monitor_)) return {};
    const auto& boxes = pieces_.boxes;
    std::vector<int64_t> all;
    if (candidates == nullptr) {
      all.reserve(boxes.size() * kCorners);
      for (const Box<D>& box : boxes) {
        for (int c = 0; c < kCorners; ++c) all.push_back(VertexId<D>(pieces_.dims, box.corner(c)));
      }
      tbb::parallel_sort(all.begin(), all.end());
      all.erase(std::unique(all.begin(), all.end()), all.end());
      candidates = &all;
    }
    const std::vector<int64_t>& vertices = *candidates;
    std::vector<int64_t> target(vertices.size());
    std::vector<int32_t> host(vertices.size());
    std::atomic<bool> stop = false;
    tbb::parallel_for(tbb::blocked_range<size_t>(0, vertices.size(), 4096), [&](const tbb::blocked_range<size_t>& r) {
      if (stop.load(std::memory_order_relaxed)) return;
      if (IsCancelled(monitor_)) {
        stop = true;
        return;
      }
      for (size_t k = r.begin(); k < r.end(); ++k) {
        Coord<D> at = VertexCoord<D>(pieces_.dims, vertices[k]), next{};
        int32_t first = -1;
        for (int32_t h = Step(at, next); h >= 0; h = Step(at, next)) {
          if (first < 0) first = h;
          at = next;
        }
        target[k] = VertexId<D>(pieces_.dims, at);
        host[k] = first;
      }
    });
    if (stop) return {};
    Contraction<D> out;
    std::vector<int64_t> from, to;
    int64_t n = 1;
    for (int a = 0; a < D; ++a) n *= pieces_.dims[a];
    VertexSet moved(n);
    for (size_t k = 0; k < vertices.size(); ++k) {
      if (host[k] < 0) continue;
      out.moves.push_back(
          {VertexCoord<D>(pieces_.dims, vertices[k]), VertexCoord<D>(pieces_.dims, target[k]), host[k]});
      from.push_back(vertices[k]);
      to.push_back(target[k]);
      moved.Insert(vertices[k]);
    }
    out.elements.dims = pieces_.dims;
    out.elements.corners.resize(boxes.size());
    tbb::parallel_for(size_t{0}, boxes.size(), [&](size_t i) {
      for (int c = 0; c < kCorners; ++c) {
        int64_t v = VertexId<D>(pieces_.dims, boxes[i].corner(c));
        if (moved.Contains(v)) {
          v = to[static_cast<size_t>(std::lower_bound(from.begin(), from.end(), v) - from.begin())];
        }
        out.elements.corners[i][static_cast<size_t>(c)] = v;
      }
    });
    return out;
  }

 private:
  const Partition<D>& pieces_;
  const Index& index_;
  const Monitor* monitor_;
};

}  // namespace

template <int D>
absl::StatusOr<Contraction<D>> ContractHangingVertices(const Partition<D>& pieces, const Monitor* monitor) {
  const BoxIndex<D> index(pieces);
  Contraction<D> out = Contractor<D, BoxIndex<D>>(pieces, index, monitor).Run(nullptr);
  ARISO_RETURN_IF_ERROR(CheckCancelled(monitor, "the contraction"));
  return out;
}

template <int D>
absl::StatusOr<Contraction<D>> ContractHangingVertices(const SplitPartition<D>& split, const BoxIndex<D>& boxes,
                                                       const Monitor* monitor) {
  const PieceIndex<D> index(split, boxes);
  Contraction<D> out = Contractor<D, PieceIndex<D>>(split.pieces, index, monitor).Run(&split.created);
  ARISO_RETURN_IF_ERROR(CheckCancelled(monitor, "the contraction"));
  return out;
}

template absl::StatusOr<Contraction<3>> ContractHangingVertices<3>(const Partition<3>&, const Monitor*);
template absl::StatusOr<Contraction<4>> ContractHangingVertices<4>(const Partition<4>&, const Monitor*);
template absl::StatusOr<Contraction<3>> ContractHangingVertices<3>(const SplitPartition<3>&, const BoxIndex<3>&,
                                                                   const Monitor*);
template absl::StatusOr<Contraction<4>> ContractHangingVertices<4>(const SplitPartition<4>&, const BoxIndex<4>&,
                                                                   const Monitor*);

}  // namespace ariso
