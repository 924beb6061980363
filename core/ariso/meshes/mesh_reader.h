// What the PLY and OBJ readers of mesh_io.h share: the words of a text line
// and polygons as triangle fans. Internal to the meshes layer; the contract
// is mesh_io.h's.
//
//   std::vector<std::string_view> w = SplitWords("f 1 2 3 4\r");  // "f", "1", "2", "3", "4"
//   if (!AddFan({0, 1, 2, 3}, mesh.simplices)) ...;                 // (0 1 2), (0 2 3)
#pragma once

#include <cstdint>
#include <string_view>
#include <vector>

#include "ariso/base/mesh.h"

namespace ariso::mesh_io_internal {

// The words of `line`, separated by spaces, tabs and carriage returns.
std::vector<std::string_view> SplitWords(std::string_view line);

// Splits a polygon into a triangle fan; false when it has fewer than 3 corners.
bool AddFan(const std::vector<uint32_t>& corners, std::vector<Simplex<3>>& out);

}  // namespace ariso::mesh_io_internal
