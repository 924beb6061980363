// ariso-server: serves isosurfaces of preloaded volumes over gRPC (ariso.v1).
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <grpcpp/ext/proto_server_reflection_plugin.h>
#include <grpcpp/grpcpp.h>
#include <grpcpp/health_check_service_interface.h>
#include <tbb/global_control.h>
#include <CLI/CLI.hpp>

#include "absl/status/statusor.h"
#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "ariso/base/resident_memory.h"
#include "ariso/base/status_macros.h"
#include "ariso/volumes/file_bytes.h"
#include "auth.h"
#include "catalog.h"
#include "cli_common.h"
#include "engine.h"
#include "service.h"
#include "signals.h"

namespace {

constexpr char kServiceName[] = "ariso.v1.IsosurfaceService";  // its health status

std::string MiB(size_t bytes) {
  char text[32];
  std::snprintf(text, sizeof text, "%.1f MiB", static_cast<double>(bytes) / (1 << 20));
  return text;
}

std::string DimsText(const ariso::Volume& v) {
  return std::visit(
      [](const auto& g) {
        std::string s;
        for (int a = 0; a < g.kDim; ++a) absl::StrAppend(&s, a == 0 ? "" : "x", g.dims[a]);
        return absl::StrCat(s, " ", std::string(ariso::ScalarName(g.type())));
      },
      v);
}

struct Flags {
  std::string listen = "127.0.0.1:50051";
  std::string catalog;
  int64_t cache_mb = 1024;
  ariso::server::AdmissionOptions admission;  // its budget_bytes from work_mb, after parsing
  int64_t work_mb = static_cast<int64_t>(admission.budget_bytes >> 20);
  int threads = 0;
  std::string tls_cert, tls_key, token_file;
  bool quiet = false;
  std::string test_pause;  // POINT:MS
};

void AddFlags(CLI::App& app, Flags* f) {
  app.add_option("--listen", f->listen, "Address to listen on, HOST:PORT (port 0 picks a free one, printed)")
      ->capture_default_str();
  app.add_option("--catalog", f->catalog,
                 "TOML catalog of [[volume]] tables (id, path relative to the catalog's folder; see docs/service.md). "
                 "Default: built-in synthetic volumes genus2, marschner-lobb, moving-spheres");
  app.add_option("--cache-mb", f->cache_mb, "Memory budget shared by the flags, partition and mesh caches (MiB)")
      ->capture_default_str()
      ->check(CLI::Range(int64_t{1}, int64_t{1} << 24));
  app.add_option("--max-inflight", f->admission.slots,
                 "Computations (cold meshes, partitions) running at once; requests answered by a cache or joining "
                 "a computation already running do not count. More wait in the queue")
      ->capture_default_str()
      ->check(CLI::Range(1, 4096));
  app.add_option("--work-mb", f->work_mb,
                 "Budget of the computations' estimated working memory (MiB, on top of volumes and caches; how it "
                 "is estimated and what a volume needs: docs/service.md, \"Memory\"): a computation waits until "
                 "its estimate fits; one larger than the whole budget is refused at once")
      ->capture_default_str()
      ->check(CLI::Range(int64_t{1}, int64_t{1} << 24));
  app.add_option("--queue", f->admission.queue,
                 "Computations waiting for room at most (each until its call's deadline); more are refused with "
                 "RESOURCE_EXHAUSTED and a retry hint")
      ->capture_default_str()
      ->check(CLI::Range(0, 100000));
  app.add_option("--threads", f->threads, "Worker threads for the geometry (default: all cores)")
      ->check(CLI::Range(1, 1024));
  app.add_option("--tls-cert", f->tls_cert, "PEM certificate chain: serve TLS (needs --tls-key)");
  app.add_option("--tls-key", f->tls_key, "PEM private key of --tls-cert");
  app.add_option("--token-file", f->token_file,
                 "File holding a bearer token; requests then need 'authorization: Bearer TOKEN' "
                 "(health and reflection stay open). Needs TLS, or --listen on loopback or a unix socket");
  app.add_flag("--quiet", f->quiet, "No line per request on stderr");
  app.add_option("--test-pause", f->test_pause,
                 "For tests only: POINT:MS, every call stops MS milliseconds at POINT (header: an Extract computed, "
                 "before its header; chunk: after its first chunk when more follow; end: after its last chunk; "
                 "prepare: a Prepare done, before its answer), after printing 'ariso-server: test pause at POINT', "
                 "so that a test can kill the server there (docs/reliability.md)");
}

// --test-pause POINT:MS.
absl::StatusOr<std::optional<ariso::server::TestPause>> TestPauseOf(const std::string& text) {
  if (text.empty()) return std::nullopt;
  const size_t colon = text.find(':');
  ariso::server::TestPause pause;
  pause.point = text.substr(0, colon);
  if (colon == std::string::npos || !ariso::server::IsosurfaceServiceImpl::IsPausePoint(pause.point) ||
      !absl::SimpleAtoi(text.substr(colon + 1), &pause.ms) || pause.ms < 1 || pause.ms > 600000) {
    return absl::InvalidArgumentError(absl::StrCat(
        "--test-pause wants POINT:MS with POINT header, chunk, end or prepare and MS in 1..600000, got '", text, "'"));
  }
  return pause;
}

struct Security {
  std::shared_ptr<grpc::ServerCredentials> credentials;
  std::string how;  // " (TLS)", " (bearer token)", both or empty: for the log lines
};

// The credentials of --tls-cert, --tls-key, --token-file and --listen (auth.h
// says which combinations are refused); an error's message is the line to
// print, for the exit code 2.
absl::StatusOr<Security> SecurityOf(const Flags& f) {
  if (f.tls_cert.empty() != f.tls_key.empty()) {
    return absl::InvalidArgumentError("--tls-cert and --tls-key go together");
  }
  std::string token;
  if (!f.token_file.empty()) {
    auto read = ariso::ReadFileBytes(f.token_file);
    if (!read.ok()) return absl::InvalidArgumentError(absl::StrCat("--token-file: ", read.status().message()));
    token = std::string(absl::StripAsciiWhitespace(*read));
    if (token.empty()) return absl::InvalidArgumentError(absl::StrCat("--token-file ", f.token_file, " is empty"));
  }
  std::optional<grpc::SslServerCredentialsOptions> tls;
  if (!f.tls_cert.empty()) {
    ARISO_ASSIGN_OR_RETURN(std::string cert, ariso::ReadFileBytes(f.tls_cert));
    ARISO_ASSIGN_OR_RETURN(std::string key, ariso::ReadFileBytes(f.tls_key));
    tls.emplace().pem_key_cert_pairs.push_back({std::move(key), std::move(cert)});
  }
  ARISO_ASSIGN_OR_RETURN(std::shared_ptr<grpc::ServerCredentials> credentials,
                         ariso::server::ServerCredentialsFor(f.listen, tls, token));
  return Security{std::move(credentials), absl::StrCat(tls ? " (TLS)" : "", token.empty() ? "" : " (bearer token)")};
}

// Listening with health (NOT_SERVING until the caller says otherwise) and
// reflection; nullptr when it cannot listen. `*port` is the port bound.
std::unique_ptr<grpc::Server> Listen(const std::string& listen,
                                     const std::shared_ptr<grpc::ServerCredentials>& credentials,
                                     grpc::Service* service, int* port) {
  grpc::EnableDefaultHealthCheckService(true);
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  grpc::ServerBuilder builder;
  builder.AddListeningPort(listen, credentials, port);
  builder.RegisterService(service);
  builder.SetMaxReceiveMessageSize(1 << 20);  // requests are small
  std::unique_ptr<grpc::Server> server = builder.BuildAndStart();
  if (server == nullptr || *port == 0) return nullptr;
  // The default health service starts SERVING.
  grpc::HealthCheckServiceInterface* health = server->GetHealthCheckService();
  health->SetServingStatus(false);
  health->SetServingStatus(kServiceName, false);
  return server;
}

// The address bound, for the log lines: `listen` with port 0 resolved.
std::string BoundAddress(const std::string& listen, int port) {
  if (absl::StartsWith(listen, "unix")) return listen;
  return absl::StrCat(listen.substr(0, listen.rfind(':')), ":", port);
}

// The volumes of `entries` that load, with a line on stderr for each volume,
// loaded or not.
std::vector<std::shared_ptr<const ariso::server::LoadedVolume>> LoadVolumes(
    const std::vector<ariso::server::CatalogEntry>& entries) {
  std::vector<std::shared_ptr<const ariso::server::LoadedVolume>> volumes;
  for (auto& result : ariso::server::LoadCatalog(entries, "/proc/self/exe")) {
    if (!result.volume.ok()) {
      std::fprintf(stderr, "ariso-server: volume '%s' failed to load: %s\n", result.id.c_str(),
                   std::string(result.volume.status().message()).c_str());
      continue;
    }
    const auto& v = *result.volume;
    const size_t bytes = std::visit([](const auto& g) { return g.sample_bytes(); }, v->volume);
    std::fprintf(stderr, "ariso-server: volume '%s': %s, %s, loaded in %.2f s\n", result.id.c_str(),
                 DimsText(v->volume).c_str(), MiB(bytes).c_str(), v->seconds);
    volumes.push_back(v);
  }
  return volumes;
}

}  // namespace

int main(int argc, char** argv) {
  // A reader process of LoadCatalog's (catalog.h), not a server.
  if (argc == 3 && argv[1] == ariso::server::kReadEntryFlag) return ariso::server::ServeEntryRead(argv[2]);
  // Fewer malloc arenas than glibc's 8 per core: the memory freed by one
  // computation's threads is reused by the next instead of staying resident
  // in arenas of its own (docs/reliability.md); large blocks straight from the
  // system, so that resident memory follows the admitted estimates
  // (resident_memory.h).
  ariso::ConfigureAllocator(2, argv);
  CLI::App app{
      "ariso-server: isosurfaces of preloaded 3D and 4D volumes over gRPC (ariso.v1), adaptive by default,\n"
      "with per-band caches of flags and partitions and Draco-compressed meshes streamed in 1 MiB chunks.\n"
      "Example: ariso-server --catalog deploy/catalog.toml --listen 127.0.0.1:50051"};
  Flags flags;
  AddFlags(app, &flags);
  if (const std::optional<int> code = ariso::cli::ParseArguments(app, argc, argv, "ariso-server")) return *code;

  // Before any other thread starts (signals.h).
  ariso::server::ShutdownOnSignal signals;

  // Before the volumes load: a refused configuration fails at once.
  const absl::StatusOr<Security> security = SecurityOf(flags);
  if (!security.ok()) {
    std::fprintf(stderr, "ariso-server: %s\n", std::string(security.status().message()).c_str());
    return 2;
  }
  const absl::StatusOr<std::optional<ariso::server::TestPause>> pause = TestPauseOf(flags.test_pause);
  if (!pause.ok()) {
    std::fprintf(stderr, "ariso-server: %s\n", std::string(pause.status().message()).c_str());
    return 2;
  }
  std::unique_ptr<tbb::global_control> limit;
  if (flags.threads > 0) {
    limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                  static_cast<size_t>(flags.threads));
  }
  const absl::StatusOr<std::vector<ariso::server::CatalogEntry>> entries =
      flags.catalog.empty() ? ariso::server::BuiltinCatalog() : ariso::server::ReadCatalog(flags.catalog);
  if (!entries.ok()) {
    std::fprintf(stderr, "ariso-server: %s\n", std::string(entries.status().message()).c_str());
    return 2;
  }

  // Listen before loading: health checks (grpc.health.v1, the probes of
  // deploy/k8s) see NOT_SERVING and the methods UNAVAILABLE until the volumes
  // are loaded.
  std::optional<ariso::server::Engine> engine;  // outlives the server's calls
  ariso::server::IsosurfaceServiceImpl service({.log = !flags.quiet, .pause = *pause});
  int port = 0;
  const std::unique_ptr<grpc::Server> server = Listen(flags.listen, security->credentials, &service, &port);
  if (server == nullptr) {
    std::fprintf(stderr, "ariso-server: cannot listen on %s\n", flags.listen.c_str());
    return 1;
  }
  const std::string where = BoundAddress(flags.listen, port);
  std::fprintf(stderr, "ariso-server: bound to %s%s, NOT_SERVING while loading %zu volume(s)%s\n", where.c_str(),
               security->how.c_str(), entries->size(),
               flags.catalog.empty() ? " (built-in)" : absl::StrCat(" from ", flags.catalog).c_str());

  std::vector<std::shared_ptr<const ariso::server::LoadedVolume>> volumes = LoadVolumes(*entries);
  if (volumes.empty()) {
    std::fprintf(stderr, "ariso-server: no volume loaded; not starting\n");
    return 1;
  }
  flags.admission.budget_bytes = static_cast<size_t>(flags.work_mb) << 20;
  engine.emplace(std::move(volumes), static_cast<size_t>(flags.cache_mb) << 20, flags.admission);
  std::fprintf(stderr, "ariso-server: %zu volume(s), %s of samples; cache budget %s, work budget %s\n",
               engine->volumes().size(), MiB(engine->volume_bytes()).c_str(),
               MiB(engine->cache().budget_bytes()).c_str(), MiB(flags.admission.budget_bytes).c_str());
  service.Serve(*engine);
  server->GetHealthCheckService()->SetServingStatus(true);
  // Scripts and tests wait for this line: from here on the server answers.
  std::fprintf(stderr, "ariso-server: listening on %s%s\n", where.c_str(), security->how.c_str());

  signals.ServeUntilSignal(*server);
  return 0;
}
