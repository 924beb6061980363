// Random fields and topology comparisons for the adaptive tests.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <random>
#include <utility>

#include <gtest/gtest.h>

#include "ariso/analysis/mesh_check.h"
#include "ariso/base/grid.h"
#include "ariso/extract/isosurface.h"

namespace ariso::testing {

// The number of trials of a property test: $ARISO_ADAPTIVE_TRIALS, else
// `default_count`.
inline int Trials(int default_count) {
  const char* env = std::getenv("ARISO_ADAPTIVE_TRIALS");
  return env != nullptr ? std::atoi(env) : default_count;
}

// Runs `check(seed)` for `trials` seeds from `base`, or only $ARISO_ADAPTIVE_SEED.
template <class F>
void ForEachSeed(uint64_t base, int trials, F check) {
  if (const char* env = std::getenv("ARISO_ADAPTIVE_SEED")) {
    check(std::strtoull(env, nullptr, 10));
    return;
  }
  for (int t = 0; t < trials && !::testing::Test::HasFailure(); ++t) check(base + static_cast<uint64_t>(t));
}

// A smooth random field (a few Gaussian blobs of both signs) plus uniform
// noise of amplitude `noise`, sizes in [min_size, max_size] per axis, except
// 2 vertices (one cube) along `thin_axis` when that is >= 0.
template <int D>
Grid<D> RandomField(std::mt19937_64& rng, int64_t min_size, int64_t max_size, double noise, int thin_axis = -1) {
  std::array<int64_t, D> dims{};
  for (auto& d : dims) d = std::uniform_int_distribution<int64_t>(min_size, max_size)(rng);
  if (thin_axis >= 0) dims[static_cast<size_t>(thin_axis)] = 2;
  int64_t n = 1;
  for (auto d : dims) n *= d;
  struct Blob {
    std::array<double, D> c;
    double r, w;
  };
  std::vector<Blob> blobs(std::uniform_int_distribution<int>(1, 5)(rng));
  for (auto& b : blobs) {
    for (int a = 0; a < D; ++a)
      b.c[a] = std::uniform_real_distribution<double>(0, static_cast<double>(dims[a] - 1))(rng);
    b.r = std::uniform_real_distribution<double>(
        1.5, 0.4 * static_cast<double>(*std::max_element(dims.begin(), dims.end())))(rng);
    b.w = std::uniform_real_distribution<double>(-1, 1)(rng);
  }
  std::uniform_real_distribution<double> u(-noise, noise);
  std::vector<float> v(static_cast<size_t>(n));
  for (int64_t i = 0; i < n; ++i) {
    int64_t rest = i;
    std::array<double, D> p{};
    for (int a = 0; a < D; ++a) {
      p[a] = static_cast<double>(rest % dims[a]);
      rest /= dims[a];
    }
    double f = 0;
    for (const auto& b : blobs) {
      double r2 = 0;
      for (int a = 0; a < D; ++a) r2 += (p[a] - b.c[a]) * (p[a] - b.c[a]);
      f += b.w * std::exp(-r2 / (2 * b.r * b.r));
    }
    v[static_cast<size_t>(i)] = static_cast<float>(f + u(rng));
  }
  return *MakeGrid<D>(dims, std::move(v));
}

// R - |x - centre| + U(-noise, noise) on a grid of `dims` vertices.
template <int D>
Grid<D> NoisyDistanceField(std::mt19937_64& rng, const std::array<int64_t, D>& dims,
                           const std::array<double, D>& centre, double radius, double noise) {
  int64_t n = 1;
  for (auto d : dims) n *= d;
  std::uniform_real_distribution<double> u(-noise, noise);
  std::vector<float> v(static_cast<size_t>(n));
  for (int64_t i = 0; i < n; ++i) {
    int64_t rest = i;
    double r2 = 0;
    for (int a = 0; a < D; ++a) {
      const double p = static_cast<double>(rest % dims[a]) - centre[a];
      rest /= dims[a];
      r2 += p * p;
    }
    v[static_cast<size_t>(i)] = static_cast<float>(radius - std::sqrt(r2) + u(rng));
  }
  return *MakeGrid<D>(dims, std::move(v));
}

// Crack-free, manifold, oriented, no degenerate or invalid simplex.
inline void ExpectCrackFree(const MeshTopology& t) {
  EXPECT_EQ(t.boundary_faces, 0);
  EXPECT_EQ(t.nonmanifold_faces, 0);
  EXPECT_TRUE(t.orientation_consistent) << t.inconsistent_faces << " inconsistent faces";
  EXPECT_EQ(t.degenerate_simplices, 0);
  EXPECT_EQ(t.invalid_simplices, 0);
}

template <int D>
MeshTopology FullTopology(const Grid<D>& g, double iso) {
  auto r = ExtractIsosurface(g, {.isovalue = iso, .full = true});
  EXPECT_TRUE(r.ok()) << r.status();
  return r.ok() ? AnalyzeMesh(r->mesh) : MeshTopology{};
}

// Extracts adaptively and expects a crack-free mesh with the
// full-resolution topology; returns the adaptive and full simplex counts.
template <int D>
std::pair<int64_t, int64_t> ExpectFullResolutionTopology(const Grid<D>& g, const IsosurfaceRequest& request) {
  auto adaptive = ExtractIsosurface(g, request);
  EXPECT_TRUE(adaptive.ok()) << adaptive.status();
  if (!adaptive.ok()) return {0, 0};
  const MeshTopology a = AnalyzeMesh(adaptive->mesh);
  const MeshTopology f = FullTopology(g, request.isovalue);
  ExpectCrackFree(a);
  EXPECT_EQ(a.components, f.components);
  EXPECT_EQ(SortedEuler(a), SortedEuler(f));
  return {a.simplices, f.simplices};
}

}  // namespace ariso::testing
