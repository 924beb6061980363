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
#include <vtkDataArray.h>
#include <vtkFlyingEdges3D.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkSMPTools.h>
#include <vtkSmartPointer.h>
#include <vtkTypeFloat32Array.h>
#include <vtkTypeFloat64Array.h>
#include <vtkTypeInt16Array.h>
#include <vtkTypeInt32Array.h>
#include <vtkTypeInt8Array.h>
#include <vtkTypeUInt16Array.h>
#include <vtkTypeUInt32Array.h>
#include <vtkTypeUInt8Array.h>

#include "ariso/isosurface.h"
#include "ariso/synthetic.h"
#include "ariso/volume_io.h"

namespace {

template <class T> struct VtkArray;
template <> struct VtkArray<uint8_t> { using type = vtkTypeUInt8Array; };
template <> struct VtkArray<int8_t> { using type = vtkTypeInt8Array; };
template <> struct VtkArray<uint16_t> { using type = vtkTypeUInt16Array; };
template <> struct VtkArray<int16_t> { using type = vtkTypeInt16Array; };
template <> struct VtkArray<uint32_t> { using type = vtkTypeUInt32Array; };
template <> struct VtkArray<int32_t> { using type = vtkTypeInt32Array; };
template <> struct VtkArray<float> { using type = vtkTypeFloat32Array; };
template <> struct VtkArray<double> { using type = vtkTypeFloat64Array; };

// The same samples, shared without a copy, in the native type.
vtkSmartPointer<vtkImageData> ToVtk(const ariso::Grid<3>& g) {
  auto image = vtkSmartPointer<vtkImageData>::New();
  image->SetDimensions(static_cast<int>(g.dims[0]), static_cast<int>(g.dims[1]), static_cast<int>(g.dims[2]));
  g.Visit([&](const auto& v) {
    using T = typename std::decay_t<decltype(v)>::value_type;
    auto array = vtkSmartPointer<typename VtkArray<T>::type>::New();
    array->SetArray(const_cast<T*>(v.data()), static_cast<vtkIdType>(v.size()), 1);
    array->SetName("f");
    image->GetPointData()->SetScalars(array);
  });
  return image;
}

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
  std::printf("VTK SMP backend: %s; %d repeats, median wall time\n\n", vtkSMPTools::GetBackend(), repeat);
  std::printf("%-44s %8s %3s %12s %12s %10s %10s %8s\n", "volume", "iso", "thr", "ariso tris", "vtk tris",
              "ariso s", "vtk s", "ratio");
  for (const auto& [spec, iso] : cases) {
    auto volume = ariso::IsSyntheticSpec(spec) ? ariso::ParseSyntheticSpec(spec) : ariso::ReadVolume(spec);
    if (!volume.ok() || volume->index() != 0) {
      std::fprintf(stderr, "%s: %s\n", spec.c_str(),
                   volume.ok() ? "not a 3D volume" : std::string(volume.status().message()).c_str());
      return 1;
    }
    const ariso::Grid<3>& grid = std::get<ariso::Grid<3>>(*volume);
    auto image = ToVtk(grid);
    for (int threads : {1, 2}) {
      tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<size_t>(threads));
      vtkSMPTools::Initialize(threads);
      int64_t ariso_tris = 0, vtk_tris = 0;
      const double ariso_s = Time(repeat, [&] {
        auto r = ariso::ExtractIsosurface(grid, {.isovalue = iso});
        if (!r.ok()) std::abort();
        ariso_tris = static_cast<int64_t>(r->mesh.simplices.size());
      });
      vtkNew<vtkFlyingEdges3D> fe;
      fe->SetInputData(image);
      fe->SetValue(0, iso);
      fe->ComputeNormalsOff();
      fe->ComputeGradientsOff();
      fe->ComputeScalarsOff();
      fe->InterpolateAttributesOff();
      const double vtk_s = Time(repeat, [&] {
        fe->Modified();
        fe->Update();
        vtk_tris = fe->GetOutput()->GetNumberOfCells();
      });
      std::printf("%-44s %8g %3d %12lld %12lld %10.4f %10.4f %8.3f\n", spec.c_str(), iso, threads,
                  static_cast<long long>(ariso_tris), static_cast<long long>(vtk_tris), ariso_s, vtk_s,
                  ariso_s / vtk_s);
      std::fflush(stdout);
    }
  }
  return 0;
}
