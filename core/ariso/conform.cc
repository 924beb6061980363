#include "ariso/conform.h"

#include <map>

#include "ariso/balance.h"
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

}  // namespace

template <int D>
absl::StatusOr<ConformedMesh<D>> Conform(const Partition<D>& partition, const BandFlags<D>& flags,
                                         const Monitor* monitor) {
  ConformedMesh<D> out;
  const SignLabels<D>& lo = flags.lo;
  const SignLabels<D>& hi = flags.labels_hi();
  ARISO_ASSIGN_OR_RETURN(Partition<D> balanced, Balance(partition, monitor));
  Contraction<D> contraction;
  while (true) {
    ++out.rounds;
    if (monitor != nullptr && monitor->Cancelled()) return absl::CancelledError("conforming cancelled");
    const SplitPartition<D> split = PreprocessSplit(balanced);
    contraction = ContractHangingVertices(split.pieces);
    // Balanced boxes to halve, with the axes to halve them along.
    std::map<int32_t, unsigned> halve;
    for (const Move<D>& m : contraction.moves) {
      // Safe: both ends on the same side of every threshold in the band.
      const bool below = !Label(lo, m.from) && !Label(lo, m.to), above = Label(hi, m.from) && Label(hi, m.to);
      if (below || above) continue;
      const int32_t parent = split.parent[static_cast<size_t>(m.host)];
      halve[parent] |= balanced.boxes[static_cast<size_t>(parent)].InteriorAxes(m.from);
    }
    out.balanced_boxes = static_cast<int64_t>(balanced.boxes.size());
    out.pieces = static_cast<int64_t>(split.pieces.boxes.size());
    if (halve.empty()) break;
    out.refinements += static_cast<int64_t>(halve.size());
    Partition<D> refined;
    refined.dims = balanced.dims;
    std::vector<int32_t> changed;
    for (size_t i = 0; i < balanced.boxes.size(); ++i) {
      const Box<D>& box = balanced.boxes[i];
      const auto it = halve.find(static_cast<int32_t>(i));
      const size_t first = refined.boxes.size();
      AppendPieces(box, it == halve.end() ? 0u : it->second, refined.boxes);
      if (it == halve.end()) continue;
      for (size_t k = first; k < refined.boxes.size(); ++k) changed.push_back(static_cast<int32_t>(k));
    }
    ARISO_ASSIGN_OR_RETURN(balanced, Balance(refined, monitor, &changed));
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
