// Full-resolution isosurfaces have the topology docs/design.md §2.7 requires:
// closed where they do not meet the border, every face in exactly two
// simplices, consistently oriented, with the Euler characteristic of the
// shape.
#include <random>

#include <gtest/gtest.h>

#include "ariso/analysis/mesh_check.h"
#include "ariso/base/synthetic.h"
#include "ariso/extract/isosurface.h"
#include "dimension_test_util.h"
#include "test_util.h"

namespace ariso {
namespace {

template <int D>
MeshTopology Topology(const Grid<D>& g, double iso) {
  auto result = ExtractIsosurface(g, {.isovalue = iso, .full = true});
  EXPECT_TRUE(result.ok()) << result.status();
  return AnalyzeMesh(result->mesh);
}

template <int D>
Grid<D> Synth(const std::string& spec) {
  return std::get<Grid<D>>(*ParseSyntheticSpec(spec));
}

void ExpectClosedSurface(const MeshTopology& t) {
  EXPECT_EQ(t.boundary_faces, 0);
  EXPECT_EQ(t.border_boundary_faces, 0);
  EXPECT_EQ(t.nonmanifold_faces, 0);
  EXPECT_TRUE(t.orientation_consistent);
  EXPECT_EQ(t.degenerate_simplices, 0);
}

// One closed connected surface of Euler characteristic `euler` at every
// isovalue in [lo, hi] (steps of `step`).
void ExpectShapeAtManyIsovalues(const std::string& spec, double lo, double hi, double step, int64_t euler) {
  const Grid<3> g = Synth<3>(spec);
  for (double iso = lo; iso <= hi + 1e-9; iso += step) {
    SCOPED_TRACE(::testing::Message() << spec << " at " << iso);
    const MeshTopology t = Topology(g, iso);
    ExpectClosedSurface(t);
    EXPECT_EQ(t.components, 1);
    EXPECT_EQ(t.euler, euler);
  }
}

TEST(Topology, SphereIsOneClosedSphereAtManyIsovalues) {
  ExpectShapeAtManyIsovalues("synth:sphere:41,37,45", -0.2, 0.6, 0.05, 2);
}

TEST(Topology, TorusHasEulerZeroAtManyIsovalues) { ExpectShapeAtManyIsovalues("synth:torus:64", -0.12, 0.15, 0.03, 0); }

TEST(Topology, GenusTwoHasEulerMinusTwoAtManyIsovalues) {
  ExpectShapeAtManyIsovalues("synth:genus2:96,64,64", -0.08, 0.05, 0.01, -2);
}

TEST(Topology, TangleAndMarschnerLobbAreClosed) {
  ExpectClosedSurface(Topology(Synth<3>("synth:tangle:60"), 0.0));
  const MeshTopology ml = Topology(Synth<3>("synth:marschner-lobb:41"), 0.5);
  EXPECT_EQ(ml.boundary_faces, 0);
  EXPECT_EQ(ml.nonmanifold_faces, 0);
  EXPECT_TRUE(ml.orientation_consistent);
}

TEST(Topology, GyroidMeetsTheBorderWithoutCracks) {
  const MeshTopology t = Topology(Synth<3>("synth:gyroid:50"), 0.0);
  EXPECT_EQ(t.boundary_faces, 0);
  EXPECT_GT(t.border_boundary_faces, 0);
  EXPECT_EQ(t.nonmanifold_faces, 0);
  EXPECT_TRUE(t.orientation_consistent);
}

TEST(Topology, MovingSpheresEveryTriangleInTwoTetrahedraAwayFromTheBorder) {
  const Grid<4> g = Synth<4>("synth:moving-spheres:40,36,36,24");
  for (double iso : {0.3, 0.5, 0.7}) {
    SCOPED_TRACE(iso);
    const MeshTopology t = Topology(g, iso);
    EXPECT_GT(t.simplices, 10000);
    EXPECT_EQ(t.boundary_faces, 0);
    EXPECT_GT(t.border_boundary_faces, 0);  // the first and last time steps cut it
    EXPECT_EQ(t.nonmanifold_faces, 0);
    EXPECT_TRUE(t.orientation_consistent);
    EXPECT_EQ(t.degenerate_simplices, 0);
    // Two balls in time whose tracks merge into one: a single component.
    EXPECT_EQ(t.components, 1);
  }
}

// Random smooth-plus-noise fields whose border is forced to `-`: every
// surface is closed, so all of §2.7 applies, and each component of a closed
// surface has even Euler characteristic (2 - 2g); a closed 3-manifold has 0.
template <int D>
void CheckRandomClosed(int trials, int64_t max_size, uint64_t seed) {
  std::mt19937_64 rng(seed);
  for (int trial = 0; trial < trials; ++trial) {
    std::array<int64_t, D> dims{};
    for (auto& d : dims) d = std::uniform_int_distribution<int64_t>(3, max_size)(rng);
    int64_t n = 1;
    for (auto d : dims) n *= d;
    std::vector<float> v(static_cast<size_t>(n));
    std::normal_distribution<float> noise(0, 1);
    for (auto& x : v) x = noise(rng);
    // Smooth a little so surfaces have some size, then clamp the border.
    const Grid<D> raw = *MakeGrid<D>(dims, v);
    const auto stride = raw.strides();
    std::vector<float> smooth(v.size());
    for (int64_t i = 0; i < n; ++i) {
      int64_t rest = i;
      bool border = false;
      double sum = v[static_cast<size_t>(i)];
      int count = 1;
      for (int a = 0; a < D; ++a) {
        const int64_t p = rest % dims[a];
        rest /= dims[a];
        border |= p == 0 || p == dims[a] - 1;
        if (p > 0) sum += v[static_cast<size_t>(i - stride[a])], ++count;
        if (p + 1 < dims[a]) sum += v[static_cast<size_t>(i + stride[a])], ++count;
      }
      smooth[static_cast<size_t>(i)] = border ? -100.0f : static_cast<float>(sum / count);
    }
    const Grid<D> g = *MakeGrid<D>(dims, std::move(smooth));
    const double iso = std::uniform_real_distribution<double>(-0.3, 0.3)(rng);
    SCOPED_TRACE(::testing::Message() << D << "D trial " << trial << " seed " << seed);
    const MeshTopology t = Topology(g, iso);
    ExpectClosedSurface(t);
    for (int64_t e : t.euler_per_component) {
      if (D == 3) {
        EXPECT_EQ(e % 2, 0);
        EXPECT_LE(e, 2);
      } else {
        EXPECT_EQ(e, 0);
      }
    }
    if (::testing::Test::HasFailure()) return;
  }
}

template <class T>
class RandomTopology : public ::testing::Test {};
TYPED_TEST_SUITE(RandomTopology, testing::Dimensions);
TYPED_TEST(RandomTopology, FieldsGiveClosedOrientedManifolds) {
  constexpr int D = TypeParam::kDim;
  CheckRandomClosed<D>(D == 3 ? 400 : 150, D == 3 ? 20 : 9, D == 3 ? 31 : 32);
}

}  // namespace
}  // namespace ariso
