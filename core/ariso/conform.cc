#include "ariso/conform.h"

#include <algorithm>
#include <map>

#include "ariso/balance.h"
#include "ariso/box_index.h"
#include "ariso/contract.h"
#include "ariso/preprocess_split.h"
#include "ariso/status_macros.h"

namespace ariso {
namespace {

template <int D>
bool Label(const SignLabels<D>& labels, const std::type_identity_t<Coord<D>>& v) {
  std::array<int64_t, D - 1> q{};
  for (int a = 1; a < D; ++a) q[a - 1] = v[a];
  return labels.Get(labels.RowIndex(q), v[0]);
}

template <int D>
bool Label(const SignLabels<D>& labels, int64_t i) {
  const int64_t nx = labels.dims[0];
  return labels.Get(i / nx, i % nx);
}

// Rings of neighbours around the boxes that changed in a round. A box's
// split depends on the boxes touching it, a vertex's move on the pieces
// around it, so only moves hosted within kChecked rings of a change can
// differ from the last round; their splits are right when kRings rings are
// present. (A chain of moves can reach further: the full round that ends
// the loop catches what this misses.)
constexpr int kChecked = 2;
constexpr int kRings = kChecked + 1;

// The boxes of `balanced` within kRings rings of `changed`, and each one's ring.
template <int D>
void Surroundings(const Partition<D>& balanced, const std::vector<int32_t>& changed, std::vector<int32_t>& ids,
                  std::vector<int>& ring) {
  BoxIndex<D> index(balanced.dims);
  for (size_t i = 0; i < balanced.boxes.size(); ++i) index.Assign(balanced.boxes[i], static_cast<int32_t>(i));
  std::vector<int> level(balanced.boxes.size(), -1);
  ids = changed;
  for (int32_t id : changed) level[static_cast<size_t>(id)] = 0;
  std::vector<int32_t> neighbours;
  for (size_t k = 0; k < ids.size(); ++k) {
    const int32_t id = ids[k];
    if (level[static_cast<size_t>(id)] == kRings) continue;
    index.Neighbours(balanced.boxes[static_cast<size_t>(id)], id, neighbours);
    for (int32_t n : neighbours) {
      if (level[static_cast<size_t>(n)] >= 0) continue;
      level[static_cast<size_t>(n)] = level[static_cast<size_t>(id)] + 1;
      ids.push_back(n);
    }
  }
  ring.resize(ids.size());
  for (size_t k = 0; k < ids.size(); ++k) ring[k] = level[static_cast<size_t>(ids[k])];
}

}  // namespace

template <int D>
absl::StatusOr<ConformedMesh<D>> Conform(const Partition<D>& partition, const BandFlags<D>& flags,
                                         const Monitor* monitor) {
  ConformedMesh<D> out;
  const SignLabels<D>& lo = flags.lo;
  const SignLabels<D>& hi = flags.labels_hi();
  ARISO_ASSIGN_OR_RETURN(Partition<D> balanced, Balance(partition, monitor));
  Contraction<D> contraction;
  // A full round splits and contracts the whole partition; after a
  // refinement, rounds look only around the boxes that changed, until one
  // finds nothing to refine; then a full round confirms it (or goes on).
  bool full = true;
  std::vector<int32_t> changed, ids;
  std::vector<int> ring;
  Partition<D> region;
  region.dims = balanced.dims;
  while (true) {
    ++out.rounds;
    if (monitor != nullptr && monitor->Cancelled()) return absl::CancelledError("conforming cancelled");
    if (!full) {
      Surroundings(balanced, changed, ids, ring);
      region.boxes.clear();
      for (int32_t id : ids) region.boxes.push_back(balanced.boxes[static_cast<size_t>(id)]);
    }
    const SplitPartition<D> split = PreprocessSplit(full ? balanced : region);
    contraction = ContractHangingVertices(split.pieces);
    // Balanced boxes to halve, with the axes to halve them along.
    std::map<int32_t, unsigned> halve;
    for (const Move<D>& m : contraction.moves) {
      // Safe: both ends on the same side of every threshold in the band.
      const bool below = !Label(lo, m.from) && !Label(lo, m.to), above = Label(hi, m.from) && Label(hi, m.to);
      if (below || above) continue;
      const auto parent = static_cast<size_t>(split.parent[static_cast<size_t>(m.host)]);
      if (!full && ring[parent] > kChecked) continue;
      const int32_t host = full ? static_cast<int32_t>(parent) : ids[parent];
      halve[host] |= balanced.boxes[static_cast<size_t>(host)].InteriorAxes(m.from);
    }
    if (halve.empty()) {
      if (full) {
        out.balanced_boxes = static_cast<int64_t>(balanced.boxes.size());
        out.pieces = static_cast<int64_t>(split.pieces.boxes.size());
        break;
      }
      full = true;
      continue;
    }
    full = false;
    out.refinements += static_cast<int64_t>(halve.size());
    Partition<D> refined;
    refined.dims = balanced.dims;
    std::vector<int32_t> seeds;
    for (size_t i = 0; i < balanced.boxes.size(); ++i) {
      const Box<D>& box = balanced.boxes[i];
      const auto it = halve.find(static_cast<int32_t>(i));
      const size_t first = refined.boxes.size();
      AppendPieces(box, it == halve.end() ? 0u : it->second, refined.boxes);
      if (it == halve.end()) continue;
      for (size_t k = first; k < refined.boxes.size(); ++k) seeds.push_back(static_cast<int32_t>(k));
    }
    ARISO_ASSIGN_OR_RETURN(balanced, Balance(refined, monitor, &seeds, &changed));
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

template absl::StatusOr<ConformedMesh<3>> Conform<3>(const Partition<3>&, const BandFlags<3>&, const Monitor*);
template absl::StatusOr<ConformedMesh<4>> Conform<4>(const Partition<4>&, const BandFlags<4>&, const Monitor*);

}  // namespace ariso
