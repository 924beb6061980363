// What an isosurface query will touch, counted before any of its work: the
// input of the working-memory estimate (product/work_estimate.h).
//
// The grid is cut into the aligned blocks of 8^D cubes that the partition
// also uses (the largest box, partition.h). A cube is *active* for a band
// [lo, hi] unless its corners are all above hi or all at or below lo: only
// active cubes can carry surface for an isovalue of the band, so only they
// become elements that the adaptive stages keep, and the boxes of the
// partition are small only around them. At the isovalue itself the survey
// also counts what full resolution makes: the grid edges whose ends lie on
// both sides (its vertices) and the table's simplices of every cube (its
// triangles, or tetrahedra in 4D).
//
// An interval volume is the 4D isosurface h = 0 of a 3D volume's lift,
// h(x, j) = f(x) - s_j (interval_volume.h); SurveyInterval counts the lift
// without making it: a hypercube between layers j and j + 1 is active for
// the band [blo, bhi] (in units of h) exactly when its cube is active for
// [s_j + blo, s_{j+1} + bhi].
//
// One pass over the samples, parallel over blocks (TBB), the same counts for
// any thread count. A block whose samples all lie above hi or at or below lo
// costs the reading of its samples. Memory: a block of samples per thread
// (9^D doubles, 52 KB in 4D).
//
//   ARISO_ASSIGN_OR_RETURN(BandSurvey s, SurveyBand(grid, Band{200, 400}, 300));
//   // s.active_cubes, s.iso_simplices (full resolution's triangles at 300)
#pragma once

#include <cstdint>
#include <vector>

#include "absl/status/statusor.h"
#include "ariso/base/band.h"
#include "ariso/base/grid.h"
#include "ariso/base/monitor.h"

namespace ariso {

struct BandSurvey {
  int64_t vertices = 0;       // grid vertices (a lift: all layers)
  int64_t blocks = 0;         // aligned blocks of 8^D cubes
  int64_t active_blocks = 0;  // blocks with an active cube
  int64_t active_cubes = 0;   // cubes an isovalue of the band can cross
  int64_t iso_edges = 0;      // grid edges crossed at the isovalue: full resolution's vertices
  int64_t iso_simplices = 0;  // full resolution's triangles (D = 3) or tetrahedra (D = 4) at the isovalue
  // Active cubes in aligned groups of 4^D and of 8^D cubes that are
  // monotonic along no axis for the band (band_flags.h): how finely the
  // partition must cut around the surface (noise cuts it to single cubes,
  // a smooth surface leaves boxes of several cubes). For an interval
  // volume: the 3D cubes of each layer's band, an estimate of the lift's.
  int64_t rough_cubes_4 = 0;
  int64_t rough_cubes_8 = 0;
};

// `isovalue` inside `band`. Errors: Cancelled.
template <int D>
absl::StatusOr<BandSurvey> SurveyBand(const Grid<D>& grid, const Band& band, double isovalue,
                                      const Monitor* monitor = nullptr);

// The lift of `grid` to one layer per isovalue (increasing), for the band
// `offsets` of h around 0 (Band::Of(0) without a band). Errors: Cancelled.
absl::StatusOr<BandSurvey> SurveyInterval(const Grid<3>& grid, const std::vector<double>& isovalues,
                                          const Band& offsets, const Monitor* monitor = nullptr);

}  // namespace ariso
