// Interval volumes (interval_volume.h) of a distance field: the shell between
// two radii has the analytic volume, a closed two-sphere boundary, and
// tetrahedra that do not overlap; slices between the layers morph.
#include "ariso/fourd/interval_volume.h"

#include <cmath>
#include <numbers>
#include <random>

#include <gtest/gtest.h>

#include "adaptive_test_util.h"
#include "ariso/analysis/mesh_check.h"
#include "ariso/analysis/mesh_distance.h"
#include "ariso/extract/isosurface.h"
#include "ariso/fourd/slice.h"
#include "interval_test_util.h"
#include "test_util.h"

namespace ariso {
namespace {

using testing::DistanceField;
using testing::ExpectCrackFree;
using testing::ExtractInterval;
using testing::ForEachSeed;
using testing::NegativeTetrahedra;
using testing::RandomField;
using testing::Trials;

// For random points of the box [0, n-1]^3 (index units): how many
// tetrahedra (projected to x, y, z) contain each, and with the orientations'
// signs, the degree of the projection there. Buckets tetrahedra by the unit
// cells their bounds meet, then tests barycentric coordinates.
struct Cover {
  int count = 0, degree = 0;
};
std::vector<Cover> Coverage(const Mesh<4>& m, int64_t n, int samples, uint64_t seed) {
  const int64_t cells = n - 1;
  std::vector<std::vector<uint32_t>> bucket(static_cast<size_t>(cells * cells * cells));
  for (size_t t = 0; t < m.simplices.size(); ++t) {
    int64_t lo[3], hi[3];
    for (int a = 0; a < 3; ++a) {
      float mn = m.positions[m.simplices[t][0]][a], mx = mn;
      for (int c = 1; c < 4; ++c) {
        mn = std::min(mn, m.positions[m.simplices[t][c]][a]);
        mx = std::max(mx, m.positions[m.simplices[t][c]][a]);
      }
      lo[a] = std::clamp<int64_t>(static_cast<int64_t>(std::floor(mn)), 0, cells - 1);
      hi[a] = std::clamp<int64_t>(static_cast<int64_t>(std::floor(mx)), 0, cells - 1);
    }
    for (int64_t z = lo[2]; z <= hi[2]; ++z)
      for (int64_t y = lo[1]; y <= hi[1]; ++y)
        for (int64_t x = lo[0]; x <= hi[0]; ++x)
          bucket[static_cast<size_t>((z * cells + y) * cells + x)].push_back(static_cast<uint32_t>(t));
  }
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, static_cast<double>(cells));
  std::vector<Cover> count(static_cast<size_t>(samples));
  for (int s = 0; s < samples; ++s) {
    const double p[3] = {u(rng), u(rng), u(rng)};
    const auto cell = [&](int a) { return std::min<int64_t>(static_cast<int64_t>(p[a]), cells - 1); };
    for (uint32_t t : bucket[static_cast<size_t>((cell(2) * cells + cell(1)) * cells + cell(0))]) {
      // Barycentric coordinates by Cramer's rule on the (x, y, z) parts.
      const auto& a = m.positions[m.simplices[t][0]];
      double e[3][3], r[3];
      for (int c = 0; c < 3; ++c) {
        for (int k = 0; k < 3; ++k) e[k][c] = static_cast<double>(m.positions[m.simplices[t][c + 1]][k]) - a[k];
        r[c] = p[c] - a[c];
      }
      auto det = [](const double x[3][3]) {
        return x[0][0] * (x[1][1] * x[2][2] - x[1][2] * x[2][1]) - x[0][1] * (x[1][0] * x[2][2] - x[1][2] * x[2][0]) +
               x[0][2] * (x[1][0] * x[2][1] - x[1][1] * x[2][0]);
      };
      const double d = det(e);
      if (d == 0) continue;
      double b[4], rest = 1;
      bool inside = true;
      for (int c = 0; c < 3; ++c) {
        double x[3][3];
        for (int k = 0; k < 3; ++k)
          for (int l = 0; l < 3; ++l) x[k][l] = l == c ? r[k] : e[k][l];
        b[c] = det(x) / d;
        rest -= b[c];
        inside = inside && b[c] > 0;
      }
      b[3] = rest;
      if (inside && b[3] > 0) {
        ++count[static_cast<size_t>(s)].count;
        count[static_cast<size_t>(s)].degree += d > 0 ? 1 : -1;
      }
    }
  }
  return count;
}

TEST(IntervalVolume, ShellBetweenTwoRadii) {
  constexpr int64_t n = 40;
  constexpr double spacing = 0.5, r1 = 4.0, r2 = 8.5;  // world units
  const Grid<3> g = DistanceField(n, spacing);
  const double exact = 4.0 / 3.0 * std::numbers::pi * (r2 * r2 * r2 - r1 * r1 * r1);
  for (const bool full : {true, false}) {
    SCOPED_TRACE(full ? "full resolution" : "adaptive");
    const Mesh<4> iv = ExtractInterval(g, {r1, r2}, {.isovalue = 0, .full = full});
    EXPECT_EQ(NegativeTetrahedra(iv), 0);
    const double volume = TetrahedraVolume(iv);
    EXPECT_NEAR(volume, exact, 0.02 * exact);
    const MeshTopology skin = AnalyzeMesh(BoundarySurface(iv));
    EXPECT_TRUE(skin.IsClosedManifold()) << ToString(skin);
    EXPECT_EQ(skin.components, 2);
    EXPECT_EQ(SortedEuler(skin), (std::vector<int64_t>{2, 2}));
    // No overlaps: sample points lie in at most one tetrahedron, and the
    // share inside any is the summed volume's share of the box.
    constexpr int kSamples = 60000;
    const std::vector<Cover> cover = Coverage(iv, n, kSamples, 11);
    int inside = 0;
    for (const Cover& c : cover) {
      ASSERT_LE(c.count, 1) << "overlapping tetrahedra";
      inside += c.count;
    }
    const double box = std::pow((n - 1) * spacing, 3);
    const double share = volume / box;
    const double sigma = std::sqrt(share * (1 - share) / kSamples);
    EXPECT_NEAR(static_cast<double>(inside) / kSamples, share, 5 * sigma);
  }
}

TEST(IntervalVolume, LayersAddUp) {
  // Full resolution: the lift to s1 < s2 < s3 holds the cells of the lifts to
  // (s1, s2) and (s2, s3), so the volumes add.
  const Grid<3> g = DistanceField(24, 1.0);
  const auto volume = [&](const std::vector<double>& s) {
    return TetrahedraVolume(ExtractInterval(g, s, {.isovalue = 0, .full = true}));
  };
  const double a = volume({3, 6}), b = volume({6, 9.5}), all = volume({3, 6, 9.5});
  EXPECT_NEAR(all, a + b, 1e-9 * all);
  EXPECT_GT(a, 0);
  EXPECT_GT(b, 0);
}

TEST(IntervalVolume, SlicesMorphBetweenTheIsosurfaces) {
  const Grid<3> g = DistanceField(24, 1.0);
  const std::vector<double> s = {3, 6, 9.5};
  for (const bool full : {true, false}) {
    SCOPED_TRACE(full ? "full resolution" : "adaptive");
    const Mesh<4> iv = ExtractInterval(g, s, {.isovalue = 0, .full = full});
    for (size_t j = 0; j < s.size(); ++j) {
      // At layer j: the isosurface f = s_j.
      auto at = SliceAtTime(iv, static_cast<double>(j));
      ASSERT_TRUE(at.ok()) << at.status();
      auto surface = ExtractIsosurface(g, {.isovalue = s[j], .full = true});
      ASSERT_TRUE(surface.ok());
      const MeshTopology t = AnalyzeMesh(*at);
      EXPECT_TRUE(t.IsClosedManifold()) << ToString(t);
      EXPECT_EQ(SortedEuler(t), SortedEuler(AnalyzeMesh(surface->mesh)));
      auto d = CompareMeshes(surface->mesh, *at);
      ASSERT_TRUE(d.ok());
      // Adaptive: a move may give a hanging vertex its target's sign where
      // that keeps the topology (conform.h), which shifts the surface by up
      // to a voxel and a half here.
      EXPECT_LE(d->to_reference.max, full ? 1e-5 : 1.5);
    }
    // Between layers: a sphere of a radius in between.
    auto mid = SliceAtTime(iv, 0.5);
    ASSERT_TRUE(mid.ok());
    const MeshTopology t = AnalyzeMesh(*mid);
    EXPECT_TRUE(t.IsClosedManifold()) << ToString(t);
    double r = 0;
    for (const auto& p : mid->positions) r += std::hypot(p[0] - 11.5, p[1] - 11.5, p[2] - 11.5);
    r /= static_cast<double>(mid->positions.size());
    EXPECT_GT(r, s[0] + 0.5);
    EXPECT_LT(r, s[1] - 0.5);
  }
}

TEST(IntervalVolume, RandomFieldsGiveClosedBoundaries) {
  ForEachSeed(7200000, Trials(300), [](uint64_t seed) {
    std::mt19937_64 rng(seed);
    const Grid<3> g = RandomField<3>(rng, 5, 16, 0.05);
    const double lo = std::uniform_real_distribution<double>(-0.3, 0.1)(rng);
    const double hi = lo + std::uniform_real_distribution<double>(0.05, 0.3)(rng);
    const bool full = seed % 2 == 0;
    SCOPED_TRACE(::testing::Message() << "replay with ARISO_ADAPTIVE_SEED=" << seed << " (" << lo << ":" << hi
                                      << (full ? ", full" : ", adaptive") << ")");
    const Mesh<4> iv = ExtractInterval(g, {lo, hi}, {.isovalue = 0, .full = full});
    ExpectCrackFree(AnalyzeMesh(iv));
    // The table patches follow the graph up to rare folds: a few
    // tetrahedra project negatively, over places that two positive ones
    // cover, so the projection still has degree 1 inside and 0 outside.
    EXPECT_LE(NegativeTetrahedra(iv), static_cast<int64_t>(iv.simplices.size()) / 100);
    for (const Cover& c : Coverage(iv, *std::min_element(g.dims.begin(), g.dims.end()), 3000, seed)) {
      ASSERT_TRUE(c.degree == 0 || c.degree == 1) << c.degree << " (" << c.count << " tetrahedra)";
    }
    const MeshTopology skin = AnalyzeMesh(BoundarySurface(iv));
    // Closed, caps on the grid border included.
    EXPECT_EQ(skin.boundary_faces + skin.border_boundary_faces, 0);
    EXPECT_TRUE(skin.orientation_consistent);
    EXPECT_GE(TetrahedraVolume(iv), 0);
  });
}

TEST(IntervalVolume, RefusesBadIsovalues) {
  const Grid<3> g = DistanceField(8, 1.0);
  EXPECT_EQ(LiftToLayers(g, {1}).status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(LiftToLayers(g, {2, 1}).status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(LiftToLayers(g, {1, 1}).status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(LiftToLayers(g, {1, std::nan("")}).status().code(), absl::StatusCode::kInvalidArgument);
  auto lift = LiftToLayers(g, {1, 2, 4});
  ASSERT_TRUE(lift.ok());
  EXPECT_EQ(lift->dims, (std::array<int64_t, 4>{8, 8, 8, 3}));
  EXPECT_DOUBLE_EQ(lift->Value(lift->Index({1, 2, 3, 2})), g.Value(g.Index({1, 2, 3})) - 4);
}

}  // namespace
}  // namespace ariso
