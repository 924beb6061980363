// The check every mesh writer and encoder makes before it writes.
//
//   ARISO_RETURN_IF_ERROR(ValidateMesh(mesh));
#pragma once

#include <cstdint>

#include "absl/status/status.h"
#include "ariso/base/mesh.h"

namespace ariso {

// InvalidArgument when a simplex index is >= positions.size(), normals are
// neither empty nor one per position, or a coordinate is not finite. For a
// part of a mesh (mesh_parts.h), `earlier_vertices` come before its
// positions, and its simplices may index them too.
template <int D>
absl::Status ValidateMesh(const Mesh<D>& mesh, uint64_t earlier_vertices = 0);

}  // namespace ariso
