// ariso-bench: measures an ariso-server from the client side.
//
//   ariso-bench caches ID --iso V --iso2 V2 --band LO:HI [--reps N]
//       per repetition, in one run: a cold query (new band: flags, partition
//       and mesh computed), a new isovalue in that band (flags and partition
//       cached), the identical query (mesh cached); then the full-resolution
//       mesh served from the cache, Draco bytes per triangle at 11 and 14 bits
//       and speeds 5 (the default) and 0 (smallest; "first ms" includes the
//       encoding, and is a cache hit where an earlier row made that mesh),
//       and the server's RSS against its volumes plus the cache budget.
//   ariso-bench load ID --band LO:HI [--mix M] [--concurrency C] [--requests N | --duration S] [--json FILE]
//       C clients send queries of the mix M (repeat, sweep, explore, mixed:
//       client/load.h) inside a prepared band; throughput, latency p50 / p90 /
//       p99 / max, errors by status, bytes, cache hit rates, retries; exits 0
//       when every query completed.
//   ariso-bench compare A.json B.json
//       two load reports side by side.
//   ariso-bench cancel ID --iso V --band LO:HI
//       cold queries (a new band each) with deadlines from 0.3 to 9 s: how long
//       after the deadline the server's worker is free again (GetStats
//       `inflight` back to 0).
//
// Latencies are wall-clock on the client (the call until the last chunk is
// received), medians over the repetitions.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <map>
#include <mutex>
#include <random>
#include <thread>

#include <CLI/CLI.hpp>

#include "absl/strings/str_cat.h"
#include "ariso/volumes/file_bytes.h"
#include "cli_common.h"
#include "connection.h"
#include "extract_text.h"
#include "load.h"
#include "request_proto.h"

namespace ariso {
namespace {

namespace v1 = ariso::v1;
using client::Client;
using client::Received;

double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v.size() % 2 == 1 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

struct Timed {
  Received received;
  double ms = 0;
};

// An adaptive query of `id` at `iso` in `band`.
v1::ExtractRequest BandQuery(const std::string& id, const Band& band, double iso) {
  ExtractQuery q;
  q.volume_id = id;
  q.request.isovalue = iso;
  q.request.band = band;
  return ToProto(q);
}

Timed TimedExtract(const Client& client, const v1::ExtractRequest& r) {
  const auto start = std::chrono::steady_clock::now();
  Timed t{client.Extract(r), 0};
  t.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  if (!t.received.status.ok()) {
    std::fprintf(stderr, "ariso-bench: %s\n", client::StatusText(t.received.status).c_str());
    std::exit(1);
  }
  return t;
}

v1::ServerStats Stats(const Client& client) {
  v1::ServerStats s;
  const grpc::Status status = client.stub().GetStats(client.Context().get(), {}, &s);
  if (!status.ok()) {
    std::fprintf(stderr, "ariso-bench: %s\n", client::StatusText(status).c_str());
    std::exit(1);
  }
  return s;
}

double MiB(uint64_t b) { return static_cast<double>(b) / (1 << 20); }

int Caches(const Client& client, const std::string& id, double iso, double iso2, const Band& band, int reps) {
  std::vector<double> cold, warm, same;
  int64_t tri_cold = 0, tri_warm = 0;
  std::printf("## %s: cold vs new isovalue in a cached band vs identical query\n\n", id.c_str());
  std::printf(
      "| rep | band | cold ms | caches | new iso ms | caches | identical ms | caches "
      "|\n|---|---|---|---|---|---|---|---|\n");
  for (int rep = 0; rep < reps; ++rep) {
    // A band the server has not seen: shifted by a hair per repetition.
    const double lo = band.lo - (band.hi - band.lo) * 1e-6 * (rep + 1);
    v1::ExtractRequest r = BandQuery(id, {lo, band.hi}, iso);
    const Timed c = TimedExtract(client, r);
    r.set_isovalue(iso2);
    const Timed w = TimedExtract(client, r);
    const Timed s = TimedExtract(client, r);
    cold.push_back(c.ms);
    warm.push_back(w.ms);
    same.push_back(s.ms);
    tri_cold = c.received.header.triangles() + c.received.header.tetrahedra();
    tri_warm = w.received.header.triangles() + w.received.header.tetrahedra();
    std::printf("| %d | [%.9g, %g] | %.1f | %s | %.1f | %s | %.2f | %s |\n", rep + 1, lo, band.hi, c.ms,
                CacheSummary(c.received.header.cache()).c_str(), w.ms, CacheSummary(w.received.header.cache()).c_str(),
                s.ms, CacheSummary(s.received.header.cache()).c_str());
  }
  std::printf("\nmedians: cold %.1f ms (%lld simplices at %g), new isovalue %.1f ms (%lld at %g), identical %.2f ms\n",
              Median(cold), static_cast<long long>(tri_cold), iso, Median(warm), static_cast<long long>(tri_warm), iso2,
              Median(same));
  std::printf("cold / new isovalue in the cached band: %.1fx (target >= 5x)\n\n", Median(cold) / Median(warm));

  // The full-resolution mesh from the mesh cache, and Draco sizes.
  std::printf(
      "| mesh | bits | Draco speed | triangles | bytes | bytes/triangle | first ms | identical ms (median of 10) "
      "|\n|---|---|---|---|---|---|---|---|\n");
  for (const bool full : {true, false}) {
    for (const auto& [bits, speed] : {std::pair{11u, 5u}, std::pair{14u, 5u}, std::pair{11u, 0u}, std::pair{14u, 0u}}) {
      ExtractQuery q;
      q.volume_id = id;
      q.request.isovalue = iso;
      q.request.full = full;
      if (!full) q.request.band = Band{band.lo - (band.hi - band.lo) * 1e-6, band.hi};
      q.draco.position_bits = static_cast<int>(bits);
      q.draco.speed = static_cast<int>(speed);
      const v1::ExtractRequest r = ToProto(q);
      const Timed first = TimedExtract(client, r);
      std::vector<double> again;
      for (int i = 0; i < 10; ++i) again.push_back(TimedExtract(client, r).ms);
      const v1::ExtractHeader& h = first.received.header;
      const int64_t n = h.triangles() + h.tetrahedra();
      std::printf("| %s | %u | %u | %lld | %llu | %.3f | %.1f | %.2f |\n", full ? "full" : "adaptive, band", bits,
                  speed, static_cast<long long>(n), static_cast<unsigned long long>(h.bytes()),
                  n > 0 ? static_cast<double>(h.bytes()) / static_cast<double>(n) : 0.0, first.ms, Median(again));
    }
  }
  const v1::ServerStats s = Stats(client);
  std::printf("\nserver RSS %.1f MiB; volumes %.1f MiB + cache used %.1f MiB (budget %.1f MiB) = %.1f MiB\n\n",
              MiB(s.rss_bytes()), MiB(s.volume_bytes()), MiB(s.cache_used_bytes()), MiB(s.cache_budget_bytes()),
              MiB(s.volume_bytes() + s.cache_used_bytes()));
  return 0;
}

int Load(const Client& client, const client::LoadOptions& options, const std::string& json_path) {
  auto report = client::RunLoad(client, options);
  if (!report.ok()) {
    std::fprintf(stderr, "ariso-bench: %s\n", std::string(report.status().message()).c_str());
    return 1;
  }
  std::printf("%s\n", client::LoadText(options, *report).c_str());
  if (!json_path.empty()) {
    if (absl::Status s = cli::WriteText(json_path, client::LoadJson(options, *report)); !s.ok()) {
      std::fprintf(stderr, "ariso-bench: %s\n", std::string(s.message()).c_str());
      return 1;
    }
  }
  return report->errors.empty() ? 0 : 1;
}

int Compare(const std::string& a_path, const std::string& b_path) {
  std::map<std::string, double> reports[2];
  for (int k = 0; k < 2; ++k) {
    const std::string& path = k == 0 ? a_path : b_path;
    auto text = ReadFileBytes(path);
    auto numbers = text.ok() ? client::ReadReportNumbers(*text) : text.status();
    if (!numbers.ok()) {
      std::fprintf(stderr, "ariso-bench: %s: %s\n", path.c_str(), std::string(numbers.status().message()).c_str());
      return 2;
    }
    reports[k] = std::move(*numbers);
  }
  std::printf("A: %s\nB: %s\n\n%s", a_path.c_str(), b_path.c_str(),
              client::CompareReports(reports[0], reports[1]).c_str());
  return 0;
}

int Cancel(const Client& client, const std::string& id, double iso, const Band& band) {
  std::printf("## %s: worker freed after a deadline, cold queries (iso %g, band [%g, %g])\n\n", id.c_str(), iso,
              band.lo, band.hi);
  std::printf("| deadline s | answer | freed ms after it |\n|---|---|---|\n");
  std::vector<double> freed;
  for (const double deadline : {0.3, 0.8, 1.5, 2.5, 4.0, 6.0, 9.0}) {
    const v1::ExtractRequest r =
        BandQuery(id, {band.lo - (band.hi - band.lo) * 1e-6 * deadline, band.hi}, iso);  // new to the server
    auto context = client.Context(id);
    context->set_deadline(std::chrono::system_clock::now() +
                          std::chrono::microseconds(static_cast<int64_t>(deadline * 1e6)));
    v1::ExtractResponse message;
    auto reader = client.stub().Extract(context.get(), r);
    while (reader->Read(&message)) {
    }
    const grpc::Status status = reader->Finish();
    const auto at = std::chrono::steady_clock::now();
    double ms = 0;
    while (Stats(client).inflight() != 0 && ms < 60000) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
      ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - at).count();
    }
    std::printf("| %.1f | %s | %.0f |\n", deadline, status.ok() ? "done" : client::CodeName(status).c_str(), ms);
    if (!status.ok()) freed.push_back(ms);
  }
  std::printf("\nworst %.0f ms after the deadline (target 100 ms)\n\n",
              freed.empty() ? 0.0 : *std::max_element(freed.begin(), freed.end()));
  return 0;
}

int Main(int argc, char** argv) {
  CLI::App app{
      "ariso-bench: latency, cache effect, Draco size and load of an ariso-server.\n"
      "Example: ariso-bench caches embryo --iso 60 --iso2 62 --band 55:65"};
  app.require_subcommand(1);
  client::Connection connection;
  app.add_option("--server", connection.server, "Server address HOST:PORT")->capture_default_str();
  app.add_option("--token-file", connection.token_file, "File holding the bearer token");
  app.add_option("--tls-ca", connection.tls_ca, "PEM CA certificate: connect with TLS");
  std::string id, band_text;
  double iso = 0, iso2 = 0;
  int reps = 3;
  client::LoadOptions lo;
  std::string json_path, report_a, report_b;
  CLI::App* caches = app.add_subcommand("caches", "Cold vs new isovalue in a cached band vs identical query");
  caches->add_option("id", id, "Volume id")->required();
  caches->add_option("--iso", iso, "Isovalue of the cold query")->required();
  caches->add_option("--iso2", iso2, "Second isovalue, inside the band")->required();
  caches->add_option("--band", band_text, "Band LO:HI")->required();
  caches->add_option("--reps", reps, "Repetitions (each with a band new to the server)")
      ->capture_default_str()
      ->check(CLI::Range(1, 100));
  CLI::App* cancel = app.add_subcommand("cancel", "How soon a cancelled cold query frees its worker");
  cancel->add_option("id", id, "Volume id")->required();
  cancel->add_option("--iso", iso, "Isovalue")->required();
  cancel->add_option("--band", band_text, "Band LO:HI")->required();
  CLI::App* load = app.add_subcommand("load", "Many clients sending a mix of queries inside a prepared band");
  load->add_option("id", lo.volume, "Volume id")->required();
  load->add_option("--band", band_text, "Band LO:HI (prepared first)")->required();
  load->add_option("--mix", lo.mix,
                   "repeat (4 isovalues in turn), sweep (each client walks the band), explore (random sub-bands, "
                   "ROIs, max boxes: mostly cold), mixed (40/40/20 % of those)")
      ->capture_default_str()
      ->check(CLI::IsMember(std::vector<std::string>(client::kLoadMixes.begin(), client::kLoadMixes.end())));
  load->add_option("--concurrency", lo.concurrency, "Concurrent clients")
      ->capture_default_str()
      ->check(CLI::Range(1, 1024));
  auto* requests = load->add_option("--requests", lo.requests, "Queries in all (default 200 without --duration)")
                       ->check(CLI::Range(int64_t{1}, int64_t{100000000}));
  load->add_option("--duration", lo.duration, "Run for this many seconds")->check(CLI::Range(0.001, 1e6));
  load->add_option("--draco-parts", lo.draco_parts, "Draco parts asked per query (ExtractRequest.draco_parts)")
      ->capture_default_str()
      ->check(CLI::Range(1, kMaxDracoParts));
  load->add_option("--seed", lo.seed, "Seed of the random queries")->capture_default_str();
  load->add_option("--json", json_path, "Write the report as JSON to FILE (- for stdout)");
  CLI::App* compare = app.add_subcommand("compare", "Two JSON load reports side by side");
  compare->add_option("a", report_a, "Report A")->required();
  compare->add_option("b", report_b, "Report B")->required();
  if (const std::optional<int> code = cli::ParseArguments(app, argc, argv, "ariso-bench")) return *code;
  if (compare->parsed()) return Compare(report_a, report_b);
  auto band = cli::ParseBand(band_text);
  if (!band.ok()) {
    std::fprintf(stderr, "ariso-bench: %s\n", std::string(band.status().message()).c_str());
    return 2;
  }
  auto c = Client::Connect(connection);
  if (!c.ok()) {
    std::fprintf(stderr, "ariso-bench: %s\n", std::string(c.status().message()).c_str());
    return 2;
  }
  if (caches->parsed()) return Caches(*c, id, iso, iso2, *band, reps);
  if (cancel->parsed()) return Cancel(*c, id, iso, *band);
  lo.band = *band;
  if (requests->count() == 0 && lo.duration == 0) lo.requests = 200;
  return Load(*c, lo, json_path);
}

}  // namespace
}  // namespace ariso

int main(int argc, char** argv) { return ariso::Main(argc, argv); }
