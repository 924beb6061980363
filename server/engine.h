// The service's work without gRPC: the product path (product.h) run through
// the caches of docs/design.md §3, which fill its seams.
//
//   Volume ─ BandFlags  key (volume, lo, hi, cleanup)
//              └─ Partition  key (+ roi, max_box, ratio, move rule, max error)
//                   ├─ Mesh  key (+ isovalue, normals, Draco options, analyze)      3D
//                   └─ Tetrahedra key (+ isovalue, normals)                        4D
//                        └─ Mesh  key (+ time and Draco options, or .tet; analyze)
//   Interval: Tetrahedra key (volume, isovalues, options) └─ Mesh (as for 4D)
//
// The keys are typed, one struct per stage (cache_keys.h). A request first
// looks for its encoded mesh; on a miss it finds or computes
// the band's flags, then the partition, and extracts only the last stage. A
// full-resolution request uses the mesh cache alone (4D: and the tetrahedra).
// A 4D isosurface is kept as tetrahedra with their slice index (TetSurface),
// so every time slice of one extraction only slices (and encodes). An interval
// volume lifts the volume for the computation only (k samples per voxel,
// refused beyond the cache budget) and keeps its tetrahedra.
//
// Only a request that computes asks the WorkAdmission for room first (the
// one that computes a missing mesh, a Prepare whose partition is missing;
// admission.h), with the estimate of work_estimate.h: from the survey of the
// samples for what must be computed from them, or from the sizes of the
// partition (4D and interval volumes: the tetrahedra) when it is cached or
// being computed (the estimate waits for it).
//
//   Engine engine(volumes, 512 << 20);
//   ExtractQuery q;  q.volume_id = "head";  q.request.isovalue = 1150;
//   ARISO_ASSIGN_OR_RETURN(ExtractAnswer a, engine.Extract(q, &monitor));
//   // a.mesh->bytes (Draco), a.mesh->stats, a.cache.partition == CacheUse::kHit, a.seconds
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "admission.h"
#include "ariso/meshes/draco_codec.h"
#include "ariso/product/extract_query.h"
#include "ariso/product/extract_stats.h"
#include "ariso/product/product.h"
#include "ariso/product/work_memory.h"
#include "catalog.h"
#include "stage_cache.h"

namespace ariso::server {

enum class MeshEncoding { kDraco, kArisoTet, kGlb };

// The mesh cache's entry: what a response sends.
struct EncodedMesh {
  ExtractStats stats;                          // counts, adaptive counts, topology when analyzed (no seconds)
  std::vector<double> bounds_min, bounds_max;  // world units; empty for an empty mesh
  MeshEncoding encoding = MeshEncoding::kDraco;
  std::string bytes;
  std::vector<uint64_t> part_bytes;  // Draco: the sizes of the streams in `bytes`
  size_t memory_bytes() const {
    return sizeof(*this) + bytes.size() + 8 * (bounds_min.size() + bounds_max.size() + part_bytes.size()) +
           (stats.topology ? 8 * stats.topology->euler_per_component.size() : 0);
  }
};

struct ExtractAnswer {
  std::shared_ptr<const EncodedMesh> mesh;
  CacheReport cache;
  StageSeconds seconds;              // the stages this request ran (none on a mesh hit)
  std::optional<WorkEstimate> work;  // the computation it ran, as admitted (none on a mesh hit)
};

struct PrepareAnswer {
  CacheReport cache;  // flags and partition
  AdaptiveCounts counts;
  size_t flags_bytes = 0;
  size_t partition_bytes = 0;
  StageSeconds seconds;
  std::optional<WorkEstimate> work;  // none when the partition was cached
};

class Engine {
 public:
  Engine(std::vector<std::shared_ptr<const LoadedVolume>> volumes, size_t cache_budget_bytes,
         const AdmissionOptions& admission = {});

  const std::vector<std::shared_ptr<const LoadedVolume>>& volumes() const { return volumes_; }
  // NotFound for an unknown id, InvalidArgument for a malformed one (the
  // message never repeats a malformed id).
  absl::StatusOr<const LoadedVolume*> Find(const std::string& id) const;
  size_t volume_bytes() const;

  // Errors: NotFound (volume), InvalidArgument (ExtractIsosurface's, plus
  // options that do not apply: band / ROI / cleanup with full resolution,
  // a time for a 3D volume or outside the time range, interval isovalues for
  // a 4D one or not increasing, bad Draco options), ResourceExhausted (a
  // stage or an interval's lift larger than the cache budget), Cancelled.
  absl::StatusOr<ExtractAnswer> Extract(const ExtractQuery& query, const Monitor* monitor) const;
  // The flags and partition of an adaptive request (its isovalue only
  // chooses the band when none is given).
  absl::StatusOr<PrepareAnswer> Prepare(const std::string& volume_id, const IsosurfaceRequest& request,
                                        const Monitor* monitor) const;

  const StageCache& cache() const { return cache_; }
  const WorkAdmission& admission() const { return admission_; }

 private:
  std::vector<std::shared_ptr<const LoadedVolume>> volumes_;
  mutable StageCache cache_;
  mutable WorkAdmission admission_;
};

}  // namespace ariso::server
