// Checks of the generated convex-hull tables (docs/design.md §2.4), exhaustively
// for both dimensions:
//  (a) every entry is a manifold patch whose boundary lies on the cube
//      boundary, using exactly the bipolar edges;
//  (b) neighbouring cubes that agree on their shared facet put identical,
//      oppositely induced simplices on it;
//  (c) orientation is consistent inside every entry and points from + to -.
#include "ariso/base/iso_table.h"

#include <algorithm>
#include <array>
#include <functional>
#include <map>
#include <set>
#include <vector>

#include <gtest/gtest.h>

#include "ariso/base/cube.h"
#include "dimension_test_util.h"
#include "tablegen/exact_geometry.h"

namespace ariso {
namespace {

using tablegen::Det;
template <int D>
using IVec = tablegen::IPoint<D>;

// Doubled coordinates: corners in {0,2}^D, midpoints with one coordinate 1.
template <int D>
IVec<D> Corner2(int c) {
  IVec<D> p{};
  for (int a = 0; a < D; ++a) p[a] = (c >> a & 1) * 2;
  return p;
}
template <int D>
IVec<D> Midpoint2(int e) {
  IVec<D> p = Corner2<D>(CubeEdges<D>()[e].lo);
  p[CubeEdges<D>()[e].axis] = 1;
  return p;
}

// The normal n of an oriented simplex: det(p1-p0, ..., p_{D-1}-p0, x) = n . x.
template <int D>
IVec<D> SimplexNormal(const uint8_t* s) {
  IVec<D> n{};
  for (int i = 0; i < D; ++i) {
    std::array<std::array<int64_t, D>, D> m{};
    for (int r = 1; r < D; ++r) {
      const IVec<D> p = Midpoint2<D>(s[r]), q = Midpoint2<D>(s[0]);
      for (int c = 0; c < D; ++c) m[r - 1][c] = p[c] - q[c];
    }
    m[D - 1][i] = 1;
    n[i] = Det<D>(m);
  }
  return n;
}

// A codimension-1 face as its sorted edge indices plus the sign of the
// orientation the simplex induces on it.
template <int D>
struct OrientedFace {
  std::array<uint8_t, D - 1> verts;
  int sign;
};

template <int D>
std::vector<OrientedFace<D>> Faces(const uint8_t* s) {
  std::vector<OrientedFace<D>> faces;
  for (int skip = 0; skip < D; ++skip) {
    OrientedFace<D> f{};
    for (int i = 0, k = 0; i < D; ++i) {
      if (i != skip) f.verts[k++] = s[i];
    }
    int sign = skip % 2 ? -1 : 1;
    // Bubble sort, tracking the permutation parity.
    for (int i = 0; i < D - 1; ++i) {
      for (int j = 0; j + 1 < D - 1 - i; ++j) {
        if (f.verts[j] > f.verts[j + 1]) {
          std::swap(f.verts[j], f.verts[j + 1]);
          sign = -sign;
        }
      }
    }
    f.sign = sign;
    faces.push_back(f);
  }
  return faces;
}

template <int D>
bool IsBipolar(uint32_t labels, int e) {
  return ((labels >> CubeEdges<D>()[e].lo) & 1) != ((labels >> CubeEdges<D>()[e].hi) & 1);
}

// Does the midpoint of edge e lie on the cube facet x_axis = side?
template <int D>
bool OnFacet(int e, int axis, int side) {
  return CubeEdges<D>()[e].axis != axis && ((CubeEdges<D>()[e].lo >> axis) & 1) == side;
}

template <int D>
void CheckEntry(uint32_t labels) {
  SCOPED_TRACE(::testing::Message() << D << "D labelling " << labels);
  const IsoPatch<D> patch = LookupPatch<D>(labels);
  const uint32_t all = (1ull << (1 << D)) - 1;
  ASSERT_EQ(patch.size == 0, labels == 0 || labels == all);

  std::set<int> used;
  std::map<std::array<uint8_t, D - 1>, std::vector<int>> face_signs;
  std::map<int, std::vector<uint32_t>> star;  // vertex -> simplices containing it
  for (uint32_t i = 0; i < patch.size; ++i) {
    const uint8_t* s = patch.simplex(i);
    for (int k = 0; k < D; ++k) {
      ASSERT_LT(s[k], kCubeEdges<D>);
      ASSERT_TRUE(IsBipolar<D>(labels, s[k])) << "vertex on a non-bipolar edge";
      used.insert(s[k]);
      star[s[k]].push_back(i);
    }
    // (c) the normal points from + to -: every + corner and every patch vertex
    // lies on the closed negative side of the simplex's hyperplane.
    const IVec<D> n = SimplexNormal<D>(s);
    const IVec<D> p0 = Midpoint2<D>(s[0]);
    auto side = [&](const IVec<D>& p) {
      int64_t d = 0;
      for (int a = 0; a < D; ++a) d += n[a] * (p[a] - p0[a]);
      return d;
    };
    ASSERT_TRUE(std::any_of(n.begin(), n.end(), [](int64_t v) { return v != 0; })) << "degenerate simplex";
    bool strict = false;
    for (int c = 0; c < kCubeCorners<D>; ++c) {
      if (!(labels >> c & 1)) continue;
      const int64_t d = side(Corner2<D>(c));
      ASSERT_LE(d, 0) << "a + corner lies on the outer side of simplex " << i;
      strict |= d < 0;
    }
    for (int e = 0; e < kCubeEdges<D>; ++e) {
      if (IsBipolar<D>(labels, e)) {
        ASSERT_LE(side(Midpoint2<D>(e)), 0);
      }
    }
    ASSERT_TRUE(strict);
    for (const auto& f : Faces<D>(s)) face_signs[f.verts].push_back(f.sign);
  }
  // (a) every bipolar edge carries a patch vertex.
  for (int e = 0; e < kCubeEdges<D>; ++e) ASSERT_EQ(IsBipolar<D>(labels, e), used.count(e) == 1) << "edge " << e;
  // (a) faces in one simplex lie on the cube boundary, none in more than two;
  // (c) faces in two simplices are induced with opposite signs.
  for (const auto& [verts, signs] : face_signs) {
    ASSERT_LE(signs.size(), 2u) << "non-manifold face";
    if (signs.size() == 2) {
      ASSERT_EQ(signs[0], -signs[1]) << "inconsistent orientation inside the patch";
      continue;
    }
    bool on_boundary = false;
    for (int a = 0; a < D && !on_boundary; ++a) {
      for (int s = 0; s < 2 && !on_boundary; ++s) {
        on_boundary = std::all_of(verts.begin(), verts.end(), [&](uint8_t e) { return OnFacet<D>(e, a, s); });
      }
    }
    ASSERT_TRUE(on_boundary) << "a boundary face of the patch lies inside the cube";
  }
  // (a) manifold at vertices: the simplices around each vertex are connected
  // through faces containing it (a disk or half-disk, not a pinch).
  for (const auto& [v, simplices] : star) {
    std::vector<int> comp(simplices.size());
    for (size_t i = 0; i < comp.size(); ++i) comp[i] = static_cast<int>(i);
    std::function<int(int)> find = [&](int x) { return comp[x] == x ? x : comp[x] = find(comp[x]); };
    for (size_t i = 0; i < simplices.size(); ++i) {
      for (size_t j = i + 1; j < simplices.size(); ++j) {
        const uint8_t* a = patch.simplex(simplices[i]);
        const uint8_t* b = patch.simplex(simplices[j]);
        int shared = 0;
        for (int x = 0; x < D; ++x) shared += static_cast<int>(std::count(b, b + D, a[x]));
        if (shared == D - 1) comp[find(static_cast<int>(i))] = find(static_cast<int>(j));
      }
    }
    int roots = 0;
    for (size_t i = 0; i < comp.size(); ++i) roots += find(static_cast<int>(i)) == static_cast<int>(i);
    ASSERT_EQ(roots, 1) << "the patch is pinched at the vertex on edge " << v;
  }
}

template <class T>
class IsoTable : public ::testing::Test {};
TYPED_TEST_SUITE(IsoTable, testing::Dimensions);

TYPED_TEST(IsoTable, EveryEntryIsAnOrientedManifoldPatch) {
  constexpr int D = TypeParam::kDim;
  for (uint32_t labels = 0; labels < kIsoTableCases<D>; ++labels) {
    CheckEntry<D>(labels);
    if (this->HasFatalFailure()) return;
  }
}

TEST(IsoTable, SingleCornerGivesOneSimplexAwayFromIt) {
  // One + corner: the patch is the simplex of its D edge midpoints.
  EXPECT_EQ(LookupPatch<3>(1).size, 1u);
  EXPECT_EQ(LookupPatch<4>(1).size, 1u);
  EXPECT_EQ(LookupPatch<3>(0xfe).size, 1u);
  // Two + corners along an edge: a quad, two triangles.
  EXPECT_EQ(LookupPatch<3>(0x03).size, 2u);
}

// (b) For every facet labelling, all cubes with that labelling on a facet
// put the same simplices on it, and the two sides of a shared facet induce
// opposite orientations, so the assembled mesh is closed and oriented.
template <int D>
void CheckNeighbourConsistency() {
  // Boundary faces on facet (axis, side) in facet-local form: vertices as
  // (lower corner within the facet, axis within the facet).
  using FacetFace = std::pair<std::vector<std::pair<int, int>>, int>;
  std::vector<std::map<uint32_t, std::set<FacetFace>>> expected(D);
  int64_t pairs_checked = 0;
  for (uint32_t labels = 0; labels < kIsoTableCases<D>; ++labels) {
    const IsoPatch<D> patch = LookupPatch<D>(labels);
    std::map<std::array<uint8_t, D - 1>, std::vector<int>> face_signs;
    for (uint32_t i = 0; i < patch.size; ++i) {
      for (const auto& f : Faces<D>(patch.simplex(i))) face_signs[f.verts].push_back(f.sign);
    }
    for (int a = 0; a < D; ++a) {
      for (int s = 0; s < 2; ++s) {
        uint32_t facet_labels = 0;
        for (int c = 0, k = 0; c < kCubeCorners<D>; ++c) {
          if ((c >> a & 1) != s) continue;
          facet_labels |= ((labels >> c) & 1u) << k++;
        }
        std::set<FacetFace> faces;
        for (const auto& [verts, signs] : face_signs) {
          if (signs.size() != 1) continue;
          if (!std::all_of(verts.begin(), verts.end(), [&](uint8_t e) { return OnFacet<D>(e, a, s); })) continue;
          std::vector<std::pair<int, int>> local;
          for (uint8_t e : verts) {
            const CubeEdge& edge = CubeEdges<D>()[e];
            const int lo = (edge.lo & ((1 << a) - 1)) | ((edge.lo >> (a + 1)) << a);
            local.push_back({lo, edge.axis < a ? edge.axis : edge.axis - 1});
          }
          // The orientation seen from the far cube is the opposite one.
          faces.insert({local, s == 0 ? signs[0] : -signs[0]});
        }
        auto [it, inserted] = expected[a].try_emplace(facet_labels, faces);
        ++pairs_checked;
        if (!inserted) {
          ASSERT_EQ(it->second, faces) << D << "D: labelling " << labels << " disagrees on facet axis " << a << " side "
                                       << s << " with an earlier cube";
        }
      }
    }
  }
  // Every facet labelling occurs on both sides of every axis.
  for (int a = 0; a < D; ++a) EXPECT_EQ(expected[a].size(), 1u << (1 << (D - 1)));
  EXPECT_EQ(pairs_checked, int64_t{2} * D * kIsoTableCases<D>);
}

TYPED_TEST(IsoTable, NeighboursAgreeOnSharedFacets) { CheckNeighbourConsistency<TypeParam::kDim>(); }

}  // namespace
}  // namespace ariso
