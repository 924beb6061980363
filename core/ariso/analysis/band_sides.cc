#include "ariso/analysis/band_sides.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "ariso/analysis/mesh_distance.h"

namespace ariso {
namespace {

// Crossing positions per line, filled in two passes (count, then place).
class Crossings {
 public:
  explicit Crossings(size_t lines) : start_(lines + 1, 0) {}
  void Count(size_t line) { ++start_[line + 1]; }
  void Allocate() {
    for (size_t i = 1; i < start_.size(); ++i) start_[i] += start_[i - 1];
    at_.resize(start_.back());
    fill_.assign(start_.begin(), start_.end() - 1);
  }
  void Put(size_t line, float x) { at_[fill_[line]++] = x; }
  // The sorted crossings of one line.
  std::pair<float*, float*> Line(size_t line) {
    float* b = at_.data() + start_[line];
    float* e = at_.data() + start_[line + 1];
    std::sort(b, e);
    return {b, e};
  }

 private:
  std::vector<size_t> start_, fill_;
  std::vector<float> at_;
};

// The lines are moved off the grid: y = j + kDy, z = k + kDz (the other way
// on the last row, to stay inside the grid).
constexpr double kDy = 1.41421356e-3, kDz = 1.73205081e-3;
double Off(int64_t i, int64_t n, double d) { return static_cast<double>(i) + (i + 1 < n ? d : -d); }

}  // namespace

absl::StatusOr<BandSides> CheckBandSides(const Grid<3>& grid, const ValueOverlay& overlay, const Band& band,
                                         double isovalue, const Mesh<3>& mesh, const Mesh<3>& full) {
  const int64_t nx = grid.dims[0], ny = grid.dims[1], nz = grid.dims[2];
  const auto value = [&](int64_t x, int64_t y, int64_t z) { return overlay.Value(grid, grid.Index({x, y, z})); };

  // Rows along x: where each triangle crosses the line (y, z) = (j + kDy, k + kDz).
  Crossings rows(static_cast<size_t>(ny * nz));
  // In the plane x = 0, lines along y at z = k + kDz: the surface's border edges there.
  Crossings border(static_cast<size_t>(nz));
  for (int pass = 0; pass < 2; ++pass) {
    if (pass == 1) {
      rows.Allocate();
      border.Allocate();
    }
    for (const auto& tri : mesh.simplices) {
      const Point<3>& a = mesh.positions[tri[0]];
      const Point<3>& b = mesh.positions[tri[1]];
      const Point<3>& c = mesh.positions[tri[2]];
      const auto lo = [&](int k) { return std::min({a[k], b[k], c[k]}); };
      const auto hi = [&](int k) { return std::max({a[k], b[k], c[k]}); };
      // The lines' barycentric coordinates in the triangle's (y, z) shadow
      // divide by d; a triangle whose shadow is a segment (d = 0) crosses none.
      const double d = (b[1] - a[1]) * (c[2] - a[2]) - (c[1] - a[1]) * (b[2] - a[2]);
      const int64_t k0 = std::max<int64_t>(0, static_cast<int64_t>(std::floor(lo(2))) - 1);
      const int64_t k1 = d == 0 ? -1 : std::min<int64_t>(nz - 1, static_cast<int64_t>(std::ceil(hi(2))) + 1);
      for (int64_t k = k0; k <= k1; ++k) {
        const double pz = Off(k, nz, kDz);
        for (int64_t j = std::max<int64_t>(0, static_cast<int64_t>(std::floor(lo(1))) - 1);
             j <= std::min<int64_t>(ny - 1, static_cast<int64_t>(std::ceil(hi(1))) + 1); ++j) {
          const double py = Off(j, ny, kDy);
          const double u = ((py - a[1]) * (c[2] - a[2]) - (c[1] - a[1]) * (pz - a[2])) / d;
          const double v = ((b[1] - a[1]) * (pz - a[2]) - (py - a[1]) * (b[2] - a[2])) / d;
          if (u < 0 || v < 0 || u + v > 1) continue;
          const size_t row = static_cast<size_t>(j + ny * k);
          if (pass == 0) {
            rows.Count(row);
          } else {
            rows.Put(row, static_cast<float>(a[0] + u * (b[0] - a[0]) + v * (c[0] - a[0])));
          }
        }
      }
      // Edges lying in the plane x = 0: where the surface meets the grid's
      // end (an edge of two triangles there crosses twice, which is right:
      // the surface only touches the plane).
      for (int e = 0; e < 3; ++e) {
        const Point<3>& p = mesh.positions[tri[e]];
        const Point<3>& q = mesh.positions[tri[(e + 1) % 3]];
        if (p[0] != 0 || q[0] != 0) continue;
        for (int64_t k = std::max<int64_t>(0, static_cast<int64_t>(std::floor(std::min(p[2], q[2]))));
             k <= std::min<int64_t>(nz - 1, static_cast<int64_t>(std::ceil(std::max(p[2], q[2])))); ++k) {
          const double pz = Off(k, nz, kDz);
          if ((p[2] < pz) == (q[2] < pz)) continue;
          if (pass == 0) {
            border.Count(static_cast<size_t>(k));
          } else {
            border.Put(static_cast<size_t>(k), static_cast<float>(p[1] + (pz - p[2]) / (q[2] - p[2]) * (q[1] - p[1])));
          }
        }
      }
    }
  }
  BandSides out;
  std::vector<Point<3>> wrong;
  for (int64_t k = 0; k < nz; ++k) {
    auto [bb, be] = border.Line(static_cast<size_t>(k));
    bool plane_inside = value(0, 0, k) > isovalue;  // at (0, 0 + kDy, k + kDz)
    for (int64_t j = 0; j < ny; ++j) {
      const double py = Off(j, ny, kDy);
      bool inside = plane_inside;
      for (const float* y = bb; y != be && *y < py; ++y) inside = !inside;
      auto [rb, re] = rows.Line(static_cast<size_t>(j + ny * k));
      const float* next = rb;
      for (int64_t x = 0; x < nx; ++x) {
        for (; next != re && *next < static_cast<float>(x); ++next) inside = !inside;
        const double v = value(x, j, k);
        if (v > band.hi || v <= band.lo) {
          ++out.vertices;
          if ((v > band.hi) != inside) {
            wrong.push_back({static_cast<float>(x), static_cast<float>(j), static_cast<float>(k)});
          }
        }
      }
    }
  }
  out.wrong = static_cast<int64_t>(wrong.size());
  if (wrong.empty()) return out;
  auto distances = DistancesToSurface(full, wrong);
  if (!distances.ok()) return distances.status();
  for (double d : *distances) {
    out.max_wrong_distance = std::max(out.max_wrong_distance, d);
    if (d > 1) ++out.wrong_far;
  }
  return out;
}

}  // namespace ariso
