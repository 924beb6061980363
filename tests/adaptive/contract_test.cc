// Hanging-vertex contraction (contract.h) on hand-made partitions.
#include "ariso/adaptive/contract.h"

#include <map>

#include <gtest/gtest.h>

namespace ariso {
namespace {

TEST(Contract, HangingVertexMovesToTheLowestCornerOfTheLargestFace) {
  // P = [0,2]^3 unsplit, beside four unit cubes at x in [2,3]: (2,1,1) is
  // inside P's facet x = 2, (2,1,0) (2,1,2) (2,0,1) (2,2,1) inside its edges.
  Partition<3> p;
  p.dims = {4, 3, 3};
  p.boxes = {Box<3>{{0, 0, 0}, {2, 2, 2}}};
  for (int y = 0; y < 2; ++y) {
    for (int z = 0; z < 2; ++z) p.boxes.push_back(Box<3>{{2, y, z}, {3, y + 1, z + 1}});
  }
  const Contraction<3> c = *ContractHangingVertices(p);
  std::map<Coord<3>, Coord<3>> moved;
  for (const auto& m : c.moves) {
    moved[m.from] = m.to;
    EXPECT_EQ(m.host, 0);
  }
  const std::map<Coord<3>, Coord<3>> expected = {{{2, 1, 1}, {2, 0, 0}},
                                                 {{2, 1, 0}, {2, 0, 0}},
                                                 {{2, 1, 2}, {2, 0, 2}},
                                                 {{2, 0, 1}, {2, 0, 0}},
                                                 {{2, 2, 1}, {2, 2, 0}}};
  EXPECT_EQ(moved, expected);
  // The unit cube [2,3]x[1,2]x[1,2] keeps its far corners and takes the moved near ones.
  const auto& e = c.elements.corners[4];
  auto linear = [](int x, int y, int z) { return int64_t{x + 4 * (y + 3 * z)}; };
  EXPECT_EQ(e[0], linear(2, 0, 0));  // (2,1,1) moved
  EXPECT_EQ(e[1], linear(3, 1, 1));
}

}  // namespace
}  // namespace ariso
