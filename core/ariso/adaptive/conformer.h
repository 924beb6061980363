// The state Conform (conform.h) keeps between its rounds, and its stages,
// each in a file of its own: conform_rounds.cc (steps 3-4 around what
// changed: split axes and moves), conform_topology.cc (which sign-changing
// moves stand: the move classes and the topology test), conform_checks.cc
// (the move check and the error check over what changed) and conform.cc
// (the rounds in the paper's order). Internal to the adaptive layer: the
// contract is conform.h's.
#pragma once

#include <algorithm>
#include <array>
#include <bit>
#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <queue>
#include <span>
#include <utility>
#include <vector>

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "ariso/adaptive/balance.h"
#include "ariso/adaptive/band_flags.h"
#include "ariso/adaptive/box_error.h"
#include "ariso/adaptive/conform.h"
#include "ariso/adaptive/monotonicity.h"
#include "ariso/adaptive/preprocess_split.h"
#include "ariso/adaptive/simple_vertex.h"
#include "ariso/base/box.h"
#include "ariso/base/box_index.h"
#include "ariso/base/concatenate.h"
#include "ariso/base/elements.h"
#include "ariso/base/grid.h"
#include "ariso/base/monitor.h"
#include "ariso/base/vertex_set.h"

namespace ariso::conform_internal {

// A hanging vertex's move, by vertex slots (elements.h: Conform takes grids
// of at most 2^32 vertices); Conform keeps them sorted by `from`. 16 bytes.
struct MoveRecord {
  uint32_t from = 0, to = 0;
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

// Balance, split and contraction of a box partition that only ever has
// boxes halved, kept up to date round by round: only what a refinement can
// change is computed again, so every round's moves and elements are those a
// computation from scratch would give.
template <int D>
class Conformer {
 public:
  Conformer(const Grid<D>& grid, Partition<D> partition, const BandFlags<D>& flags, MoveRule rule, double max_error,
            const Monitor* monitor, const FarPointsCheck<D>& far)
      : grid_(grid),
        flags_(flags),
        rule_(rule),
        max_error_(max_error),
        monitor_(monitor),
        far_(far),
        dims_(partition.dims),
        set_(std::move(partition), monitor),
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
  // vertices whose unsafe status or move changed (all: every unsafe flip
  // is tested).
  void KeepTopology(const std::vector<int64_t>& touched, bool all, Halving& halve);
  // Calls f(pick, piece) for the pieces of box `id`, in piece order.
  template <class F>
  void ForEachPiece(int32_t id, F&& f) const {
    const unsigned axes = axes_[static_cast<size_t>(id)];
    for (unsigned pick = 0; pick < (1u << D); ++pick) {
      if ((pick & ~axes) == 0) f(pick, pieces_.Piece(int64_t{id} << D | pick));
    }
  }
  // Whether an element carries a surface for an isovalue of the band: not
  // all its corners above it, nor all at or below it.
  bool CarriesSurface(const ElementCorners<D>& e) const {
    const SignLabels<D>& hi = flags_.labels_hi();
    bool all_above = true, all_below = true;
    for (int64_t v : e) {
      all_above &= hi.AtVertex(v);
      all_below &= !flags_.lo.AtVertex(v);
    }
    return !all_above && !all_below;
  }
  // The element of a piece: its corners through the moves (`moved`: one
  // of them moved).
  ElementCorners<D> ElementOf(const Box<D>& piece, bool& moved) const;
  // The elements of boxes `ids` that keep(corners) accepts, in piece order.
  template <class Keep>
  Elements<D> MakeElements(const std::vector<int32_t>& ids, Keep&& keep) const;
  // Elements with the ids of the pieces they come from (SplitPieces). 40
  // bytes each in 3D, 72 in 4D.
  struct CheckedElements {
    Elements<D> elements;
    std::vector<int64_t> ids;
    // Appends `more`, leaving it empty (its memory freed).
    void Append(CheckedElements& more) {
      elements.corners.insert(elements.corners.end(), more.elements.corners.begin(), more.elements.corners.end());
      ids.insert(ids.end(), more.ids.begin(), more.ids.end());
      more = {};
    }
  };
  // The elements of the boxes ids[first, end()) of a sequence of box ids,
  // the range sliding forward along it (ExtendRun, DropBefore), with per
  // element whether a corner moved (one byte more).
  struct ElementRun {
    CheckedElements elements;
    std::vector<uint8_t> moved;
    std::vector<size_t> starts{0};  // the run's box k has elements [starts[k], starts[k + 1])
    size_t first = 0;
    size_t end() const { return first + starts.size() - 1; }
    // Of the sequence's box k (first <= k < end()): its elements.
    size_t Begin(size_t k) const { return starts[k - first]; }
    size_t End(size_t k) const { return starts[k - first + 1]; }
    // The boxes before the sequence's box k leave.
    void DropBefore(size_t k);
  };
  // Adds the elements of boxes ids[run.end(), to) to `run`, made in parallel.
  void ExtendRun(std::span<const int32_t> ids, size_t to, ElementRun& run) const;
  // The elements with at least D distinct corners among those of `of`
  // (those of `of` with D distinct corners among them), in piece order.
  // Only the boxes `among` (ids) are looked at.
  // Pieces `skip` (sorted ids) are left out. As `suspects`: only those with
  // a moved corner.
  CheckedElements Sharing(const std::vector<ElementCorners<D>>& of, std::span<const int32_t> among,
                          std::span<const int64_t> skip, bool suspects);
  // The exact local check (move_check.h) of the elements `check` (indices)
  // of `elements`, which hold every element sharing D corners with them;
  // failures to `halve`.
  absl::Status CheckElements(const CheckedElements& elements, const std::vector<int32_t>& check, Halving& halve);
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
  // Whether such a box owns a cube around a vertex of m's chain (the
  // cubes around the box from its target to its vertex).
  bool ChainTouchesResplit(const MoveRecord& m) const {
    const Coord<D> from = At(m.from);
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
  // The boxes of the initial partition around vertex v, each once, in
  // increasing order; returns their count.
  int RootsAround(int64_t v, std::array<int32_t, (1 << D)>& roots) const;
  // Calls f(w) for the unsafe vertices w after `v` whose test
  // (KeepTopology) reads v's flip: those on the partition's boxes around v
  // (their MP) and next to v; each once until the test takes it (marked in
  // queued_).
  template <class F>
  void ForEachNewDependent(int64_t v, F&& f);
  // Whether v's flip, after every unsafe flip before it, keeps the
  // topology: v simple, and the partition's boxes around v keeping MP.
  // Reads unsafe_; safe to call from several threads at once.
  bool FlipKeepsTopology(int64_t v);

  const Grid<D>& grid_;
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
  // KeepTopology's queue; and, never at once, where SplitAndContract
  // gathers its lists of vertices (Gather). Empty between them.
  SharedVertexSet queued_;
  VertexSet marked_;  // Sharing's
  Coord<D> reach_{};  // the longest move along each axis
  // A local round merges the moves into this array and swaps it in (the
  // old one is the next round's: a fresh array's first touch cost the CT
  // head's local rounds 0.33 -> 0.29 s); freed before the checks.
  std::vector<MoveRecord> spare_moves_;
  const SplitPieces<D> pieces_{set_.boxes, set_.index, axes_};
  std::array<int64_t, D> blocks_{};      // blocks of BoxIndex<D>::kSide cubes per axis
  std::vector<uint8_t> resplit_blocks_;  // per index block: MarkResplitBlocks
  std::vector<int64_t> marked_blocks_;
  std::vector<int8_t> ring_;     // per box: its ring in the last Surroundings, or -1
  std::vector<int32_t> ringed_;  // the boxes whose ring_ is set
  // FlipKeepsTopology's tests, per thread; their memos serve every round.
  tbb::enumerable_thread_specific<std::pair<SimpleVertexTest<D>, BlockMonotonicity<D>>> tests_;
};

template <int D>
template <class Keep>
Elements<D> Conformer<D>::MakeElements(const std::vector<int32_t>& ids, Keep&& keep) const {
  // Boxes per part: a part of ~1e5 elements (32 bytes each in 3D) is a block
  // of its own (resident_memory.h: >= kDirectBytes), unmapped as soon as Concatenate
  // copies it; parts of 4096 boxes stayed resident in the arenas beside the
  // result (mri_t1_chris cold: peak 299 -> 253 MB, embryo 162 -> 144 MB).
  constexpr size_t kChunk = 32768;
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

}  // namespace ariso::conform_internal
