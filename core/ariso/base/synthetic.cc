#include "ariso/base/synthetic.h"

#include <cmath>
#include <numbers>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "ariso/base/grid_index.h"

namespace ariso {
namespace {

using std::numbers::pi;

double Torus(double x, double y, double z, double cx, double major, double minor) {
  const double q = std::hypot(x - cx, y) - major;
  return minor - std::sqrt(q * q + z * z);
}

double Field3(std::string_view name, double x, double y, double z) {
  if (name == "sphere") return 0.75 - std::sqrt(x * x + y * y + z * z);
  if (name == "torus") return Torus(x, y, z, 0.0, 0.55, 0.25);
  if (name == "genus2") return std::max(Torus(x, y, z, -0.42, 0.35, 0.15), Torus(x, y, z, 0.42, 0.35, 0.15));
  if (name == "gyroid") {
    const double k = 2 * pi;
    return std::sin(k * x) * std::cos(k * y) + std::sin(k * y) * std::cos(k * z) + std::sin(k * z) * std::cos(k * x);
  }
  if (name == "marschner-lobb") {
    constexpr double kFm = 6.0, kAlpha = 0.25;
    const double rho = std::cos(2 * pi * kFm * std::cos(pi * std::hypot(x, y) / 2));
    return (1 - std::sin(pi * z / 2) + kAlpha * (1 + rho)) / (2 * (1 + kAlpha));
  }
  // tangle
  const double s = 2.8;
  const double u = s * x, v = s * y, w = s * z;
  return -(u * u * u * u - 5 * u * u + v * v * v * v - 5 * v * v + w * w * w * w - 5 * w * w + 11.8);
}

double MovingSpheres(double x, double y, double z, double t) {
  constexpr double kSigma2 = 0.25 * 0.25;
  const double c = 0.6 - 1.2 * t;
  auto ball = [&](double cx) { return std::exp(-((x - cx) * (x - cx) + y * y + z * z) / kSigma2); };
  return ball(-c) + ball(c);
}

uint64_t SplitMix64(uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

const SyntheticField* Find(std::string_view name) {
  for (const auto& f : SyntheticFields()) {
    if (f.name == name) return &f;
  }
  return nullptr;
}

template <int D>
absl::StatusOr<Volume> Sample(const SyntheticField& field, const std::array<int64_t, D>& dims,
                              const SynthOptions& options) {
  auto count = CheckedVertexCount(dims.data(), D, int64_t{1} << 31);
  if (!count.ok()) return count.status();
  std::vector<float> v(static_cast<size_t>(*count));
  auto coord = [&](int a, int64_t i) {
    const double n = static_cast<double>(dims[a] - 1);
    return a < 3 ? -1.0 + 2.0 * static_cast<double>(i) / n : static_cast<double>(i) / n;
  };
  const int64_t nx = dims[0];
  const int64_t rows = *count / nx;
  tbb::parallel_for(tbb::blocked_range<int64_t>(0, rows), [&](const tbb::blocked_range<int64_t>& range) {
    for (int64_t r = range.begin(); r != range.end(); ++r) {
      std::array<double, D> p{};
      const auto row = RowCoordsOf<int64_t>(dims, r);
      for (int a = 1; a < D; ++a) p[a] = coord(a, row[a]);
      for (int64_t i = 0; i < nx; ++i) {
        p[0] = coord(0, i);
        double f;
        if constexpr (D == 3) {
          f = Field3(field.name, p[0], p[1], p[2]);
        } else {
          f = MovingSpheres(p[0], p[1], p[2], p[3]);
        }
        const int64_t index = r * nx + i;
        if (options.noise != 0) {
          const double u =
              static_cast<double>(SplitMix64(options.seed * 0x100000001b3ull ^ static_cast<uint64_t>(index)) >> 11) *
              0x1.0p-53;
          f += options.noise * (2 * u - 1);
        }
        v[static_cast<size_t>(index)] = static_cast<float>(f);
      }
    }
  });
  std::array<double, D> spacing{};
  spacing.fill(1.0);
  auto grid = MakeGrid<D>(dims, std::move(v), spacing);
  if (!grid.ok()) return grid.status();
  return Volume(std::move(*grid));
}

}  // namespace

const std::vector<SyntheticField>& SyntheticFields() {
  static const std::vector<SyntheticField> kFields = {
      {"sphere", 3, 0.0, {64, 64, 64}, "ball of radius 0.75 (Euler 2)"},
      {"torus", 3, 0.0, {64, 64, 64}, "ring R 0.55, r 0.25 around z (Euler 0)"},
      {"genus2", 3, 0.0, {96, 64, 64}, "two rings fused at x = 0 (Euler -2)"},
      {"gyroid", 3, 0.0, {64, 64, 64}, "gyroid, two periods per axis (meets the border)"},
      {"marschner-lobb", 3, 0.5, {41, 41, 41}, "Marschner-Lobb test signal"},
      {"tangle", 3, 0.0, {64, 64, 64}, "tangle cube"},
      {"moving-spheres", 4, 0.5, {48, 48, 48, 24}, "two metaballs that merge and split over time"},
  };
  return kFields;
}

absl::StatusOr<Volume> MakeSynthetic(std::string_view name, const std::vector<int64_t>& dims,
                                     const SynthOptions& options) {
  const SyntheticField* field = Find(name);
  if (field == nullptr) {
    std::vector<std::string> names;
    for (const auto& f : SyntheticFields()) names.emplace_back(f.name);
    return absl::InvalidArgumentError(
        absl::StrCat("unknown synthetic field '", std::string(name), "' (known: ", absl::StrJoin(names, ", "), ")"));
  }
  if (!std::isfinite(options.noise) || options.noise < 0) {
    return absl::InvalidArgumentError("noise must be a finite number >= 0");
  }
  std::vector<int64_t> d = dims.empty() ? field->default_dims : dims;
  if (d.size() == 1) {
    d.assign(3, d[0]);
    if (field->dimension == 4) d.push_back(field->default_dims[3]);
  }
  if (static_cast<int>(d.size()) != field->dimension) {
    return absl::InvalidArgumentError(absl::StrCat("'", std::string(name), "' is a ", field->dimension,
                                                   "D field: give ", field->dimension, " sizes or one"));
  }
  for (int64_t n : d) {
    if (n < 2) return absl::InvalidArgumentError(absl::StrCat("synthetic sizes must be >= 2, got ", n));
  }
  if (field->dimension == 3) return Sample<3>(*field, {d[0], d[1], d[2]}, options);
  return Sample<4>(*field, {d[0], d[1], d[2], d[3]}, options);
}

bool IsSyntheticSpec(std::string_view spec) { return spec.substr(0, 6) == "synth:"; }

const SyntheticField* SyntheticFieldOfSpec(std::string_view spec) {
  if (!IsSyntheticSpec(spec)) return nullptr;
  const std::string_view rest = spec.substr(6);
  return Find(rest.substr(0, rest.find(':')));
}

absl::StatusOr<Volume> ParseSyntheticSpec(std::string_view spec) {
  if (!IsSyntheticSpec(spec))
    return absl::InvalidArgumentError("a synthetic volume is written synth:NAME[:DIMS[:NOISE[:SEED]]]");
  const std::vector<std::string> parts = absl::StrSplit(std::string(spec.substr(6)), ':');
  if (parts.size() > 4 || parts[0].empty()) {
    return absl::InvalidArgumentError(
        absl::StrCat("bad synthetic volume '", std::string(spec), "': expected synth:NAME[:DIMS[:NOISE[:SEED]]]"));
  }
  std::vector<int64_t> dims;
  if (parts.size() > 1 && !parts[1].empty()) {
    for (const auto& s : absl::StrSplit(parts[1], ',')) {
      int64_t n;
      if (!absl::SimpleAtoi(s, &n)) {
        return absl::InvalidArgumentError(absl::StrCat("bad size '", std::string(s), "' in '", std::string(spec), "'"));
      }
      dims.push_back(n);
    }
  }
  SynthOptions options;
  if (parts.size() > 2 && !absl::SimpleAtod(parts[2], &options.noise)) {
    return absl::InvalidArgumentError(absl::StrCat("bad noise '", parts[2], "' in '", std::string(spec), "'"));
  }
  if (parts.size() > 3 && !absl::SimpleAtoi(parts[3], &options.seed)) {
    return absl::InvalidArgumentError(absl::StrCat("bad seed '", parts[3], "' in '", std::string(spec), "'"));
  }
  return MakeSynthetic(parts[0], dims, options);
}

}  // namespace ariso
