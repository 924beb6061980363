// The working memory of one query's computation, estimated before it runs
// from what it will touch: the memory it holds on top of the volume and of
// what the caches already hold, at its peak, until its product is encoded.
// The server admits computations by it (server/admission.h); `ariso extract
// --stats` reports it beside the peak it measured.
//
// What a computation touches (analysis/band_survey.h): the grid's vertices,
// the cubes the band crosses (active cubes), how finely the partition must
// cut around them (the rough cubes), and what full resolution makes at the
// isovalue (its vertices and simplices), counted in one pass over the
// samples; or, when the partition or the 4D isosurface is cached, that
// stage's own sizes. The bytes per unit of each are measured (the peak RSS of
// real runs, tests/server/work_estimate_test.cc and bench/memory.sh) and set
// so that the estimate is never below a measured peak:
//
//   computation                       bytes
//   full resolution                   per vertex, per full-resolution vertex and simplex
//   adaptive, cold (flags, partition, per vertex, per active cube, per rough cube
//     conforming, extraction)          (+ per cube of the ROI, per vertex with a cleanup)
//   adaptive, partition cached        per active element, per cuttable edge of its index
//   4D slice of cached tetrahedra     per tetrahedron that the slice's time interval holds
//   interval volume                   the lift's samples + its 4D isosurface as above
//   + the encoding                    per vertex and simplex of the product (Draco, .tet, glTF)
//   + a fixed part per computation and per worker thread
//
// The tables and their measured ratios are in docs/service.md ("Memory").
//
//   ARISO_ASSIGN_OR_RETURN(WorkEstimate w, EstimateWork(grid, query, HeldStages<3>{}));
//   // w.bytes; w.terms.active_cubes
#pragma once

#include <cstdint>

#include "absl/status/statusor.h"
#include "ariso/base/grid.h"
#include "ariso/base/monitor.h"
#include "ariso/product/extract_query.h"
#include "ariso/product/product.h"
#include "ariso/product/work_memory.h"

namespace ariso {

// What the caches hold for the query: its partition (adaptive, not interval
// volumes), its 4D isosurface (4D volumes and interval volumes).
template <int D>
struct HeldStages {
  const AdaptiveMesh<D>* partition = nullptr;
  const TetSurface* tets = nullptr;
};

// `query` must have passed ValidateQuery for `grid`. Errors: Cancelled.
template <int D>
absl::StatusOr<WorkEstimate> EstimateWork(const Grid<D>& grid, const ExtractQuery& query, const HeldStages<D>& cached,
                                          const Monitor* monitor = nullptr);

}  // namespace ariso
