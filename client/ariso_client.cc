// ariso-client: talks to ariso-server (ariso.v1) from the command line.
//
//   ariso-client list
//   ariso-client info ID
//   ariso-client extract ID --iso V [--band LO:HI] [--full] [--roi ...] [--out mesh.drc|.ply|.obj] [--stats -]
//   ariso-client prepare ID --band LO:HI
//   ariso-client stats
//
// Exit codes: 0 ok; 1 with "ariso-client: STATUS_NAME: message" on stderr
// when the server (or the connection) fails; 2 for bad arguments.
#include <unistd.h>

#include <chrono>
#include <cstdio>

#include <grpcpp/grpcpp.h>
#include <CLI/CLI.hpp>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "ariso/base/json.h"
#include "ariso/meshes/draco_codec.h"
#include "ariso/meshes/mesh_io.h"
#include "ariso/meshes/tet_codec.h"
#include "ariso/product/extract_stats.h"
#include "cli_common.h"
#include "connection.h"
#include "extract_text.h"
#include "header_proto.h"
#include "move_rule_proto.h"
#include "request_proto.h"
#include "stats_json.h"

namespace ariso {
namespace {

namespace v1 = ariso::v1;

using client::Client;
using client::Connection;

int Fail(const grpc::Status& s) {
  std::fprintf(stderr, "ariso-client: %s\n", client::StatusText(s).c_str());
  return 1;
}

int Usage(const std::string& message) {
  std::fprintf(stderr, "ariso-client: %s\n", message.c_str());
  return 2;
}

int Fail(const absl::Status& s) {
  std::fprintf(stderr, "ariso-client: %s\n", std::string(s.message()).c_str());
  return 1;
}

std::string VolumeJson(const v1::VolumeInfo& v) {
  return VolumeFactsJson(
      {.input = "",
       .id = v.id(),
       .dimension = static_cast<int>(v.dimension()),
       .grid = {v.dims().begin(), v.dims().end()},
       .type = v.scalar_type(),
       .spacing = {v.spacing().begin(), v.spacing().end()},
       .origin = {v.origin().begin(), v.origin().end()},
       .index_to_world = {v.index_to_world().begin(), v.index_to_world().end()},
       .min = v.min_value(),
       .max = v.max_value(),
       .non_finite = v.non_finite(),
       .bytes = static_cast<int64_t>(v.sample_bytes()),
       .description = v.description(),
       .default_isovalue = v.has_default_isovalue() ? std::optional(v.default_isovalue()) : std::nullopt,
       .histogram = {v.histogram().begin(), v.histogram().end()}});
}

// The header as `ariso extract --stats` writes it, plus cache and bytes.
ExtractStats StatsOf(const v1::ExtractHeader& h, double total_seconds) {
  ExtractStats s = FromProto(h);
  s.seconds.emplace_back(Stage::kTotal, total_seconds);
  return s;
}

// The `prepare` answer as JSON: what the caches did, the partition's size and
// the stage timings.
std::string PrepareJson(const v1::PrepareResponse& response) {
  JsonWriter j;
  j.BeginObject();
  j.Key("cache");
  j.BeginObject();
  const CacheReport cache = FromProto(response.cache());
  j.Member("flags", CacheUseName(cache.flags));
  j.Member("partition", CacheUseName(cache.partition));
  j.EndObject();
  j.Member("boxes", response.adaptive().boxes());
  j.Member("elements", response.adaptive().elements());
  j.Member("flags_bytes", static_cast<int64_t>(response.flags_bytes()));
  j.Member("partition_bytes", static_cast<int64_t>(response.partition_bytes()));
  j.Key("seconds");
  j.BeginObject();
  for (const v1::StageTime& t : response.seconds()) j.Member(t.stage(), t.seconds());
  j.EndObject();
  j.EndObject();
  return j.str();
}

// The server's counters as JSON: one object per cache, then admission and
// memory.
std::string ServerStatsJson(const v1::ServerStats& response) {
  JsonWriter j;
  j.BeginObject();
  j.Key("caches");
  j.BeginObject();
  for (const v1::CacheStats& c : response.caches()) {
    j.Key(c.name());
    j.BeginObject();
    j.Member("hits", static_cast<int64_t>(c.hits()));
    j.Member("misses", static_cast<int64_t>(c.misses()));
    j.Member("computed", static_cast<int64_t>(c.computed()));
    j.Member("evictions", static_cast<int64_t>(c.evictions()));
    j.Member("entries", static_cast<int64_t>(c.entries()));
    j.Member("bytes", static_cast<int64_t>(c.bytes()));
    j.EndObject();
  }
  j.EndObject();
  j.Member("cache_budget_bytes", static_cast<int64_t>(response.cache_budget_bytes()));
  j.Member("cache_used_bytes", static_cast<int64_t>(response.cache_used_bytes()));
  j.Member("volume_bytes", static_cast<int64_t>(response.volume_bytes()));
  j.Member("extract_requests", static_cast<int64_t>(response.extract_requests()));
  j.Member("prepare_requests", static_cast<int64_t>(response.prepare_requests()));
  j.Member("rejected_busy", static_cast<int64_t>(response.rejected_busy()));
  j.Member("cancelled_requests", static_cast<int64_t>(response.cancelled_requests()));
  j.Member("inflight", static_cast<int64_t>(response.inflight()));
  j.Member("max_inflight", static_cast<int64_t>(response.max_inflight()));
  j.Member("queued", static_cast<int64_t>(response.queued()));
  j.Member("waited", static_cast<int64_t>(response.waited()));
  j.Member("work_used_bytes", static_cast<int64_t>(response.work_used_bytes()));
  j.Member("work_budget_bytes", static_cast<int64_t>(response.work_budget_bytes()));
  j.Member("rss_bytes", static_cast<int64_t>(response.rss_bytes()));
  j.EndObject();
  return j.str();
}

// The --server, --token-file, --tls-ca and --timeout options every
// subcommand shares.
void AddConnectionOptions(CLI::App& app, Connection* connection) {
  app.add_option("--server", connection->server, "Server address HOST:PORT")->capture_default_str();
  app.add_option("--token-file", connection->token_file, "File holding the bearer token the server wants");
  app.add_option("--tls-ca", connection->tls_ca, "PEM CA certificate: connect with TLS, trusting it");
  app.add_option("--timeout", connection->timeout, "Deadline of each call, seconds")
      ->capture_default_str()
      ->check(CLI::Range(0.001, 1e6));
}

// Each subcommand: Add* registers it (and its options, into its arguments),
// Run* runs it with the connected client once it was parsed and returns the
// exit code.

CLI::App* AddList(CLI::App& app) { return app.add_subcommand("list", "The server's volumes, one line each"); }

int RunList(const Client& client) {
  v1::ListVolumesResponse response;
  if (grpc::Status s =
          client.Call("", [&](grpc::ClientContext& c) { return client.stub().ListVolumes(&c, {}, &response); });
      !s.ok())
    return Fail(s);
  for (const v1::VolumeInfo& v : response.volumes()) {
    std::string dims;
    for (int64_t d : v.dims()) absl::StrAppend(&dims, dims.empty() ? "" : "x", d);
    std::printf("%-20s %uD %-16s %-8s [%g, %g]%s  %s\n", v.id().c_str(), v.dimension(), dims.c_str(),
                v.scalar_type().c_str(), v.min_value(), v.max_value(),
                v.has_default_isovalue() ? absl::StrCat("  iso ", v.default_isovalue()).c_str() : "",
                v.description().c_str());
  }
  return 0;
}

struct InfoArgs {
  std::string id;
};

CLI::App* AddInfo(CLI::App& app, InfoArgs* a) {
  CLI::App* info = app.add_subcommand("info", "One volume's description as JSON");
  info->add_option("id", a->id, "Volume id")->required();
  return info;
}

int RunInfo(const Client& client, const InfoArgs& a) {
  v1::VolumeInfo v;
  if (grpc::Status s = client.GetVolume(a.id, &v); !s.ok()) return Fail(s);
  std::fputs(VolumeJson(v).c_str(), stdout);
  return 0;
}

struct ExtractArgs : cli::PipelineArgs {
  std::string id;
  std::optional<double> iso;
  std::string out, stats;
  std::optional<double> time;
  std::string isovalues;
  bool boundary = false;
  bool no_topology = false;
  DracoOptions draco;
};

absl::Status WriteOutput(const v1::ExtractHeader& h, const std::string& bytes, const std::string& path) {
  if (h.encoding() == v1::MESH_ENCODING_GLB) return WriteFileBytes(path, bytes);  // asked for by a .glb path
  const bool raw = path.ends_with(h.encoding() == v1::MESH_ENCODING_DRACO ? ".drc" : ".tet");
  if (raw) {
    if (h.part_bytes_size() > 1) {
      return absl::InvalidArgumentError(absl::StrCat("the mesh came in ", h.part_bytes_size(),
                                                     " Draco streams and a .drc file holds one: use --draco-parts 1, "
                                                     "or write .ply, .obj or .vtk"));
    }
    return WriteFileBytes(path, bytes);
  }
  if (h.encoding() == v1::MESH_ENCODING_DRACO) {
    auto mesh = DecodeDracoParts(bytes, {h.part_bytes().begin(), h.part_bytes().end()});
    if (!mesh.ok()) return mesh.status();
    return WriteMesh(*mesh, path, MeshWriteOptions{.world = true, .normals = !mesh->normals.empty()});
  }
  auto mesh = DecodeTet(bytes);
  if (!mesh.ok()) return mesh.status();
  return WriteMesh(*mesh, path, MeshWriteOptions{.world = true});
}

CLI::App* AddExtract(CLI::App& app, ExtractArgs* a) {
  CLI::App* extract = app.add_subcommand("extract", "Fetch an isosurface mesh (adaptive unless --full)");
  extract->add_option("id", a->id, "Volume id")->required();
  extract->add_option("--iso", a->iso, "Isovalue (default: the volume's default isovalue)");
  extract->add_option("--band", a->band, "Monotonicity band LO:HI around the isovalue (coarser; cached per band)");
  extract->add_option("--roi", a->roi, "Region of interest X0,Y0,Z0[,T0]:X1,Y1,Z1[,T1] kept at full resolution");
  cli::AddSurfaceOptions(extract, a);
  extract->add_option("--time", a->time,
                      "4D: the slice at this time (world units of the 4th axis) instead of the tetrahedra; interval "
                      "volumes: the morphing surface at this layer coordinate");
  extract->add_option("--isovalues", a->isovalues,
                      "3D: the interval volume of these increasing isovalues S1,S2[,...] (its tetrahedra, w = layer "
                      "coordinate; with --time the morphing surface)");
  extract->add_flag("--boundary", a->boundary, "With --isovalues: the interval volume's boundary surface (Draco)");
  cli::AddDracoOptions(extract, &a->draco);
  extract
      ->add_option("--draco-parts", a->draco.parts,
                   "Draco streams the server may split the mesh into, encoded in parallel (faster for large "
                   "meshes; .ply/.obj/.vtk output welds them back; .drc output needs 1)")
      ->capture_default_str()
      ->check(CLI::Range(1, kMaxDracoParts));
  extract->add_option("--out", a->out,
                      "Mesh file: .drc (the bytes as received), .ply, .obj, .vtk, .glb (glTF 2.0 with Draco, written "
                      "by the server; its node matrix from the volume's affine when it has one); tetrahedra: .tet (the "
                      "bytes as received) or "
                      ".vtk");
  extract->add_option("--stats", a->stats,
                      "Write the response header as JSON (the keys of `ariso extract --stats`, plus cache and "
                      "bytes) to FILE, or - for stdout");
  extract->add_flag("--no-topology", a->no_topology,
                    "With --stats: leave the topology check out (components, Euler characteristics: it costs the "
                    "server time and memory)");
  return extract;
}

int RunExtract(const Client& client, const ExtractArgs& a) {
  const auto start = std::chrono::steady_clock::now();
  double isovalue = 0;
  if (!a.iso) {
    v1::VolumeInfo info;
    if (grpc::Status s = client.GetVolume(a.id, &info); !s.ok()) return Fail(s);
    if (!info.has_default_isovalue()) return Usage("volume '" + a.id + "' has no default isovalue: give --iso");
    isovalue = info.default_isovalue();
  } else {
    isovalue = *a.iso;
  }
  ExtractQuery query;
  query.volume_id = a.id;
  absl::StatusOr<IsosurfaceRequest> request_of = cli::RequestOf(a, isovalue);
  if (!request_of.ok()) return Usage(std::string(request_of.status().message()));
  query.request = *std::move(request_of);
  query.time = a.time;
  if (!a.isovalues.empty() && !cli::ParseList(a.isovalues, ',', &query.interval_isovalues)) {
    return Usage("--isovalues wants numbers S1,S2[,...]");
  }
  query.boundary = a.boundary;
  query.draco = a.draco;
  query.glb = absl::EndsWithIgnoreCase(a.out, ".glb");  // the server writes the file
  query.analyze = !a.stats.empty() && !a.no_topology;
  v1::ExtractRequest request = ToProto(query);

  // Progress of long computations on stderr, when it is a terminal.
  const cli::TerminalProgress progress;
  request.set_progress(isatty(STDERR_FILENO) == 1);
  const client::Received received =
      client.Extract(request, [&](const v1::Progress& p) { progress.Progress(p.stage(), p.fraction()); });
  if (!received.status.ok()) return Fail(received.status);
  const v1::ExtractHeader* header = &received.header;
  const std::string& bytes = received.bytes;
  if (!a.out.empty()) {
    if (absl::Status s = WriteOutput(*header, bytes, a.out); !s.ok()) return Fail(s);
  }
  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (!a.stats.empty()) {
    if (absl::Status s = cli::WriteText(a.stats, ExtractStatsJson(StatsOf(*header, total))); !s.ok()) return Fail(s);
  }
  if (a.stats != "-") {
    const std::string at = header->interval_isovalues_size() > 0
                               ? absl::StrCat("interval of ", header->interval_isovalues_size(), " isovalues")
                               : absl::StrCat("at ", header->isovalue());
    // Attempts that broke (a replica that died mid-call) and were made again.
    std::string retried;
    for (const grpc::Status& b : received.broken) {
      absl::StrAppend(&retried, retried.empty() ? ", retried after " : ", ", client::CodeName(b));
    }
    std::fprintf(stderr, "ariso-client: %s %s: %s, %zu bytes, cache %s, %.3f s%s%s%s\n", a.id.c_str(), at.c_str(),
                 MeshSummary(*header).c_str(), bytes.size(), CacheSummary(header->cache()).c_str(), total,
                 retried.c_str(), a.out.empty() ? "" : " -> ", a.out.c_str());
  }
  return 0;
}

struct PrepareArgs : cli::PipelineArgs {
  std::string id;
  std::optional<double> iso;
};

CLI::App* AddPrepare(CLI::App& app, PrepareArgs* a) {
  CLI::App* prepare = app.add_subcommand("prepare", "Warm the flags and partition caches for a band");
  prepare->add_option("id", a->id, "Volume id")->required();
  prepare->add_option("--band", a->band, "Band LO:HI");
  prepare->add_option("--iso", a->iso, "Without --band: the single isovalue to prepare");
  prepare->add_option("--roi", a->roi, "Region of interest, as for extract");
  cli::AddPartitionOptions(prepare, a);
  return prepare;
}

int RunPrepare(const Client& client, const PrepareArgs& a) {
  if (a.band.empty() && !a.iso) return Usage("prepare needs --band LO:HI or --iso V");
  const absl::StatusOr<IsosurfaceRequest> r = cli::RequestOf(a, a.iso.value_or(0));
  if (!r.ok()) return Usage(std::string(r.status().message()));
  const v1::PrepareRequest q = PrepareRequestOf(a.id, *r);
  v1::PrepareResponse response;
  if (grpc::Status s =
          client.Call(a.id, [&](grpc::ClientContext& c) { return client.stub().Prepare(&c, q, &response); });
      !s.ok())
    return Fail(s);
  std::printf("%s\n", PrepareJson(response).c_str());
  return 0;
}

CLI::App* AddStats(CLI::App& app) {
  return app.add_subcommand("stats", "The server's cache and request counters as JSON");
}

int RunStats(const Client& client) {
  v1::ServerStats response;
  if (grpc::Status s =
          client.Call("", [&](grpc::ClientContext& c) { return client.stub().GetStats(&c, {}, &response); });
      !s.ok())
    return Fail(s);
  std::printf("%s\n", ServerStatsJson(response).c_str());
  return 0;
}

// Parse, connect (after parsing: --help and bad arguments need no server),
// run the subcommand given.
int Main(int argc, char** argv) {
  CLI::App app{
      "ariso-client: isosurfaces from an ariso-server (ariso.v1).\n"
      "Example: ariso-client extract genus2 --out genus2.ply --stats -"};
  app.require_subcommand(1);
  Connection connection;
  AddConnectionOptions(app, &connection);
  InfoArgs info_args;
  ExtractArgs extract_args;
  PrepareArgs prepare_args;
  // In the order --help lists them.
  CLI::App* list = AddList(app);
  CLI::App* info = AddInfo(app, &info_args);
  CLI::App* extract = AddExtract(app, &extract_args);
  CLI::App* prepare = AddPrepare(app, &prepare_args);
  CLI::App* stats = AddStats(app);
  if (const std::optional<int> code = cli::ParseArguments(app, argc, argv, "ariso-client")) return *code;

  auto client = Client::Connect(connection);
  if (!client.ok()) return Usage(std::string(client.status().message()));
  if (list->parsed()) return RunList(*client);
  if (info->parsed()) return RunInfo(*client, info_args);
  if (extract->parsed()) return RunExtract(*client, extract_args);
  if (prepare->parsed()) return RunPrepare(*client, prepare_args);
  if (stats->parsed()) return RunStats(*client);
  return 2;
}

}  // namespace
}  // namespace ariso

int main(int argc, char** argv) { return ariso::Main(argc, argv); }
