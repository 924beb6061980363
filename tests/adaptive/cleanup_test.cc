// The topological cleanup (cleanup.h, docs/design.md §2.5).
#include "ariso/adaptive/cleanup.h"

#include <gtest/gtest.h>

#include "ariso/analysis/mesh_check.h"
#include "ariso/extract/adaptive.h"
#include "ariso/extract/isosurface.h"
#include "test_util.h"

namespace ariso {
namespace {

TEST(Cleanup, SmallComponentsOfBothSignsChangeSign) {
  // A 9^3 field at -1 with one + vertex, and a + block of 3^3 holding one - vertex.
  std::vector<float> v(9 * 9 * 9, -1.0f);
  auto at = [](int x, int y, int z) { return static_cast<size_t>(x + 9 * (y + 9 * z)); };
  v[at(1, 1, 1)] = 2.0f;
  for (int z = 4; z < 7; ++z) {
    for (int y = 4; y < 7; ++y) {
      for (int x = 4; x < 7; ++x) v[at(x, y, z)] = 3.0f;
    }
  }
  v[at(5, 5, 5)] = -5.0f;
  const Grid<3> g = *MakeGrid<3>({9, 9, 9}, v);
  auto overlay = RemoveSmallComponents(g, Band::Of(0.0), 2);
  ASSERT_OK(overlay);
  ASSERT_EQ(overlay->size(), 2u);
  EXPECT_LE(overlay->Value(g, static_cast<int64_t>(at(1, 1, 1))), 0.0);  // took its neighbours' -1
  EXPECT_GT(overlay->Value(g, static_cast<int64_t>(at(5, 5, 5))), 0.0);  // took its neighbours' 3
  EXPECT_EQ(overlay->Value(g, static_cast<int64_t>(at(4, 4, 4))), 3.0);  // untouched
  // The block's 26 + vertices survive a size of 26, not 27 (its hole then
  // joins the outside and is no component of its own).
  EXPECT_EQ(RemoveSmallComponents(g, Band::Of(0.0), 26)->size(), 2u);
  EXPECT_EQ(RemoveSmallComponents(g, Band::Of(0.0), 27)->size(), 1u + 26u);
  EXPECT_TRUE(RemoveSmallComponents(g, Band::Of(0.0), 1)->empty());
  // With the cleanup the adaptive surface has one component, not two.
  auto iso = ExtractIsosurface(g, {.isovalue = 0.0, .min_component = 2});
  ASSERT_OK(iso);
  EXPECT_EQ(AnalyzeMesh(iso->mesh).components, 1);
}

}  // namespace
}  // namespace ariso
