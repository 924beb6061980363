// The preprocessing split (preprocess_split.h) on a hand-made partition.
#include "ariso/adaptive/preprocess_split.h"

#include <gtest/gtest.h>

#include "ariso/adaptive/contract.h"
#include "partition_test_util.h"

namespace ariso {
namespace {

using testing::WithUnitCubes;

TEST(PreprocessSplit, SplitsEdgesHoldingANeighboursVertex) {
  // P = [0,2]^3 with unit cubes on its x = 2 side: their vertices sit at the
  // midpoints of P's edges along y and z, none along x.
  const Partition<3> p = WithUnitCubes<3>({4, 3, 3}, {Box<3>{{0, 0, 0}, {2, 2, 2}}});
  const SplitPartition<3> split = PreprocessSplit(p);
  int pieces_of_p = 0;
  for (size_t i = 0; i < split.pieces.boxes.size(); ++i) {
    if (split.parent[i] != 0) continue;
    ++pieces_of_p;
    const Box<3>& b = split.pieces.boxes[i];
    EXPECT_EQ(b.size(0), 2);
    EXPECT_EQ(b.size(1), 1);
    EXPECT_EQ(b.size(2), 1);
  }
  EXPECT_EQ(pieces_of_p, 4);
  // Afterwards no original vertex hangs: nothing moves.
  EXPECT_TRUE(ContractHangingVertices(split.pieces)->moves.empty());
}

}  // namespace
}  // namespace ariso
