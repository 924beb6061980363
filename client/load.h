// `ariso-bench load`: concurrent clients sending a mix of Extract queries
// for one volume, and the report of what they got (latency percentiles,
// throughput, errors by status code, bytes, cache hit rates from the
// headers, retries), as text and as JSON; `ariso-bench compare` reads two
// JSON reports back.
//
// Mixes, all inside the band LO:HI (which is prepared first):
//   repeat   4 isovalues evenly spread in the band, in turn (mesh cache hits
//            after the first 4)
//   sweep    each client walks the band in 64 steps (flags and partition
//            hits, new meshes)
//   explore  a random sub-band with a random isovalue in it, a random ROI in
//            a quarter of the queries (3D), a random max box (mostly cold)
//   mixed    per query: repeat 40 %, sweep 40 %, explore 20 %
//
//   LoadOptions o{.volume = "head", .band = {1100, 1200}, .concurrency = 32, .requests = 2000};
//   ARISO_ASSIGN_OR_RETURN(LoadReport r, RunLoad(client, o));
//   std::string json = LoadJson(o, r);
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/statusor.h"
#include "ariso/base/band.h"
#include "connection.h"

namespace ariso::client {

struct LoadOptions {
  std::string volume;
  Band band;
  std::string mix = "sweep";  // repeat, sweep, explore, mixed
  int concurrency = 8;
  int64_t requests = 0;  // stop after this many queries (0: no count limit)
  double duration = 0;   // or after this many seconds (0: no time limit); one of the two is set
  uint32_t draco_parts = 1;
  uint64_t seed = 1;
};

// Cache results of the headers of successful queries: hits and misses (a
// cache the query did not use counts in neither: a mesh cache hit uses no
// flags or partition).
struct HitCount {
  int64_t hits = 0, misses = 0;
  // NaN (null in JSON, "-" in text) when no query used the cache.
  double rate() const {
    return hits + misses > 0 ? static_cast<double>(hits) / static_cast<double>(hits + misses)
                             : std::numeric_limits<double>::quiet_NaN();
  }
};

struct LoadReport {
  std::vector<double> latency_ms;                    // of the successful queries
  std::map<std::string, int64_t> errors;             // status name -> failed queries
  std::map<std::string, std::string> error_example;  // status name -> the first one's message
  int64_t bytes = 0;                                 // mesh bytes received
  std::map<std::string, int64_t> retried;            // status name -> attempts that broke and were retried
  HitCount flags, partition, mesh;
  double seconds = 0;  // wall clock of the run
  double prepare_ms = 0;

  // Counts the attempts of one call that broke and were retried.
  void AddRetried(const std::vector<grpc::Status>& broken);
  // Attempts beyond the first, over all calls (client/connection.h).
  int64_t retries() const;
};

inline constexpr std::array<std::string_view, 4> kLoadMixes = {"repeat", "sweep", "explore", "mixed"};
bool IsLoadMix(const std::string& mix);

// Errors: neither requests nor duration, an unknown mix (InvalidArgument);
// the volume's description or the band's preparation failed.
absl::StatusOr<LoadReport> RunLoad(const Client& client, const LoadOptions& options);

// p in [0, 1] of `values` (nearest rank); 0 for none.
double Percentile(std::vector<double> values, double p);

// The report as JSON: volume, mix, concurrency, band, requests, completed,
// seconds, throughput_rps, latency_ms {p50, p90, p99, max, mean}, errors
// {STATUS_NAME: count}, bytes {total, per_query}, cache {flags, partition,
// mesh} (hit rates 0..1, null for a cache no query used), retries,
// prepare_ms.
std::string LoadJson(const LoadOptions& options, const LoadReport& report);
// The same as a few lines of text.
std::string LoadText(const LoadOptions& options, const LoadReport& report);

// The numbers of a JSON report (as LoadJson writes it) by their dotted path,
// e.g. "latency_ms.p99", "errors.UNAVAILABLE". InvalidArgument for text that
// is not such JSON.
absl::StatusOr<std::map<std::string, double>> ReadReportNumbers(std::string_view json);

// Two reports side by side: throughput, latencies, failures, cache hit rates,
// bytes, and B / A.
std::string CompareReports(const std::map<std::string, double>& a, const std::map<std::string, double>& b);

}  // namespace ariso::client
