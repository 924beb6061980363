// The grid indexer (grid_index.h) against nested loops written out.
#include "ariso/base/grid_index.h"

#include <array>
#include <cstdint>
#include <random>
#include <vector>

#include <gtest/gtest.h>

namespace ariso {
namespace {

TEST(GridIndex, ForEachInVisitsTheBoxOnceXFastest) {
  const std::array<int32_t, 3> lo{-1, 2, 0}, hi{2, 4, 3};
  std::vector<std::array<int32_t, 3>> want, got;
  for (int32_t z = lo[2]; z < hi[2]; ++z) {
    for (int32_t y = lo[1]; y < hi[1]; ++y) {
      for (int32_t x = lo[0]; x < hi[0]; ++x) want.push_back({x, y, z});
    }
  }
  ForEachIn(lo, hi, [&](const std::array<int32_t, 3>& c) { got.push_back(c); });
  EXPECT_EQ(got, want);
}

TEST(GridIndex, ForEachInFromAxisOneWalksRows) {
  const std::array<int64_t, 4> lo{5, 0, 1, 2}, hi{9, 2, 2, 4};
  std::vector<std::array<int64_t, 4>> want, got;
  for (int64_t t = lo[3]; t < hi[3]; ++t) {
    for (int64_t z = lo[2]; z < hi[2]; ++z) {
      for (int64_t y = lo[1]; y < hi[1]; ++y) want.push_back({lo[0], y, z, t});
    }
  }
  ForEachIn<1>(lo, hi, [&](const std::array<int64_t, 4>& c) { got.push_back(c); });
  EXPECT_EQ(got, want);
}

TEST(GridIndex, ForEachInOfAnEmptyRangeVisitsNothing) {
  int calls = 0;
  ForEachIn(std::array<int, 3>{0, 0, 0}, std::array<int, 3>{3, 0, 3}, [&](const auto&) { ++calls; });
  ForEachIn(std::array<int, 2>{2, 0}, std::array<int, 2>{1, 5}, [&](const auto&) { ++calls; });
  EXPECT_EQ(calls, 0);
  ForEachIn(std::array<int, 2>{0, 0}, PastEnd(std::array<int, 2>{0, 0}), [&](const auto&) { ++calls; });
  EXPECT_EQ(calls, 1);  // [lo, hi] inclusive: one point
}

TEST(GridIndex, LinearIdsAreXFastestAndCoordsOfInvertsThem) {
  const std::array<int64_t, 4> dims{7, 3, 5, 2};
  int64_t id = 0;
  for (int64_t t = 0; t < dims[3]; ++t) {
    for (int64_t z = 0; z < dims[2]; ++z) {
      for (int64_t y = 0; y < dims[1]; ++y) {
        for (int64_t x = 0; x < dims[0]; ++x, ++id) {
          const std::array<int32_t, 4> c{static_cast<int32_t>(x), static_cast<int32_t>(y), static_cast<int32_t>(z),
                                         static_cast<int32_t>(t)};
          ASSERT_EQ(LinearId(dims, c), id);
          ASSERT_EQ(CoordsOf<int32_t>(dims, id), c);
        }
      }
    }
  }
}

TEST(GridIndex, RowCoordsOfNumbersRowsXFastestOverTheOtherAxes) {
  const std::array<int64_t, 3> dims{9, 4, 3};
  int64_t row = 0;
  for (int64_t z = 0; z < dims[2]; ++z) {
    for (int64_t y = 0; y < dims[1]; ++y, ++row) {
      EXPECT_EQ((RowCoordsOf<int64_t>(dims, row)), (std::array<int64_t, 3>{0, y, z}));
    }
  }
}

}  // namespace
}  // namespace ariso
