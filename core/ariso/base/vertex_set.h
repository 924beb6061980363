// A set of grid vertices by linear id: a bit per vertex of the grid
// (vertices / 8 bytes), for the conforming steps that mark moved vertices;
// with Index(), each one's rank in the set (for arrays sorted by vertex).
//
//   VertexSet moved(grid.num_vertices());
//   moved.Insert(v);
//   if (moved.Contains(v)) { ... }
#pragma once

#include <bit>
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
  // How many vertices of the set are below v, after Index() (which must be
  // called again once the set changed): 4 more bytes per 64 grid vertices.
  void Index() {
    below_.resize(bits_.size());
    uint32_t n = 0;
    for (size_t w = 0; w < bits_.size(); ++w) {
      below_[w] = n;
      n += static_cast<uint32_t>(std::popcount(bits_[w]));
    }
  }
  int64_t Rank(int64_t v) const {
    const auto w = static_cast<size_t>(v >> 6);
    return below_[w] + std::popcount(bits_[w] & ((uint64_t{1} << (v & 63)) - 1));
  }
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
  std::vector<uint32_t> below_;  // per word: the set's vertices in the words before it
};

}  // namespace ariso
