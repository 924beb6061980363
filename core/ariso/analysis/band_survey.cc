#include "ariso/analysis/band_survey.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <limits>
#include <type_traits>

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_reduce.h>

#include "ariso/base/grid_index.h"
#include "ariso/base/iso_table.h"
#include "ariso/base/status_macros.h"

namespace ariso {
namespace {

constexpr int kBlockSide = 8;  // blocks of 8^D cubes, as the partition's largest box

BandSurvey& operator+=(BandSurvey& a, const BandSurvey& b) {
  a.active_blocks += b.active_blocks;
  a.active_cubes += b.active_cubes;
  a.iso_edges += b.iso_edges;
  a.iso_simplices += b.iso_simplices;
  a.rough_cubes_4 += b.rough_cubes_4;
  a.rough_cubes_8 += b.rough_cubes_8;
  return a;
}

// One block's vertices (its cubes' corners) as rows along x: for each row,
// one word of labels per threshold, bit x set when vertex x is above it
// (NaN never is, as in sign_labels.h). Rows are numbered over axes 1..D-1,
// axis 1 fastest.
template <int D>
struct BlockLabels {
  std::array<int64_t, D> extent{};  // vertices per axis (cubes + 1)
  std::array<int64_t, D> owned{};   // vertices per axis whose edges the block counts
  std::array<int64_t, D> row_stride{};
  std::vector<std::array<uint32_t, 4>> rows;  // up to 4 thresholds

  int64_t Row(const std::array<int64_t, D>& p) const {
    int64_t r = 0;
    for (int a = 1; a < D; ++a) r += p[a] * row_stride[a];
    return r;
  }
};

template <int D>
std::array<int64_t, D> BlockCounts(const std::array<int64_t, D>& dims) {
  std::array<int64_t, D> n{};
  for (int a = 0; a < D; ++a) n[a] = (std::max<int64_t>(dims[a] - 1, 0) + kBlockSide - 1) / kBlockSide;
  return n;
}

// Labels block `block` of `samples` for `thresholds`, unless all its
// samples lie above `skip.hi` or at or below `skip.lo` (returns false).
template <int D, class T, size_t K>
bool LabelBlock(const T* samples, const std::array<int64_t, D>& dims, const std::array<int64_t, D>& block,
                const std::array<double, K>& thresholds, const Band& skip, BlockLabels<D>& out) {
  std::array<int64_t, D> lo{};
  int64_t rows = 1;
  for (int a = 0; a < D; ++a) {
    lo[a] = block[a] * kBlockSide;
    const int64_t hi = std::min(lo[a] + kBlockSide, dims[a] - 1);
    out.extent[a] = hi - lo[a] + 1;
    // The last block along an axis also owns the grid's far vertices.
    out.owned[a] = hi == dims[a] - 1 ? out.extent[a] : out.extent[a] - 1;
    if (a > 0) {
      out.row_stride[a] = rows;
      rows *= out.extent[a];
    }
  }
  const std::array<int64_t, D> zero{};
  const auto each_row = [&](auto&& f) {
    ForEachIn<1>(zero, out.extent, [&](const std::array<int64_t, D>& row) {
      std::array<int64_t, D> p = row;
      for (int a = 0; a < D; ++a) p[a] += lo[a];
      f(samples + LinearId(dims, p));
    });
  };
  // NaN is `-` for every threshold: it counts as the lowest value.
  double min = std::numeric_limits<double>::infinity(), max = -min;
  each_row([&](const T* v) {
    T row_min = v[0], row_max = v[0];
    for (int64_t x = 1; x < out.extent[0]; ++x) {
      row_min = std::min(row_min, v[x]);
      row_max = std::max(row_max, v[x]);
    }
    min = std::min(min, static_cast<double>(row_min));
    max = std::max(max, static_cast<double>(row_max));
    if constexpr (std::is_floating_point_v<T>) {
      for (int64_t x = 0; x < out.extent[0]; ++x) {
        if (std::isnan(v[x])) min = -std::numeric_limits<double>::infinity();
      }
    }
  });
  if (min > skip.hi || max <= skip.lo) return false;
  out.rows.resize(static_cast<size_t>(rows));
  auto* words = out.rows.data();
  each_row([&](const T* v) {
    words->fill(0);
    for (int64_t x = 0; x < out.extent[0]; ++x) {
      const auto value = static_cast<double>(v[x]);
      for (size_t k = 0; k < K; ++k) (*words)[k] |= static_cast<uint32_t>(value > thresholds[k]) << x;
    }
    ++words;
  });
  return true;
}

// The rows of a cube row's corners: 2^(D-1) offsets, bit a - 1 of the
// index: the high side along axis a.
template <int D>
std::array<int64_t, (1 << (D - 1))> CornerRows(const BlockLabels<D>& b) {
  std::array<int64_t, (1 << (D - 1))> off{};
  for (int c = 0; c < (1 << (D - 1)); ++c) {
    for (int a = 1; a < D; ++a) off[static_cast<size_t>(c)] += (c >> (a - 1) & 1) * b.row_stride[a];
  }
  return off;
}

// Calls f(base row, corner row offsets) for every row of cubes.
template <int D, class F>
void ForEachCubeRow(const BlockLabels<D>& b, F&& f) {
  const auto off = CornerRows(b);
  std::array<int64_t, D> zero{}, cubes{};
  for (int a = 0; a < D; ++a) cubes[a] = b.extent[a] - 1;
  ForEachIn<1>(zero, cubes, [&](const std::array<int64_t, D>& row) { f(b.Row(row), off); });
}

// The cubes of a row whose corners are all above threshold k (`all`) and
// those with any corner above it (`any`), bit x for the cube at x.
template <int D>
std::pair<uint32_t, uint32_t> CubesAbove(const BlockLabels<D>& b, int64_t base,
                                         const std::array<int64_t, (1 << (D - 1))>& off, int k) {
  const uint32_t cubes = (uint32_t{1} << (b.extent[0] - 1)) - 1;
  uint32_t all = cubes, any = 0;
  for (const int64_t o : off) {
    const uint32_t w = b.rows[static_cast<size_t>(base + o)][static_cast<size_t>(k)];
    all &= w & w >> 1;
    any |= w | w >> 1;
  }
  return {all, any & cubes};
}

// The table case of the cube at x of a row for threshold k (corner c: bit
// 0 the high side along x, bits 1.. the corner row).
template <int D>
uint32_t CubeCase(const BlockLabels<D>& b, int64_t base, const std::array<int64_t, (1 << (D - 1))>& off, int64_t x,
                  int k) {
  uint32_t labels = 0;
  for (int c = 0; c < (1 << (D - 1)); ++c) {
    const uint32_t w = b.rows[static_cast<size_t>(base + off[static_cast<size_t>(c)])][static_cast<size_t>(k)] >> x;
    labels |= (w & 1) << (2 * c) | (w >> 1 & 1) << (2 * c + 1);
  }
  return labels;
}

// The active cubes of the block (bit x of cube row r, rows numbered as the
// vertex rows) for the band of thresholds `lo` and `hi`.
template <int D>
void ActiveCubes(const BlockLabels<D>& b, int lo, int hi, std::vector<uint32_t>& active) {
  active.assign(b.rows.size(), 0);
  ForEachCubeRow(b, [&](int64_t base, const auto& off) {
    const auto [all_hi, any_hi] = CubesAbove(b, base, off, hi);
    const auto [all_lo, any_lo] = CubesAbove(b, base, off, lo);
    active[static_cast<size_t>(base)] = any_lo & ~all_hi;
  });
}

// The active cubes of the block that lie in aligned groups of g^D cubes
// monotonic along no axis for the band of thresholds `lo` and `hi`
// (band_flags.h: no up edge for both, or no down edge for both). The
// partition cannot keep such a group as one box, nor any box that holds it:
// a measure of how finely it cuts.
template <int D>
int64_t RoughCubes(const BlockLabels<D>& b, int lo_k, int hi_k, const std::vector<uint32_t>& active, int g) {
  std::array<int64_t, D> groups{}, zero{};
  for (int a = 0; a < D; ++a) groups[a] = (b.extent[a] - 1 + g - 1) / g;
  int64_t rough = 0;
  ForEachIn(zero, groups, [&](const std::array<int64_t, D>& group) {
    std::array<int64_t, D> lo{}, hi{};  // the group's vertices, inclusive
    for (int a = 0; a < D; ++a) {
      lo[a] = group[a] * g;
      hi[a] = std::min(lo[a] + g, b.extent[a] - 1);
    }
    const uint32_t vertices = ((uint32_t{1} << (hi[0] + 1)) - 1) & ~((uint32_t{1} << lo[0]) - 1);
    const uint32_t edges = vertices & (vertices >> 1);  // x-edges from bit x to x + 1
    // flags[a]: bit 0 up for lo, 1 down for lo, 2 up for hi, 3 down for hi.
    std::array<uint32_t, D> flags{};
    std::array<int64_t, D> row_lo = lo, row_end = hi;
    for (int a = 1; a < D; ++a) ++row_end[a];
    ForEachIn<1>(row_lo, row_end, [&](const std::array<int64_t, D>& p) {
      const int64_t r = b.Row(p);
      for (int j = 0; j < 2; ++j) {
        const auto k = static_cast<size_t>(j == 0 ? lo_k : hi_k);
        const uint32_t w = b.rows[static_cast<size_t>(r)][k];
        flags[0] |= ((~w & w >> 1 & edges) != 0) << (2 * j) | ((w & ~(w >> 1) & edges) != 0) << (2 * j + 1);
        for (int a = 1; a < D; ++a) {
          if (p[a] == hi[a]) continue;
          const uint32_t next = b.rows[static_cast<size_t>(r + b.row_stride[a])][k];
          flags[a] |= ((~w & next & vertices) != 0) << (2 * j) | ((w & ~next & vertices) != 0) << (2 * j + 1);
        }
      }
    });
    for (int a = 0; a < D; ++a) {
      if ((flags[a] & 0b0101) == 0 || (flags[a] & 0b1010) == 0) return;  // monotonic along a
    }
    ForEachIn<1>(lo, hi, [&](const std::array<int64_t, D>& p) {
      rough += std::popcount(active[static_cast<size_t>(b.Row(p))] & edges);
    });
  });
  return rough;
}

// Grid edges from the block's own vertices whose ends differ for threshold k.
template <int D>
int64_t CountEdges(const BlockLabels<D>& b, int k) {
  int64_t n = 0;
  const uint32_t owned = (uint32_t{1} << b.owned[0]) - 1;
  const uint32_t with_next = (uint32_t{1} << (b.extent[0] - 1)) - 1;  // x + 1 inside the block
  std::array<int64_t, D> zero{};
  ForEachIn<1>(zero, b.owned, [&](const std::array<int64_t, D>& p) {
    const int64_t r = b.Row(p);
    const uint32_t w = b.rows[static_cast<size_t>(r)][static_cast<size_t>(k)];
    n += std::popcount((w ^ w >> 1) & owned & with_next);
    for (int a = 1; a < D; ++a) {
      if (p[a] + 1 >= b.extent[a]) continue;
      const uint32_t next = b.rows[static_cast<size_t>(r + b.row_stride[a])][static_cast<size_t>(k)];
      n += std::popcount((w ^ next) & owned);
    }
  });
  return n;
}

// Runs `count(labels, survey)` over every block labelled for `thresholds`, in parallel.
// Blocks whose samples all lie above `skip.hi` or at or below `skip.lo` are
// not counted.
template <int D, size_t K, class Count>
absl::StatusOr<BandSurvey> ForEachBlock(const Grid<D>& grid, const std::array<double, K>& thresholds, const Band& skip,
                                        const Monitor* monitor, Count&& count) {
  static_assert(K <= 4);
  const std::array<int64_t, D> blocks = BlockCounts<D>(grid.dims);
  int64_t total = 1;
  for (int64_t n : blocks) total *= n;
  BandSurvey out = grid.Visit([&](const auto& samples) {
    tbb::enumerable_thread_specific<BlockLabels<D>> scratch;
    return tbb::parallel_reduce(
        tbb::blocked_range<int64_t>(0, total, 16), BandSurvey{},
        [&](const tbb::blocked_range<int64_t>& range, BandSurvey s) {
          if (IsCancelled(monitor)) return s;
          BlockLabels<D>& b = scratch.local();
          for (int64_t k = range.begin(); k != range.end(); ++k) {
            if (LabelBlock<D>(samples.data(), grid.dims, CoordsOf<int64_t>(blocks, k), thresholds, skip, b)) {
              count(b, s);
            }
          }
          return s;
        },
        [](BandSurvey a, const BandSurvey& b) { return a += b; });
  });
  ARISO_RETURN_IF_ERROR(CheckCancelled(monitor, "survey"));
  out.vertices = grid.num_vertices();
  out.blocks = total;
  return out;
}

}  // namespace

template <int D>
absl::StatusOr<BandSurvey> SurveyBand(const Grid<D>& grid, const Band& band, double isovalue, const Monitor* monitor) {
  tbb::enumerable_thread_specific<std::vector<uint32_t>> scratch;
  // Thresholds 0: lo, 1: hi, 2: the isovalue.
  return ForEachBlock(grid, std::array{band.lo, band.hi, isovalue}, band, monitor,
                      [&](const BlockLabels<D>& b, BandSurvey& s) {
                        std::vector<uint32_t>& active = scratch.local();
                        ActiveCubes(b, 0, 1, active);
                        int64_t cubes = 0;
                        for (const uint32_t w : active) cubes += std::popcount(w);
                        if (cubes == 0) return;
                        s.active_cubes += cubes;
                        ++s.active_blocks;
                        ForEachCubeRow(b, [&](int64_t base, const auto& off) {
                          const auto [all_iso, any_iso] = CubesAbove(b, base, off, 2);
                          for (uint32_t m = any_iso & ~all_iso; m != 0; m &= m - 1) {
                            s.iso_simplices += LookupPatch<D>(CubeCase(b, base, off, std::countr_zero(m), 2)).size;
                          }
                        });
                        s.iso_edges += CountEdges(b, 2);
                        s.rough_cubes_4 += RoughCubes(b, 0, 1, active, 4);
                        s.rough_cubes_8 += RoughCubes(b, 0, 1, active, 8);
                      });
}

absl::StatusOr<BandSurvey> SurveyInterval(const Grid<3>& grid, const std::vector<double>& isovalues,
                                          const Band& offsets, const Monitor* monitor) {
  BandSurvey out;
  const size_t layers = isovalues.size();
  tbb::enumerable_thread_specific<std::vector<uint32_t>> scratch;
  for (size_t j = 0; j < layers; ++j) {
    const double s0 = isovalues[j], s1 = j + 1 < layers ? isovalues[j + 1] : s0;
    // Thresholds 0: s_j, 1: s_{j+1}, 2: s_j + blo, 3: s_{j+1} + bhi.
    ARISO_ASSIGN_OR_RETURN(const BandSurvey layer,
                           ForEachBlock(grid, std::array{s0, s1, s0 + offsets.lo, s1 + offsets.hi},
                                        Band{std::min(s0, s0 + offsets.lo), std::max(s1, s1 + offsets.hi)}, monitor,
                                        [&, last = j + 1 == layers](const BlockLabels<3>& b, BandSurvey& s) {
                                          s.iso_edges += CountEdges(b, 0);  // in layer j
                                          if (last) return;
                                          // From layer j to j + 1: s_j < f <= s_{j+1}.
                                          std::array<int64_t, 3> zero{};
                                          const uint32_t owned = (uint32_t{1} << b.owned[0]) - 1;
                                          ForEachIn<1>(zero, b.owned, [&](const std::array<int64_t, 3>& p) {
                                            const auto& w = b.rows[static_cast<size_t>(b.Row(p))];
                                            s.iso_edges += std::popcount(w[0] & ~w[1] & owned);
                                          });
                                          const int64_t before = s.active_cubes;
                                          ForEachCubeRow(b, [&](int64_t base, const auto& off) {
                                            const auto [all_hi, any_hi] = CubesAbove(b, base, off, 3);
                                            const auto [all_lo, any_lo] = CubesAbove(b, base, off, 2);
                                            for (uint32_t m = any_lo & ~all_hi; m != 0; m &= m - 1) {
                                              const int64_t x = std::countr_zero(m);
                                              ++s.active_cubes;
                                              // Corners 0-7 at layer j, 8-15 at layer j + 1.
                                              const uint32_t labels =
                                                  CubeCase(b, base, off, x, 0) | CubeCase(b, base, off, x, 1) << 8;
                                              s.iso_simplices += LookupPatch<4>(labels).size;
                                            }
                                          });
                                          if (s.active_cubes == before) return;
                                          ++s.active_blocks;
                                          // The lift's roughness, as the 3D band [s_j + blo, s_{j+1} + bhi]'s.
                                          std::vector<uint32_t>& active = scratch.local();
                                          ActiveCubes(b, 2, 3, active);
                                          s.rough_cubes_4 += RoughCubes(b, 2, 3, active, 4);
                                          s.rough_cubes_8 += RoughCubes(b, 2, 3, active, 8);
                                        }));
    out += layer;
    out.blocks += j + 1 < layers ? layer.blocks : 0;
  }
  out.vertices = grid.num_vertices() * static_cast<int64_t>(layers);
  return out;
}

template absl::StatusOr<BandSurvey> SurveyBand<3>(const Grid<3>&, const Band&, double, const Monitor*);
template absl::StatusOr<BandSurvey> SurveyBand<4>(const Grid<4>&, const Band&, double, const Monitor*);

}  // namespace ariso
