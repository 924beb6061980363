#include "auth.h"

#include "absl/status/status.h"
#include "absl/strings/match.h"

namespace ariso::server {

grpc::Status BearerTokenCheck::Process(const InputMetadata& metadata, grpc::AuthContext*, OutputMetadata*,
                                       OutputMetadata*) {
  const auto path = metadata.find(":path");
  if (path != metadata.end()) {
    const absl::string_view p(path->second.data(), path->second.size());
    if (absl::StartsWith(p, "/grpc.health.v1.Health/") || absl::StartsWith(p, "/grpc.reflection.")) {
      return grpc::Status::OK;
    }
  }
  const auto it = metadata.find("authorization");
  if (it == metadata.end()) {
    return grpc::Status(grpc::StatusCode::UNAUTHENTICATED, "this server wants 'authorization: Bearer TOKEN'");
  }
  const absl::string_view given(it->second.data(), it->second.size());
  // Constant time in the token's length.
  unsigned diff = given.size() == expected_.size() ? 0u : 1u;
  for (size_t i = 0; i < expected_.size(); ++i) {
    diff |= static_cast<unsigned>(expected_[i] ^ (i < given.size() ? given[i] : 0));
  }
  if (diff != 0) return grpc::Status(grpc::StatusCode::UNAUTHENTICATED, "wrong bearer token");
  return grpc::Status::OK;
}

bool IsLocalAddress(const std::string& listen) {
  if (absl::StartsWith(listen, "unix:") || absl::StartsWith(listen, "unix-abstract:")) return true;
  const std::string host = listen.substr(0, listen.rfind(':'));
  return absl::StartsWith(host, "127.") || host == "[::1]" || host == "localhost";
}

absl::StatusOr<std::shared_ptr<grpc::ServerCredentials>> ServerCredentialsFor(
    const std::string& listen, const std::optional<grpc::SslServerCredentialsOptions>& tls, const std::string& token) {
  if (tls) {
    std::shared_ptr<grpc::ServerCredentials> credentials = grpc::SslServerCredentials(*tls);
    if (!token.empty()) credentials->SetAuthMetadataProcessor(std::make_shared<BearerTokenCheck>(token));
    return credentials;
  }
  if (token.empty()) return grpc::InsecureServerCredentials();
  if (!IsLocalAddress(listen)) {
    return absl::InvalidArgumentError(
        "a bearer token in plaintext on " + listen +
        " would travel in the clear: serve TLS (--tls-cert, --tls-key) or listen on a loopback address or unix socket");
  }
  std::shared_ptr<grpc::ServerCredentials> credentials = grpc::experimental::LocalServerCredentials(
      absl::StartsWith(listen, "unix") ? grpc_local_connect_type::UDS : grpc_local_connect_type::LOCAL_TCP);
  credentials->SetAuthMetadataProcessor(std::make_shared<BearerTokenCheck>(token));
  return credentials;
}

}  // namespace ariso::server
