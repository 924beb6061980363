#include "ariso/extract/extract_full.h"

#include <algorithm>
#include <map>
#include <random>
#include <tuple>

#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include "ariso/base/cube.h"
#include "ariso/base/iso_table.h"
#include "ariso/base/synthetic.h"
#include "dimension_test_util.h"
#include "test_util.h"

namespace ariso {
namespace {

template <int D>
Grid<D> RandomField(std::mt19937_64& rng, const std::array<int64_t, D>& dims) {
  // A few random blobs plus noise: surfaces of every kind of local shape.
  int64_t n = 1;
  for (int64_t d : dims) n *= d;
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<std::array<double, D + 1>> blobs(3);
  for (auto& b : blobs) {
    for (auto& x : b) x = u(rng);
  }
  const double noise = std::abs(u(rng)) * 0.5;
  std::vector<float> v(static_cast<size_t>(n));
  for (int64_t i = 0; i < n; ++i) {
    int64_t rest = i;
    double f = 0;
    std::array<double, D> p{};
    for (int a = 0; a < D; ++a) {
      p[a] = static_cast<double>(rest % dims[a]) / static_cast<double>(dims[a]) * 2 - 1;
      rest /= dims[a];
    }
    for (const auto& b : blobs) {
      double d2 = 0;
      for (int a = 0; a < D; ++a) d2 += (p[a] - b[a]) * (p[a] - b[a]);
      f += b[D] * std::exp(-3 * d2);
    }
    v[static_cast<size_t>(i)] = static_cast<float>(f + noise * u(rng));
  }
  return *MakeGrid<D>(dims, std::move(v));
}

// A direct per-cube extraction that welds through a map keyed by grid edge:
// the reference the fast four-pass code must reproduce exactly.
template <int D>
Mesh<D> ReferenceExtract(const Grid<D>& g, double iso) {
  Mesh<D> mesh;
  std::map<std::pair<int64_t, int>, uint32_t> vertex_of_edge;
  const auto stride = g.strides();
  std::array<int64_t, D> p{};
  const int64_t cubes = [&] {
    int64_t n = 1;
    for (int a = 0; a < D; ++a) n *= g.dims[a] - 1;
    return n;
  }();
  for (int64_t c = 0; c < cubes; ++c) {
    int64_t rest = c;
    for (int a = 0; a < D; ++a) {
      p[a] = rest % (g.dims[a] - 1);
      rest /= g.dims[a] - 1;
    }
    const int64_t base = g.Index(p);
    auto corner_index = [&](int corner) {
      int64_t i = base;
      for (int a = 0; a < D; ++a) i += (corner >> a & 1) * stride[a];
      return i;
    };
    uint32_t labels = 0;
    for (int corner = 0; corner < kCubeCorners<D>; ++corner) {
      if (g.Value(corner_index(corner)) > iso) labels |= 1u << corner;
    }
    const IsoPatch<D> patch = LookupPatch<D>(labels);
    for (uint32_t s = 0; s < patch.size; ++s) {
      Simplex<D> simplex{};
      for (int k = 0; k < D; ++k) {
        const CubeEdge& e = CubeEdges<D>()[patch.simplex(s)[k]];
        const int64_t i0 = corner_index(e.lo);
        auto [it, fresh] = vertex_of_edge.try_emplace({i0, e.axis}, static_cast<uint32_t>(mesh.positions.size()));
        if (fresh) {
          const double f0 = g.Value(i0), f1 = g.Value(i0 + stride[e.axis]);
          Point<D> pos{};
          for (int a = 0; a < D; ++a) pos[a] = static_cast<float>(p[a] + (e.lo >> a & 1));
          pos[e.axis] = static_cast<float>(static_cast<double>(p[e.axis]) + (iso - f0) / (f1 - f0));
          mesh.positions.push_back(pos);
        }
        simplex[k] = it->second;
      }
      mesh.simplices.push_back(simplex);
    }
  }
  return mesh;
}

// Simplices as position tuples, each rotated into a canonical order by an
// even permutation, so that orientation is part of the comparison.
template <int D>
std::vector<std::array<Point<D>, D>> Canonical(const Mesh<D>& m) {
  std::vector<std::array<Point<D>, D>> out;
  for (const auto& s : m.simplices) {
    std::array<Point<D>, D> t{};
    for (int k = 0; k < D; ++k) t[k] = m.positions[s[k]];
    // Sort with swaps, then undo parity with one final swap of the last two.
    bool odd = false;
    for (int i = 0; i < D; ++i) {
      for (int j = 0; j + 1 < D - i; ++j) {
        if (t[j + 1] < t[j]) {
          std::swap(t[j], t[j + 1]);
          odd = !odd;
        }
      }
    }
    if (odd) std::swap(t[D - 2], t[D - 1]);
    out.push_back(t);
  }
  std::sort(out.begin(), out.end());
  return out;
}

template <int D>
Mesh<D> Extract(const Grid<D>& g, double iso, bool normals = false) {
  auto mesh = ExtractFull(g, *ComputeSignLabels(g, iso), iso, {.normals = normals});
  EXPECT_TRUE(mesh.ok()) << mesh.status();
  return *std::move(mesh);
}

// Against the per-cube reference on random fields: in 3D up to 70 wide (rows
// cross the 64-bit word boundary), in 4D thin in y, z, t.
template <class T>
class ExtractFullRandom : public ::testing::Test {};
TYPED_TEST_SUITE(ExtractFullRandom, testing::Dimensions);
TYPED_TEST(ExtractFullRandom, MatchesPerCubeReference) {
  constexpr int D = TypeParam::kDim;
  std::mt19937_64 rng(D == 3 ? 11 : 12);
  std::uniform_int_distribution<int64_t> size(2, D == 3 ? 70 : 9);
  for (int trial = 0; trial < (D == 3 ? 60 : 40); ++trial) {
    std::array<int64_t, D> dims;
    if constexpr (D == 3) {
      dims = {size(rng), size(rng) % 12 + 2, size(rng) % 12 + 2};
    } else {
      dims = {size(rng) * 8 - 6, size(rng), size(rng), size(rng)};
    }
    const Grid<D> g = RandomField<D>(rng, dims);
    const double iso = std::uniform_real_distribution<double>(-0.3, 0.3)(rng);
    SCOPED_TRACE(::testing::Message() << "trial " << trial << " dims " << ::testing::PrintToString(dims));
    const Mesh<D> fast = Extract(g, iso);
    const Mesh<D> ref = ReferenceExtract(g, iso);
    ASSERT_EQ(fast.positions.size(), ref.positions.size());
    ASSERT_EQ(Canonical(fast), Canonical(ref));
  }
}

TEST(ExtractFull, SameMeshForOneAndTwoThreads) {
  for (const char* spec : {"synth:gyroid:67,50,41:0.3:5", "synth:moving-spheres:30,27,25,9:0.05:2"}) {
    SCOPED_TRACE(spec);
    const Volume v = *ParseSyntheticSpec(spec);
    std::visit(
        [](const auto& g) {
          const double iso = g.kDim == 3 ? 0.0 : 0.5;
          using M = decltype(Extract(g, iso));
          M one, two;
          tbb::task_arena(1).execute([&] { one = Extract(g, iso, true); });
          tbb::task_arena(2).execute([&] { two = Extract(g, iso, true); });
          ASSERT_GT(one.simplices.size(), 1000u);
          EXPECT_EQ(one.positions, two.positions);
          EXPECT_EQ(one.normals, two.normals);
          EXPECT_EQ(one.simplices, two.simplices);
        },
        v);
  }
}

TEST(ExtractFull, NormalsPointFromPlusToMinus) {
  // For a ball, + is inside: normals point outward, along the position.
  const Grid<3> g = std::get<Grid<3>>(*ParseSyntheticSpec("synth:sphere:33"));
  const Mesh<3> m = Extract(g, 0.0, true);
  ASSERT_EQ(m.normals.size(), m.positions.size());
  for (size_t i = 0; i < m.positions.size(); ++i) {
    double dot = 0, len = 0;
    for (int a = 0; a < 3; ++a) {
      const double r = m.positions[i][a] - 16.0;
      dot += r * m.normals[i][a];
      len += m.normals[i][a] * m.normals[i][a];
    }
    EXPECT_GT(dot, 0);
    EXPECT_NEAR(len, 1.0, 1e-5);
  }
  // Triangles agree with the normals: (b - a) x (c - a) points outward too.
  for (const auto& t : m.simplices) {
    std::array<double, 3> u{}, w{}, c{};
    for (int a = 0; a < 3; ++a) {
      u[a] = m.positions[t[1]][a] - m.positions[t[0]][a];
      w[a] = m.positions[t[2]][a] - m.positions[t[0]][a];
      c[a] = m.positions[t[0]][a] - 16.0;
    }
    const double nx = u[1] * w[2] - u[2] * w[1], ny = u[2] * w[0] - u[0] * w[2], nz = u[0] * w[1] - u[1] * w[0];
    EXPECT_GE(nx * c[0] + ny * c[1] + nz * c[2], 0);
  }
}

TEST(ExtractFull, VerticesInterpolateOnTheirEdge) {
  // A linear ramp along x: every vertex sits exactly where f = iso.
  std::vector<float> v;
  for (int z = 0; z < 4; ++z) {
    for (int y = 0; y < 5; ++y) {
      for (int x = 0; x < 6; ++x) v.push_back(static_cast<float>(x) * 2.0f + 0.25f * static_cast<float>(y));
    }
  }
  const Grid<3> g = *MakeGrid<3>({6, 5, 4}, v);
  const Mesh<3> m = Extract(g, 5.3);
  ASSERT_FALSE(m.positions.empty());
  for (const auto& p : m.positions) EXPECT_NEAR(p[0] * 2.0 + 0.25 * p[1], 5.3, 1e-5);
}

TEST(ExtractFull, RejectsNonFiniteIsovalue) {
  const Grid<3> g = std::get<Grid<3>>(*ParseSyntheticSpec("synth:sphere:8"));
  const auto m = ExtractFull(g, *ComputeSignLabels(g, 0.0), std::nan(""));
  EXPECT_EQ(m.status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(ExtractFull, CancelledByMonitor) {
  struct Cancel : Monitor {
    bool Cancelled() const override { return true; }
  } cancel;
  const Grid<3> g = std::get<Grid<3>>(*ParseSyntheticSpec("synth:sphere:20"));
  const auto m = ExtractFull(g, *ComputeSignLabels(g, 0.0), 0.0, {}, &cancel);
  EXPECT_EQ(m.status().code(), absl::StatusCode::kCancelled);
}

TEST(ExtractFull, DegenerateGridsGiveEmptyMeshes) {
  for (const std::array<int64_t, 3> dims : {std::array<int64_t, 3>{1, 5, 5}, {5, 1, 5}, {5, 5, 1}}) {
    std::vector<float> v(25);
    for (size_t i = 0; i < v.size(); ++i) v[i] = static_cast<float>(i % 3);
    const Grid<3> g = *MakeGrid<3>(dims, v);
    EXPECT_TRUE(Extract(g, 0.5).simplices.empty());
  }
}

}  // namespace
}  // namespace ariso
