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

 private:
  std::vector<uint64_t> bits_;
};

}  // namespace ariso
