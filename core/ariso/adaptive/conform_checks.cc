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
void Conformer<D>::AppendMovedElements(int32_t id, CheckedElements& out) const {
  ForEachPiece(id, [&](unsigned pick, const Box<D>& piece) {
    bool moved = false;
    const ElementCorners<D> e = ElementOf(piece, moved);
    if (moved) out.Add(e, piece, int64_t{id} << D | pick);
  });
}

template <int D>
typename Conformer<D>::CheckedElements Conformer<D>::Sharing(const std::vector<ElementCorners<D>>& of,
                                                             std::span<const int32_t> among,
                                                             std::span<const int64_t> skip, bool suspects) {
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
        if (suspects) {
          parts[p].Add(e, piece, id);
        } else {
          parts[p].elements.push_back(e);
        }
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
    // kMaxSuspects first: the check's memory follows those, and boxes near a
    // surface hold more of them (noisy 4D spheres: 250k in 2^17 boxes). At
    // 2^16 rather than 2^17 they cost 3-7 % more time and peak lower: 4D
    // asl 163 -> 119 MB, mri_t1_chris with a band 217 -> 204.
    constexpr size_t kMinBatch = size_t{1} << 15, kMaxSuspects = size_t{1} << 16;
    const int32_t thick = 2 * (widest[axis] + reach_[axis]);
    for (size_t first = 0, last = 0; first < ids.size(); first = last) {
      ARISO_RETURN_IF_ERROR(CheckCancelled());
      CheckedElements suspects;
      while (last < ids.size() && (last - first < kMinBatch || (low(ids[last]) - low(ids[first]) < thick &&
                                                                suspects.elements.size() < kMaxSuspects))) {
        AppendMovedElements(ids[last++], suspects);
      }
      suspects.SortByPiece();
      const int32_t from = low(ids[first]) - reach_[axis] - widest[axis],
                    to = low(ids[last - 1]) + widest[axis] + reach_[axis];
      const auto begin = std::partition_point(ids.begin(), ids.end(), [&](int32_t id) { return low(id) < from; });
      const auto end = std::partition_point(begin, ids.end(), [&](int32_t id) { return low(id) <= to; });
      ARISO_RETURN_IF_ERROR(CheckElements(std::move(suspects),
                                          std::span<const int32_t>(&*begin, static_cast<size_t>(end - begin)), halve));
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
  return CheckElements(Sharing(changed.corners, alive, {}, true), alive, halve);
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
template void Conformer<3>::AppendMovedElements(int32_t, CheckedElements&) const;
template void Conformer<4>::AppendMovedElements(int32_t, CheckedElements&) const;
template ElementCorners<4> Conformer<4>::ElementOf(const Box<4>&, bool&) const;
template Conformer<3>::CheckedElements Conformer<3>::Sharing(const std::vector<ElementCorners<3>>&,
                                                             std::span<const int32_t>, std::span<const int64_t>, bool);
template Conformer<4>::CheckedElements Conformer<4>::Sharing(const std::vector<ElementCorners<4>>&,
                                                             std::span<const int32_t>, std::span<const int64_t>, bool);
template absl::Status Conformer<3>::CheckElements(CheckedElements, std::span<const int32_t>, Halving&);
template absl::Status Conformer<4>::CheckElements(CheckedElements, std::span<const int32_t>, Halving&);
template absl::Status Conformer<3>::CheckMovedElements(const std::vector<int32_t>&, bool, Halving&);
template absl::Status Conformer<4>::CheckMovedElements(const std::vector<int32_t>&, bool, Halving&);
template absl::Status Conformer<3>::CheckError(const std::vector<int32_t>&, bool, Halving&);
template absl::Status Conformer<4>::CheckError(const std::vector<int32_t>&, bool, Halving&);

}  // namespace ariso::conform_internal
