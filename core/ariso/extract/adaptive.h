// The adaptive pipeline in its three cacheable stages (docs/design.md §3). Each
// stage is a function of the previous stage's value and its own parameters,
// so a server keeps each result under its key and a new isovalue inside a
// cached band costs only the last stage:
//
//   BandFlags      (volume, band, cleanup)       cleanup + labels      (band_flags.h)
//   AdaptiveMesh   (+ max_box, ratio, ROI,       partition + conform   (conform.h)
//                   move rule, max error)        + edge index          (element_edges.h)
//   Mesh           (+ isovalue, normals)         extraction            (extract_elements.h)
//
// Every stage appends its wall-clock seconds per step to `seconds`.
//
//   StageSeconds s;
//   ARISO_ASSIGN_OR_RETURN(BandFlags<3> flags, PrepareBand(grid, {1000, 1200}, 100, &s));
//   ARISO_ASSIGN_OR_RETURN(AdaptiveMesh<3> elements, PreparePartition(grid, flags, {.max_box = 8}, &s));
//   ARISO_ASSIGN_OR_RETURN(Mesh<3> mesh, ExtractAdaptive(grid, flags, elements, 1100, {}, &s));
#pragma once

#include "absl/status/statusor.h"
#include "ariso/adaptive/band_flags.h"
#include "ariso/adaptive/conform.h"
#include "ariso/adaptive/partition.h"
#include "ariso/base/grid.h"
#include "ariso/base/mesh.h"
#include "ariso/base/monitor.h"
#include "ariso/extract/element_edges.h"
#include "ariso/extract/extract_elements.h"

namespace ariso {

template <int D>
struct AdaptiveMesh {
  PartitionOptions<D> options;
  int64_t boxes = 0;      // boxes of the initial partition
  ConformedMesh<D> mesh;  // the elements, and what conforming did
  ElementEdges<D> edges;  // their edges the band can cut (element_edges.h)
  size_t memory_bytes() const { return mesh.memory_bytes() + edges.memory_bytes(); }
};

// Steps 1-2 of the paper: topological cleanup (when min_component > 1) and
// the band's labels. Errors: InvalidArgument for a bad band; Cancelled.
template <int D>
absl::StatusOr<BandFlags<D>> PrepareBand(const Grid<D>& grid, const Band& band, int64_t min_component,
                                         StageSeconds* seconds, const Monitor* monitor = nullptr);

// Steps 2-5: the partition into MP boxes, balance, preprocessing split and
// hanging-vertex contraction; then the index of the elements' edges. Errors: InvalidArgument for bad options;
// Cancelled.
template <int D>
absl::StatusOr<AdaptiveMesh<D>> PreparePartition(const Grid<D>& grid, const BandFlags<D>& flags,
                                                 const PartitionOptions<D>& options, StageSeconds* seconds,
                                                 const Monitor* monitor = nullptr);

// Step 6: the isosurface at `isovalue`, which must lie inside the band.
template <int D>
absl::StatusOr<Mesh<D>> ExtractAdaptive(const Grid<D>& grid, const BandFlags<D>& flags, const AdaptiveMesh<D>& elements,
                                        double isovalue, const ElementExtractOptions<D>& options, StageSeconds* seconds,
                                        const Monitor* monitor = nullptr);

}  // namespace ariso
