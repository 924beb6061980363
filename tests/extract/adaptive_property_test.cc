// docs/design.md §2.7 on many random fields: the adaptive isosurface is crack-free,
// manifold and oriented, and without band or cleanup it has the topology of
// the full-resolution one (components and Euler characteristic per
// component). Every trial has its own seed, printed on failure; set
// ARISO_ADAPTIVE_SEED to replay one trial, ARISO_ADAPTIVE_TRIALS to change the
// count.
#include <cstdlib>
#include <random>

#include <gtest/gtest.h>

#include "adaptive_test_util.h"
#include "ariso/analysis/mesh_check.h"
#include "ariso/analysis/mesh_distance.h"
#include "ariso/extract/adaptive.h"
#include "ariso/extract/isosurface.h"
#include "dimension_test_util.h"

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
  const auto [adaptive, full] =
      ExpectFullResolutionTopology(g, {.isovalue = iso, .max_box = s.max_box, .ratio = s.ratio});
  // A move that flips a simple vertex can add simplices on these tiny noisy
  // fields (up to 1.7x of a 21-simplex mesh); the sums must shrink.
  return {adaptive, full};
}

// The isovalues a band's partition is checked at: its ends, the request's,
// a few sample values inside (where a label changes) and points between two.
template <int D>
std::vector<double> IsovaluesOfBand(const BandFlags<D>& flags, const Grid<D>& g, double iso, std::mt19937_64& rng,
                                    int samples) {
  const Band& band = flags.band;
  std::vector<double> inside;
  for (int64_t i = 0; i < g.num_vertices(); ++i) {
    const double v = flags.overlay.Value(g, i);
    if (v > band.lo && v <= band.hi) inside.push_back(v);
  }
  std::vector<double> out = {iso, band.lo, band.hi};
  for (int k = 0; k < samples && !inside.empty(); ++k) {
    const double a = inside[rng() % inside.size()], b = inside[rng() % inside.size()];
    out.push_back(a);
    out.push_back((a + b) / 2);
  }
  return out;
}

// The partition of `request` (with its band), extracted at the isovalues of
// IsovaluesOfBand: the first that gives a crack, a non-manifold or
// inconsistently oriented face, or a degenerate simplex, described; empty
// when every one is crack-free.
template <int D>
std::string FirstBrokenIsovalue(const Grid<D>& g, const IsosurfaceRequest& request, std::mt19937_64& rng,
                                int samples = 3) {
  StageSeconds seconds;
  auto flags = PrepareBand(g, *request.band, request.min_component, &seconds);
  if (!flags.ok()) return flags.status().ToString();
  auto options = PartitionOptionsOf<D>(request);
  if (!options.ok()) return options.status().ToString();
  auto elements = PreparePartition(g, *flags, *options, &seconds);
  if (!elements.ok()) return elements.status().ToString();
  for (double t : IsovaluesOfBand(*flags, g, request.isovalue, rng, samples)) {
    auto mesh = ExtractAdaptive(g, *flags, *elements, t, {}, &seconds);
    if (!mesh.ok()) return mesh.status().ToString();
    const MeshTopology topo = AnalyzeMesh(*mesh);
    if (topo.boundary_faces != 0 || topo.nonmanifold_faces != 0 || !topo.orientation_consistent ||
        topo.degenerate_simplices != 0 || topo.invalid_simplices != 0) {
      return ::testing::PrintToString(t) + ": " + ToString(topo);
    }
  }
  return "";
}

// A blob field with a random band around a random isovalue and a cleanup.
template <int D>
IsosurfaceRequest BandTrial(Trial<D>& t) {
  const double below = std::uniform_real_distribution<double>(0, 0.3)(t.rng);
  const double above = std::uniform_real_distribution<double>(0, 0.3)(t.rng);
  const int64_t cleanup = std::uniform_int_distribution<int64_t>(0, 40)(t.rng);
  return {.isovalue = t.iso,
          .band = Band{t.iso - below, t.iso + above},
          .min_component = cleanup,
          .max_box = t.s.max_box,
          .ratio = t.s.ratio};
}

template <int D>
void CheckBandCrackFree(uint64_t seed, int64_t max_size, MoveRule rule = MoveRule::kChecked) {
  Trial<D> t(seed, max_size);
  IsosurfaceRequest request = BandTrial<D>(t);
  request.move_rule = rule;
  SCOPED_TRACE(::testing::Message() << "replay with ARISO_ADAPTIVE_SEED=" << seed << " (" << D << "D, iso " << t.iso
                                    << ", band " << request.band->lo << ":" << request.band->hi << ", cleanup "
                                    << request.min_component << ", max box " << t.s.max_box << ", ratio " << t.s.ratio
                                    << ")");
  EXPECT_EQ(FirstBrokenIsovalue(t.g, request, t.rng), "");
}

// A field of the noisy-sphere kind (../shared/cases/noisy-sphere-96.nrrd):
// R - r + U(-a, a), r the distance to a random centre, on which bands merge
// the noise specks; a band of up to 4a around an isovalue near R - 2, with
// a cleanup on odd seeds.
template <int D>
void CheckNoisySphereBand(uint64_t seed, int64_t max_size) {
  std::mt19937_64 rng(seed);
  std::array<int64_t, D> dims{};
  for (auto& d : dims) d = std::uniform_int_distribution<int64_t>(6, max_size)(rng);
  std::array<double, D> centre{};
  double smallest = 1e9;
  for (int a = 0; a < D; ++a) {
    centre[a] = std::uniform_real_distribution<double>(0.3, 0.7)(rng) * static_cast<double>(dims[a] - 1);
    smallest = std::min(smallest, static_cast<double>(dims[a] - 1));
  }
  const double radius = std::uniform_real_distribution<double>(0.2, 0.45)(rng) * smallest;
  const double noise = std::uniform_real_distribution<double>(0.1, 1.0)(rng);
  const Grid<D> g = testing::NoisyDistanceField<D>(rng, dims, centre, radius, noise);
  const double iso = std::uniform_real_distribution<double>(-0.5, 0.5)(rng);
  const double width = std::uniform_real_distribution<double>(0, 4 * noise)(rng);
  const Setting s = kSettings[seed % std::size(kSettings)];
  const IsosurfaceRequest request{.isovalue = iso,
                                  .band = Band{iso - width, iso + width},
                                  .min_component = seed % 2 == 1 ? 20 : 0,
                                  .max_box = s.max_box,
                                  .ratio = s.ratio};
  SCOPED_TRACE(::testing::Message() << "replay with ARISO_ADAPTIVE_SEED=" << seed << " (" << D
                                    << "D noisy sphere, noise " << noise << ", iso " << iso << ", band +-" << width
                                    << ", cleanup " << request.min_component << ", max box " << s.max_box << ", ratio "
                                    << s.ratio << ")");
  EXPECT_EQ(FirstBrokenIsovalue(g, request, rng), "");
}

// Runs check(seed) over the seeds (ForEachSeed) and expects the adaptive
// simplices it returns, summed, below the full-resolution ones (not
// checked when replaying one seed).
template <class Check>
void ExpectFewerSimplicesInAll(uint64_t base, int trials, Check check) {
  int64_t adaptive = 0, full = 0;
  ForEachSeed(base, trials, [&](uint64_t seed) {
    const auto [a, f] = check(seed);
    adaptive += a;
    full += f;
  });
  if (std::getenv("ARISO_ADAPTIVE_SEED") == nullptr) {
    EXPECT_LT(adaptive, full);
  }
}
// The 3D and 4D pairs: seeds, trials and grid sizes per dimension.
template <class T>
class AdaptiveProperty : public ::testing::Test {};
TYPED_TEST_SUITE(AdaptiveProperty, testing::Dimensions);

TYPED_TEST(AdaptiveProperty, SameTopologyAsFullResolution) {
  constexpr int D = TypeParam::kDim;
  ExpectFewerSimplicesInAll(D == 3 ? 1000000 : 2000000, Trials(D == 3 ? 10000 : 1000),
                            [](uint64_t seed) { return CheckSameTopology<D>(seed, D == 3 ? 33 : 9); });
}
// docs/adaptive.md: two degenerate elements produced the same tetrahedron
// with opposite orientations (4 non-manifold faces) before folds cancelled.
TEST(AdaptiveProperty, RegressionFoldedTetrahedra4D) { CheckSameTopology<4>(2002669, 9); }

// --max-error E without band or cleanup is checked exactly (far_points.h):
// every vertex of either surface lies within E of the other, as `--error`
// measures it, and the topology stays the full-resolution one. E runs from
// a quarter voxel to two, over the move rules that keep the topology.
std::pair<int64_t, int64_t> CheckMaxError(uint64_t seed) {
  Trial<3> t(seed, 33);
  const double e = std::array{0.25, 0.5, 1.0, 2.0}[seed / 7 % 4];
  const MoveRule rule = seed % 3 == 0 ? MoveRule::kStrict : MoveRule::kChecked;
  SCOPED_TRACE(::testing::Message() << "replay with ARISO_ADAPTIVE_SEED=" << seed << " (iso " << t.iso << ", max box "
                                    << t.s.max_box << ", ratio " << t.s.ratio << ", max error " << e << ", rule "
                                    << static_cast<int>(rule) << ")");
  const IsosurfaceRequest request{
      .isovalue = t.iso, .max_box = t.s.max_box, .ratio = t.s.ratio, .move_rule = rule, .max_error = e};
  const auto counts = ExpectFullResolutionTopology(t.g, request);
  IsosurfaceRequest full = request;
  full.full = true;
  auto a = ExtractIsosurface(t.g, request), f = ExtractIsosurface(t.g, full);
  EXPECT_TRUE(a.ok() && f.ok());
  if (!a.ok() || !f.ok()) return counts;
  EXPECT_EQ(a->mesh.simplices.empty(), f->mesh.simplices.empty());
  if (a->mesh.simplices.empty() || f->mesh.simplices.empty()) return counts;
  auto d = CompareMeshes(f->mesh, a->mesh);
  EXPECT_TRUE(d.ok()) << d.status();
  if (!d.ok()) return counts;
  EXPECT_LE(d->to_mesh.max, e);
  EXPECT_LE(d->to_reference.max, e);
  return counts;
}
TEST(AdaptiveProperty, MaxErrorHoldsExactly3D) { ExpectFewerSimplicesInAll(9000000, Trials(1000), CheckMaxError); }

// Grids one cube thick along an axis (a 4D volume of two time steps, a 3D
// volume of two slices): every block is cut by the grid's end there, and
// boxes must still merge, with the full-resolution topology.
template <int D>
void CheckThinGrids(uint64_t base, int trials, int64_t max_size) {
  ExpectFewerSimplicesInAll(base, trials, [&](uint64_t seed) {
    std::mt19937_64 rng(seed);
    const Grid<D> g = RandomField<D>(rng, 5, max_size, 0.05, static_cast<int>(seed % D));
    const double iso = std::uniform_real_distribution<double>(-0.2, 0.2)(rng);
    SCOPED_TRACE(::testing::Message() << "replay with ARISO_ADAPTIVE_SEED=" << seed << " (" << D << "D, iso " << iso
                                      << ", thin axis " << seed % D << ")");
    return ExpectFullResolutionTopology(g, {.isovalue = iso});
  });
}
TYPED_TEST(AdaptiveProperty, ThinGridsMergeAndKeepTopology) {
  constexpr int D = TypeParam::kDim;
  CheckThinGrids<D>(D == 3 ? 5000000 : 6000000, Trials(300), D == 3 ? 40 : 14);
}

// With a band the partition serves every isovalue in it: each is checked
// at the band's ends, sample values and between them (IsovaluesOfBand).
TYPED_TEST(AdaptiveProperty, BandAndCleanupStayCrackFree) {
  constexpr int D = TypeParam::kDim;
  ForEachSeed(D == 3 ? 3000000 : 4000000, Trials(D == 3 ? 8000 : 800),
              [](uint64_t seed) { CheckBandCrackFree<D>(seed, D == 3 ? 33 : 9); });
}
TYPED_TEST(AdaptiveProperty, NoisySphereBandsStayCrackFree) {
  constexpr int D = TypeParam::kDim;
  ForEachSeed(D == 3 ? 7000000 : 8000000, Trials(D == 3 ? 2000 : 200),
              [](uint64_t seed) { CheckNoisySphereBand<D>(seed, D == 3 ? 24 : 9); });
}

// The paper's rule (every move allowed) broke these band fields, found by
// the tests above (docs/adaptive.md); the checked rule mends them.
TEST(AdaptiveProperty, RegressionPaperRuleNonManifoldWithBand) {
  for (uint64_t seed : {3000142, 3000185, 3000698}) {
    Trial<3> t(seed, 33);
    IsosurfaceRequest request = BandTrial<3>(t);
    request.move_rule = MoveRule::kPaper;
    std::mt19937_64 rng = t.rng;
    EXPECT_NE(FirstBrokenIsovalue(t.g, request, rng, 100), "")
        << "seed " << seed << " no longer breaks the paper's rule";
    CheckBandCrackFree<3>(seed, 33);
  }
}

// The paper's rule changed the topology of these fields without a band;
// the checked rule keeps it.
TEST(AdaptiveProperty, RegressionPaperRuleChangesTopology) {
  for (uint64_t seed : {1000023, 1000066, 1000619, 1000643, 1000844, 1000845}) {
    Trial<3> t(seed, 33);
    const IsosurfaceRequest paper{
        .isovalue = t.iso, .max_box = t.s.max_box, .ratio = t.s.ratio, .move_rule = MoveRule::kPaper};
    auto adaptive = ExtractIsosurface(t.g, paper);
    ASSERT_TRUE(adaptive.ok()) << adaptive.status();
    const MeshTopology a = AnalyzeMesh(adaptive->mesh), f = testing::FullTopology(t.g, t.iso);
    EXPECT_TRUE(a.components != f.components || SortedEuler(a) != SortedEuler(f)) << "seed " << seed;
    CheckSameTopology<3>(seed, 33);
  }
}

}  // namespace
}  // namespace ariso
