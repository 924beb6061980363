// Isosurface extraction from contracted elements (DESIGN.md §2.4).
//
// Each element's corner signs (value > isovalue, through the cleanup
// overlay) index the lookup table of iso_table.h, exactly as a grid cube's
// would. A patch vertex on element edge (u, w) is keyed by the unordered pair
// of grid vertices {u, w}, so elements sharing an edge weld, and its position
// depends on the key alone:
//   - u, w on one grid line (axis-parallel edge): the first sign change of
//     the fine grid edges from the lower end (in an MP box without band the
//     only one), interpolated on that fine edge;
//   - otherwise (an edge made diagonal by contraction): interpolated
//     between u and w.
// Simplices with two vertices welded into one are dropped, and so are pairs
// of simplices with the same vertices and opposite orientations (two
// degenerate elements folded onto each other; seen in 4D, see
// docs/adaptive.md). Orientation is the table's (normals from `+` to `-`,
// mesh.h).
//
// Parallel over elements (TBB); vertices are numbered in key order, so the
// mesh is the same for any thread count. Extra memory while it runs: 16
// bytes per simplex corner (32 on grids of more than 2^32 vertices).
//
//   ARISO_ASSIGN_OR_RETURN(Mesh<3> mesh, ExtractElements(grid, overlay, elements, 0.5, {}));
#pragma once

#include "absl/status/statusor.h"
#include "ariso/base/elements.h"
#include "ariso/base/grid.h"
#include "ariso/base/mesh.h"
#include "ariso/base/monitor.h"
#include "ariso/base/value_overlay.h"

namespace ariso {

struct ElementExtractOptions {
  bool normals = false;  // vertex normals from the gradient of the (overlaid) field
};

// Errors: InvalidArgument for a non-finite isovalue or elements of another
// grid; ResourceExhausted past 2^32 - 1 vertices; Cancelled.
template <int D>
absl::StatusOr<Mesh<D>> ExtractElements(const Grid<D>& grid, const ValueOverlay& overlay, const Elements<D>& elements,
                                        double isovalue, const ElementExtractOptions& options = {},
                                        const Monitor* monitor = nullptr);

}  // namespace ariso
