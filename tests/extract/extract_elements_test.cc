// Extraction from elements (extract_elements.h): collapsed elements.
#include "ariso/extract/extract_elements.h"

#include <gtest/gtest.h>

#include "ariso/extract/adaptive.h"
#include "test_util.h"

namespace ariso {
namespace {

TEST(ExtractElements, CollapsedElementsCarryNoSurface) {
  // One cube whose top face is contracted onto its bottom: every z-edge has
  // length 0, so its patch welds flat and is dropped, whatever the signs.
  std::vector<float> v = {1, -1, -1, -1, 1, -1, -1, -1};
  const Grid<3> g = *MakeGrid<3>({2, 2, 2}, v);
  Elements<3> e;
  e.dims = g.dims;
  e.corners.push_back({0, 1, 2, 3, 0, 1, 2, 3});
  auto mesh = ExtractElements(g, {}, e, *IndexElementEdges(g, {}, e, Band::Of(0.0)), 0.0);
  ASSERT_OK(mesh);
  EXPECT_TRUE(mesh->simplices.empty());
  // The same cube uncontracted has a patch.
  e.corners[0] = {0, 1, 2, 3, 4, 5, 6, 7};
  mesh = ExtractElements(g, {}, e, *IndexElementEdges(g, {}, e, Band::Of(0.0)), 0.0);
  ASSERT_OK(mesh);
  EXPECT_FALSE(mesh->simplices.empty());
}

}  // namespace
}  // namespace ariso
