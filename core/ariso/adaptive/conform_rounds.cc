// Conform's steps 3-4 (the preprocessing split and the contraction) of a
// round, over the whole partition or around what the last refinement
// changed (conformer.h; docs/adaptive.md, "Rounds").
#include <algorithm>
#include <limits>

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include "ariso/adaptive/conformer.h"
#include "ariso/adaptive/contract.h"
#include "ariso/base/status_macros.h"

namespace ariso::conform_internal {
namespace {

// Inserts into `set` the vertices f(k, out) appends to `out` for k in
// [0, n), called in parallel; set.Take() then has them sorted and each once
// (so the same for any thread count). Boxes next to each other make many of
// the same vertices; a set drops the repeats as they come, where sorting
// the threads' lists took mri_t1_chris 0.27 of 0.63 s.
template <class F>
void Gather(SharedVertexSet& set, size_t n, F&& f) {
  tbb::enumerable_thread_specific<std::vector<int64_t>> local;
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 1024), [&](const tbb::blocked_range<size_t>& r) {
    std::vector<int64_t>& out = local.local();
    for (size_t k = r.begin(); k < r.end(); ++k) {
      f(k, out);
      for (int64_t v : out) set.Insert(v);
      out.clear();
    }
  });
}

}  // namespace

template <int D>
std::vector<int32_t> Conformer<D>::Surroundings(const std::vector<int32_t>& seeds, int rings) {
  for (int32_t id : ringed_) ring_[static_cast<size_t>(id)] = -1;
  ring_.resize(set_.boxes.size(), -1);
  std::vector<int32_t> ids;
  for (int32_t id : seeds) {
    if (!set_.alive[static_cast<size_t>(id)] || ring_[static_cast<size_t>(id)] >= 0) continue;
    ring_[static_cast<size_t>(id)] = 0;
    ids.push_back(id);
  }
  for (size_t k = 0; k < ids.size(); ++k) {
    if ((k & 1023) == 0 && Cancelled()) break;
    const int32_t id = ids[k];
    if (ring_[static_cast<size_t>(id)] >= rings) continue;
    set_.index.ForEachNeighbour(set_.boxes[static_cast<size_t>(id)], id, [&](int32_t n) {
      if (ring_[static_cast<size_t>(n)] >= 0) return;
      ring_[static_cast<size_t>(n)] = static_cast<int8_t>(ring_[static_cast<size_t>(id)] + 1);
      ids.push_back(n);
    });
  }
  ringed_ = ids;
  std::sort(ids.begin(), ids.end());
  return ids;
}

template <int D>
absl::Status Conformer<D>::SplitAndContract(const std::vector<int32_t>& region, bool all,
                                            std::vector<int64_t>& changed) {
  const auto ring = [&](int32_t id) { return all ? 0 : ring_[static_cast<size_t>(id)]; };
  // The vertices the old splits of re-split boxes made (their moves may go),
  // and those of boxes halved since (dead now, covered by ring 0). When all
  // is split again, every move not found again goes.
  std::vector<int64_t> stale;
  for (size_t id = 0; id < split_.size(); ++id) {
    if (split_[id] && !set_.alive[id]) {
      if (!all) AppendCreated(set_.boxes[id], axes_[id], dims_, stale);
      split_[id] = 0;
    }
  }
  for (int32_t id : region) {
    if (!all && static_cast<size_t>(id) < split_.size() && split_[static_cast<size_t>(id)] && ring(id) <= kResplitRing)
      AppendCreated(set_.boxes[static_cast<size_t>(id)], axes_[static_cast<size_t>(id)], dims_, stale);
  }
  axes_.resize(set_.boxes.size(), 0);
  split_.resize(set_.boxes.size(), 0);
  std::vector<int32_t> resplit;
  for (int32_t id : region) {
    if (ring(id) <= kResplitRing || !split_[static_cast<size_t>(id)]) resplit.push_back(id);
  }
  tbb::parallel_for(tbb::blocked_range<size_t>(0, resplit.size(), 4096), [&](const tbb::blocked_range<size_t>& r) {
    if (Cancelled()) return;
    for (size_t k = r.begin(); k < r.end(); ++k) {
      const auto id = static_cast<size_t>(resplit[k]);
      axes_[id] = static_cast<uint8_t>(SplitAxes(set_.index, set_.boxes, set_.boxes[id]));
      split_[id] = 1;
    }
  });
  ARISO_RETURN_IF_ERROR(CheckCancelled());
  // The vertices the new splits made where pieces changed (on boxes of
  // rings 0-1: a vertex elsewhere that did not hang still does not). Those
  // of re-split boxes are on them; of those the region's ring-2 boxes make,
  // the ones on a re-split box.
  Gather(queued_, region.size(), [&](size_t k, std::vector<int64_t>& out) {
    const int32_t id = region[k];
    const size_t before = out.size();
    AppendCreated(set_.boxes[static_cast<size_t>(id)], axes_[static_cast<size_t>(id)], dims_, out);
    if (ring(id) <= kResplitRing) return;
    out.erase(std::remove_if(out.begin() + static_cast<std::ptrdiff_t>(before), out.end(),
                             [&](int64_t v) { return !OnResplitBox(At(v)); }),
              out.end());
  });
  // As vertex slots (a move's, 4 bytes: Conform takes grids of at most 2^32
  // vertices): over all, this list is as long as the moves.
  std::vector<uint32_t> created = queued_.Take<uint32_t>();
  // (Over the whole partition, the vertices followed are those made.)
  std::vector<uint32_t> follow;
  if (all) {
    follow = std::move(created);
  } else {
    // And the moves whose chain (inside the box from `to` to `from`: every
    // move lowers coordinates only) touches a re-split box.
    // A move that is not chained has `from` on a box touching the re-split
    // one its vertex or target is on: on a re-split box it is followed, on
    // one of ring 2 if its target is on a re-split box.
    Gather(queued_, region.size(), [&](size_t k, std::vector<int64_t>& out) {
      const int32_t id = region[k];
      const bool resplit_box = ring(id) <= kResplitRing;
      ForEachMarked<D>(moved_, dims_, set_.boxes[static_cast<size_t>(id)], [&](int64_t v) {
        const MoveRecord& m = *Find(v);
        if (!m.chained && (resplit_box || OnResplitBox(At(m.to)))) out.push_back(v);
      });
    });
    MarkResplitBlocks(region);
    Gather(queued_, moves_.size(), [&](size_t k, std::vector<int64_t>& out) {
      if (moves_[k].chained && ChainTouchesResplit(moves_[k])) out.push_back(moves_[k].from);
    });
    tbb::parallel_for(size_t{0}, created.size(), [&](size_t k) { queued_.Insert(created[k]); });
    follow = queued_.Take<uint32_t>();
  }
  // A vertex that no split makes any more does not move (over all, every
  // followed vertex was made).
  std::sort(stale.begin(), stale.end());
  std::vector<uint8_t> live;
  if (!all) {
    live.resize(follow.size());
    tbb::parallel_for(size_t{0}, follow.size(), [&](size_t k) {
      live[k] = std::binary_search(created.begin(), created.end(), follow[k]) ||
                !std::binary_search(stale.begin(), stale.end(), follow[k]);
    });
  }
  // The moves of the followed vertices that move, in their order (by `from`).
  // Each part reserves room for a record per vertex, 1 MiB at 2^16: mapped
  // from the system and resident only as written (resident_memory.h), so a
  // part copied into `found` goes back at once. Parts of 4096 stayed in the
  // allocator's arenas once freed, beside `found`: 19 MB (of 24-byte
  // records) at the peak of mri_t1_chris with its band [45, 65].
  constexpr size_t kChunk = size_t{1} << 16;
  std::vector<std::vector<MoveRecord>> parts((follow.size() + kChunk - 1) / kChunk);
  tbb::parallel_for(size_t{0}, parts.size(), [&](size_t p) {
    if (Cancelled()) return;
    parts[p].reserve(std::min(follow.size(), (p + 1) * kChunk) - p * kChunk);
    for (size_t k = p * kChunk; k < std::min(follow.size(), (p + 1) * kChunk); ++k) {
      if (!all && !live[k]) continue;
      Coord<D> to{};
      int steps = 0;
      const int64_t host = FollowMoves<D>(pieces_, At(follow[k]), to, steps);
      if (host < 0) continue;
      parts[p].push_back(
          {follow[k], CornerSlot(VertexId<D>(dims_, to)), SplitPieces<D>::BoxOf(host), steps > 1 ? 1 : 0});
    }
  });
  ARISO_RETURN_IF_ERROR(CheckCancelled());
  std::vector<MoveRecord> found = Concatenate(parts);
  // Merge: the old records of vertices neither followed nor stale stay,
  // copied a run at a time (a local round follows few of them: copied one
  // by one, 805k records took mri_t1_chris 0.16 s in 18 rounds). Over the
  // whole partition no old record stays: the moves are those found.
  std::vector<MoveRecord>& merged = spare_moves_;
  merged.clear();
  if (!all) merged.reserve(moves_.size() + found.size() / 4);
  size_t i = 0, s = 0, f = 0;
  const auto gone = [&](int64_t v) {
    changed.push_back(v);
    moved_.Erase(v);
  };
  // The old records before vertex v, not followed: kept, or every one gone
  // when all is split again.
  const auto pass_until = [&](int64_t v) {
    if (i == moves_.size() || moves_[i].from >= v) return;
    const auto end = std::lower_bound(moves_.begin() + static_cast<std::ptrdiff_t>(i), moves_.end(), v,
                                      [](const MoveRecord& m, int64_t x) { return m.from < x; });
    const auto j = static_cast<size_t>(end - moves_.begin());
    if (all) {
      for (; i < j; ++i) gone(moves_[i].from);
    } else {
      merged.insert(merged.end(), moves_.begin() + static_cast<std::ptrdiff_t>(i), end);
      i = j;
    }
  };
  for (size_t k = 0;; ++k) {
    const int64_t new_v = k < follow.size() ? follow[k] : std::numeric_limits<int64_t>::max();
    for (; s < stale.size() && stale[s] < new_v; ++s) {  // not followed and stale: gone
      pass_until(stale[s]);
      if (i < moves_.size() && moves_[i].from == stale[s]) gone(moves_[i++].from);
    }
    pass_until(new_v);
    if (k == follow.size()) break;
    const bool had = i < moves_.size() && moves_[i].from == new_v;
    if (f < found.size() && found[f].from == new_v) {
      if (!all) merged.push_back(found[f]);
      moved_.Insert(new_v);
      if (!had || !(moves_[i] == found[f])) changed.push_back(new_v);
      ++f;
    } else if (had) {
      gone(new_v);
    }
    i += had;
  }
  if (all) {
    moves_ = std::move(found);
  } else {
    moves_.swap(merged);  // the old array serves the next local round
  }
  moved_.Index();
  return absl::OkStatus();
}

template std::vector<int32_t> Conformer<3>::Surroundings(const std::vector<int32_t>&, int);
template std::vector<int32_t> Conformer<4>::Surroundings(const std::vector<int32_t>&, int);
template absl::Status Conformer<3>::SplitAndContract(const std::vector<int32_t>&, bool, std::vector<int64_t>&);
template absl::Status Conformer<4>::SplitAndContract(const std::vector<int32_t>&, bool, std::vector<int64_t>&);

}  // namespace ariso::conform_internal
