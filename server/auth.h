// Authentication, once for every call: gRPC's AuthMetadataProcessor checks
// the bearer token (metadata `authorization: Bearer TOKEN`) before any
// handler runs or any request message is read; a call without it, or with
// another, ends UNAUTHENTICATED. Health (`grpc.health.v1`) and reflection
// stay open, for probes and tools.
//
// gRPC runs a processor only on secure credentials (its insecure ones abort
// when given one), so a server with a token listens either with TLS or in
// plaintext on a loopback address or a unix socket through gRPC's local
// credentials (plaintext clients connect unchanged). A token in plaintext on
// a network would travel in the clear: that is refused.
#pragma once

#include <memory>
#include <optional>
#include <string>

#include <grpcpp/grpcpp.h>
#include <grpcpp/security/auth_metadata_processor.h>

#include "absl/status/statusor.h"

namespace ariso::server {

class BearerTokenCheck final : public grpc::AuthMetadataProcessor {
 public:
  explicit BearerTokenCheck(std::string token) : expected_("Bearer " + std::move(token)) {}
  bool IsBlocking() const override { return false; }
  grpc::Status Process(const InputMetadata& metadata, grpc::AuthContext* context, OutputMetadata* consumed,
                       OutputMetadata* response) override;

 private:
  const std::string expected_;
};

// True for a loopback host (127.0.0.0/8, ::1, localhost) or a unix socket, in
// gRPC's address syntax (`HOST:PORT`, `[V6]:PORT`, `unix:PATH`).
bool IsLocalAddress(const std::string& listen);

// The credentials to listen on `listen` with: TLS when `tls` is given,
// plaintext otherwise; with the token check when `token` is not empty
// (InvalidArgument for a token in plaintext on a non-local address).
absl::StatusOr<std::shared_ptr<grpc::ServerCredentials>> ServerCredentialsFor(
    const std::string& listen, const std::optional<grpc::SslServerCredentialsOptions>& tls, const std::string& token);

}  // namespace ariso::server
