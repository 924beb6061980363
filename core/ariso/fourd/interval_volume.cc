#include "ariso/fourd/interval_volume.h"

#include <algorithm>
#include <cmath>

#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>
#include <tbb/parallel_sort.h>

#include "absl/strings/str_cat.h"

namespace ariso {
namespace {

// det[b - a, c - a, d - a] of the (x, y, z) parts: 6 x the signed volume.
double Det3(const Point<4>& a, const Point<4>& b, const Point<4>& c, const Point<4>& d) {
  const double u[3] = {static_cast<double>(b[0]) - a[0], static_cast<double>(b[1]) - a[1],
                       static_cast<double>(b[2]) - a[2]};
  const double v[3] = {static_cast<double>(c[0]) - a[0], static_cast<double>(c[1]) - a[1],
                       static_cast<double>(c[2]) - a[2]};
  const double w[3] = {static_cast<double>(d[0]) - a[0], static_cast<double>(d[1]) - a[1],
                       static_cast<double>(d[2]) - a[2]};
  return u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0]) + u[2] * (v[0] * w[1] - v[1] * w[0]);
}

double Det3(const Mesh<4>& m, const Simplex<4>& t) {
  return Det3(m.positions[t[0]], m.positions[t[1]], m.positions[t[2]], m.positions[t[3]]);
}

// The lift keeps float64 samples as they are and makes float32 of the rest.
bool LiftIsDouble(const Grid<3>& grid) { return grid.type() == ScalarType::kFloat64; }

}  // namespace

double LiftBytes(const Grid<3>& grid, size_t layers) {
  return static_cast<double>(grid.num_vertices()) * static_cast<double>(layers) * (LiftIsDouble(grid) ? 8 : 4);
}

IsosurfaceRequest LiftedRequest(IsosurfaceRequest request, int64_t layers) {
  request.isovalue = 0;
  if (request.roi_lo.size() == 3 && request.roi_hi.size() == 3) {
    request.roi_lo.push_back(0);
    request.roi_hi.push_back(layers - 1);
  }
  return request;
}

absl::StatusOr<Grid<4>> LiftToLayers(const Grid<3>& grid, const std::vector<double>& isovalues) {
  if (isovalues.size() < 2 || isovalues.size() > 1024) {
    return absl::InvalidArgumentError(
        absl::StrCat("an interval volume needs 2 to 1024 isovalues, got ", isovalues.size()));
  }
  for (size_t j = 0; j < isovalues.size(); ++j) {
    if (!std::isfinite(isovalues[j])) return absl::InvalidArgumentError("isovalues must be finite");
    if (j > 0 && !(isovalues[j] > isovalues[j - 1])) {
      return absl::InvalidArgumentError(
          absl::StrCat("isovalues must increase strictly, got ", isovalues[j - 1], " then ", isovalues[j]));
    }
  }
  const int64_t n = grid.num_vertices();
  const auto layers = static_cast<int64_t>(isovalues.size());
  if (n > (int64_t{1} << 40) / layers) {
    return absl::ResourceExhaustedError(
        absl::StrCat("the lift of ", n, " voxels to ", layers, " layers exceeds 2^40 samples"));
  }
  auto lift = [&](auto zero) -> Samples {
    using T = decltype(zero);
    std::vector<T> out(static_cast<size_t>(n * layers));
    grid.Visit([&](const auto& v) {
      tbb::parallel_for(int64_t{0}, layers, [&](int64_t j) {
        const double s = isovalues[static_cast<size_t>(j)];
        T* dst = out.data() + j * n;
        for (int64_t i = 0; i < n; ++i) dst[i] = static_cast<T>(static_cast<double>(v[static_cast<size_t>(i)]) - s);
      });
    });
    return out;
  };
  Samples samples = LiftIsDouble(grid) ? lift(0.0) : lift(0.0f);
  return MakeGrid<4>({grid.dims[0], grid.dims[1], grid.dims[2], layers}, std::move(samples),
                     {grid.spacing[0], grid.spacing[1], grid.spacing[2], 1.0},
                     {grid.origin[0], grid.origin[1], grid.origin[2], 0.0});
}

double TetrahedraVolume(const Mesh<4>& tets) {
  const double sum = tbb::parallel_reduce(
      tbb::blocked_range<size_t>(0, tets.simplices.size()), 0.0,
      [&](const tbb::blocked_range<size_t>& r, double acc) {
        for (size_t i = r.begin(); i != r.end(); ++i) acc += Det3(tets, tets.simplices[i]);
        return acc;
      },
      std::plus<>());
  return sum / 6 * tets.spacing[0] * tets.spacing[1] * tets.spacing[2];
}

Mesh<3> BoundarySurface(const Mesh<4>& tets) {
  // Every face as its sorted vertex triple plus the tetrahedron and the
  // corner it is opposite; faces in exactly one tetrahedron are kept.
  struct Face {
    uint32_t v[3];
    uint32_t tet;
    uint8_t opposite;
    bool operator<(const Face& o) const { return std::lexicographical_compare(v, v + 3, o.v, o.v + 3); }
    bool Same(const Face& o) const { return v[0] == o.v[0] && v[1] == o.v[1] && v[2] == o.v[2]; }
  };
  std::vector<Face> faces(tets.simplices.size() * 4);
  tbb::parallel_for(size_t{0}, tets.simplices.size(), [&](size_t i) {
    const Simplex<4>& t = tets.simplices[i];
    for (int c = 0; c < 4; ++c) {
      Face& f = faces[4 * i + static_cast<size_t>(c)];
      int n = 0;
      for (int k = 0; k < 4; ++k) {
        if (k != c) f.v[n++] = t[k];
      }
      std::sort(f.v, f.v + 3);
      f.tet = static_cast<uint32_t>(i);
      f.opposite = static_cast<uint8_t>(c);
    }
  });
  tbb::parallel_sort(faces.begin(), faces.end());

  Mesh<3> out;
  for (int a = 0; a < 3; ++a) {
    out.grid_dims[a] = tets.grid_dims[a];
    out.spacing[a] = tets.spacing[a];
    out.origin[a] = tets.origin[a];
  }
  std::vector<uint32_t> remap(tets.positions.size(), UINT32_MAX);
  auto vertex = [&](uint32_t v) {
    if (remap[v] == UINT32_MAX) {
      remap[v] = static_cast<uint32_t>(out.positions.size());
      const Point<4>& p = tets.positions[v];
      out.positions.push_back({p[0], p[1], p[2]});
    }
    return remap[v];
  };
  for (size_t i = 0; i < faces.size();) {
    size_t j = i + 1;
    while (j < faces.size() && faces[j].Same(faces[i])) ++j;
    if (j == i + 1) {
      // The face opposite corner c carries the orientation (-1)^c of the
      // remaining corners in order (mesh_check.h).
      const Simplex<4>& t = tets.simplices[faces[i].tet];
      const int c = faces[i].opposite;
      uint32_t tri[3];
      int n = 0;
      for (int k = 0; k < 4; ++k) {
        if (k != c) tri[n++] = t[k];
      }
      if (c % 2 == 1) std::swap(tri[1], tri[2]);
      out.simplices.push_back({vertex(tri[0]), vertex(tri[1]), vertex(tri[2])});
    }
    i = j;
  }
  return out;
}

}  // namespace ariso
