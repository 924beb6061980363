// The per-chunk outputs of a parallel loop, joined in chunk order into one
// vector; each part's memory is freed as soon as it is copied, so the peak
// is the result plus the largest part rather than twice the total.
//
//   std::vector<std::vector<Simplex<3>>> parts(chunks);   // filled in parallel
//   std::vector<Simplex<3>> all = Concatenate(parts);    // parts are left empty
#pragma once

#include <vector>

namespace ariso {

template <class T>
std::vector<T> Concatenate(std::vector<std::vector<T>>& parts) {
  size_t total = 0;
  for (const auto& p : parts) total += p.size();
  std::vector<T> out;
  out.reserve(total);
  for (auto& p : parts) {
    out.insert(out.end(), p.begin(), p.end());
    std::vector<T>().swap(p);
  }
  return out;
}

}  // namespace ariso
