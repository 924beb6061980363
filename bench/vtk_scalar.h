// ariso's sample type as the VTK wrapper's, for the C++20 benchmarks.
#pragma once

#include "ariso/base/grid.h"
#include "vtk_flying_edges.h"

namespace bench {

inline VtkScalar ToVtk(ariso::ScalarType t) {
  switch (t) {
    case ariso::ScalarType::kUint8: return VtkScalar::kUint8;
    case ariso::ScalarType::kInt8: return VtkScalar::kInt8;
    case ariso::ScalarType::kUint16: return VtkScalar::kUint16;
    case ariso::ScalarType::kInt16: return VtkScalar::kInt16;
    case ariso::ScalarType::kUint32: return VtkScalar::kUint32;
    case ariso::ScalarType::kInt32: return VtkScalar::kInt32;
    case ariso::ScalarType::kFloat32: return VtkScalar::kFloat32;
    case ariso::ScalarType::kFloat64: return VtkScalar::kFloat64;
  }
  return VtkScalar::kFloat32;
}

}  // namespace bench
