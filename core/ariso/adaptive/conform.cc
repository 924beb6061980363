#include "ariso/adaptive/conform.h"

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <numeric>
#include <queue>
#include <span>
#include <type_traits>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include "ariso/adaptive/balance.h"
#include "ariso/adaptive/box_error.h"
#include "ariso/adaptive/contract.h"
#include "ariso/adaptive/monotonicity.h"
#include "ariso/adaptive/move_check.h"
#include "ariso/adaptive/preprocess_split.h"
#include "ariso/adaptive/simple_vertex.h"
#include "ariso/base/concatenate.h"
#include "ariso/base/status_macros.h"
#include "ariso/base/vertex_set.h"

namespace ariso {
namespace {

// The label of grid vertex `i` (a linear id: rows of x are y-, then z-major).
template <int D>
bool Label(const SignLabels<D>& labels, int64_t i) {
  const int64_t nx = labels.dims[0];
  return labels.Get(i / nx, i % nx);
}

// A hanging vertex's move, by linear vertex ids; Conform keeps them sorted
// by `from`. 24 bytes.
struct MoveRecord {
  int64_t from = 0, to = 0;
  int32_t host = 0;     // the balanced box whose piece's face held `from`
  int32_t chained = 0;  // 1: more than one move (its target hung too)
  bool operator==(const MoveRecord&) const = default;
};

// What a round may change, around the boxes the last refinement changed
// (ring 0; docs/adaptive.md, "Rounds"): the split of the boxes of rings
// 0-1 (a box's split depends on the boxes touching it), and so the moves of
// the vertices on them (made by boxes of rings 0-2), of the moves whose
// vertex or target is on them (their vertex is on a box of rings 0-2), and
// of the chains of moves that reach them.
constexpr int kResplitRing = 1;
constexpr int kCreatorRing = 2;

// Calls f(v) for every vertex v of `set` in the closure of `box`, in
// increasing order.
template <int D, class F>
void ForEachMarked(const VertexSet& set, const std::array<int64_t, D>& dims, const Box<D>& box, F&& f) {
  Coord<D> lo = box.lo, end = box.hi;
  for (int a = 1; a < D; ++a) ++end[a];
  end[0] = lo[0] + 1;
  const int width = box.size(0) + 1;  // at most 33
  ForEachIn(lo, end, [&](const Coord<D>& row) {
    const int64_t first = VertexId<D>(dims, row);
    for (uint64_t bits = set.Bits64(first) & ((uint64_t{1} << width) - 1); bits != 0; bits &= bits - 1)
      f(first + std::countr_zero(bits));
  });
}

// Times a round, until the end of its loop iteration.
class RoundClock {
 public:
  explicit RoundClock(ConformRound& round) : round_(round) {}
  ~RoundClock() { round_.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count(); }

 private:
  ConformRound& round_;
  const std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

// Balance, split and contraction of a box partition that only ever has
// boxes halved, kept up to date round by round: only what a refinement can
// change is computed again, so every round's moves and elements are those a
// computation from scratch would give.
template <int D>
class Conformer {
 public:
  Conformer(const Grid<D>& grid, const Partition<D>& partition, const BandFlags<D>& flags, MoveRule rule,
            double max_error, const Monitor* monitor, const FarPointsCheck<D>& far)
      : grid_(grid),
        partition_(partition),
        flags_(flags),
        rule_(rule),
        max_error_(max_error),
        monitor_(monitor),
        far_(far),
        dims_(partition.dims),
        set_(partition, monitor),
        error_(grid, flags.overlay, flags.band),
        moved_(grid.num_vertices()),
        unsafe_(grid.num_vertices()),
        queued_(grid.num_vertices()),
        marked_(grid.num_vertices()) {
    for (int a = 0; a < D; ++a) blocks_[a] = (dims_[a] - 1 + BoxIndex<D>::kSide - 1) >> BoxIndex<D>::kShift;
  }

  absl::StatusOr<ConformedMesh<D>> Run(Partition<D>* balanced);

 private:
  using Halving = std::map<int32_t, unsigned>;  // boxes to halve, with the axes to halve them along

  bool Cancelled() const { return IsCancelled(monitor_); }
  absl::Status CheckCancelled() const { return ariso::CheckCancelled(monitor_, "conforming"); }
  Coord<D> At(int64_t v) const { return VertexCoord<D>(dims_, v); }

  // The alive boxes within `rings` rings of `seeds` (ring 0), each once,
  // with their rings in ring_.
  std::vector<int32_t> Surroundings(const std::vector<int32_t>& seeds, int rings);
  // Steps 3-4 over the boxes `region` (the whole partition when `all`):
  // split axes, the vertices the split made, their moves; the records that
  // changed go to `changed` (by `from`, sorted).
  absl::Status SplitAndContract(const std::vector<int32_t>& region, bool all, std::vector<int64_t>& changed);
  // Sorts the changed moves into safe, refused (strict rule, error bound:
  // into `halve`) and unsafe (unsafe_); the vertices whose unsafe status
  // or move changed are returned.
  std::vector<int64_t> ClassifyMoves(const std::vector<int64_t>& changed, Halving& halve);
  // Without a band: the unsafe moves whose flip does not keep the topology
  // go to `halve` (docs/adaptive.md, move rule 2), tested in vertex order
  // as if every unsafe flip before each were made; `touched` lists the
  // unsafe vertices whose premise may have changed (all: every one).
  void KeepTopology(const std::vector<int64_t>& touched, bool all, Halving& halve);
  // Calls f(pick, piece) for the pieces of box `id`, in piece order.
  template <class F>
  void ForEachPiece(int32_t id, F&& f) const {
    const unsigned axes = axes_[static_cast<size_t>(id)];
    for (unsigned pick = 0; pick < (1u << D); ++pick) {
      if ((pick & ~axes) == 0) f(pick, pieces_.Piece(int64_t{id} << D | pick));
    }
  }
  // The element of a piece: its corners through the moves (`moved`: one
  // of them moved).
  ElementCorners<D> ElementOf(const Box<D>& piece, bool& moved) const;
  // The elements of boxes `ids` that keep(corners) accepts, in piece order.
  template <class Keep>
  Elements<D> MakeElements(const std::vector<int32_t>& ids, Keep&& keep) const;
  // Elements with the pieces they come from and the pieces' ids (SplitPieces).
  struct CheckedElements {
    std::vector<ElementCorners<D>> elements;
    std::vector<Box<D>> pieces;
    std::vector<int64_t> ids;
  };
  // Appends the elements of box `id`'s pieces that keep(corners, whether a
  // corner moved) accepts, in piece order.
  template <class Keep>
  void AppendPieceElements(int32_t id, Keep&& keep, CheckedElements& out) const;
  // The elements with at least D distinct corners among those of `of`
  // (those of `of` with D distinct corners among them), in piece order.
  // Only the boxes `among` (ids) are looked at.
  // Pieces `skip` (sorted ids) are left out; without `whole`, only the
  // elements themselves are given.
  CheckedElements Sharing(const std::vector<ElementCorners<D>>& of, std::span<const int32_t> among,
                          std::span<const int64_t> skip, bool whole);
  // The exact local check (move_check.h) of `suspects` (in piece order),
  // with the elements of boxes `among`; failures to `halve`.
  absl::Status CheckElements(CheckedElements suspects, std::span<const int32_t> among, Halving& halve);
  // The check of the elements with a moved corner whose check can have
  // changed since the boxes `dirty` changed (every one when `all`).
  absl::Status CheckMovedElements(const std::vector<int32_t>& dirty, bool all, Halving& halve);
  // The error bound checked (far_points.h) around `dirty` (or everywhere).
  absl::Status CheckError(const std::vector<int32_t>& dirty, bool all, Halving& halve);
  // Whether a box of rings 0 to kResplitRing (of the last Surroundings) has
  // vertex v in its closure.
  bool OnResplitBox(const Coord<D>& v) const {
    for (int d = 0; d < (1 << D); ++d) {
      const int32_t id = set_.index.OwnerAround(v, d);
      if (id >= 0 && ring_[static_cast<size_t>(id)] >= 0 && ring_[static_cast<size_t>(id)] <= kResplitRing) return true;
    }
    return false;
  }
  // Marks the index blocks (box_index.h) of the boxes of rings 0 to
  // kResplitRing among `region`, and unmarks the last round's.
  void MarkResplitBlocks(const std::vector<int32_t>& region) {
    constexpr int kShift = BoxIndex<D>::kShift;
    const auto block_id = [&](const std::array<int64_t, D>& b) { return LinearId(blocks_, b); };
    if (resplit_blocks_.empty()) {
      int64_t n = 1;
      for (int a = 0; a < D; ++a) n *= blocks_[a];
      resplit_blocks_.assign(static_cast<size_t>(n), 0);
    }
    for (int64_t b : marked_blocks_) resplit_blocks_[static_cast<size_t>(b)] = 0;
    marked_blocks_.clear();
    for (int32_t id : region) {
      if (ring_[static_cast<size_t>(id)] > kResplitRing) continue;
      const Box<D>& box = set_.boxes[static_cast<size_t>(id)];
      std::array<int64_t, D> lo{}, end{};
      for (int a = 0; a < D; ++a) {
        lo[a] = box.lo[a] >> kShift;
        end[a] = ((box.hi[a] - 1) >> kShift) + 1;
      }
      ForEachIn(lo, end, [&](const std::array<int64_t, D>& b) {
        uint8_t& mark = resplit_blocks_[static_cast<size_t>(block_id(b))];
        if (!mark) marked_blocks_.push_back(block_id(b));
        mark = 1;
      });
    }
  }
  // Whether such a box owns a cube around a vertex of m's chain.
  bool ChainTouchesResplit(const MoveRecord& m) const {
    const Coord<D> from = At(m.from);
    if (!m.chained) return OnResplitBox(from) || OnResplitBox(At(m.to));
    Coord<D> lo = At(m.to), hi{};
    for (int a = 0; a < D; ++a) {
      lo[a] = std::max(lo[a] - 1, 0);
      hi[a] = static_cast<int32_t>(std::min<int64_t>(from[a] + 1, dims_[a] - 1));
    }
    // First by blocks: most chains lie far from every re-split box.
    constexpr int kShift = BoxIndex<D>::kShift;
    std::array<int64_t, D> b_lo{}, b_end{};
    for (int a = 0; a < D; ++a) {
      b_lo[a] = lo[a] >> kShift;
      b_end[a] = ((hi[a] - 1) >> kShift) + 1;
    }
    bool near = false;
    ForEachIn(b_lo, b_end, [&](const std::array<int64_t, D>& b) {
      near = near || resplit_blocks_[static_cast<size_t>(LinearId(blocks_, b))] != 0;
    });
    if (!near) return false;
    bool touches = false;
    ForEachIn(lo, hi, [&](const Coord<D>& c) {
      if (touches) return;
      const int32_t id = set_.index.Owner(c);
      touches = ring_[static_cast<size_t>(id)] >= 0 && ring_[static_cast<size_t>(id)] <= kResplitRing;
    });
    return touches;
  }
  void Refine(const MoveRecord& m, Halving& halve) const {
    halve[m.host] |= set_.boxes[static_cast<size_t>(m.host)].InteriorAxes(At(m.from));
  }
  const MoveRecord* Find(int64_t v) const {
    return moved_.Contains(v) ? &moves_[static_cast<size_t>(moved_.Rank(v))] : nullptr;
  }
  // The unsafe vertices after `v` whose test (KeepTopology) reads v's flip:
  // those on the partition's boxes around v (their MP) and next to v.
  void QueueDependents(int64_t v, std::priority_queue<int64_t, std::vector<int64_t>, std::greater<>>& queue);

  const Grid<D>& grid_;
  const Partition<D>& partition_;
  const BandFlags<D>& flags_;
  const MoveRule rule_;
  const double max_error_;
  const Monitor* monitor_;
  const FarPointsCheck<D>& far_;
  const std::array<int64_t, D> dims_;
  BoxSet<D> set_;
  const BoxError<D> error_;
  std::vector<uint8_t> axes_;      // per box: its split axes (once split)
  std::vector<uint8_t> split_;     // per box: 1 while axes_ holds its split
  std::vector<MoveRecord> moves_;  // sorted by from
  VertexSet moved_;                // their `from`s
  VertexSet unsafe_;               // sign-changing moves' `from`s that stand unless refused
  VertexSet queued_;               // KeepTopology's queue
  VertexSet marked_;               // Sharing's
  Coord<D> reach_{};               // the longest move along each axis
  const SplitPieces<D> pieces_{set_.boxes, set_.index, axes_};
  std::array<int64_t, D> blocks_{};      // blocks of BoxIndex<D>::kSide cubes per axis
  std::vector<uint8_t> resplit_blocks_;  // per index block: MarkResplitBlocks
  std::vector<int64_t> marked_blocks_;
  std::vector<int8_t> ring_;     // per box: its ring in the last Surroundings, or -1
  std::vector<int32_t> ringed_;  // the boxes whose ring_ is set
  SimpleVertexTest<D> simple_;   // its memo serves every round
  BlockMonotonicity<D> mono_;
};

template <int D>
std::vector<int32_t> Conformer<D>::Surroundings(const std::vector<int32_t>& seeds, int rings) {
  for (int32_t id : ringed_) ring_[static_cast<size_t>(id)] = -1;
  ring_.resize(set_.boxes.size(), -1);
  std::vector<int32_t> ids, neighbours;
  for (int32_t id : seeds) {
    if (!set_.alive[static_cast<size_t>(id)] || ring_[static_cast<size_t>(id)] >= 0) continue;
    ring_[static_cast<size_t>(id)] = 0;
    ids.push_back(id);
  }
  for (size_t k = 0; k < ids.size(); ++k) {
    if ((k & 1023) == 0 && Cancelled()) break;
    const int32_t id = ids[k];
    if (ring_[static_cast<size_t>(id)] >= rings) continue;
    set_.index.Neighbours(set_.boxes[static_cast<size_t>(id)], id, neighbours);
    for (int32_t n : neighbours) {
      if (ring_[static_cast<size_t>(n)] >= 0) continue;
      ring_[static_cast<size_t>(n)] = static_cast<int8_t>(ring_[static_cast<size_t>(id)] + 1);
      ids.push_back(n);
    }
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
  // and those of boxes halved since (dead now, covered by ring 0).
  std::vector<int64_t> stale;
  for (size_t id = 0; id < split_.size(); ++id) {
    if (split_[id] && !set_.alive[id]) {
      AppendCreated(set_.boxes[id], axes_[id], dims_, stale);
      split_[id] = 0;
    }
  }
  for (int32_t id : region) {
    if (static_cast<size_t>(id) < split_.size() && split_[static_cast<size_t>(id)] && ring(id) <= kResplitRing)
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
  // rings 0-1: a vertex elsewhere that did not hang still does not).
  std::vector<int64_t> created;
  for (int32_t id : region) {
    if (ring(id) <= kCreatorRing)
      AppendCreated(set_.boxes[static_cast<size_t>(id)], axes_[static_cast<size_t>(id)], dims_, created);
  }
  if (!all) std::erase_if(created, [&](int64_t v) { return !OnResplitBox(At(v)); });
  tbb::parallel_sort(created.begin(), created.end());
  created.erase(std::unique(created.begin(), created.end()), created.end());
  std::vector<int64_t> follow = created;
  std::sort(stale.begin(), stale.end());
  std::vector<uint8_t> live(follow.size(), 1);
  if (!all) {
    // And the moves whose chain (inside the box from `to` to `from`: every
    // move lowers coordinates only) touches a re-split box.
    // A move that is not chained has `from` on a box touching the re-split
    // one its vertex or target is on.
    for (int32_t id : region) {
      ForEachMarked<D>(moved_, dims_, set_.boxes[static_cast<size_t>(id)], [&](int64_t v) {
        const MoveRecord& m = *Find(v);
        if (!m.chained && ChainTouchesResplit(m)) follow.push_back(v);
      });
    }
    MarkResplitBlocks(region);
    for (const MoveRecord& m : moves_) {
      if (m.chained && ChainTouchesResplit(m)) follow.push_back(m.from);
    }
    std::sort(follow.begin(), follow.end());
    follow.erase(std::unique(follow.begin(), follow.end()), follow.end());
    // A vertex that no split makes any more does not move.
    live.assign(follow.size(), 1);
    for (size_t k = 0; k < follow.size(); ++k) {
      live[k] = std::binary_search(created.begin(), created.end(), follow[k]) ||
                !std::binary_search(stale.begin(), stale.end(), follow[k]);
    }
  }
  std::vector<MoveRecord> found(follow.size());
  std::vector<uint8_t> moves(follow.size(), 0);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, follow.size(), 4096), [&](const tbb::blocked_range<size_t>& r) {
    if (Cancelled()) return;
    for (size_t k = r.begin(); k < r.end(); ++k) {
      if (!live[k]) continue;
      Coord<D> to{};
      int steps = 0;
      const int64_t host = FollowMoves<D>(pieces_, At(follow[k]), to, steps);
      if (host < 0) continue;
      found[k] = {follow[k], VertexId<D>(dims_, to), SplitPieces<D>::BoxOf(host), steps > 1 ? 1 : 0};
      moves[k] = 1;
    }
  });
  ARISO_RETURN_IF_ERROR(CheckCancelled());
  // Merge: the old records of vertices neither followed nor stale stay.
  std::vector<MoveRecord> merged;
  merged.reserve(moves_.size() + follow.size() / 4);
  size_t i = 0, k = 0, s = 0;
  while (i < moves_.size() || k < follow.size()) {
    const int64_t old_v = i < moves_.size() ? moves_[i].from : std::numeric_limits<int64_t>::max();
    const int64_t new_v = k < follow.size() ? follow[k] : std::numeric_limits<int64_t>::max();
    if (old_v < new_v) {  // not followed: gone if stale
      while (s < stale.size() && stale[s] < old_v) ++s;
      if (s < stale.size() && stale[s] == old_v) {
        changed.push_back(old_v);
        moved_.Erase(old_v);
      } else {
        merged.push_back(moves_[i]);
      }
      ++i;
      continue;
    }
    const bool had = old_v == new_v;
    if (moves[k]) {
      merged.push_back(found[k]);
      moved_.Insert(new_v);
      if (!had || !(moves_[i] == found[k])) changed.push_back(new_v);
    } else if (had) {
      moved_.Erase(new_v);
      changed.push_back(new_v);
    }
    i += had;
    ++k;
  }
  moves_ = std::move(merged);
  moved_.Index();
  return absl::OkStatus();
}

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
      const bool below = !Label(lo, m->from) && !Label(lo, m->to), above = Label(hi, m->from) && Label(hi, m->to);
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
void Conformer<D>::QueueDependents(int64_t v,
                                   std::priority_queue<int64_t, std::vector<int64_t>, std::greater<>>& queue) {
  std::array<int32_t, (1 << D)> around{};
  const int n = set_.index.BoxesAt(At(v), around);
  std::array<int32_t, (1 << D)> roots;
  for (int k = 0; k < n; ++k) roots[static_cast<size_t>(k)] = set_.root[static_cast<size_t>(around[k])];
  std::sort(roots.begin(), roots.begin() + n);
  for (int k = 0; k < n; ++k) {
    if (k > 0 && roots[static_cast<size_t>(k)] == roots[static_cast<size_t>(k - 1)]) continue;
    ForEachMarked<D>(unsafe_, dims_, partition_.boxes[static_cast<size_t>(roots[static_cast<size_t>(k)])],
                     [&](int64_t w) {
                       if (w > v && !queued_.Contains(w)) {
                         queued_.Insert(w);
                         queue.push(w);
                       }
                     });
  }
}

template <int D>
void Conformer<D>::KeepTopology(const std::vector<int64_t>& touched, bool all, Halving& halve) {
  const SignLabels<D>& labels = flags_.lo;
  std::priority_queue<int64_t, std::vector<int64_t>, std::greater<>> queue;
  for (int64_t v : touched) {
    if (unsafe_.Contains(v) && !queued_.Contains(v)) {
      queued_.Insert(v);
      queue.push(v);
    }
    if (!all) QueueDependents(v, queue);
  }
  while (!queue.empty()) {
    const int64_t v = queue.top();
    queue.pop();
    queued_.Erase(v);
    if (!unsafe_.Contains(v)) continue;
    // v's flip after every unsafe flip before it: v simple, and the
    // partition's boxes around v keeping MP.
    const auto plus = [&](int64_t i) { return Label(labels, i) != (i < v && unsafe_.Contains(i)); };
    bool ok = simple_(dims_, v, plus);
    if (ok) {
      std::array<int32_t, (1 << D)> around{};
      const int n = set_.index.BoxesAt(At(v), around);
      std::array<int32_t, (1 << D)> roots;
      for (int k = 0; k < n; ++k) roots[static_cast<size_t>(k)] = set_.root[static_cast<size_t>(around[k])];
      std::sort(roots.begin(), roots.begin() + n);
      for (int k = 0; k < n && ok; ++k) {
        if (k > 0 && roots[static_cast<size_t>(k)] == roots[static_cast<size_t>(k - 1)]) continue;
        ok = mono_.HasMPFlipped(labels, unsafe_, partition_.boxes[static_cast<size_t>(roots[static_cast<size_t>(k)])],
                                v);
      }
    }
    if (ok) continue;
    Refine(*Find(v), halve);
    unsafe_.Erase(v);
    if (!all) QueueDependents(v, queue);
  }
}

template <int D>
ElementCorners<D> Conformer<D>::ElementOf(const Box<D>& piece, bool& moved) const {
  ElementCorners<D> e;
  moved = false;
  for (int c = 0; c < (1 << D); ++c) {
    int64_t v = VertexId<D>(dims_, piece.corner(c));
    if (moved_.Contains(v)) {
      v = Find(v)->to;
      moved = true;
    }
    e[static_cast<size_t>(c)] = v;
  }
  return e;
}

template <int D>
template <class Keep>
Elements<D> Conformer<D>::MakeElements(const std::vector<int32_t>& ids, Keep&& keep) const {
  constexpr size_t kChunk = 4096;
  std::vector<std::vector<ElementCorners<D>>> parts((ids.size() + kChunk - 1) / kChunk);
  tbb::parallel_for(size_t{0}, parts.size(), [&](size_t p) {
    for (size_t k = p * kChunk; k < std::min(ids.size(), (p + 1) * kChunk); ++k) {
      ForEachPiece(ids[k], [&](unsigned, const Box<D>& piece) {
        bool moved = false;
        const ElementCorners<D> e = ElementOf(piece, moved);
        if (keep(e)) parts[p].push_back(e);
      });
    }
  });
  Elements<D> out;
  out.dims = dims_;
  out.corners = Concatenate(parts);
  return out;
}

template <int D>
template <class Keep>
void Conformer<D>::AppendPieceElements(int32_t id, Keep&& keep, CheckedElements& out) const {
  ForEachPiece(id, [&](unsigned pick, const Box<D>& piece) {
    bool moved = false;
    const ElementCorners<D> e = ElementOf(piece, moved);
    if (!keep(e, moved)) return;
    out.elements.push_back(e);
    out.pieces.push_back(piece);
    out.ids.push_back(int64_t{id} << D | pick);
  });
}

template <int D>
typename Conformer<D>::CheckedElements Conformer<D>::Sharing(const std::vector<ElementCorners<D>>& of,
                                                             std::span<const int32_t> among,
                                                             std::span<const int64_t> skip, bool whole) {
  CheckedElements out;
  if (of.empty()) return out;
  // Their corners, and the boxes that can hold a piece corner moving onto
  // one: moves only lower coordinates, by at most reach_ along each axis.
  Coord<D> lo, hi;
  lo.fill(std::numeric_limits<int32_t>::max());
  hi.fill(std::numeric_limits<int32_t>::min());
  for (const ElementCorners<D>& e : of) {
    for (int64_t v : e) {
      marked_.Insert(v);
      const Coord<D> c = At(v);
      for (int a = 0; a < D; ++a) {
        lo[a] = std::min(lo[a], c[a]);
        hi[a] = std::max(hi[a], c[a] + reach_[a]);
      }
    }
  }
  const auto shares = [&](const ElementCorners<D>& e) {
    int n = 0;
    for (size_t i = 0; i < e.size(); ++i) {
      bool repeat = false;
      for (size_t j = 0; j < i && !repeat; ++j) repeat = e[j] == e[i];
      n += !repeat && marked_.Contains(e[i]);
    }
    return n >= D;
  };
  const std::span<const int32_t> ids = among;
  constexpr size_t kChunk = 4096;
  std::vector<CheckedElements> parts((ids.size() + kChunk - 1) / kChunk);
  tbb::parallel_for(size_t{0}, parts.size(), [&](size_t p) {
    for (size_t k = p * kChunk; k < std::min(ids.size(), (p + 1) * kChunk); ++k) {
      const Box<D>& box = set_.boxes[static_cast<size_t>(ids[k])];
      bool near = true;
      for (int a = 0; a < D && near; ++a) near = box.hi[a] >= lo[a] && box.lo[a] <= hi[a];
      if (!near) continue;
      ForEachPiece(ids[k], [&](unsigned pick, const Box<D>& piece) {
        // A corner can be marked only if it is, or it moved.
        int maybe = 0;
        for (int c = 0; c < (1 << D); ++c) {
          const int64_t u = VertexId<D>(dims_, piece.corner(c));
          maybe += marked_.Contains(u) || moved_.Contains(u);
        }
        if (maybe < D) return;
        const int64_t id = int64_t{ids[k]} << D | pick;
        if (std::binary_search(skip.begin(), skip.end(), id)) return;
        bool moved = false;
        const ElementCorners<D> e = ElementOf(piece, moved);
        if (!shares(e)) return;
        parts[p].elements.push_back(e);
        if (!whole) return;
        parts[p].pieces.push_back(piece);
        parts[p].ids.push_back(id);
      });
    }
  });
  for (const ElementCorners<D>& e : of) {
    for (int64_t v : e) marked_.Erase(v);
  }
  for (CheckedElements& part : parts) {  // in piece order, each part freed once moved
    out.elements.insert(out.elements.end(), part.elements.begin(), part.elements.end());
    out.pieces.insert(out.pieces.end(), part.pieces.begin(), part.pieces.end());
    out.ids.insert(out.ids.end(), part.ids.begin(), part.ids.end());
    part = {};
  }
  return out;
}

template <int D>
absl::Status Conformer<D>::CheckElements(CheckedElements suspects, std::span<const int32_t> among, Halving& halve) {
  if (suspects.elements.empty()) return absl::OkStatus();
  // With every element sharing D of their corners: those decide the faces
  // on their corners (move_check.h).
  std::vector<int32_t> check(suspects.elements.size());
  std::iota(check.begin(), check.end(), 0);
  Elements<D> elements;
  elements.dims = dims_;
  elements.corners = std::move(suspects.elements);
  {
    const CheckedElements around = Sharing(elements.corners, among, suspects.ids, false);
    elements.corners.insert(elements.corners.end(), around.elements.begin(), around.elements.end());
  }
  ARISO_ASSIGN_OR_RETURN(const std::vector<int32_t> failing,
                         FailingElements(grid_, flags_.overlay, flags_.band, elements, check, monitor_));
  // Refine where the element's corners moved across a threshold, or if none
  // did, where any of them moved.
  for (int32_t k : failing) {
    const Box<D>& piece = suspects.pieces[static_cast<size_t>(k)];
    std::vector<int64_t> corners, crossing;
    for (int c = 0; c < (1 << D); ++c) {
      const int64_t v = VertexId<D>(dims_, piece.corner(c));
      if (moved_.Contains(v)) corners.push_back(v);
      if (unsafe_.Contains(v)) crossing.push_back(v);
    }
    for (int64_t v : crossing.empty() ? corners : crossing) Refine(*Find(v), halve);
  }
  return absl::OkStatus();
}

template <int D>
absl::Status Conformer<D>::CheckMovedElements(const std::vector<int32_t>& dirty, bool all, Halving& halve) {
  reach_.fill(0);
  for (const MoveRecord& m : moves_) {
    const Coord<D> from = At(m.from), to = At(m.to);
    for (int a = 0; a < D; ++a) reach_[a] = std::max(reach_[a], from[a] - to[a]);
  }
  const auto with_moved = [](const ElementCorners<D>&, bool moved) { return moved; };
  if (all) {
    // Every element with a moved corner, a slab of boxes across the last
    // axis at a time: the check's memory follows the slab.
    std::vector<int32_t> ids = set_.AliveIds();
    std::stable_sort(ids.begin(), ids.end(), [&](int32_t a, int32_t b) {
      return set_.boxes[static_cast<size_t>(a)].lo[D - 1] < set_.boxes[static_cast<size_t>(b)].lo[D - 1];
    });
    // The boxes that can share a corner with a slab's lie less than the
    // longest box side below it or the longest move above it.
    int32_t widest = 1;
    for (int32_t id : ids) widest = std::max(widest, set_.boxes[static_cast<size_t>(id)].size(D - 1));
    const auto low = [&](int32_t id) { return set_.boxes[static_cast<size_t>(id)].lo[D - 1]; };
    constexpr size_t kBatch = size_t{1} << 17;
    for (size_t first = 0; first < ids.size(); first += kBatch) {
      ARISO_RETURN_IF_ERROR(CheckCancelled());
      const size_t last = std::min(ids.size(), first + kBatch);
      std::vector<int32_t> batch(ids.begin() + static_cast<std::ptrdiff_t>(first),
                                 ids.begin() + static_cast<std::ptrdiff_t>(last));
      std::sort(batch.begin(), batch.end());
      CheckedElements suspects;
      for (int32_t id : batch) AppendPieceElements(id, with_moved, suspects);
      const int32_t from = low(ids[first]) - reach_[D - 1] - widest, to = low(ids[last - 1]) + widest + reach_[D - 1];
      const auto begin = std::partition_point(ids.begin(), ids.end(), [&](int32_t id) { return low(id) < from; });
      const auto end = std::partition_point(begin, ids.end(), [&](int32_t id) { return low(id) <= to; });
      ARISO_RETURN_IF_ERROR(CheckElements(std::move(suspects),
                                          std::span<const int32_t>(&*begin, static_cast<size_t>(end - begin)), halve));
    }
    return absl::OkStatus();
  }
  // The elements that changed, and those whose check reads one of them (they
  // share D corners, so Sharing finds them, the changed ones among them);
  // of those, the ones with a moved corner.
  std::vector<int32_t> boxes;
  for (int32_t id : dirty) {
    if (set_.alive[static_cast<size_t>(id)]) boxes.push_back(id);
  }
  std::sort(boxes.begin(), boxes.end());
  boxes.erase(std::unique(boxes.begin(), boxes.end()), boxes.end());
  CheckedElements changed;
  for (int32_t id : boxes)
    AppendPieceElements(
        id, [](const ElementCorners<D>&, bool) { return true; }, changed);
  const std::vector<int32_t> alive = set_.AliveIds();
  const CheckedElements reading = Sharing(changed.elements, alive, {}, true);
  CheckedElements suspects;
  for (size_t i = 0; i < reading.ids.size(); ++i) {
    bool moved = false;
    for (int c = 0; c < (1 << D) && !moved; ++c)
      moved = moved_.Contains(VertexId<D>(dims_, reading.pieces[i].corner(c)));
    if (!moved) continue;
    suspects.elements.push_back(reading.elements[i]);
    suspects.pieces.push_back(reading.pieces[i]);
    suspects.ids.push_back(reading.ids[i]);
  }
  return CheckElements(std::move(suspects), alive, halve);
}

// The grid cube holding point p (clamped into the grid).
template <int D>
Coord<D> CubeAt(const std::array<int64_t, D>& dims, const std::type_identity_t<Point<D>>& p) {
  Coord<D> c{};
  for (int a = 0; a < D; ++a) {
    c[a] = static_cast<int32_t>(std::clamp<int64_t>(static_cast<int64_t>(std::floor(p[a])), 0, dims[a] - 2));
  }
  return c;
}

template <int D>
absl::Status Conformer<D>::CheckError(const std::vector<int32_t>& dirty, bool all, Halving& halve) {
  // The surface near a point comes from the elements of the boxes around it.
  const std::vector<int32_t> ids = all ? set_.AliveIds() : Surroundings(dirty, 3);
  ARISO_RETURN_IF_ERROR(CheckCancelled());
  const Elements<D> elements = MakeElements(ids, [](const ElementCorners<D>&) { return true; });
  const auto where = [&](const Point<D>& p) {
    if (all) return true;
    const int r = ring_[static_cast<size_t>(set_.index.Owner(CubeAt<D>(dims_, p)))];
    return r >= 0 && r <= 1;
  };
  ARISO_ASSIGN_OR_RETURN(const std::vector<Point<D>> points, far_(elements, where));
  // Around each far point, the boxes of the nearest ring of cubes that holds
  // any box larger than a cube are halved along their axes longer than a
  // cube. (At unit cubes nothing hangs or moves, and the surfaces agree.)
  const int64_t widest = *std::max_element(dims_.begin(), dims_.end());
  for (const auto& p : points) {
    const Coord<D> c = CubeAt<D>(dims_, p);
    bool found = false;
    for (int32_t r = 1; !found && r <= widest; ++r) {
      Box<D> ring;
      for (int a = 0; a < D; ++a) {
        ring.lo[a] = std::max(c[a] - r, 0);
        ring.hi[a] = static_cast<int32_t>(std::min<int64_t>(c[a] + r + 1, dims_[a] - 1));
      }
      ForEachCube(ring, [&](const Coord<D>& cube) {
        const int32_t id = set_.index.Owner(cube);
        const Box<D>& box = set_.boxes[static_cast<size_t>(id)];
        unsigned axes = 0;
        for (int a = 0; a < D; ++a) axes |= box.size(a) > 1 ? 1u << a : 0u;
        if (axes == 0) return;
        halve[id] |= axes;
        found = true;
      });
    }
  }
  return absl::OkStatus();
}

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
  for (bool all = true;; all = false) {
    ConformRound& round = out.rounds.emplace_back();
    round.full = all;
    const RoundClock clock(round);
    const std::vector<int32_t> region = all ? set_.AliveIds() : Surroundings(changed, kCreatorRing);
    ARISO_RETURN_IF_ERROR(CheckCancelled());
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
    Halving halve;
    const std::vector<int64_t> touched = ClassifyMoves(moved, halve);
    if (checked && flags_.band.single()) KeepTopology(touched, all, halve);
    // The checks wait for a round that refines nothing before them.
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
  // Elements whose corners are all above the band or all at or below it
  // carry no surface for any of its isovalues.
  const SignLabels<D>& lo = flags_.lo;
  const SignLabels<D>& hi = flags_.labels_hi();
  out.elements = MakeElements(ids, [&](const ElementCorners<D>& e) {
    bool all_above = true, all_below = true;
    for (int64_t v : e) {
      all_above &= Label(hi, v);
      all_below &= !Label(lo, v);
    }
    return !all_above && !all_below;
  });
  return out;
}

}  // namespace

template <int D>
absl::StatusOr<ConformedMesh<D>> Conform(const Grid<D>& grid, const Partition<D>& partition, const BandFlags<D>& flags,
                                         MoveRule rule, double max_error, const Monitor* monitor,
                                         const std::type_identity_t<FarPointsCheck<D>>& far, Partition<D>* balanced) {
  if (monitor != nullptr) monitor->Progress("conform", 0.0);  // rounds: no known total
  Conformer<D> conformer(grid, partition, flags, rule, max_error, monitor, far);
  return conformer.Run(balanced);
}

template absl::StatusOr<ConformedMesh<3>> Conform<3>(const Grid<3>&, const Partition<3>&, const BandFlags<3>&, MoveRule,
                                                     double, const Monitor*, const FarPointsCheck<3>&, Partition<3>*);
template absl::StatusOr<ConformedMesh<4>> Conform<4>(const Grid<4>&, const Partition<4>&, const BandFlags<4>&, MoveRule,
                                                     double, const Monitor*, const FarPointsCheck<4>&, Partition<4>*);

}  // namespace ariso
