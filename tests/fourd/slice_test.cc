// Time slices of 4D isosurfaces (slice.h): against 3D extraction of a field
// constant in time, on the moving spheres, and crack-free on random adaptive
// 4D isosurfaces at random times.
#include "ariso/fourd/slice.h"

#include <cmath>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "adaptive_test_util.h"
#include "ariso/analysis/mesh_check.h"
#include "ariso/analysis/mesh_distance.h"
#include "ariso/base/synthetic.h"
#include "ariso/extract/isosurface.h"
#include "test_util.h"

namespace ariso {
namespace {

using testing::ExpectCrackFree;
using testing::ForEachSeed;
using testing::RandomField;
using testing::Trials;

// `frames` copies of a 3D grid as the frames of a 4D one.
Grid<4> Repeat(const Grid<3>& g, int64_t frames) {
  const auto& v = std::get<std::vector<float>>(g.samples);
  std::vector<float> out;
  for (int64_t f = 0; f < frames; ++f) out.insert(out.end(), v.begin(), v.end());
  return *MakeGrid<4>({g.dims[0], g.dims[1], g.dims[2], frames}, std::move(out));
}

// Sum over triangles of det(a, b, c) / 6: the enclosed volume of a closed
// surface, positive when the normals point outwards.
double SignedVolume(const Mesh<3>& m) {
  double v = 0;
  for (const auto& t : m.simplices) {
    const auto& a = m.positions[t[0]];
    const auto& b = m.positions[t[1]];
    const auto& c = m.positions[t[2]];
    v += (static_cast<double>(a[0]) * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) +
          a[2] * (b[0] * c[1] - b[1] * c[0])) /
         6;
  }
  return v;
}

Mesh<4> Extract4(const Grid<4>& g, const IsosurfaceRequest& request) {
  auto iso = ExtractIsosurface(g, request);
  EXPECT_TRUE(iso.ok()) << iso.status();
  return iso.ok() ? std::move(iso->mesh) : Mesh<4>{};
}

TEST(Slice, FieldConstantInTimeGivesTheFrameSurface) {
  ForEachSeed(7000000, Trials(200), [](uint64_t seed) {
    std::mt19937_64 rng(seed);
    const Grid<3> g3 = RandomField<3>(rng, 4, 12, 0.1);
    const int64_t frames = std::uniform_int_distribution<int64_t>(2, 4)(rng);
    const double iso = std::uniform_real_distribution<double>(-0.2, 0.2)(rng);
    const double t = std::uniform_real_distribution<double>(0.01, static_cast<double>(frames - 1) - 0.01)(rng);
    SCOPED_TRACE(::testing::Message() << "replay with ARISO_ADAPTIVE_SEED=" << seed << " (t " << t << ", iso " << iso
                                      << ")");
    auto surface = ExtractIsosurface(g3, {.isovalue = iso, .full = true});
    ASSERT_TRUE(surface.ok()) << surface.status();
    const Mesh<4> tets = Extract4(Repeat(g3, frames), {.isovalue = iso, .full = true});
    auto slice = SliceAtTime(tets, t);
    ASSERT_TRUE(slice.ok()) << slice.status();
    const MeshTopology want = AnalyzeMesh(surface->mesh);
    const MeshTopology got = AnalyzeMesh((*slice));
    EXPECT_EQ(got.components, want.components);
    EXPECT_EQ(SortedEuler(got), SortedEuler(want));
    EXPECT_EQ(got.boundary_faces, 0);
    EXPECT_EQ(got.nonmanifold_faces, 0);
    EXPECT_TRUE(got.orientation_consistent);
    EXPECT_EQ(got.degenerate_simplices, 0);
    if (surface->mesh.simplices.empty()) {
      EXPECT_TRUE(slice->simplices.empty());
      return;
    }
    auto d = CompareMeshes(surface->mesh, (*slice));
    ASSERT_TRUE(d.ok()) << d.status();
    EXPECT_LE(d->to_reference.max, 1e-5);  // slice vertices lie on the frame's surface
    EXPECT_LE(d->to_mesh.max, 1e-5);       // and the frame's vertices on the slice
    // Same orientation: the same signed volume.
    const double want_volume = SignedVolume(surface->mesh);
    EXPECT_NEAR(SignedVolume((*slice)), want_volume, 1e-3 * (1 + std::abs(want_volume)));
  });
}

TEST(Slice, AtAFrameGivesThatFrameSurfaceExactly) {
  // Slicing exactly at frame k keeps the triangles of the 4D surface lying in
  // that frame: the 3D isosurface of frame k, vertex for vertex.
  auto volume = MakeSynthetic("moving-spheres", {24, 24, 24, 9});
  ASSERT_TRUE(volume.ok()) << volume.status();
  const Grid<4>& g = std::get<Grid<4>>(*volume);
  const Mesh<4> tets = Extract4(g, {.isovalue = 0.5, .full = true});
  for (int64_t k = 0; k < g.dims[3]; ++k) {
    SCOPED_TRACE(::testing::Message() << "frame " << k);
    const auto& v = std::get<std::vector<float>>(g.samples);
    const int64_t n = g.dims[0] * g.dims[1] * g.dims[2];
    auto frame =
        MakeGrid<3>({g.dims[0], g.dims[1], g.dims[2]}, std::vector<float>(v.begin() + k * n, v.begin() + (k + 1) * n));
    ASSERT_TRUE(frame.ok());
    auto surface = ExtractIsosurface(*frame, {.isovalue = 0.5, .full = true});
    ASSERT_TRUE(surface.ok());
    auto slice = SliceAtTime(tets, static_cast<double>(k));
    ASSERT_TRUE(slice.ok()) << slice.status();
    EXPECT_EQ(slice->simplices.size(), surface->mesh.simplices.size());
    EXPECT_EQ(slice->positions.size(), surface->mesh.positions.size());
    const MeshTopology got = AnalyzeMesh((*slice));
    EXPECT_TRUE(got.IsClosedManifold()) << ToString(got);
    EXPECT_EQ(SortedEuler(got), SortedEuler(AnalyzeMesh(surface->mesh)));
    auto d = CompareMeshes(surface->mesh, (*slice));
    ASSERT_TRUE(d.ok());
    EXPECT_LE(d->to_reference.max, 1e-6);
    EXPECT_LE(d->to_mesh.max, 1e-6);
    EXPECT_NEAR(SignedVolume((*slice)), SignedVolume(surface->mesh), 1e-6 * SignedVolume(surface->mesh));
  }
}

TEST(Slice, MovingSpheresMergeAndSplit) {
  // Centres at +-c, c = 0.6 - 1.2 s over s = t / (frames - 1) in [0, 1],
  // Gaussians of sigma 0.25, isovalue 0.5: the balls touch when the value
  // between them, 2 exp(-c^2 / sigma^2), reaches 0.5, i.e. |c| = 0.25
  // sqrt(ln 4): merged for s in (0.2547, 0.7453).
  auto volume = MakeSynthetic("moving-spheres", {32, 32, 32, 25});
  ASSERT_TRUE(volume.ok()) << volume.status();
  const Grid<4>& g = std::get<Grid<4>>(*volume);
  const double merge = (0.6 - 0.25 * std::sqrt(std::log(4.0))) / 1.2;
  const double last = static_cast<double>(g.dims[3] - 1);
  for (const bool full : {true, false}) {
    SCOPED_TRACE(full ? "full resolution" : "adaptive");
    const Mesh<4> tets = Extract4(g, {.isovalue = 0.5, .full = full});
    const SliceIndex index = IndexForSlicing(tets);
    int changes = 0;
    int64_t previous = -1;
    for (int i = 0; i <= 400; ++i) {
      const double t = last * i / 400.0;
      auto slice = SliceAtTime(tets, t, &index);
      ASSERT_TRUE(slice.ok()) << slice.status();
      const MeshTopology topo = AnalyzeMesh((*slice));
      SCOPED_TRACE(::testing::Message() << "t " << t);
      EXPECT_TRUE(topo.IsClosedManifold()) << ToString(topo);
      EXPECT_GT(SignedVolume(*slice), 0);  // oriented outwards, away from the + inside
      EXPECT_EQ(SortedEuler(topo), std::vector<int64_t>(static_cast<size_t>(topo.components), 2));
      const double s = t / last;
      // Sampling moves the change by less than one frame.
      const double tolerance = 1.0 / last;
      if (s < merge - tolerance || s > 1 - merge + tolerance) {
        EXPECT_EQ(topo.components, 2);
      }
      if (s > merge + tolerance && s < 1 - merge - tolerance) {
        EXPECT_EQ(topo.components, 1);
      }
      if (previous >= 0 && topo.components != previous) ++changes;
      previous = topo.components;
      // The index only narrows the search.
      if (i % 50 == 0) {
        auto plain = SliceAtTime(tets, t);
        ASSERT_TRUE(plain.ok());
        EXPECT_EQ(plain->simplices, slice->simplices);
        EXPECT_EQ(plain->positions, slice->positions);
      }
    }
    EXPECT_EQ(changes, 2);  // one merge, one split
  }
}

TEST(Slice, RandomSlicesAreCrackFree) {
  ForEachSeed(7100000, Trials(1500), [](uint64_t seed) {
    std::mt19937_64 rng(seed);
    Grid<4> g = RandomField<4>(rng, 4, 9, std::uniform_real_distribution<double>(0, 0.3)(rng));
    double iso = std::uniform_real_distribution<double>(-0.3, 0.3)(rng);
    // Every other trial rounds the samples and the isovalue to multiples of
    // 0.05, as integer data are: samples equal to the isovalue put 4D
    // vertices exactly on the frames.
    const bool rounded = seed % 2 == 1;
    if (rounded) {
      auto& v = std::get<std::vector<float>>(g.samples);
      for (float& x : v) x = static_cast<float>(std::round(x / 0.05) * 0.05);
      iso = std::round(iso / 0.05) * 0.05;
      g = *MakeGrid<4>(g.dims, std::move(v));
    }
    // A third full resolution, two thirds adaptive (1,000 of the 1,500), half
    // of those with a band.
    const int kind = static_cast<int>(seed % 3);  // full, adaptive, adaptive with a band
    IsosurfaceRequest request{.isovalue = iso, .full = kind == 0};
    if (kind == 2) request.band = Band{iso - 0.1, iso + 0.1};
    const double last = static_cast<double>(g.dims[3] - 1);
    // Half of the trials slice exactly at a frame.
    double t = std::uniform_real_distribution<double>(0, last)(rng);
    if (seed % 4 < 2) t = std::round(t);
    SCOPED_TRACE(::testing::Message() << "replay with ARISO_ADAPTIVE_SEED=" << seed << " (t " << t << ", iso " << iso
                                      << (rounded ? ", rounded" : "") << ", "
                                      << (kind == 0   ? "full"
                                          : kind == 1 ? "adaptive"
                                                      : "band +-0.1")
                                      << ")");
    const Mesh<4> tets = Extract4(g, request);
    auto slice = SliceAtTime(tets, t);
    ASSERT_TRUE(slice.ok()) << slice.status();
    ExpectCrackFree(AnalyzeMesh(*slice));
  });
}

TEST(Slice, NormalsFollowTheSurface) {
  auto volume = MakeSynthetic("moving-spheres", {24, 24, 24, 9});
  ASSERT_TRUE(volume.ok());
  for (const bool full : {true, false}) {
    SCOPED_TRACE(full ? "full resolution" : "adaptive");
    const Mesh<4> tets = Extract4(std::get<Grid<4>>(*volume), {.isovalue = 0.5, .normals = true, .full = full});
    auto slice = SliceAtTime(tets, 2.5);
    ASSERT_TRUE(slice.ok());
    ASSERT_EQ(slice->normals.size(), slice->positions.size());
    // Normals point from + (inside the balls) to -: outwards, like the
    // triangles' right-hand normals (a few slivers may disagree).
    double agree = 0;
    for (const auto& tri : slice->simplices) {
      const auto& a = slice->positions[tri[0]];
      const auto& b = slice->positions[tri[1]];
      const auto& c = slice->positions[tri[2]];
      const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, v[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
      const double n[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
      const auto& m = slice->normals[tri[0]];
      agree += (n[0] * m[0] + n[1] * m[1] + n[2] * m[2]) > 0;
    }
    EXPECT_GT(agree / static_cast<double>(slice->simplices.size()), full ? 0.99 : 0.97);
    for (const auto& n : slice->normals) EXPECT_NEAR(std::hypot(n[0], n[1], n[2]), 1.0, 1e-5);
  }
}

TEST(Slice, RefusesTimesOutsideTheRange) {
  auto volume = MakeSynthetic("moving-spheres", {16, 16, 16, 5});
  ASSERT_TRUE(volume.ok());
  const Mesh<4> tets = Extract4(std::get<Grid<4>>(*volume), {.isovalue = 0.5, .full = true});
  for (const double t : {-0.5, 4.01, std::nan(""), std::numeric_limits<double>::infinity()}) {
    auto slice = SliceAtTime(tets, t);
    EXPECT_EQ(slice.status().code(), absl::StatusCode::kInvalidArgument) << t;
  }
  EXPECT_TRUE(SliceAtTime(tets, 0.0).ok());
  EXPECT_TRUE(SliceAtTime(tets, 4.0).ok());
  EXPECT_FALSE(SliceAtTime(tets, 0.0)->simplices.empty());
}

}  // namespace
}  // namespace ariso
