// The ariso.v1 gRPC handlers: each converts its request, calls the Engine,
// and converts the answer back. No geometry here.
//
// The bearer token is checked before a call reaches them (auth.h). Only
// computations are admitted, by the engine (admission.h): calls answered by
// the caches or joining a computation already running pass at once; the
// others wait in a bounded queue, or get RESOURCE_EXHAUSTED with a retry
// hint (clients retry with backoff).
// Cancellation and deadlines reach the pipeline through a Monitor that polls
// the call.
//
// The service is registered before the volumes load, so that health checks
// see NOT_SERVING meanwhile: until Serve() hands it the engine, every method
// answers UNAVAILABLE ("loading volumes"), which clients retry.
#pragma once

#include <atomic>
#include <optional>
#include <string>

#include <grpcpp/grpcpp.h>

#include "engine.h"
#include "isosurface.grpc.pb.h"

namespace ariso::server {

// For tests only (ariso-server --test-pause): a call that reaches `point`
// prints "ariso-server: test pause at POINT" on stderr and waits `ms`
// milliseconds there, so that a test can kill the process at that point of
// a call (docs/reliability.md, "A replica that dies mid-call"). Points:
// "header" (an Extract computed, before its header), "chunk" (after its
// first chunk, when more follow), "end" (after its last chunk, before its
// status), "prepare" (a Prepare done, before its answer).
struct TestPause {
  std::string point;
  int ms = 0;
};

struct ServiceOptions {
  bool log = true;  // one line per request on stderr
  std::optional<TestPause> pause;
};

class IsosurfaceServiceImpl final : public ariso::v1::IsosurfaceService::Service {
 public:
  explicit IsosurfaceServiceImpl(ServiceOptions options) : options_(std::move(options)) {}

  // The points a TestPause may name.
  static bool IsPausePoint(const std::string& point);

  // From now on the methods answer from `engine`, which must outlive the
  // server's calls.
  void Serve(const Engine& engine) { engine_.store(&engine, std::memory_order_release); }

  grpc::Status ListVolumes(grpc::ServerContext* context, const v1::ListVolumesRequest* request,
                           v1::ListVolumesResponse* response) override;
  grpc::Status GetVolume(grpc::ServerContext* context, const v1::GetVolumeRequest* request,
                         v1::VolumeInfo* response) override;
  grpc::Status Extract(grpc::ServerContext* context, const v1::ExtractRequest* request,
                       grpc::ServerWriter<v1::ExtractResponse>* writer) override;
  grpc::Status Prepare(grpc::ServerContext* context, const v1::PrepareRequest* request,
                       v1::PrepareResponse* response) override;
  grpc::Status GetStats(grpc::ServerContext* context, const v1::GetStatsRequest* request,
                        v1::ServerStats* response) override;

 private:
  // The engine once the volumes are loaded (Serve), or a status to answer.
  absl::StatusOr<const Engine*> Loaded() const;
  // Waits there when options_.pause names `point` (TestPause).
  void PauseAt(const char* point) const;

  std::atomic<const Engine*> engine_{nullptr};
  const ServiceOptions options_;
  std::atomic<uint64_t> extract_requests_{0}, prepare_requests_{0}, cancelled_requests_{0};
};

// At most this many bytes per chunk message. A mesh in several Draco parts
// goes out in chunks that end where its parts end, so that a client can
// decode each part while the later ones arrive.
inline constexpr size_t kChunkBytes = size_t{1} << 20;

}  // namespace ariso::server
