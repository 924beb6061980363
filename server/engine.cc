#include "engine.h"

#include <bit>
#include <cstring>

#include "absl/strings/str_cat.h"
#include "ariso/mesh_check.h"
#include "ariso/mesh_io.h"
#include "ariso/status_macros.h"

namespace ariso::server {

std::string_view CacheUseName(CacheUse use) {
  switch (use) {
    case CacheUse::kNotUsed: return "unused";
    case CacheUse::kHit: return "hit";
    case CacheUse::kMiss: return "miss";
  }
  return "?";
}

std::string EncodeTetraRaw(const Mesh<4>& mesh) {
  static_assert(std::endian::native == std::endian::little, "the tetra encoding is little endian");
  const auto v = static_cast<uint32_t>(mesh.positions.size());
  const auto t = static_cast<uint32_t>(mesh.simplices.size());
  std::string out(8 + 16 * size_t{v} + 16 * size_t{t}, '\0');
  char* p = out.data();
  std::memcpy(p, &v, 4);
  std::memcpy(p + 4, &t, 4);
  p += 8;
  for (const Point<4>& q : mesh.positions) {
    const Point<4> w = ToWorld(mesh, q);
    std::memcpy(p, w.data(), 16);
    p += 16;
  }
  std::memcpy(p, mesh.simplices.data(), 16 * size_t{t});
  return out;
}

namespace {

// Doubles in keys by their bits: equal keys mean equal requests.
std::string Bits(double v) { return absl::StrCat(absl::Hex(std::bit_cast<uint64_t>(v))); }

// The flags' key. Cleanup below 2 vertices changes nothing: keyed as 0.
std::string FlagsKey(const std::string& volume_id, const IsosurfaceRequest& r) {
  const Band band = r.band.value_or(Band::Of(r.isovalue));
  return absl::StrCat(volume_id, "|band ", Bits(band.lo), " ", Bits(band.hi), "|cleanup ",
                      r.min_component < 2 ? 0 : r.min_component);
}

template <int D>
std::string PartitionKey(const std::string& flags_key, const PartitionOptions<D>& o) {
  std::string key = absl::StrCat(flags_key, "|box ", o.max_box, "|ratio ", o.ratio);
  if (o.roi) {
    absl::StrAppend(&key, "|roi");
    for (int a = 0; a < D; ++a) absl::StrAppend(&key, " ", o.roi->lo[a], ",", o.roi->hi[a]);
  }
  return key;
}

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
  const std::string flags_key = FlagsKey(volume_id, request);
  ARISO_ASSIGN_OR_RETURN(auto flags, cache.GetOrCompute<BandFlags<D>>(CacheKind::kFlags, flags_key, monitor, [&] {
    return PrepareBand(grid, band, request.min_component, seconds, monitor);
  }));
  report->flags = flags.hit ? CacheUse::kHit : CacheUse::kMiss;
  ARISO_ASSIGN_OR_RETURN(auto partition, cache.GetOrCompute<AdaptiveMesh<D>>(
                                             CacheKind::kPartition, PartitionKey(flags_key, options), monitor,
                                             [&] { return PreparePartition(*flags.value, options, seconds, monitor); }));
  report->partition = partition.hit ? CacheUse::kHit : CacheUse::kMiss;
  return Stages<D>{flags.value, partition.value};
}

template <int D>
absl::Status CheckQuery(const Grid<D>& grid, const ExtractQuery& q) {
  const IsosurfaceRequest& r = q.request;
  if (r.full && (r.band || !r.roi_lo.empty() || !r.roi_hi.empty() || r.min_component != 0)) {
    return absl::InvalidArgumentError("band, roi and min_component apply to adaptive extraction only, not to full");
  }
  if (q.time && D == 3) return absl::InvalidArgumentError("a slice time applies to 4D volumes only");
  if (!q.interval_isovalues.empty() && D == 4) {
    return absl::InvalidArgumentError("interval volumes are made from 3D volumes only");
  }
  if (q.time) {
    if (!std::isfinite(*q.time) || *q.time < 0 || *q.time > static_cast<double>(grid.dims[D - 1] - 1)) {
      return absl::InvalidArgumentError(
          absl::StrCat("the slice time must lie in [0, ", grid.dims[D - 1] - 1, "], the volume's time steps"));
    }
    return absl::UnimplementedError("4D time slices are not served yet (issue 4); ask for the tetrahedral mesh");
  }
  if (!q.interval_isovalues.empty()) return absl::UnimplementedError("interval volumes are not served yet (issue 4)");
  return ValidateDracoOptions(q.draco);
}

template <int D>
void Bounds(const Mesh<D>& mesh, EncodedMesh* out) {
  if (mesh.positions.empty()) return;
  const auto [lo, hi] = PositionBounds(mesh);
  out->bounds_min.assign(lo.begin(), lo.end());
  out->bounds_max.assign(hi.begin(), hi.end());
}

template <int D>
absl::StatusOr<ExtractAnswer> ExtractFrom(StageCache& cache, const std::string& volume_id, const Grid<D>& grid,
                                          const ExtractQuery& query, const Monitor* monitor) {
  const IsosurfaceRequest& r = query.request;
  ARISO_RETURN_IF_ERROR(CheckQuery(grid, query));
  ARISO_ASSIGN_OR_RETURN(const PartitionOptions<D> options, ValidateRequest(grid, r));
  ExtractAnswer answer;
  // The partition's key (or the volume's at full resolution) and what the
  // mesh adds; Draco settings only where they apply (3D).
  std::string mesh_key = r.full ? absl::StrCat(volume_id, "|full") : PartitionKey(FlagsKey(volume_id, r), options);
  absl::StrAppend(&mesh_key, "|iso ", Bits(r.isovalue), "|normals ", r.normals, "|analyze ", query.analyze);
  if (D == 3) absl::StrAppend(&mesh_key, "|draco ", query.draco.position_bits, " ", query.draco.speed);
  ARISO_ASSIGN_OR_RETURN(auto found, cache.GetOrCompute<EncodedMesh>(CacheKind::kMesh, mesh_key, monitor, [&]()
                                                                         -> absl::StatusOr<EncodedMesh> {
    EncodedMesh out;
    Mesh<D> mesh;
    std::optional<AdaptiveCounts> counts;
    if (r.full) {
      ARISO_ASSIGN_OR_RETURN(Isosurface<D> iso, ExtractIsosurface(grid, r, monitor));
      mesh = std::move(iso.mesh);
      answer.seconds = std::move(iso.seconds);
    } else {
      ARISO_ASSIGN_OR_RETURN(const Stages<D> stages,
                             FindStages(cache, volume_id, grid, r, options, monitor, &answer.cache, &answer.seconds));
      ARISO_ASSIGN_OR_RETURN(mesh, ExtractAdaptive(grid, *stages.flags, *stages.partition, r.isovalue,
                                                   {.normals = r.normals}, &answer.seconds, monitor));
      counts = CountsOf(r, *stages.flags, *stages.partition);
    }
    // Encoding does not poll: do not start it for a call that is gone.
    if (IsCancelled(monitor)) return absl::CancelledError("extraction cancelled");
    Stopwatch watch;
    out.stats = MakeExtractStats(mesh, r.isovalue, r.full ? "full" : "adaptive");
    out.stats.adaptive = counts;
    Bounds(mesh, &out);
    if constexpr (D == 3) {
      DracoOptions draco = query.draco;
      draco.normals = r.normals;
      ARISO_ASSIGN_OR_RETURN(out.bytes, EncodeDraco(mesh, draco, /*world=*/true));
      out.encoding = MeshEncoding::kDraco;
    } else {
      out.bytes = EncodeTetraRaw(mesh);
      out.encoding = MeshEncoding::kTetraRaw;
    }
    answer.seconds.emplace_back("encode", watch.Lap());
    if (query.analyze) {
      out.stats.topology = AnalyzeMesh(mesh);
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
