// The engine under concurrency, in one process (no gRPC): many threads
// asking overlapping queries of two volumes get, byte for byte, the answers
// one thread gets alone, whether their stages came from the caches, from a
// computation another thread led, or were computed again after an eviction.
// Run by the release, sanitizer and tsan presets (docs/reliability.md).
#include "engine.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <memory>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "absl/strings/str_cat.h"
#include "ariso/base/status_macros.h"
#include "ariso/base/synthetic.h"

namespace ariso::server {
namespace {

absl::StatusOr<std::vector<std::shared_ptr<const LoadedVolume>>> Volumes() {
  std::vector<std::shared_ptr<const LoadedVolume>> out;
  for (const auto& [id, spec] : {std::pair<std::string, std::string>{"ml", "synth:marschner-lobb:40,40,40"},
                                 {"spheres", "synth:moving-spheres:20,20,20,10"}}) {
    auto volume = std::make_shared<LoadedVolume>();
    volume->entry.id = id;
    volume->entry.path = spec;
    ARISO_ASSIGN_OR_RETURN(volume->volume, ParseSyntheticSpec(spec));
    out.push_back(std::move(volume));
  }
  return out;
}

// Queries that share stages: isovalues in one band (one partition), two
// bands of one volume, full resolution, and 4D time slices of one
// tetrahedral surface.
std::vector<ExtractQuery> Queries() {
  std::vector<ExtractQuery> out;
  const auto add = [&](const std::string& id, double iso, std::optional<Band> band, bool full = false,
                       std::optional<double> time = std::nullopt) {
    ExtractQuery q;
    q.volume_id = id;
    q.request.isovalue = iso;
    q.request.band = band;
    q.request.full = full;
    q.time = time;
    out.push_back(q);
  };
  for (double iso : {0.45, 0.5, 0.55}) add("ml", iso, Band{0.4, 0.6});
  for (double iso : {0.3, 0.35}) add("ml", iso, Band{0.25, 0.4});
  add("ml", 0.5, std::nullopt);
  add("ml", 0.5, std::nullopt, /*full=*/true);
  for (double time : {2.0, 4.5, 7.0}) add("spheres", 0.5, std::nullopt, false, time);
  return out;
}

uint64_t Sum(const Engine& engine, uint64_t CacheCounters::*counter) {
  uint64_t sum = 0;
  for (const CacheCounters& c : engine.cache().counters()) sum += c.*counter;
  return sum;
}

std::string Bytes(const Engine& engine, const ExtractQuery& q) {
  const absl::StatusOr<ExtractAnswer> a = engine.Extract(q, nullptr);
  EXPECT_TRUE(a.ok()) << a.status();
  return a.ok() ? a->mesh->bytes : "";
}

TEST(Engine, ConcurrentQueriesGetTheAnswersOfOneThread) {
  const absl::StatusOr<std::vector<std::shared_ptr<const LoadedVolume>>> made = Volumes();
  ASSERT_TRUE(made.ok()) << made.status();
  const std::vector<std::shared_ptr<const LoadedVolume>>& volumes = *made;
  const std::vector<ExtractQuery> queries = Queries();
  std::vector<std::string> expected;
  uint64_t entries = 0;  // what one thread computes: every stage once
  {
    const Engine alone(volumes, size_t{1} << 30);
    for (const ExtractQuery& q : queries) expected.push_back(Bytes(alone, q));
    entries = Sum(alone, &CacheCounters::computed);
  }
  for (const std::string& bytes : expected) ASSERT_FALSE(bytes.empty());
  // A budget that holds everything (4.5 MB), and one of 2 MiB, about one
  // partition (up to 1.7 MB each, with its edge index) and some meshes: entries are evicted and
  // computed again while others use them. Two slots, so that computations
  // also wait for admission.
  for (const size_t budget : {size_t{1} << 30, size_t{2} << 20}) {
    SCOPED_TRACE(absl::StrCat("cache budget ", budget));
    const Engine engine(volumes, budget, {.slots = 2});
    std::vector<std::thread> threads;
    std::vector<std::vector<std::string>> wrong(8);
    for (int t = 0; t < 8; ++t) {
      threads.emplace_back([&, t] {
        std::mt19937 rng(static_cast<unsigned>(t));
        for (int round = 0; round < 2; ++round) {
          std::vector<size_t> order(queries.size());
          for (size_t i = 0; i < order.size(); ++i) order[i] = i;
          std::shuffle(order.begin(), order.end(), rng);
          for (const size_t i : order) {
            if (Bytes(engine, queries[i]) != expected[i]) wrong[static_cast<size_t>(t)].push_back(absl::StrCat(i));
          }
        }
      });
    }
    for (std::thread& thread : threads) thread.join();
    for (int t = 0; t < 8; ++t) EXPECT_TRUE(wrong[static_cast<size_t>(t)].empty()) << "thread " << t;
    EXPECT_EQ(engine.admission().counters().running, 0);
    if (budget < (size_t{1} << 30)) {
      EXPECT_GT(Sum(engine, &CacheCounters::evictions), 0u);
    } else {  // single flight: eight threads compute what one does
      EXPECT_EQ(Sum(engine, &CacheCounters::evictions), 0u);
      EXPECT_EQ(Sum(engine, &CacheCounters::computed), entries);
    }
  }
}

}  // namespace
}  // namespace ariso::server
