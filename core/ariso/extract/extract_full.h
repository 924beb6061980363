// Full-resolution isosurface extraction, one code path for D = 3 and 4.
//
// Every grid cube (voxel) whose corners are not all of one sign contributes
// the table patch of its labelling (iso_table.h). Patch vertices are welded
// by grid edge: each bipolar grid edge carries exactly one vertex, linearly
// interpolated between its end values, so neighbouring cubes share it. The
// result is closed where the isosurface does not meet the grid border,
// every face in exactly two simplices, oriented from `+` to `-` (mesh.h).
//
// Method (Flying Edges-like, four passes over x-rows, parallel with TBB):
// count the bipolar edges of every row and the simplices of every cube row
// from the sign bits, prefix-sum both into output offsets, then fill vertices
// and simplices in place. Vertex and simplex order is fixed by the grid, so
// the mesh is identical for any number of threads.
//
// Extra memory beyond the labels and the output: 16 bytes per x-row.
//
//   ARISO_ASSIGN_OR_RETURN(SignLabels<3> labels, ComputeSignLabels(grid, iso));
//   ARISO_ASSIGN_OR_RETURN(Mesh<3> mesh, ExtractFull(grid, labels, iso, {.normals = true}));
#pragma once

#include "absl/status/statusor.h"
#include "ariso/base/grid.h"
#include "ariso/base/mesh.h"
#include "ariso/base/monitor.h"
#include "ariso/base/sign_labels.h"

namespace ariso {

struct FullExtractOptions {
  // Vertex normals from the field's gradient (central differences, one-sided
  // at the border), interpolated along the edge like the position.
  bool normals = false;
};

// `labels` must be ComputeSignLabels(grid, isovalue). Vertex positions follow
// the rule of docs/design.md §2.4: t = (isovalue - f0) / (f1 - f0) from the `-` end; a
// non-finite sample on the edge puts the vertex at the edge midpoint.
// Errors: InvalidArgument for a non-finite isovalue or mismatched labels,
// ResourceExhausted past 2^32 - 1 vertices, Cancelled when the monitor asks.
template <int D>
absl::StatusOr<Mesh<D>> ExtractFull(const Grid<D>& grid, const SignLabels<D>& labels, double isovalue,
                                    const FullExtractOptions& options = {}, const Monitor* monitor = nullptr);

}  // namespace ariso
