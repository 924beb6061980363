// The server's caches: budget and LRU across kinds, single flight, failures.
#include "stage_cache.h"

#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>
#include <string>
#include <thread>
#include <type_traits>
#include <vector>

#include "test_util.h"

namespace ariso::server {

struct Blob {
  size_t bytes = 0;
  int tag = 0;
  size_t memory_bytes() const { return bytes; }
};

// A key of kind K filing Blobs under its text.
template <CacheKind K>
struct TestKey {
  std::string text;
  std::string Encode() const { return text; }
};
template <CacheKind K>
struct CacheEntry<TestKey<K>> {
  static constexpr CacheKind kind = K;
  template <class T>
  static constexpr bool holds = std::is_same_v<T, Blob>;
};

namespace {

auto Make(size_t bytes, int tag, std::atomic<int>* calls = nullptr) {
  return [=]() -> absl::StatusOr<Blob> {
    if (calls != nullptr) ++*calls;
    return Blob{bytes, tag};
  };
}

TEST(StageCache, HitAfterMissAndKindsAreSeparate) {
  StageCache cache(1000);
  auto a = cache.GetOrCompute<Blob>(TestKey<CacheKind::kFlags>{"k"}, nullptr, Make(10, 1));
  ASSERT_OK(a);
  EXPECT_FALSE(a->hit);
  auto b = cache.GetOrCompute<Blob>(TestKey<CacheKind::kFlags>{"k"}, nullptr, Make(10, 2));
  ASSERT_OK(b);
  EXPECT_TRUE(b->hit);
  EXPECT_EQ(b->value->tag, 1);
  EXPECT_EQ(b->value.get(), a->value.get());
  // The same key under another kind is another entry.
  auto c = cache.GetOrCompute<Blob>(TestKey<CacheKind::kMesh>{"k"}, nullptr, Make(10, 3));
  ASSERT_OK(c);
  EXPECT_FALSE(c->hit);
  EXPECT_EQ(c->value->tag, 3);
  const auto counters = cache.counters();
  EXPECT_EQ(counters[0].hits, 1u);
  EXPECT_EQ(counters[0].misses, 1u);
  EXPECT_EQ(counters[0].computed, 1u);
  EXPECT_EQ(counters[2].misses, 1u);
  EXPECT_EQ(cache.used_bytes(), 20u);
}

TEST(StageCache, EvictsLeastRecentlyUsedAcrossKinds) {
  StageCache cache(100);
  ASSERT_OK(cache.GetOrCompute<Blob>(TestKey<CacheKind::kFlags>{"a"}, nullptr, Make(40, 1)));
  ASSERT_OK(cache.GetOrCompute<Blob>(TestKey<CacheKind::kPartition>{"b"}, nullptr, Make(40, 2)));
  // Touch "a": "b" is now the oldest.
  ASSERT_OK(cache.GetOrCompute<Blob>(TestKey<CacheKind::kFlags>{"a"}, nullptr, Make(40, 9)));
  ASSERT_OK(cache.GetOrCompute<Blob>(TestKey<CacheKind::kMesh>{"c"}, nullptr, Make(40, 3)));
  EXPECT_EQ(cache.used_bytes(), 80u);
  const auto counters = cache.counters();
  EXPECT_EQ(counters[1].evictions, 1u);
  EXPECT_EQ(counters[1].entries, 0u);
  EXPECT_EQ(counters[0].entries, 1u);
  auto a = cache.GetOrCompute<Blob>(TestKey<CacheKind::kFlags>{"a"}, nullptr, Make(40, 9));
  EXPECT_TRUE(a->hit);
  auto b = cache.GetOrCompute<Blob>(TestKey<CacheKind::kPartition>{"b"}, nullptr, Make(40, 4));
  EXPECT_FALSE(b->hit);
  EXPECT_EQ(b->value->tag, 4);
  EXPECT_LE(cache.used_bytes(), 100u);
}

TEST(StageCache, EvictedValueStaysAliveForItsHolder) {
  StageCache cache(50);
  auto a = cache.GetOrCompute<Blob>(TestKey<CacheKind::kFlags>{"a"}, nullptr, Make(40, 1));
  ASSERT_OK(a);
  ASSERT_OK(cache.GetOrCompute<Blob>(TestKey<CacheKind::kFlags>{"b"}, nullptr, Make(40, 2)));
  EXPECT_EQ(cache.counters()[0].evictions, 1u);
  EXPECT_EQ(a->value->tag, 1);  // still readable
}

TEST(StageCache, ValueLargerThanBudgetIsRefusedAndNotKept) {
  StageCache cache(100);
  auto big = cache.GetOrCompute<Blob>(TestKey<CacheKind::kPartition>{"big"}, nullptr, Make(101, 1));
  EXPECT_TRUE(absl::IsResourceExhausted(big.status())) << big.status();
  EXPECT_NE(big.status().message().find("cache budget"), std::string::npos);
  EXPECT_EQ(cache.used_bytes(), 0u);
  EXPECT_EQ(cache.counters()[1].entries, 0u);
}

TEST(StageCache, AValueLargerThanTheBudgetIsRefusedAtOnceTheNextTime) {
  StageCache cache(100);
  std::atomic<int> calls = 0;
  for (int i = 0; i < 3; ++i) {
    auto big = cache.GetOrCompute<Blob>(TestKey<CacheKind::kMesh>{"big"}, nullptr, Make(500, 1, &calls));
    EXPECT_TRUE(absl::IsResourceExhausted(big.status()));
  }
  EXPECT_EQ(calls, 1);
}

TEST(StageCache, AThrowingComputationFailsAndDoesNotWedgeItsKey) {
  StageCache cache(100);
  auto thrown = cache.GetOrCompute<Blob>(TestKey<CacheKind::kFlags>{"k"}, nullptr,
                                         []() -> absl::StatusOr<Blob> { throw std::bad_alloc(); });
  EXPECT_TRUE(absl::IsResourceExhausted(thrown.status())) << thrown.status();
  auto other = cache.GetOrCompute<Blob>(TestKey<CacheKind::kFlags>{"k"}, nullptr,
                                        []() -> absl::StatusOr<Blob> { throw std::runtime_error("boom"); });
  EXPECT_TRUE(absl::IsInternal(other.status())) << other.status();
  EXPECT_NE(other.status().message().find("boom"), std::string::npos);
  auto after = cache.GetOrCompute<Blob>(TestKey<CacheKind::kFlags>{"k"}, nullptr, Make(8, 4));
  ASSERT_OK(after);
  EXPECT_FALSE(after->hit);
  EXPECT_EQ(after->value->tag, 4);
}

TEST(StageCache, FailuresAreNotKept) {
  StageCache cache(100);
  std::atomic<int> calls = 0;
  auto fail = [&]() -> absl::StatusOr<Blob> {
    ++calls;
    return absl::InvalidArgumentError("bad");
  };
  EXPECT_TRUE(
      absl::IsInvalidArgument(cache.GetOrCompute<Blob>(TestKey<CacheKind::kFlags>{"k"}, nullptr, fail).status()));
  EXPECT_TRUE(
      absl::IsInvalidArgument(cache.GetOrCompute<Blob>(TestKey<CacheKind::kFlags>{"k"}, nullptr, fail).status()));
  EXPECT_EQ(calls, 2);
  EXPECT_EQ(cache.counters()[0].computed, 0u);
}

TEST(StageCache, ConcurrentRequestsForOneKeyComputeOnce) {
  for (int round = 0; round < 20; ++round) {
    StageCache cache(1 << 20);
    std::atomic<int> calls = 0;
    std::atomic<int> hits = 0;
    std::vector<std::thread> threads;
    for (int i = 0; i < 16; ++i) {
      threads.emplace_back([&] {
        auto found =
            cache.GetOrCompute<Blob>(TestKey<CacheKind::kPartition>{"p"}, nullptr, [&]() -> absl::StatusOr<Blob> {
              ++calls;
              std::this_thread::sleep_for(std::chrono::milliseconds(20));
              return Blob{64, 7};
            });
        ASSERT_OK(found);
        EXPECT_EQ(found->value->tag, 7);
        hits += found->hit ? 1 : 0;
      });
    }
    for (auto& t : threads) t.join();
    EXPECT_EQ(calls, 1);
    EXPECT_EQ(hits, 15);
    EXPECT_EQ(cache.counters()[1].computed, 1u);
  }
}

class FlagMonitor : public Monitor {
 public:
  bool Cancelled() const override { return cancelled.load(); }
  std::atomic<bool> cancelled = false;
};

TEST(StageCache, WaiterRecomputesWhenTheLeaderWasCancelled) {
  StageCache cache(1 << 20);
  std::atomic<bool> leader_started = false;
  std::atomic<bool> release = false;
  std::thread leader([&] {
    auto r = cache.GetOrCompute<Blob>(TestKey<CacheKind::kFlags>{"k"}, nullptr, [&]() -> absl::StatusOr<Blob> {
      leader_started = true;
      while (!release) std::this_thread::sleep_for(std::chrono::milliseconds(1));
      return absl::CancelledError("leader cancelled");
    });
    EXPECT_TRUE(absl::IsCancelled(r.status()));
  });
  while (!leader_started) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  std::thread waiter([&] {
    auto r = cache.GetOrCompute<Blob>(TestKey<CacheKind::kFlags>{"k"}, nullptr, Make(8, 5));
    ASSERT_OK(r);
    EXPECT_FALSE(r->hit);  // computed by the waiter itself
    EXPECT_EQ(r->value->tag, 5);
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(30));
  release = true;
  leader.join();
  waiter.join();
  EXPECT_EQ(cache.counters()[0].computed, 1u);
}

TEST(StageCache, CancelledWaiterStopsWaiting) {
  StageCache cache(1 << 20);
  std::atomic<bool> started = false, release = false;
  std::thread leader([&] {
    ASSERT_OK(cache.GetOrCompute<Blob>(TestKey<CacheKind::kFlags>{"k"}, nullptr, [&]() -> absl::StatusOr<Blob> {
      started = true;
      while (!release) std::this_thread::sleep_for(std::chrono::milliseconds(1));
      return Blob{8, 1};
    }));
  });
  while (!started) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  FlagMonitor monitor;
  std::thread canceller([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(30));
    monitor.cancelled = true;
  });
  auto r = cache.GetOrCompute<Blob>(TestKey<CacheKind::kFlags>{"k"}, &monitor, Make(8, 2));
  EXPECT_TRUE(absl::IsCancelled(r.status())) << r.status();
  release = true;
  leader.join();
  canceller.join();
  auto after = cache.GetOrCompute<Blob>(TestKey<CacheKind::kFlags>{"k"}, nullptr, Make(8, 3));
  EXPECT_TRUE(after->hit);
  EXPECT_EQ(after->value->tag, 1);
}

}  // namespace
}  // namespace ariso::server
