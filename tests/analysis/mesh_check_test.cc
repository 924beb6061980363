#include "ariso/analysis/mesh_check.h"

#include <algorithm>
#include <numeric>
#include <random>

#include <gtest/gtest.h>

#include "mesh_fixtures.h"
#include "tbb/global_control.h"

namespace ariso {
namespace {

using testing::SimplexBoundary;
using testing::TetrahedronSurface;
using Topo = MeshTopology;
using Counts = std::vector<int64_t>;

Mesh<3> TriMesh(std::vector<Point<3>> positions, std::vector<Simplex<3>> tris,
                std::array<int64_t, 3> grid_dims = {8, 8, 8}) {
  Mesh<3> m;
  m.positions = std::move(positions);
  m.simplices = std::move(tris);
  m.grid_dims = grid_dims;
  return m;
}

// Unit cube at (1,1,1), vertex x + 2y + 4z; two outward triangles per side.
Mesh<3> CubeSurface() {
  std::vector<Point<3>> p;
  for (int i = 0; i < 8; ++i) {
    p.push_back({static_cast<float>(1 + (i & 1)), static_cast<float>(1 + ((i >> 1) & 1)),
                 static_cast<float>(1 + ((i >> 2) & 1))});
  }
  return TriMesh(p, {{0, 2, 3},
                     {0, 3, 1},  // z = 0, normal -z
                     {4, 5, 7},
                     {4, 7, 6},  // z = 1
                     {0, 1, 5},
                     {0, 5, 4},  // y = 0
                     {2, 6, 7},
                     {2, 7, 3},  // y = 1
                     {0, 4, 6},
                     {0, 6, 2},  // x = 0
                     {1, 3, 7},
                     {1, 7, 5}});  // x = 1
}

template <int D>
Mesh<D> Concat(const Mesh<D>& a, const Mesh<D>& b) {
  Mesh<D> m = a;
  const auto offset = static_cast<uint32_t>(a.positions.size());
  m.positions.insert(m.positions.end(), b.positions.begin(), b.positions.end());
  for (Simplex<D> s : b.simplices) {
    for (uint32_t& v : s) v += offset;
    m.simplices.push_back(s);
  }
  return m;
}

TEST(MeshCheck, EmptyMesh) {
  const Topo t = AnalyzeMesh(Mesh<3>{});
  EXPECT_EQ(t, Topo{});
  EXPECT_TRUE(t.IsClosedManifold());
}

TEST(MeshCheck, TetrahedronSurfaceIsAClosedSphere) {
  const Topo t = AnalyzeMesh(TetrahedronSurface());
  EXPECT_EQ(t.vertices, 4);
  EXPECT_EQ(t.simplices, 4);
  EXPECT_EQ(t.components, 1);
  EXPECT_EQ(t.euler, 2);  // 4 - 6 + 4
  EXPECT_EQ(t.euler_per_component, Counts{2});
  EXPECT_EQ(t.component_simplices, Counts{4});
  EXPECT_TRUE(t.orientation_consistent);
  EXPECT_TRUE(t.IsClosedManifold()) << ToString(t);
}

TEST(MeshCheck, CubeSurfaceIsAClosedSphere) {
  const Topo t = AnalyzeMesh(CubeSurface());
  EXPECT_EQ(t.vertices, 8);
  EXPECT_EQ(t.euler, 2);  // 8 - (12 + 6 diagonals) + 12
  EXPECT_EQ(t.components, 1);
  EXPECT_TRUE(t.IsClosedManifold()) << ToString(t);
}

TEST(MeshCheck, TwoDisjointTetrahedra) {
  Mesh<3> second = TetrahedronSurface();
  for (auto& p : second.positions) p[0] += 3;
  const Topo t = AnalyzeMesh(Concat(TetrahedronSurface(), second));
  EXPECT_EQ(t.components, 2);
  EXPECT_EQ(t.euler, 4);
  EXPECT_EQ(t.euler_per_component, (Counts{2, 2}));
  EXPECT_EQ(t.component_simplices, (Counts{4, 4}));
  EXPECT_TRUE(t.IsClosedManifold());
}

TEST(MeshCheck, ComponentsAreSortedBySize) {
  const Topo t = AnalyzeMesh(Concat(TetrahedronSurface(), Concat(testing::TorusMesh(4), CubeSurface())));
  EXPECT_EQ(t.component_simplices, (Counts{32, 12, 4}));
  EXPECT_EQ(t.euler_per_component, (Counts{0, 2, 2}));
  EXPECT_EQ(t.euler, 4);
}

TEST(MeshCheck, TorusHasEulerZero) {
  const Topo t = AnalyzeMesh(testing::TorusMesh(4));
  EXPECT_EQ(t.vertices, 16);
  EXPECT_EQ(t.simplices, 32);
  EXPECT_EQ(t.euler, 0);  // 16 - 48 + 32
  EXPECT_EQ(t.components, 1);
  EXPECT_TRUE(t.IsClosedManifold()) << ToString(t);
}

// Two triangles (0,1,2), (0,2,3) making the square [x0, x0+1] x [y0, y0+1]
// at height z: 4 outer edges in one triangle each, the diagonal in two.
Mesh<3> Square(float x0, float y0, float z, std::array<int64_t, 3> dims) {
  return TriMesh({{x0, y0, z}, {x0 + 1, y0, z}, {x0 + 1, y0 + 1, z}, {x0, y0 + 1, z}}, {{0, 1, 2}, {0, 2, 3}}, dims);
}

TEST(MeshCheck, OpenSquareOnTheBorderPlane) {
  const Topo t = AnalyzeMesh(Square(1, 1, 0, {4, 4, 4}));  // z == 0
  EXPECT_EQ(t.border_boundary_faces, 4);
  EXPECT_EQ(t.boundary_faces, 0);
  EXPECT_EQ(t.euler, 1);  // 4 - 5 + 2
  EXPECT_TRUE(t.orientation_consistent);
  const Topo top = AnalyzeMesh(Square(1, 1, 3, {4, 4, 4}));  // z == dims - 1
  EXPECT_EQ(top.border_boundary_faces, 4);
  EXPECT_EQ(top.boundary_faces, 0);
}

TEST(MeshCheck, OpenSquareInsideTheGridHasCracks) {
  const Topo t = AnalyzeMesh(Square(1, 1, 1, {4, 4, 4}));
  EXPECT_EQ(t.boundary_faces, 4);
  EXPECT_EQ(t.border_boundary_faces, 0);
  EXPECT_FALSE(t.IsClosedManifold());
}

TEST(MeshCheck, BorderNeedsOneCommonHyperplane) {
  // Square spanning x = 0 .. 1 in a grid 2 wide: the edges at x = 0 and x = 1
  // are on the border, the edges at y = 1 and y = 2 are not.
  const Topo t = AnalyzeMesh(Square(0, 1, 1, {2, 4, 4}));
  EXPECT_EQ(t.border_boundary_faces, 2);
  EXPECT_EQ(t.boundary_faces, 2);
  // An edge from the plane x = 0 to the plane y = 0 is a crack.
  const Topo corner = AnalyzeMesh(TriMesh({{0, 1, 1}, {1, 0, 1}, {1, 1, 1}}, {{0, 1, 2}}, {4, 4, 4}));
  EXPECT_EQ(corner.boundary_faces, 3);
  EXPECT_EQ(corner.border_boundary_faces, 0);
  // Unknown grid dims: no border at all.
  EXPECT_EQ(AnalyzeMesh(Square(1, 1, 0, {0, 0, 0})).boundary_faces, 4);
}

TEST(MeshCheck, FlippedTriangleCountsEachInconsistentEdge) {
  // Square with its second triangle flipped: both use the diagonal 2->0.
  Mesh<3> sq = Square(1, 1, 1, {4, 4, 4});
  sq.simplices[1] = {0, 3, 2};
  Topo t = AnalyzeMesh(sq);
  EXPECT_FALSE(t.orientation_consistent);
  EXPECT_EQ(t.inconsistent_faces, 1);
  EXPECT_EQ(t.boundary_faces, 4);
  EXPECT_EQ(t.euler, 1);
  // A flipped triangle of a closed tetrahedron disagrees on all 3 edges.
  Mesh<3> tet = TetrahedronSurface();
  std::swap(tet.simplices[3][1], tet.simplices[3][2]);
  t = AnalyzeMesh(tet);
  EXPECT_EQ(t.inconsistent_faces, 3);
  EXPECT_EQ(t.nonmanifold_faces, 0);
  EXPECT_EQ(t.boundary_faces, 0);
  EXPECT_EQ(t.euler, 2);
}

TEST(MeshCheck, NonManifoldEdge) {
  // Three triangles on the edge {0, 1}; the other 6 edges are open.
  const Topo t =
      AnalyzeMesh(TriMesh({{1, 1, 1}, {2, 1, 1}, {1, 2, 1}, {1, 1, 2}, {2, 2, 2}}, {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}}));
  EXPECT_EQ(t.nonmanifold_faces, 1);
  EXPECT_EQ(t.boundary_faces, 6);
  EXPECT_EQ(t.inconsistent_faces, 0);  // only faces in exactly two simplices count
  EXPECT_EQ(t.euler, 1);               // 5 - 7 + 3
  EXPECT_EQ(t.components, 1);
}

TEST(MeshCheck, DegenerateTriangles) {
  // A repeated-index triangle on an existing edge changes nothing but its count.
  Mesh<3> m = TetrahedronSurface();
  m.simplices.push_back({0, 0, 1});
  Topo t = AnalyzeMesh(m);
  EXPECT_EQ(t.degenerate_simplices, 1);
  EXPECT_EQ(t.simplices, 5);
  EXPECT_EQ(t.euler, 2);
  EXPECT_EQ(t.boundary_faces, 0);
  EXPECT_TRUE(t.orientation_consistent);
  EXPECT_FALSE(t.IsClosedManifold());
  // On its own it is an edge: a component with Euler 2 - 1 = 1.
  m.positions.push_back({5, 5, 5});
  m.positions.push_back({6, 5, 5});
  m.simplices.back() = {4, 5, 4};
  t = AnalyzeMesh(m);
  EXPECT_EQ(t.components, 2);
  EXPECT_EQ(t.component_simplices, (Counts{4, 1}));
  EXPECT_EQ(t.euler_per_component, (Counts{2, 1}));
  EXPECT_EQ(t.vertices, 6);
  // All three the same: a lone vertex.
  m.simplices.back() = {4, 4, 4};
  t = AnalyzeMesh(m);
  EXPECT_EQ(t.euler_per_component, (Counts{2, 1}));
  EXPECT_EQ(t.vertices, 5);
}

TEST(MeshCheck, DuplicateTriangleCountsOnceInEuler) {
  Mesh<3> m = TetrahedronSurface();
  m.simplices.push_back(m.simplices[0]);
  const Topo t = AnalyzeMesh(m);
  EXPECT_EQ(t.euler, 2);
  EXPECT_EQ(t.nonmanifold_faces, 3);  // its edges are now in 3 triangles
}

TEST(MeshCheck, InvalidIndicesAreCountedAndIgnored) {
  Mesh<3> m = TetrahedronSurface();
  m.simplices.push_back({0, 1, 99});
  const Topo t = AnalyzeMesh(m);
  EXPECT_EQ(t.invalid_simplices, 1);
  EXPECT_EQ(t.simplices, 5);
  EXPECT_EQ(t.euler, 2);
  EXPECT_EQ(t.component_simplices, Counts{4});
  EXPECT_FALSE(t.IsClosedManifold());
}

// ---- 4D ----------------------------------------------------------------

Mesh<4> TetMeshOf(std::vector<Point<4>> positions, std::vector<Simplex<4>> tets,
                  std::array<int64_t, 4> dims = {8, 8, 8, 8}) {
  Mesh<4> m;
  m.positions = std::move(positions);
  m.simplices = std::move(tets);
  m.grid_dims = dims;
  return m;
}

double Det4(const std::array<std::array<double, 4>, 4>& m) {
  double det = 0;
  for (int c = 0; c < 4; ++c) {
    double minor[3][3];
    for (int r = 1; r < 4; ++r) {
      for (int k = 0, cc = 0; k < 4; ++k) {
        if (k != c) minor[r - 1][cc++] = m[r][k];
      }
    }
    const double d3 = minor[0][0] * (minor[1][1] * minor[2][2] - minor[1][2] * minor[2][1]) -
                      minor[0][1] * (minor[1][0] * minor[2][2] - minor[1][2] * minor[2][0]) +
                      minor[0][2] * (minor[1][0] * minor[2][1] - minor[1][1] * minor[2][0]);
    det += (c % 2 == 0 ? 1 : -1) * m[0][c] * d3;
  }
  return det;
}

// Boundary of the unit tesseract at (1,1,1,1): each of its 8 cubic facets
// cut into the 6 Kuhn tetrahedra 0, e_a, e_a + e_b, e_a + e_b + e_c (these
// agree on shared squares), each oriented so that (v1 - v0, v2 - v0,
// v3 - v0, outward normal) is positive. A 3-sphere: V = 16, E = 32 + 24 + 8,
// F = 48 + 48, T = 48, Euler 0.
Mesh<4> TesseractBoundary() {
  Mesh<4> m;
  m.grid_dims = {8, 8, 8, 8};
  for (uint32_t i = 0; i < 16; ++i) {
    Point<4> p;
    for (int a = 0; a < 4; ++a) p[a] = static_cast<float>(1 + ((i >> a) & 1));
    m.positions.push_back(p);
  }
  for (int axis = 0; axis < 4; ++axis) {
    for (uint32_t side = 0; side < 2; ++side) {
      std::array<int, 3> free;
      for (int a = 0, k = 0; a < 4; ++a) {
        if (a != axis) free[k++] = a;
      }
      std::array<int, 3> perm = {0, 1, 2};
      do {
        Simplex<4> t;
        uint32_t v = side << axis;
        t[0] = v;
        for (int k = 0; k < 3; ++k) t[k + 1] = v |= 1u << free[perm[k]];
        std::array<std::array<double, 4>, 4> rows{};
        for (int r = 0; r < 3; ++r) {
          for (int a = 0; a < 4; ++a) rows[r][a] = m.positions[t[r + 1]][a] - m.positions[t[0]][a];
        }
        rows[3][axis] = side == 1 ? 1 : -1;
        if (Det4(rows) < 0) std::swap(t[2], t[3]);
        m.simplices.push_back(t);
      } while (std::next_permutation(perm.begin(), perm.end()));
    }
  }
  return m;
}

TEST(MeshCheck, FourSimplexBoundaryIsAClosed3Sphere) {
  const Topo t = AnalyzeMesh(SimplexBoundary());
  EXPECT_EQ(t.vertices, 5);
  EXPECT_EQ(t.euler, 0);  // 5 - 10 + 10 - 5
  EXPECT_EQ(t.components, 1);
  EXPECT_TRUE(t.IsClosedManifold()) << ToString(t);
}

TEST(MeshCheck, LoneTetHasFourOpenTriangles) {
  // In the hyperplane w = 1 of a grid 3 steps long in w: cracks.
  const std::vector<Point<4>> p = {{1, 1, 1, 1}, {2, 1, 1, 1}, {1, 2, 1, 1}, {1, 1, 2, 1}};
  Topo t = AnalyzeMesh(TetMeshOf(p, {{0, 1, 2, 3}}, {4, 4, 4, 3}));
  EXPECT_EQ(t.boundary_faces, 4);
  EXPECT_EQ(t.border_boundary_faces, 0);
  EXPECT_EQ(t.euler, 1);  // 4 - 6 + 4 - 1
  // With w = 1 the last time step, all four lie on the border.
  t = AnalyzeMesh(TetMeshOf(p, {{0, 1, 2, 3}}, {4, 4, 4, 2}));
  EXPECT_EQ(t.border_boundary_faces, 4);
  EXPECT_EQ(t.boundary_faces, 0);
}

TEST(MeshCheck, TesseractBoundary) {
  Mesh<4> m = TesseractBoundary();
  Topo t = AnalyzeMesh(m);
  EXPECT_EQ(t.vertices, 16);
  EXPECT_EQ(t.simplices, 48);
  EXPECT_EQ(t.euler, 0);
  EXPECT_EQ(t.components, 1);
  EXPECT_TRUE(t.IsClosedManifold()) << ToString(t);
  // One flipped tet disagrees with its four neighbours.
  std::swap(m.simplices[7][0], m.simplices[7][1]);
  t = AnalyzeMesh(m);
  EXPECT_EQ(t.inconsistent_faces, 4);
  EXPECT_FALSE(t.orientation_consistent);
  EXPECT_EQ(t.boundary_faces + t.nonmanifold_faces, 0);
  EXPECT_EQ(t.euler, 0);
}

TEST(MeshCheck, FlippedTetInSimplexBoundary) {
  Mesh<4> m = SimplexBoundary();
  std::swap(m.simplices[2][2], m.simplices[2][3]);
  EXPECT_EQ(AnalyzeMesh(m).inconsistent_faces, 4);
}

TEST(MeshCheck, DegenerateTet) {
  Mesh<4> m = SimplexBoundary();
  m.simplices.push_back({0, 1, 1, 2});  // the existing triangle {0, 1, 2}
  const Topo t = AnalyzeMesh(m);
  EXPECT_EQ(t.degenerate_simplices, 1);
  EXPECT_EQ(t.euler, 0);
  EXPECT_EQ(t.boundary_faces + t.nonmanifold_faces + t.inconsistent_faces, 0);
}

// ---- Invariance ----------------------------------------------------------

// Renumbers vertices, shuffles simplices and applies an even permutation to
// each simplex's vertices.
template <int D>
Mesh<D> Scramble(const Mesh<D>& in, uint32_t seed) {
  std::mt19937 rng(seed);
  std::vector<uint32_t> ids(in.positions.size());
  std::iota(ids.begin(), ids.end(), 0u);
  std::shuffle(ids.begin(), ids.end(), rng);
  Mesh<D> out = in;
  for (size_t i = 0; i < ids.size(); ++i) out.positions[ids[i]] = in.positions[i];
  std::shuffle(out.simplices.begin(), out.simplices.end(), rng);
  for (Simplex<D>& s : out.simplices) {
    std::array<int, D> perm;
    std::iota(perm.begin(), perm.end(), 0);
    std::shuffle(perm.begin(), perm.end(), rng);
    int inversions = 0;
    for (int i = 0; i < D; ++i) {
      for (int j = i + 1; j < D; ++j) inversions += perm[i] > perm[j];
    }
    if (inversions % 2 != 0) std::swap(perm[0], perm[1]);
    Simplex<D> t;
    for (int k = 0; k < D; ++k) t[k] = s[perm[k]] < ids.size() ? ids[s[perm[k]]] : s[perm[k]];
    s = t;
  }
  return out;
}

template <int D>
void ExpectInvariant(const Mesh<D>& m) {
  const Topo want = AnalyzeMesh(m);
  for (uint32_t seed = 1; seed <= 5; ++seed) {
    EXPECT_EQ(AnalyzeMesh(Scramble(m, seed)), want) << "seed " << seed << ": " << ToString(want);
  }
}

TEST(MeshCheck, InvariantUnderRenumberingAndEvenPermutations) {
  ExpectInvariant(testing::TorusMesh(5));
  ExpectInvariant(CubeSurface());
  Mesh<3> messy = Concat(Concat(TetrahedronSurface(), Square(0, 1, 1, {2, 4, 4})), testing::TorusMesh(3));
  messy.simplices.push_back({0, 0, 1});
  messy.simplices.push_back({0, 1, 4});  // non-manifold edge {0, 1}
  messy.simplices.push_back({5, 6, 7});
  std::swap(messy.simplices[9][0], messy.simplices[9][1]);
  ExpectInvariant(messy);
  Mesh<4> tess = TesseractBoundary();
  std::swap(tess.simplices[3][0], tess.simplices[3][1]);
  tess.simplices.pop_back();
  ExpectInvariant(tess);
  ExpectInvariant(Concat(SimplexBoundary(), TesseractBoundary()));
}

TEST(MeshCheck, ResultDoesNotDependOnThreadCount) {
  // Big enough for many parallel chunks, with every kind of defect.
  Mesh<3> m = testing::TorusMesh(300);
  std::mt19937 rng(7);
  std::uniform_int_distribution<uint32_t> pick(0, static_cast<uint32_t>(m.positions.size() - 1));
  std::uniform_int_distribution<size_t> tri(0, m.simplices.size() - 1);
  for (int i = 0; i < 500; ++i) {
    Simplex<3>& t = m.simplices[tri(rng)];
    std::swap(t[0], t[1]);                                     // flipped: inconsistent edges
    m.simplices.push_back({t[0], t[2], pick(rng)});            // a third triangle on an edge
    m.simplices.push_back({pick(rng), pick(rng), pick(rng)});  // open, mostly
  }
  m = Scramble(m, 3);
  Mesh<4> m4 = TesseractBoundary();
  for (int i = 0; i < 11; ++i) m4 = Concat(m4, m4);  // 2048 copies, 98304 tets
  m4 = Scramble(m4, 4);

  std::vector<Topo> three, four;
  for (int threads : {1, 2, 4}) {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<size_t>(threads));
    three.push_back(AnalyzeMesh(m));
    four.push_back(AnalyzeMesh(m4));
  }
  EXPECT_EQ(three[0], three[1]);
  EXPECT_EQ(three[0], three[2]);
  EXPECT_EQ(four[0], four[1]);
  EXPECT_EQ(four[0], four[2]);
  EXPECT_EQ(four[0].components, 2048);
  EXPECT_EQ(four[0].euler, 0);
  EXPECT_TRUE(four[0].IsClosedManifold());
  EXPECT_GT(three[0].nonmanifold_faces, 0);
  EXPECT_GT(three[0].inconsistent_faces, 0);
  EXPECT_GT(three[0].boundary_faces, 0);
}

}  // namespace
}  // namespace ariso
