// An estimate of how far a box's isosurface lies from the full-resolution
// one, for the error bound of the partition (PartitionOptions::max_error,
// `--max-error`) where it is not checked exactly (with a band or a
// cleanup, or in 4D: far_points.h): a box is merged only where the
// estimate stays within the bound for every isovalue of the band.
//
// Inside a box the adaptive surface follows the multilinear interpolant f~
// of the box's corner values (its vertices on the box's edges sit where the
// fine grid line changes sign, its patch between them is flat), while the
// full-resolution surface follows the samples f. At each grid vertex v of
// the box, to first order, v lies (f(v) - t) / |grad f(v)| from the fine
// surface and (f~(v) - t) / |grad f~(v)| from the coarse one, along nearly
// the same normal; their difference estimates the distance between the two
// surfaces there. The estimate is the largest difference over the vertices
// within a voxel of either surface, for the isovalues t at the band's ends
// and at f(v) and f~(v) clamped into it (the difference is linear in t, so
// these bound it). A gradient that vanishes (below a millionth of the
// value range per voxel) makes the distance to that surface unbounded, and
// the box is refused. Gradients of f are central differences of the samples
// (one-sided at the grid's border), all in voxel units.
//
// Cost: O(2^D) per vertex of the box, no memory beyond the call.
//
// A move that gives a vertex another's sign shifts the surface past that
// vertex, which the box's estimate does not see: MoveError bounds it.
//
//   BoxError<3> error(grid, flags.overlay, flags.band);
//   if (error.Estimate(box) <= 0.5) { /* merge */ }
#pragma once

#include "ariso/adaptive/band_flags.h"
#include "ariso/base/band.h"
#include "ariso/base/box.h"
#include "ariso/base/grid.h"
#include "ariso/base/value_overlay.h"

namespace ariso {

// Whether the pipeline checks the error bound `max_error` exactly
// (far_points.h: 3D, no band, no cleanup) instead of estimating it here.
template <int D>
bool ChecksErrorExactly(const BandFlags<D>& flags, double max_error) {
  return D == 3 && max_error > 0 && flags.band.single() && flags.overlay.empty();
}

template <int D>
class BoxError {
 public:
  BoxError(const Grid<D>& grid, const ValueOverlay& overlay, const Band& band);

  // Voxels; infinite where a gradient vanishes.
  double Estimate(const Box<D>& box) const;

  // What giving vertex v the sign of vertex `to` (a sign-changing hanging
  // vertex move, conform.h) can cost: v's first-order distance to the
  // surface, over the band's isovalues where the two signs differ, plus one
  // voxel (the surface then passes on v's far side).
  double MoveError(const Coord<D>& v, const Coord<D>& to) const;

 private:
  double Value(const Coord<D>& p) const;
  double GradientLength(const Coord<D>& p) const;

  const Grid<D>& grid_;
  const ValueOverlay& overlay_;
  Band band_;
  double flat_;  // gradients below this count as vanishing
};

}  // namespace ariso
