// The client side of ariso.v1 shared by ariso-client, ariso-bench and the
// service tests: a channel (plaintext or TLS) with the bearer token, and one
// Extract call received whole.
//
//   Connection connection;  connection.server = "127.0.0.1:50051";
//   ARISO_ASSIGN_OR_RETURN(Client client, Client::Connect(connection));
//   Received r = client.Extract(request);
//   if (!r.status.ok()) ...;  // r.header, r.bytes (header.bytes() of them)
#pragma once

#include <functional>
#include <memory>
#include <string>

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
};

class Client {
 public:
  // Errors: unreadable token or CA files (NotFound).
  static absl::StatusOr<Client> Connect(const Connection& connection);

  // A context with the token, the deadline and the volume id as
  // `x-ariso-volume` metadata (what the load balancer hashes on).
  std::unique_ptr<grpc::ClientContext> Context(const std::string& volume_id = "") const;
  ariso::v1::IsosurfaceService::Stub& stub() const { return *stub_; }

  // `on_progress` sees the progress messages (when the request asks for
  // them), as they come.
  Received Extract(const ariso::v1::ExtractRequest& request,
                   const std::function<void(const ariso::v1::Progress&)>& on_progress = {}) const;

 private:
  std::shared_ptr<ariso::v1::IsosurfaceService::Stub> stub_;
  std::string token_;
  double timeout_ = 600;
};

// "NOT_FOUND: no volume 'x' on this server".
std::string StatusText(const grpc::Status& status);

}  // namespace ariso::client
