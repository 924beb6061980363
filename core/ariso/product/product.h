// The product path: what one query (extract_query.h) makes of one volume,
// and its stats. `ariso extract`, `ariso interval` and the service's engine
// all call MakeProduct; the engine only adds its caches, through the seams.
//
//   3D volume ── ExtractIsosurface ─────────────────────────────── triangles
//                 (seams: flags, partition)
//   4D volume ── ExtractIsosurface ──┐
//   3D volume + interval isovalues   ├─ TetSurface (seam) ─┬───── tetrahedra
//     ── LiftToLayers ── ExtractIsosurface (of the lift) ──┘ └─ at a time: slice (triangles)
//
// Every product's stats hold its counts, the adaptive counts, the time or
// the interval's isovalues and volume, the topology when query.analyze, and
// the seconds of the stages this call ran (none for a stage a seam gave).
// Encoding and writing are the caller's.
//
//   ARISO_ASSIGN_OR_RETURN(const ValidQuery<3> valid, ValidateQuery(grid, query));
//   ARISO_ASSIGN_OR_RETURN(Product p, MakeProduct(grid, valid, ProductSeams<3>{}, &monitor));
//   p.is_tetrahedra() ? WriteMesh(p.tets->mesh, "out.vtk") : WriteMesh(p.triangles, "out.ply");
#pragma once

#include <cstddef>
#include <memory>
#include <optional>
#include <utility>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "ariso/analysis/mesh_check.h"
#include "ariso/base/grid.h"
#include "ariso/base/mesh.h"
#include "ariso/base/monitor.h"
#include "ariso/base/seam.h"
#include "ariso/extract/bricked.h"
#include "ariso/extract/isosurface.h"
#include "ariso/fourd/interval_volume.h"  // LiftBytes: the size of the lift an interval volume makes
#include "ariso/fourd/slice.h"
#include "ariso/product/extract_query.h"
#include "ariso/product/extract_stats.h"
#include "ariso/volumes/volume_source.h"

namespace ariso {

// A 4D isosurface (of a 4D volume, or of a 3D volume's lift for an interval
// volume) and its slice index: every time slice of one extraction only
// slices. Cost: the Mesh<4> (16 bytes per tetrahedron and per vertex) plus
// the index (4 bytes per tetrahedron per unit of w it spans).
struct TetSurface {
  Mesh<4> mesh;
  SliceIndex index;
  std::optional<AdaptiveCounts> counts;
  std::optional<BrickCounts> bricks;
  size_t memory_bytes() const { return sizeof(*this) + mesh.memory_bytes() + index.memory_bytes(); }
};

template <int D>
struct ProductSeams {
  StageSeams<D> stages;   // the flags and partition of the volume's isosurface (not of a lift)
  Seam<TetSurface> tets;  // 4D volumes and interval volumes
};

struct Product {
  ExtractStats stats;
  Mesh<3> triangles;                       // a 3D isosurface, a slice or an interval volume's boundary
  std::shared_ptr<const TetSurface> tets;  // 4D volumes and interval volumes
  bool triangles_of_tets = false;          // `triangles` were made from `tets` (a slice or a boundary)
  // The product is the tetrahedra (no time or boundary asked), not the triangles.
  bool is_tetrahedra() const { return tets != nullptr && !triangles_of_tets; }
};

template <int D>
class ValidQuery;

// Checks a query against a volume before any work: the one check of a query,
// whose result MakeProduct and EstimateWork take. InvalidArgument:
// ValidateRequest's errors; band, ROI or cleanup with full resolution;
// interval isovalues for a 4D volume; a time for a 3D volume without
// interval isovalues, or outside the volume's time range (4D: the 4th axis
// in world units) or the interval's layers [0, k - 1]; a boundary without
// interval isovalues, or with a time.
template <int D>
absl::StatusOr<ValidQuery<D>> ValidateQuery(const Grid<D>& grid, const ExtractQuery& query);
// The same for a volume read by region (bricked.h): the query must be
// bricked (request.brick > 0) and not an interval volume.
template <int D>
absl::StatusOr<ValidQuery<D>> ValidateQuery(const BrickSource<D>& source, const ExtractQuery& query);

// A query ValidateQuery accepted for a grid, with the partition options of
// its request (defaults for full resolution and interval volumes).
template <int D>
class ValidQuery {
 public:
  const ExtractQuery& query() const { return query_; }
  const PartitionOptions<D>& options() const { return options_; }

 private:
  ValidQuery(ExtractQuery query, PartitionOptions<D> options)
      : query_(std::move(query)), options_(std::move(options)) {}
  template <int E, class Volume>
  friend absl::StatusOr<ValidQuery<E>> ValidateQueryOf(const Volume&, const ExtractQuery&);

  ExtractQuery query_;
  PartitionOptions<D> options_;
};

// `query` was validated for `grid`. With a boundary (an interval volume
// without a time), the product holds both the tetrahedra and their
// boundary, and its stats are the boundary's. Errors: ExtractIsosurface's,
// LiftToLayers's (an interval volume's lift is transient: LiftBytes tells
// its size first); Cancelled.
template <int D>
absl::StatusOr<Product> MakeProduct(const Grid<D>& grid, const ValidQuery<D>& query, const ProductSeams<D>& seams,
                                    const Monitor* monitor = nullptr);
// The product of a bricked query of a volume read by region
// (ValidateQuery's second form): ExtractBricked's mesh, then as above (a 4D
// volume's slices at times, its tetrahedra through `tets`). Errors:
// ExtractBricked's.
template <int D>
absl::StatusOr<Product> MakeProduct(const BrickSource<D>& source, const ValidQuery<D>& query,
                                    const BrickedOptions& options, const Seam<TetSurface>& tets = {},
                                    const Monitor* monitor = nullptr);

// The regions of a volume opened by region (volume_source.h) as a brick
// source; `source` is of dimension D and outlives the result.
template <int D>
BrickSource<D> BricksOf(const VolumeSource& source);

}  // namespace ariso
