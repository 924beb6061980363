// What a band may not do: move the surface past the band (docs/adaptive.md).
//
// For a 3D isosurface extracted at isovalue t with band [lo, hi], every grid
// vertex whose value (through the cleanup overlay) is above hi must lie
// inside the surface (on its `+` side) and every vertex at or below lo
// outside, wherever the band let the surface simplify. This counts the
// vertices on the wrong side, and of those the ones farther than one voxel
// from the full-resolution surface at t (nearer ones are the ordinary
// geometric error of a coarser surface).
//
// Inside is decided by ray parity along each grid row (x), the ray moved
// off the grid's lines by a thousandth of a voxel so that it never meets a
// mesh vertex or edge (mesh vertices lie on grid edges). A surface cut by
// the grid's end has no crossing there, so a row starts at x = 0 from the
// side that the surface's border curve in that plane gives (parity along y
// from the grid edge x = y = 0, whose vertices are taken by their values).
//
// Memory: 4 bytes per crossing of a triangle and a row, 16 per row. Time: linear
// in the crossings and the grid vertices, plus a distance query per wrong
// vertex.
//
//   ARISO_ASSIGN_OR_RETURN(BandSides s, CheckBandSides(grid, flags.overlay, flags.band, 300.5, mesh, full));
#pragma once

#include <cstdint>

#include "absl/status/statusor.h"
#include "ariso/base/band.h"
#include "ariso/base/grid.h"
#include "ariso/base/mesh.h"
#include "ariso/base/value_overlay.h"

namespace ariso {

struct BandSides {
  int64_t vertices = 0;           // grid vertices above hi or at or below lo
  int64_t wrong = 0;              // of those, on the wrong side of the surface
  int64_t wrong_far = 0;          // of those, farther than 1 voxel from the full-resolution surface
  double max_wrong_distance = 0;  // voxels, over the wrong ones
};

// `mesh` and `full` are surfaces of `grid` at one isovalue (grid index
// units). Errors: InvalidArgument for a full-resolution mesh without
// triangles while some vertex is on the wrong side.
absl::StatusOr<BandSides> CheckBandSides(const Grid<3>& grid, const ValueOverlay& overlay, const Band& band,
                                         double isovalue, const Mesh<3>& mesh, const Mesh<3>& full);

}  // namespace ariso
