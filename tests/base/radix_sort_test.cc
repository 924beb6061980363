#include "ariso/base/radix_sort.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

namespace ariso {
namespace {

// Against std::stable_sort of the pairs by key, on keys spread over few and
// many bits (packed grid ids have long runs of zero bits), with repeats; a
// few trials large enough for several blocks (64 Ki pairs or more each).
TEST(RadixSort, SortsPairsByKeyStablyLikeStableSort) {
  std::mt19937_64 rng(11);
  for (int trial = 0; trial < 60; ++trial) {
    const size_t n = trial % 10 == 9 ? 300000 + rng() % 300000 : rng() % 5000;
    const int bits = 1 + static_cast<int>(rng() % 64);
    std::vector<uint64_t> keys(n);
    std::vector<uint32_t> values(n);
    for (size_t i = 0; i < n; ++i) {
      const uint64_t u = rng() >> (64 - bits), w = rng() % 97;
      keys[i] = trial % 2 ? (u << 32 | w) : u;  // packed pairs, or plain keys
      if (i > 0 && rng() % 4 == 0) keys[i] = keys[rng() % i];
      values[i] = static_cast<uint32_t>(i);
    }
    std::vector<std::pair<uint64_t, uint32_t>> expected(n);
    for (size_t i = 0; i < n; ++i) expected[i] = {keys[i], values[i]};
    std::stable_sort(expected.begin(), expected.end(), [](auto& a, auto& b) { return a.first < b.first; });
    ASSERT_TRUE(RadixSortByKey(keys, values, [] { return false; }));
    for (size_t i = 0; i < n; ++i) {
      ASSERT_EQ(keys[i], expected[i].first) << "trial " << trial << " at " << i;
      ASSERT_EQ(values[i], expected[i].second) << "trial " << trial << " at " << i;
    }
  }
}

TEST(RadixSort, StopsWhenCancelled) {
  std::vector<uint64_t> keys = {5, 3, 1 << 20, 7};
  std::vector<uint32_t> values = {0, 1, 2, 3};
  EXPECT_FALSE(RadixSortByKey(keys, values, [] { return true; }));
  std::vector<uint64_t> none;
  std::vector<uint32_t> no_values;
  EXPECT_TRUE(RadixSortByKey(none, no_values, [] { return true; }));  // nothing to do: no pass asks
}

}  // namespace
}  // namespace ariso
