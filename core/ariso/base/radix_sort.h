// Sorting 64-bit keys that carry a 32-bit value each, by key: a least-
// significant-digit radix sort, 11 bits a pass. One pass over the data
// counts every digit; a digit that is the same for all keys (the zero high
// bits of packed grid ids, say) costs no pass. Equal keys keep their order.
//
// Time: linear, one read and one scattered write of 12 bytes a pair per
// pass that is not skipped (at most 6). Memory: a second copy of both
// arrays (12 bytes a pair) while it runs.
//
//   std::vector<uint64_t> keys = ...;  std::vector<uint32_t> values = ...;
//   if (!RadixSortByKey(keys, values, [&] { return monitor->Cancelled(); })) return Cancelled;
#pragma once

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
  const size_t n = keys.size();
  std::vector<std::array<uint32_t, kBuckets>> counts(kPasses);
  for (auto& c : counts) c.fill(0);
  for (uint64_t k : keys) {
    for (int p = 0; p < kPasses; ++p) ++counts[static_cast<size_t>(p)][(k >> (p * kBits)) & (kBuckets - 1)];
  }
  std::vector<uint64_t> key_scratch(n);
  std::vector<uint32_t> value_scratch(n);
  for (int p = 0; p < kPasses; ++p) {
    auto& count = counts[static_cast<size_t>(p)];
    const uint64_t first = n == 0 ? 0 : (keys[0] >> (p * kBits)) & (kBuckets - 1);
    if (count[first] == n) continue;  // one digit for all: nothing moves
    if (cancelled()) return false;
    uint32_t at = 0;
    for (uint32_t& c : count) at += std::exchange(c, at);  // counts to offsets
    for (size_t i = 0; i < n; ++i) {
      const uint32_t to = count[(keys[i] >> (p * kBits)) & (kBuckets - 1)]++;
      key_scratch[to] = keys[i];
      value_scratch[to] = values[i];
    }
    keys.swap(key_scratch);
    values.swap(value_scratch);
  }
  return true;
}

}  // namespace ariso
