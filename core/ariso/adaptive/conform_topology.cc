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
    ForEachMarked<D>(unsafe_, dims_, set_.boxes[static_cast<size_t>(roots[static_cast<size_t>(k)])], [&](int64_t w) {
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
    if (!mono.HasMPFlipped(labels, unsafe_, set_.boxes[static_cast<size_t>(roots[static_cast<size_t>(k)])], v))
      return false;
  }
  return true;
}

template <int D>
void Conformer<D>::KeepTopology(const std::vector<int64_t>& touched, bool all, Halving& halve) {
  // The flips to test: every unsafe one (all), or those touched and their
  // dependents, in vertex order.
  std::vector<int64_t> tests;
  if (all) {
    for (const MoveRecord& m : moves_) {
      if (unsafe_.Contains(m.from)) tests.push_back(m.from);
    }
  } else {
    for (int64_t v : touched) {
      if (unsafe_.Contains(v) && !queued_.Contains(v)) {
        queued_.Insert(v);
        tests.push_back(v);
      }
      ForEachNewDependent(v, [&](int64_t w) { tests.push_back(w); });
    }
    std::sort(tests.begin(), tests.end());
    for (int64_t v : tests) queued_.Erase(v);
  }
  // First all tested in parallel as if none before them were refused, then
  // walked in order, tested again where a refusal before it changed what
  // its test reads (its dependents, marked in queued_; those not in
  // `tests` join the walk): the sequential verdicts (docs/adaptive.md,
  // "Rounds").
  std::vector<uint8_t> keeps(tests.size());
  tbb::parallel_for(tbb::blocked_range<size_t>(0, tests.size(), 16), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t k = r.begin(); k < r.end(); ++k) keeps[k] = unsafe_.Contains(tests[k]) && FlipKeepsTopology(tests[k]);
  });
  std::priority_queue<int64_t, std::vector<int64_t>, std::greater<>> joined;
  for (size_t k = 0; k < tests.size() || !joined.empty();) {
    const bool listed = joined.empty() || (k < tests.size() && tests[k] < joined.top());
    const int64_t v = listed ? tests[k] : joined.top();
    bool keep = listed && keeps[k] != 0;
    if (listed) {
      ++k;
    } else {
      joined.pop();
    }
    if (queued_.Contains(v)) {  // all joined ones are
      queued_.Erase(v);
      keep = unsafe_.Contains(v) && FlipKeepsTopology(v);
    }
    if (keep || !unsafe_.Contains(v)) continue;
    Refine(*Find(v), halve);
    unsafe_.Erase(v);
    ForEachNewDependent(v, [&](int64_t w) {
      if (!std::binary_search(tests.begin(), tests.end(), w)) joined.push(w);
    });
  }
}

template int Conformer<3>::RootsAround(int64_t, std::array<int32_t, 8>&) const;
template int Conformer<4>::RootsAround(int64_t, std::array<int32_t, 16>&) const;
template std::vector<int64_t> Conformer<3>::ClassifyMoves(const std::vector<int64_t>&, Halving&);
template std::vector<int64_t> Conformer<4>::ClassifyMoves(const std::vector<int64_t>&, Halving&);
template void Conformer<3>::KeepTopology(const std::vector<int64_t>&, bool, Halving&);
template void Conformer<4>::KeepTopology(const std::vector<int64_t>&, bool, Halving&);

}  // namespace ariso::conform_internal
