// The convex-hull isosurface table (Bhaniramka, Wenger, Crawfis, "Isosurface
// construction in any dimension using convex hulls", IEEE TVCG 2004), built
// with qhull. Used only by the build-time generator `ariso_tablegen`.
//
// For a labelling of the 2^D cube corners (bit c of `labels` set when corner c
// is `+`), the patch is the part of the boundary of
//     conv( + corners  U  midpoints of bipolar edges )
// that is not on the cube boundary, triangulated by *pulling* with the edge
// order of cube.h: every polygon is fanned from its least vertex and, in 4D,
// every 3-polytope is coned from its least vertex over the fans of its 2-faces
// that avoid that vertex. Patch vertices are always bipolar-edge midpoints, so
// a simplex is D edge indices. Each simplex is oriented so that its normal
// points out of the hull, i.e. from `+` to `-`:
//     det(p1 - p0, ..., p_{D-1} - p0, n_out) > 0.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

namespace ariso::tablegen {

template <int D>
using EdgeSimplex = std::array<uint8_t, D>;

// Patch for one labelling. Aborts with a message on an internal
// inconsistency (qhull failure, a patch facet through a cube corner, ...).
template <int D>
std::vector<EdgeSimplex<D>> ConvexHullPatch(uint32_t labels);

}  // namespace ariso::tablegen
