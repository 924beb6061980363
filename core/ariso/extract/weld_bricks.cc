#include "ariso/extract/weld_bricks.h"

#include <algorithm>
#include <limits>

#include "absl/strings/str_cat.h"
#include "ariso/base/grid_index.h"
#include "ariso/base/status_macros.h"

namespace ariso {

template <int D>
BrickWelder<D>::BrickWelder(const std::array<int64_t, D>& dims, const std::array<double, D>& spacing,
                            const std::array<double, D>& origin, int brick, MeshParts<D> parts)
    : parts_(std::move(parts)), brick_(std::max(brick, 1)) {
  for (int a = 0; a < D; ++a) bricks_[a] = std::max<int64_t>((dims[a] - 1 + brick_ - 1) / brick_, 1);
  mesh_.grid_dims = dims;
  mesh_.spacing = spacing;
  mesh_.origin = origin;
}

template <int D>
absl::Status BrickWelder<D>::Add(Mesh<D> mesh, const std::vector<std::array<int64_t, 2>>& vertex_edges,
                                 const std::array<int64_t, D>& offset,
                                 const std::array<std::array<bool, 2>, D>& seams) {
  const size_t n = mesh.positions.size();
  if (vertex_edges.size() != n) {
    return absl::InternalError(
        absl::StrCat("a brick mesh of ", n, " vertices came with ", vertex_edges.size(), " edges"));
  }
  const bool normals = !mesh.normals.empty();
  if (n > 0 && vertices_ > 0 && normals != has_normals_) {
    return absl::InternalError("brick meshes with and without normals");
  }
  if (n > 0) has_normals_ = normals;
  // The brick's new vertices and its simplices in the welded numbering.
  Mesh<D> part;
  part.grid_dims = mesh_.grid_dims;
  part.spacing = mesh_.spacing;
  part.origin = mesh_.origin;
  const auto& dims = mesh.grid_dims;
  std::array<int64_t, D> volume_stride{}, brick_stride{};
  int64_t step = 1, brick_step = 1;
  for (int a = 0; a < D; ++a) {
    volume_stride[a] = step;
    step *= mesh_.grid_dims[a];
    brick_stride[a] = brick_step;
    brick_step *= bricks_[a];
  }
  // The bricks containing volume vertex c (or, along the edge's axis, its
  // cube) are at most the one of c's cube, clamped to the last brick.
  const auto last_sharer = [&](const std::array<int64_t, D>& c) {
    int64_t id = 0;
    for (int a = 0; a < D; ++a) id += std::min(c[a] / brick_, bricks_[a] - 1) * brick_stride[a];
    return id;
  };
  std::vector<uint32_t> id(n);
  const auto make = [&](size_t v) -> absl::StatusOr<uint32_t> {
    if (vertices_ >= std::numeric_limits<uint32_t>::max()) {
      return absl::ResourceExhaustedError("the welded mesh would exceed 2^32 - 1 vertices");
    }
    Point<D> p = mesh.positions[v];
    for (int a = 0; a < D; ++a) p[a] = static_cast<float>(static_cast<double>(p[a]) + static_cast<double>(offset[a]));
    part.positions.push_back(p);
    if (normals) part.normals.push_back(mesh.normals[v]);
    return static_cast<uint32_t>(vertices_++);
  };
  for (size_t v = 0; v < n; ++v) {
    const auto pu = CoordsOf<int64_t>(dims, vertex_edges[v][0]);
    const auto pw = CoordsOf<int64_t>(dims, vertex_edges[v][1]);
    bool on_seam = false;
    for (int a = 0; a < D && !on_seam; ++a) {
      for (int side = 0; side < 2; ++side) {
        const int64_t plane = side == 0 ? 0 : dims[a] - 1;
        on_seam |= seams[a][side] && pu[a] == plane && pw[a] == plane;
      }
    }
    if (!on_seam) {
      ARISO_ASSIGN_OR_RETURN(id[v], make(v));
      continue;
    }
    int axis = -1, differing = 0;
    for (int a = 0; a < D; ++a) {
      if (pu[a] != pw[a]) {
        axis = a;
        ++differing;
      }
    }
    if (differing != 1 || pw[axis] - pu[axis] != 1) {
      return absl::InternalError("a seam vertex does not lie on a unit grid edge (a brick without unit faces?)");
    }
    int64_t u = 0;
    std::array<int64_t, D> c{};
    for (int a = 0; a < D; ++a) {
      c[a] = pu[a] + offset[a];
      u += c[a] * volume_stride[a];
    }
    const auto [it, inserted] = seam_.try_emplace(u * D + axis, 0);
    if (inserted) {
      ARISO_ASSIGN_OR_RETURN(it->second, make(v));
      expiring_[last_sharer(c)].push_back(u * D + axis);
      ++seam_vertices_;
    }
    id[v] = it->second;
  }
  // Forget the seam vertices no brick after this one shares.
  std::array<int64_t, D> at{};
  for (int a = 0; a < D; ++a) at[a] = offset[a];
  const int64_t self = last_sharer(at);
  while (!expiring_.empty() && expiring_.begin()->first <= self) {
    for (int64_t key : expiring_.begin()->second) seam_.erase(key);
    expiring_.erase(expiring_.begin());
  }
  part.simplices = std::move(mesh.simplices);
  for (Simplex<D>& s : part.simplices) {
    for (uint32_t& v : s) v = id[v];
  }
  if (parts_) return parts_(std::move(part));
  mesh_.positions.insert(mesh_.positions.end(), part.positions.begin(), part.positions.end());
  mesh_.normals.insert(mesh_.normals.end(), part.normals.begin(), part.normals.end());
  mesh_.simplices.insert(mesh_.simplices.end(), part.simplices.begin(), part.simplices.end());
  return absl::OkStatus();
}

template <int D>
Mesh<D> BrickWelder<D>::Finish() && {
  seam_ = {};
  expiring_ = {};
  return std::move(mesh_);
}

template class BrickWelder<3>;
template class BrickWelder<4>;

}  // namespace ariso
