// Sorting 64-bit keys that carry a 32-bit value each, by key: a least-
// significant-digit radix sort, 11 bits a pass, each pass in parallel over
// blocks of the arrays (TBB). One pass over the data counts every digit; a
// digit that is the same for all keys (the zero high bits of packed grid
// ids, say) costs no pass. Equal keys keep their order.
//
// Time: linear, per pass that is not skipped (at most 6) one read to count
// each block's digits and one read and scattered write of 12 bytes a pair.
// Memory: a second copy of both arrays (12 bytes a pair) while it runs, and
// 8 KiB of counts per block.
//
//   std::vector<uint64_t> keys = ...;  std::vector<uint32_t> values = ...;
//   if (!RadixSortByKey(keys, values, [&] { return monitor->Cancelled(); })) return Cancelled;
#pragma once

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

namespace ariso {

// `keys` and `values` have the same size. False, with the arrays in some
// permutation, when `cancelled()` turned true (it is asked between passes).
template <class Cancelled>
bool RadixSortByKey(std::vector<uint64_t>& keys, std::vector<uint32_t>& values, Cancelled cancelled) {
  constexpr int kBits = 11, kPasses = (64 + kBits - 1) / kBits;
  constexpr size_t kBuckets = size_t{1} << kBits;
  using Counts = std::array<uint32_t, kBuckets>;
  const size_t n = keys.size();
  if (n == 0) return true;
  // Blocks of at least 64 Ki pairs, a few per thread.
  const size_t blocks =
      std::clamp<size_t>(n >> 16, 1, 4 * static_cast<size_t>(tbb::this_task_arena::max_concurrency()));
  const auto block_begin = [&](size_t b) { return n * b / blocks; };
  const auto digit = [](uint64_t key, int pass) {
    return static_cast<size_t>((key >> (pass * kBits)) & (kBuckets - 1));
  };
  // Which passes move anything: a digit that is not the first key's somewhere.
  const uint64_t varying = tbb::parallel_reduce(
      tbb::blocked_range<size_t>(0, n), uint64_t{0},
      [&](const tbb::blocked_range<size_t>& r, uint64_t bits) {
        for (size_t i = r.begin(); i != r.end(); ++i) bits |= keys[i] ^ keys[0];
        return bits;
      },
      [](uint64_t a, uint64_t b) { return a | b; });
  std::vector<Counts> counts(blocks);
  std::vector<uint64_t> key_scratch(n);
  std::vector<uint32_t> value_scratch(n);
  for (int p = 0; p < kPasses; ++p) {
    if (((varying >> (p * kBits)) & (kBuckets - 1)) == 0) continue;  // one digit for all: nothing moves
    if (cancelled()) return false;
    tbb::parallel_for(size_t{0}, blocks, [&](size_t b) {
      Counts& c = counts[b];
      c.fill(0);
      for (size_t i = block_begin(b); i < block_begin(b + 1); ++i) ++c[digit(keys[i], p)];
    });
    // Block b's pairs with digit d go after every pair with a smaller digit,
    // and after the earlier blocks' pairs with digit d.
    uint32_t at = 0;
    for (size_t d = 0; d < kBuckets; ++d) {
      for (Counts& c : counts) at += std::exchange(c[d], at);
    }
    tbb::parallel_for(size_t{0}, blocks, [&](size_t b) {
      Counts& to = counts[b];
      for (size_t i = block_begin(b); i < block_begin(b + 1); ++i) {
        const uint32_t j = to[digit(keys[i], p)]++;
        key_scratch[j] = keys[i];
        value_scratch[j] = values[i];
      }
    });
    keys.swap(key_scratch);
    values.swap(value_scratch);
  }
  return true;
}

}  // namespace ariso
