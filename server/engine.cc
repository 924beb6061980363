#include "engine.h"

#include <cmath>
#include <variant>

#include "absl/strings/str_cat.h"
#include "ariso/base/mesh_world.h"
#include "ariso/base/status_macros.h"
#include "ariso/meshes/gltf.h"
#include "ariso/meshes/tet_codec.h"
#include "ariso/product/work_estimate.h"
#include "cache_keys.h"

namespace ariso::server {
namespace {

// A seam of the product path filled from a cache, under `key`; records the
// hit or miss in `use`.
template <class T, class Key>
Seam<T> CacheSeam(StageCache& cache, Key key, const Monitor* monitor, CacheUse* use) {
  return [&cache, key = std::move(key), monitor,
          use](const Compute<T>& compute) -> absl::StatusOr<std::shared_ptr<const T>> {
    ARISO_ASSIGN_OR_RETURN(auto found, cache.GetOrCompute<T>(key, monitor, compute));
    *use = found.hit ? CacheUse::kHit : CacheUse::kMiss;
    return found.value;
  };
}

// The flags and the partition of `key` from the caches.
template <int D>
StageSeams<D> CachedStages(StageCache& cache, const PartitionKey<D>& key, const Monitor* monitor, CacheReport* report) {
  return {.flags = CacheSeam<BandFlags<D>>(cache, key.flags, monitor, &report->flags),
          .partition = CacheSeam<AdaptiveMesh<D>>(cache, key, monitor, &report->partition)};
}

template <int D>
void Bounds(const Mesh<D>& mesh, EncodedMesh* out) {
  if (mesh.positions.empty()) return;
  const auto [lo, hi] = PositionBounds(mesh);
  out->bounds_min.assign(lo.begin(), lo.end());
  out->bounds_max.assign(hi.begin(), hi.end());
}

// The encoded product of a query: the mesh cache's entry. `to_world`: the
// volume's affine as a map from the mesh's world positions (glb only).
absl::StatusOr<EncodedMesh> Encode(Product product, const ExtractQuery& query,
                                   const std::optional<std::array<double, 12>>& to_world, StageSeconds& seconds) {
  EncodedMesh out;
  Stopwatch watch;
  if (product.is_tetrahedra()) {
    Bounds(product.tets->mesh, &out);
    ARISO_ASSIGN_OR_RETURN(out.bytes, EncodeTet(product.tets->mesh));
    out.encoding = MeshEncoding::kArisoTet;
  } else {
    Bounds(product.triangles, &out);
    DracoOptions draco = query.draco;
    draco.normals = query.request.normals;
    if (query.glb) {
      GltfOptions gltf{.draco = true, .draco_options = draco, .normals = draco.normals, .world = true};
      gltf.to_world = to_world;
      ARISO_ASSIGN_OR_RETURN(out.bytes, EncodeGlb(product.triangles, gltf));
      out.encoding = MeshEncoding::kGlb;
    } else {
      DracoReport report;
      ARISO_ASSIGN_OR_RETURN(DracoParts parts, EncodeDracoParts(product.triangles, draco, /*world=*/true, &report));
      out.bytes = std::move(parts.bytes);
      out.part_bytes = std::move(parts.part_bytes);
      product.stats.draco = report;
      out.encoding = MeshEncoding::kDraco;
    }
  }
  seconds.emplace_back(Stage::kEncode, watch.Lap());
  out.stats = std::move(product.stats);
  return out;
}

// The stages the caches hold for a query's computation, held so that its
// estimate can count them (a partition being computed is waited for).
template <int D>
struct Held {
  std::shared_ptr<const TetSurface> tets;
  std::shared_ptr<const AdaptiveMesh<D>> partition;
  HeldStages<D> stages() const { return {.partition = partition.get(), .tets = tets.get()}; }
};

template <int D>
Held<D> HeldFor(const StageCache& cache, const MeshKey<D>& key, bool tetrahedra, const Monitor* monitor) {
  Held<D> held;
  if (tetrahedra) held.tets = cache.Peek<TetSurface>(key.surface, monitor);
  if (const auto* p = std::get_if<PartitionKey<D>>(&key.surface.source); p != nullptr && held.tets == nullptr) {
    held.partition = cache.Peek<AdaptiveMesh<D>>(*p, monitor);
  }
  return held;
}

// What would fit the budget instead of `work`, for its refusal.
std::string WhatWouldFit(const WorkEstimate& work, const ExtractQuery& q, const AdmissionOptions& options) {
  const auto mib = [](int64_t bytes) { return (bytes + (1 << 20) - 1) >> 20; };
  std::string advice = absl::StrCat("it would fit with --work-mb ", mib(work.bytes));
  const bool adaptive = !q.request.full && (work.kind == "cold" || work.kind == "from partition");
  if (adaptive && work.full_resolution_bytes > 0 &&
      static_cast<size_t>(work.full_resolution_bytes) <= options.budget_bytes) {
    absl::StrAppend(&advice, ", or at full resolution (about ", mib(work.full_resolution_bytes), " MiB)");
  }
  if (adaptive && q.request.band) {
    absl::StrAppend(&advice, ", or with a narrower band (this one crosses ", work.terms.active_cubes, " cubes)");
  }
  if (!q.interval_isovalues.empty()) absl::StrAppend(&advice, ", or with fewer isovalues");
  if (work.terms.roi_cubes > 0) {
    absl::StrAppend(&advice, ", or with a smaller region of interest (its ", work.terms.roi_cubes,
                    " cubes stay at full resolution)");
  }
  return advice;
}

// Room for the query's computation, estimated (into `*work`) when its turn
// in the queue comes; refused at once, saying what would fit, when it
// exceeds the whole budget.
template <int D>
absl::StatusOr<WorkTicket> AdmitWork(WorkAdmission& admission, const Grid<D>& grid, const ValidQuery<D>& q,
                                     const HeldStages<D>& held, const Monitor* monitor,
                                     std::optional<WorkEstimate>* work) {
  return admission.Admit(
      [&]() -> absl::StatusOr<WorkNeed> {
        ARISO_ASSIGN_OR_RETURN(*work, EstimateWork(grid, q, held, monitor));
        return WorkNeed{.bytes = static_cast<size_t>((*work)->bytes),
                        .advice = WhatWouldFit(**work, q.query(), admission.options())};
      },
      monitor);
}

template <int D>
absl::StatusOr<ExtractAnswer> ExtractFrom(StageCache& cache, WorkAdmission& admission, const Grid<D>& grid,
                                          const ExtractQuery& query, const Monitor* monitor) {
  ARISO_ASSIGN_OR_RETURN(const ValidQuery<D> valid, ValidateQuery(grid, query));
  ARISO_RETURN_IF_ERROR(ValidateDracoOptions(query.draco));
  if constexpr (D == 3) {
    const double lift_bytes = LiftBytes(grid, query.interval_isovalues.size());
    if (!query.interval_isovalues.empty() && lift_bytes > static_cast<double>(cache.budget_bytes())) {
      return absl::ResourceExhaustedError(absl::StrCat(
          "the interval volume's lift takes ", lift_bytes / (1 << 20), " MiB, more than the whole cache budget (",
          static_cast<double>(cache.budget_bytes()) / (1 << 20), " MiB, --cache-mb)"));
    }
  }
  ExtractAnswer answer;
  const MeshKey<D> key = MeshKeyOf(query, valid.options());
  const bool tetrahedra = D == 4 || !query.interval_isovalues.empty();
  ARISO_ASSIGN_OR_RETURN(
      auto found, cache.GetOrCompute<EncodedMesh>(key, monitor, [&]() -> absl::StatusOr<EncodedMesh> {
        const Held<D> held = HeldFor(cache, key, tetrahedra, monitor);
        ARISO_ASSIGN_OR_RETURN(const WorkTicket ticket,
                               AdmitWork(admission, grid, valid, held.stages(), monitor, &answer.work));
        // An adaptive surface's key holds its partition's; full resolution and
        // an interval's lift use no cached stages.
        ProductSeams<D> seams;
        if (const auto* partition = std::get_if<PartitionKey<D>>(&key.surface.source)) {
          seams.stages = CachedStages(cache, *partition, monitor, &answer.cache);
        }
        if (tetrahedra) {
          seams.tets = CacheSeam<TetSurface>(cache, key.surface, monitor, &answer.cache.tets);
        }
        ARISO_ASSIGN_OR_RETURN(Product product, MakeProduct(grid, valid, seams, monitor));
        answer.seconds = std::move(product.stats.seconds);
        product.stats.seconds.clear();
        // Encoding does not poll: do not start it for a call that is gone.
        if (IsCancelled(monitor)) return absl::CancelledError("extraction cancelled");
        std::optional<std::array<double, 12>> to_world;
        if (query.glb && grid.index_to_world) {  // only a .glb carries it
          to_world = GridFrameToWorld({grid.spacing[0], grid.spacing[1], grid.spacing[2]},
                                      {grid.origin[0], grid.origin[1], grid.origin[2]}, *grid.index_to_world);
        }
        return Encode(std::move(product), query, to_world, answer.seconds);
      }));
  answer.cache.mesh = found.hit ? CacheUse::kHit : CacheUse::kMiss;
  answer.mesh = found.value;
  return answer;
}

}  // namespace

Engine::Engine(std::vector<std::shared_ptr<const LoadedVolume>> volumes, size_t cache_budget_bytes,
               const AdmissionOptions& admission)
    : volumes_(std::move(volumes)), cache_(cache_budget_bytes), admission_(admission) {}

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
  return std::visit([&](const auto& grid) { return ExtractFrom(cache_, admission_, grid, query, monitor); },
                    volume->volume);
}

absl::StatusOr<PrepareAnswer> Engine::Prepare(const std::string& volume_id, const IsosurfaceRequest& request,
                                              const Monitor* monitor) const {
  ARISO_ASSIGN_OR_RETURN(const LoadedVolume* volume, Find(volume_id));
  if (request.full) return absl::InvalidArgumentError("full resolution has nothing to prepare");
  return std::visit(
      [&](const auto& grid) -> absl::StatusOr<PrepareAnswer> {
        constexpr int D = std::remove_cvref_t<decltype(grid)>::kDim;
        ExtractQuery query;
        query.request = request;
        ARISO_ASSIGN_OR_RETURN(const ValidQuery<D> valid, ValidateQuery(grid, query));
        const PartitionOptions<D>& options = valid.options();
        PrepareAnswer answer;
        const PartitionKey<D> key = PartitionKeyOf(volume->entry.id, request, options);
        std::optional<WorkTicket> ticket;
        if (cache_.Peek<AdaptiveMesh<D>>(key, monitor) == nullptr) {
          ARISO_ASSIGN_OR_RETURN(WorkTicket t,
                                 AdmitWork(admission_, grid, valid, HeldStages<D>{}, monitor, &answer.work));
          ticket.emplace(std::move(t));
        }
        const StageSeams<D> seams = CachedStages(cache_, key, monitor, &answer.cache);
        ARISO_ASSIGN_OR_RETURN(const AdaptiveStages<D> stages,
                               PrepareStages(grid, request, options, seams, &answer.seconds, monitor));
        answer.counts = CountsOf(request, *stages.flags, *stages.partition);
        answer.flags_bytes = stages.flags->memory_bytes();
        answer.partition_bytes = stages.partition->memory_bytes();
        return answer;
      },
      volume->volume);
}

}  // namespace ariso::server
