// Monotonicity (monotonicity.h, docs/design.md §2.1) against its definition, in 3D and 4D.
#include "ariso/adaptive/monotonicity.h"

#include <random>

#include <gtest/gtest.h>

#include "adaptive_test_util.h"
#include "ariso/base/vertex_set.h"
#include "ariso/extract/adaptive.h"
#include "test_util.h"

namespace ariso {
namespace {

using testing::RandomField;

TEST(Monotonicity, BlockTableAgreesWithTheDefinition) {
  std::mt19937_64 rng(11);
  for (int trial = 0; trial < 40; ++trial) {
    const Grid<3> g = RandomField<3>(rng, 5, 19, trial % 4 * 0.1);
    const Band band = trial % 2 ? Band::Of(0.0) : Band{-0.1, 0.1};
    const BandFlags<3> flags = *ComputeBandFlags(g, band, 0, {});
    BlockMonotonicity<3> mono;
    const int block = 8;
    for (int32_t bz = 0; bz < g.dims[2] - 1; bz += block) {
      for (int32_t bx = 0; bx < g.dims[0] - 1; bx += block) {
        mono.Load(flags, {bx, 0, bz}, block);
        // Every dyadic box of the block that fits the grid.
        for (int lx = 1; lx <= block; lx *= 2) {
          for (int ly = 1; ly <= block; ly *= 2) {
            for (int lz = 1; lz <= block; lz *= 2) {
              for (int x = 0; x + lx <= mono.extent()[0]; x += lx) {
                for (int y = 0; y + ly <= mono.extent()[1]; y += ly) {
                  for (int z = 0; z + lz <= mono.extent()[2]; z += lz) {
                    const Box<3> b{{bx + x, y, bz + z}, {bx + x + lx, y + ly, bz + z + lz}};
                    ASSERT_EQ(mono.BoxFlags(b), ReferenceFaceFlags<3>(flags, b.lo, b.hi));
                    ASSERT_EQ(mono.HasMP(b), ReferenceHasMP<3>(flags, b.lo, b.hi))
                        << "trial " << trial << " box " << b.lo[0] << "," << b.lo[1] << "," << b.lo[2];
                  }
                }
              }
            }
          }
        }
      }
    }
  }
}

TEST(Monotonicity, AgreesWithTheDefinitionIn4D) {
  std::mt19937_64 rng(12);
  for (int trial = 0; trial < 20; ++trial) {
    const Grid<4> g = RandomField<4>(rng, 3, 9, 0.1);
    const BandFlags<4> flags = *ComputeBandFlags(g, Band::Of(0.0), 0, {});
    BlockMonotonicity<4> mono;
    mono.Load(flags, {0, 0, 0, 0}, 4);
    for (int s = 1; s <= 4; s *= 2) {
      for (int t = 1; t <= 4; t *= 2) {
        Box<4> b{{0, 0, 0, 0}, {s, t, s, t}};
        bool fits = true;
        for (int a = 0; a < 4; ++a) fits &= b.hi[a] <= mono.extent()[a];
        if (!fits) continue;
        EXPECT_EQ(mono.BoxFlags(b), ReferenceFaceFlags<4>(flags, b.lo, b.hi));
        EXPECT_EQ(mono.HasMP(b), ReferenceHasMP<4>(flags, b.lo, b.hi));
      }
    }
  }
}

// HasMPFlipped (word operations over the box's rows) against HasMPWith (the
// definition, edge by edge) on random boxes with random flips.
template <int D>
void ExpectFlippedMPAgreesWithTheDefinition(uint64_t seed, int trials, int64_t max_size) {
  std::mt19937_64 rng(seed);
  int with = 0, without = 0;
  for (int trial = 0; trial < trials; ++trial) {
    const Grid<D> g = RandomField<D>(rng, 3, max_size, 0.1);
    const BandFlags<D> flags = *ComputeBandFlags(g, Band::Of(0.0), 0, {});
    VertexSet flips(g.num_vertices());
    const double share = std::uniform_real_distribution<double>(0, 0.1)(rng);
    for (int64_t v = 0; v < g.num_vertices(); ++v) {
      if (std::bernoulli_distribution(share)(rng)) flips.Insert(v);
    }
    const auto plus = [&](const Coord<D>& p) {
      std::array<int64_t, D - 1> q{};
      for (int a = 1; a < D; ++a) q[a - 1] = p[a];
      return flags.lo.Get(flags.lo.RowIndex(q), p[0]) != flips.Contains(VertexId<D>(g.dims, p));
    };
    BlockMonotonicity<D> mono;
    for (int k = 0; k < 20; ++k) {
      Box<D> b;
      for (int a = 0; a < D; ++a) {
        b.lo[a] = std::uniform_int_distribution<int32_t>(0, static_cast<int32_t>(g.dims[a] - 2))(rng);
        b.hi[a] = std::uniform_int_distribution<int32_t>(b.lo[a] + 1, static_cast<int32_t>(g.dims[a] - 1))(rng);
      }
      const bool mp = HasMPWith<D>(b.lo, b.hi, plus);
      ASSERT_EQ(mono.HasMPFlipped(flags.lo, flips, b), mp) << "trial " << trial << " box " << k;
      (mp ? with : without) += 1;
    }
  }
  EXPECT_GT(with, trials);  // both answers occur often
  EXPECT_GT(without, trials);
}

TEST(Monotonicity, FlippedLabelsAgreeWithTheDefinition) {
  ExpectFlippedMPAgreesWithTheDefinition<3>(14, 100, 20);
  ExpectFlippedMPAgreesWithTheDefinition<4>(15, 40, 8);
}

TEST(Monotonicity, MPBoxWithUniformCornersIsUniformInside) {
  // docs/design.md §2.1: the fact that lets extraction skip such boxes.
  std::mt19937_64 rng(13);
  int checked = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const Grid<3> g = RandomField<3>(rng, 9, 17, 0.2);
    const BandFlags<3> flags = *ComputeBandFlags(g, Band::Of(0.0), 0, {});
    auto p = ComputePartition(g, flags, {});
    ASSERT_OK(p);
    for (const auto& b : p->boxes) {
      if (b.is_unit()) continue;
      auto label = [&](const Coord<3>& v) { return flags.lo.Get(flags.lo.RowIndex({v[1], v[2]}), v[0]); };
      const bool first = label(b.lo);
      bool uniform_corners = true;
      for (int c = 0; c < 8; ++c) uniform_corners &= label(b.corner(c)) == first;
      if (!uniform_corners) continue;
      ++checked;
      for (int32_t z = b.lo[2]; z <= b.hi[2]; ++z) {
        for (int32_t y = b.lo[1]; y <= b.hi[1]; ++y) {
          for (int32_t x = b.lo[0]; x <= b.hi[0]; ++x) ASSERT_EQ(label({x, y, z}), first);
        }
      }
    }
  }
  EXPECT_GT(checked, 100);
}

}  // namespace
}  // namespace ariso
