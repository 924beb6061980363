#include "ariso/adaptive/conform.h"

#include <algorithm>
#include <chrono>
#include <utility>

#include "ariso/adaptive/balance.h"
#include "ariso/adaptive/conformer.h"
#include "ariso/base/status_macros.h"

namespace ariso {
namespace conform_internal {
namespace {

// Times a round, until the end of its loop iteration.
class RoundClock {
 public:
  explicit RoundClock(ConformRound& round) : round_(round) {}
  ~RoundClock() { round_.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count(); }

 private:
  ConformRound& round_;
  const std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

}  // namespace

template <int D>
absl::StatusOr<ConformedMesh<D>> Conformer<D>::Run(Partition<D>* balanced) {
  ConformedMesh<D> out;
  ARISO_RETURN_IF_ERROR(CheckCancelled());  // the box set stops early
  ARISO_RETURN_IF_ERROR(Rebalance(set_, monitor_));
  const bool checked = rule_ == MoveRule::kChecked;
  const bool exact = static_cast<bool>(far_);
  // Boxes changed by the last refinement; the boxes whose elements changed
  // since the last move check and error check (all at first).
  std::vector<int32_t> changed, unchecked_moves, unchecked_error;
  bool all_moves = true, all_error = true;
  for (bool first = true;; first = false) {
    ConformRound& round = out.rounds.emplace_back();
    const RoundClock clock(round);
    // Around the changed boxes; but where that is most of the partition, a
    // round over all of it costs less (a box of a local round costs about
    // twice as much: mri35 took 4.05 s for 65 % of its boxes, 3.38 s for
    // all). In 4D from half of it: a round over all also tests every
    // unsafe move's topology again, and 4D's test reads 80 neighbours
    // (asl's second round: 0.70 s over all, 0.48 s for 39 % of the boxes;
    // the same meshes either way).
    std::vector<int32_t> region;
    if (!first) region = Surroundings(changed, kCreatorRing);
    ARISO_RETURN_IF_ERROR(CheckCancelled());
    const size_t alive = static_cast<size_t>(std::count(set_.alive.begin(), set_.alive.end(), 1));
    const bool all = first || region.size() * (D == 4 ? 2 : 3) > alive;
    if (all) region = set_.AliveIds();
    round.full = all;
    round.boxes = static_cast<int64_t>(region.size());
    std::vector<int64_t> moved;
    ARISO_RETURN_IF_ERROR(SplitAndContract(region, all, moved));
    if (!all) {
      // The elements that changed: the pieces of re-split boxes, and those
      // with a corner whose move changed.
      for (int32_t id : region) {
        if (ring_[static_cast<size_t>(id)] <= kResplitRing) unchecked_moves.push_back(id);
      }
      std::array<int32_t, (1 << D)> around{};
      for (int64_t v : moved) {
        const int n = set_.index.BoxesAt(At(v), around);
        unchecked_moves.insert(unchecked_moves.end(), around.begin(), around.begin() + n);
      }
      if (exact) unchecked_error.insert(unchecked_error.end(), unchecked_moves.begin(), unchecked_moves.end());
    }
    if (all && !first) {  // every element may have changed
      all_moves = true;
      all_error = true;
      unchecked_moves.clear();
      unchecked_error.clear();
    }
    Halving halve;
    const std::vector<int64_t> touched = ClassifyMoves(moved, halve);
    if (checked && flags_.band.single()) KeepTopology(touched, all, halve);
    // The checks wait for a round that refines nothing before them (and
    // peak without the spare array of the moves' merge).
    if (halve.empty()) std::vector<MoveRecord>().swap(spare_moves_);
    if (checked && halve.empty()) {
      ARISO_RETURN_IF_ERROR(CheckMovedElements(unchecked_moves, all_moves, halve));
      unchecked_moves.clear();
      all_moves = false;
    }
    if (exact && halve.empty()) {
      ARISO_RETURN_IF_ERROR(CheckError(unchecked_error, all_error, halve));
      unchecked_error.clear();
      all_error = false;
    }
    round.refined = static_cast<int64_t>(halve.size());
    if (halve.empty()) break;
    out.refinements += static_cast<int64_t>(halve.size());
    std::vector<int32_t> seeds;
    for (const auto& [id, axes] : halve) set_.Halve(id, axes, seeds);
    ARISO_RETURN_IF_ERROR(Rebalance(set_, monitor_, &seeds, &changed));
  }
  const std::vector<int32_t> ids = set_.AliveIds();
  out.balanced_boxes = static_cast<int64_t>(ids.size());
  for (int32_t id : ids) out.pieces += int64_t{1} << std::popcount(axes_[static_cast<size_t>(id)]);
  out.hanging_moved = static_cast<int64_t>(moves_.size());
  if (balanced != nullptr) {
    balanced->dims = dims_;
    balanced->boxes.clear();
    for (int32_t id : ids) balanced->boxes.push_back(set_.boxes[static_cast<size_t>(id)]);
  }
  out.elements = MakeElements(ids, [&](const ElementCorners<D>& e) { return CarriesSurface(e); });
  return out;
}

template absl::StatusOr<ConformedMesh<3>> Conformer<3>::Run(Partition<3>*);
template absl::StatusOr<ConformedMesh<4>> Conformer<4>::Run(Partition<4>*);

}  // namespace conform_internal

template <int D>
absl::StatusOr<ConformedMesh<D>> Conform(const Grid<D>& grid, Partition<D> partition, const BandFlags<D>& flags,
                                         MoveRule rule, double max_error, const Monitor* monitor,
                                         const std::type_identity_t<FarPointsCheck<D>>& far, Partition<D>* balanced) {
  ARISO_RETURN_IF_ERROR(CheckElementGrid<D>(partition.dims));
  if (monitor != nullptr) monitor->Progress("conform", 0.0);  // rounds: no known total
  conform_internal::Conformer<D> conformer(grid, std::move(partition), flags, rule, max_error, monitor, far);
  return conformer.Run(balanced);
}

template absl::StatusOr<ConformedMesh<3>> Conform<3>(const Grid<3>&, Partition<3>, const BandFlags<3>&, MoveRule,
                                                     double, const Monitor*, const FarPointsCheck<3>&, Partition<3>*);
template absl::StatusOr<ConformedMesh<4>> Conform<4>(const Grid<4>&, Partition<4>, const BandFlags<4>&, MoveRule,
                                                     double, const Monitor*, const FarPointsCheck<4>&, Partition<4>*);

}  // namespace ariso
