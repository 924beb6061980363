// The cacheable stages (adaptive.h): a cached partition serves its band, any thread count gives one mesh, the ROI.
#include "ariso/extract/adaptive.h"

#include <random>

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include "adaptive_test_util.h"
#include "ariso/base/synthetic.h"
#include "test_util.h"

namespace ariso {
namespace {

using testing::ExpectCrackFree;
using testing::RandomField;

TEST(AdaptiveStages, CachedPartitionServesEveryIsovalueInTheBand) {
  std::mt19937_64 rng(21);
  const Grid<3> g = RandomField<3>(rng, 20, 30, 0.05);
  const Band band{-0.1, 0.1};
  StageSeconds seconds;
  auto flags = PrepareBand(g, band, 0, &seconds);
  ASSERT_OK(flags);
  auto elements = PreparePartition(g, *flags, {}, &seconds);
  ASSERT_OK(elements);
  EXPECT_GT(elements->memory_bytes(), 0u);
  EXPECT_GT(flags->memory_bytes(), 0u);
  for (double iso : {-0.1, -0.03, 0.0, 0.07, 0.1}) {
    auto cached = ExtractAdaptive(g, *flags, *elements, iso, {}, &seconds);
    ASSERT_OK(cached);
    auto cold = ExtractIsosurface(g, {.isovalue = iso, .band = band});
    ASSERT_OK(cold);
    EXPECT_EQ(cached->simplices, cold->mesh.simplices);
    EXPECT_EQ(cached->positions, cold->mesh.positions);
    ExpectCrackFree(AnalyzeMesh(*cached));
  }
  auto outside = ExtractAdaptive(g, *flags, *elements, 0.2, {}, &seconds);
  EXPECT_EQ(outside.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(outside.status().message().find("outside the band"), std::string::npos);
}

TEST(AdaptiveStages, SameMeshForAnyThreadCount) {
  std::mt19937_64 rng(22);
  const Grid<3> g = RandomField<3>(rng, 30, 40, 0.1);
  auto run = [&](int threads) {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<size_t>(threads));
    return ExtractIsosurface(g, {.isovalue = 0.0, .normals = true});
  };
  auto one = run(1), two = run(2);
  ASSERT_OK(one);
  ASSERT_OK(two);
  EXPECT_EQ(one->mesh.positions, two->mesh.positions);
  EXPECT_EQ(one->mesh.normals, two->mesh.normals);
  EXPECT_EQ(one->mesh.simplices, two->mesh.simplices);
}

TEST(AdaptiveStages, RoiStaysAtFullResolutionAndBadRequestsFail) {
  auto volume = ParseSyntheticSpec("synth:sphere:32");
  const Grid<3>& g = std::get<Grid<3>>(*volume);
  IsosurfaceRequest request{.isovalue = 0.5, .roi_lo = {0, 0, 0}, .roi_hi = {31, 31, 31}};
  auto roi = ExtractIsosurface(g, request);
  ASSERT_OK(roi);
  auto full = ExtractIsosurface(g, {.isovalue = 0.5, .full = true});
  EXPECT_EQ(roi->mesh.simplices.size(), full->mesh.simplices.size());
  auto adaptive = ExtractIsosurface(g, {.isovalue = 0.5});
  EXPECT_LT(adaptive->mesh.simplices.size(), full->mesh.simplices.size() / 2);

  const auto code = [&](IsosurfaceRequest r) { return ExtractIsosurface(g, r).status().code(); };
  EXPECT_EQ(code({.isovalue = 0.5, .band = Band{0.6, 0.7}}), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(code({.isovalue = 0.5, .max_box = 6}), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(code({.isovalue = 0.5, .max_box = 64}), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(code({.isovalue = 0.5, .ratio = 0}), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(code({.isovalue = 0.5, .roi_lo = {0, 0, 0}, .roi_hi = {40, 5, 5}}), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(code({.isovalue = 0.5, .roi_lo = {5, 5, 5}, .roi_hi = {5, 9, 9}}), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(code({.isovalue = 0.5, .roi_lo = {0, 0}, .roi_hi = {5, 5}}), absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace ariso
