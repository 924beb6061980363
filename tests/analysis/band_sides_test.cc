// CheckBandSides (band_sides.h) on a distance field, where the right answer
// is known: a sphere of radius 12, f = 12 - r.
#include <cmath>

#include <gtest/gtest.h>

#include "ariso/analysis/band_sides.h"
#include "ariso/extract/isosurface.h"

namespace ariso {
namespace {

Grid<3> Sphere() {
  const int64_t n = 32;
  std::vector<float> v(static_cast<size_t>(n * n * n));
  for (int64_t z = 0; z < n; ++z) {
    for (int64_t y = 0; y < n; ++y) {
      for (int64_t x = 0; x < n; ++x) {
        const double dx = static_cast<double>(x) - 15.3, dy = static_cast<double>(y) - 16.1,
                     dz = static_cast<double>(z) - 15.7;
        const double r = std::sqrt(dx * dx + dy * dy + dz * dz);
        v[static_cast<size_t>(x + n * (y + n * z))] = static_cast<float>(12 - r);
      }
    }
  }
  return *MakeGrid<3>({n, n, n}, std::move(v));
}

Mesh<3> Surface(const Grid<3>& g, double iso) { return ExtractIsosurface(g, {.isovalue = iso, .full = true})->mesh; }

TEST(BandSides, TheFullResolutionSurfaceHasEveryVertexOnItsSide) {
  const Grid<3> g = Sphere();
  const Mesh<3> full = Surface(g, 0);
  auto sides = CheckBandSides(g, {}, Band{-1, 1}, 0, full, full);
  ASSERT_TRUE(sides.ok()) << sides.status();
  EXPECT_GT(sides->vertices, 25000);
  EXPECT_EQ(sides->wrong, 0);
}

TEST(BandSides, ASurfacePastTheBandPutsTheShellBetweenOnTheWrongSide) {
  const Grid<3> g = Sphere();
  const Mesh<3> full = Surface(g, 0);
  // The surface at 3 leaves out the vertices with 1 < f <= 3, which the
  // band [-1, 1] says are inside; those with f > 1 + a bit are farther than
  // a voxel from the surface at 0 (f is the distance to it).
  int64_t shell = 0, far = 0;
  for (int64_t i = 0; i < g.num_vertices(); ++i) {
    const double f = g.Value(i);
    shell += f > 1 && f <= 3;
    far += f > 1.1 && f <= 2.9;
  }
  auto sides = CheckBandSides(g, {}, Band{-1, 1}, 0, Surface(g, 3), full);
  ASSERT_TRUE(sides.ok()) << sides.status();
  EXPECT_NEAR(static_cast<double>(sides->wrong), static_cast<double>(shell), 0.02 * static_cast<double>(shell));
  EXPECT_GE(sides->wrong_far, far);
  EXPECT_LE(sides->wrong_far, sides->wrong);
  EXPECT_NEAR(sides->max_wrong_distance, 3, 0.2);
  // And one that bulges out past -1 puts the outside shell inside.
  auto out = CheckBandSides(g, {}, Band{-1, 1}, 0, Surface(g, -2.5), full);
  ASSERT_TRUE(out.ok());
  EXPECT_GT(out->wrong_far, 1000);
}

}  // namespace
}  // namespace ariso
