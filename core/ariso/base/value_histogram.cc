#include "ariso/base/value_histogram.h"

#include <algorithm>
#include <cmath>

namespace ariso {

std::vector<int64_t> ValueHistogram(const Samples& samples, const ValueRange& range, int bins) {
  std::vector<int64_t> counts(static_cast<size_t>(std::max(bins, 1)), 0);
  const double width = range.max - range.min;
  const double scale = width > 0 ? static_cast<double>(counts.size()) / width : 0.0;
  const int64_t last = static_cast<int64_t>(counts.size()) - 1;
  std::visit(
      [&](const auto& values) {
        for (const auto value : values) {
          const double v = static_cast<double>(value);
          if (!std::isfinite(v)) continue;
          const auto bin = static_cast<int64_t>((v - range.min) * scale);
          ++counts[static_cast<size_t>(std::clamp<int64_t>(bin, 0, last))];
        }
      },
      samples);
  return counts;
}

}  // namespace ariso
