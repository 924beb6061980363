// Time slices of a tetrahedral isosurface in R^4 (docs/design.md §2.6): the cut of
// a Mesh<4> by the hyperplane w = t, a 3D triangle mesh.
//
// Each tetrahedron with vertices on both sides of the hyperplane is cut in a
// triangle (one vertex on one side) or a quad (two and two), split into two
// triangles along its shorter diagonal. Cut points are welded by the tet-mesh
// edge they lie on, so the slice of a closed, manifold, oriented Mesh<4> is a
// closed, manifold, oriented triangle mesh where it does not meet the grid
// border. Triangles follow the convention of mesh.h (right-hand normal from
// `+` to `-`); normals, when the Mesh<4> has them, are the 4D normals
// interpolated along the edge with their w component dropped, renormalized.
//
// Sides: a vertex is below when w < t, above otherwise (at the first frame,
// t = w of grid vertex 0, the rule is w <= t, so that the slice there is not
// empty). That is the slice at t - epsilon, always a manifold; but where a
// vertex lies exactly at w = t (every vertex of a frame, when slicing at a
// frame), its cut points coincide with it. Those points are collapsed into
// the vertex and the triangles that collapse are dropped, so slicing at a
// frame gives the triangles of the 4D surface lying in that frame, not
// slivers. Where collapsing a vertex would break the manifold (an edge in
// three or more triangles, a crack, a repeated triangle: this happens where
// samples equal the isovalue, common in integer data), that vertex keeps its
// coincident points, and the check runs again until nothing breaks.
//
// Times are world units of the 4th axis (origin[3] + spacing[3] * w) and must
// lie in the grid's time range (when mesh.grid_dims[3] >= 1). The slice keeps
// the first three axes' grid dims, spacing and origin.
//
// Cost: a slice touches every tetrahedron, or with a SliceIndex only those
// whose w range meets the unit interval of t. The SliceIndex costs 4 bytes
// per tetrahedron per unit interval of w it spans (adaptive tetrahedra span up
// to max_box intervals) plus 8 bytes per interval; build it once to slice
// many times. Work memory: about 85 bytes per cut tetrahedron and 30 per
// slice vertex, plus 36 per slice triangle at a collapsed vertex (the
// manifold check).
//
//   SliceIndex index = IndexForSlicing(tets);
//   for (double t : times) { ARISO_ASSIGN_OR_RETURN(Mesh<3> s, SliceAtTime(tets, t, &index)); }
#pragma once

#include <cstdint>
#include <vector>

#include "absl/status/statusor.h"
#include "ariso/base/mesh.h"
#include "ariso/base/monitor.h"

namespace ariso {

// Tetrahedra by unit interval of w (grid index units): interval k, w in
// [first + k, first + k + 1], lists the tetrahedra whose w range [lo, hi]
// reaches into it (lo < first + k + 1 and hi > first + k).
struct SliceIndex {
  int64_t first = 0;
  std::vector<uint64_t> offsets;  // intervals + 1
  std::vector<uint32_t> tets;
  size_t memory_bytes() const { return sizeof(uint32_t) * tets.size() + sizeof(uint64_t) * offsets.size(); }
};

SliceIndex IndexForSlicing(const Mesh<4>& mesh);

// The grid's time range [first, last] in world units; {0, -1} without a
// known grid.
struct TimeRange {
  double first = 0, last = -1;
};
TimeRange TimeRangeOf(const Mesh<4>& mesh);

// The tetrahedra SliceAtTime(mesh, time, index) looks at: with an index,
// those of the unit interval of w just below `time` (at the first frame,
// the one above it); without, all of them. Tetrahedron i of them is
// mesh.simplices[(*this)[i]].
struct SliceCandidates {
  const uint32_t* tets = nullptr;  // nullptr: the first `count` tetrahedra, in order
  size_t count = 0;
  uint32_t operator[](size_t i) const { return tets != nullptr ? tets[i] : static_cast<uint32_t>(i); }
};
SliceCandidates CandidatesForSlice(const Mesh<4>& mesh, double time, const SliceIndex* index);

// Errors: InvalidArgument for a non-finite time or one outside the time
// range; Cancelled when the monitor asks. `index`, when given, must be
// IndexForSlicing(mesh).
absl::StatusOr<Mesh<3>> SliceAtTime(const Mesh<4>& mesh, double time, const SliceIndex* index = nullptr,
                                    const Monitor* monitor = nullptr);

}  // namespace ariso
