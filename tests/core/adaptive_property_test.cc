// DESIGN.md §2.7 on many random fields: the adaptive isosurface is crack-free,
// manifold and oriented, and without band or cleanup it has the topology of
// the full-resolution one (components and Euler characteristic per
// component). Every trial has its own seed, printed on failure; set
// ARISO_ADAPTIVE_SEED to replay one trial, ARISO_ADAPTIVE_TRIALS to change the
// count.
#include <cstdlib>
#include <random>

#include <gtest/gtest.h>

#include "adaptive_test_util.h"
#include "ariso/isosurface.h"
#include "ariso/mesh_check.h"

namespace ariso {
namespace {

using testing::ExpectCrackFree;
using testing::ExpectFullResolutionTopology;
using testing::ForEachSeed;
using testing::RandomField;
using testing::Trials;

struct Setting {
  int max_box, ratio;
};
constexpr Setting kSettings[] = {{8, 4}, {4, 2}, {8, 1}, {16, 8}, {2, 4}};

// The field, isovalue and partition setting of one trial; `rng` goes on for
// the trial's further draws.
template <int D>
struct Trial {
  Trial(uint64_t seed, int64_t max_size)
      : rng(seed),
        g(RandomField<D>(rng, 5, max_size, std::uniform_real_distribution<double>(0, 0.3)(rng))),
        s(kSettings[seed % std::size(kSettings)]),
        iso(std::uniform_real_distribution<double>(-0.3, 0.3)(rng)) {}
  std::mt19937_64 rng;
  Grid<D> g;
  Setting s;
  double iso;
};

template <int D>
std::pair<int64_t, int64_t> CheckSameTopology(uint64_t seed, int64_t max_size) {
  Trial<D> t(seed, max_size);
  const Grid<D>& g = t.g;
  const Setting& s = t.s;
  const double iso = t.iso;
  SCOPED_TRACE(::testing::Message() << "replay with ARISO_ADAPTIVE_SEED=" << seed << " (" << D << "D, iso " << iso
                                    << ", max box " << s.max_box << ", ratio " << s.ratio << ")");
  const auto [adaptive, full] = ExpectFullResolutionTopology(g, {.isovalue = iso, .max_box = s.max_box, .ratio = s.ratio});
  // A move that flips a simple vertex can add a few simplices on these tiny
  // noisy fields (at most 20 % on 12,000 of them); the sums must shrink.
  EXPECT_LE(adaptive, full + full / 4 + 4);
  return {adaptive, full};
}

template <int D>
void CheckBandCrackFree(uint64_t seed, int64_t max_size) {
  Trial<D> t(seed, max_size);
  const Grid<D>& g = t.g;
  const Setting& s = t.s;
  const double iso = t.iso;
  std::mt19937_64& rng = t.rng;
  const double below = std::uniform_real_distribution<double>(0, 0.3)(rng);
  const double above = std::uniform_real_distribution<double>(0, 0.3)(rng);
  const int64_t cleanup = std::uniform_int_distribution<int64_t>(0, 40)(rng);
  SCOPED_TRACE(::testing::Message() << "replay with ARISO_ADAPTIVE_SEED=" << seed << " (" << D << "D, iso " << iso
                                    << ", band " << iso - below << ":" << iso + above << ", cleanup " << cleanup
                                    << ", max box " << s.max_box << ", ratio " << s.ratio << ")");
  IsosurfaceRequest request{.isovalue = iso,
                            .band = Band{iso - below, iso + above},
                            .min_component = cleanup,
                            .max_box = s.max_box,
                            .ratio = s.ratio};
  auto adaptive = ExtractIsosurface(g, request);
  ASSERT_TRUE(adaptive.ok()) << adaptive.status();
  ExpectCrackFree(AnalyzeMesh(adaptive->mesh));
}

template <int D>
void CheckSameTopologyOnMany(uint64_t base, int trials, int64_t max_size) {
  int64_t adaptive = 0, full = 0;
  ForEachSeed(base, trials, [&](uint64_t seed) {
    const auto [a, f] = CheckSameTopology<D>(seed, max_size);
    adaptive += a;
    full += f;
  });
  EXPECT_LT(adaptive, full);
}
TEST(AdaptiveProperty, SameTopologyAsFullResolution3D) { CheckSameTopologyOnMany<3>(1000000, Trials(10000), 33); }
TEST(AdaptiveProperty, SameTopologyAsFullResolution4D) { CheckSameTopologyOnMany<4>(2000000, Trials(1000), 9); }
// docs/adaptive.md: two degenerate elements produced the same tetrahedron
// with opposite orientations (4 non-manifold faces) before folds cancelled.
TEST(AdaptiveProperty, RegressionFoldedTetrahedra4D) { CheckSameTopology<4>(2002669, 9); }

// Grids one cube thick along an axis (a 4D volume of two time steps, a 3D
// volume of two slices): every block is cut by the grid's end there, and
// boxes must still merge, with the full-resolution topology.
template <int D>
void CheckThinGrids(uint64_t base, int trials, int64_t max_size) {
  int64_t adaptive_simplices = 0, full_simplices = 0;
  ForEachSeed(base, trials, [&](uint64_t seed) {
    std::mt19937_64 rng(seed);
    const Grid<D> g = RandomField<D>(rng, 5, max_size, 0.05, static_cast<int>(seed % D));
    const double iso = std::uniform_real_distribution<double>(-0.2, 0.2)(rng);
    SCOPED_TRACE(::testing::Message() << "replay with ARISO_ADAPTIVE_SEED=" << seed << " (" << D << "D, iso " << iso
                                      << ", thin axis " << seed % D << ")");
    const auto [adaptive, full] = ExpectFullResolutionTopology(g, {.isovalue = iso});
    adaptive_simplices += adaptive;
    full_simplices += full;
  });
  if (std::getenv("ARISO_ADAPTIVE_SEED") == nullptr) {
    EXPECT_LT(adaptive_simplices, full_simplices);
  }
}
TEST(AdaptiveProperty, ThinGridsMergeAndKeepTopology3D) { CheckThinGrids<3>(5000000, Trials(300), 40); }
TEST(AdaptiveProperty, ThinGridsMergeAndKeepTopology4D) { CheckThinGrids<4>(6000000, Trials(300), 14); }

TEST(AdaptiveProperty, BandAndCleanupStayCrackFree3D) {
  ForEachSeed(3000000, Trials(2000), [](uint64_t seed) { CheckBandCrackFree<3>(seed, 33); });
}
TEST(AdaptiveProperty, BandAndCleanupStayCrackFree4D) {
  ForEachSeed(4000000, Trials(300), [](uint64_t seed) { CheckBandCrackFree<4>(seed, 9); });
}

}  // namespace
}  // namespace ariso
