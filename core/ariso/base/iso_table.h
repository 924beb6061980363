// The isosurface lookup tables for the 3-cube (256 cases) and the 4-cube
// (65,536 cases).
//
// Row `labels` (bit c set when corner c of cube.h is `+`, i.e. its value is
// above the threshold) lists the simplices of that cube's isosurface patch:
// triangles (D = 3) or tetrahedra (D = 4), each given by D edge indices of
// cube.h; the patch vertex on an edge is where the isosurface crosses it.
// Every simplex is oriented so that its normal points from `+` to `-` (see
// mesh.h). The patch is the convex-hull patch of docs/design.md §2.4,
// triangulated by pulling in the edge order of cube.h, which makes patches of
// neighbouring cubes agree on their shared facet.
//
// The tables are generated at build time by core/tablegen (qhull; ~6 s on
// 2 cores) and compiled in: 836 triangles for 3D and 847,954 tetrahedra for
// 4D, 3.6 MB of read-only data, no start-up cost.
//
//   const IsoPatch<3> patch = LookupPatch<3>(labels);
//   for (uint32_t i = 0; i < patch.size; ++i) {
//     const uint8_t* tri = patch.simplex(i);   // tri[0..2] are edge indices
//   }
#pragma once

#include <bit>
#include <cstddef>
#include <cstdint>

namespace ariso {

namespace internal {
static_assert(std::endian::native == std::endian::little, "the packed tables assume a little-endian target");
extern const uint32_t kIsoTableOffsets3[257];
extern const uint64_t kIsoTableData3[];
extern const uint32_t kIsoTableOffsets4[65537];
extern const uint64_t kIsoTableData4[];
}  // namespace internal

template <int D>
struct IsoPatch {
  const uint8_t* edges;  // size * D edge indices
  uint32_t size;         // number of simplices
  const uint8_t* simplex(uint32_t i) const { return edges + static_cast<size_t>(i) * D; }
};

template <int D>
inline IsoPatch<D> LookupPatch(uint32_t labels) {
  static_assert(D == 3 || D == 4);
  const uint32_t* offsets = D == 3 ? internal::kIsoTableOffsets3 : internal::kIsoTableOffsets4;
  const auto* data = reinterpret_cast<const uint8_t*>(D == 3 ? internal::kIsoTableData3 : internal::kIsoTableData4);
  return {data + static_cast<size_t>(offsets[labels]) * D, offsets[labels + 1] - offsets[labels]};
}

// Number of table rows: 2^(2^D).
template <int D>
inline constexpr uint32_t kIsoTableCases = D == 3 ? 256u : 65536u;

}  // namespace ariso
