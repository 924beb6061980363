// A thin wrapper over OpenVDB's tools::volumeToMesh with adaptivity
// (Debian libopenvdb-dev), compiled as C++17 like the VTK wrapper, for the
// adaptive comparison benchmark.
#pragma once

#include <cstdint>
#include <memory>

#include "reference_mesh.h"

namespace bench {

class VdbMesher {
 public:
  // Copies the x-fastest samples into a VDB float grid (every voxel kept:
  // copyFromDense with tolerance 0; voxel size 1, so positions come out in
  // grid-index coordinates, like ariso's).
  VdbMesher(const float* samples, const int64_t dims[3]);
  ~VdbMesher();
  // The isosurface at `isovalue`, adaptivity in [0, 1] (0: every voxel);
  // quads are split into two triangles.
  ReferenceMesh Mesh(double isovalue, double adaptivity) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace bench
