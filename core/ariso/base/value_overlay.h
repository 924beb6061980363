// A sparse overlay of replaced sample values on an unchanged grid: what the
// topological cleanup (cleanup.h) produces and every later step reads
// through. Cost: 16 bytes per replaced vertex; nothing for the others.
//
//   const ValueOverlay overlay = ...;
//   double v = overlay.Value(grid, i);   // the replaced value, or the sample
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

#include "ariso/base/grid.h"

namespace ariso {

struct ValueOverlay {
  std::vector<int64_t> index;  // sorted linear vertex indices
  std::vector<double> value;   // value[k] replaces the sample at index[k]

  bool empty() const { return index.empty(); }
  size_t size() const { return index.size(); }
  size_t memory_bytes() const { return index.size() * (sizeof(int64_t) + sizeof(double)); }

  // The replacement for vertex i, or nullptr.
  const double* Find(int64_t i) const {
    const auto it = std::lower_bound(index.begin(), index.end(), i);
    return it != index.end() && *it == i ? &value[static_cast<size_t>(it - index.begin())] : nullptr;
  }
  // The value of vertex i over `samples` (a grid's typed vector, for hot
  // loops) or over a grid.
  template <class T>
  double Value(const std::vector<T>& samples, int64_t i) const {
    if (!empty()) {
      if (const double* v = Find(i)) return *v;
    }
    return static_cast<double>(samples[static_cast<size_t>(i)]);
  }
  template <int D>
  double Value(const Grid<D>& grid, int64_t i) const {
    return grid.Visit([&](const auto& samples) { return Value(samples, i); });
  }
};

}  // namespace ariso
