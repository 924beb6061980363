// A seam: where a caller may supply a stage of a computation instead of
// letting it run, typically from a cache. A Seam<T> gets the computation of
// the stage and returns the stage, by calling it or from somewhere else; an
// empty seam always computes.
//
//   Seam<BandFlags<3>> flags = [&](const Compute<BandFlags<3>>& compute) {
//     return cache.GetOrCompute(key, compute);   // shared_ptr<const BandFlags<3>>
//   };
//   ARISO_ASSIGN_OR_RETURN(auto f, ThroughSeam(flags, [&] { return PrepareBand(...); }));
#pragma once

#include <functional>
#include <memory>
#include <utility>

#include "absl/status/statusor.h"
#include "ariso/base/status_macros.h"

namespace ariso {

template <class T>
using Compute = std::function<absl::StatusOr<T>()>;
template <class T>
using Seam = std::function<absl::StatusOr<std::shared_ptr<const T>>(const Compute<T>&)>;

// The stage from `seam`, or computed when the seam is empty.
template <class T, class F>
absl::StatusOr<std::shared_ptr<const T>> ThroughSeam(const Seam<T>& seam, F&& compute) {
  if (seam) return seam(Compute<T>(std::forward<F>(compute)));
  ARISO_ASSIGN_OR_RETURN(T value, compute());
  return std::make_shared<const T>(std::move(value));
}

}  // namespace ariso
