#include "ariso/product/product.h"

#include <cmath>
#include <string>

#include "absl/strings/str_cat.h"
#include "ariso/base/status_macros.h"
#include "ariso/fourd/interval_volume.h"

namespace ariso {
namespace {

// The tetrahedra of a 4D isosurface, indexed for slicing.
TetSurface TetsOf(Isosurface<4> iso, StageSeconds& seconds) {
  for (auto& stage : iso.seconds) seconds.push_back(std::move(stage));
  Stopwatch watch;
  TetSurface out{std::move(iso.mesh), {}, iso.adaptive, iso.bricks};
  out.index = IndexForSlicing(out.mesh);
  seconds.emplace_back(Stage::kSliceIndex, watch.Lap());
  return out;
}

// The 4D isosurface of a 4D volume, or of a 3D volume's lift.
template <int D>
absl::StatusOr<TetSurface> ComputeTets(const Grid<D>& grid, const ValidQuery<D>& valid, const StageSeams<D>& seams,
                                       StageSeconds& seconds, const Monitor* monitor) {
  const ExtractQuery& q = valid.query();
  Isosurface<4> iso;
  if constexpr (D == 4) {
    ARISO_ASSIGN_OR_RETURN(iso, ExtractIsosurface(grid, q.request, valid.options(), monitor, seams));
  } else {
    Stopwatch watch;
    ARISO_ASSIGN_OR_RETURN(const Grid<4> lift, LiftToLayers(grid, q.interval_isovalues));
    seconds.emplace_back(Stage::kLift, watch.Lap());
    ARISO_ASSIGN_OR_RETURN(iso, ExtractIsosurface(lift, LiftedRequest(q.request, lift.dims[3]), monitor));
  }
  return TetsOf(std::move(iso), seconds);
}

// The product of a query from its volume's isosurface: `triangles()` gives
// a 3D volume's (Isosurface<3>), `tets(seconds)` the 4D isosurface of a 4D
// volume or of an interval volume's lift (TetSurface), through `tets_seam`.
template <int D, class Triangles, class Tets>
absl::StatusOr<Product> Assemble(const ValidQuery<D>& valid, const Triangles& triangles, const Tets& tets,
                                 const Seam<TetSurface>& tets_seam, const Monitor* monitor) {
  const ExtractQuery& q = valid.query();
  const IsosurfaceRequest& r = q.request;
  const std::string mode = r.full ? "full" : "adaptive";
  Product p;
  StageSeconds seconds;
  if (D == 3 && q.interval_isovalues.empty()) {
    ARISO_ASSIGN_OR_RETURN(Isosurface<3> iso, triangles());
    p.stats = MakeExtractStats(iso.mesh, r.isovalue, mode);
    p.stats.adaptive = iso.adaptive;
    p.stats.bricks = iso.bricks;
    seconds = std::move(iso.seconds);
    p.triangles = std::move(iso.mesh);
  } else {
    ARISO_ASSIGN_OR_RETURN(p.tets, ThroughSeam(tets_seam, [&] { return tets(seconds); }));
    p.stats = MakeExtractStats(p.tets->mesh, r.isovalue, mode);
    p.stats.adaptive = p.tets->counts;
    p.stats.bricks = p.tets->bricks;
    if (!q.interval_isovalues.empty()) {
      SetIntervalStats(p.stats, q.interval_isovalues, TetrahedraVolume(p.tets->mesh));
    }
    if (q.time || q.boundary) {
      Stopwatch watch;
      if (q.time) {
        ARISO_ASSIGN_OR_RETURN(p.triangles, SliceAtTime(p.tets->mesh, *q.time, &p.tets->index, monitor));
        seconds.emplace_back(Stage::kSlice, watch.Lap());
        p.stats.time = *q.time;
      } else {
        p.triangles = BoundarySurface(p.tets->mesh);
        seconds.emplace_back(Stage::kBoundary, watch.Lap());
      }
      p.triangles_of_tets = true;
      p.stats.vertices = static_cast<int64_t>(p.triangles.positions.size());
      p.stats.triangles = static_cast<int64_t>(p.triangles.simplices.size());
    }
  }
  if (q.analyze) {
    Stopwatch watch;
    if (p.is_tetrahedra()) {
      p.stats.topology = AnalyzeMesh(p.tets->mesh);
      p.stats.topology_dimension = 4;
    } else {
      p.stats.topology = AnalyzeMesh(p.triangles);
      p.stats.topology_dimension = 3;
    }
    seconds.emplace_back(Stage::kAnalyze, watch.Lap());
  }
  p.stats.seconds = std::move(seconds);
  return p;
}

}  // namespace

// A query checked against a volume's dims, spacing and origin (a Grid or a
// BrickSource).
template <int D, class Volume>
absl::StatusOr<ValidQuery<D>> ValidateQueryOf(const Volume& grid, const ExtractQuery& q) {
  const IsosurfaceRequest& r = q.request;
  if (r.full && (r.band || !r.roi_lo.empty() || !r.roi_hi.empty() || r.min_component != 0)) {
    return absl::InvalidArgumentError("band, roi and min_component apply to adaptive extraction only, not to full");
  }
  const bool interval = !q.interval_isovalues.empty();
  if (interval && r.brick > 0) {
    return absl::InvalidArgumentError("interval volumes are not made in bricks yet: use brick 0");
  }
  if (interval && D == 4) return absl::InvalidArgumentError("interval volumes are made from 3D volumes only");
  if (q.time && D == 3 && !interval) {
    return absl::InvalidArgumentError("a slice time applies to 4D volumes and interval volumes only");
  }
  if (q.boundary && (!interval || q.time)) {
    return absl::InvalidArgumentError("a boundary applies to interval volumes without a time only");
  }
  if (q.time) {
    // The time range: the 4th axis in world units, or the layers.
    double first = 0, last = static_cast<double>(q.interval_isovalues.size()) - 1;
    if constexpr (D == 4) {
      first = grid.origin[3];
      last = grid.origin[3] + grid.spacing[3] * static_cast<double>(grid.dims[3] - 1);
    }
    if (!std::isfinite(*q.time) || *q.time < first || *q.time > last) {
      return absl::InvalidArgumentError(
          absl::StrCat("the slice time must lie in [", first, ", ", last, "], the ",
                       D == 4 ? "volume's time range" : "interval volume's time range (its layers)"));
    }
  }
  if (interval) return ValidQuery<D>(q, {});  // the lift's request is checked when it is made
  ARISO_ASSIGN_OR_RETURN(PartitionOptions<D> options, ValidateRequest<D>(grid.dims, r));
  return ValidQuery<D>(q, std::move(options));
}

template <int D>
absl::StatusOr<ValidQuery<D>> ValidateQuery(const Grid<D>& grid, const ExtractQuery& q) {
  return ValidateQueryOf<D>(grid, q);
}

template <int D>
absl::StatusOr<ValidQuery<D>> ValidateQuery(const BrickSource<D>& source, const ExtractQuery& q) {
  if (q.request.brick <= 0) {
    return absl::InvalidArgumentError("a volume read by region is meshed in bricks: the query needs a brick > 0");
  }
  return ValidateQueryOf<D>(source, q);
}

template <int D>
absl::StatusOr<Product> MakeProduct(const Grid<D>& grid, const ValidQuery<D>& valid, const ProductSeams<D>& seams,
                                    const Monitor* monitor) {
  const auto triangles = [&]() -> absl::StatusOr<Isosurface<3>> {
    if constexpr (D == 3) return ExtractIsosurface(grid, valid.query().request, valid.options(), monitor, seams.stages);
    return absl::InternalError("no triangles of a 4D volume");
  };
  const auto tets = [&](StageSeconds& seconds) { return ComputeTets(grid, valid, seams.stages, seconds, monitor); };
  return Assemble(valid, triangles, tets, seams.tets, monitor);
}

template <int D>
absl::StatusOr<Product> MakeProduct(const BrickSource<D>& source, const ValidQuery<D>& valid,
                                    const BrickedOptions& options, const Seam<TetSurface>& tets_seam,
                                    const Monitor* monitor) {
  const IsosurfaceRequest& r = valid.query().request;
  const auto triangles = [&]() -> absl::StatusOr<Isosurface<3>> {
    if constexpr (D == 3) return ExtractBricked(source, r, options, monitor);
    return absl::InternalError("no triangles of a 4D volume");
  };
  const auto tets = [&](StageSeconds& seconds) -> absl::StatusOr<TetSurface> {
    if constexpr (D == 4) {
      ARISO_ASSIGN_OR_RETURN(Isosurface<4> iso, ExtractBricked(source, r, options, monitor));
      return TetsOf(std::move(iso), seconds);
    }
    return absl::InternalError("no tetrahedra of a bricked 3D volume");
  };
  return Assemble(valid, triangles, tets, tets_seam, monitor);
}

template <int D>
BrickSource<D> BricksOf(const VolumeSource& source) {
  const VolumeShape& shape = source.shape();
  BrickSource<D> out;
  out.type = shape.type;
  for (int a = 0; a < D; ++a) {
    out.dims[a] = shape.dims[a];
    out.spacing[a] = shape.spacing[a];
    out.origin[a] = shape.origin[a];
  }
  out.index_to_world = shape.index_to_world;
  out.read = [&source](const std::array<int64_t, D>& lo, const std::array<int64_t, D>& hi,
                       const Monitor* monitor) -> absl::StatusOr<Grid<D>> {
    std::array<int64_t, 4> lo4{}, hi4{1, 1, 1, 1};
    std::copy(lo.begin(), lo.end(), lo4.begin());
    std::copy(hi.begin(), hi.end(), hi4.begin());
    ARISO_ASSIGN_OR_RETURN(Volume region, source.ReadRegion(lo4, hi4, monitor));
    Grid<D>* grid = std::get_if<Grid<D>>(&region);
    if (grid == nullptr) return absl::InternalError("a region of another dimension");
    return std::move(*grid);
  };
  return out;
}

template absl::StatusOr<ValidQuery<3>> ValidateQuery<3>(const Grid<3>&, const ExtractQuery&);
template absl::StatusOr<ValidQuery<4>> ValidateQuery<4>(const Grid<4>&, const ExtractQuery&);
template absl::StatusOr<Product> MakeProduct<3>(const Grid<3>&, const ValidQuery<3>&, const ProductSeams<3>&,
                                                const Monitor*);
template absl::StatusOr<Product> MakeProduct<4>(const Grid<4>&, const ValidQuery<4>&, const ProductSeams<4>&,
                                                const Monitor*);
template absl::StatusOr<ValidQuery<3>> ValidateQuery<3>(const BrickSource<3>&, const ExtractQuery&);
template absl::StatusOr<ValidQuery<4>> ValidateQuery<4>(const BrickSource<4>&, const ExtractQuery&);
template absl::StatusOr<Product> MakeProduct<3>(const BrickSource<3>&, const ValidQuery<3>&, const BrickedOptions&,
                                                const Seam<TetSurface>&, const Monitor*);
template absl::StatusOr<Product> MakeProduct<4>(const BrickSource<4>&, const ValidQuery<4>&, const BrickedOptions&,
                                                const Seam<TetSurface>&, const Monitor*);
template BrickSource<3> BricksOf<3>(const VolumeSource&);
template BrickSource<4> BricksOf<4>(const VolumeSource&);

}  // namespace ariso
