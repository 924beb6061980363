// Isosurface meshes: triangles in R^3 (D = 3) and tetrahedra in R^4 (D = 4).
//
// A Mesh<D> is a simplicial mesh whose simplices have D vertices. Positions
// are in grid index units (voxel units): vertex (i, j, k) of the grid is at
// (i, j, k). World coordinates are origin + spacing * position, per axis;
// writers apply that by default. Normals, when present, are unit vectors in
// index space pointing from the `+` side (values above the isovalue) to the
// `-` side, i.e. against the field's gradient; simplices are oriented the same
// way (for triangles the right-hand normal points to `-`).
//
// Cost: per vertex 4*D bytes of position (+ 4*D of normal when present), per
// simplex 4*D bytes.
//
//   Mesh<3> m = ...;
//   for (const auto& tri : m.simplices) { const Point<3>& a = m.positions[tri[0]]; ... }
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace ariso {

template <int D>
using Point = std::array<float, D>;

template <int D>
using Simplex = std::array<uint32_t, D>;

template <int D>
struct Mesh {
  static constexpr int kDim = D;

  std::vector<Point<D>> positions;
  std::vector<Point<D>> normals;      // empty, or one per position
  std::vector<Simplex<D>> simplices;  // triangles (D = 3) or tetrahedra (D = 4)

  // The grid the mesh was extracted from: its vertex counts (to tell the grid
  // border from cracks) and its index-to-world map.
  std::array<int64_t, D> grid_dims{};
  std::array<double, D> spacing = Ones();
  std::array<double, D> origin{};

  size_t memory_bytes() const {
    return positions.size() * sizeof(Point<D>) + normals.size() * sizeof(Point<D>) +
           simplices.size() * sizeof(Simplex<D>);
  }

 private:
  static constexpr std::array<double, D> Ones() {
    std::array<double, D> a{};
    a.fill(1.0);
    return a;
  }
};

using TriangleMesh = Mesh<3>;
using TetMesh = Mesh<4>;

}  // namespace ariso
