// A thin wrapper over VTK's vtkFlyingEdges3D and vtkQuadricDecimation, compiled as C++17 (VTK 9.1's
// headers do not parse as C++20), so the benchmark can call it from C++20.
#pragma once

#include <cstdint>
#include <memory>

#include "reference_mesh.h"

namespace bench {

enum class VtkScalar { kUint8, kInt8, kUint16, kInt16, kUint32, kInt32, kFloat32, kFloat64 };

class FlyingEdges {
 public:
  // Wraps `data` (not copied; must outlive this object).
  FlyingEdges(const void* data, VtkScalar type, const int64_t dims[3]);
  ~FlyingEdges();
  // Runs the filter (no normals, gradients or scalars) with `threads` SMP
  // threads; returns the triangle count.
  int64_t Run(double isovalue, int threads);
  // The last Run's triangles.
  ReferenceMesh Output() const;
  // vtkQuadricDecimation of the last Run's triangles down to about `target`
  // triangles (default settings: no boundary or volume constraints).
  ReferenceMesh Decimate(int64_t target) const;
  static const char* Backend();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace bench
