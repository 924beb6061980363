// A set of grid vertices by linear id: a bit per vertex of the grid
// (vertices / 8 bytes), for the conforming steps that mark moved vertices.
//
//   VertexSet moved(grid.num_vertices());
//   moved.Insert(v);
//   if (moved.Contains(v)) { ... }
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace ariso {

class VertexSet {
 public:
  explicit VertexSet(int64_t vertices) : bits_(static_cast<size_t>(vertices / 64 + 1), 0) {}
  void Insert(int64_t v) { bits_[static_cast<size_t>(v >> 6)] |= uint64_t{1} << (v & 63); }
  void Erase(int64_t v) { bits_[static_cast<size_t>(v >> 6)] &= ~(uint64_t{1} << (v & 63)); }
  bool Contains(int64_t v) const { return (bits_[static_cast<size_t>(v >> 6)] >> (v & 63) & 1) != 0; }
  // Bit k: whether vertex first + k is in the set, for k < 64 (0 past the grid).
  uint64_t Bits64(int64_t first) const {
    const auto w = static_cast<size_t>(first >> 6);
    const int off = static_cast<int>(first & 63);
    uint64_t x = bits_[w] >> off;
    if (off != 0 && w + 1 < bits_.size()) x |= bits_[w + 1] << (64 - off);
    return x;
  }

 private:
  std::vector<uint64_t> bits_;
};

}  // namespace ariso
