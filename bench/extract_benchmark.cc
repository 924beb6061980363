// Google Benchmark micro-benchmarks of the full-resolution stages on
// synthetic fields: sign labelling, extraction, and the mesh checks
// (3D: Marschner-Lobb 256x256x129; 4D: moving spheres 64^3 x 32).
//
//   build/release/bench/ariso_extract_benchmark [--benchmark_filter=...]
#include <benchmark/benchmark.h>

#include "ariso/analysis/mesh_check.h"
#include "ariso/base/sign_labels.h"
#include "ariso/base/synthetic.h"
#include "ariso/extract/extract_full.h"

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
