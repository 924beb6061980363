// 4D products side by side in one run (issue 4's benchmark):
//
//   tets      4D isosurface of a time-varying volume: full resolution against
//             adaptive (no band, and a band of ±1 % of the value range):
//             tetrahedra kept, seconds per stage, peak resident memory
//   slices    a time slice from the cached (already extracted) 4D isosurface
//             against extracting that frame as a 3D volume (full resolution,
//             and adaptive): median seconds per frame over all frames
//   interval  an interval volume with K isovalues of a 3D volume: full
//             against adaptive tetrahedra, seconds, interval volume
//
// Peak memory is the process's high-water RSS, reset before each row
// (/proc/self/clear_refs), so it includes the volume already loaded.
//
//   build/release/bench/ariso_4d_benchmark [--threads N] [--tets VOLUME ISO]... [--interval VOLUME LO HI K]...
//
// Without arguments: mri4d_asl_mpld at 615, synth:moving-spheres at
// 128x128x128x33 (the paper's Vortex size), and the interval volumes with 17
// isovalues of ct_head_headsq (400 .. 1200) and of a 48^3 tangle (-0.8 .. 0.8).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <tbb/global_control.h>

#include "ariso/base/resident_memory.h"
#include "ariso/base/synthetic.h"
#include "ariso/extract/isosurface.h"
#include "ariso/fourd/interval_volume.h"
#include "ariso/fourd/slice.h"
#include "ariso/volumes/volume_io.h"
#include "bench_util.h"

namespace {

using bench::Clock;
using bench::Fail;
using bench::Ok;
using bench::Since;

ariso::Volume Load(const std::string& spec) {
  return Ok(ariso::IsSyntheticSpec(spec) ? ariso::ParseSyntheticSpec(spec) : ariso::ReadVolume(spec), spec);
}

// Peak RSS since the last ResetPeakResident, MiB.
double PeakMiB() { return static_cast<double>(std::max<int64_t>(ariso::PeakResidentBytes(), 0)) / (1 << 20); }

double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

std::string Stages(const ariso::StageSeconds& seconds) {
  std::string s;
  for (const auto& [stage, t] : seconds) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%s%s %.2f", s.empty() ? "" : ", ", std::string(ariso::StageName(stage)).c_str(), t);
    s += buf;
  }
  return s;
}

double Total(const ariso::StageSeconds& seconds) {
  double total = 0;
  for (const auto& stage : seconds) total += stage.second;
  return total;
}

struct Extracted {
  ariso::Isosurface<4> iso;
  double peak_mib = 0;
};

Extracted Extract(const ariso::Grid<4>& g, const ariso::IsosurfaceRequest& request, const std::string& what) {
  ariso::ResetPeakResident();
  Extracted e{Ok(ariso::ExtractIsosurface(g, request), what), 0};
  e.peak_mib = PeakMiB();
  return e;
}

void Row(const char* name, const Extracted& e, double full_tets, double full_seconds) {
  const auto n = static_cast<double>(e.iso.mesh.simplices.size());
  const double seconds = Total(e.iso.seconds);
  std::printf("| %-8s | %10.0f | %6.1f | %8.2f | %7.1fx | %7.0f | %s\n", name, n, 100 * n / full_tets, seconds,
              seconds / full_seconds, e.peak_mib, Stages(e.iso.seconds).c_str());
  std::fflush(stdout);
}

// The 3D grid of frame k of a 4D one.
ariso::Grid<3> Frame(const ariso::Grid<4>& g, int64_t k) {
  const int64_t n = g.dims[0] * g.dims[1] * g.dims[2];
  ariso::Samples frame = g.Visit([&](const auto& v) -> ariso::Samples {
    using T = typename std::decay_t<decltype(v)>::value_type;
    return std::vector<T>(v.begin() + k * n, v.begin() + (k + 1) * n);
  });
  return Ok(ariso::MakeGrid<3>({g.dims[0], g.dims[1], g.dims[2]}, std::move(frame),
                               {g.spacing[0], g.spacing[1], g.spacing[2]}, {g.origin[0], g.origin[1], g.origin[2]}),
            "frame");
}

void Tets(const std::string& spec, double iso) {
  const ariso::Volume volume = Load(spec);
  if (volume.index() != 1) Fail(spec, absl::InvalidArgumentError("not a 4D volume"));
  const ariso::Grid<4>& g = std::get<ariso::Grid<4>>(volume);
  const double width = 0.01 * (g.range.max - g.range.min);
  std::printf("\n%s (%lldx%lldx%lld x %lld steps, %.0f MiB of samples) at %g; band ±%g\n\n", spec.c_str(),
              static_cast<long long>(g.dims[0]), static_cast<long long>(g.dims[1]), static_cast<long long>(g.dims[2]),
              static_cast<long long>(g.dims[3]), static_cast<double>(g.sample_bytes()) / (1 << 20), iso, width);
  std::printf("| %-8s | %10s | %6s | %8s | %8s | %7s | %s\n", "method", "tetrahedra", "%", "seconds", "/ full",
              "peak MiB", "seconds per stage");
  std::printf("|---|---|---|---|---|---|---|\n");
  const Extracted full = Extract(g, {.isovalue = iso, .full = true}, spec);
  const auto full_tets = static_cast<double>(full.iso.mesh.simplices.size());
  const double full_seconds = Total(full.iso.seconds);
  Row("full", full, full_tets, full_seconds);
  const Extracted adaptive = Extract(g, {.isovalue = iso}, spec);
  Row("adaptive", adaptive, full_tets, full_seconds);
  const Extracted band = Extract(g, {.isovalue = iso, .band = ariso::Band{iso - width, iso + width}}, spec);
  Row("band", band, full_tets, full_seconds);

  // Slices per frame: from each cached 4D mesh (index built once, its time
  // listed apart) against 3D extraction of the frame.
  std::printf("\nslice per frame, median over %lld frames (and over the %lld times halfway between frames):\n\n",
              static_cast<long long>(g.dims[3]), static_cast<long long>(g.dims[3] - 1));
  std::printf("| %-26s | %10s | %10s | %9s | %s\n", "method", "s / frame", "triangles", "/ 3D full", "note");
  std::printf("|---|---|---|---|---|\n");
  std::vector<double> full3, adaptive3;
  double tris_full3 = 0, tris_adaptive3 = 0;
  for (int64_t k = 0; k < g.dims[3]; ++k) {
    const ariso::Grid<3> frame = Frame(g, k);
    auto t = Clock::now();
    const auto f = Ok(ariso::ExtractIsosurface(frame, {.isovalue = iso, .full = true}), "frame");
    full3.push_back(Since(t));
    tris_full3 += static_cast<double>(f.mesh.simplices.size());
    t = Clock::now();
    const auto a = Ok(ariso::ExtractIsosurface(frame, {.isovalue = iso}), "frame");
    adaptive3.push_back(Since(t));
    tris_adaptive3 += static_cast<double>(a.mesh.simplices.size());
  }
  const double frames = static_cast<double>(g.dims[3]);
  const double base = Median(full3);
  std::printf("| %-26s | %10.4f | %10.0f | %8.2fx | %s\n", "3D full of the frame", base, tris_full3 / frames, 1.0,
              "frame copied out first (not timed)");
  std::printf("| %-26s | %10.4f | %10.0f | %8.2fx | %s\n", "3D adaptive of the frame", Median(adaptive3),
              tris_adaptive3 / frames, Median(adaptive3) / base, "cold");
  for (const auto& [name, e] :
       {std::pair{"slice of cached 4D full", &full}, std::pair{"slice of cached 4D adaptive", &adaptive},
        std::pair{"slice of cached 4D band", &band}}) {
    const ariso::Mesh<4>& tets = e->iso.mesh;
    auto t = Clock::now();
    const ariso::SliceIndex index = ariso::IndexForSlicing(tets);
    const double index_seconds = Since(t);
    std::vector<double> at, between;
    double tris = 0;
    for (int64_t k = 0; k < g.dims[3]; ++k) {
      const double time = g.origin[3] + g.spacing[3] * static_cast<double>(k);
      t = Clock::now();
      const ariso::Mesh<3> s = Ok(ariso::SliceAtTime(tets, time, &index), "slice");
      at.push_back(Since(t));
      tris += static_cast<double>(s.simplices.size());
      if (k + 1 < g.dims[3]) {
        t = Clock::now();
        Ok(ariso::SliceAtTime(tets, time + 0.5 * g.spacing[3], &index), "slice");
        between.push_back(Since(t));
      }
    }
    char note[128];
    std::snprintf(note, sizeof note, "halfway %.4f s; index %.3f s once, %.0f MiB", Median(between), index_seconds,
                  static_cast<double>(index.memory_bytes()) / (1 << 20));
    std::printf("| %-26s | %10.4f | %10.0f | %8.2fx | %s\n", name, Median(at), tris / frames, Median(at) / base, note);
  }
  std::fflush(stdout);
}

void Interval(const std::string& spec, double lo, double hi, int k) {
  const ariso::Volume volume = Load(spec);
  if (volume.index() != 0) Fail(spec, absl::InvalidArgumentError("not a 3D volume"));
  const ariso::Grid<3>& g = std::get<ariso::Grid<3>>(volume);
  std::vector<double> isovalues;
  for (int i = 0; i < k; ++i) isovalues.push_back(lo + (hi - lo) * i / (k - 1));
  auto t = Clock::now();
  ariso::ResetPeakResident();
  const ariso::Grid<4> lift = Ok(ariso::LiftToLayers(g, isovalues), spec);
  const double lift_seconds = Since(t);
  std::printf("\ninterval volume of %s (%lldx%lldx%lld), %d isovalues %g .. %g (lift %.2f s, %.0f MiB)\n\n",
              spec.c_str(), static_cast<long long>(g.dims[0]), static_cast<long long>(g.dims[1]),
              static_cast<long long>(g.dims[2]), k, lo, hi, lift_seconds,
              static_cast<double>(lift.sample_bytes()) / (1 << 20));
  std::printf("| %-8s | %10s | %6s | %8s | %8s | %7s | %s\n", "method", "tetrahedra", "%", "seconds", "/ full",
              "peak MiB", "volume (world units)");
  std::printf("|---|---|---|---|---|---|---|\n");
  const Extracted full = Extract(lift, {.isovalue = 0, .full = true}, spec);
  const Extracted adaptive = Extract(lift, {.isovalue = 0}, spec);
  const auto full_tets = static_cast<double>(full.iso.mesh.simplices.size());
  for (const auto& [name, e] : {std::pair{"full", &full}, std::pair{"adaptive", &adaptive}}) {
    const auto n = static_cast<double>(e->iso.mesh.simplices.size());
    const double seconds = Total(e->iso.seconds);
    std::printf("| %-8s | %10.0f | %6.1f | %8.2f | %7.1fx | %7.0f | %.6g\n", name, n, 100 * n / full_tets, seconds,
                seconds / Total(full.iso.seconds), e->peak_mib, ariso::TetrahedraVolume(e->iso.mesh));
  }
  std::printf("\nadaptive keeps %.1fx fewer tetrahedra than full\n",
              full_tets / static_cast<double>(std::max<size_t>(1, adaptive.iso.mesh.simplices.size())));
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  ariso::ConfigureAllocator(2, argv);  // as ariso and ariso-server run
  int threads = 2;
  struct TetCase {
    std::string volume;
    double iso;
  };
  struct IntervalCase {
    std::string volume;
    double lo, hi;
    int k;
  };
  std::vector<TetCase> tets;
  std::vector<IntervalCase> intervals;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--threads" && i + 1 < argc) {
      threads = std::max(1, std::atoi(argv[++i]));
    } else if (a == "--tets" && i + 2 < argc) {
      tets.push_back({argv[i + 1], std::atof(argv[i + 2])});
      i += 2;
    } else if (a == "--interval" && i + 4 < argc) {
      intervals.push_back({argv[i + 1], std::atof(argv[i + 2]), std::atof(argv[i + 3]), std::atoi(argv[i + 4])});
      i += 4;
    } else {
      std::fprintf(stderr, "usage: %s [--threads N] [--tets VOLUME ISO]... [--interval VOLUME LO HI K]...\n", argv[0]);
      return 2;
    }
  }
  if (tets.empty() && intervals.empty()) {
    const char* shared = std::getenv("ARISO_SHARED_DIR");
    const std::string data = std::string(shared ? shared : "../shared") + "/data/";
    tets = {{data + "mri4d_asl_mpld.nrrd", 615}, {"synth:moving-spheres:128,128,128,33", 0.5}};
    intervals = {{data + "ct_head_headsq.nrrd", 400, 1200, 17}, {"synth:tangle:48", -0.8, 0.8, 17}};
  }
  for (const IntervalCase& c : intervals) {
    if (c.k < 2 || !(c.hi > c.lo)) {
      std::fprintf(stderr, "--interval wants LO < HI and K >= 2\n");
      return 2;
    }
  }
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<size_t>(threads));
  std::printf("%d threads, one cold run per row\n", threads);
  for (const TetCase& c : tets) Tets(c.volume, c.iso);
  for (const IntervalCase& c : intervals) Interval(c.volume, c.lo, c.hi, c.k);
  return 0;
}
