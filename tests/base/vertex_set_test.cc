#include "ariso/base/vertex_set.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include <tbb/parallel_for.h>

namespace ariso {
namespace {

// Lists with repeats, clustered and spread, inserted from threads at once:
// Take gives their sorted union, each once, and leaves the set empty for the
// next lists (the grid's last vertex and sizes that are not a multiple of a
// block among them); as 8-byte ids, or as 4-byte slots in every third round.
TEST(SharedVertexSet, TakeIsTheSortedUnionOfWhatThreadsInserted) {
  std::mt19937_64 rng(5);
  for (int trial = 0; trial < 40; ++trial) {
    const int64_t vertices = 1 + static_cast<int64_t>(rng() % (trial % 4 == 3 ? 3000000 : 20000));
    SharedVertexSet set(vertices);
    for (int round = 0; round < 3; ++round) {
      std::vector<int64_t> inserted(rng() % 50000);
      const int64_t center = static_cast<int64_t>(rng() % static_cast<uint64_t>(vertices));
      for (int64_t& v : inserted) {
        v = rng() % 2 ? static_cast<int64_t>(rng() % static_cast<uint64_t>(vertices))
                      : std::clamp<int64_t>(center + static_cast<int64_t>(rng() % 2001) - 1000, 0, vertices - 1);
      }
      if (!inserted.empty()) inserted.back() = vertices - 1;
      tbb::parallel_for(size_t{0}, inserted.size(), [&](size_t k) { set.Insert(inserted[k]); });
      for (size_t k = 0; k < std::min<size_t>(inserted.size(), 100); ++k) ASSERT_TRUE(set.Contains(inserted[k]));
      std::sort(inserted.begin(), inserted.end());
      inserted.erase(std::unique(inserted.begin(), inserted.end()), inserted.end());
      if (round == 2) {
        const std::vector<uint32_t> slots(inserted.begin(), inserted.end());
        ASSERT_EQ(set.Take<uint32_t>(), slots) << "trial " << trial;
      } else {
        ASSERT_EQ(set.Take(), inserted) << "trial " << trial << " round " << round;
      }
      ASSERT_TRUE(set.Take().empty());
    }
  }
}

// Erased vertices are not taken; Contains sees inserts and erasures.
TEST(SharedVertexSet, ErasedVerticesAreNotTaken) {
  SharedVertexSet set(100000);
  for (int64_t v = 0; v < 100000; v += 7) set.Insert(v);
  std::vector<int64_t> kept;
  for (int64_t v = 0; v < 100000; v += 7) {
    if (v % 3 == 0) {
      set.Erase(v);
      EXPECT_FALSE(set.Contains(v));
    } else {
      kept.push_back(v);
      EXPECT_TRUE(set.Contains(v));
    }
  }
  EXPECT_FALSE(set.Contains(1));
  EXPECT_EQ(set.Take(), kept);
  EXPECT_FALSE(set.Contains(7));
}

}  // namespace
}  // namespace ariso
