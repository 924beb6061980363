// A triangle mesh handed back by a reference tool (VTK, OpenVDB) to the
// benchmarks, in grid-index coordinates, as flat arrays: no ariso or tool
// types, so the C++17 wrappers and the C++20 benchmarks can share it.
#pragma once

#include <cstdint>
#include <vector>

namespace bench {

struct ReferenceMesh {
  std::vector<float> points;        // x, y, z per point
  std::vector<uint32_t> triangles;  // three point indices per triangle
};

}  // namespace bench
