// A set of grid vertices by linear id: a bit per vertex of the grid
// (vertices / 8 bytes), for the conforming steps that mark moved vertices;
// with Index(), each one's rank in the set (for arrays sorted by vertex).
//
//   VertexSet moved(grid.num_vertices());
//   moved.Insert(v);
//   if (moved.Contains(v)) { ... }
//
// And a set that threads fill at once, taken back sorted and emptied
// (SharedVertexSet): the sorted union of vertex lists without sorting them.
#pragma once

#include <atomic>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <numeric>
#include <vector>

#include <tbb/parallel_for.h>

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

// Insert is safe from several threads at once; the others are not (Take
// once they are done). A bit per grid vertex and one per 4096 of them (the
// blocks of 64 words in use), so that Take reads only those blocks: its
// cost follows what was inserted, not the grid.
class SharedVertexSet {
 public:
  explicit SharedVertexSet(int64_t vertices)
      : words_(static_cast<size_t>((vertices / 64 + 1 + 63) / 64 * 64), 0), used_((words_.size() / 64 + 63) / 64, 0) {}
  void Insert(int64_t v) {
    const auto w = static_cast<size_t>(v >> 6);
    std::atomic_ref<uint64_t>(words_[w]).fetch_or(uint64_t{1} << (v & 63), std::memory_order_relaxed);
    const size_t block = w / 64;
    const uint64_t bit = uint64_t{1} << (block & 63);
    std::atomic_ref<uint64_t> used(used_[block / 64]);
    if ((used.load(std::memory_order_relaxed) & bit) == 0) used.fetch_or(bit, std::memory_order_relaxed);
  }
  void Erase(int64_t v) { words_[static_cast<size_t>(v >> 6)] &= ~(uint64_t{1} << (v & 63)); }
  bool Contains(int64_t v) const { return (words_[static_cast<size_t>(v >> 6)] >> (v & 63) & 1) != 0; }
  // The vertices inserted since the last Take, in increasing order, each
  // once; the set is empty after. Id: their type (uint32_t, half the
  // memory, for a set of at most 2^32 vertices).
  template <class Id = int64_t>
  std::vector<Id> Take() {
    std::vector<size_t> start(used_.size() + 1, 0);
    ForEachGroup([&](size_t g, size_t w) { start[g + 1] += static_cast<size_t>(std::popcount(words_[w])); });
    std::partial_sum(start.begin(), start.end(), start.begin());
    std::vector<Id> out(start.back());
    ForEachGroup([&](size_t g, size_t w) {
      for (uint64_t bits = words_[w]; bits != 0; bits &= bits - 1)
        out[start[g]++] = static_cast<Id>(w * 64 + static_cast<size_t>(std::countr_zero(bits)));
      words_[w] = 0;
    });
    std::fill(used_.begin(), used_.end(), 0);
    return out;
  }

 private:
  // f(group, word) for each word of the blocks in use, group by group in
  // parallel (a group: the 64 blocks of one word of used_), in order within.
  template <class F>
  void ForEachGroup(F&& f) const {
    tbb::parallel_for(size_t{0}, used_.size(), [&](size_t g) {
      for (uint64_t blocks = used_[g]; blocks != 0; blocks &= blocks - 1) {
        const size_t first = (g * 64 + static_cast<size_t>(std::countr_zero(blocks))) * 64;
        for (size_t w = first; w < first + 64; ++w) f(g, w);
      }
    });
  }

  std::vector<uint64_t> words_;  // a bit per vertex, in blocks of 64 words
  std::vector<uint64_t> used_;   // a bit per block: whether it may hold one
};

}  // namespace ariso
