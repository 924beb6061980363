#include "engine.h"

#include <cmath>

#include "absl/strings/str_cat.h"
#include "ariso/fourd/interval_volume.h"
#include "ariso/analysis/mesh_check.h"
#include "ariso/io/mesh_io.h"
#include "ariso/fourd/slice.h"
#include "ariso/base/status_macros.h"
#include "ariso/io/tet_codec.h"
#include "cache_keys.h"

namespace ariso::server {
namespace {

template <int D>
struct Stages {
  std::shared_ptr<const BandFlags<D>> flags;
  std::shared_ptr<const AdaptiveMesh<D>> partition;
};

template <int D>
absl::StatusOr<Stages<D>> FindStages(StageCache& cache, const std::string& volume_id, const Grid<D>& grid,
                                     const IsosurfaceRequest& request, const PartitionOptions<D>& options,
                                     const Monitor* monitor, CacheReport* report, StageSeconds* seconds) {
  const Band band = request.band.value_or(Band::Of(request.isovalue));
  const PartitionKey<D> key = PartitionKeyOf(volume_id, request, options);
  ARISO_ASSIGN_OR_RETURN(auto flags, cache.GetOrCompute<BandFlags<D>>(CacheKind::kFlags, key.flags.Encode(), monitor, [&] {
    return PrepareBand(grid, band, request.min_component, seconds, monitor);
  }));
  report->flags = flags.hit ? CacheUse::kHit : CacheUse::kMiss;
  ARISO_ASSIGN_OR_RETURN(auto partition, cache.GetOrCompute<AdaptiveMesh<D>>(
                                             CacheKind::kPartition, key.Encode(), monitor,
                                             [&] { return PreparePartition(grid, *flags.value, options, seconds, monitor); }));
  report->partition = partition.hit ? CacheUse::kHit : CacheUse::kMiss;
  return Stages<D>{flags.value, partition.value};
}

template <int D>
absl::Status CheckQuery(const Grid<D>& grid, const ExtractQuery& q) {
  const IsosurfaceRequest& r = q.request;
  if (r.full && (r.band || !r.roi_lo.empty() || !r.roi_hi.empty() || r.min_component != 0)) {
    return absl::InvalidArgumentError("band, roi and min_component apply to adaptive extraction only, not to full");
  }
  if (!q.interval_isovalues.empty() && D == 4) {
    return absl::InvalidArgumentError("interval volumes are made from 3D volumes only");
  }
  if (q.time && D == 3 && q.interval_isovalues.empty()) {
    return absl::InvalidArgumentError("a slice time applies to 4D volumes and interval volumes only");
  }
  if (q.time) {
    // The time range: the 4th axis in world units, or the layers.
    double first = 0, last = static_cast<double>(q.interval_isovalues.size()) - 1;
    if constexpr (D == 4) {
      first = grid.origin[3];
      last = grid.origin[3] + grid.spacing[3] * static_cast<double>(grid.dims[3] - 1);
    }
    if (!std::isfinite(*q.time) || *q.time < first || *q.time > last) {
      return absl::InvalidArgumentError(absl::StrCat("the slice time must lie in [", first, ", ", last, "], the ",
                                                     D == 4 ? "volume's time range" : "interval volume's layers"));
    }
  }
  return ValidateDracoOptions(q.draco);
}

template <int D>
void Bounds(const Mesh<D>& mesh, EncodedMesh* out) {
  if (mesh.positions.empty()) return;
  const auto [lo, hi] = PositionBounds(mesh);
  out->bounds_min.assign(lo.begin(), lo.end());
  out->bounds_max.assign(hi.begin(), hi.end());
}

// The mesh of a request, from the cached flags and partition when adaptive.
template <int D>
absl::StatusOr<Mesh<D>> ComputeMesh(StageCache& cache, const std::string& volume_id, const Grid<D>& grid,
                                    const IsosurfaceRequest& r, const PartitionOptions<D>& options,
                                    const Monitor* monitor, ExtractAnswer& answer,
                                    std::optional<AdaptiveCounts>& counts) {
  if (r.full) {
    ARISO_ASSIGN_OR_RETURN(Isosurface<D> iso, ExtractIsosurface(grid, r, monitor));
    answer.seconds = std::move(iso.seconds);
    return std::move(iso.mesh);
  }
  ARISO_ASSIGN_OR_RETURN(const Stages<D> stages,
                         FindStages(cache, volume_id, grid, r, options, monitor, &answer.cache, &answer.seconds));
  ARISO_ASSIGN_OR_RETURN(Mesh<D> mesh, ExtractAdaptive(grid, *stages.flags, *stages.partition, r.isovalue,
                                                       {.normals = r.normals}, &answer.seconds, monitor));
  counts = CountsOf(r, *stages.flags, *stages.partition);
  return mesh;
}

// The interval volume's 4D isosurface: lifts the volume (transiently; the
// lift's flags and partition are not cached) and extracts the lift.
absl::StatusOr<TetSurface> ComputeInterval(const Grid<3>& grid, const ExtractQuery& q, size_t budget,
                                           const Monitor* monitor, ExtractAnswer& answer) {
  const double lift_bytes = LiftBytes(grid, q.interval_isovalues.size());
  if (lift_bytes > static_cast<double>(budget)) {
    return absl::ResourceExhaustedError(absl::StrCat("the interval volume's lift takes ", lift_bytes / (1 << 20),
                                                     " MiB, more than the whole cache budget (",
                                                     static_cast<double>(budget) / (1 << 20), " MiB, --cache-mb)"));
  }
  Stopwatch watch;
  ARISO_ASSIGN_OR_RETURN(const Grid<4> lift, LiftToLayers(grid, q.interval_isovalues));
  answer.seconds.emplace_back("lift", watch.Lap());
  ARISO_ASSIGN_OR_RETURN(Isosurface<4> iso, ExtractIsosurface(lift, LiftedRequest(q.request, lift.dims[3]), monitor));
  for (auto& stage : iso.seconds) answer.seconds.push_back(std::move(stage));
  TetSurface out{std::move(iso.mesh), {}, iso.adaptive};
  out.index = IndexForSlicing(out.mesh);
  return out;
}

template <int D>
absl::StatusOr<ExtractAnswer> ExtractFrom(StageCache& cache, const std::string& volume_id, const Grid<D>& grid,
                                          const ExtractQuery& query, const Monitor* monitor) {
  const IsosurfaceRequest& r = query.request;
  ARISO_RETURN_IF_ERROR(CheckQuery(grid, query));
  const bool interval = !query.interval_isovalues.empty();
  PartitionOptions<D> options;
  if (!interval) {
    ARISO_ASSIGN_OR_RETURN(options, ValidateRequest(grid, r));
  }
  ExtractAnswer answer;
  const MeshKey<D> key = MeshKeyOf(query, options);
  const bool tetrahedra = D == 4 || interval;  // made from a cached 4D isosurface
  ARISO_ASSIGN_OR_RETURN(auto found, cache.GetOrCompute<EncodedMesh>(CacheKind::kMesh, key.Encode(), monitor, [&]()
                                                                         -> absl::StatusOr<EncodedMesh> {
    EncodedMesh out;
    Mesh<3> triangles;
    std::shared_ptr<const TetSurface> tets;
    if (tetrahedra) {
      ARISO_ASSIGN_OR_RETURN(auto surface, cache.GetOrCompute<TetSurface>(CacheKind::kTets, key.surface.Encode(), monitor, [&]()
                                                                               -> absl::StatusOr<TetSurface> {
        if constexpr (D == 3) {
          return ComputeInterval(grid, query, cache.budget_bytes(), monitor, answer);
        } else {
          TetSurface t;
          ARISO_ASSIGN_OR_RETURN(t.mesh, ComputeMesh(cache, volume_id, grid, r, options, monitor, answer, t.counts));
          t.index = IndexForSlicing(t.mesh);
          return t;
        }
      }));
      answer.cache.tets = surface.hit ? CacheUse::kHit : CacheUse::kMiss;
      tets = surface.value;
      out.stats = MakeExtractStats(tets->mesh, r.isovalue, r.full ? "full" : "adaptive");
      out.stats.adaptive = tets->counts;
      if (interval) SetIntervalStats(out.stats, query.interval_isovalues, TetrahedraVolume(tets->mesh));
      if (query.time) {
        Stopwatch watch;
        ARISO_ASSIGN_OR_RETURN(triangles, SliceAtTime(tets->mesh, *query.time, &tets->index, monitor));
        answer.seconds.emplace_back("slice", watch.Lap());
        out.stats.time = *query.time;
        out.stats.vertices = static_cast<int64_t>(triangles.positions.size());
        out.stats.triangles = static_cast<int64_t>(triangles.simplices.size());
      }
    } else {
      std::optional<AdaptiveCounts> counts;
      if constexpr (D == 3) {
        ARISO_ASSIGN_OR_RETURN(triangles, ComputeMesh(cache, volume_id, grid, r, options, monitor, answer, counts));
      }
      out.stats = MakeExtractStats(triangles, r.isovalue, r.full ? "full" : "adaptive");
      out.stats.adaptive = counts;
    }
    // Encoding does not poll: do not start it for a call that is gone.
    if (IsCancelled(monitor)) return absl::CancelledError("extraction cancelled");
    Stopwatch watch;
    if (tetrahedra && !query.time) {
      Bounds(tets->mesh, &out);
      ARISO_ASSIGN_OR_RETURN(out.bytes, EncodeTet(tets->mesh));
      out.encoding = MeshEncoding::kArisoTet;
    } else {
      Bounds(triangles, &out);
      DracoOptions draco = query.draco;
      draco.normals = r.normals;
      DracoReport report;
      ARISO_ASSIGN_OR_RETURN(out.bytes, EncodeDraco(triangles, draco, /*world=*/true, &report));
      out.stats.draco = report;
      out.encoding = MeshEncoding::kDraco;
    }
    answer.seconds.emplace_back("encode", watch.Lap());
    if (query.analyze) {
      if (tetrahedra && !query.time) {
        out.stats.topology = AnalyzeMesh(tets->mesh);
        out.stats.topology_dimension = 4;
      } else {
        out.stats.topology = AnalyzeMesh(triangles);
        out.stats.topology_dimension = 3;
      }
      answer.seconds.emplace_back("analyze", watch.Lap());
    }
    return out;
  }));
  answer.cache.mesh = found.hit ? CacheUse::kHit : CacheUse::kMiss;
  answer.mesh = found.value;
  return answer;
}

}  // namespace

Engine::Engine(std::vector<std::shared_ptr<const LoadedVolume>> volumes, size_t cache_budget_bytes)
    : volumes_(std::move(volumes)), cache_(cache_budget_bytes) {}

absl::StatusOr<const LoadedVolume*> Engine::Find(const std::string& id) const {
  if (!IsValidVolumeId(id)) {
    return absl::InvalidArgumentError("volume ids are 1 to 64 characters of A-Z a-z 0-9 _ . -");
  }
  for (const auto& v : volumes_) {
    if (v->entry.id == id) return v.get();
  }
  return absl::NotFoundError(absl::StrCat("no volume '", id, "' on this server"));
}

size_t Engine::volume_bytes() const {
  size_t bytes = 0;
  for (const auto& v : volumes_) {
    bytes += std::visit([](const auto& g) { return g.sample_bytes(); }, v->volume);
  }
  return bytes;
}

absl::StatusOr<ExtractAnswer> Engine::Extract(const ExtractQuery& query, const Monitor* monitor) const {
  ARISO_ASSIGN_OR_RETURN(const LoadedVolume* volume, Find(query.volume_id));
  return std::visit([&](const auto& grid) { return ExtractFrom(cache_, volume->entry.id, grid, query, monitor); },
                    volume->volume);
}

absl::StatusOr<PrepareAnswer> Engine::Prepare(const std::string& volume_id, const IsosurfaceRequest& request,
                                              const Monitor* monitor) const {
  ARISO_ASSIGN_OR_RETURN(const LoadedVolume* volume, Find(volume_id));
  if (request.full) return absl::InvalidArgumentError("full resolution has nothing to prepare");
  return std::visit(
      [&](const auto& grid) -> absl::StatusOr<PrepareAnswer> {
        constexpr int D = std::remove_cvref_t<decltype(grid)>::kDim;
        ARISO_ASSIGN_OR_RETURN(const PartitionOptions<D> options, ValidateRequest(grid, request));
        PrepareAnswer answer;
        ARISO_ASSIGN_OR_RETURN(const Stages<D> stages, FindStages(cache_, volume->entry.id, grid, request, options,
                                                                  monitor, &answer.cache, &answer.seconds));
        answer.counts = CountsOf(request, *stages.flags, *stages.partition);
        answer.flags_bytes = stages.flags->memory_bytes();
        answer.partition_bytes = stages.partition->memory_bytes();
        return answer;
      },
      volume->volume);
}

}  // namespace ariso::server
