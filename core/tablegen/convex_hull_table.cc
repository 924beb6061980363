#include "convex_hull_table.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <iterator>
#include <numeric>
#include <set>

#include "ariso/base/cube.h"
#include "tablegen/exact_geometry.h"

extern "C" {
#include "libqhull_r/qhull_ra.h"
}

namespace ariso::tablegen {
namespace {

// All coordinates are doubled so that corners are in {0, 2}^D and edge
// midpoints have one coordinate equal to 1: every computation below is exact
// integer arithmetic.

[[noreturn]] void Fail(const char* what, uint32_t labels) {
  std::fprintf(stderr, "ariso_tablegen: %s (labelling 0x%x)\n", what, labels);
  std::abort();
}

// Normal of the hyperplane through D points (generalised cross product of the
// D-1 differences), reduced by the gcd of its entries; zero if degenerate.
template <int D>
IPoint<D> HyperplaneNormal(const std::array<IPoint<D>, D>& p) {
  IPoint<D> n{};
  for (int i = 0; i < D; ++i) {
    std::array<std::array<int64_t, D - 1>, D - 1> m{};
    for (int r = 1; r < D; ++r) {
      const IPoint<D> d = Sub<D>(p[r], p[0]);
      for (int c = 0, k = 0; c < D; ++c) {
        if (c != i) m[r - 1][k++] = d[c];
      }
    }
    const int64_t minor = Det<D - 1>(m);
    n[i] = ((i + D - 1) % 2 == 0) ? minor : -minor;
  }
  int64_t g = 0;
  for (int64_t v : n) g = std::gcd(g, v < 0 ? -v : v);
  if (g > 1) {
    for (int64_t& v : n) v /= g;
  }
  return n;
}

template <int D>
struct Hull {
  std::vector<IPoint<D>> points;  // + corners, then bipolar-edge midpoints
  std::vector<int> edge_of;       // for each point: its edge index, or -1 for a corner
  struct Facet {
    IPoint<D> normal;           // outward
    int64_t offset;             // normal . p <= offset on the hull
    std::vector<int> vertices;  // indices into points, sorted
    bool on_cube_boundary;
  };
  std::vector<Facet> facets;
};

template <int D>
Hull<D> BuildHull(uint32_t labels) {
  Hull<D> hull;
  for (int c = 0; c < kCubeCorners<D>; ++c) {
    if (!(labels & (1u << c))) continue;
    IPoint<D> p{};
    for (int a = 0; a < D; ++a) p[a] = (c >> a & 1) * 2;
    hull.points.push_back(p);
    hull.edge_of.push_back(-1);
  }
  for (int e = 0; e < kCubeEdges<D>; ++e) {
    const CubeEdge& edge = CubeEdges<D>()[e];
    if (((labels >> edge.lo) & 1) == ((labels >> edge.hi) & 1)) continue;
    IPoint<D> p{};
    for (int a = 0; a < D; ++a) p[a] = (edge.lo >> a & 1) * 2;
    p[edge.axis] = 1;
    hull.points.push_back(p);
    hull.edge_of.push_back(e);
  }

  std::vector<coordT> coords;
  for (const auto& p : hull.points) {
    for (int64_t v : p) coords.push_back(static_cast<coordT>(v));
  }
  qhT qh_storage;
  qhT* qh = &qh_storage;
  qh_zero(qh, stderr);
  char options[] = "qhull";
  if (qh_new_qhull(qh, D, static_cast<int>(hull.points.size()), coords.data(), False, options, nullptr, stderr) != 0) {
    Fail("qhull failed", labels);
  }
  // qhull gives the facets (possibly merged from coplanar simplices); each is
  // re-derived exactly: an integer hyperplane through D affinely independent
  // vertices, and as its vertex set every input point on it (all input points
  // are hull vertices).
  std::set<std::pair<IPoint<D>, int64_t>> seen;
  facetT* facet;
  FORALLfacets {
    std::vector<int> ids;
    vertexT *vertex, **vertexp;
    FOREACHvertex_(facet->vertices) { ids.push_back(qh_pointid(qh, vertex->point)); }
    IPoint<D> normal{};
    bool found = false;
    // Search D-subsets for an affinely independent one.
    std::vector<int> pick(D);
    std::function<bool(int, int)> search = [&](int start, int depth) -> bool {
      if (depth == D) {
        std::array<IPoint<D>, D> p{};
        for (int i = 0; i < D; ++i) p[i] = hull.points[ids[pick[i]]];
        normal = HyperplaneNormal<D>(p);
        return std::any_of(normal.begin(), normal.end(), [](int64_t v) { return v != 0; });
      }
      for (int i = start; i < static_cast<int>(ids.size()); ++i) {
        pick[depth] = i;
        if (search(i + 1, depth + 1)) return true;
      }
      return false;
    };
    found = search(0, 0);
    if (!found) Fail("degenerate qhull facet", labels);
    int64_t offset = Dot<D>(normal, hull.points[ids[0]]);
    for (int id : ids) {
      if (Dot<D>(normal, hull.points[id]) != offset) Fail("qhull facet is not planar", labels);
    }
    bool flip = false;
    for (const auto& p : hull.points) {
      if (Dot<D>(normal, p) > offset) flip = true;
    }
    if (flip) {
      for (int64_t& v : normal) v = -v;
      offset = -offset;
    }
    if (!seen.insert({normal, offset}).second) continue;
    typename Hull<D>::Facet f{normal, offset, {}, false};
    for (int i = 0; i < static_cast<int>(hull.points.size()); ++i) {
      const int64_t s = Dot<D>(normal, hull.points[i]);
      if (s > offset) Fail("hull facet is not supporting", labels);
      if (s == offset) f.vertices.push_back(i);
    }
    int nonzero = 0, axis = -1;
    for (int a = 0; a < D; ++a) {
      if (normal[a] != 0) {
        ++nonzero;
        axis = a;
      }
    }
    if (nonzero == 1) {
      const int64_t plane = offset / normal[axis];  // coordinate of the facet along `axis`
      f.on_cube_boundary = plane == 0 || plane == 2;
    }
    hull.facets.push_back(std::move(f));
  }
  int curlong, totlong;
  qh_freeqhull(qh, !qh_ALL);
  qh_memfreeshort(qh, &curlong, &totlong);
  return hull;
}

// Affine rank of a point set (0 for a single point).
template <int D>
int AffineRank(const std::vector<IPoint<D>>& pts) {
  if (pts.empty()) return -1;
  std::vector<std::array<int64_t, D>> rows;
  for (size_t i = 1; i < pts.size(); ++i) rows.push_back(Sub<D>(pts[i], pts[0]));
  // Fraction-free Gaussian elimination.
  int rank = 0;
  for (int col = 0; col < D && rank < static_cast<int>(rows.size()); ++col) {
    int pivot = -1;
    for (int r = rank; r < static_cast<int>(rows.size()); ++r) {
      if (rows[r][col] != 0) {
        pivot = r;
        break;
      }
    }
    if (pivot < 0) continue;
    std::swap(rows[rank], rows[pivot]);
    for (int r = rank + 1; r < static_cast<int>(rows.size()); ++r) {
      const int64_t f = rows[r][col], g = rows[rank][col];
      for (int c = 0; c < D; ++c) rows[r][c] = rows[r][c] * g - rows[rank][c] * f;
      int64_t common = 0;
      for (int c = 0; c < D; ++c) common = std::gcd(common, rows[r][c] < 0 ? -rows[r][c] : rows[r][c]);
      if (common > 1) {
        for (int c = 0; c < D; ++c) rows[r][c] /= common;
      }
    }
    ++rank;
  }
  return rank;
}

// Cyclic order of the vertices of a convex polygon in R^D, starting from the
// vertex with the least edge index. Exact: the polygon is projected onto a
// coordinate plane in which it does not degenerate, then sorted by turning
// direction around the first vertex.
template <int D>
std::vector<int> PolygonCycle(const Hull<D>& hull, std::vector<int> verts) {
  std::sort(verts.begin(), verts.end(), [&](int a, int b) { return hull.edge_of[a] < hull.edge_of[b]; });
  const IPoint<D>& p0 = hull.points[verts[0]];
  const IPoint<D> u = Sub<D>(hull.points[verts[1]], p0);
  int ax = -1, ay = -1;
  for (size_t k = 2; k < verts.size() && ax < 0; ++k) {
    const IPoint<D> v = Sub<D>(hull.points[verts[k]], p0);
    for (int i = 0; i < D && ax < 0; ++i) {
      for (int j = i + 1; j < D; ++j) {
        if (u[i] * v[j] - u[j] * v[i] != 0) {
          ax = i;
          ay = j;
          break;
        }
      }
    }
  }
  if (ax < 0) std::abort();
  auto cross = [&](int a, int b) {
    const IPoint<D> da = Sub<D>(hull.points[a], p0), db = Sub<D>(hull.points[b], p0);
    return da[ax] * db[ay] - da[ay] * db[ax];
  };
  std::sort(verts.begin() + 1, verts.end(), [&](int a, int b) { return cross(a, b) > 0; });
  return verts;
}

template <int D>
void Orient(const Hull<D>& hull, const IPoint<D>& outward, std::array<int, D>& simplex) {
  std::array<std::array<int64_t, D>, D> m{};
  for (int r = 1; r < D; ++r) m[r - 1] = Sub<D>(hull.points[simplex[r]], hull.points[simplex[0]]);
  m[D - 1] = outward;
  const int64_t det = Det<D>(m);
  if (det == 0) std::abort();
  if (det < 0) std::swap(simplex[D - 2], simplex[D - 1]);
}

}  // namespace

template <int D>
std::vector<EdgeSimplex<D>> ConvexHullPatch(uint32_t labels) {
  std::vector<EdgeSimplex<D>> patch;
  const uint32_t all = (kCubeCorners<D> == 32) ? 0xffffffffu : ((1u << kCubeCorners<D>)-1);
  if (labels == 0 || labels == all) return patch;
  const Hull<D> hull = BuildHull<D>(labels);
  auto emit = [&](std::array<int, D> simplex, const IPoint<D>& outward) {
    Orient<D>(hull, outward, simplex);
    EdgeSimplex<D> s{};
    for (int i = 0; i < D; ++i) s[i] = static_cast<uint8_t>(hull.edge_of[simplex[i]]);
    patch.push_back(s);
  };
  for (const auto& f : hull.facets) {
    if (f.on_cube_boundary) continue;
    for (int v : f.vertices) {
      if (hull.edge_of[v] < 0) Fail("patch facet through a cube corner", labels);
    }
    if constexpr (D == 3) {
      const std::vector<int> cycle = PolygonCycle<D>(hull, f.vertices);
      for (size_t i = 1; i + 1 < cycle.size(); ++i) emit({cycle[0], cycle[i], cycle[i + 1]}, f.normal);
    } else {
      // Cone from the least vertex of the 3-polytope over the fans of its
      // 2-faces (intersections with the other hull facets) that avoid it.
      int apex = f.vertices[0];
      for (int v : f.vertices) {
        if (hull.edge_of[v] < hull.edge_of[apex]) apex = v;
      }
      for (const auto& g : hull.facets) {
        if (&g == &f) continue;
        std::vector<int> common;
        std::set_intersection(f.vertices.begin(), f.vertices.end(), g.vertices.begin(), g.vertices.end(),
                              std::back_inserter(common));
        if (common.size() < 3 || std::find(common.begin(), common.end(), apex) != common.end()) continue;
        std::vector<IPoint<D>> pts;
        for (int v : common) pts.push_back(hull.points[v]);
        if (AffineRank<D>(pts) != 2) continue;
        const std::vector<int> cycle = PolygonCycle<D>(hull, common);
        for (size_t i = 1; i + 1 < cycle.size(); ++i) emit({apex, cycle[0], cycle[i], cycle[i + 1]}, f.normal);
      }
    }
  }
  return patch;
}

template std::vector<EdgeSimplex<3>> ConvexHullPatch<3>(uint32_t);
template std::vector<EdgeSimplex<4>> ConvexHullPatch<4>(uint32_t);

}  // namespace ariso::tablegen
