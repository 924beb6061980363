#include "vtk_flying_edges.h"

#include <algorithm>

#include <vtkCellArray.h>
#include <vtkFlyingEdges3D.h>
#include <vtkIdList.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkQuadricDecimation.h>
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

namespace bench {

struct FlyingEdges::Impl {
  vtkSmartPointer<vtkImageData> image = vtkSmartPointer<vtkImageData>::New();
  vtkNew<vtkFlyingEdges3D> filter;
};

namespace {
template <class Array, class T>
void Attach(vtkImageData* image, const void* data, vtkIdType n) {
  auto array = vtkSmartPointer<Array>::New();
  array->SetArray(static_cast<T*>(const_cast<void*>(data)), n, 1);
  array->SetName("f");
  image->GetPointData()->SetScalars(array);
}
}  // namespace

FlyingEdges::FlyingEdges(const void* data, VtkScalar type, const int64_t dims[3]) : impl_(new Impl) {
  impl_->image->SetDimensions(static_cast<int>(dims[0]), static_cast<int>(dims[1]), static_cast<int>(dims[2]));
  const vtkIdType n = dims[0] * dims[1] * dims[2];
  vtkImageData* im = impl_->image;
  switch (type) {
    case VtkScalar::kUint8: Attach<vtkTypeUInt8Array, vtkTypeUInt8>(im, data, n); break;
    case VtkScalar::kInt8: Attach<vtkTypeInt8Array, vtkTypeInt8>(im, data, n); break;
    case VtkScalar::kUint16: Attach<vtkTypeUInt16Array, vtkTypeUInt16>(im, data, n); break;
    case VtkScalar::kInt16: Attach<vtkTypeInt16Array, vtkTypeInt16>(im, data, n); break;
    case VtkScalar::kUint32: Attach<vtkTypeUInt32Array, vtkTypeUInt32>(im, data, n); break;
    case VtkScalar::kInt32: Attach<vtkTypeInt32Array, vtkTypeInt32>(im, data, n); break;
    case VtkScalar::kFloat32: Attach<vtkTypeFloat32Array, vtkTypeFloat32>(im, data, n); break;
    case VtkScalar::kFloat64: Attach<vtkTypeFloat64Array, vtkTypeFloat64>(im, data, n); break;
  }
  impl_->filter->SetInputData(impl_->image);
  impl_->filter->ComputeNormalsOff();
  impl_->filter->ComputeGradientsOff();
  impl_->filter->ComputeScalarsOff();
  impl_->filter->InterpolateAttributesOff();
}

FlyingEdges::~FlyingEdges() = default;

int64_t FlyingEdges::Run(double isovalue, int threads) {
  vtkSMPTools::Initialize(threads);
  impl_->filter->SetValue(0, isovalue);
  impl_->filter->Modified();
  impl_->filter->Update();
  return impl_->filter->GetOutput()->GetNumberOfCells();
}

namespace {
ReferenceMesh Copy(vtkPolyData* out) {
  ReferenceMesh mesh;
  mesh.points.reserve(static_cast<size_t>(3 * out->GetNumberOfPoints()));
  for (vtkIdType i = 0; i < out->GetNumberOfPoints(); ++i) {
    double p[3];
    out->GetPoint(i, p);
    for (double c : p) mesh.points.push_back(static_cast<float>(c));
  }
  vtkNew<vtkIdList> ids;
  vtkCellArray* polys = out->GetPolys();
  polys->InitTraversal();
  while (polys->GetNextCell(ids)) {
    if (ids->GetNumberOfIds() != 3) continue;
    for (vtkIdType k = 0; k < 3; ++k) mesh.triangles.push_back(static_cast<uint32_t>(ids->GetId(k)));
  }
  return mesh;
}
}  // namespace

ReferenceMesh FlyingEdges::Output() const { return Copy(impl_->filter->GetOutput()); }

ReferenceMesh FlyingEdges::Decimate(int64_t target) const {
  vtkPolyData* input = impl_->filter->GetOutput();
  const double n = static_cast<double>(input->GetNumberOfCells());
  vtkNew<vtkQuadricDecimation> decimate;
  decimate->SetInputData(input);
  decimate->SetTargetReduction(n > 0 ? std::max(0.0, 1.0 - static_cast<double>(target) / n) : 0.0);
  decimate->Update();
  return Copy(decimate->GetOutput());
}

const char* FlyingEdges::Backend() { return vtkSMPTools::GetBackend(); }

}  // namespace bench
