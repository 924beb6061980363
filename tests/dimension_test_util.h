// Typed tests over the two dimensions the library is built for: one test
// body for 3D and 4D, listed by ctest as SUITE.NAME<ariso::testing::Dimension<3>>
// and ...<ariso::testing::Dimension<4>>.
//
//   template <class T> class Extract : public ::testing::Test {};
//   TYPED_TEST_SUITE(Extract, testing::Dimensions);
//   TYPED_TEST(Extract, Works) { constexpr int D = TypeParam::kDim; ... }
#pragma once

#include <gtest/gtest.h>

namespace ariso::testing {

template <int D>
struct Dimension {
  static constexpr int kDim = D;
};
using Dimensions = ::testing::Types<Dimension<3>, Dimension<4>>;

}  // namespace ariso::testing
