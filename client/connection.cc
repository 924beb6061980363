#include "connection.h"

#include <algorithm>
#include <chrono>
#include <thread>
#include <utility>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "ariso/volumes/file_bytes.h"
#include "volume_id.h"

namespace ariso::client {
namespace {

// gRPC's retries of UNAVAILABLE, for every method, until an answer starts.
std::string RetryConfig() {
  return absl::StrCat(R"({"methodConfig": [{"name": [{"service": "ariso.v1.IsosurfaceService"}], "retryPolicy": {)",
                      R"("maxAttempts": )", kMaxAttempts, R"(, "initialBackoff": "0.1s", "maxBackoff": "2s", )",
                      R"("backoffMultiplier": 2, "retryableStatusCodes": ["UNAVAILABLE"]}}]})");
}

// A call that broke and is worth asking again (connection.h): UNAVAILABLE
// (after gRPC's own retries, which end within about 2 s: nginx holds every
// replica down for longer after failures, and a replica that restarts
// answers UNAVAILABLE until its volumes are loaded); CANCELLED (never
// ours); or a stream reset under it (INTERNAL "Received RST_STREAM ...").
bool Broken(const grpc::Status& status) {
  switch (status.error_code()) {
    case grpc::StatusCode::UNAVAILABLE: return true;
    case grpc::StatusCode::CANCELLED: return true;
    case grpc::StatusCode::INTERNAL:
      return absl::StrContains(status.error_message(), "RST_STREAM") ||
             absl::StrContains(status.error_message(), "Stream removed");
    default: return false;
  }
}

// The status a retried call reports: its last attempt's, except that a
// deadline passed while `channel` still cannot reach a server is reported
// as the break that kept it away (a plaintext client of a TLS server:
// UNAVAILABLE "Socket closed", not DEADLINE_EXCEEDED), or as UNAVAILABLE
// when no attempt broke before it.
grpc::Status Reported(grpc::Channel& channel, grpc::Status last, const std::vector<grpc::Status>& broken) {
  if (last.error_code() != grpc::StatusCode::DEADLINE_EXCEEDED || channel.GetState(false) == GRPC_CHANNEL_READY) {
    return last;
  }
  if (broken.empty()) return grpc::Status(grpc::StatusCode::UNAVAILABLE, "no server reached before the deadline");
  return grpc::Status(broken.back().error_code(), absl::StrCat(broken.back().error_message(), " (", broken.size() + 1,
                                                               " attempts, until the deadline passed)"));
}

grpc::Status& StatusOf(grpc::Status& status) { return status; }
grpc::Status& StatusOf(Received& received) { return received.status; }

// Calls once() (a Received or a status) while its status is Broken and
// attempts and time are left, with backoff, the statuses retried to
// `broken`; returns the last attempt's result, with its status Reported.
template <class Once>
auto Retrying(grpc::Channel& channel, std::chrono::system_clock::time_point deadline, std::vector<grpc::Status>& broken,
              Once&& once) {
  auto backoff = std::chrono::milliseconds(100);
  for (int attempt = 1;; ++attempt) {
    auto result = once();
    grpc::Status& status = StatusOf(result);
    if (!Broken(status) || attempt == kMaxAttempts || std::chrono::system_clock::now() + backoff >= deadline) {
      status = Reported(channel, std::move(status), broken);
      return result;
    }
    broken.push_back(status);
    std::this_thread::sleep_for(backoff);
    backoff = std::min(2 * backoff, std::chrono::milliseconds(2000));
  }
}

}  // namespace

absl::StatusOr<Client> Client::Connect(const Connection& c) {
  Client client;
  std::shared_ptr<grpc::ChannelCredentials> credentials = grpc::InsecureChannelCredentials();
  if (!c.tls_ca.empty()) {
    auto ca = ReadFileBytes(c.tls_ca);
    if (!ca.ok()) return ca.status();
    grpc::SslCredentialsOptions ssl;
    ssl.pem_root_certs = *ca;
    credentials = grpc::SslCredentials(ssl);
  }
  if (!c.token_file.empty()) {
    auto token = ReadFileBytes(c.token_file);
    if (!token.ok()) return token.status();
    client.token_ = std::string(absl::StripAsciiWhitespace(*token));
  }
  client.timeout_ = c.timeout;
  grpc::ChannelArguments arguments;
  arguments.SetServiceConfigJSON(RetryConfig());
  client.channel_ = grpc::CreateCustomChannel(c.server, credentials, arguments);
  client.stub_ = ariso::v1::IsosurfaceService::NewStub(client.channel_);
  return client;
}

std::unique_ptr<grpc::ClientContext> Client::Context(
    const std::string& volume_id, std::optional<std::chrono::system_clock::time_point> deadline) const {
  auto context = std::make_unique<grpc::ClientContext>();
  if (!token_.empty()) context->AddMetadata("authorization", "Bearer " + token_);
  // Metadata must be plain text: a malformed id is left to the server to refuse.
  if (IsValidVolumeId(volume_id)) context->AddMetadata("x-ariso-volume", volume_id);
  context->set_deadline(deadline.value_or(Deadline()));
  return context;
}

Received Client::Extract(const ariso::v1::ExtractRequest& request,
                         const std::function<void(const ariso::v1::Progress&)>& on_progress) const {
  const auto deadline = Deadline();
  std::vector<grpc::Status> broken;
  Received r = Retrying(*channel_, deadline, broken, [&] { return ExtractOnce(request, deadline, on_progress); });
  r.broken = std::move(broken);
  return r;
}

grpc::Status Client::Call(const std::string& volume_id, const std::function<grpc::Status(grpc::ClientContext&)>& call,
                          std::vector<grpc::Status>* broken) const {
  const auto deadline = Deadline();
  std::vector<grpc::Status> retried;
  grpc::Status status = Retrying(*channel_, deadline, retried, [&] { return call(*Context(volume_id, deadline)); });
  if (broken != nullptr) *broken = std::move(retried);
  return status;
}

Received Client::ExtractOnce(const ariso::v1::ExtractRequest& request, std::chrono::system_clock::time_point deadline,
                             const std::function<void(const ariso::v1::Progress&)>& on_progress) const {
  Received r;
  auto context = Context(request.volume_id(), deadline);
  auto reader = stub_->Extract(context.get(), request);
  ariso::v1::ExtractResponse message;
  bool has_header = false;
  while (reader->Read(&message)) {
    ++r.messages;
    if (message.has_progress()) {
      if (on_progress) on_progress(message.progress());
    } else if (message.has_header()) {
      r.header = std::move(*message.mutable_header());
      r.bytes.reserve(std::min<uint64_t>(r.header.bytes(), uint64_t{1} << 28));  // not trusting it further
      has_header = true;
    } else {
      r.bytes += message.chunk();
      ++r.chunks;
      r.largest_chunk = std::max(r.largest_chunk, message.chunk().size());
      r.chunk_ends.push_back(r.bytes.size());
    }
  }
  r.status = reader->Finish();
  if (r.status.ok() && !has_header) {
    r.status = grpc::Status(grpc::StatusCode::DATA_LOSS, "the server sent no header");
  } else if (r.status.ok() && r.bytes.size() != r.header.bytes()) {
    r.status =
        grpc::Status(grpc::StatusCode::DATA_LOSS,
                     absl::StrCat("got ", r.bytes.size(), " mesh bytes, the header announced ", r.header.bytes()));
  }
  return r;
}

grpc::Status Client::GetVolume(const std::string& id, ariso::v1::VolumeInfo* out) const {
  ariso::v1::GetVolumeRequest request;
  request.set_volume_id(id);
  return Call(id, [&](grpc::ClientContext& context) { return stub_->GetVolume(&context, request, out); });
}

std::string StatusText(const grpc::Status& s) { return absl::StrCat(CodeName(s), ": ", s.error_message()); }

std::string CodeName(const grpc::Status& s) {
  return absl::StatusCodeToString(static_cast<absl::StatusCode>(s.error_code()));
}

}  // namespace ariso::client
