// Checking contracted elements for every isovalue of a band (conform.h,
// MoveRule::kChecked).
//
// A contraction move whose two ends have different signs for some isovalue
// of the band changes the labelling of the elements that had the moved
// vertex as a corner. The paper allows every such move; rarely (one random
// band field in about a hundred, docs/adaptive.md) the surface then gets a
// non-manifold face. This step finds the elements where that happens.
//
// For an element E it rebuilds, at every isovalue where a label of the
// elements around E changes (the band's lo, and each distinct vertex value
// in (lo, hi]: between two such values nothing changes), the patches of
// every element that shares at least D corners with E, exactly as
// extract_elements.h does (welded by edge key, degenerate simplices
// dropped, folds cancelled). Then it asks of every face whose grid vertices
// are all corners of E: in exactly two simplices with opposite orientations,
// or in one lying on the grid border. E fails when some isovalue breaks it.
//
// Exact for those faces: a face spans at least D grid vertices (its edge
// keys pair `+` with `-` vertices), and every element that makes a simplex
// on it has all of them as corners, so the elements sharing D corners with
// E decide it.
//
// Elements with every corner above the band's hi, or every one at or
// below its lo, pass at once: no face is spanned by their corners.
//
// Parallel over the elements to check (TBB), same result for any thread
// count, and for any order of `elements`: where equal simplices of
// different elements cancel in part, those of the elements lowest in
// `order` stay. Extra memory: a bit per grid vertex (the checked
// elements' corners) and half a bit for its rank with a band; per element
// with D of them as corners, with a band 4 bytes per such corner; at one
// isovalue, 32 bytes per simplex and 24 per face on them (3D; 40 and 32 in
// 4D).
//
//   std::vector<int32_t> bad = FailingElements(grid, flags.overlay, flags.band, elements, suspects, piece_ids);
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "absl/status/statusor.h"
#include "ariso/base/band.h"
#include "ariso/base/elements.h"
#include "ariso/base/grid.h"
#include "ariso/base/monitor.h"
#include "ariso/base/value_overlay.h"

namespace ariso {

// The elements of `check` (indices into `elements.corners`, any order) that
// fail, sorted; order[k] is element k's id (distinct ids, e.g. their pieces).
// Cancelled when the monitor asks.
template <int D>
absl::StatusOr<std::vector<int32_t>> FailingElements(const Grid<D>& grid, const ValueOverlay& overlay, const Band& band,
                                                     const Elements<D>& elements, const std::vector<int32_t>& check,
                                                     std::span<const int64_t> order, const Monitor* monitor = nullptr);

}  // namespace ariso
