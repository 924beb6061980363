#include "load.h"

#include <algorithm>
#include <atomic>
#include <cctype>
#include <chrono>
#include <cstdio>
#include <mutex>
#include <random>
#include <thread>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "ariso/base/json.h"
#include "request_proto.h"

namespace ariso::client {
namespace {

namespace v1 = ariso::v1;
using Clock = std::chrono::steady_clock;

// The query of one load step. `step` counts this client's queries.
ExtractQuery QueryOf(const LoadOptions& o, const v1::VolumeInfo& info, const std::string& mix, int client, int64_t step,
                     std::mt19937_64& rng) {
  const double lo = o.band.lo, width = o.band.hi - o.band.lo;
  std::uniform_real_distribution<double> unit(0, 1);
  ExtractQuery q;
  q.volume_id = o.volume;
  q.draco.parts = static_cast<int>(std::max<uint32_t>(1, o.draco_parts));
  q.request.band = o.band;
  if (mix == "repeat") {
    q.request.isovalue = lo + width * (0.5 + static_cast<double>(step % 4)) / 4;
  } else if (mix == "sweep") {
    q.request.isovalue = lo + width * (0.5 + static_cast<double>((step + 7 * client) % 64)) / 64;
  } else {  // explore
    const double w = width * unit(rng), at = lo + (width - w) * unit(rng);
    q.request.band = Band{at, at + w};
    q.request.isovalue = at + w * unit(rng);
    q.request.max_box = 1 << std::uniform_int_distribution<int>(2, 4)(rng);
    if (info.dimension() == 3 && unit(rng) < 0.25) {
      for (int a = 0; a < 3; ++a) {
        const int64_t n = info.dims(a);
        const int64_t x = std::uniform_int_distribution<int64_t>(0, n - 2)(rng);
        q.request.roi_lo.push_back(x);
        q.request.roi_hi.push_back(std::min(n - 1, x + 1 + std::uniform_int_distribution<int64_t>(0, n / 4)(rng)));
      }
    }
  }
  if (info.dimension() == 4) {  // a slice: meshes a viewer would draw
    const int64_t steps = info.dims(3);
    q.time = info.origin(3) + info.spacing(3) * static_cast<double>((step + client) % std::max<int64_t>(1, steps));
  }
  return q;
}

std::string Rate(const HitCount& n) {
  return n.hits + n.misses > 0 ? absl::StrFormat("%.2f", n.rate()) : std::string("-");
}

void Count(v1::CacheResult c, HitCount& n) {
  if (c == v1::CACHE_RESULT_HIT) ++n.hits;
  if (c == v1::CACHE_RESULT_MISS) ++n.misses;
}

}  // namespace

bool IsLoadMix(const std::string& mix) {
  return std::find(kLoadMixes.begin(), kLoadMixes.end(), mix) != kLoadMixes.end();
}

double Percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(p * static_cast<double>(v.size())))];
}

void LoadReport::AddRetried(const std::vector<grpc::Status>& broken) {
  for (const grpc::Status& b : broken) ++retried[CodeName(b)];
}

int64_t LoadReport::retries() const {
  int64_t n = 0;
  for (const auto& [code, count] : retried) n += count;
  return n;
}

absl::StatusOr<LoadReport> RunLoad(const Client& client, const LoadOptions& o) {
  if (o.requests <= 0 && o.duration <= 0) return absl::InvalidArgumentError("a load run needs requests or a duration");
  if (!IsLoadMix(o.mix)) return absl::InvalidArgumentError("unknown mix '" + o.mix + "'");
  v1::VolumeInfo info;
  if (grpc::Status s = client.GetVolume(o.volume, &info); !s.ok()) {
    return absl::Status(static_cast<absl::StatusCode>(s.error_code()), "GetVolume: " + s.error_message());
  }
  LoadReport report;
  IsosurfaceRequest prepare;
  prepare.band = o.band;
  v1::PrepareResponse prepared;
  const auto t0 = Clock::now();
  const v1::PrepareRequest prepare_request = PrepareRequestOf(o.volume, prepare);
  std::vector<grpc::Status> prepare_broken;
  if (grpc::Status s = client.Call(
          o.volume, [&](grpc::ClientContext& c) { return client.stub().Prepare(&c, prepare_request, &prepared); },
          &prepare_broken);
      !s.ok()) {
    return absl::Status(static_cast<absl::StatusCode>(s.error_code()), "Prepare: " + s.error_message());
  }
  report.prepare_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  report.AddRetried(prepare_broken);

  std::mutex mutex;
  std::atomic<int64_t> next = 0;
  const auto start = Clock::now();
  const auto stop = start + std::chrono::microseconds(static_cast<int64_t>(o.duration * 1e6));
  std::vector<std::thread> threads;
  for (int c = 0; c < o.concurrency; ++c) {
    threads.emplace_back([&, c] {
      std::mt19937_64 rng(o.seed * 1000003 + static_cast<uint64_t>(c));
      for (int64_t step = 0;; ++step) {
        if (o.requests > 0 && next.fetch_add(1) >= o.requests) break;
        if (o.duration > 0 && Clock::now() >= stop) break;
        std::string mix = o.mix;
        if (mix == "mixed") {
          const double u = std::uniform_real_distribution<double>(0, 1)(rng);
          mix = u < 0.4 ? "repeat" : u < 0.8 ? "sweep" : "explore";
        }
        const v1::ExtractRequest r = ToProto(QueryOf(o, info, mix, c, step, rng));
        const auto t = Clock::now();
        const Received got = client.Extract(r);
        const double ms = std::chrono::duration<double, std::milli>(Clock::now() - t).count();
        std::lock_guard lock(mutex);
        report.AddRetried(got.broken);
        if (!got.status.ok()) {
          const std::string code = CodeName(got.status);
          ++report.errors[code];
          report.error_example.try_emplace(code, got.status.error_message());
          continue;
        }
        report.latency_ms.push_back(ms);
        report.bytes += static_cast<int64_t>(got.bytes.size());
        Count(got.header.cache().flags(), report.flags);
        Count(got.header.cache().partition(), report.partition);
        Count(got.header.cache().mesh(), report.mesh);
      }
    });
  }
  for (auto& t : threads) t.join();
  report.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return report;
}

std::string LoadJson(const LoadOptions& o, const LoadReport& r) {
  int64_t failed = 0;
  for (const auto& [code, n] : r.errors) failed += n;
  const auto completed = static_cast<int64_t>(r.latency_ms.size());
  double sum = 0;
  for (double ms : r.latency_ms) sum += ms;
  JsonWriter j;
  j.BeginObject();
  j.Member("volume", o.volume);
  j.Member("mix", o.mix);
  j.Member("concurrency", o.concurrency);
  j.ArrayMember("band", std::vector<double>{o.band.lo, o.band.hi});
  j.Member("draco_parts", static_cast<int64_t>(o.draco_parts));
  j.Member("requests", completed + failed);
  j.Member("completed", completed);
  j.Member("seconds", r.seconds);
  j.Member("throughput_rps", r.seconds > 0 ? static_cast<double>(completed) / r.seconds : 0.0);
  j.Key("latency_ms");
  j.BeginObject();
  j.Member("p50", Percentile(r.latency_ms, 0.5));
  j.Member("p90", Percentile(r.latency_ms, 0.9));
  j.Member("p99", Percentile(r.latency_ms, 0.99));
  j.Member("max", Percentile(r.latency_ms, 1.0));
  j.Member("mean", completed > 0 ? sum / static_cast<double>(completed) : 0.0);
  j.EndObject();
  j.Key("errors");
  j.BeginObject();
  for (const auto& [code, n] : r.errors) j.Member(code, n);
  j.EndObject();
  j.Key("bytes");
  j.BeginObject();
  j.Member("total", r.bytes);
  j.Member("per_query", completed > 0 ? static_cast<double>(r.bytes) / static_cast<double>(completed) : 0.0);
  j.EndObject();
  j.Key("cache");
  j.BeginObject();
  j.Member("flags", r.flags.rate());
  j.Member("partition", r.partition.rate());
  j.Member("mesh", r.mesh.rate());
  j.EndObject();
  j.Member("retries", r.retries());
  j.Key("retried");
  j.BeginObject();
  for (const auto& [code, n] : r.retried) j.Member(code, n);
  j.EndObject();
  j.Member("prepare_ms", r.prepare_ms);
  j.EndObject();
  return j.str() + "\n";
}

std::string LoadText(const LoadOptions& o, const LoadReport& r) {
  const auto completed = static_cast<double>(r.latency_ms.size());
  std::string out = absl::StrCat(
      "## ", o.volume, ": load, mix ", o.mix, ", ", o.concurrency, " clients, band [", o.band.lo, ", ", o.band.hi,
      "]\n\nprepare ", absl::StrFormat("%.1f", r.prepare_ms), " ms\n", r.latency_ms.size(), " ok in ",
      absl::StrFormat("%.2f s: %.1f requests/s; latency p50 %.1f ms, p90 %.1f ms, p99 %.1f ms, max %.1f ms\n",
                      r.seconds, r.seconds > 0 ? completed / r.seconds : 0.0, Percentile(r.latency_ms, 0.5),
                      Percentile(r.latency_ms, 0.9), Percentile(r.latency_ms, 0.99), Percentile(r.latency_ms, 1.0)),
      absl::StrFormat("cache hit rates: flags %s, partition %s, mesh %s; %.1f KiB per query; %d retries\n",
                      Rate(r.flags), Rate(r.partition), Rate(r.mesh),
                      completed > 0 ? static_cast<double>(r.bytes) / completed / 1024 : 0.0,
                      static_cast<int>(r.retries())));
  for (const auto& [code, n] : r.retried)
    absl::StrAppend(&out, n, " attempts broke with ", code, " and were retried\n");
  for (const auto& [code, n] : r.errors) {
    absl::StrAppend(&out, n, " failed with ", code, " (the first: ", r.error_example.at(code), ")\n");
  }
  return out;
}

namespace {

// A reader for the JSON of LoadJson: objects, arrays (skipped), strings
// (skipped), numbers (kept by dotted path), true/false/null.
class NumberReader {
 public:
  explicit NumberReader(std::string_view text) : s_(text) {}
  absl::Status Read(std::map<std::string, double>& out) {
    if (!Value("", out)) return absl::InvalidArgumentError(absl::StrCat("not a load report (JSON) at byte ", at_));
    Space();
    if (at_ != s_.size()) return absl::InvalidArgumentError(absl::StrCat("trailing text at byte ", at_));
    return absl::OkStatus();
  }

 private:
  void Space() {
    while (at_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[at_]))) ++at_;
  }
  bool Eat(char c) {
    Space();
    if (at_ < s_.size() && s_[at_] == c) return ++at_, true;
    return false;
  }
  bool String(std::string* out) {
    if (!Eat('"')) return false;
    for (; at_ < s_.size() && s_[at_] != '"'; ++at_) {
      if (s_[at_] == '\\') ++at_;
      if (out != nullptr && at_ < s_.size()) out->push_back(s_[at_]);
    }
    return at_ < s_.size() && s_[at_++] == '"';
  }
  bool Value(const std::string& path, std::map<std::string, double>& out) {
    if (++depth_ > 32) return false;
    Space();
    if (at_ >= s_.size()) return false;
    bool ok = true;
    const char c = s_[at_];
    if (c == '{') {
      ++at_;
      if (!Eat('}')) {
        do {
          std::string key;
          ok = String(&key) && Eat(':') && Value(path.empty() ? key : path + "." + key, out);
        } while (ok && Eat(','));
        ok = ok && Eat('}');
      }
    } else if (c == '[') {
      ++at_;
      if (!Eat(']')) {
        std::map<std::string, double> ignored;
        do ok = Value(path, ignored);
        while (ok && Eat(','));
        ok = ok && Eat(']');
      }
    } else if (c == '"') {
      ok = String(nullptr);
    } else if (s_.substr(at_, 4) == "true" || s_.substr(at_, 4) == "null") {
      at_ += 4;
    } else if (s_.substr(at_, 5) == "false") {
      at_ += 5;
    } else {
      const std::string rest(s_.substr(at_, std::min<size_t>(64, s_.size() - at_)));
      char* end = nullptr;
      const double v = std::strtod(rest.c_str(), &end);
      ok = end != rest.c_str();
      at_ += static_cast<size_t>(end - rest.c_str());
      if (ok) out[path] = v;
    }
    --depth_;
    return ok;
  }

  std::string_view s_;
  size_t at_ = 0;
  int depth_ = 0;
};

}  // namespace

absl::StatusOr<std::map<std::string, double>> ReadReportNumbers(std::string_view json) {
  std::map<std::string, double> out;
  NumberReader reader(json);
  if (absl::Status s = reader.Read(out); !s.ok()) return s;
  if (!out.contains("throughput_rps") || !out.contains("latency_ms.p50")) {
    return absl::InvalidArgumentError("JSON without throughput_rps and latency_ms: not an ariso-bench load report");
  }
  return out;
}

std::string CompareReports(const std::map<std::string, double>& a, const std::map<std::string, double>& b) {
  const auto get = [](const std::map<std::string, double>& m, const std::string& key) {
    const auto it = m.find(key);
    return it == m.end() ? 0.0 : it->second;
  };
  const auto failed = [](const std::map<std::string, double>& m) {
    double n = 0;
    for (const auto& [key, v] : m) n += key.starts_with("errors.") ? v : 0;
    return n;
  };
  std::string out = "| | A | B | B / A |\n|---|---|---|---|\n";
  const auto row = [&](const std::string& name, double x, double y) {
    absl::StrAppend(&out, absl::StrFormat("| %s | %.4g | %.4g | %s |\n", name, x, y,
                                          x != 0 ? absl::StrFormat("%.2f", y / x) : std::string("-")));
  };
  row("throughput (requests/s)", get(a, "throughput_rps"), get(b, "throughput_rps"));
  for (const char* p : {"p50", "p90", "p99", "max"}) {
    row(absl::StrCat("latency ", p, " (ms)"), get(a, absl::StrCat("latency_ms.", p)),
        get(b, absl::StrCat("latency_ms.", p)));
  }
  row("completed", get(a, "completed"), get(b, "completed"));
  row("failed", failed(a), failed(b));
  for (const char* c : {"flags", "partition", "mesh"}) {
    row(absl::StrCat("cache hit rate, ", c), get(a, absl::StrCat("cache.", c)), get(b, absl::StrCat("cache.", c)));
  }
  row("bytes per query", get(a, "bytes.per_query"), get(b, "bytes.per_query"));
  row("retries", get(a, "retries"), get(b, "retries"));
  return out;
}

}  // namespace ariso::client
