#include "ariso/product/work_estimate.h"

#include <algorithm>
#include <cmath>
#include <functional>

#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>

#include "ariso/analysis/band_survey.h"
#include "ariso/base/status_macros.h"
#include "ariso/extract/bricked.h"
#include "ariso/fourd/interval_volume.h"
#include "ariso/fourd/slice.h"

namespace ariso {
namespace {

// Bytes per unit of each term, and per computation.
struct Costs {
  double fixed = 0, vertex = 0, iso_vertex = 0, iso_simplex = 0, active = 0, rough4 = 0, rough8 = 0;
  double roi_cube = 0, cut_element = 0, edge = 0, slice_tet = 0, tet = 0, normal_vertex = 0, lift = 0;
};

// One huge page (resident_memory.h: malloc's large blocks get 2 MiB pages
// where the kernel allows): a block's last page is resident whole, and with
// huge pages the peaks of computations fitted without them came out up to
// 0.5 MiB above their estimates (2026-12-23, WorkEstimate). Two pages made
// the smallest ones' estimates "far above" their peaks (walnut full 1.37).
constexpr double kHugePages = 2 << 20;

// An interval volume's lift counts at its fitted share: it is freed before
// its tetrahedra are indexed and encoded, where large surfaces peak; but
// never less than the lift itself, which is resident while it is meshed.
double Apply(const Costs& c, const WorkTerms& t, bool normals) {
  const auto d = [](int64_t v) { return static_cast<double>(v); };
  const double linear = kHugePages + c.fixed + c.vertex * d(t.vertices) + c.iso_vertex * d(t.iso_vertices) +
                        c.iso_simplex * d(t.iso_simplices) + c.active * d(t.active_cubes) +
                        c.rough4 * d(t.rough_cubes_4) + c.rough8 * d(t.rough_cubes_8) + c.roi_cube * d(t.roi_cubes) +
                        c.cut_element * d(t.cut_elements) + c.edge * d(t.edges) + c.slice_tet * d(t.slice_tets) +
                        c.tet * d(t.tets) + c.lift * d(t.lift_bytes) +
                        (normals ? c.normal_vertex * d(t.iso_vertices + t.edges) : 0);
  return std::max(linear, kHugePages + c.fixed + d(t.lift_bytes));
}

// The computations, by what they compute and from what.
enum Model {
  kFull3,         // full resolution of a 3D volume,
  kFull4,         //   of a 4D one,
  kFullLift,      //   of a 3D one's lift (interval volumes)
  kCold3,         // adaptive from the samples, 3D, no band,
  kColdBand3,     //   with a band,
  kColdChecked3,  //   with the error bound checked exactly (box_error.h),
  kCold4,         //   4D,
  kColdLift,      //   a lift
  kPartition3,    // adaptive from a cached partition, 3D,
  kPartition4,    //   4D
  kTets4,         // from cached tetrahedra of a 4D volume,
  kTetsLift,      //   of a lift
  kModels
};

// Measured: the peak resident memory of ariso-server (allocator as
// ConfigureAllocator sets it; 2 worker threads, and 1 or 8 gave the same
// peaks) above what it held before, for 746 computations of 30 volumes (the
// shared scans, two volumes made from them of 35M and 112M voxels, the
// built-in fields at several sizes and noises) in two runs on 2026-12-24:
// 393, then 353 after conform's parts and the edge index in slabs moved
// some peaks by -45 % to +20 % (tests/server/work_estimate_test.cc keeps
// checking a sample). Fitted per row by a linear program to the least worst
// ratio that is never below a peak (within 2 % of it, the least mean
// ratio), plus 5 %: tools/fit_work_costs.py measures and fits them again
// (do, when the pipeline's memory changes).
// Bytes; in the comments, how many computations each row was fitted to and
// the worst ratio of estimate to peak among them (peaks below 16 MiB taken
// as 16 MiB: there the fixed costs of a call are the noise).
constexpr Costs kCosts[kModels] = {
    // kFull3 (74, 1.14): the labels, the mesh, its Draco copy and the stream.
    {.fixed = 2498357, .iso_simplex = 114, .normal_vertex = 35.6},
    // kFull4 (12, 1.17): the tetrahedra and their slice index.
    {.fixed = 1993772, .iso_vertex = 47.6, .iso_simplex = 33.3},
    // kFullLift (55, 1.38): the lift at its fitted share (Apply).
    {.fixed = 1370958, .iso_vertex = 15.1, .iso_simplex = 43.7, .lift = 0.599},
    // kCold3 (194, 2.45): conforming dominates (the pieces and moves around
    // rough cubes, the move check's simplices), then the extraction. The
    // same counts can peak 2x apart: the conforming rounds, not a count,
    // decide (docs/service.md, "Memory").
    {.fixed = 21562764, .vertex = 1.28, .iso_simplex = 44.3, .rough4 = 123, .rough8 = 251, .roi_cube = 104},
    // kColdBand3 (89, 2.20): a band's active cubes between its thresholds
    // are monotonic and merge, so what counts is the surface and roughness.
    {.fixed = 20124869, .iso_simplex = 73.8, .active = 20.4, .rough4 = 324, .rough8 = 41},
    // kColdChecked3 (40, 2.26): plus the full-resolution surface and its cells.
    {.fixed = 23376337, .iso_simplex = 137, .rough8 = 317},
    // kCold4 (38, 2.64).
    {.fixed = 32008677, .vertex = 2.31, .iso_simplex = 60.4, .rough8 = 1160},
    // kColdLift (89, 4.16): the lift's rough cubes are estimated from its
    // layers' 3D bands, which misjudges smooth surfaces by up to 4x (a
    // 2-layer lift of a smooth 256^3 sphere peaked 10 % above a fit without
    // it); its grid vertices (all layers) cover the lift.
    {.fixed = 11424091, .vertex = 17.8, .active = 620, .rough8 = 718},
    // kPartition3 (65, 1.62): the mesh of the cut elements and its encoding.
    {.fixed = 411218, .cut_element = 227, .edge = 19.2},
    // kPartition4 (10, 1.13).
    {.fixed = 977238, .cut_element = 276},
    // kTets4 (12, all peaks below 16 MiB): the slice of the tetrahedra it
    // cuts; the fixed part of the fit before (3 MiB, 17 computations).
    {.fixed = 3163233, .slice_tet = 246},
    // kTetsLift (68, 1.38): the same, for a lift's tetrahedra.
    {.fixed = 3024664, .slice_tet = 194, .tet = 1.72},
};

WorkTerms FromSurvey(const BandSurvey& s) {
  WorkTerms t;
  t.vertices = s.vertices;
  t.active_cubes = s.active_cubes;
  t.rough_cubes_4 = s.rough_cubes_4;
  t.rough_cubes_8 = s.rough_cubes_8;
  t.iso_vertices = s.iso_edges;
  t.iso_simplices = s.iso_simplices;
  return t;
}

template <int D>
int64_t RoiCubes(const IsosurfaceRequest& r) {
  if (r.roi_lo.size() != D || r.roi_hi.size() != D) return 0;
  int64_t cubes = 1;
  for (size_t a = 0; a < D; ++a) cubes *= std::max<int64_t>(r.roi_hi[a] - r.roi_lo[a], 0);
  return cubes;
}

// The tetrahedra of `tets` that the slice at `time` can cut: those
// SliceAtTime looks at whose w range holds the slice's w, closed (a corner
// there may lie on either side). A lift's tetrahedra all span a whole
// layer interval, of which a slice cuts only some: the count, not the
// interval, is what it makes.
int64_t SliceTets(const TetSurface& tets, double time) {
  const Mesh<4>& mesh = tets.mesh;
  const SliceCandidates candidates = CandidatesForSlice(mesh, time, &tets.index);
  const double w = (time - mesh.origin[3]) / mesh.spacing[3];
  return tbb::parallel_reduce(
      tbb::blocked_range<size_t>(0, candidates.count, 4096), int64_t{0},
      [&](const tbb::blocked_range<size_t>& range, int64_t n) {
        for (size_t c = range.begin(); c != range.end(); ++c) {
          bool below = false, above = false;
          for (const auto v : mesh.simplices[candidates[c]]) {
            const double tw = mesh.positions[v][3];
            below |= tw <= w;
            above |= tw >= w;
          }
          n += below && above;
        }
        return n;
      },
      std::plus<>());
}

// The active elements of `partition` whose corners lie on both sides of
// `isovalue` (the samples without a cleanup's overlay: an estimate), one
// pass over their corners.
template <int D>
int64_t CutElements(const Grid<D>& grid, const AdaptiveMesh<D>& partition, double isovalue) {
  const auto& corners = partition.mesh.elements.corners;
  return grid.Visit([&](const auto& samples) {
    return tbb::parallel_reduce(
        tbb::blocked_range<size_t>(0, partition.edges.active.size(), 4096), int64_t{0},
        [&](const tbb::blocked_range<size_t>& range, int64_t n) {
          for (size_t k = range.begin(); k != range.end(); ++k) {
            bool above = false, below = false;
            for (const int64_t v : corners[partition.edges.active[k]]) {
              (static_cast<double>(samples[static_cast<size_t>(v)]) > isovalue ? above : below) = true;
            }
            n += above && below;
          }
          return n;
        },
        std::plus<>());
  });
}

}  // namespace

template <int D>
absl::StatusOr<WorkEstimate> EstimateWork(const Grid<D>& grid, const ValidQuery<D>& valid, const HeldStages<D>& cached,
                                          const Monitor* monitor) {
  const ExtractQuery& query = valid.query();
  const IsosurfaceRequest& r = query.request;
  const bool interval = D == 3 && !query.interval_isovalues.empty();
  const bool four = D == 4 || interval;  // the computation is the 4D isosurface of the volume or of its lift
  WorkEstimate out;
  WorkTerms& t = out.terms;
  Model model = kModels;
  if (four && cached.tets != nullptr) {
    out.kind = "from tetrahedra";
    t.tets = static_cast<int64_t>(cached.tets->mesh.simplices.size());
    if (query.time) t.slice_tets = SliceTets(*cached.tets, *query.time);
    model = interval ? kTetsLift : kTets4;
  } else if (!interval && !r.full && cached.partition != nullptr) {
    out.kind = "from partition";
    t.cut_elements = CutElements(grid, *cached.partition, r.isovalue);
    t.edges = static_cast<int64_t>(cached.partition->edges.edges());
    model = D == 4 ? kPartition4 : kPartition3;
  } else {
    out.kind = r.full ? "full" : "cold";
    const Band band = r.full ? Band::Of(r.isovalue) : r.band.value_or(Band::Of(r.isovalue));
    BandSurvey survey;
    if constexpr (D == 3) {
      if (interval) {
        ARISO_ASSIGN_OR_RETURN(survey,
                               SurveyInterval(grid, query.interval_isovalues, r.full ? Band::Of(0) : band, monitor));
      }
    }
    if (!interval) {
      ARISO_ASSIGN_OR_RETURN(survey, SurveyBand(grid, band, r.isovalue, monitor));
    }
    t = FromSurvey(survey);
    if constexpr (D == 3) {
      if (interval) t.lift_bytes = static_cast<int64_t>(LiftBytes(grid, query.interval_isovalues.size()));
    }
    const Model full = interval ? kFullLift : D == 4 ? kFull4 : kFull3;
    out.full_resolution_bytes = static_cast<int64_t>(std::ceil(Apply(kCosts[full], t, r.normals)));
    if (r.full) {
      model = full;
    } else {
      t.roi_cubes = interval ? RoiCubes<3>(r) * static_cast<int64_t>(query.interval_isovalues.size()) : RoiCubes<D>(r);
      // The exact error check (box_error.h: 3D, no band; taken here also with a cleanup, which may change nothing).
      const bool checked = D == 3 && !interval && r.max_error > 0 && band.single();
      model = interval ? kColdLift : D == 4 ? kCold4 : checked ? kColdChecked3 : band.single() ? kCold3 : kColdBand3;
    }
  }
  double bytes = Apply(kCosts[model], t, r.normals);
  if (out.kind == "cold" && r.brick > 0) {
    // Bricked (bricked.h): the cold run's share of the bricks in flight, their
    // copies of the samples, and the welded mesh (at most about full
    // resolution's).
    const int64_t brick_vertices = BrickVertices<D>(grid.dims, r.brick);
    if (brick_vertices < grid.num_vertices()) {
      out.kind = "bricked";
      const double in_flight = static_cast<double>(BricksInFlight(SourceOf(grid), r.brick, {}));
      const double share = std::min(
          1.0, in_flight * static_cast<double>(brick_vertices) / static_cast<double>(std::max<int64_t>(1, t.vertices)));
      bytes = bytes * share + in_flight * static_cast<double>(brick_vertices * ScalarSize(grid.type())) +
              4.0 * D * static_cast<double>(t.iso_vertices) * (r.normals ? 2 : 1) +
              4.0 * D * static_cast<double>(t.iso_simplices);
    }
  }
  // The topology check of the product (mesh_check.h: 16 bytes per vertex, 24 per simplex), at most
  // full resolution's or the index's size.
  if (query.analyze)
    bytes += 16.0 * static_cast<double>(t.iso_vertices + t.edges) +
             24.0 * static_cast<double>(t.iso_simplices + 4 * t.cut_elements + 2 * t.slice_tets);
  out.bytes = static_cast<int64_t>(std::ceil(bytes));
  return out;
}

template <int D>
absl::StatusOr<WorkEstimate> EstimateBrickedWork(const BrickSource<D>& source, const ValidQuery<D>& query,
                                                 const BrickedOptions& options) {
  const int brick = query.query().request.brick;
  WorkEstimate out;
  out.kind = "bricked";
  out.terms.vertices = BrickVertices<D>(source.dims, brick);
  out.bytes = BricksInFlight(source, brick, options) * BrickBytes(source, brick);
  return out;
}

template absl::StatusOr<WorkEstimate> EstimateBrickedWork<3>(const BrickSource<3>&, const ValidQuery<3>&,
                                                             const BrickedOptions&);
template absl::StatusOr<WorkEstimate> EstimateBrickedWork<4>(const BrickSource<4>&, const ValidQuery<4>&,
                                                             const BrickedOptions&);
template absl::StatusOr<WorkEstimate> EstimateWork<3>(const Grid<3>&, const ValidQuery<3>&, const HeldStages<3>&,
                                                      const Monitor*);
template absl::StatusOr<WorkEstimate> EstimateWork<4>(const Grid<4>&, const ValidQuery<4>&, const HeldStages<4>&,
                                                      const Monitor*);

}  // namespace ariso
