// The client side of ariso.v1 shared by ariso-client, ariso-bench and the
// service tests: a channel (plaintext or TLS) with the bearer token, and one
// Extract call received whole.
//
// Retries: every call is idempotent, so UNAVAILABLE (a replica that died or
// restarts, a balancer with no replica up for a moment) is retried with
// exponential backoff (0.1 s doubling to 2 s, at most 5 attempts, within the
// call's deadline): by gRPC's service config while no answer has come, and
// by Extract itself when a stream breaks after its first message (progress
// or header), which gRPC cannot retry, or is reset under it (INTERNAL
// "Received RST_STREAM", what nginx does when the replica dies mid-answer). A replica dying mid-run costs latency,
// not failed queries.
//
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
  std::vector<size_t> chunk_ends;  // where each chunk ends in `bytes`
  int messages = 0;                // of the last attempt
  int attempts = 1;                // Extract calls made (retries after a broken stream + 1)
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

  // The description of volume `id` (GetVolume, routed by the volume).
  grpc::Status GetVolume(const std::string& id, ariso::v1::VolumeInfo* out) const;

  // `on_progress` sees the progress messages (when the request asks for
  // them), as they come.
  Received Extract(const ariso::v1::ExtractRequest& request,
                   const std::function<void(const ariso::v1::Progress&)>& on_progress = {}) const;

 private:
  Received ExtractOnce(const ariso::v1::ExtractRequest& request, std::chrono::system_clock::time_point deadline,
                       const std::function<void(const ariso::v1::Progress&)>& on_progress) const;

  std::shared_ptr<ariso::v1::IsosurfaceService::Stub> stub_;
  std::string token_;
  double timeout_ = 600;
};

// "NOT_FOUND: no volume 'x' on this server".
std::string StatusText(const grpc::Status& status);

}  // namespace ariso::client
