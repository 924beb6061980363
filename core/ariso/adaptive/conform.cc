#include "ariso/adaptive/conform.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "ariso/adaptive/balance.h"
#include "ariso/adaptive/box_error.h"
#include "ariso/adaptive/contract.h"
#include "ariso/adaptive/monotonicity.h"
#include "ariso/adaptive/move_check.h"
#include "ariso/adaptive/preprocess_split.h"
#include "ariso/adaptive/simple_vertex.h"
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
template <int D>
bool Label(const SignLabels<D>& labels, const std::type_identity_t<Coord<D>>& v) {
  return Label(labels, VertexId<D>(labels.dims, v));
}

// Rings of neighbours around the boxes that changed in a round (ring 0).
// Only boxes of rings 0-1 can be split differently (a box's split depends on
// the boxes touching it), so only moves of vertices on those boxes can
// differ from the last round; every box holding such a vertex is within
// ring 2. (A chain of moves can reach further: the full round that ends the
// loop catches what this misses.)
constexpr int kResplit = 1;

// The alive boxes within kResplit + 1 rings of `changed`; ring[id] is each
// one's ring (-1 for the other boxes of `set`).
// Cancelled returns a partial list.
template <int D>
std::vector<int32_t> Surroundings(const BoxSet<D>& set, const std::vector<int32_t>& changed, std::vector<int>& ring,
                                  const Monitor* monitor) {
  ring.assign(set.boxes.size(), -1);
  std::vector<int32_t> ids = changed, neighbours;
  for (int32_t id : changed) ring[static_cast<size_t>(id)] = 0;
  for (size_t k = 0; k < ids.size(); ++k) {
    if ((k & 1023) == 0 && IsCancelled(monitor)) break;
    const int32_t id = ids[k];
    if (ring[static_cast<size_t>(id)] > kResplit) continue;
    set.index.Neighbours(set.boxes[static_cast<size_t>(id)], id, neighbours);
    for (int32_t n : neighbours) {
      if (ring[static_cast<size_t>(n)] >= 0) continue;
      ring[static_cast<size_t>(n)] = ring[static_cast<size_t>(id)] + 1;
      ids.push_back(n);
    }
  }
  return ids;
}

// Whether vertex v lies on a box of rings 0 to kResplit.
template <int D>
bool OnResplitBox(const BoxSet<D>& set, const std::vector<int>& ring, const std::type_identity_t<Coord<D>>& v) {
  for (int d = 0; d < (1 << D); ++d) {
    const int32_t id = set.index.OwnerAround(v, d);
    if (id >= 0 && ring[static_cast<size_t>(id)] >= 0 && ring[static_cast<size_t>(id)] <= kResplit) return true;
  }
  return false;
}

// Without a band a sign-changing move must keep the topology. The
// contraction gives the moved vertex its target's sign (the vertex is gone
// from the mesh), so: that flip, after the ones accepted before it, must be
// a simple vertex (simple_vertex.h), and every box of the partition around
// it must keep the monotonicity property with the flip, so that the
// partition is as good for the flipped labels as for the real ones. The
// moves that pass are returned (and their vertices put in `flipped`); the
// others go to `refine`.
template <int D, class Refine>
std::vector<const Move<D>*> KeepTopology(const BoxSet<D>& set, const Partition<D>& partition,
                                         const SignLabels<D>& labels, const std::vector<const Move<D>*>& moves,
                                         VertexSet& flipped, SimpleVertexTest<D>& simple, Refine&& refine) {
  const auto plus = [&](int64_t i) { return Label(labels, i) != flipped.Contains(i); };
  std::vector<const Move<D>*> kept;
  BlockMonotonicity<D> mono;
  for (const Move<D>* m : moves) {
    const int64_t v = VertexId<D>(partition.dims, m->from);
    bool ok = simple(partition.dims, v, plus);
    if (ok) {
      flipped.Insert(v);
      std::array<int32_t, (1 << D)> around{};
      const int n = set.index.BoxesAt(m->from, around);
      // Their roots, each once.
      std::array<int32_t, (1 << D)> roots;
      roots.fill(std::numeric_limits<int32_t>::max());
      for (int k = 0; k < n; ++k) roots[k] = set.root[static_cast<size_t>(around[k])];
      std::sort(roots.begin(), roots.end());
      for (int k = 0; k < n && ok; ++k) {
        if (k > 0 && roots[k] == roots[k - 1]) continue;
        ok = mono.HasMPFlipped(labels, flipped, partition.boxes[static_cast<size_t>(roots[k])]);
      }
      if (!ok) flipped.Erase(v);
    }
    if (ok) {
      kept.push_back(m);
    } else {
      refine(*m);
    }
  }
  return kept;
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

// Where the surface lies farther than the error bound from the
// full-resolution one (far_points.h), the elements near there are too
// coarse: around each far point, every box of the nearest ring of cubes
// that holds any box larger than a cube goes to `halve` with its axes
// longer than a cube. (At unit cubes nothing hangs or moves, and the two
// surfaces agree.)
template <int D, class Halve>
void RefineAround(const BoxSet<D>& set, const std::vector<std::type_identity_t<Point<D>>>& points, Halve&& halve) {
  const std::array<int64_t, D>& dims = set.index.dims();
  const int64_t widest = *std::max_element(dims.begin(), dims.end());
  for (const auto& p : points) {
    const Coord<D> c = CubeAt<D>(dims, p);
    bool found = false;
    for (int32_t r = 1; !found && r <= widest; ++r) {
      Box<D> ring;
      for (int a = 0; a < D; ++a) {
        ring.lo[a] = std::max(c[a] - r, 0);
        ring.hi[a] = static_cast<int32_t>(std::min<int64_t>(c[a] + r + 1, dims[a] - 1));
      }
      ForEachCube(ring, [&](const Coord<D>& cube) {
        const int32_t id = set.index.Owner(cube);
        const Box<D>& box = set.boxes[static_cast<size_t>(id)];
        unsigned axes = 0;
        for (int a = 0; a < D; ++a) axes |= box.size(a) > 1 ? 1u << a : 0u;
        if (axes == 0) return;
        halve(id, axes);
        found = true;
      });
    }
  }
}

}  // namespace

template <int D>
absl::StatusOr<ConformedMesh<D>> Conform(const Grid<D>& grid, const Partition<D>& partition, const BandFlags<D>& flags,
                                         MoveRule rule, double max_error, const Monitor* monitor,
                                         const std::type_identity_t<FarPointsCheck<D>>& far) {
  ConformedMesh<D> out;
  if (monitor != nullptr) monitor->Progress("conform", 0.0);  // rounds: no known total
  const SignLabels<D>& lo = flags.lo;
  const SignLabels<D>& hi = flags.labels_hi();
  BoxSet<D> set(partition, monitor);
  if (IsCancelled(monitor)) return absl::CancelledError("conforming cancelled");
  ARISO_RETURN_IF_ERROR(Rebalance(set, monitor));
  const BoxError<D> error(grid, flags.overlay, flags.band);
  const bool exact = static_cast<bool>(far);
  Contraction<D> contraction;
  // A full round splits and contracts the whole partition. After a
  // refinement, rounds look only around the boxes that changed, until one
  // finds nothing to refine (and, with the exact error check, a round around
  // every box changed since the last check finds nothing); then a full round
  // confirms it (or goes on).
  bool full = true;
  std::vector<int32_t> changed;
  std::vector<int32_t> unchecked;  // boxes changed since the last error check
  bool next_covers = false;        // the next round surrounds them all
  std::vector<int> ring;
  SimpleVertexTest<D> simple;  // its memo serves every round
  while (true) {
    ++out.rounds;
    const bool covers = next_covers;
    next_covers = false;
    if (IsCancelled(monitor)) return absl::CancelledError("conforming cancelled");
    const std::vector<int32_t> ids = full ? set.AliveIds() : Surroundings(set, changed, ring, monitor);
    if (IsCancelled(monitor)) return absl::CancelledError("conforming cancelled");  // Surroundings stops early
    ARISO_ASSIGN_OR_RETURN(const SplitPartition<D> split, PreprocessSplit(set.boxes, set.index, ids, monitor));
    contraction = {};  // the last round's, freed before the new one is made
    ARISO_ASSIGN_OR_RETURN(contraction, ContractHangingVertices(split, set.index, monitor));
    // Boxes to halve, with the axes to halve them along.
    std::map<int32_t, unsigned> halve;
    const auto refine = [&](const Move<D>& m) {
      const int32_t host = split.parent[static_cast<size_t>(m.host)];
      halve[host] |= set.boxes[static_cast<size_t>(host)].InteriorAxes(m.from);
    };
    std::vector<const Move<D>*> unsafe;
    for (const Move<D>& m : contraction.moves) {
      // Safe: both ends on the same side of every threshold in the band.
      const bool below = !Label(lo, m.from) && !Label(lo, m.to), above = Label(hi, m.from) && Label(hi, m.to);
      if (below || above || rule == MoveRule::kPaper) continue;
      if (!full && !OnResplitBox(set, ring, m.from)) continue;
      if (rule == MoveRule::kStrict || (max_error > 0 && error.MoveError(m.from, m.to) > max_error)) {
        refine(m);
      } else {
        unsafe.push_back(&m);
      }
    }
    if (rule == MoveRule::kChecked) {
      VertexSet flipped(grid.num_vertices());
      if (flags.band.single()) {
        unsafe = KeepTopology(set, partition, lo, unsafe, flipped, simple, refine);
      } else {
        for (const Move<D>* m : unsafe) flipped.Insert(VertexId<D>(partition.dims, m->from));
      }
      // Only a full round contracts every element right (a local round
      // misses moves onto boxes outside its rings), so only a full round
      // checks: every element with a moved corner. A full round that
      // refines already is not the last one; the check waits for it.
      if (full && halve.empty()) {
        VertexSet moved(grid.num_vertices());
        for (const Move<D>& m : contraction.moves) moved.Insert(VertexId<D>(partition.dims, m.from));
        std::vector<int32_t> degenerate;
        for (size_t k = 0; k < split.pieces.boxes.size(); ++k) {
          for (int c = 0; c < (1 << D); ++c) {
            if (moved.Contains(VertexId<D>(partition.dims, split.pieces.boxes[k].corner(c)))) {
              degenerate.push_back(static_cast<int32_t>(k));
              break;
            }
          }
        }
        ARISO_ASSIGN_OR_RETURN(
            const std::vector<int32_t> failing,
            FailingElements(grid, flags.overlay, flags.band, contraction.elements, degenerate, monitor));
        // Refine where the element's corners moved across a threshold, or
        // if none did, where any of them moved.
        for (int32_t k : failing) {
          const Box<D>& piece = split.pieces.boxes[static_cast<size_t>(k)];
          std::vector<int64_t> corners, crossing;
          for (int c = 0; c < (1 << D); ++c) {
            const int64_t v = VertexId<D>(partition.dims, piece.corner(c));
            if (moved.Contains(v)) corners.push_back(v);
            if (flipped.Contains(v)) crossing.push_back(v);
          }
          for (int64_t v : crossing.empty() ? corners : crossing) {
            refine(*std::lower_bound(
                contraction.moves.begin(), contraction.moves.end(), v,
                [&](const Move<D>& m, int64_t x) { return VertexId<D>(partition.dims, m.from) < x; }));
          }
        }
      }
    }
    // With the bound checked exactly, the surface of every box changed since
    // the last check (every box in a full round) must stay within it. A local
    // round surrounds only the boxes of the last refinement, so once those
    // rounds end the check takes a round around all of them.
    if (exact && (full || covers)) {
      const auto resplit = [&](const Point<D>& p) {
        if (full) return true;
        const int r = ring[static_cast<size_t>(set.index.Owner(CubeAt<D>(set.index.dims(), p)))];
        return r >= 0 && r <= kResplit;
      };
      ARISO_ASSIGN_OR_RETURN(const std::vector<Point<D>> points, far(contraction.elements, resplit));
      RefineAround(set, points, [&](int32_t id, unsigned axes) { halve[id] |= axes; });
      unchecked.clear();
    }
    if (halve.empty() && !full && !unchecked.empty()) {
      changed.clear();
      for (int32_t id : unchecked) {
        if (set.alive[static_cast<size_t>(id)]) changed.push_back(id);
      }
      std::sort(changed.begin(), changed.end());
      changed.erase(std::unique(changed.begin(), changed.end()), changed.end());
      next_covers = true;
      continue;
    }
    if (halve.empty()) {
      if (full) {
        out.balanced_boxes = static_cast<int64_t>(ids.size());
        out.pieces = static_cast<int64_t>(split.pieces.boxes.size());
        break;
      }
      full = true;
      continue;
    }
    full = false;
    out.refinements += static_cast<int64_t>(halve.size());
    std::vector<int32_t> seeds;
    for (const auto& [id, axes] : halve) set.Halve(id, axes, seeds);
    ARISO_RETURN_IF_ERROR(Rebalance(set, monitor, &seeds, &changed));
    if (exact) unchecked.insert(unchecked.end(), changed.begin(), changed.end());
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

template absl::StatusOr<ConformedMesh<3>> Conform<3>(const Grid<3>&, const Partition<3>&, const BandFlags<3>&, MoveRule,
                                                     double, const Monitor*, const FarPointsCheck<3>&);
template absl::StatusOr<ConformedMesh<4>> Conform<4>(const Grid<4>&, const Partition<4>&, const BandFlags<4>&, MoveRule,
                                                     double, const Monitor*, const FarPointsCheck<4>&);

}  // namespace ariso
