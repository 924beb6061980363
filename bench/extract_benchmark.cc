// Google Benchmark micro-benchmarks of the full-resolution stages on
// synthetic fields: sign labelling, extraction, and the mesh checks
// (3D: Marschner-Lobb 256x256x129; 4D: moving spheres 64^3 x 32); and of a
// new isovalue in a prepared band, the viewer's slider query (docs/web.md):
// extraction from the cached partition, then Draco in 4 parts as the server
// encodes it, on the cranium CT (ARISO_SHARED_DIR, default ../shared; iso
// 300, band 200:400, ~290,000 triangles).
//
//   build/release/bench/ariso_extract_benchmark [--benchmark_filter=...]
#include <benchmark/benchmark.h>

#include "ariso/analysis/mesh_check.h"
#include "ariso/base/sign_labels.h"
#include "ariso/base/synthetic.h"
#include "ariso/extract/adaptive.h"
#include "ariso/extract/extract_full.h"
#include "ariso/meshes/draco_codec.h"
#include "ariso/volumes/volume_io.h"
#include "bench_util.h"

namespace {

template <int D>
const ariso::Grid<D>& Field(const char* spec) {
  static const ariso::Grid<D> grid = std::get<ariso::Grid<D>>(*ariso::ParseSyntheticSpec(spec));
  return grid;
}

const ariso::Grid<3>& Field3() { return Field<3>("synth:marschner-lobb:256,256,129"); }
const ariso::Grid<4>& Field4() { return Field<4>("synth:moving-spheres:64,64,64,32"); }

template <int D>
void BM_SignLabels(benchmark::State& state, const ariso::Grid<D>& (*field)(), double iso) {
  const auto& g = field();
  for (auto _ : state) benchmark::DoNotOptimize(*ariso::ComputeSignLabels(g, iso));
  state.SetItemsProcessed(state.iterations() * g.num_vertices());
}

template <int D>
void BM_ExtractFull(benchmark::State& state, const ariso::Grid<D>& (*field)(), double iso) {
  const auto& g = field();
  const auto labels = *ariso::ComputeSignLabels(g, iso);
  size_t simplices = 0;
  for (auto _ : state) {
    auto mesh = ariso::ExtractFull(g, labels, iso, {.normals = state.range(0) != 0});
    simplices = mesh->simplices.size();
    benchmark::DoNotOptimize(mesh);
  }
  state.counters["simplices"] = static_cast<double>(simplices);
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(simplices));
}

template <int D>
void BM_AnalyzeMesh(benchmark::State& state, const ariso::Grid<D>& (*field)(), double iso) {
  const auto& g = field();
  const auto mesh = *ariso::ExtractFull(g, *ariso::ComputeSignLabels(g, iso), iso);
  for (auto _ : state) benchmark::DoNotOptimize(ariso::AnalyzeMesh(mesh));
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(mesh.simplices.size()));
}

// The cranium CT with its band [200, 400] prepared (flags and partition, as
// the server caches them).
struct PreparedBand {
  ariso::Grid<3> grid;
  ariso::BandFlags<3> flags;
  ariso::AdaptiveMesh<3> elements;
};
const PreparedBand& Band() {
  static const PreparedBand band = [] {
    const char* shared = std::getenv("ARISO_SHARED_DIR");
    const std::string path = std::string(shared != nullptr ? shared : "../shared") + "/data/ct_head_cranium0051.nrrd";
    PreparedBand b{std::get<ariso::Grid<3>>(bench::Ok(ariso::ReadVolume(path), path)), {}, {}};
    ariso::StageSeconds seconds;
    b.flags = bench::Ok(ariso::PrepareBand(b.grid, {200, 400}, 0, &seconds), "band");
    b.elements = bench::Ok(ariso::PreparePartition(b.grid, b.flags, {.max_box = 8}, &seconds), "partition");
    return b;
  }();
  return band;
}
// A new isovalue each iteration, all in the band and about 300.
double NextIsovalue() {
  static int i = 0;
  return 300 + 0.37 * (++i % 50);
}
ariso::Mesh<3> BandMesh(double iso, bool normals = false) {
  const PreparedBand& b = Band();
  ariso::StageSeconds seconds;
  return bench::Ok(ariso::ExtractAdaptive(b.grid, b.flags, b.elements, iso, {.normals = normals}, &seconds), "extract");
}
std::string Encode4(const ariso::Mesh<3>& mesh, int speed = 8) {
  return bench::Ok(ariso::EncodeDracoParts(mesh, {.speed = speed, .normals = !mesh.normals.empty(), .parts = 4}),
                   "draco")
      .bytes;
}
void BM_BandExtract(benchmark::State& state) {
  Band();
  size_t triangles = 0;
  for (auto _ : state) triangles = BandMesh(NextIsovalue()).simplices.size();
  const PreparedBand& b = Band();
  state.counters["triangles"] = static_cast<double>(triangles);
  state.counters["active"] = static_cast<double>(b.elements.edges.active.size());
  state.counters["edges"] = static_cast<double>(b.elements.edges.edges());
  state.counters["elements_MB"] = static_cast<double>(b.elements.mesh.memory_bytes()) / 1e6;
  state.counters["edges_MB"] = static_cast<double>(b.elements.edges.memory_bytes()) / 1e6;
}
void BM_BandEncode(benchmark::State& state) {
  const ariso::Mesh<3> mesh = BandMesh(300);
  size_t bytes = 0;
  for (auto _ : state) bytes = Encode4(mesh, static_cast<int>(state.range(0))).size();
  state.counters["bytes"] = static_cast<double>(bytes);
}
void BM_BandQuery(benchmark::State& state) {
  Band();
  size_t bytes = 0;
  for (auto _ : state) bytes = Encode4(BandMesh(NextIsovalue(), state.range(0) != 0)).size();
  state.counters["bytes"] = static_cast<double>(bytes);
}
BENCHMARK(BM_BandExtract)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_BandEncode)->Arg(8)->Arg(5)->Arg(9)->Arg(10)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_BandQuery)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// One registration per (stage, field); Arg: 1 computes normals.
void BM_SignLabels3D(benchmark::State& s) { BM_SignLabels<3>(s, Field3, 0.5); }
void BM_ExtractFull3D(benchmark::State& s) { BM_ExtractFull<3>(s, Field3, 0.5); }
void BM_AnalyzeMesh3D(benchmark::State& s) { BM_AnalyzeMesh<3>(s, Field3, 0.5); }
void BM_SignLabels4D(benchmark::State& s) { BM_SignLabels<4>(s, Field4, 0.5); }
void BM_ExtractFull4D(benchmark::State& s) { BM_ExtractFull<4>(s, Field4, 0.5); }
void BM_AnalyzeMesh4D(benchmark::State& s) { BM_AnalyzeMesh<4>(s, Field4, 0.5); }
BENCHMARK(BM_SignLabels3D)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ExtractFull3D)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_AnalyzeMesh3D)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SignLabels4D)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ExtractFull4D)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_AnalyzeMesh4D)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
