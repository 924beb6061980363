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

// `index` names the piece owning each cube (contract.h: HangingStep).
template <int D, class Index>
class Contractor {
 public:
  Contractor(const Partition<D>& pieces, const Index& index, const Monitor* monitor)
      : pieces_(pieces), index_(index), monitor_(monitor) {}

  // Resolves each box corner's chain of moves once; box corners are then
  // mapped through the moves found (a bit per grid vertex marks them).
  // Cancelled: an empty result.
  Contraction<D> Run() const {
    constexpr int kCorners = 1 << D;
    if (IsCancelled(monitor_)) return {};
    const auto& boxes = pieces_.boxes;
    std::vector<int64_t> vertices;
    vertices.reserve(boxes.size() * kCorners);
    for (const Box<D>& box : boxes) {
      for (int c = 0; c < kCorners; ++c) vertices.push_back(VertexId<D>(pieces_.dims, box.corner(c)));
    }
    tbb::parallel_sort(vertices.begin(), vertices.end());
    vertices.erase(std::unique(vertices.begin(), vertices.end()), vertices.end());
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
        Coord<D> to{};
        int steps = 0;
        host[k] = static_cast<int32_t>(FollowMoves<D>(index_, VertexCoord<D>(pieces_.dims, vertices[k]), to, steps));
        target[k] = VertexId<D>(pieces_.dims, to);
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
        out.elements.corners[i][static_cast<size_t>(c)] = CornerSlot(v);
      }
    });
    return out;
  }

 private:
  const Partition<D>& pieces_;
  const Index& index_;
  const Monitor* monitor_;
};

// The pieces of a partition, through an index of them.
template <int D>
struct IndexedPieces {
  const Partition<D>& partition;
  const BoxIndex<D> index{partition};
  Box<D> Piece(int64_t id) const { return partition.boxes[static_cast<size_t>(id)]; }
  int64_t OwnerAround(const Coord<D>& v, int d) const { return index.OwnerAround(v, d); }
};

}  // namespace

template <int D>
absl::StatusOr<Contraction<D>> ContractHangingVertices(const Partition<D>& pieces, const Monitor* monitor) {
  ARISO_RETURN_IF_ERROR(CheckElementGrid<D>(pieces.dims));
  const IndexedPieces<D> index{pieces};
  Contraction<D> out = Contractor<D, IndexedPieces<D>>(pieces, index, monitor).Run();
  ARISO_RETURN_IF_ERROR(CheckCancelled(monitor, "the contraction"));
  return out;
}

template absl::StatusOr<Contraction<3>> ContractHangingVertices<3>(const Partition<3>&, const Monitor*);
template absl::StatusOr<Contraction<4>> ContractHangingVertices<4>(const Partition<4>&, const Monitor*);

}  // namespace ariso
