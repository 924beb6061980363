// Which sign-changing moves stand (conformer.h): the move classes of the
// rule and, without a band, the topology test of each unsafe move, taken
// again where its premise changed (docs/adaptive.md, move rule 2).
#include <algorithm>
#include <functional>
#include <queue>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "ariso/adaptive/conformer.h"

namespace ariso::conform_internal {

template <int D>
std::vector<int64_t> Conformer<D>::ClassifyMoves(const std::vector<int64_t>& changed, Halving& halve) {
  const SignLabels<D>& lo = flags_.lo;
  const SignLabels<D>& hi = flags_.labels_hi();
  std::vector<int64_t> touched;
  for (int64_t v : changed) {
    const bool was = unsafe_.Contains(v);
    unsafe_.Erase(v);
    const MoveRecord* m = Find(v);
    if (m != nullptr && rule_ != MoveRule::kPaper) {
      // Safe: both ends on the same side of every threshold in the band.
      const bool below = !lo.AtVertex(m->from) && !lo.AtVertex(m->to),
                 above = hi.AtVertex(m->from) && hi.AtVertex(m->to);
      if (!below && !above) {
        if (rule_ == MoveRule::kStrict || (max_error_ > 0 && error_.MoveError(At(m->from), At(m->to)) > max_error_)) {
          Refine(*m, halve);
        } else {
          unsafe_.Insert(v);
        }
      }
    }
    if (was || unsafe_.Contains(v)) touched.push_back(v);
  }
  return touched;
}

template <int D>
int Conformer<D>::RootsAround(int64_t v, std::array<int32_t, (1 << D)>& roots) const {
  std::array<int32_t, (1 << D)> around{};
  const int n = set_.index.BoxesAt(At(v), around);
  for (int k = 0; k < n; ++k) roots[static_cast<size_t>(k)] = set_.root[static_cast<size_t>(around[k])];
  std::sort(roots.begin(), roots.begin() + n);
  return static_cast<int>(std::unique(roots.begin(), roots.begin() + n) - roots.begin());
}

template <int D>
template <class F>
void Conformer<D>::ForEachNewDependent(int64_t v, F&& f) {
  std::array<int32_t, (1 << D)> roots;
  const int n = RootsAround(v, roots);
  for (int k = 0; k < n; ++k) {
    ForEachMarked<D>(unsafe_, dims_, partition_.boxes[static_cast<size_t>(roots[static_cast<size_t>(k)])],
                     [&](int64_t w) {
                       if (w > v && !queued_.Contains(w)) {
                         queued_.Insert(w);
                         f(w);
                       }
                     });
  }
}

template <int D>
bool Conformer<D>::FlipKeepsTopology(int64_t v) {
  auto& [simple, mono] = tests_.local();
  const SignLabels<D>& labels = flags_.lo;
  const auto plus = [&](int64_t i) { return labels.AtVertex(i) != (i < v && unsafe_.Contains(i)); };
  if (!simple(dims_, v, plus)) return false;
  std::array<int32_t, (1 << D)> roots;
  const int n = RootsAround(v, roots);
  for (int k = 0; k < n; ++k) {
    if (!mono.HasMPFlipped(labels, unsafe_, partition_.boxes[static_cast<size_t>(roots[static_cast<size_t>(k)])], v))
      return false;
  }
  return true;
}

template <int D>
void Conformer<D>::KeepTopology(const std::vector<int64_t>& touched, bool all, Halving& halve) {
  if (all) {
    // Every unsafe flip, in vertex order (touched is): first all tested in
    // parallel as if none before them were refused, then walked in order,
    // tested again where a refusal before it changed what its test reads
    // (its dependents): the sequential verdicts (docs/adaptive.md, "Rounds").
    std::vector<uint8_t> keeps(touched.size());
    tbb::parallel_for(tbb::blocked_range<size_t>(0, touched.size(), 256), [&](const tbb::blocked_range<size_t>& r) {
      for (size_t k = r.begin(); k < r.end(); ++k)
        keeps[k] = unsafe_.Contains(touched[k]) && FlipKeepsTopology(touched[k]);
    });
    for (size_t k = 0; k < touched.size(); ++k) {
      const int64_t v = touched[k];
      bool keep = keeps[k] != 0;
      if (queued_.Contains(v)) {
        queued_.Erase(v);
        keep = FlipKeepsTopology(v);
      }
      if (keep || !unsafe_.Contains(v)) continue;
      Refine(*Find(v), halve);
      unsafe_.Erase(v);
      ForEachNewDependent(v, [](int64_t) {});
    }
    return;
  }
  // Around what changed: in vertex order, each with the flips before it,
  // a refusal queueing the flips whose test reads it.
  std::priority_queue<int64_t, std::vector<int64_t>, std::greater<>> queue;
  const auto push = [&](int64_t w) { queue.push(w); };
  for (int64_t v : touched) {
    if (unsafe_.Contains(v) && !queued_.Contains(v)) {
      queued_.Insert(v);
      queue.push(v);
    }
    ForEachNewDependent(v, push);
  }
  while (!queue.empty()) {
    const int64_t v = queue.top();
    queue.pop();
    queued_.Erase(v);
    if (!unsafe_.Contains(v)) continue;
    if (FlipKeepsTopology(v)) continue;
    Refine(*Find(v), halve);
    unsafe_.Erase(v);
    ForEachNewDependent(v, push);
  }
}

template int Conformer<3>::RootsAround(int64_t, std::array<int32_t, 8>&) const;
template int Conformer<4>::RootsAround(int64_t, std::array<int32_t, 16>&) const;
template std::vector<int64_t> Conformer<3>::ClassifyMoves(const std::vector<int64_t>&, Halving&);
template std::vector<int64_t> Conformer<4>::ClassifyMoves(const std::vector<int64_t>&, Halving&);
template void Conformer<3>::KeepTopology(const std::vector<int64_t>&, bool, Halving&);
template void Conformer<4>::KeepTopology(const std::vector<int64_t>&, bool, Halving&);

}  // namespace ariso::conform_internal
