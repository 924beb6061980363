// Bricked extraction (bricked.h) on many random fields, with bricks of 1-3
// maximum boxes (2 to 24 cubes) so that seams are everywhere, as
// docs/design.md §2.7 states it: welded, the mesh is crack-free, manifold
// and oriented; without a band it has the full-resolution topology
// (components and Euler characteristic per component); with a band, a
// region of interest or an error bound it stays crack-free. Every trial has
// its own seed, printed on failure; ARISO_ADAPTIVE_SEED replays one,
// ARISO_ADAPTIVE_TRIALS changes the count.
#include <cmath>
#include <random>
#include <set>
#include <vector>

#include <gtest/gtest.h>

#include "adaptive_test_util.h"
#include "ariso/analysis/mesh_check.h"
#include "ariso/extract/bricked.h"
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
constexpr Setting kSettings[] = {{8, 4}, {4, 2}, {2, 4}, {4, 4}, {8, 1}};
// 4D grids are 5-9 vertices a side: boxes and bricks small enough for seams.
constexpr Setting kSettings4[] = {{2, 4}, {4, 2}, {2, 1}, {4, 4}};

// A random field and a bricked request on it; `rng` goes on for the trial's
// further draws.
template <int D>
struct Trial {
  Trial(uint64_t seed, int64_t max_size)
      : rng(seed),
        g(RandomField<D>(rng, 5, max_size, std::uniform_real_distribution<double>(0, 0.3)(rng))),
        s(D == 3 ? kSettings[seed % std::size(kSettings)] : kSettings4[seed % std::size(kSettings4)]) {
    request.isovalue = std::uniform_real_distribution<double>(-0.3, 0.3)(rng);
    request.max_box = s.max_box;
    request.ratio = s.ratio;
    request.brick = s.max_box * std::uniform_int_distribution<int>(1, D == 3 ? 3 : 1)(rng);
  }
  std::string Describe() const {
    return ::testing::PrintToString(D) + "D, iso " + ::testing::PrintToString(request.isovalue) + ", max box " +
           ::testing::PrintToString(s.max_box) + ", ratio " + ::testing::PrintToString(s.ratio) + ", brick " +
           ::testing::PrintToString(request.brick);
  }
  std::mt19937_64 rng;
  Grid<D> g;
  Setting s;
  IsosurfaceRequest request;
};

// The seam planes of a trial: coordinates (multiples of the brick) inside
// the grid on each axis.
template <int D>
bool OnSeam(const Point<D>& p, const std::array<int64_t, D>& dims, int brick) {
  for (int a = 0; a < D; ++a) {
    const double c = p[a];
    if (c > 0 && c < static_cast<double>(dims[a] - 1) && std::fmod(c, brick) == 0) return true;
  }
  return false;
}

double Sq(double x) { return x * x; }

// Whether the trial's grid has more than one brick (a seam).
template <int D>
bool HasSeams(const Trial<D>& t) {
  return !IsOneBrick<D>(t.g.dims, t.request.brick);
}

template <int D>
std::pair<int64_t, int64_t> CheckSameTopology(uint64_t seed, int64_t max_size) {
  Trial<D> t(seed, max_size);
  SCOPED_TRACE(::testing::Message() << "replay with ARISO_ADAPTIVE_SEED=" << seed << " (" << t.Describe() << ")");
  return ExpectFullResolutionTopology(t.g, t.request);
}

template <class T>
class BrickedProperty : public ::testing::Test {};
TYPED_TEST_SUITE(BrickedProperty, testing::Dimensions);

TYPED_TEST(BrickedProperty, SameTopologyAsFullResolution) {
  constexpr int D = TypeParam::kDim;
  int trials = 0, seamed = 0;
  ForEachSeed(D == 3 ? 11000000 : 12000000, Trials(D == 3 ? 1500 : 300), [&](uint64_t seed) {
    CheckSameTopology<D>(seed, D == 3 ? 33 : 9);
    ++trials;
    seamed += HasSeams(Trial<D>(seed, D == 3 ? 33 : 9));
  });
  if (trials > 20) {
    EXPECT_GT(seamed, trials * 3 / 4) << "most trials must have seams";
  }
}

// The seeds the unbricked property tests keep as counterexamples
// (adaptive_property_test.cc), bricked.
TEST(BrickedProperty, CounterexampleSeedsBricked) {
  CheckSameTopology<4>(2002669, 9);
  for (uint64_t seed : {1000023, 1000066, 1000619, 1000643, 1000844, 1000845, 3000142, 3000185, 3000698}) {
    CheckSameTopology<3>(seed, 33);
  }
}

// With a band, a region of interest or an error bound (no cleanup: refused
// on bricks), crack-free at the band's ends and inside.
template <int D>
void CheckBandRoiErrorCrackFree(uint64_t seed, int64_t max_size) {
  Trial<D> t(seed, max_size);
  IsosurfaceRequest& r = t.request;
  const double iso = r.isovalue;
  const double below = std::uniform_real_distribution<double>(0, 0.3)(t.rng);
  const double above = std::uniform_real_distribution<double>(0, 0.3)(t.rng);
  if (seed % 3 != 2) r.band = Band{iso - below, iso + above};
  if (seed % 2 == 1) {
    r.roi_lo.resize(D);
    r.roi_hi.resize(D);
    for (int a = 0; a < D; ++a) {
      const int64_t n = t.g.dims[a];
      r.roi_lo[a] = std::uniform_int_distribution<int64_t>(0, n - 2)(t.rng);
      r.roi_hi[a] = std::uniform_int_distribution<int64_t>(r.roi_lo[a] + 1, n - 1)(t.rng);
    }
  }
  if (seed % 3 == 2 && D == 3) r.max_error = std::array{0.25, 0.5, 1.0}[seed / 3 % 3];
  SCOPED_TRACE(::testing::Message() << "replay with ARISO_ADAPTIVE_SEED=" << seed << " (" << t.Describe() << ", band "
                                    << (r.band ? r.band->lo : iso) << ":" << (r.band ? r.band->hi : iso) << ", roi "
                                    << r.roi_lo.size() << ", max error " << r.max_error << ")");
  const Band band = r.band.value_or(Band::Of(iso));
  for (const double at : {band.lo, iso, band.hi, (band.lo + iso) / 2}) {
    r.isovalue = at;
    auto bricked = ExtractIsosurface(t.g, r);
    ASSERT_TRUE(bricked.ok()) << bricked.status();
    ExpectCrackFree(AnalyzeMesh(bricked->mesh));
  }
}

TYPED_TEST(BrickedProperty, BandRoiAndErrorBoundStayCrackFree) {
  constexpr int D = TypeParam::kDim;
  ForEachSeed(D == 3 ? 13000000 : 14000000, Trials(D == 3 ? 600 : 150),
              [](uint64_t seed) { CheckBandRoiErrorCrackFree<D>(seed, D == 3 ? 33 : 9); });
}

// A vertex on a seam is a vertex of the full-resolution surface (both
// bricks cut it into unit squares), and the welded mesh has one vertex there:
// as many seam vertices as the full-resolution mesh has on the seam planes.
TYPED_TEST(BrickedProperty, SeamVerticesAreTheFullResolutionOnes) {
  constexpr int D = TypeParam::kDim;
  ForEachSeed(D == 3 ? 15000000 : 16000000, Trials(D == 3 ? 200 : 50), [](uint64_t seed) {
    Trial<D> t(seed, D == 3 ? 33 : 9);
    SCOPED_TRACE(::testing::Message() << "replay with ARISO_ADAPTIVE_SEED=" << seed << " (" << t.Describe() << ")");
    auto bricked = ExtractIsosurface(t.g, t.request);
    IsosurfaceRequest full_request = t.request;
    full_request.full = true;
    full_request.brick = 0;
    auto full = ExtractIsosurface(t.g, full_request);
    ASSERT_TRUE(bricked.ok() && full.ok()) << bricked.status() << full.status();
    std::multiset<std::array<float, D>> on_full;
    for (const auto& p : full->mesh.positions) {
      if (OnSeam<D>(p, t.g.dims, t.request.brick)) on_full.insert(p);
    }
    int64_t on_bricked = 0;
    for (const auto& p : bricked->mesh.positions) {
      if (!OnSeam<D>(p, t.g.dims, t.request.brick)) continue;
      ++on_bricked;
      // Positions agree to the rounding of the brick's own coordinates.
      bool found = false;
      for (auto it = on_full.begin(); it != on_full.end() && !found; ++it) {
        float d = 0;
        for (int a = 0; a < D; ++a) d = std::max(d, std::abs((*it)[a] - p[a]));
        found = d < 1e-4f;
      }
      EXPECT_TRUE(found) << "a seam vertex at " << ::testing::PrintToString(p) << " is no full-resolution vertex";
    }
    EXPECT_EQ(on_bricked, static_cast<int64_t>(on_full.size()));
    ASSERT_TRUE(bricked->bricks.has_value());
    EXPECT_EQ(bricked->bricks->brick, t.request.brick);
  });
}

// Bricks whose samples all lie on one side of the isovalue are skipped: as
// many as a scan of the grid brick by brick counts, and the sphere in the
// others stays whole.
TEST(Bricked, SkipsTheBricksTheIsovalueDoesNotCross) {
  // A sphere of radius 10 around (12, 12, 12) in a 49^3 grid, bricks of 16:
  // only bricks near the corner hold values on both sides of 0.
  std::vector<float> v(49 * 49 * 49);
  for (int z = 0; z < 49; ++z)
    for (int y = 0; y < 49; ++y)
      for (int x = 0; x < 49; ++x)
        v[(z * 49 + y) * 49 + x] =
            static_cast<float>(10 - std::sqrt((x - 12.0) * (x - 12) + (y - 12.0) * (y - 12) + (z - 12.0) * (z - 12)));
  const Grid<3> g = *MakeGrid<3>({49, 49, 49}, std::move(v));
  int64_t crossed = 0;
  for (int bz = 0; bz < 3; ++bz)
    for (int by = 0; by < 3; ++by)
      for (int bx = 0; bx < 3; ++bx) {
        bool above = false, below = false;
        for (int z = 16 * bz; z <= 16 * bz + 16; ++z)
          for (int y = 16 * by; y <= 16 * by + 16; ++y)
            for (int x = 16 * bx; x <= 16 * bx + 16; ++x) (g.Value(g.Index({x, y, z})) > 0 ? above : below) = true;
        crossed += above && below;
      }
  auto r = ExtractIsosurface(g, {.isovalue = 0, .brick = 16});
  ASSERT_TRUE(r.ok()) << r.status();
  ASSERT_TRUE(r->bricks.has_value());
  EXPECT_EQ(r->bricks->bricks, 27);
  EXPECT_EQ(r->bricks->skipped, 27 - crossed);
  EXPECT_LT(crossed, 27);
  const MeshTopology t = AnalyzeMesh(r->mesh);
  ExpectCrackFree(t);
  EXPECT_EQ(t.components, 1);
  EXPECT_EQ(t.euler, 2);
}

TEST(Bricked, RefusesWhatBricksCannotDo) {
  std::mt19937_64 rng(7);
  const Grid<3> g = RandomField<3>(rng, 17, 17, 0.1);
  const auto code = [&](IsosurfaceRequest r) { return ExtractIsosurface(g, r).status().code(); };
  EXPECT_EQ(code({.isovalue = 0, .min_component = 20, .brick = 8}), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(code({.isovalue = 0, .full = true, .brick = 8}), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(code({.isovalue = 0, .max_box = 8, .brick = 12}), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(code({.isovalue = 0, .brick = -8}), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(code({.isovalue = 0, .min_component = 1, .brick = 8}), absl::StatusCode::kOk);  // 1: no cleanup
  // A brick larger than the grid is one brick, with no seam: the unbricked
  // mesh (ExtractBricked itself, as a volume read by region meets it).
  auto one = ExtractBricked(SourceOf(g), {.isovalue = 0, .brick = 64});
  auto whole = ExtractIsosurface(g, {.isovalue = 0});
  ASSERT_TRUE(one.ok() && whole.ok());
  EXPECT_EQ(one->mesh.simplices, whole->mesh.simplices);
  EXPECT_EQ(one->mesh.positions, whole->mesh.positions);
  EXPECT_EQ(one->bricks->seam_vertices, 0);
}

// One brick at a time or several at once (the budget), the same mesh.
TEST(Bricked, SameMeshForAnyBudget) {
  std::mt19937_64 rng(11);
  const Grid<3> g = RandomField<3>(rng, 30, 40, 0.1);
  const IsosurfaceRequest request{.isovalue = 0.05, .normals = true, .max_box = 4, .brick = 8};
  auto one = ExtractBricked(SourceOf(g), request, {.memory_bytes = 1});
  auto many = ExtractBricked(SourceOf(g), request, {.memory_bytes = int64_t{1} << 40});
  ASSERT_TRUE(one.ok() && many.ok()) << one.status() << many.status();
  EXPECT_GT(one->mesh.simplices.size(), 100u);
  EXPECT_EQ(one->mesh.simplices, many->mesh.simplices);
  EXPECT_EQ(one->mesh.positions, many->mesh.positions);
  EXPECT_EQ(one->mesh.normals, many->mesh.normals);
  EXPECT_EQ(one->bricks->seam_vertices, many->bricks->seam_vertices);
}

// A brick whose read fails fails the extraction with the brick named; a
// read of other dims is refused; a monitor that cancels stops it.
TEST(Bricked, ReadErrorsAndCancellationStopIt) {
  std::mt19937_64 rng(5);
  const Grid<3> g = RandomField<3>(rng, 33, 33, 0.1);
  const IsosurfaceRequest request{.isovalue = 0.05, .max_box = 4, .brick = 8};
  BrickSource<3> failing = SourceOf(g);
  failing.read = [&g](const std::array<int64_t, 3>& lo, const std::array<int64_t, 3>& hi,
                      const Monitor* monitor) -> absl::StatusOr<Grid<3>> {
    if (lo[0] == 8 && lo[1] == 16) return absl::DataLossError("chunk 1.2.0 is truncated");
    return SourceOf(g).read(lo, hi, monitor);
  };
  auto failed = ExtractBricked(failing, request);
  EXPECT_EQ(failed.status().code(), absl::StatusCode::kDataLoss);
  EXPECT_NE(failed.status().message().find("brick 8,16,"), std::string::npos) << failed.status();
  EXPECT_NE(failed.status().message().find("chunk 1.2.0 is truncated"), std::string::npos) << failed.status();
  BrickSource<3> wrong = SourceOf(g);
  wrong.read = [&g](const std::array<int64_t, 3>& lo, const std::array<int64_t, 3>&, const Monitor* monitor) {
    return SourceOf(g).read(lo, {lo[0] + 2, lo[1] + 2, lo[2] + 2}, monitor);
  };
  EXPECT_EQ(ExtractBricked(wrong, request).status().code(), absl::StatusCode::kInternal);
  struct Cancel : Monitor {
    bool Cancelled() const override { return true; }
  } cancel;
  EXPECT_EQ(ExtractBricked(SourceOf(g), request, {}, &cancel).status().code(), absl::StatusCode::kCancelled);
}

// Normals at seam vertices are the full-resolution ones: each brick reads a
// halo of one sample for its gradients, so its border gets central
// differences, not one-sided ones. On f = R^2 - r^2 a one-sided difference
// is off by one unit of the second derivative (1 - cos up to 2e-3 here).
TEST(Bricked, SeamNormalsAreTheFullResolutionOnes) {
  constexpr int64_t n = 33;
  std::vector<float> v(n * n * n);
  for (int64_t z = 0; z < n; ++z)
    for (int64_t y = 0; y < n; ++y)
      for (int64_t x = 0; x < n; ++x)
        v[static_cast<size_t>((z * n + y) * n + x)] =
            static_cast<float>(64 - (Sq(static_cast<double>(x) - 16.3) + Sq(static_cast<double>(y) - 15.6) +
                                     Sq(static_cast<double>(z) - 16.1)));
  const Grid<3> g = *MakeGrid<3>({n, n, n}, std::move(v));
  auto bricked = ExtractIsosurface(g, {.isovalue = 0, .normals = true, .max_box = 4, .brick = 8});
  auto full = ExtractIsosurface(g, {.isovalue = 0, .normals = true, .full = true});
  ASSERT_TRUE(bricked.ok() && full.ok());
  ASSERT_EQ(bricked->mesh.normals.size(), bricked->mesh.positions.size());
  int64_t seam = 0;
  double worst = 0;
  for (size_t i = 0; i < bricked->mesh.positions.size(); ++i) {
    const Point<3>& p = bricked->mesh.positions[i];
    if (!OnSeam<3>(p, g.dims, 8)) continue;
    ++seam;
    const Point<3>& b = bricked->mesh.normals[i];
    EXPECT_NEAR(std::sqrt(b[0] * b[0] + b[1] * b[1] + b[2] * b[2]), 1.0, 1e-5);
    for (size_t j = 0; j < full->mesh.positions.size(); ++j) {
      const Point<3>& q = full->mesh.positions[j];
      if (std::abs(q[0] - p[0]) + std::abs(q[1] - p[1]) + std::abs(q[2] - p[2]) > 1e-4f) continue;
      const Point<3>& f = full->mesh.normals[j];
      worst = std::max(worst, 1.0 - (b[0] * f[0] + b[1] * f[1] + b[2] * f[2]));
    }
  }
  EXPECT_GT(seam, 100);
  EXPECT_LT(worst, 1e-6) << "a seam normal is not the central-difference one";
}

}  // namespace
}  // namespace ariso
