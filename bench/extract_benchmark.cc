// Google Benchmark micro-benchmarks of the full-resolution stages on
// synthetic fields: sign labelling, extraction, and the mesh checks.
//
//   build/release/bench/ariso_extract_benchmark [--benchmark_filter=...]
#include <benchmark/benchmark.h>

#include "ariso/extract_full.h"
#include "ariso/mesh_check.h"
#include "ariso/sign_labels.h"
#include "ariso/synthetic.h"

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
  for (auto _ : state) benchmark::DoNotOptimize(ariso::ComputeSignLabels(g, iso));
  state.SetItemsProcessed(state.iterations() * g.num_vertices());
}

template <int D>
void BM_ExtractFull(benchmark::State& state, const ariso::Grid<D>& (*field)(), double iso) {
  const auto& g = field();
  const auto labels = ariso::ComputeSignLabels(g, iso);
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
  const auto mesh = *ariso::ExtractFull(g, ariso::ComputeSignLabels(g, iso), iso);
  for (auto _ : state) benchmark::DoNotOptimize(ariso::AnalyzeMesh(mesh));
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(mesh.simplices.size()));
}

BENCHMARK_CAPTURE(BM_SignLabels<3>, ml_256x256x129, Field3, 0.5)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_ExtractFull<3>, ml_256x256x129, Field3, 0.5)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_AnalyzeMesh<3>, ml_256x256x129, Field3, 0.5)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_SignLabels<4>, spheres_64x64x64x32, Field4, 0.5)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_ExtractFull<4>, spheres_64x64x64x32, Field4, 0.5)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_AnalyzeMesh<4>, spheres_64x64x64x32, Field4, 0.5)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
