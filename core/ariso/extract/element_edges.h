// The element edges that a band's isovalues can cut, numbered once per
// partition (docs/design.md §2.4, §3), so that extracting at a new isovalue of a
// cached band needs no sort: a patch vertex is an element edge, and its
// number here is its key's rank.
//
// An element is *active* when some isovalue t of the band cuts it: the
// minimum and maximum of its corner values (through the cleanup overlay; NaN
// counts as below every isovalue) have min <= t < max. An edge {u, w}, u != w,
// of an active element is *cuttable* when some t has that for the values of
// u and w, and then it gets the rank of its key (the grid vertices u < w, as
// extract_elements.h keys patch vertices) among all cuttable edges. Elements sharing an edge share its number. At any
// isovalue of the band, an element that is not active gives no patch and a patch vertex lies on a cuttable edge, so the
// index holds all that extraction needs.
//
// Parallel (TBB); the numbering is the same for any thread count. Memory:
// per active element 10 bytes in 3D (12 in 4D), per cuttable edge slot 4,
// per cuttable edge 4 (7.2 MB beside the elements' own 11.9 MB for the
// cranium CT's band [200, 400]: 186,000 elements, 260,000 edges); while it
// runs, 1 KiB per 4096 elements and 28 bytes per edge slot of the slab it
// sorts (about 48 on grids of more than 2^32 vertices): slabs of up to
// kEdgeSlabSlots slots, 28 MiB, where sorting every slot at once took 28
// bytes per slot of the whole band (mri_t1_chris, band [45, 65]: 5M slots).
//
//   ARISO_ASSIGN_OR_RETURN(ElementEdges<3> edges, IndexElementEdges(grid, overlay, elements, {200, 400}));
#pragma once

#include <bit>
#include <cstdint>
#include <type_traits>
#include <vector>

#include "absl/status/statusor.h"
#include "ariso/base/band.h"
#include "ariso/base/cube.h"
#include "ariso/base/elements.h"
#include "ariso/base/grid.h"
#include "ariso/base/monitor.h"
#include "ariso/base/value_overlay.h"

namespace ariso {

template <int D>
struct ElementEdges {
  // Bit e: cube edge e (cube.h).
  using EdgeMask = std::conditional_t<(kCubeEdges<D> <= 16), uint16_t, uint32_t>;
  Band band;
  std::vector<uint32_t> active;    // indices of the active elements, increasing
  std::vector<EdgeMask> cuttable;  // per active element: its cuttable cube edges
  std::vector<uint32_t> first;     // per active element: where its entries of `numbers` start
  std::vector<uint32_t> numbers;   // per cuttable edge slot, element by element, by cube edge: its number
  // Per edge number, in key order: where it first appears, as
  // position in `active` * kCubeEdges<D> + cube edge.
  std::vector<uint32_t> slots;

  size_t edges() const { return slots.size(); }
  // The number of cube edge `e` of active element `k`, which must be cuttable.
  uint32_t Number(size_t k, int e) const {
    return numbers[first[k] +
                   static_cast<uint32_t>(std::popcount(static_cast<uint32_t>(cuttable[k]) & ((1u << e) - 1)))];
  }
  size_t memory_bytes() const {
    return (active.size() + first.size() + numbers.size() + slots.size()) * sizeof(uint32_t) +
           cuttable.size() * sizeof(EdgeMask);
  }
};

// How many edge slots are sorted at a time, by default.
inline constexpr size_t kEdgeSlabSlots = size_t{1} << 20;

// Errors: InvalidArgument for a bad band or elements of another grid;
// ResourceExhausted past 2^32 - 1 edges or edge slots; Cancelled.
// `slab_slots` (>= 1) changes the memory while it runs, not the index.
template <int D>
absl::StatusOr<ElementEdges<D>> IndexElementEdges(const Grid<D>& grid, const ValueOverlay& overlay,
                                                  const Elements<D>& elements, const Band& band,
                                                  const Monitor* monitor = nullptr, size_t slab_slots = kEdgeSlabSlots);

}  // namespace ariso
