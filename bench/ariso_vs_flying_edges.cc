// Full-resolution extraction: ariso against VTK's vtkFlyingEdges3D on the
// same volume and isovalue, at 1 and 2 threads, measured side by side in one
// run. Prints triangle counts and the time ratio ariso / VTK (median of
// --repeat runs each; < 1 means ariso is faster).
//
//   build/release/bench/ariso_vs_flying_edges [--repeat 7] [VOLUME ISO]...
//
// Without arguments: ../shared/data/embryo.nrrd at 34 and 60, and a synthetic
// 512x512x257 field (synth:marschner-lobb) at 0.5.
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
#include "ariso/volumes/volume_io.h"
#include "vtk_flying_edges.h"
#include "vtk_scalar.h"

namespace {

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

template <class F>
double Time(int repeat, F&& f) {
  std::vector<double> t;
  for (int i = 0; i < repeat; ++i) {
    const auto start = std::chrono::steady_clock::now();
    f();
    t.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
  return Median(t);
}

}  // namespace

int main(int argc, char** argv) {
  ariso::ConfigureAllocator(2, argv);  // as ariso and ariso-server run
  int repeat = 7;
  std::vector<std::pair<std::string, double>> cases;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--repeat" && i + 1 < argc) {
      repeat = std::max(1, std::atoi(argv[++i]));
    } else if (i + 1 < argc) {
      cases.emplace_back(a, std::atof(argv[++i]));
    } else {
      std::fprintf(stderr, "usage: %s [--repeat N] [VOLUME ISO]...\n", argv[0]);
      return 2;
    }
  }
  if (cases.empty()) {
    const char* shared = std::getenv("ARISO_SHARED_DIR");
    const std::string data = std::string(shared ? shared : "../shared") + "/data/embryo.nrrd";
    cases = {{data, 34}, {data, 60}, {"synth:marschner-lobb:512,512,257", 0.5}};
  }
  std::printf("VTK SMP backend: %s; %d repeats, median wall time\n\n", bench::FlyingEdges::Backend(), repeat);
  std::printf("%-44s %8s %3s %12s %12s %10s %10s %8s\n", "volume", "iso", "thr", "ariso tris", "vtk tris", "ariso s",
              "vtk s", "ratio");
  for (const auto& [spec, iso] : cases) {
    auto volume = ariso::IsSyntheticSpec(spec) ? ariso::ParseSyntheticSpec(spec) : ariso::ReadVolume(spec);
    if (!volume.ok() || volume->index() != 0) {
      std::fprintf(stderr, "%s: %s\n", spec.c_str(),
                   volume.ok() ? "not a 3D volume" : std::string(volume.status().message()).c_str());
      return 1;
    }
    const ariso::Grid<3>& grid = std::get<ariso::Grid<3>>(*volume);
    const void* samples = grid.Visit([](const auto& v) { return static_cast<const void*>(v.data()); });
    bench::FlyingEdges fe(samples, bench::ToVtk(grid.type()), grid.dims.data());
    for (int threads : {1, 2}) {
      tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<size_t>(threads));
      int64_t ariso_tris = 0, vtk_tris = 0;
      const double ariso_s = Time(repeat, [&] {
        auto r = ariso::ExtractIsosurface(grid, {.isovalue = iso, .full = true});
        if (!r.ok()) std::abort();
        ariso_tris = static_cast<int64_t>(r->mesh.simplices.size());
      });
      const double vtk_s = Time(repeat, [&] { vtk_tris = fe.Run(iso, threads); });
      std::printf("%-44s %8g %3d %12lld %12lld %10.4f %10.4f %8.3f\n", spec.c_str(), iso, threads,
                  static_cast<long long>(ariso_tris), static_cast<long long>(vtk_tris), ariso_s, vtk_s,
                  ariso_s / vtk_s);
      std::fflush(stdout);
    }
  }
  return 0;
}
