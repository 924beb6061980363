// ariso-server: serves isosurfaces of preloaded volumes over gRPC (ariso.v1).
#include <atomic>
#include <csignal>
#include <cstdio>
#include <future>
#include <memory>
#include <optional>
#include <thread>

#include <grpcpp/ext/proto_server_reflection_plugin.h>
#include <grpcpp/grpcpp.h>
#include <grpcpp/health_check_service_interface.h>
#include <tbb/global_control.h>
#include <CLI/CLI.hpp>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "ariso/base/resident_memory.h"
#include "ariso/volumes/file_bytes.h"
#include "auth.h"
#include "catalog.h"
#include "cli_common.h"
#include "engine.h"
#include "service.h"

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
  std::string listen = "127.0.0.1:50051";
  std::string catalog;
  int64_t cache_mb = 1024;
  ariso::server::AdmissionOptions admission;
  int64_t work_mb = static_cast<int64_t>(admission.budget_bytes >> 20);
  int threads = 0;
  std::string tls_cert, tls_key, token_file;
  bool quiet = false;
  app.add_option("--listen", listen, "Address to listen on, HOST:PORT (port 0 picks a free one, printed)")
      ->capture_default_str();
  app.add_option("--catalog", catalog,
                 "TOML catalog of [[volume]] tables (id, path relative to the catalog's folder; see docs/service.md). "
                 "Default: built-in synthetic volumes genus2, marschner-lobb, moving-spheres");
  app.add_option("--cache-mb", cache_mb, "Memory budget shared by the flags, partition and mesh caches (MiB)")
      ->capture_default_str()
      ->check(CLI::Range(int64_t{1}, int64_t{1} << 24));
  app.add_option("--max-inflight", admission.slots,
                 "Computations (cold meshes, partitions) running at once; requests answered by a cache or joining "
                 "a computation already running do not count. More wait in the queue")
      ->capture_default_str()
      ->check(CLI::Range(1, 4096));
  app.add_option("--work-mb", work_mb,
                 "Budget of the computations' estimated working memory (MiB, on top of volumes and caches; how it "
                 "is estimated and what a volume needs: docs/service.md, \"Memory\"): a computation waits until "
                 "its estimate fits; one larger than the whole budget is refused at once")
      ->capture_default_str()
      ->check(CLI::Range(int64_t{1}, int64_t{1} << 24));
  app.add_option("--queue", admission.queue,
                 "Computations waiting for room at most (each until its call's deadline); more are refused with "
                 "RESOURCE_EXHAUSTED and a retry hint")
      ->capture_default_str()
      ->check(CLI::Range(0, 100000));
  app.add_option("--threads", threads, "Worker threads for the geometry (default: all cores)")
      ->check(CLI::Range(1, 1024));
  app.add_option("--tls-cert", tls_cert, "PEM certificate chain: serve TLS (needs --tls-key)");
  app.add_option("--tls-key", tls_key, "PEM private key of --tls-cert");
  app.add_option("--token-file", token_file,
                 "File holding a bearer token; requests then need 'authorization: Bearer TOKEN' "
                 "(health and reflection stay open). Needs TLS, or --listen on loopback or a unix socket");
  app.add_flag("--quiet", quiet, "No line per request on stderr");
  if (const std::optional<int> code = ariso::cli::ParseArguments(app, argc, argv, "ariso-server")) return *code;

  // SIGINT / SIGTERM go to one thread (blocked here, before any other thread
  // starts, so that all inherit the mask): while loading it exits at once,
  // once serving it shuts the server down (5 s grace for calls in flight).
  // Its state is shared, not on main's stack: main may return (a refused
  // configuration, no volume loaded) while the thread still waits, and
  // ThreadSanitizer saw the exit handlers reuse the stack its sigwait read.
  struct SignalState {
    sigset_t signals;
    std::atomic<grpc::Server*> serving{nullptr};
    std::promise<void> stopped;
  };
  const auto signal_state = std::make_shared<SignalState>();
  sigemptyset(&signal_state->signals);
  sigaddset(&signal_state->signals, SIGINT);
  sigaddset(&signal_state->signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &signal_state->signals, nullptr);
  std::thread([state = signal_state] {
    int sig = 0;
    sigwait(&state->signals, &sig);
    std::fprintf(stderr, "ariso-server: signal %d, shutting down\n", sig);
    grpc::Server* server = state->serving.load();
    if (server == nullptr) std::_Exit(0);
    server->Shutdown(std::chrono::system_clock::now() + std::chrono::seconds(5));
    state->stopped.set_value();
  }).detach();

  if (tls_cert.empty() != tls_key.empty()) {
    std::fprintf(stderr, "ariso-server: --tls-cert and --tls-key go together\n");
    return 2;
  }
  std::unique_ptr<tbb::global_control> limit;
  if (threads > 0) {
    limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                  static_cast<size_t>(threads));
  }
  ariso::server::ServiceOptions service_options;
  service_options.log = !quiet;
  std::string token;
  if (!token_file.empty()) {
    auto read = ariso::ReadFileBytes(token_file);
    if (!read.ok()) {
      std::fprintf(stderr, "ariso-server: --token-file: %s\n", std::string(read.status().message()).c_str());
      return 2;
    }
    token = std::string(absl::StripAsciiWhitespace(*read));
    if (token.empty()) {
      std::fprintf(stderr, "ariso-server: --token-file %s is empty\n", token_file.c_str());
      return 2;
    }
  }
  std::optional<grpc::SslServerCredentialsOptions> tls;
  if (!tls_cert.empty()) {
    auto cert = ariso::ReadFileBytes(tls_cert);
    auto key = ariso::ReadFileBytes(tls_key);
    if (!cert.ok() || !key.ok()) {
      std::fprintf(stderr, "ariso-server: %s\n",
                   std::string((cert.ok() ? key.status() : cert.status()).message()).c_str());
      return 2;
    }
    tls.emplace().pem_key_cert_pairs.push_back({*key, *cert});
  }
  // Before the volumes load: a refused configuration fails at once.
  const auto credentials = ariso::server::ServerCredentialsFor(listen, tls, token);
  if (!credentials.ok()) {
    std::fprintf(stderr, "ariso-server: %s\n", std::string(credentials.status().message()).c_str());
    return 2;
  }

  std::vector<ariso::server::CatalogEntry> entries;
  if (catalog.empty()) {
    entries = ariso::server::BuiltinCatalog();
  } else {
    auto read = ariso::server::ReadCatalog(catalog);
    if (!read.ok()) {
      std::fprintf(stderr, "ariso-server: %s\n", std::string(read.status().message()).c_str());
      return 2;
    }
    entries = std::move(*read);
  }

  // Listen before loading: health checks (grpc.health.v1, the probes of
  // deploy/k8s) see NOT_SERVING and the methods UNAVAILABLE until the volumes
  // are loaded. (The default health service starts SERVING; it is set to
  // NOT_SERVING right after the start.)
  grpc::EnableDefaultHealthCheckService(true);
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  std::optional<ariso::server::Engine> engine;  // outlives the server's calls
  ariso::server::IsosurfaceServiceImpl service(service_options);
  grpc::ServerBuilder builder;
  int port = 0;
  builder.AddListeningPort(listen, *credentials, &port);
  builder.RegisterService(&service);
  builder.SetMaxReceiveMessageSize(1 << 20);  // requests are small
  std::unique_ptr<grpc::Server> server = builder.BuildAndStart();
  if (server == nullptr || port == 0) {
    std::fprintf(stderr, "ariso-server: cannot listen on %s\n", listen.c_str());
    return 1;
  }
  grpc::HealthCheckServiceInterface* health = server->GetHealthCheckService();
  health->SetServingStatus(false);
  health->SetServingStatus(kServiceName, false);
  const std::string where = absl::StartsWith(listen, "unix")
                                ? listen
                                : absl::StrCat(listen.substr(0, listen.rfind(':')), ":", port);  // port 0 resolved
  const std::string how = absl::StrCat(tls_cert.empty() ? "" : " (TLS)", token.empty() ? "" : " (bearer token)");
  std::fprintf(stderr, "ariso-server: bound to %s%s, NOT_SERVING while loading %zu volume(s)%s\n", where.c_str(),
               how.c_str(), entries.size(), catalog.empty() ? " (built-in)" : absl::StrCat(" from ", catalog).c_str());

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
  if (volumes.empty()) {
    std::fprintf(stderr, "ariso-server: no volume loaded; not starting\n");
    return 1;
  }
  admission.budget_bytes = static_cast<size_t>(work_mb) << 20;
  engine.emplace(std::move(volumes), static_cast<size_t>(cache_mb) << 20, admission);
  std::fprintf(stderr, "ariso-server: %zu volume(s), %s of samples; cache budget %s, work budget %s\n",
               engine->volumes().size(), MiB(engine->volume_bytes()).c_str(),
               MiB(engine->cache().budget_bytes()).c_str(), MiB(admission.budget_bytes).c_str());
  service.Serve(*engine);
  health->SetServingStatus(true);
  // Scripts and tests wait for this line: from here on the server answers.
  std::fprintf(stderr, "ariso-server: listening on %s%s\n", where.c_str(), how.c_str());

  signal_state->serving = server.get();
  server->Wait();  // until the signal thread shuts it down
  signal_state->stopped.get_future().wait();
  return 0;
}
