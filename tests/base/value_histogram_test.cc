#include "ariso/base/value_histogram.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

namespace ariso {
namespace {

TEST(ValueHistogram, EveryFiniteValueLandsInTheBinHoldingIt) {
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 50; ++trial) {
    const int bins = 1 + static_cast<int>(rng() % 40);
    std::vector<float> values(1 + rng() % 500);
    for (float& v : values) v = std::uniform_real_distribution<float>(-3, 5)(rng);
    values[rng() % values.size()] = std::numeric_limits<float>::quiet_NaN();
    values[rng() % values.size()] = std::numeric_limits<float>::infinity();
    const Samples samples = values;
    const ValueRange range = ComputeValueRange(samples);
    const std::vector<int64_t> h = ValueHistogram(samples, range, bins);
    ASSERT_EQ(h.size(), static_cast<size_t>(bins));
    // Written out: bin i holds [min + i w, min + (i + 1) w), the last also max.
    std::vector<int64_t> expected(static_cast<size_t>(bins), 0);
    const double w = (range.max - range.min) / bins;
    int64_t finite = 0;
    for (float v : values) {
      if (!std::isfinite(v)) continue;
      ++finite;
      for (int i = 0; i < bins; ++i) {
        const double lo = range.min + i * w, hi = range.min + (i + 1) * w;
        if ((v >= lo && v < hi) || (i == bins - 1 && v >= lo)) {
          ++expected[static_cast<size_t>(i)];
          break;
        }
      }
    }
    int64_t total = 0;
    for (int64_t c : h) total += c;
    EXPECT_EQ(total, finite);
    EXPECT_EQ(finite, static_cast<int64_t>(values.size()) - range.non_finite);
    // Values on a bin edge may round either way: compare with one count of slack per edge.
    int64_t off = 0;
    for (int i = 0; i < bins; ++i) off += std::abs(h[static_cast<size_t>(i)] - expected[static_cast<size_t>(i)]);
    EXPECT_LE(off, 2) << "trial " << trial;
  }
}

TEST(ValueHistogram, IntegersAndAConstantVolume) {
  const Samples bytes = std::vector<uint8_t>{0, 1, 2, 3, 255, 255};
  EXPECT_EQ(ValueHistogram(bytes, ComputeValueRange(bytes), 2), (std::vector<int64_t>{4, 2}));
  const Samples constant = std::vector<int16_t>(10, 7);
  EXPECT_EQ(ValueHistogram(constant, ComputeValueRange(constant), 4), (std::vector<int64_t>{10, 0, 0, 0}));
  const Samples nothing = std::vector<double>(3, std::nan(""));
  EXPECT_EQ(ValueHistogram(nothing, ComputeValueRange(nothing), 3), (std::vector<int64_t>{0, 0, 0}));
}

}  // namespace
}  // namespace ariso
