// The .vtk of an interval volume (mesh_io.h) as VTK 9 reads it.
#include <cstdio>
#include <string>

#include <gtest/gtest.h>

#include "ariso/fourd/interval_volume.h"
#include "ariso/meshes/mesh_io.h"
#include "interval_test_util.h"
#include "test_util.h"

namespace ariso {
namespace {

using testing::DistanceField;
using testing::ExtractInterval;
using testing::NegativeTetrahedra;

// VTK (python3-vtk9, as in mesh_io_test) reads the .vtk of an interval
// volume with our orientation: the same negative (folded) tetrahedra, a few
// at most, and the same summed volume.
TEST(IntervalVolume, VtkMeasuresTheSameVolume) {
  const std::string python = "/usr/bin/python3";
  ASSERT_EQ(testing::Run(python + " -c 'import vtkmodules.vtkFiltersVerdict'").exit_code, 0)
      << "VTK's Python modules are missing: deploy/install-deps.sh --bench installs them (python3-vtk9)";
  const Grid<3> g = DistanceField(24, 0.5);
  const Mesh<4> iv = ExtractInterval(g, {2.0, 4.5}, {.isovalue = 0});
  const std::string dir = testing::TempDir();
  ASSERT_OK(WriteMesh(iv, dir + "/iv.vtk"));
  testing::WriteFile(
      dir + "/volume.py",
      "import sys, vtkmodules.vtkIOLegacy as L, vtkmodules.vtkFiltersVerdict as V\n"
      "r = L.vtkUnstructuredGridReader(); r.SetFileName(sys.argv[1]); r.Update()\n"
      "q = V.vtkMeshQuality(); q.SetInputData(r.GetOutput()); q.SetTetQualityMeasureToVolume(); q.Update()\n"
      "a = q.GetOutput().GetCellData().GetArray('Quality')\n"
      "v = [a.GetValue(i) for i in range(a.GetNumberOfTuples())]\n"
      "print(len(v), sum(1 for x in v if x < 0), sum(v))\n");
  const testing::CommandResult r = testing::Run(python + " " + dir + "/volume.py " + dir + "/iv.vtk");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  size_t cells = 0, negative = 1;
  double volume = 0;
  ASSERT_EQ(std::sscanf(r.out.c_str(), "%zu %zu %lf", &cells, &negative, &volume), 3) << r.out;
  EXPECT_EQ(cells, iv.simplices.size());
  EXPECT_EQ(static_cast<int64_t>(negative), NegativeTetrahedra(iv)) << r.out;
  EXPECT_LE(negative, cells / 100);
  EXPECT_NEAR(volume, TetrahedraVolume(iv), 1e-5 * volume);
}

}  // namespace
}  // namespace ariso
