// The band survey (analysis/band_survey.h) against a direct count of its
// definitions on random fields, and its full-resolution counts against
// full-resolution extraction.
#include "ariso/analysis/band_survey.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "adaptive_test_util.h"
#include "ariso/base/box.h"
#include "ariso/base/grid_index.h"
#include "ariso/base/iso_table.h"
#include "ariso/base/sign_labels.h"
#include "ariso/extract/extract_full.h"

namespace ariso {
namespace {

// The survey's counts, one cube and one edge at a time.
template <int D>
BandSurvey DirectCount(const Grid<D>& grid, const Band& band, double iso) {
  BandSurvey s;
  s.vertices = grid.num_vertices();
  const auto above = [&](const Coord<D>& v, double t) {
    std::array<int64_t, D> p{};
    for (int a = 0; a < D; ++a) p[a] = v[a];
    return grid.Value(grid.Index(p)) > t;  // NaN is never above
  };
  std::array<int64_t, D> cubes{}, blocks{};
  Coord<D> zero{}, cube_end{}, vertex_end{};
  for (int a = 0; a < D; ++a) {
    cubes[a] = std::max<int64_t>(grid.dims[a] - 1, 0);
    blocks[a] = (cubes[a] + 7) / 8;
    cube_end[a] = static_cast<int32_t>(cubes[a]);
    vertex_end[a] = static_cast<int32_t>(grid.dims[a]);
  }
  int64_t block_count = 1;
  for (int64_t b : blocks) block_count *= b;
  s.blocks = block_count;
  std::vector<bool> block_active(static_cast<size_t>(block_count), false);
  const auto is_active = [&](const Coord<D>& c) {
    bool all_hi = true, any_lo = false;
    for (int k = 0; k < (1 << D); ++k) {
      Coord<D> v = c;
      for (int a = 0; a < D; ++a) v[a] += k >> a & 1;
      all_hi &= above(v, band.hi);
      any_lo |= above(v, band.lo);
    }
    return any_lo && !all_hi;
  };
  ForEachIn(zero, cube_end, [&](const Coord<D>& c) {
    if (!is_active(c)) return;
    ++s.active_cubes;
    std::array<int64_t, D> b{};
    for (int a = 0; a < D; ++a) b[a] = c[a] / 8;
    block_active[static_cast<size_t>(LinearId(blocks, b))] = true;
    uint32_t labels = 0;
    for (int k = 0; k < (1 << D); ++k) {
      Coord<D> v = c;
      for (int a = 0; a < D; ++a) v[a] += k >> a & 1;
      labels |= static_cast<uint32_t>(above(v, iso)) << k;
    }
    s.iso_simplices += LookupPatch<D>(labels).size;
  });
  for (bool b : block_active) s.active_blocks += b;
  // Edges of cubes: none on a grid without cubes.
  if (block_count > 0)
    ForEachIn(zero, vertex_end, [&](const Coord<D>& v) {
      for (int a = 0; a < D; ++a) {
        if (v[a] + 1 >= grid.dims[a]) continue;
        Coord<D> w = v;
        ++w[a];
        s.iso_edges += above(v, iso) != above(w, iso);
      }
    });
  // Rough groups: aligned g^D cubes (clipped at the grid's end) whose edges
  // have, along every axis, an up and a down edge (for lo or hi).
  for (const int g : {4, 8}) {
    Coord<D> group_end{};
    for (int a = 0; a < D; ++a) group_end[a] = static_cast<int32_t>((cubes[a] + g - 1) / g);
    int64_t& rough = g == 4 ? s.rough_cubes_4 : s.rough_cubes_8;
    ForEachIn(zero, group_end, [&](const Coord<D>& group) {
      Coord<D> lo{}, hi{};
      for (int a = 0; a < D; ++a) {
        lo[a] = group[a] * g;
        hi[a] = static_cast<int32_t>(std::min<int64_t>(lo[a] + g, cubes[a]));
      }
      bool monotonic = false;
      for (int a = 0; a < D && !monotonic; ++a) {
        bool up = false, down = false;
        Coord<D> end = hi;
        for (int b = 0; b < D; ++b) end[b] += b == a ? 0 : 1;  // vertices, edges along a
        ForEachIn(lo, end, [&](const Coord<D>& v) {
          Coord<D> w = v;
          ++w[a];
          for (const double t : {band.lo, band.hi}) {
            up |= !above(v, t) && above(w, t);
            down |= above(v, t) && !above(w, t);
          }
        });
        monotonic = !up || !down;
      }
      if (monotonic) return;
      ForEachIn(lo, hi, [&](const Coord<D>& c) { rough += is_active(c); });
    });
  }
  return s;
}

void ExpectSame(const BandSurvey& got, const BandSurvey& want, uint64_t seed) {
  EXPECT_EQ(got.vertices, want.vertices) << seed;
  EXPECT_EQ(got.blocks, want.blocks) << seed;
  EXPECT_EQ(got.active_blocks, want.active_blocks) << seed;
  EXPECT_EQ(got.active_cubes, want.active_cubes) << seed;
  EXPECT_EQ(got.iso_edges, want.iso_edges) << seed;
  EXPECT_EQ(got.iso_simplices, want.iso_simplices) << seed;
  EXPECT_EQ(got.rough_cubes_4, want.rough_cubes_4) << seed;
  EXPECT_EQ(got.rough_cubes_8, want.rough_cubes_8) << seed;
}

// A band around a random value of the field, and an isovalue inside it.
template <int D>
std::pair<Band, double> RandomBand(std::mt19937_64& rng, const Grid<D>& grid) {
  const double a = grid.Value(static_cast<int64_t>(rng() % static_cast<uint64_t>(grid.num_vertices())));
  const double w = std::uniform_real_distribution<double>(0, 0.3)(rng) * (rng() % 3 == 0 ? 0 : 1);
  const Band band{a - w, a + w * std::uniform_real_distribution<double>(0, 1)(rng)};
  return {band, std::uniform_real_distribution<double>(band.lo, band.hi)(rng)};
}

TEST(BandSurvey, CountsWhatItsDefinitionsCountIn3D) {
  testing::ForEachSeed(100, testing::Trials(60), [](uint64_t seed) {
    std::mt19937_64 rng(seed);
    Grid<3> grid = testing::RandomField<3>(rng, 1, 26, seed % 2 == 0 ? 0.05 : 0.3);
    if (seed % 5 == 0) {  // NaN samples are below every threshold
      auto& v = std::get<std::vector<float>>(grid.samples);
      for (int k = 0; k < 20; ++k) v[rng() % v.size()] = std::numeric_limits<float>::quiet_NaN();
    }
    const auto [band, iso] = RandomBand(rng, grid);
    const BandSurvey got = *SurveyBand(grid, band, iso);
    ExpectSame(got, DirectCount(grid, band, iso), seed);
  });
}

TEST(BandSurvey, CountsWhatItsDefinitionsCountIn4D) {
  testing::ForEachSeed(200, testing::Trials(20), [](uint64_t seed) {
    std::mt19937_64 rng(seed);
    const Grid<4> grid = testing::RandomField<4>(rng, 1, 11, 0.2);
    const auto [band, iso] = RandomBand(rng, grid);
    ExpectSame(*SurveyBand(grid, band, iso), DirectCount(grid, band, iso), seed);
  });
}

TEST(BandSurvey, IntegerSamplesCompareAsTheirValues) {
  std::mt19937_64 rng(3);
  std::vector<uint8_t> v(19 * 10 * 17);
  for (auto& x : v) x = static_cast<uint8_t>(rng() % 6);
  const Grid<3> grid = *MakeGrid<3>({19, 10, 17}, std::move(v));
  for (const double t : {0.0, 2.0, 2.5, 5.0}) {
    ExpectSame(*SurveyBand(grid, Band{t, t + 1}, t), DirectCount(grid, Band{t, t + 1}, t), 0);
  }
}

// Full resolution makes one vertex per crossed grid edge and the table's
// simplices of every cube: what the survey counts at the isovalue.
TEST(BandSurvey, FullResolutionCountsAreWhatFullResolutionMakes) {
  testing::ForEachSeed(300, testing::Trials(30), [](uint64_t seed) {
    std::mt19937_64 rng(seed);
    const Grid<3> grid = testing::RandomField<3>(rng, 2, 40, 0.1);
    const auto [band, iso] = RandomBand(rng, grid);
    const BandSurvey s = *SurveyBand(grid, band, iso);
    const Mesh<3> full = *ExtractFull(grid, *ComputeSignLabels(grid, iso), iso, {});
    EXPECT_EQ(s.iso_simplices, static_cast<int64_t>(full.simplices.size())) << seed;
    EXPECT_EQ(s.iso_edges, static_cast<int64_t>(full.positions.size())) << seed;
  });
  std::mt19937_64 rng(9);
  const Grid<4> grid = testing::RandomField<4>(rng, 3, 12, 0.1);
  const BandSurvey s = *SurveyBand(grid, Band::Of(0.01), 0.01);
  const Mesh<4> full = *ExtractFull(grid, *ComputeSignLabels(grid, 0.01), 0.01, {});
  EXPECT_EQ(s.iso_simplices, static_cast<int64_t>(full.simplices.size()));
  EXPECT_EQ(s.iso_edges, static_cast<int64_t>(full.positions.size()));
}

TEST(BandSurvey, EmptyAndDegenerateGrids) {
  const Grid<3> flat = *MakeGrid<3>({5, 1, 3}, std::vector<float>(15, 1.0f));
  const BandSurvey s = *SurveyBand(flat, Band::Of(0.5), 0.5);
  EXPECT_EQ(s.blocks, 0);
  EXPECT_EQ(s.active_cubes, 0);
  EXPECT_EQ(s.vertices, 15);
  const Grid<3> uniform = *MakeGrid<3>({30, 20, 10}, std::vector<float>(6000, 2.0f));
  // Every corner inside the band: every cube can carry surface.
  EXPECT_EQ(SurveyBand(uniform, Band{1, 3}, 2)->active_cubes, 29 * 19 * 9);
  EXPECT_EQ(SurveyBand(uniform, Band{2.5, 3}, 2.5)->active_cubes, 0);
}

}  // namespace
}  // namespace ariso
