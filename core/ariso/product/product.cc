#include "ariso/product/product.h"

#include <cmath>
#include <string>

#include "absl/strings/str_cat.h"
#include "ariso/base/status_macros.h"
#include "ariso/fourd/interval_volume.h"

namespace ariso {
namespace {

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
  for (auto& stage : iso.seconds) seconds.push_back(std::move(stage));
  Stopwatch watch;
  TetSurface out{std::move(iso.mesh), {}, iso.adaptive, iso.bricks};
  out.index = IndexForSlicing(out.mesh);
  seconds.emplace_back(Stage::kSliceIndex, watch.Lap());
  return out;
}

}  // namespace

template <int D>
absl::StatusOr<ValidQuery<D>> ValidateQuery(const Grid<D>& grid, const ExtractQuery& q) {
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
  ARISO_ASSIGN_OR_RETURN(PartitionOptions<D> options, ValidateRequest(grid, r));
  return ValidQuery<D>(q, std::move(options));
}

template <int D>
absl::StatusOr<Product> MakeProduct(const Grid<D>& grid, const ValidQuery<D>& valid, const ProductSeams<D>& seams,
                                    const Monitor* monitor) {
  const ExtractQuery& q = valid.query();
  const IsosurfaceRequest& r = q.request;
  const std::string mode = r.full ? "full" : "adaptive";
  Product p;
  StageSeconds seconds;
  if (D == 3 && q.interval_isovalues.empty()) {
    if constexpr (D == 3) {
      ARISO_ASSIGN_OR_RETURN(Isosurface<3> iso, ExtractIsosurface(grid, r, valid.options(), monitor, seams.stages));
      p.stats = MakeExtractStats(iso.mesh, r.isovalue, mode);
      p.stats.adaptive = iso.adaptive;
      p.stats.bricks = iso.bricks;
      seconds = std::move(iso.seconds);
      p.triangles = std::move(iso.mesh);
    }
  } else {
    ARISO_ASSIGN_OR_RETURN(
        p.tets, ThroughSeam(seams.tets, [&] { return ComputeTets(grid, valid, seams.stages, seconds, monitor); }));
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

template absl::StatusOr<ValidQuery<3>> ValidateQuery<3>(const Grid<3>&, const ExtractQuery&);
template absl::StatusOr<ValidQuery<4>> ValidateQuery<4>(const Grid<4>&, const ExtractQuery&);
template absl::StatusOr<Product> MakeProduct<3>(const Grid<3>&, const ValidQuery<3>&, const ProductSeams<3>&,
                                                const Monitor*);
template absl::StatusOr<Product> MakeProduct<4>(const Grid<4>&, const ValidQuery<4>&, const ProductSeams<4>&,
                                                const Monitor*);

}  // namespace ariso
