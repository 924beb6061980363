// Adaptive resolution against the alternatives, side by side in one run on
// the same volume and isovalue (docs/design.md §2, issue 3's benchmark):
//
//   full      ariso at full resolution (the reference surface)
//   adaptive  ariso adaptive without band, cold: nothing cached
//   band      ariso adaptive with the band ISO±W, cold
//   cached    a new isovalue (ISO + W/2) from the band's cached partition
//             (its % and error against full resolution at that isovalue)
//   FE        vtkFlyingEdges3D
//   FE+QD     Flying Edges, then vtkQuadricDecimation to the adaptive count
//   VDB       OpenVDB volumeToMesh, at the adaptivity whose count comes
//             closest to the adaptive count (grid build time listed apart)
//
// Per row: triangles, % of full, seconds (one cold run each; ratios against
// full and FE), distance from the full-resolution surface to the mesh (mean /
// p99 / max, voxels) and whether components and Euler characteristic per
// component equal full resolution's ("closed" when also closed and manifold
// away from the border).
//
//   build/release/bench/ariso_adaptive_comparison [--threads N] [--max-box B] [VOLUME ISO W]...
//
// Without arguments: ct_head_headsq at 1150 ±100, embryo at 60 ±5, and the
// 512x512x257 synth:marschner-lobb at 0.5 ±0.05.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>
#include <vector>

#include <tbb/global_control.h>

#include "ariso/analysis/mesh_check.h"
#include "ariso/analysis/mesh_distance.h"
#include "ariso/base/resident_memory.h"
#include "ariso/base/synthetic.h"
#include "ariso/extract/adaptive.h"
#include "ariso/extract/isosurface.h"
#include "ariso/volumes/volume_io.h"
#include "bench_util.h"
#include "openvdb_mesher.h"
#include "vtk_flying_edges.h"
#include "vtk_scalar.h"

namespace {

using bench::Clock;
using bench::Fail;
using bench::Ok;
using bench::Since;

ariso::Mesh<3> ToMesh(const bench::ReferenceMesh& r, const std::array<int64_t, 3>& dims) {
  ariso::Mesh<3> m;
  m.grid_dims = dims;
  for (size_t i = 0; i + 2 < r.points.size(); i += 3)
    m.positions.push_back({r.points[i], r.points[i + 1], r.points[i + 2]});
  for (size_t i = 0; i + 2 < r.triangles.size(); i += 3) {
    m.simplices.push_back({r.triangles[i], r.triangles[i + 1], r.triangles[i + 2]});
  }
  return m;
}

struct Reference {
  ariso::Mesh<3> mesh;
  ariso::MeshTopology topology;
  double seconds = 0, fe_seconds = 0;
};

void Row(const char* name, const ariso::Mesh<3>& mesh, double seconds, const Reference& ref, const std::string& note) {
  const auto n = static_cast<double>(mesh.simplices.size());
  const auto full = static_cast<double>(ref.mesh.simplices.size());
  std::string error = "-", topology = "-";
  if (!mesh.simplices.empty() && &mesh != &ref.mesh) {
    const ariso::MeshDistance d = Ok(ariso::CompareMeshes(ref.mesh, mesh), name);
    char buf[96];
    std::snprintf(buf, sizeof buf, "%.3f / %.2f / %.2f", d.to_mesh.mean, d.to_mesh.p99,
                  std::max(d.to_mesh.max, d.to_reference.max));
    error = buf;
    const ariso::MeshTopology t = ariso::AnalyzeMesh(mesh);
    const bool same =
        t.components == ref.topology.components && ariso::SortedEuler(t) == ariso::SortedEuler(ref.topology);
    const bool closed = t.boundary_faces == 0 && t.nonmanifold_faces == 0;
    topology = std::string(same ? "same" : "differs") + (closed ? ", closed" : ", open/non-manifold");
  }
  std::printf("| %-8s | %10.0f | %6.1f | %9.3f | %7.2fx | %7.2fx | %-22s | %-27s | %s\n", name, n, 100 * n / full,
              seconds, seconds / ref.seconds, seconds / ref.fe_seconds, error.c_str(), topology.c_str(), note.c_str());
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  ariso::ConfigureAllocator(2, argv);  // as ariso and ariso-server run
  int threads = 2, max_box = 8;
  struct Case {
    std::string volume;
    double iso, width;
  };
  std::vector<Case> cases;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--threads" && i + 1 < argc) {
      threads = std::max(1, std::atoi(argv[++i]));
    } else if (a == "--max-box" && i + 1 < argc) {
      max_box = std::atoi(argv[++i]);
    } else if (i + 2 < argc) {
      cases.push_back({a, std::atof(argv[i + 1]), std::atof(argv[i + 2])});
      i += 2;
    } else {
      std::fprintf(stderr, "usage: %s [--threads N] [--max-box B] [VOLUME ISO HALF_WIDTH]...\n", argv[0]);
      return 2;
    }
  }
  if (cases.empty()) {
    const char* shared = std::getenv("ARISO_SHARED_DIR");
    const std::string data = std::string(shared ? shared : "../shared") + "/data/";
    cases = {{data + "ct_head_headsq.nrrd", 1150, 100},
             {data + "embryo.nrrd", 60, 5},
             {"synth:marschner-lobb:512,512,257", 0.5, 0.05}};
  }
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<size_t>(threads));
  std::printf(
      "%d threads, max box %d, one cold run per row; error: full-resolution surface to the mesh, "
      "mean / p99 / max (both ways), voxels\n",
      threads, max_box);
  for (const Case& c : cases) {
    auto volume = Ok(
        ariso::IsSyntheticSpec(c.volume) ? ariso::ParseSyntheticSpec(c.volume) : ariso::ReadVolume(c.volume), c.volume);
    if (volume.index() != 0) Fail(c.volume, absl::InvalidArgumentError("not a 3D volume"));
    const ariso::Grid<3>& grid = std::get<ariso::Grid<3>>(volume);
    std::printf("\n%s (%lldx%lldx%lld) at %g, band ±%g\n\n", c.volume.c_str(), static_cast<long long>(grid.dims[0]),
                static_cast<long long>(grid.dims[1]), static_cast<long long>(grid.dims[2]), c.iso, c.width);
    std::printf("| %-8s | %10s | %6s | %9s | %8s | %8s | %-22s | %-27s | %s\n", "method", "triangles", "%", "seconds",
                "/ full", "/ FE", "error mean/p99/max", "topology vs full", "note");
    std::printf("|---|---|---|---|---|---|---|---|---|\n");

    Reference ref;
    auto start = Clock::now();
    ref.mesh = Ok(ariso::ExtractIsosurface(grid, {.isovalue = c.iso, .full = true}), "full").mesh;
    ref.seconds = Since(start);
    ref.topology = ariso::AnalyzeMesh(ref.mesh);

    const void* samples = grid.Visit([](const auto& v) { return static_cast<const void*>(v.data()); });
    bench::FlyingEdges fe(samples, bench::ToVtk(grid.type()), grid.dims.data());
    start = Clock::now();
    fe.Run(c.iso, threads);
    ref.fe_seconds = Since(start);
    const ariso::Mesh<3> fe_mesh = ToMesh(fe.Output(), grid.dims);
    Row("full", ref.mesh, ref.seconds, ref, "");

    start = Clock::now();
    const ariso::Isosurface<3> adaptive =
        Ok(ariso::ExtractIsosurface(grid, {.isovalue = c.iso, .max_box = max_box}), "adaptive");
    const double adaptive_s = Since(start);
    const auto target = static_cast<int64_t>(adaptive.mesh.simplices.size());
    std::string stages;
    for (const auto& [stage, s] : adaptive.seconds)
      stages += std::string(ariso::StageName(stage)) + " " + std::to_string(s).substr(0, 5) + " ";
    Row("adaptive", adaptive.mesh, adaptive_s, ref, stages);

    // The band, cold, through the cacheable stages; then a new isovalue.
    const ariso::IsosurfaceRequest band_request{
        .isovalue = c.iso, .band = ariso::Band{c.iso - c.width, c.iso + c.width}, .max_box = max_box};
    ariso::StageSeconds seconds;
    start = Clock::now();
    const ariso::BandFlags<3> flags = Ok(ariso::PrepareBand(grid, *band_request.band, 0, &seconds), "band");
    const ariso::AdaptiveMesh<3> elements =
        Ok(ariso::PreparePartition(grid, flags, Ok(ariso::PartitionOptionsOf<3>(band_request), "options"), &seconds),
           "partition");
    const ariso::Mesh<3> band = Ok(ariso::ExtractAdaptive(grid, flags, elements, c.iso, {}, &seconds), "band");
    const double band_s = Since(start);
    Row("band", band, band_s, ref, "");
    const double iso2 = c.iso + c.width / 2;
    start = Clock::now();
    const ariso::Mesh<3> cached = Ok(ariso::ExtractAdaptive(grid, flags, elements, iso2, {}, &seconds), "cached");
    const double cached_s = Since(start);
    Reference ref2 = ref;  // times stay those of the first isovalue
    ref2.mesh = Ok(ariso::ExtractIsosurface(grid, {.isovalue = iso2, .full = true}), "full").mesh;
    ref2.topology = ariso::AnalyzeMesh(ref2.mesh);
    char note[128];
    std::snprintf(note, sizeof note, "isovalue %g, against full resolution there; %.3fx the cold band run", iso2,
                  cached_s / band_s);
    Row("cached", cached, cached_s, ref2, note);

    Row("FE", fe_mesh, ref.fe_seconds, ref, "");

    start = Clock::now();
    fe.Run(c.iso, threads);
    const ariso::Mesh<3> decimated = ToMesh(fe.Decimate(target), grid.dims);
    Row("FE+QD", decimated, Since(start), ref, "target: the adaptive count, " + std::to_string(target));

    std::vector<float> values(static_cast<size_t>(grid.num_vertices()));
    grid.Visit([&](const auto& v) { std::copy(v.begin(), v.end(), values.begin()); });
    start = Clock::now();
    const bench::VdbMesher vdb(values.data(), grid.dims.data());
    const double build_s = Since(start);
    // Adaptivity: bisection on [0, 1] for the count nearest the target (not timed).
    double lo = 0, hi = 1, best = 0;
    int64_t best_gap = -1;
    for (int step = 0; step < 7; ++step) {
      const double a = (lo + hi) / 2;
      const auto n = static_cast<int64_t>(vdb.Mesh(c.iso, a).triangles.size() / 3);
      if (best_gap < 0 || std::llabs(n - target) < best_gap) best_gap = std::llabs(n - target), best = a;
      (n > target ? lo : hi) = a;
    }
    start = Clock::now();
    const ariso::Mesh<3> vdb_mesh = ToMesh(vdb.Mesh(c.iso, best), grid.dims);
    const double vdb_s = Since(start);
    std::snprintf(note, sizeof note, "adaptivity %.3f; + %.3f s to build the VDB grid", best, build_s);
    Row("VDB", vdb_mesh, vdb_s, ref, note);
  }
  return 0;
}
