// Interval volumes {s_1 <= f <= s_k} of a 3D field through the 4D isosurface
// of its lift (docs/design.md §2.6).
//
// LiftToLayers stacks one layer per isovalue, h(x, j) = f(x) - s_j, a 4D grid
// whose 4th axis is the layer index (spacing 1, origin 0). Since the s_j
// increase, h decreases along the layers, so its isosurface h = 0 is, up to
// the table patches, a graph over the interval volume: at a point x with
// s_j <= f(x) <= s_{j+1} it sits at the layer coordinate w in [j, j+1] where
// the layers' linear interpolation crosses zero. Dropping w therefore
// tetrahedralizes the interval volume; slicing at w = t in [j, j+1] gives the
// surface that morphs from the isosurface f = s_j to f = s_{j+1}.
//
// Orientation: the 4D isosurface's normal points to `-` (mesh.h), i.e. to
// larger w, and with that orientation the tetrahedra's (x, y, z) projections
// are positively oriented, VTK's convention (the right-hand normal of (v0,
// v1, v2) points towards v3), so the same mesh serves as the volume and for
// slicing. The table patches (iso_table.h) and the adaptive contraction do
// not keep an exact graph: a few tetrahedra (under 0.2 % in the tests; at
// full resolution on noisy fields, and adaptive on smooth ones too, e.g. 1
// of 2,091 on a 24^3 distance shell) fold back and project negatively, over
// places that two positive ones cover. The projection still has degree 1
// inside the interval volume and 0 outside (tested), so TetrahedraVolume, a
// signed sum, measures the interval volume exactly. On the tests' 40^3
// distance shell nothing folds and the tetrahedra do not overlap.
//
// The 4D isosurface is extracted by the ordinary pipeline (isosurface.h, full
// or adaptive with any band, ROI, cleanup), on the lifted grid with isovalue
// 0. A band or cleanup on the lift is in units of h = f - s_j, the same
// around every isovalue.
//
// Memory: the lift costs k samples per voxel, of 4 bytes (8 for float64
// volumes), on top of the volume.
//
//   ARISO_ASSIGN_OR_RETURN(Grid<4> lift, LiftToLayers(ct, {500, 1150}));
//   ARISO_ASSIGN_OR_RETURN(Isosurface<4> iso, ExtractIsosurface(lift, LiftedRequest(request, 2)));
//   double v = TetrahedraVolume(iso.mesh);   // world units
//   Mesh<3> skin = BoundarySurface(iso.mesh);
#pragma once

#include <vector>

#include "absl/status/statusor.h"
#include "ariso/base/grid.h"
#include "ariso/base/mesh.h"
#include "ariso/extract/isosurface.h"

namespace ariso {

// InvalidArgument unless there are 2 .. 1024 finite, strictly increasing
// isovalues; ResourceExhausted when the lift would exceed 2^40 samples.
absl::StatusOr<Grid<4>> LiftToLayers(const Grid<3>& grid, const std::vector<double>& isovalues);

// The bytes of the samples LiftToLayers makes for `layers` isovalues.
double LiftBytes(const Grid<3>& grid, size_t layers);

// The request for the lift's isosurface, from one for the interval volume:
// isovalue 0, and a ROI given with 3 values per corner spans every layer.
IsosurfaceRequest LiftedRequest(IsosurfaceRequest request, int64_t layers);

// Sum of the signed volumes of the tetrahedra's (x, y, z) projections, in
// world units (spacing applied).
double TetrahedraVolume(const Mesh<4>& tets);

// The triangles that bound exactly one tetrahedron, projected to (x, y, z),
// with the boundary orientation of the tetrahedra: for an interval volume,
// right-hand normals point out of the volume. Only the vertices it uses are
// kept; grid dims, spacing and origin are the first three axes'. Memory: 16
// bytes per tetrahedron face while it runs.
Mesh<3> BoundarySurface(const Mesh<4>& tets);

}  // namespace ariso
