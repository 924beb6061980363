#include "ariso/analysis/mesh_distance.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <vector>

#include <tbb/parallel_for.h>

namespace ariso {
namespace {

using Vec = std::array<double, 3>;

Vec ToVec(const Point<3>& p) { return {p[0], p[1], p[2]}; }
Vec Sub(const Vec& a, const Vec& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
double Dot(const Vec& a, const Vec& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

// Squared distance from p to triangle abc (closest-point regions, Ericson,
// Real-Time Collision Detection §5.1.5).
double PointTriangleDistance2(const Vec& p, const Vec& a, const Vec& b, const Vec& c) {
  const Vec ab = Sub(b, a), ac = Sub(c, a), ap = Sub(p, a);
  auto at = [&](double v, double w) {
    Vec q{};
    for (int k = 0; k < 3; ++k) q[k] = a[k] + v * ab[k] + w * ac[k] - p[k];
    return Dot(q, q);
  };
  const double d1 = Dot(ab, ap), d2 = Dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return Dot(ap, ap);
  const Vec bp = Sub(p, b);
  const double d3 = Dot(ab, bp), d4 = Dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return Dot(bp, bp);
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return at(d1 / (d1 - d3), 0);
  const Vec cp = Sub(p, c);
  const double d5 = Dot(ab, cp), d6 = Dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return Dot(cp, cp);
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return at(0, d2 / (d2 - d6));
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0) {
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return at(1 - w, w);
  }
  const double denom = va + vb + vc;
  if (!(denom > 0)) return std::min({Dot(ap, ap), Dot(bp, bp), Dot(cp, cp)});  // degenerate triangle
  return at(vb / denom, vc / denom);
}

DistanceSummary Summarize(std::vector<double> d) {
  DistanceSummary s;
  s.samples = static_cast<int64_t>(d.size());
  if (d.empty()) return s;
  double sum = 0;
  for (double x : d) {
    sum += x;
    s.max = std::max(s.max, x);
  }
  s.mean = sum / static_cast<double>(d.size());
  const size_t k = std::min(d.size() - 1, static_cast<size_t>(std::ceil(0.99 * static_cast<double>(d.size()))) - 1);
  std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(k), d.end());
  s.p99 = d[k];
  return s;
}

// Distances from the vertices of `from` (those used by a triangle) to `to`.
DistanceSummary OneWay(const Mesh<3>& from, const SurfaceDistance& to) {
  std::vector<uint8_t> used(from.positions.size(), 0);
  for (const auto& t : from.simplices) {
    for (uint32_t v : t) used[v] = 1;
  }
  std::vector<uint32_t> points;
  for (size_t v = 0; v < used.size(); ++v) {
    if (used[v]) points.push_back(static_cast<uint32_t>(v));
  }
  std::vector<double> d(points.size());
  tbb::parallel_for(size_t{0}, points.size(), [&](size_t i) { d[i] = to(ToVec(from.positions[points[i]])); });
  return Summarize(std::move(d));
}

// The bounding box of point sets.
std::pair<Vec, Vec> Bounds(std::initializer_list<const std::vector<Point<3>>*> sets) {
  Vec lo{}, hi{};
  lo.fill(std::numeric_limits<double>::infinity());
  hi.fill(-std::numeric_limits<double>::infinity());
  for (const auto* set : sets) {
    for (const auto& p : *set) {
      for (int k = 0; k < 3; ++k) {
        lo[k] = std::min(lo[k], static_cast<double>(p[k]));
        hi[k] = std::max(hi[k], static_cast<double>(p[k]));
      }
    }
  }
  return {lo, hi};
}

}  // namespace

SurfaceDistance::SurfaceDistance(const Mesh<3>& mesh, const Vec& lo, const Vec& hi) : mesh_(mesh), lo_(lo) {
  double volume = 1;
  for (int k = 0; k < 3; ++k) volume *= std::max(hi[k] - lo[k], 1e-3);
  cell_ = std::max(std::cbrt(volume / (0.5 * static_cast<double>(mesh.simplices.size()))), 1e-3);
  for (int k = 0; k < 3; ++k) n_[k] = std::max<int64_t>(1, static_cast<int64_t>((hi[k] - lo[k]) / cell_) + 1);
  start_.assign(static_cast<size_t>(n_[0] * n_[1] * n_[2] + 1), 0);
  // Two passes: count, then fill (CSR).
  for (int pass = 0; pass < 2; ++pass) {
    std::vector<uint32_t> fill;
    if (pass == 1) {
      for (size_t i = 1; i < start_.size(); ++i) start_[i] += start_[i - 1];
      items_.resize(start_.back());
      fill.assign(start_.begin(), start_.end() - 1);
    }
    for (size_t t = 0; t < mesh.simplices.size(); ++t) {
      std::array<int64_t, 3> c0{}, c1{};
      for (int k = 0; k < 3; ++k) {
        float mn = std::numeric_limits<float>::max(), mx = -mn;
        for (uint32_t v : mesh.simplices[t]) {
          mn = std::min(mn, mesh.positions[v][k]);
          mx = std::max(mx, mesh.positions[v][k]);
        }
        c0[k] = Cell(mn, k);
        c1[k] = Cell(mx, k);
      }
      for (int64_t z = c0[2]; z <= c1[2]; ++z) {
        for (int64_t y = c0[1]; y <= c1[1]; ++y) {
          for (int64_t x = c0[0]; x <= c1[0]; ++x) {
            const size_t cell = static_cast<size_t>(x + n_[0] * (y + n_[1] * z));
            if (pass == 0) {
              ++start_[cell + 1];
            } else {
              items_[fill[cell]++] = static_cast<uint32_t>(t);
            }
          }
        }
      }
    }
  }
}

double SurfaceDistance::operator()(const Vec& p, double enough) const {
  std::array<int64_t, 3> c{};
  for (int k = 0; k < 3; ++k) c[k] = Cell(p[k], k);
  double best = std::numeric_limits<double>::infinity();
  const int64_t max_ring = std::max({n_[0], n_[1], n_[2]});
  for (int64_t r = 0; r <= max_ring; ++r) {
    for (int64_t z = c[2] - r; z <= c[2] + r; ++z) {
      for (int64_t y = c[1] - r; y <= c[1] + r; ++y) {
        for (int64_t x = c[0] - r; x <= c[0] + r; ++x) {
          if (std::max({std::abs(x - c[0]), std::abs(y - c[1]), std::abs(z - c[2])}) != r) continue;
          if (x < 0 || y < 0 || z < 0 || x >= n_[0] || y >= n_[1] || z >= n_[2]) continue;
          const size_t cell = static_cast<size_t>(x + n_[0] * (y + n_[1] * z));
          for (uint32_t i = start_[cell]; i < start_[cell + 1]; ++i) {
            const auto& t = mesh_.simplices[items_[i]];
            best = std::min(best, PointTriangleDistance2(p, ToVec(mesh_.positions[t[0]]), ToVec(mesh_.positions[t[1]]),
                                                         ToVec(mesh_.positions[t[2]])));
            if (best <= enough * enough) return std::sqrt(best);
          }
        }
      }
    }
    // Every unsearched triangle lies at least r cells away.
    const double bound = static_cast<double>(r) * cell_;
    if (best <= bound * bound) break;
  }
  return std::sqrt(best);
}

int64_t SurfaceDistance::Cell(double v, int k) const {
  return std::clamp<int64_t>(static_cast<int64_t>(std::floor((v - lo_[k]) / cell_)), 0, n_[k] - 1);
}

absl::StatusOr<std::vector<double>> DistancesToSurface(const Mesh<3>& mesh, const std::vector<Point<3>>& points) {
  if (mesh.simplices.empty()) return absl::InvalidArgumentError("the mesh has no triangles to measure distances to");
  auto [lo, hi] = Bounds({&mesh.positions, &points});
  const SurfaceDistance to(mesh, lo, hi);
  std::vector<double> d(points.size());
  tbb::parallel_for(size_t{0}, points.size(), [&](size_t i) { d[i] = to(ToVec(points[i])); });
  return d;
}

absl::StatusOr<MeshDistance> CompareMeshes(const Mesh<3>& reference, const Mesh<3>& mesh) {
  if (reference.simplices.empty() || mesh.simplices.empty()) {
    return absl::InvalidArgumentError("both meshes need triangles to be compared");
  }
  auto [lo, hi] = Bounds({&reference.positions, &mesh.positions});
  MeshDistance out;
  out.to_mesh = OneWay(reference, SurfaceDistance(mesh, lo, hi));
  out.to_reference = OneWay(mesh, SurfaceDistance(reference, lo, hi));
  return out;
}

}  // namespace ariso
