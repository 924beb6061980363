// Interval-volume helpers shared by the fourd and io tests.
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

#include <gtest/gtest.h>

#include "ariso/base/grid.h"
#include "ariso/base/mesh.h"
#include "ariso/extract/isosurface.h"
#include "ariso/fourd/interval_volume.h"

namespace ariso::testing {

// Distance to the centre of an n^3 grid, in world units of `spacing`.
inline Grid<3> DistanceField(int64_t n, double spacing) {
  std::vector<float> v(static_cast<size_t>(n * n * n));
  const double c = static_cast<double>(n - 1) / 2;
  for (int64_t z = 0; z < n; ++z) {
    for (int64_t y = 0; y < n; ++y) {
      for (int64_t x = 0; x < n; ++x) {
        v[static_cast<size_t>((z * n + y) * n + x)] = static_cast<float>(
            spacing * std::hypot(static_cast<double>(x) - c, static_cast<double>(y) - c, static_cast<double>(z) - c));
      }
    }
  }
  return *MakeGrid<3>({n, n, n}, std::move(v), {spacing, spacing, spacing});
}

// The 4D isosurface of the lift.
inline Mesh<4> ExtractInterval(const Grid<3>& g, const std::vector<double>& isovalues,
                               const IsosurfaceRequest& request) {
  auto lift = LiftToLayers(g, isovalues);
  EXPECT_TRUE(lift.ok()) << lift.status();
  if (!lift.ok()) return {};
  auto iso = ExtractIsosurface(*lift, request);
  EXPECT_TRUE(iso.ok()) << iso.status();
  return iso.ok() ? std::move(iso->mesh) : Mesh<4>{};
}

// The tetrahedra whose (x, y, z) projection is negatively oriented.
inline int64_t NegativeTetrahedra(const Mesh<4>& m) {
  int64_t negative = 0;
  for (const Simplex<4>& t : m.simplices) {
    const auto d = [&](int i, int a) { return static_cast<double>(m.positions[t[i]][a]) - m.positions[t[0]][a]; };
    const double det = d(1, 0) * (d(2, 1) * d(3, 2) - d(2, 2) * d(3, 1)) -
                       d(1, 1) * (d(2, 0) * d(3, 2) - d(2, 2) * d(3, 0)) +
                       d(1, 2) * (d(2, 0) * d(3, 1) - d(2, 1) * d(3, 0));
    negative += det < 0;
  }
  return negative;
}

}  // namespace ariso::testing
