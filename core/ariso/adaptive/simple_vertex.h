// Simple vertices: grid vertices whose sign can flip without changing the
// topology of the full-resolution isosurface (conform.h uses it to let a
// hanging vertex move onto a vertex of the other sign without a band).
//
// Flipping vertex v changes the patches of the 2^D cubes around v only. Their
// union S is a surface whose boundary on the block's outer facets is fixed
// (those facets do not hold v, and a patch on a facet depends on the facet's
// labels alone). v is simple when S with v `+` and S with v `-` have the
// same components, each touching the same fixed boundary vertices and with
// the same Euler characteristic: gluing either into the rest of the surface
// then gives the same components and Euler characteristics (the Euler
// characteristic of a union is the sum minus that of the shared boundary,
// which is the same both ways). This is digital topology's simple point,
// decided by the lookup table itself, in 3D and 4D.
//
//   bool simple = IsSimpleVertex<3>(grid.dims, v, [&](int64_t i) { return value(i) > iso; });
#pragma once

#include <array>
#include <cstdint>

#include "absl/container/flat_hash_map.h"
#include "absl/functional/function_ref.h"

namespace ariso {

// `plus(i)` is the sign of grid vertex i (a linear id, x fastest); the sign
// given for v itself is ignored.
template <int D>
bool IsSimpleVertex(const std::array<int64_t, D>& dims, int64_t v, absl::FunctionRef<bool(int64_t)> plus);

// The same, remembering the answer per pattern of the 3^D - 1 neighbours'
// signs (and which lie outside the grid), on which it depends alone: the
// patterns of a surface repeat, so most calls are a lookup. Not
// thread-safe. Memory: about 40 bytes per pattern seen.
template <int D>
class SimpleVertexTest {
 public:
  bool operator()(const std::array<int64_t, D>& dims, int64_t v, absl::FunctionRef<bool(int64_t)> plus);

 private:
  using Pattern = std::array<uint64_t, D == 3 ? 1 : 3>;  // 2 bits per neighbour: + and outside
  absl::flat_hash_map<Pattern, bool> known_;
};

}  // namespace ariso
