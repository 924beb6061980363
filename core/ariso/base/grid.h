// Regular grids of scalar samples in 3D and 4D.
//
// A Grid<D> has dims[0] x ... x dims[D-1] vertices; x (axis 0) varies
// fastest. For D = 4 the last axis is time. Samples keep the type they had
// on disk, so a loaded volume costs exactly
//
//     ScalarSize(type) bytes per vertex  (1 for uint8 ... 8 for float64)
//
// plus a constant (this struct, ~100 bytes). Nothing else is stored per
// vertex.
//
//   ARISO_ASSIGN_OR_RETURN(Grid<3> g, MakeGrid<3>({64, 64, 93}, std::move(samples)));
//   double v = g.Value(g.Index({3, 4, 5}));
//   g.Visit([&](const auto& samples) { /* samples is std::vector<T> */ });
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <optional>
#include <variant>
#include <vector>

#include "absl/status/statusor.h"
#include "ariso/base/scalar_type.h"

namespace ariso {

// One vector per supported native type; exactly one is held.
using Samples = std::variant<std::vector<uint8_t>, std::vector<int8_t>, std::vector<uint16_t>, std::vector<int16_t>,
                             std::vector<uint32_t>, std::vector<int32_t>, std::vector<float>, std::vector<double>>;

ScalarType SamplesType(const Samples& samples);
size_t SamplesCount(const Samples& samples);

// Range of the finite samples; `non_finite` counts NaN and +-inf samples
// (only float types can have them). For a grid without finite samples
// min = max = 0.
struct ValueRange {
  double min = 0;
  double max = 0;
  int64_t non_finite = 0;
};

ValueRange ComputeValueRange(const Samples& samples);

template <int D>
constexpr std::array<double, D> UnitSpacing() {
  std::array<double, D> s{};
  s.fill(1.0);
  return s;
}

template <int D>
struct Grid {
  static_assert(D == 3 || D == 4, "ariso grids are 3D or 4D");
  static constexpr int kDim = D;

  std::array<int64_t, D> dims{};    // vertex counts per axis, each >= 1
  std::array<double, D> spacing{};  // world units per index step (1 when unknown)
  std::array<double, D> origin{};   // world position of vertex 0
  Samples samples;                  // prod(dims) samples, x fastest
  ValueRange range;                 // of `samples`, kept up to date by MakeGrid
  // World position of voxel index (i, j, k) when the file gives a full
  // affine (NIfTI's sform or qform, with rotations, flips, shears): row-major
  // 3x4, world_r = m[4r] i + m[4r+1] j + m[4r+2] k + m[4r+3]. Meshes are built
  // in the grid's own frame (origin + index * spacing); writers that hold a
  // transform (glTF) map that frame to this one. nullopt: the grid frame is
  // the world. 104 bytes per grid, nothing per voxel.
  std::optional<std::array<double, 12>> index_to_world;

  ScalarType type() const { return SamplesType(samples); }
  int64_t num_vertices() const {
    int64_t n = 1;
    for (int64_t d : dims) n *= d;
    return n;
  }
  // Bytes held by the samples (the per-vertex cost above times the count).
  size_t sample_bytes() const { return static_cast<size_t>(num_vertices()) * ScalarSize(type()); }

  int64_t Index(const std::array<int64_t, D>& p) const {
    int64_t index = 0;
    for (int a = D - 1; a >= 0; --a) index = index * dims[a] + p[a];
    return index;
  }
  // Linear index step along each axis.
  std::array<int64_t, D> strides() const {
    std::array<int64_t, D> s{};
    int64_t step = 1;
    for (int a = 0; a < D; ++a) {
      s[a] = step;
      step *= dims[a];
    }
    return s;
  }
  // A sample as double. For hot loops use Visit and the typed vector.
  double Value(int64_t index) const {
    return std::visit([index](const auto& v) { return static_cast<double>(v[index]); }, samples);
  }
  template <class F>
  decltype(auto) Visit(F&& f) const {
    return std::visit(std::forward<F>(f), samples);
  }
};

// What a grid keeps of a spacing or an origin a file gives: an unknown
// (non-finite, or zero) spacing is 1, an unknown origin 0.
inline double KnownSpacing(double s) { return std::isfinite(s) && s != 0 ? s : 1.0; }
inline double KnownOrigin(double o) { return std::isfinite(o) ? o : 0.0; }

// Checks dims (each >= 1, product without overflow and equal to the sample
// count), fills unit spacing / zero origin when not given (KnownSpacing,
// KnownOrigin), computes the value range.
template <int D>
absl::StatusOr<Grid<D>> MakeGrid(const std::array<int64_t, D>& dims, Samples samples,
                                 const std::array<double, D>& spacing = UnitSpacing<D>(),
                                 const std::array<double, D>& origin = {});

// The samples of vertices lo..hi-1 on each axis as a grid of dims hi - lo,
// the same type and spacing, origin = origin + lo * spacing, index_to_world
// kept (it maps the whole grid's indices). InvalidArgument for a region that
// is empty or reaches outside the grid. Memory: the region's samples.
template <int D>
absl::StatusOr<Grid<D>> CopyRegion(const Grid<D>& grid, const std::array<int64_t, D>& lo,
                                   const std::array<int64_t, D>& hi);

// A volume read from a file whose dimension is known only at run time.
using Volume = std::variant<Grid<3>, Grid<4>>;

inline int VolumeDimension(const Volume& v) { return v.index() == 0 ? 3 : 4; }

// Product of dims with overflow and sign checks; InvalidArgument when a size
// is < 1 or the product exceeds `limit`.
absl::StatusOr<int64_t> CheckedVertexCount(const int64_t* dims, int count, int64_t limit);

}  // namespace ariso
