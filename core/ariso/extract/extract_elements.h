// Isosurface extraction from contracted elements (docs/design.md §2.4).
//
// Each element's corner signs (value > isovalue, through the cleanup
// overlay) index the lookup table of iso_table.h, exactly as a grid cube's
// would. A patch vertex on element edge (u, w) is that edge of the band's
// edge index (element_edges.h: the unordered pair of grid vertices {u, w},
// numbered by key), so elements sharing an edge weld, and its position
// depends on the edge alone:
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
// Only the index's active elements are visited, and nothing is sorted: a new
// isovalue of a cached band costs a pass over the elements the band cuts and
// one over its edges. Parallel (TBB); vertices are numbered in edge order
// (so in key order), and the mesh is the same for any thread count. Extra
// memory while it runs: 4 bytes per indexed edge, 12 per simplex.
//
//   ARISO_ASSIGN_OR_RETURN(ElementEdges<3> edges, IndexElementEdges(grid, overlay, elements, Band::Of(0.5)));
//   ARISO_ASSIGN_OR_RETURN(Mesh<3> mesh, ExtractElements(grid, overlay, elements, edges, 0.5, {}));
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "absl/status/statusor.h"
#include "ariso/base/elements.h"
#include "ariso/base/grid.h"
#include "ariso/base/mesh.h"
#include "ariso/base/monitor.h"
#include "ariso/base/value_overlay.h"
#include "ariso/extract/element_edges.h"

namespace ariso {

template <int D>
struct ElementExtractOptions {
  bool normals = false;  // vertex normals from the gradient of the (overlaid) field
  // When set, receives for each vertex the element edge it lies on: its
  // ends {u, w}, u < w, as linear indices of the grid (16 bytes a vertex).
  // Bricks weld their seams by it (weld_bricks.h).
  std::vector<std::array<int64_t, 2>>* vertex_edges = nullptr;
  // When set, normals come from the gradient of this grid, of the same
  // sample type, whose vertex `gradient_offset` is the grid's vertex 0 (a
  // brick's samples with a halo around them, so that its border gets the
  // central differences of the whole volume). Not with a cleanup overlay.
  const Grid<D>* gradient_grid = nullptr;
  std::array<int64_t, D> gradient_offset{};
};

// `edges` indexes `elements` for a band that holds `isovalue`.
// Errors: InvalidArgument for a non-finite isovalue, one outside the edges'
// band, elements of another grid or an index of other elements, a gradient
// grid of another type or that does not hold the grid, or with an overlay;
// Cancelled.
template <int D>
absl::StatusOr<Mesh<D>> ExtractElements(const Grid<D>& grid, const ValueOverlay& overlay, const Elements<D>& elements,
                                        const ElementEdges<D>& edges, double isovalue,
                                        const ElementExtractOptions<D>& options = {}, const Monitor* monitor = nullptr);

}  // namespace ariso
