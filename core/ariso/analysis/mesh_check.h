// Combinatorial checks of a Mesh<D>: components, Euler characteristic, cracks,
// non-manifold faces, orientation, degenerate simplices (docs/design.md §2.7).
//
// The analysis treats the mesh as the simplicial complex spanned by the
// vertex sets of its simplices:
//  - A *face* is a codimension-1 face of a simplex: an edge of a triangle
//    (D = 3), a triangle of a tetrahedron (D = 4). Faces are compared as
//    vertex-index sets, never by position.
//  - A simplex with a repeated vertex index is *degenerate*. It counts in
//    `simplices`, `degenerate_simplices`, `vertices`, `components` and in the
//    complex (a triangle {a, a, b} adds the edge {a, b}), but it has no
//    orientation and does not count as incident to any face, so it never
//    makes a face boundary, manifold or non-manifold.
//  - A simplex with a vertex index >= positions.size() is *invalid*: it counts
//    in `simplices` and `invalid_simplices` and is ignored by everything else.
//  - `euler` is V - E + F (D = 3) or V - E + F - T (D = 4), each term the
//    number of *distinct* vertex sets of that size (duplicate simplices count
//    once).
//  - Border: a face lies on the grid border when all its vertices lie on one
//    common border hyperplane, position[a] == 0 or position[a] ==
//    grid_dims[a] - 1 exactly (positions are in grid index units). Axes with
//    grid_dims[a] < 1 (unknown grid) have no border planes.
//  - Orientation: simplex (v0 .. v_{D-1}) induces on the face opposite v_i the
//    orientation of (v0 .. v̂_i .. v_{D-1}) times (-1)^i. A face in exactly
//    two simplices is consistent when the two induced orientations are
//    opposite. `inconsistent_faces` counts faces, so one flipped triangle
//    whose three edges each have a neighbour counts 3; in a strip where it
//    has one neighbour it counts 1.
//  - Components: simplices sharing a vertex are connected. They are listed
//    largest first (by simplex count, degenerate ones included), ties by
//    larger Euler characteristic first.
//
// The result does not depend on vertex numbering, simplex order, even
// permutations of a simplex's vertices, or the number of TBB threads.
//
// Memory, on top of the mesh: per vertex 16 bytes (union-find parent that
// becomes the component label, Euler tally, bucket offset); per simplex the
// largest face list of one pass, which is 24 bytes per triangle (3 edges of
// 8 bytes) and 48 bytes per tetrahedron (6 edges of 8 bytes, or 4 triangles
// of 12 bytes; the passes run one after another). Time is linear in the mesh
// size (faces are bucketed by their smallest vertex, then each small bucket
// is sorted).
//
//   MeshTopology t = AnalyzeMesh(mesh);
//   if (t.boundary_faces > 0 || t.nonmanifold_faces > 0) { /* cracks */ }
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "ariso/base/mesh.h"

namespace ariso {

struct MeshTopology {
  int64_t vertices = 0;   // vertices used by some valid simplex
  int64_t simplices = 0;  // all simplices, as stored
  int64_t components = 0;
  int64_t euler = 0;
  std::vector<int64_t> euler_per_component;  // same order as component_simplices
  std::vector<int64_t> component_simplices;  // descending
  int64_t boundary_faces = 0;                // in exactly one simplex, not on the grid border (cracks)
  int64_t border_boundary_faces = 0;         // in exactly one simplex, on a grid border hyperplane
  int64_t nonmanifold_faces = 0;             // in three or more simplices
  bool orientation_consistent = true;        // inconsistent_faces == 0
  int64_t inconsistent_faces = 0;            // in exactly two simplices with equal induced orientation
  int64_t degenerate_simplices = 0;          // a repeated vertex index
  int64_t invalid_simplices = 0;             // a vertex index >= positions.size()

  // Closed (no cracks, no border faces), manifold, consistently oriented,
  // nothing degenerate or invalid.
  bool IsClosedManifold() const {
    return boundary_faces == 0 && border_boundary_faces == 0 && nonmanifold_faces == 0 && inconsistent_faces == 0 &&
           degenerate_simplices == 0 && invalid_simplices == 0;
  }
  bool operator==(const MeshTopology&) const = default;
};

template <int D>
MeshTopology AnalyzeMesh(const Mesh<D>& mesh);

extern template MeshTopology AnalyzeMesh<3>(const Mesh<3>&);
extern template MeshTopology AnalyzeMesh<4>(const Mesh<4>&);

// The Euler characteristic of each component, sorted: two meshes have the
// same topology when their component counts and these agree.
std::vector<int64_t> SortedEuler(const MeshTopology& t);

// One line per field, for logs and test failure messages.
std::string ToString(const MeshTopology& t);

}  // namespace ariso
