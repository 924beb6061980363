// Balance (balance.h) on hand-made and random partitions: two-to-one edges, no partial overlaps, a cover.
#include "ariso/adaptive/balance.h"

#include <algorithm>
#include <random>

#include <gtest/gtest.h>

#include "adaptive_test_util.h"
#include "ariso/extract/adaptive.h"
#include "partition_test_util.h"
#include "test_util.h"

namespace ariso {
namespace {

using testing::Covers;
using testing::PartialOverlaps;
using testing::RandomField;
using testing::UnbalancedEdges;
using testing::WithUnitCubes;

TEST(Balance, SplitsThePartialOverlapOfDesign) {
  // A = [0,2]x[0,4]x[0,1] and B = [2,4]x[0,1]x[0,4] touch in [0,1]x[0,1] at x = 2:
  // a face of neither.
  const Box<3> a{{0, 0, 0}, {2, 4, 1}}, b{{2, 0, 0}, {4, 1, 4}};
  const Partition<3> p = WithUnitCubes<3>({5, 5, 5}, {a, b});
  ASSERT_EQ(PartialOverlaps(p), 1);
  auto balanced = Balance(p);
  ASSERT_OK(balanced);
  EXPECT_TRUE(Covers(*balanced));
  EXPECT_EQ(PartialOverlaps(*balanced), 0);
  EXPECT_EQ(UnbalancedEdges(*balanced), 0);
}

TEST(Balance, MakesEdgesTwoToOne) {
  // An 8-cube beside unit cubes: its edges hold unit edges, 8:1.
  const Partition<3> p = WithUnitCubes<3>({10, 9, 9}, {Box<3>{{0, 0, 0}, {8, 8, 8}}});
  ASSERT_GT(UnbalancedEdges(p), 0);
  auto balanced = Balance(p);
  ASSERT_OK(balanced);
  EXPECT_TRUE(Covers(*balanced));
  EXPECT_EQ(UnbalancedEdges(*balanced), 0);
  EXPECT_EQ(PartialOverlaps(*balanced), 0);
  // Only the edges on the x = 8 face hold unit edges: the box is cut along
  // y and z to 2, and keeps its full length along x (its x-edges contain no
  // other box's edge).
  for (const auto& b : balanced->boxes) {
    if (b.lo[0] == 0) {
      EXPECT_EQ(b.size(0), 8);
      EXPECT_EQ(b.size(1), 2);
      EXPECT_EQ(b.size(2), 2);
    }
  }
}

TEST(Balance, RandomPartitionsEndBalanced) {
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 60; ++trial) {
    const Grid<3> g = RandomField<3>(rng, 5, 20, 0.2);
    const BandFlags<3> flags = *ComputeBandFlags(g, Band::Of(0.0), 0, {});
    auto p = ComputePartition(g, flags, {.max_box = trial % 2 ? 8 : 4, .ratio = trial % 3 ? 4 : 2});
    ASSERT_OK(p);
    ASSERT_TRUE(Covers(*p));
    auto balanced = Balance(*p);
    ASSERT_OK(balanced);
    EXPECT_TRUE(Covers(*balanced));
    EXPECT_EQ(PartialOverlaps(*balanced), 0) << "trial " << trial;
    EXPECT_EQ(UnbalancedEdges(*balanced), 0) << "trial " << trial;
  }
}

// Noisy fields and larger boxes give long cascades of halvings, over many
// waves (balance.h).
TEST(Balance, NoisyPartitionsEndBalanced) {
  std::mt19937_64 rng(8);
  for (int trial = 0; trial < 60; ++trial) {
    const Grid<3> g = RandomField<3>(rng, 8, 22, 0.6);
    const BandFlags<3> flags = *ComputeBandFlags(g, Band::Of(0.0), 0, {});
    auto p = ComputePartition(g, flags, {.max_box = 4 << (trial % 3), .ratio = trial % 2 ? 4 : 8});
    ASSERT_OK(p);
    auto balanced = Balance(*p);
    ASSERT_OK(balanced);
    ASSERT_TRUE(Covers(*balanced)) << "trial " << trial;
    ASSERT_EQ(PartialOverlaps(*balanced), 0) << "trial " << trial;
    ASSERT_EQ(UnbalancedEdges(*balanced), 0) << "trial " << trial;
  }
}

// Conform's rounds: halve a few boxes of a balanced set, rebalance in place
// from them; the set stays a balanced cover, and `changed` lists exactly the
// alive boxes that were not in it before.
TEST(Balance, RebalancingInPlaceAfterHalvingsEndsBalanced) {
  std::mt19937_64 rng(11);
  for (int trial = 0; trial < 40; ++trial) {
    const Grid<3> g = RandomField<3>(rng, 9, 24, 0.1);
    const BandFlags<3> flags = *ComputeBandFlags(g, Band::Of(0.0), 0, {});
    auto p = ComputePartition(g, flags, {.max_box = 8, .ratio = 4});
    ASSERT_OK(p);
    BoxSet<3> set(*p);
    ASSERT_TRUE(Rebalance(set).ok());
    for (int round = 0; round < 3; ++round) {
      std::vector<int32_t> before = set.AliveIds(), seeds, changed;
      std::shuffle(before.begin(), before.end(), rng);
      for (size_t k = 0; k < std::min<size_t>(4, before.size()); ++k) {
        const int32_t id = before[k];
        unsigned axes = 0;
        for (int a = 0; a < 3; ++a) axes |= (set.boxes[static_cast<size_t>(id)].size(a) > 1 ? 1u : 0u) << a;
        if (axes != 0) set.Halve(id, axes, seeds);
      }
      ASSERT_TRUE(Rebalance(set, nullptr, &seeds, &changed).ok());
      Partition<3> now;
      now.dims = p->dims;
      std::vector<int32_t> fresh;
      for (int32_t id : set.AliveIds()) {
        now.boxes.push_back(set.boxes[static_cast<size_t>(id)]);
        const bool was_alive_before_halving = std::find(before.begin(), before.end(), id) != before.end();
        if (!was_alive_before_halving) fresh.push_back(id);
      }
      EXPECT_TRUE(Covers(now)) << "trial " << trial;
      EXPECT_EQ(PartialOverlaps(now), 0) << "trial " << trial;
      EXPECT_EQ(UnbalancedEdges(now), 0) << "trial " << trial;
      std::sort(changed.begin(), changed.end());
      EXPECT_EQ(changed, fresh) << "trial " << trial;
      // The index names an alive box for every cube.
      for (const Box<3>& b : now.boxes) {
        const int32_t owner = set.index.Owner(b.lo);
        ASSERT_GE(owner, 0);
        EXPECT_TRUE(set.alive[static_cast<size_t>(owner)]);
        EXPECT_EQ(set.boxes[static_cast<size_t>(owner)].lo, b.lo);
      }
    }
  }
}

}  // namespace
}  // namespace ariso
