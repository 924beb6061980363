// Small hand-built meshes shared by the mesh check, writer and Draco tests.
//
//   Mesh<3> torus = testing::TorusMesh(8);   // 64 vertices with normals, 128 triangles
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <set>

#include "ariso/base/mesh.h"

namespace ariso::testing {

// n x n quads on a torus (radii 3 and 1 around the origin), each split into
// (a, b, c), (a, c, d) the same way: V = n^2, E = 3 n^2, F = 2 n^2, Euler 0,
// consistently oriented. Normals are the torus's unit normals. grid_dims are
// unknown (0), so nothing counts as grid border.
inline Mesh<3> TorusMesh(int n) {
  Mesh<3> m;
  auto id = [n](int i, int j) { return static_cast<uint32_t>((i % n) * n + (j % n)); };
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      const double u = 2 * std::numbers::pi * i / n, v = 2 * std::numbers::pi * j / n;
      m.positions.push_back({static_cast<float>((3 + std::cos(v)) * std::cos(u)),
                             static_cast<float>((3 + std::cos(v)) * std::sin(u)), static_cast<float>(std::sin(v))});
      m.normals.push_back({static_cast<float>(std::cos(v) * std::cos(u)), static_cast<float>(std::cos(v) * std::sin(u)),
                           static_cast<float>(std::sin(v))});
      const uint32_t a = id(i, j), b = id(i + 1, j), c = id(i + 1, j + 1), d = id(i, j + 1);
      m.simplices.push_back({a, b, c});
      m.simplices.push_back({a, c, d});
    }
  }
  return m;
}

// Surface of the tetrahedron (1,1,1) + {0, e_x, e_y, e_z}, each triangle
// counter-clockwise seen from outside, so every edge is used once in each
// direction (0->2 2->1 1->0 | 0->1 1->3 3->0 | 0->3 3->2 2->0 | 1->2 2->3 3->1).
// grid_dims 8^3: the surface is off the grid border.
inline Mesh<3> TetrahedronSurface() {
  Mesh<3> m;
  m.positions = {{1, 1, 1}, {2, 1, 1}, {1, 2, 1}, {1, 1, 2}};
  m.simplices = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  m.grid_dims = {8, 8, 8};
  return m;
}

// Boundary of the 4-simplex [0 1 2 3 4] at (1,1,1,1) + {0, e_0 .. e_3}:
// sum_i (-1)^i [0 .. î .. 4], odd terms written with two vertices swapped.
// V 5, E 10, F 10, T 5: Euler 0, closed, consistent.
inline Mesh<4> SimplexBoundary() {
  Mesh<4> m;
  m.positions = {{1, 1, 1, 1}, {2, 1, 1, 1}, {1, 2, 1, 1}, {1, 1, 2, 1}, {1, 1, 1, 2}};
  m.simplices = {{1, 2, 3, 4}, {2, 0, 3, 4}, {0, 1, 3, 4}, {1, 0, 2, 4}, {0, 1, 2, 3}};
  m.grid_dims = {8, 8, 8, 8};
  return m;
}

// Triangles by their corners' positions, each rotated to start at its
// smallest corner (keeps orientation): equal for two meshes that differ only
// in point and triangle order.
inline std::multiset<std::array<Point<3>, 3>> TrianglesByPosition(const Mesh<3>& m) {
  std::multiset<std::array<Point<3>, 3>> out;
  for (const Simplex<3>& t : m.simplices) {
    std::array<Point<3>, 3> c = {m.positions[t[0]], m.positions[t[1]], m.positions[t[2]]};
    std::rotate(c.begin(), std::min_element(c.begin(), c.end()), c.end());
    out.insert(c);
  }
  return out;
}

}  // namespace ariso::testing
