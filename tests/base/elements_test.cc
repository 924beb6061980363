// Elements name their corners by 32-bit vertex ids (elements.h): grids up to
// kMaxElementVertices vertices are accepted, larger ones refused.
#include "ariso/base/elements.h"

#include <gtest/gtest.h>

namespace ariso {
namespace {

TEST(Elements, CornerSlotsHoldEveryVertexOfTheLargestGridAndLargerGridsAreRefused) {
  EXPECT_EQ(kMaxElementVertices, int64_t{1} << 32);
  EXPECT_EQ(CornerSlot(kMaxElementVertices - 1), 0xFFFFFFFFu);  // the last vertex keeps its id
  EXPECT_TRUE(CheckElementGrid<3>({1625, 1625, 1625}).ok());    // 4,291,015,625 vertices
  EXPECT_TRUE(CheckElementGrid<3>({65536, 65536, 1}).ok());     // exactly 2^32
  EXPECT_TRUE(CheckElementGrid<4>({256, 256, 256, 256}).ok());
  const absl::Status larger = CheckElementGrid<3>({1626, 1626, 1626});
  EXPECT_EQ(larger.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(larger.message().find("full resolution"), std::string::npos) << larger.message();
  EXPECT_EQ(CheckElementGrid<3>({65536, 65536, 2}).code(), absl::StatusCode::kInvalidArgument);
  // Products that overflow 64 bits are refused, not wrapped.
  EXPECT_EQ(CheckElementGrid<4>({int64_t{1} << 40, int64_t{1} << 40, 2, 2}).code(), absl::StatusCode::kInvalidArgument);
  EXPECT_TRUE(CheckElementGrid<3>({0, 1 << 30, 1 << 30}).ok());  // no vertices
}

}  // namespace
}  // namespace ariso
