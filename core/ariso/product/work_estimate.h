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
// stage's own sizes (the elements the isovalue cuts and the cuttable edges;
// the tetrahedra the slice can cut). Each kind of computation
// (full resolution; adaptive from the samples without and with a band, with
// the error bound checked exactly, in 4D, of a lift; from a cached partition;
// from cached tetrahedra) has its bytes per counted unit and a fixed part,
// measured as the peak resident memory of real runs and set so that the
// estimate is never below a measured peak (work_estimate.cc has the table;
// docs/service.md, "Memory", what it means for a volume and how close it
// comes). An interval volume adds its lift's samples; a topology check
// (query.analyze) its mesh_check.h cost.
//
//   ARISO_ASSIGN_OR_RETURN(WorkEstimate w, EstimateWork(grid, valid_query, HeldStages<3>{}));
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

// `query` was validated for `grid`. Errors: Cancelled.
template <int D>
absl::StatusOr<WorkEstimate> EstimateWork(const Grid<D>& grid, const ValidQuery<D>& query, const HeldStages<D>& cached,
                                          const Monitor* monitor = nullptr);

// A bricked query of a volume read by region, before any sample is read
// (kind "bricked"): the bricks in flight at BrickBytes each (bricked.h). The
// welded mesh is not in it (nothing tells its size before the bricks run).
template <int D>
absl::StatusOr<WorkEstimate> EstimateBrickedWork(const BrickSource<D>& source, const ValidQuery<D>& query,
                                                 const BrickedOptions& options);

}  // namespace ariso
