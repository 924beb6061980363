#include "service.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <thread>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "ariso/base/resident_memory.h"
#include "ariso/base/scalar_type.h"
#include "extract_text.h"
#include "header_proto.h"
#include "move_rule_proto.h"
#include "request_proto.h"

namespace ariso::server {
namespace {

grpc::Status ToGrpc(const absl::Status& s) {
  if (s.ok()) return grpc::Status::OK;
  return grpc::Status(static_cast<grpc::StatusCode>(s.code()), std::string(s.message()));
}

// Cancellation and deadline of one call, polled by the pipeline's threads.
// Once it says "cancelled" it keeps saying so, so a stage that saw it
// cannot be followed by one that did not.
class CallMonitor : public Monitor {
 public:
  // With a writer, progress goes to the client as `progress` messages.
  explicit CallMonitor(grpc::ServerContext* context, grpc::ServerWriter<v1::ExtractResponse>* writer = nullptr)
      : context_(context), writer_(writer) {
    // On the steady clock: the system clock may step.
    const auto left = context->deadline() - std::chrono::system_clock::now();
    deadline_ = left > std::chrono::hours(24 * 365) ? std::chrono::steady_clock::time_point::max()
                                                    : std::chrono::steady_clock::now() + left;
  }
  bool Cancelled() const override {
    if (cancelled_.load(std::memory_order_relaxed)) return true;
    if (std::chrono::steady_clock::now() > deadline_ || context_->IsCancelled()) {
      cancelled_.store(true, std::memory_order_relaxed);
      return true;
    }
    return false;
  }
  // Called from the pipeline's threads: one message when a stage starts,
  // then at most one per 100 ms.
  void Progress(std::string_view stage, double fraction) const override {
    if (writer_ == nullptr) return;
    std::lock_guard lock(progress_mutex_);
    const auto now = std::chrono::steady_clock::now();
    if (stage == last_stage_ && now - last_sent_ < std::chrono::milliseconds(100)) return;
    last_stage_ = std::string(stage);
    last_sent_ = now;
    v1::ExtractResponse message;
    message.mutable_progress()->set_stage(last_stage_);
    message.mutable_progress()->set_fraction(std::clamp(fraction, 0.0, 1.0));
    writer_->Write(message);  // a client that went away shows up as cancellation
  }
  // The status to answer once the pipeline stopped for us, or a write to the
  // client failed: the deadline, or a cancellation.
  grpc::Status Stopped(const absl::Status& s) const {
    if (!absl::IsCancelled(s)) return ToGrpc(s);
    // gRPC's timer may cancel the call a little before this clock gets there.
    if (std::chrono::steady_clock::now() > deadline_ - std::chrono::milliseconds(50)) {
      return grpc::Status(grpc::StatusCode::DEADLINE_EXCEEDED, "the deadline passed during the extraction");
    }
    return grpc::Status(grpc::StatusCode::CANCELLED, "the request was cancelled");
  }

 private:
  grpc::ServerContext* context_;  // IsCancelled is thread-safe
  std::chrono::steady_clock::time_point deadline_;
  mutable std::atomic<bool> cancelled_{false};
  grpc::ServerWriter<v1::ExtractResponse>* writer_;
  mutable std::mutex progress_mutex_;  // one Write at a time
  mutable std::string last_stage_;
  mutable std::chrono::steady_clock::time_point last_sent_;
};

void FillVolumeInfo(const LoadedVolume& v, v1::VolumeInfo* out) {
  out->set_id(v.entry.id);
  out->set_description(v.entry.description);
  for (int64_t count : v.histogram) out->add_histogram(static_cast<uint64_t>(count));
  if (v.entry.isovalue) out->set_default_isovalue(*v.entry.isovalue);
  std::visit(
      [&](const auto& g) {
        out->set_dimension(static_cast<uint32_t>(g.kDim));
        for (int a = 0; a < g.kDim; ++a) {
          out->add_dims(g.dims[a]);
          out->add_spacing(g.spacing[a]);
          out->add_origin(g.origin[a]);
        }
        out->set_scalar_type(std::string(ScalarName(g.type())));
        out->set_min_value(g.range.min);
        out->set_max_value(g.range.max);
        out->set_non_finite(g.range.non_finite);
        out->set_sample_bytes(g.sample_bytes());
        if (g.index_to_world) {
          for (double m : *g.index_to_world) out->add_index_to_world(m);
        }
      },
      v.volume);
}

void FillHeader(const ExtractAnswer& a, v1::ExtractHeader* h) {
  ExtractStats s = a.mesh->stats;
  s.seconds = a.seconds;
  s.work = a.work;
  s.bytes = static_cast<int64_t>(a.mesh->bytes.size());
  s.cache = a.cache;
  ToProto(s, h);
  for (double v : a.mesh->bounds_min) h->add_bounds_min(v);
  for (double v : a.mesh->bounds_max) h->add_bounds_max(v);
  for (uint64_t b : a.mesh->part_bytes) h->add_part_bytes(b);
  h->set_encoding(a.mesh->encoding == MeshEncoding::kDraco ? v1::MESH_ENCODING_DRACO
                  : a.mesh->encoding == MeshEncoding::kGlb ? v1::MESH_ENCODING_GLB
                                                           : v1::MESH_ENCODING_ARISO_TET);
}

// After a computation: hands the pages of its freed temporaries (hundreds
// of MB on large volumes) back to the system, so the server's RSS stays near
// its volumes plus its caches instead of its highest peak. Armed during a
// call, it runs when the call's handler ends, after the computation's
// admission ticket is freed, so the trim (up to ~100 ms on a large heap)
// does not hold a place another computation could take.
class MemoryRelease {
 public:
  ~MemoryRelease() {
    if (armed_) ReleaseFreeMemory();
  }
  void Arm() { armed_ = true; }

 private:
  bool armed_ = false;
};

// A mesh extracted from cached stages (a new isovalue of a prepared band, a
// slice of cached tetrahedra): its temporaries, tens of MB, are what the
// next such query needs again, so they stay with the allocator rather than
// be trimmed and faulted back in (docs/service.md, "Memory").
bool FromCachedStages(const CacheReport& cache) {
  return cache.partition == CacheUse::kHit || cache.tets == CacheUse::kHit;
}

// Failures that come after some computation (not a refused request).
bool WorkWasDone(const absl::Status& s) {
  return absl::IsCancelled(s) || absl::IsDeadlineExceeded(s) || absl::IsResourceExhausted(s) || absl::IsInternal(s);
}

// Ids as they go into logs: only well-formed ones verbatim.
std::string LoggedId(const std::string& id) { return IsValidVolumeId(id) ? id : "<malformed id>"; }

double SecondsSince(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

}  // namespace

bool IsosurfaceServiceImpl::IsPausePoint(const std::string& point) {
  return point == "header" || point == "chunk" || point == "end" || point == "prepare";
}

void IsosurfaceServiceImpl::PauseAt(const char* point) const {
  if (!options_.pause || options_.pause->point != point) return;
  std::fprintf(stderr, "ariso-server: test pause at %s\n", point);
  std::fflush(stderr);
  std::this_thread::sleep_for(std::chrono::milliseconds(options_.pause->ms));
}

absl::StatusOr<const Engine*> IsosurfaceServiceImpl::Loaded() const {
  const Engine* engine = engine_.load(std::memory_order_acquire);
  if (engine == nullptr) return absl::UnavailableError("ariso-server is loading its volumes; retry shortly");
  return engine;
}

grpc::Status IsosurfaceServiceImpl::ListVolumes(grpc::ServerContext*, const v1::ListVolumesRequest*,
                                                v1::ListVolumesResponse* response) {
  const absl::StatusOr<const Engine*> engine = Loaded();
  if (!engine.ok()) return ToGrpc(engine.status());
  for (const auto& v : (*engine)->volumes()) FillVolumeInfo(*v, response->add_volumes());
  return grpc::Status::OK;
}

grpc::Status IsosurfaceServiceImpl::GetVolume(grpc::ServerContext*, const v1::GetVolumeRequest* request,
                                              v1::VolumeInfo* response) {
  const absl::StatusOr<const Engine*> engine = Loaded();
  if (!engine.ok()) return ToGrpc(engine.status());
  absl::StatusOr<const LoadedVolume*> v = (*engine)->Find(request->volume_id());
  if (!v.ok()) return ToGrpc(v.status());
  FillVolumeInfo(**v, response);
  return grpc::Status::OK;
}

grpc::Status IsosurfaceServiceImpl::Extract(grpc::ServerContext* context, const v1::ExtractRequest* request,
                                            grpc::ServerWriter<v1::ExtractResponse>* writer) {
  const absl::StatusOr<const Engine*> engine = Loaded();
  if (!engine.ok()) return ToGrpc(engine.status());
  ++extract_requests_;
  const auto start = std::chrono::steady_clock::now();
  MemoryRelease release;
  absl::StatusOr<ExtractQuery> query = FromProto(*request);
  if (!query.ok()) return ToGrpc(query.status());
  // Progress messages end before the header: the pipeline has returned.
  const CallMonitor monitor(context, request->progress() ? writer : nullptr);
  absl::StatusOr<ExtractAnswer> answer = (*engine)->Extract(*query, &monitor);
  v1::ExtractResponse header;
  if (answer.ok()) FillHeader(*answer, header.mutable_header());
  if (options_.log) {
    const v1::ExtractHeader& h = header.header();
    const std::string what =
        answer.ok() ? absl::StrCat(MeshSummary(h), ", ", h.bytes(), " bytes, cache ", CacheSummary(h.cache()))
                    : answer.status().ToString();
    std::string stages;  // " (extract 21.8 encode 64.2; work 12 MiB cold)": those that ran, what was admitted
    if (answer.ok() && !answer->seconds.empty()) {
      for (const auto& [stage, seconds] : answer->seconds) {
        absl::StrAppendFormat(&stages, "%s%s %.1f", stages.empty() ? " (" : " ", std::string(StageName(stage)),
                              1e3 * seconds);
      }
      if (answer->work) {
        absl::StrAppendFormat(&stages, "; work %.0f MiB %s", static_cast<double>(answer->work->bytes) / (1 << 20),
                              answer->work->kind);
      }
      stages += ")";
    }
    std::fprintf(stderr, "ariso-server: extract %s iso %g %s: %s, %.1f ms%s\n", LoggedId(request->volume_id()).c_str(),
                 request->isovalue(), request->full() ? "full" : "adaptive", what.c_str(), 1e3 * SecondsSince(start),
                 stages.c_str());
  }
  if (answer.ok() ? answer->cache.mesh == CacheUse::kMiss && !FromCachedStages(answer->cache)
                  : WorkWasDone(answer.status())) {
    release.Arm();
  }
  const auto cancelled = [&](grpc::Status s) {
    if (s.error_code() == grpc::StatusCode::CANCELLED) ++cancelled_requests_;
    return s;
  };
  if (!answer.ok()) return cancelled(monitor.Stopped(answer.status()));
  const auto gone = [&] { return monitor.Stopped(absl::CancelledError()); };  // a write failed
  PauseAt("header");
  if (!writer->Write(header)) return cancelled(gone());
  const std::string& bytes = answer->mesh->bytes;
  std::vector<uint64_t> ends;  // of the parts
  for (const uint64_t size : answer->mesh->part_bytes) ends.push_back((ends.empty() ? 0 : ends.back()) + size);
  if (ends.empty() || ends.back() < bytes.size()) ends.push_back(bytes.size());
  size_t at = 0;
  for (const uint64_t end : ends) {
    for (; at < end; at = std::min<size_t>(end, at + kChunkBytes)) {
      v1::ExtractResponse chunk;
      chunk.set_chunk(bytes.substr(at, std::min<size_t>(end - at, kChunkBytes)));
      if (!writer->Write(chunk)) return cancelled(gone());
      if (at == 0 && chunk.chunk().size() < bytes.size()) PauseAt("chunk");
    }
  }
  PauseAt("end");
  return grpc::Status::OK;
}

grpc::Status IsosurfaceServiceImpl::Prepare(grpc::ServerContext* context, const v1::PrepareRequest* request,
                                            v1::PrepareResponse* response) {
  const absl::StatusOr<const Engine*> engine = Loaded();
  if (!engine.ok()) return ToGrpc(engine.status());
  ++prepare_requests_;
  MemoryRelease release;
  const absl::StatusOr<IsosurfaceRequest> converted = FromProto(*request);
  if (!converted.ok()) return ToGrpc(converted.status());
  const IsosurfaceRequest& r = *converted;
  const CallMonitor monitor(context);
  absl::StatusOr<PrepareAnswer> answer = (*engine)->Prepare(request->volume_id(), r, &monitor);
  if (answer.ok()) ToProto(answer->cache, response->mutable_cache());
  if (options_.log) {
    const std::string what = answer.ok() ? absl::StrCat("flags ", CacheUseName(answer->cache.flags), ", partition ",
                                                        CacheUseName(answer->cache.partition))
                                         : answer.status().ToString();
    std::fprintf(stderr, "ariso-server: prepare %s band [%g, %g]: %s\n", LoggedId(request->volume_id()).c_str(),
                 r.band ? r.band->lo : r.isovalue, r.band ? r.band->hi : r.isovalue, what.c_str());
  }
  if (answer.ok() ? answer->cache.partition == CacheUse::kMiss : WorkWasDone(answer.status())) release.Arm();
  if (!answer.ok()) return monitor.Stopped(answer.status());
  ToProto(answer->counts, response->mutable_adaptive());
  response->set_flags_bytes(answer->flags_bytes);
  response->set_partition_bytes(answer->partition_bytes);
  if (answer->work) ToProto(*answer->work, response->mutable_work());
  ariso::ToProto(answer->seconds, response->mutable_seconds());
  PauseAt("prepare");
  return grpc::Status::OK;
}

grpc::Status IsosurfaceServiceImpl::GetStats(grpc::ServerContext*, const v1::GetStatsRequest*,
                                             v1::ServerStats* response) {
  const absl::StatusOr<const Engine*> loaded = Loaded();
  if (!loaded.ok()) return ToGrpc(loaded.status());
  const Engine& engine = **loaded;
  const auto counters = engine.cache().counters();
  for (int k = 0; k < kCacheKinds; ++k) {
    const CacheCounters& c = counters[k];
    v1::CacheStats* out = response->add_caches();
    out->set_name(std::string(CacheName(static_cast<CacheKind>(k))));
    out->set_hits(c.hits);
    out->set_misses(c.misses);
    out->set_computed(c.computed);
    out->set_evictions(c.evictions);
    out->set_entries(c.entries);
    out->set_bytes(c.bytes);
  }
  response->set_cache_budget_bytes(engine.cache().budget_bytes());
  response->set_cache_used_bytes(engine.cache().used_bytes());
  response->set_volume_bytes(engine.volume_bytes());
  response->set_extract_requests(extract_requests_);
  response->set_prepare_requests(prepare_requests_);
  const AdmissionCounters admission = engine.admission().counters();
  response->set_rejected_busy(admission.refused);
  response->set_cancelled_requests(cancelled_requests_);
  response->set_inflight(static_cast<uint32_t>(admission.running));
  response->set_max_inflight(static_cast<uint32_t>(engine.admission().options().slots));
  response->set_queued(static_cast<uint32_t>(admission.queued));
  response->set_waited(admission.waited);
  response->set_work_used_bytes(admission.admitted_bytes);
  response->set_work_budget_bytes(engine.admission().options().budget_bytes);
  response->set_rss_bytes(static_cast<uint64_t>(std::max<int64_t>(ResidentBytes(), 0)));
  return grpc::Status::OK;
}

}  // namespace ariso::server
