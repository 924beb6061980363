// Conform's checks over what changed (conformer.h): the exact move check
// of the elements with a moved corner (move_check.h) and the error bound
// checked against the full-resolution surface (far_points.h).
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <span>
#include <type_traits>

#include <tbb/parallel_for.h>

#include "ariso/adaptive/conformer.h"
#include "ariso/adaptive/move_check.h"
#include "ariso/base/status_macros.h"

namespace ariso::conform_internal {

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
    e[static_cast<size_t>(c)] = CornerSlot(v);
  }
  return e;
}

template <int D>
void Conformer<D>::ElementRun::DropBefore(size_t k) {
  const size_t n = Begin(k);
  const auto drop = [&](auto& v) { v.erase(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(n)); };
  drop(elements.elements.corners);
  drop(elements.ids);
  drop(moved);
  starts.erase(starts.begin(), starts.begin() + static_cast<std::ptrdiff_t>(k - first));
  for (size_t& s : starts) s -= n;
  first = k;
}

template <int D>
void Conformer<D>::ExtendRun(std::span<const int32_t> ids, size_t to, ElementRun& run) const {
  const size_t from = run.end();
  constexpr size_t kChunk = 1024;
  std::vector<ElementRun> parts((std::max(to, from) - from + kChunk - 1) / kChunk);
  tbb::parallel_for(size_t{0}, parts.size(), [&](size_t p) {
    ElementRun& part = parts[p];
    for (size_t k = from + p * kChunk; k < std::min(to, from + (p + 1) * kChunk); ++k) {
      ForEachPiece(ids[k], [&](unsigned pick, const Box<D>& piece) {
        bool moved = false;
        const ElementCorners<D> e = ElementOf(piece, moved);
        if (!CarriesSurface(e)) return;
        part.elements.elements.corners.push_back(e);
        part.elements.ids.push_back(int64_t{ids[k]} << D | pick);
        part.moved.push_back(moved);
      });
      part.starts.push_back(part.moved.size());
    }
  });
  for (ElementRun& part : parts) {  // in order, each part freed once moved
    const size_t base = run.moved.size();
    run.elements.Append(part.elements);
    run.moved.insert(run.moved.end(), part.moved.begin(), part.moved.end());
    for (size_t k = 1; k < part.starts.size(); ++k) run.starts.push_back(base + part.starts[k]);
    part = {};
  }
}

template <int D>
typename Conformer<D>::CheckedElements Conformer<D>::Sharing(const std::vector<ElementCorners<D>>& of,
                                                             std::span<const int32_t> among,
                                                             std::span<const int64_t> skip, bool suspects) {
  CheckedElements out;
  out.elements.dims = dims_;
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
        if ((suspects && !moved) || DistinctCornersIn<D>(e, marked_) < D) return;
        parts[p].elements.corners.push_back(e);
        parts[p].ids.push_back(id);
      });
    }
  });
  for (const ElementCorners<D>& e : of) {
    for (int64_t v : e) marked_.Erase(v);
  }
  for (CheckedElements& part : parts) out.Append(part);  // in piece order
  return out;
}

template <int D>
absl::Status Conformer<D>::CheckElements(const CheckedElements& elements, const std::vector<int32_t>& check,
                                         Halving& halve) {
  if (check.empty()) return absl::OkStatus();
  ARISO_ASSIGN_OR_RETURN(
      const std::vector<int32_t> failing,
      FailingElements(grid_, flags_.overlay, flags_.band, elements.elements, check, elements.ids, monitor_));
  // Refine where the element's corners moved across a threshold, or if none
  // did, where any of them moved.
  for (int32_t k : failing) {
    const Box<D> piece = pieces_.Piece(elements.ids[static_cast<size_t>(k)]);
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
  if (all) {
    // Every element with a moved corner, a slab of boxes at a time across
    // the axis that cuts into the most slabs: the check's memory follows the
    // slab. The boxes that can share a corner with a slab's lie less than
    // the longest box side below it or the longest move above it (a margin)
    // along that axis.
    std::vector<int32_t> ids = set_.AliveIds();
    Coord<D> widest;
    widest.fill(1);
    for (int32_t id : ids) {
      for (int a = 0; a < D; ++a) widest[a] = std::max(widest[a], set_.boxes[static_cast<size_t>(id)].size(a));
    }
    int axis = D - 1;
    const auto margins = [&](int a) { return (dims_[a] - 1) / (widest[a] + reach_[a]); };
    for (int a = D - 2; a >= 0; --a) {
      if (margins(a) > margins(axis)) axis = a;
    }
    const auto low = [&](int32_t id) { return set_.boxes[static_cast<size_t>(id)].lo[axis]; };
    {  // a stable counting sort by low()
      std::vector<size_t> start(static_cast<size_t>(dims_[axis]) + 1, 0);
      for (int32_t id : ids) ++start[static_cast<size_t>(low(id)) + 1];
      std::partial_sum(start.begin(), start.end(), start.begin());
      std::vector<int32_t> sorted(ids.size());
      for (int32_t id : ids) sorted[start[static_cast<size_t>(low(id))]++] = id;
      ids = std::move(sorted);
    }
    // A slab holds at least kMinBatch boxes and spans at least two margins
    // (each slab reads the boxes within a margin of it, so thinner slabs
    // read most of theirs twice: CT head cold 130 -> 95 MB against fixed
    // slabs of 2^17 boxes, no slower), unless its elements to check reach
    // kMaxChecks first: the check's memory follows those, and boxes near a
    // surface hold more of them (noisy 4D spheres: 250k in 2^17 boxes). At
    // 2^15 with edge keys of 8 bytes, 4D asl peaks at 120-123 MB (at 2^14:
    // 117-119, 7 % slower on mri_t1_chris; with keys of 16 bytes: 152).
    // The elements of the slab and its margins are made once, as the slabs
    // slide along: each box's once, all of them handed to the check (it
    // finds those that share corners with the slab's itself), but those
    // that carry no surface (they make no simplex to check, and pass).
    constexpr size_t kMinBatch = size_t{1} << 15, kMaxChecks = size_t{1} << 15;
    const int32_t thick = 2 * (widest[axis] + reach_[axis]);
    ElementRun run;
    run.elements.elements.dims = dims_;
    for (size_t first = 0, last = 0; first < ids.size(); first = last) {
      ARISO_RETURN_IF_ERROR(CheckCancelled());
      size_t checks = 0;
      while (last < ids.size() &&
             (last - first < kMinBatch || (low(ids[last]) - low(ids[first]) < thick && checks < kMaxChecks))) {
        if (last == run.end()) ExtendRun(ids, std::min(ids.size(), last + kMinBatch), run);
        checks += static_cast<size_t>(std::count(run.moved.begin() + static_cast<std::ptrdiff_t>(run.Begin(last)),
                                                 run.moved.begin() + static_cast<std::ptrdiff_t>(run.End(last)), 1));
        ++last;
      }
      const int32_t from = low(ids[first]) - reach_[axis] - widest[axis],
                    to = low(ids[last - 1]) + widest[axis] + reach_[axis];
      const auto begin = std::partition_point(ids.begin(), ids.end(), [&](int32_t id) { return low(id) < from; });
      const auto end = std::partition_point(begin, ids.end(), [&](int32_t id) { return low(id) <= to; });
      run.DropBefore(static_cast<size_t>(begin - ids.begin()));
      ExtendRun(ids, static_cast<size_t>(end - ids.begin()), run);
      std::vector<int32_t> check;
      for (size_t k = run.Begin(first); k < run.End(last - 1); ++k) {
        if (run.moved[k]) check.push_back(static_cast<int32_t>(k));
      }
      ARISO_RETURN_IF_ERROR(CheckElements(run.elements, check, halve));
    }
    return absl::OkStatus();
  }
  // The elements that changed, and those whose check reads one of them (they
  // share D corners, so Sharing finds them, the changed ones among them),
  // with a moved corner.
  std::vector<int32_t> boxes;
  for (int32_t id : dirty) {
    if (set_.alive[static_cast<size_t>(id)]) boxes.push_back(id);
  }
  std::sort(boxes.begin(), boxes.end());
  boxes.erase(std::unique(boxes.begin(), boxes.end()), boxes.end());
  const Elements<D> changed = MakeElements(boxes, [](const ElementCorners<D>&) { return true; });
  const std::vector<int32_t> alive = set_.AliveIds();
  CheckedElements elements = Sharing(changed.corners, alive, {}, true);
  std::vector<int32_t> check(elements.ids.size());
  std::iota(check.begin(), check.end(), 0);
  // With every element sharing D of their corners: those decide the faces
  // on their corners (move_check.h).
  CheckedElements around = Sharing(elements.elements.corners, alive, elements.ids, false);
  elements.Append(around);
  return CheckElements(elements, check, halve);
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

template ElementCorners<3> Conformer<3>::ElementOf(const Box<3>&, bool&) const;
template void Conformer<3>::ElementRun::DropBefore(size_t);
template void Conformer<4>::ElementRun::DropBefore(size_t);
template void Conformer<3>::ExtendRun(std::span<const int32_t>, size_t, ElementRun&) const;
template void Conformer<4>::ExtendRun(std::span<const int32_t>, size_t, ElementRun&) const;
template ElementCorners<4> Conformer<4>::ElementOf(const Box<4>&, bool&) const;
template Conformer<3>::CheckedElements Conformer<3>::Sharing(const std::vector<ElementCorners<3>>&,
                                                             std::span<const int32_t>, std::span<const int64_t>, bool);
template Conformer<4>::CheckedElements Conformer<4>::Sharing(const std::vector<ElementCorners<4>>&,
                                                             std::span<const int32_t>, std::span<const int64_t>, bool);
template absl::Status Conformer<3>::CheckElements(const CheckedElements&, const std::vector<int32_t>&, Halving&);
template absl::Status Conformer<4>::CheckElements(const CheckedElements&, const std::vector<int32_t>&, Halving&);
template absl::Status Conformer<3>::CheckMovedElements(const std::vector<int32_t>&, bool, Halving&);
template absl::Status Conformer<4>::CheckMovedElements(const std::vector<int32_t>&, bool, Halving&);
template absl::Status Conformer<3>::CheckError(const std::vector<int32_t>&, bool, Halving&);
template absl::Status Conformer<4>::CheckError(const std::vector<int32_t>&, bool, Halving&);

}  // namespace ariso::conform_internal
