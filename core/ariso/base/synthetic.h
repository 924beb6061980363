// Synthetic scalar fields: the built-in demo volumes, and inputs with known
// topology for tests and benchmarks.
//
// Each field maps grid vertex i on an axis of n vertices to the coordinate
// -1 + 2 i / (n - 1) (x, y, z), and time step k of nt to k / (nt - 1). Values
// are float32 and larger inside the shape, so at the default isovalue the
// `+` region is the solid:
//
//   sphere          radius 0.75 ball: 0.75 - |p|                 (Euler 2)
//   torus           R 0.55, r 0.25 ring around z                 (Euler 0)
//   genus2          two rings R 0.35, r 0.15 fused at x = 0      (Euler -2)
//   gyroid          sin x cos y + sin y cos z + sin z cos x, 2 periods (meets the border)
//   marschner-lobb  the Marschner-Lobb test signal (fM 6, alpha 0.25), default isovalue 0.5
//   tangle          the tangle cube x^4 - 5x^2 + ... + 11.8 (negated), six handles
//   moving-spheres  4D: two metaballs (sigma 0.25) crossing along x; they are
//                   apart at t = 0, merge near t = 0.25, split near t = 0.75
//
// `noise` adds uniform noise in [-noise, noise], a pure function of the seed
// and the vertex index (same values for any thread count).
//
//   ARISO_ASSIGN_OR_RETURN(Volume v, MakeSynthetic("torus", {64, 64, 64}));
//   ARISO_ASSIGN_OR_RETURN(Volume v4, ParseSyntheticSpec("synth:moving-spheres:48,48,48,24"));
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/statusor.h"
#include "ariso/base/grid.h"

namespace ariso {

struct SyntheticField {
  std::string_view name;
  int dimension;  // 3 or 4
  double default_isovalue;
  std::vector<int64_t> default_dims;
  std::string_view description;
};

const std::vector<SyntheticField>& SyntheticFields();

struct SynthOptions {
  double noise = 0.0;
  uint64_t seed = 1;
};

// dims: one size (a cube, plus for 4D the default time steps) or one per
// axis. Errors: unknown name, wrong number of dims, a size < 2, or more than
// 2^31 vertices (InvalidArgument).
absl::StatusOr<Volume> MakeSynthetic(std::string_view name, const std::vector<int64_t>& dims,
                                     const SynthOptions& options = {});

// "synth:NAME[:DIMS[:NOISE[:SEED]]]" with DIMS like 64 or 64,64,93 — the
// form a volume argument may take wherever a file is expected.
bool IsSyntheticSpec(std::string_view spec);
// The field a spec names, or null when it names none.
const SyntheticField* SyntheticFieldOfSpec(std::string_view spec);
absl::StatusOr<Volume> ParseSyntheticSpec(std::string_view spec);

}  // namespace ariso
