#include "ariso/meshes/validate_mesh.h"

#include <cmath>

#include "absl/strings/str_cat.h"

namespace ariso {

template <int D>
absl::Status ValidateMesh(const Mesh<D>& mesh, uint64_t earlier_vertices) {
  const uint64_t n = mesh.positions.size();
  if (!mesh.normals.empty() && mesh.normals.size() != n) {
    return absl::InvalidArgumentError(absl::StrCat("mesh has ", mesh.normals.size(), " normals for ", n, " positions"));
  }
  for (size_t s = 0; s < mesh.simplices.size(); ++s) {
    for (uint32_t v : mesh.simplices[s]) {
      if (v >= earlier_vertices + n) {
        return absl::InvalidArgumentError(absl::StrCat("simplex ", s, " refers to vertex ", v, " but the mesh has ",
                                                       earlier_vertices + n, " positions"));
      }
    }
  }
  for (const auto* points : {&mesh.positions, &mesh.normals}) {
    for (size_t i = 0; i < points->size(); ++i) {
      for (float x : (*points)[i]) {
        if (!std::isfinite(x)) {
          return absl::InvalidArgumentError(
              absl::StrCat(points == &mesh.positions ? "position " : "normal ", i, " has a non-finite coordinate"));
        }
      }
    }
  }
  return absl::OkStatus();
}

template absl::Status ValidateMesh<3>(const Mesh<3>&, uint64_t);
template absl::Status ValidateMesh<4>(const Mesh<4>&, uint64_t);

}  // namespace ariso
