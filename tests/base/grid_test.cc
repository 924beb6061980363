#include "ariso/base/grid.h"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "test_util.h"

namespace ariso {
namespace {

TEST(Grid, IndexIsXFastest) {
  auto g = MakeGrid<3>({4, 3, 2}, std::vector<uint16_t>(24, 0));
  ASSERT_OK(g);
  EXPECT_EQ(g->Index({1, 0, 0}), 1);
  EXPECT_EQ(g->Index({0, 1, 0}), 4);
  EXPECT_EQ(g->Index({0, 0, 1}), 12);
  EXPECT_EQ(g->strides(), (std::array<int64_t, 3>{1, 4, 12}));
  EXPECT_EQ(g->sample_bytes(), 48u);
  EXPECT_EQ(g->type(), ScalarType::kUint16);
}

TEST(Grid, RejectsWrongSampleCount) {
  auto g = MakeGrid<4>({2, 2, 2, 2}, std::vector<float>(15));
  EXPECT_EQ(g.status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(Grid, RejectsOverflowingDims) {
  const int64_t big = int64_t{1} << 40;
  auto g = MakeGrid<3>({big, big, big}, std::vector<uint8_t>(1));
  EXPECT_EQ(g.status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(Grid, ValueRangeSkipsNonFinite) {
  std::vector<float> v(8, 1.0f);
  v[2] = std::numeric_limits<float>::quiet_NaN();
  v[3] = -5.0f;
  v[5] = std::numeric_limits<float>::infinity();
  auto g = MakeGrid<3>({2, 2, 2}, v);
  ASSERT_OK(g);
  EXPECT_EQ(g->range.min, -5.0);
  EXPECT_EQ(g->range.max, 1.0);
  EXPECT_EQ(g->range.non_finite, 2);
}

TEST(Grid, NonFiniteSpacingBecomesOne) {
  auto g = MakeGrid<3>({1, 1, 1}, std::vector<int8_t>{-3}, {std::nan(""), 2.0, 0.0});
  ASSERT_OK(g);
  EXPECT_EQ(g->spacing, (std::array<double, 3>{1.0, 2.0, 1.0}));
  EXPECT_EQ(g->Value(0), -3.0);
}

}  // namespace
}  // namespace ariso
