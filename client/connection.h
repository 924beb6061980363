// The client side of ariso.v1 shared by ariso-client, ariso-bench and the
// service tests: a channel (plaintext or TLS) with the bearer token, and one
// Extract call received whole.
//
// Retries: every call is idempotent, and none of ours is ever cancelled by
// the client itself (a deadline ends it as DEADLINE_EXCEEDED), so a call
// that broke because a replica died is asked again, with exponential backoff
// (0.1 s doubling to 2 s, at most 5 attempts, within the call's deadline).
// What breaks a call through nginx, at each point (docs/reliability.md, "A
// replica that dies mid-call"): UNAVAILABLE before any answer (which gRPC's
// service config retries too, up to 5 times, before Extract and Call do),
// also "Received http2 header with status: 502" while nginx holds every
// replica down (for fail_timeout after each failure) and "loading its
// volumes" from a replica that restarts; INTERNAL "Received RST_STREAM with
// error code 2" once nginx has begun the answer (between chunks, after the
// last one, or after progress messages); CANCELLED, which the clients never
// cause themselves. Extract and Call retry those. A server that is not
// there at all is reported UNAVAILABLE after about 10 s of retries (or
// when the deadline passes, if sooner). A broken attempt's messages are
// dropped: Received holds the last attempt's alone.
//   Connection connection;  connection.server = "127.0.0.1:50051";
//   ARISO_ASSIGN_OR_RETURN(Client client, Client::Connect(connection));
//   Received r = client.Extract(request);
//   if (!r.status.ok()) ...;  // r.header, r.bytes (header.bytes() of them)
#pragma once

#include <chrono>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <grpcpp/grpcpp.h>

#include "absl/status/statusor.h"
#include "isosurface.grpc.pb.h"

namespace ariso::client {

struct Connection {
  std::string server = "127.0.0.1:50051";
  std::string token_file;  // empty: no token
  std::string tls_ca;      // empty: plaintext
  double timeout = 600;    // seconds, per call
};

// One Extract call: the header and the concatenated chunks. A stream whose
// bytes differ from the header's count, or without a header, is DATA_LOSS.
struct Received {
  grpc::Status status;
  ariso::v1::ExtractHeader header;
  std::string bytes;
  int chunks = 0;
  size_t largest_chunk = 0;
  std::vector<size_t> chunk_ends;    // where each chunk ends in `bytes`
  int messages = 0;                  // of the last attempt
  std::vector<grpc::Status> broken;  // the statuses of the attempts retried (Extract calls made: one more)
};

inline constexpr int kMaxAttempts = 5;

class Client {
 public:
  // Errors: unreadable token or CA files (NotFound).
  static absl::StatusOr<Client> Connect(const Connection& connection);

  // A context with the token, the deadline (now + timeout, or `deadline`)
  // and the volume id as `x-ariso-volume` metadata (what the load balancer
  // hashes on).
  std::unique_ptr<grpc::ClientContext> Context(
      const std::string& volume_id = "",
      std::optional<std::chrono::system_clock::time_point> deadline = std::nullopt) const;
  ariso::v1::IsosurfaceService::Stub& stub() const { return *stub_; }

  // A unary call, `call(context)` with Context(volume_id), made again while
  // it breaks as above; `broken` (when given) receives the statuses of the
  // attempts retried.
  grpc::Status Call(const std::string& volume_id, const std::function<grpc::Status(grpc::ClientContext&)>& call,
                    std::vector<grpc::Status>* broken = nullptr) const;

  // The description of volume `id` (GetVolume, routed by the volume).
  grpc::Status GetVolume(const std::string& id, ariso::v1::VolumeInfo* out) const;

  // `on_progress` sees the progress messages (when the request asks for
  // them), as they come.
  Received Extract(const ariso::v1::ExtractRequest& request,
                   const std::function<void(const ariso::v1::Progress&)>& on_progress = {}) const;

 private:
  Received ExtractOnce(const ariso::v1::ExtractRequest& request, std::chrono::system_clock::time_point deadline,
                       const std::function<void(const ariso::v1::Progress&)>& on_progress) const;

  // Now + the connection's timeout.
  std::chrono::system_clock::time_point Deadline() const {
    return std::chrono::system_clock::now() + std::chrono::microseconds(static_cast<int64_t>(timeout_ * 1e6));
  }

  std::shared_ptr<grpc::Channel> channel_;
  std::shared_ptr<ariso::v1::IsosurfaceService::Stub> stub_;
  std::string token_;
  double timeout_ = 600;
};

// "NOT_FOUND: no volume 'x' on this server".
std::string StatusText(const grpc::Status& status);
// "NOT_FOUND": the status's code as reports name it.
std::string CodeName(const grpc::Status& status);

}  // namespace ariso::client
