// The distribution of a volume's values: counts of the finite samples in
// `bins` equal-width bins over [range.min, range.max] (bin i holds values in
// [min + i w, min + (i + 1) w), the last one also max; all in bin 0 when
// min = max). NaN and infinite samples are not counted (range.non_finite
// has them). A viewer draws it under its isovalue slider, to show where the
// materials are.
//
// Time: one pass over the samples. Memory: 8 bytes per bin.
//
//   std::vector<int64_t> h = ValueHistogram(grid.samples, grid.range, 128);
#pragma once

#include <cstdint>
#include <vector>

#include "ariso/base/grid.h"

namespace ariso {

// `bins` >= 1.
std::vector<int64_t> ValueHistogram(const Samples& samples, const ValueRange& range, int bins);

}  // namespace ariso
