#include "ariso/extract/extract_full.h"

#include <bit>
#include <cmath>
#include <limits>
#include <string>
#include <type_traits>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "absl/strings/str_cat.h"
#include "ariso/base/cube.h"
#include "ariso/base/grid_index.h"
#include "ariso/base/iso_table.h"
#include "ariso/extract/edge_vertex.h"

namespace ariso {
namespace {

// Geometry of the x-rows of a grid: a row is identified by its coordinates
// on axes 1..D-1; row r holds samples [r * nx, (r + 1) * nx).
template <int D>
struct RowLayout {
  std::array<int64_t, D> dims;
  std::array<int64_t, D> row_stride{};  // row index step per axis (axis 0 unused)
  int64_t rows = 1;
  int64_t words = 0;

  explicit RowLayout(const std::array<int64_t, D>& d) : dims(d) {
    for (int a = 1; a < D; ++a) {
      row_stride[a] = rows;
      rows *= dims[a];
    }
    words = (dims[0] + 63) / 64;
  }
  // The coordinates of row r (x = 0).
  std::array<int64_t, D> Coords(int64_t r) const { return RowCoordsOf<int64_t>(dims, r); }
  // Bits of word w at valid lower x-positions of x-edges / cubes (x < nx-1).
  uint64_t CubeMask(int64_t w) const {
    const int64_t valid = dims[0] - 1 - w * 64;
    return valid <= 0 ? 0 : LowBits(static_cast<int>(std::min<int64_t>(valid, 64)));
  }
};

// Word w of the labels of x + 1 in a row.
inline uint64_t NextWord(const uint64_t* row, int64_t w, int64_t words) {
  return (row[w] >> 1) | (w + 1 < words ? row[w + 1] << 63 : 0);
}

// Bipolar-edge bits of word w along `axis` from row r (x-edges: x to x+1;
// other axes: row r to the row one step along `axis`).
template <int D>
uint64_t EdgeWord(const SignLabels<D>& labels, const RowLayout<D>& layout, int64_t r, int axis, int64_t w) {
  const uint64_t* row = labels.row(r);
  if (axis == 0) return (row[w] ^ NextWord(row, w, layout.words)) & layout.CubeMask(w);
  return row[w] ^ labels.row(r + layout.row_stride[axis])[w];
}

// How a cube row's edges map onto edge groups: group (j, axis) holds the
// bipolar edges along `axis` that start in the j-th of the 2^(D-1) rows of
// the cube row (j's bit a-1 is the offset along axis a).
template <int D>
struct CubeRowPlan {
  static constexpr int kRows = 1 << (D - 1);
  static constexpr int kGroups = kRows + (D - 1) * kRows / 2;
  std::array<int64_t, kRows> row_offset{};   // row index offset of row j
  std::array<uint8_t, kGroups> group_row{};  // j of group g
  std::array<uint8_t, kGroups> group_axis{};
  std::array<uint8_t, kCubeEdges<D>> edge_group{};
  std::array<uint8_t, kCubeEdges<D>> edge_dx{};  // x offset of the edge's lower end

  explicit CubeRowPlan(const RowLayout<D>& layout) {
    for (int j = 0; j < kRows; ++j) {
      for (int a = 1; a < D; ++a) {
        if (j >> (a - 1) & 1) row_offset[j] += layout.row_stride[a];
      }
    }
    int g = 0;
    std::array<std::array<int, D>, kRows> index{};
    for (int a = 0; a < D; ++a) {
      for (int j = 0; j < kRows; ++j) {
        if (a > 0 && (j >> (a - 1) & 1)) continue;
        group_row[g] = static_cast<uint8_t>(j);
        group_axis[g] = static_cast<uint8_t>(a);
        index[j][a] = g++;
      }
    }
    for (int e = 0; e < kCubeEdges<D>; ++e) {
      const CubeEdge& edge = CubeEdges<D>()[e];
      edge_group[e] = static_cast<uint8_t>(index[edge.lo >> 1][edge.axis]);
      edge_dx[e] = edge.lo & 1;
    }
  }
};

// The labels of one 64-cube word of a cube row: for row j, `at[j]` holds the
// labels of x and `next[j]` those of x + 1, bit per cube.
template <int D>
struct CubeWord {
  static constexpr int kRows = 1 << (D - 1);
  std::array<uint64_t, kRows> at{}, next{};
  uint64_t active = 0;  // cubes with corners of both signs

  CubeWord(const SignLabels<D>& labels, const RowLayout<D>& layout, const CubeRowPlan<D>& plan, int64_t r, int64_t w) {
    uint64_t any = 0, all = ~uint64_t{0};
    for (int j = 0; j < kRows; ++j) {
      const uint64_t* row = labels.row(r + plan.row_offset[j]);
      at[j] = row[w];
      next[j] = NextWord(row, w, layout.words);
      any |= at[j] | next[j];
      all &= at[j] & next[j];
    }
    active = any & ~all & layout.CubeMask(w);
  }
  // Corner c of the cube at bit b: x offset c & 1, row c >> 1.
  uint32_t Case(int b) const {
    uint32_t labels = 0;
    for (int j = 0; j < kRows; ++j) {
      labels |= static_cast<uint32_t>((at[j] >> b) & 1) << (2 * j);
      labels |= static_cast<uint32_t>((next[j] >> b) & 1) << (2 * j + 1);
    }
    return labels;
  }
};

template <int D>
bool IsCubeRow(const RowLayout<D>& layout, int64_t r) {
  const auto p = layout.Coords(r);
  for (int a = 1; a < D; ++a) {
    if (p[a] >= layout.dims[a] - 1) return false;
  }
  return layout.dims[0] >= 2;
}

// Vertex on the grid edge from linear sample index i0 along `axis`.
template <int D, class T>
struct VertexMaker {
  const std::vector<T>& s;
  const Grid<D>& grid;
  std::array<int64_t, D> stride;
  double iso;

  double Interpolant(int64_t i0, int64_t i1) const {
    return EdgeInterpolant(static_cast<double>(s[i0]), static_cast<double>(s[i1]), iso);
  }
  // Unit normal against the gradient, interpolated between the ends of the
  // edge from grid vertex p (linear index i) along `axis`; 0 where flat.
  Point<D> Normal(const std::array<int64_t, D>& p, int axis, int64_t i, double t) const {
    std::array<int64_t, D> p1 = p;
    ++p1[axis];
    auto value = [this](int64_t j) { return static_cast<double>(s[j]); };
    return BlendNormal<D>(Gradient<D>(value, grid.dims, stride, p, i),
                          Gradient<D>(value, grid.dims, stride, p1, i + stride[axis]), t);
  }
};

template <int D>
struct Counts {
  std::vector<int64_t> vertex_offset;   // per (row, axis): first vertex id, then the total
  std::vector<int64_t> simplex_offset;  // per row: first simplex (0 count for non-cube rows)
};

}  // namespace

template <int D>
absl::StatusOr<Mesh<D>> ExtractFull(const Grid<D>& grid, const SignLabels<D>& labels, double isovalue,
                                    const FullExtractOptions& options, const Monitor* monitor) {
  if (!std::isfinite(isovalue)) return absl::InvalidArgumentError("the isovalue must be a finite number");
  if (labels.dims != grid.dims) return absl::InvalidArgumentError("sign labels do not match the grid");
  const RowLayout<D> layout(grid.dims);
  const CubeRowPlan<D> plan(layout);
  constexpr int kGroups = CubeRowPlan<D>::kGroups;
  const int64_t rows = layout.rows;
  StageProgress progress(monitor, "extract", 3 * rows);

  // Pass 1: bipolar edges per (row, axis) and simplices per cube row.
  Counts<D> counts;
  counts.vertex_offset.assign(static_cast<size_t>(rows * D + 1), 0);
  counts.simplex_offset.assign(static_cast<size_t>(rows + 1), 0);
  tbb::parallel_for(tbb::blocked_range<int64_t>(0, rows, 16), [&](const tbb::blocked_range<int64_t>& range) {
    if (progress.Cancelled()) return;
    for (int64_t r = range.begin(); r != range.end(); ++r) {
      const auto p = layout.Coords(r);
      for (int a = 0; a < D; ++a) {
        if (a > 0 && p[a] + 1 >= layout.dims[a]) continue;
        int64_t n = 0;
        for (int64_t w = 0; w < layout.words; ++w) n += std::popcount(EdgeWord<D>(labels, layout, r, a, w));
        counts.vertex_offset[r * D + a] = n;
      }
      if (!IsCubeRow<D>(layout, r)) continue;
      int64_t n = 0;
      for (int64_t w = 0; w < layout.words; ++w) {
        const CubeWord<D> cw(labels, layout, plan, r, w);
        for (uint64_t bits = cw.active; bits != 0; bits &= bits - 1) {
          n += LookupPatch<D>(cw.Case(std::countr_zero(bits))).size;
        }
      }
      counts.simplex_offset[r] = n;
    }
    progress.Add(static_cast<int64_t>(range.size()));
  });
  if (progress.Cancelled()) return absl::CancelledError("extraction cancelled");

  // Pass 2: prefix sums give every row its output ranges.
  auto exclusive_scan = [](std::vector<int64_t>& v) {
    int64_t sum = 0;
    for (int64_t& x : v) {
      const int64_t n = x;
      x = sum;
      sum += n;
    }
  };
  exclusive_scan(counts.vertex_offset);
  exclusive_scan(counts.simplex_offset);
  const int64_t num_vertices = counts.vertex_offset.back();
  const int64_t num_simplices = counts.simplex_offset.back();
  if (num_vertices > std::numeric_limits<uint32_t>::max()) {
    return absl::ResourceExhaustedError(
        absl::StrCat("the isosurface has ", num_vertices, " vertices; at most 2^32 - 1 are supported"));
  }

  Mesh<D> mesh;
  mesh.grid_dims = grid.dims;
  mesh.spacing = grid.spacing;
  mesh.origin = grid.origin;
  mesh.positions.resize(static_cast<size_t>(num_vertices));
  if (options.normals) mesh.normals.resize(static_cast<size_t>(num_vertices));
  mesh.simplices.resize(static_cast<size_t>(num_simplices));

  // Pass 3: vertices, in (row, axis, x) order.
  grid.Visit([&](const auto& samples) {
    using T = typename std::decay_t<decltype(samples)>::value_type;
    const VertexMaker<D, T> maker{samples, grid, grid.strides(), isovalue};
    tbb::parallel_for(tbb::blocked_range<int64_t>(0, rows, 16), [&](const tbb::blocked_range<int64_t>& range) {
      if (progress.Cancelled()) return;
      for (int64_t r = range.begin(); r != range.end(); ++r) {
        const auto p = layout.Coords(r);
        for (int a = 0; a < D; ++a) {
          int64_t id = counts.vertex_offset[r * D + a];
          if (id == counts.vertex_offset[r * D + a + 1]) continue;
          for (int64_t w = 0; w < layout.words; ++w) {
            for (uint64_t bits = EdgeWord<D>(labels, layout, r, a, w); bits != 0; bits &= bits - 1) {
              std::array<int64_t, D> q = p;
              q[0] = w * 64 + std::countr_zero(bits);
              const int64_t i0 = r * layout.dims[0] + q[0];
              const int64_t i1 = i0 + maker.stride[a];
              const double t = maker.Interpolant(i0, i1);
              Point<D>& pos = mesh.positions[id];
              for (int k = 0; k < D; ++k) pos[k] = static_cast<float>(q[k]);
              pos[a] = static_cast<float>(static_cast<double>(q[a]) + t);
              if (options.normals) mesh.normals[id] = maker.Normal(q, a, i0, t);
              ++id;
            }
          }
        }
      }
      progress.Add(static_cast<int64_t>(range.size()));
    });
  });
  if (progress.Cancelled()) return absl::CancelledError("extraction cancelled");

  // Pass 4: simplices, in (cube row, x, table) order.
  tbb::parallel_for(tbb::blocked_range<int64_t>(0, rows, 16), [&](const tbb::blocked_range<int64_t>& range) {
    if (progress.Cancelled()) return;
    for (int64_t r = range.begin(); r != range.end(); ++r) {
      int64_t out = counts.simplex_offset[r];
      if (out == counts.simplex_offset[r + 1]) continue;
      std::array<int64_t, kGroups> base{};
      for (int g = 0; g < kGroups; ++g) {
        base[g] = counts.vertex_offset[(r + plan.row_offset[plan.group_row[g]]) * D + plan.group_axis[g]];
      }
      for (int64_t w = 0; w < layout.words; ++w) {
        const CubeWord<D> cw(labels, layout, plan, r, w);
        std::array<uint64_t, kGroups> mask{};
        for (int g = 0; g < kGroups; ++g) {
          const int j = plan.group_row[g], a = plan.group_axis[g];
          mask[g] = a == 0 ? (cw.at[j] ^ cw.next[j]) & layout.CubeMask(w) : cw.at[j] ^ cw.at[j + (1 << (a - 1))];
        }
        for (uint64_t bits = cw.active; bits != 0; bits &= bits - 1) {
          const int b = std::countr_zero(bits);
          const IsoPatch<D> patch = LookupPatch<D>(cw.Case(b));
          for (uint32_t i = 0; i < patch.size; ++i) {
            const uint8_t* edges = patch.simplex(i);
            Simplex<D>& s = mesh.simplices[out++];
            for (int k = 0; k < D; ++k) {
              const int g = plan.edge_group[edges[k]];
              s[k] = static_cast<uint32_t>(base[g] + std::popcount(mask[g] & LowBits(b + plan.edge_dx[edges[k]])));
            }
          }
        }
        for (int g = 0; g < kGroups; ++g) base[g] += std::popcount(mask[g]);
      }
    }
    progress.Add(static_cast<int64_t>(range.size()));
  });
  if (progress.Cancelled()) return absl::CancelledError("extraction cancelled");
  return mesh;
}

template absl::StatusOr<Mesh<3>> ExtractFull<3>(const Grid<3>&, const SignLabels<3>&, double, const FullExtractOptions&,
                                                const Monitor*);
template absl::StatusOr<Mesh<4>> ExtractFull<4>(const Grid<4>&, const SignLabels<4>&, double, const FullExtractOptions&,
                                                const Monitor*);

}  // namespace ariso
