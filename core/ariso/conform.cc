#include "ariso/conform.h"

#include <map>

#include "ariso/balance.h"
#include "ariso/contract.h"
#include "ariso/move_check.h"
#include "ariso/preprocess_split.h"
#include "ariso/status_macros.h"

namespace ariso {
namespace {

// The label of grid vertex `i` (a linear id: rows of x are y-, then z-major).
template <int D>
bool Label(const SignLabels<D>& labels, int64_t i) {
  const int64_t nx = labels.dims[0];
  return labels.Get(i / nx, i % nx);
}
template <int D>
bool Label(const SignLabels<D>& labels, const std::type_identity_t<Coord<D>>& v) {
  return Label(labels, VertexId<D>(labels.dims, v));
}

// Rings of neighbours around the boxes that changed in a round (ring 0).
// Only boxes of rings 0-1 can be split differently (a box's split depends on
// the boxes touching it), so only moves of vertices on those boxes can
// differ from the last round; every box holding such a vertex is within
// ring 2. (A chain of moves can reach further: the full round that ends the
// loop catches what this misses.)
constexpr int kResplit = 1;

// The alive boxes within kResplit + 1 rings of `changed`; ring[id] is each
// one's ring (-1 for the other boxes of `set`).
// Cancelled returns a partial list.
template <int D>
std::vector<int32_t> Surroundings(const BoxSet<D>& set, const std::vector<int32_t>& changed, std::vector<int>& ring,
                                  const Monitor* monitor) {
  ring.assign(set.boxes.size(), -1);
  std::vector<int32_t> ids = changed, neighbours;
  for (int32_t id : changed) ring[static_cast<size_t>(id)] = 0;
  for (size_t k = 0; k < ids.size(); ++k) {
    if ((k & 1023) == 0 && IsCancelled(monitor)) break;
    const int32_t id = ids[k];
    if (ring[static_cast<size_t>(id)] > kResplit) continue;
    set.index.Neighbours(set.boxes[static_cast<size_t>(id)], id, neighbours);
    for (int32_t n : neighbours) {
      if (ring[static_cast<size_t>(n)] >= 0) continue;
      ring[static_cast<size_t>(n)] = ring[static_cast<size_t>(id)] + 1;
      ids.push_back(n);
    }
  }
  return ids;
}

// Whether vertex v lies on a box of rings 0 to kResplit.
template <int D>
bool OnResplitBox(const BoxSet<D>& set, const std::vector<int>& ring, const std::type_identity_t<Coord<D>>& v) {
  for (int d = 0; d < (1 << D); ++d) {
    const int32_t id = set.index.OwnerAround(v, d);
    if (id >= 0 && ring[static_cast<size_t>(id)] >= 0 && ring[static_cast<size_t>(id)] <= kResplit) return true;
  }
  return false;
}

}  // namespace

template <int D>
absl::StatusOr<ConformedMesh<D>> Conform(const Grid<D>& grid, const Partition<D>& partition,
                                         const BandFlags<D>& flags, MoveRule rule, const Monitor* monitor) {
  ConformedMesh<D> out;
  if (monitor != nullptr) monitor->Progress("conform", 0.0);  // rounds: no known total
  const SignLabels<D>& lo = flags.lo;
  const SignLabels<D>& hi = flags.labels_hi();
  BoxSet<D> set(partition, monitor);
  if (IsCancelled(monitor)) return absl::CancelledError("conforming cancelled");
  ARISO_RETURN_IF_ERROR(Rebalance(set, monitor));
  BoxIndex<D> scratch(partition.dims, monitor);
  Contraction<D> contraction;
  // A full round splits and contracts the whole partition. After a
  // refinement, rounds look only around the boxes that changed, until one
  // finds nothing to refine; then a full round confirms it (or goes on).
  bool full = true;
  std::vector<int32_t> changed;
  std::vector<int> ring;
  while (true) {
    ++out.rounds;
    // The steps stop early when cancelled; then their results are not used.
    if (IsCancelled(monitor)) return absl::CancelledError("conforming cancelled");
    const std::vector<int32_t> ids = full ? set.AliveIds() : Surroundings(set, changed, ring, monitor);
    if (IsCancelled(monitor)) return absl::CancelledError("conforming cancelled");
    const SplitPartition<D> split = PreprocessSplit(set.boxes, set.index, ids, monitor);
    if (IsCancelled(monitor)) return absl::CancelledError("conforming cancelled");
    contraction = ContractHangingVertices(split.pieces, &scratch, &split.created, monitor);
    if (IsCancelled(monitor)) return absl::CancelledError("conforming cancelled");
    // Boxes to halve, with the axes to halve them along.
    std::map<int32_t, unsigned> halve;
    const auto refine = [&](const Move<D>& m) {
      const int32_t host = split.parent[static_cast<size_t>(m.host)];
      halve[host] |= set.boxes[static_cast<size_t>(host)].InteriorAxes(m.from);
    };
    std::vector<const Move<D>*> unsafe;
    for (const Move<D>& m : contraction.moves) {
      // Safe: both ends on the same side of every threshold in the band.
      const bool below = !Label(lo, m.from) && !Label(lo, m.to), above = Label(hi, m.from) && Label(hi, m.to);
      if (below || above || rule == MoveRule::kPaper) continue;
      if (!full && !OnResplitBox(set, ring, m.from)) continue;
      if (rule == MoveRule::kStrict || flags.band.single()) {
        refine(m);
      } else {
        unsafe.push_back(&m);
      }
    }
    if (!unsafe.empty()) {
      // Elements with a corner moved by a sign-changing move, and the moves
      // of the ones that fail.
      std::vector<uint64_t> moved(static_cast<size_t>(grid.num_vertices() / 64 + 1), 0);
      for (const Move<D>* m : unsafe) {
        const int64_t v = VertexId<D>(partition.dims, m->from);
        moved[static_cast<size_t>(v >> 6)] |= uint64_t{1} << (v & 63);
      }
      const auto is_moved = [&](int64_t v) { return (moved[static_cast<size_t>(v >> 6)] >> (v & 63) & 1) != 0; };
      std::vector<int32_t> suspects;
      for (size_t k = 0; k < split.pieces.boxes.size(); ++k) {
        for (int c = 0; c < (1 << D); ++c) {
          if (is_moved(VertexId<D>(partition.dims, split.pieces.boxes[k].corner(c)))) {
            suspects.push_back(static_cast<int32_t>(k));
            break;
          }
        }
      }
      for (int32_t k : FailingElements(grid, flags.overlay, flags.band, contraction.elements, suspects, monitor)) {
        for (int c = 0; c < (1 << D); ++c) {
          const Coord<D> v = split.pieces.boxes[static_cast<size_t>(k)].corner(c);
          if (!is_moved(VertexId<D>(partition.dims, v))) continue;
          const auto it = std::lower_bound(unsafe.begin(), unsafe.end(), v, [&](const Move<D>* m, const Coord<D>& x) {
            return VertexId<D>(partition.dims, m->from) < VertexId<D>(partition.dims, x);
          });
          refine(**it);
        }
      }
      if (IsCancelled(monitor)) return absl::CancelledError("conforming cancelled");
    }
    if (halve.empty()) {
      if (full) {
        out.balanced_boxes = static_cast<int64_t>(ids.size());
        out.pieces = static_cast<int64_t>(split.pieces.boxes.size());
        break;
      }
      full = true;
      continue;
    }
    full = false;
    out.refinements += static_cast<int64_t>(halve.size());
    std::vector<int32_t> seeds;
    for (const auto& [id, axes] : halve) set.Halve(id, axes, seeds);
    ARISO_RETURN_IF_ERROR(Rebalance(set, monitor, &seeds, &changed));
  }
  out.hanging_moved = static_cast<int64_t>(contraction.moves.size());
  out.elements.dims = contraction.elements.dims;
  for (const ElementCorners<D>& e : contraction.elements.corners) {
    bool all_above = true, all_below = true;
    for (int64_t v : e) {
      all_above &= Label(hi, v);
      all_below &= !Label(lo, v);
    }
    if (!all_above && !all_below) out.elements.corners.push_back(e);
  }
  return out;
}

template absl::StatusOr<ConformedMesh<3>> Conform<3>(const Grid<3>&, const Partition<3>&, const BandFlags<3>&, MoveRule, const Monitor*);
template absl::StatusOr<ConformedMesh<4>> Conform<4>(const Grid<4>&, const Partition<4>&, const BandFlags<4>&, MoveRule, const Monitor*);

}  // namespace ariso
