// Every real volume of ../shared/data at each suggested isovalue (from
// data/README.md): the full-resolution isosurface is manifold, crack-free
// and consistently oriented.
//
// The adaptive surface (RealDataAdaptive) without band has the
// full-resolution topology; with a band (1 % of the value range on each
// side) and a cleanup it stays crack-free and manifold; the 4D volume gives
// a closed tetrahedral mesh; in bricks of 32 and 64 it keeps the unbricked
// topology. The large volumes (embryo, walnut_ct,
// mri_t1_chris, mri4d_asl_mpld) take 5-40 s each there (docs/adaptive.md);
// the sanitizer run leaves this suite out.
#include <array>
#include <cstdio>
#include <ostream>
#include <vector>

#include <gtest/gtest.h>

#include "adaptive_test_util.h"
#include "ariso/analysis/mesh_check.h"
#include "ariso/extract/isosurface.h"
#include "ariso/fourd/slice.h"
#include "ariso/meshes/draco_codec.h"
#include "ariso/volumes/volume_io.h"
#include "test_util.h"

namespace ariso {
namespace {

struct Case {
  const char* file;
  std::vector<double> isovalues;
};
// How test listings print a case (instead of its bytes).
void PrintTo(const Case& c, std::ostream* out) {
  *out << c.file << " at";
  for (double v : c.isovalues) *out << " " << v;
}

// Every volume of ../shared/data at its suggested isovalues.
const Case kVolumes[] = {
    {"ct_head_headsq.nrrd", {1150, 500}},
    {"ct_head_cranium0051.nrrd", {300.5, -400.5}},
    {"walnut_ct.nrrd", {4000, 8000}},
    {"neghip.nrrd", {64, 128}},
    {"nucleon.nrrd", {128, 180}},
    {"hydrogen.nrrd", {0.05, 0.1}},
    {"ironprot.nrrd", {64, 128}},
    {"carotid.nrrd", {200, 100}},
    {"embryo.nrrd", {34, 60}},
    {"mri_t1_chris.nrrd", {55, 115}},
    {"mri4d_asl_mpld.nrrd", {615}},
    {"fmri4d_nibabel_example4d.nrrd", {250}},
};

std::string CaseName(const ::testing::TestParamInfo<Case>& param) {
  std::string name = param.param.file;
  name = name.substr(0, name.find('.'));
  for (char& ch : name) {
    if (!isalnum(static_cast<unsigned char>(ch))) ch = '_';
  }
  return name;
}

class RealDataExtract : public ::testing::TestWithParam<Case> {};

TEST_P(RealDataExtract, ManifoldCrackFreeAndOriented) {
  const Case& c = GetParam();
  auto volume = ReadVolume(testing::SharedData(c.file));
  ASSERT_TRUE(volume.ok()) << volume.status() << " (is the shared folder at " << testing::SharedDir() << "?)";
  for (double iso : c.isovalues) {
    SCOPED_TRACE(::testing::Message() << c.file << " at " << iso);
    std::visit(
        [&](const auto& g) {
          auto result = ExtractIsosurface(g, {.isovalue = iso, .full = true});
          ASSERT_TRUE(result.ok()) << result.status();
          const MeshTopology t = AnalyzeMesh(result->mesh);
          EXPECT_GT(t.simplices, 1000);
          EXPECT_EQ(t.boundary_faces, 0);
          EXPECT_EQ(t.nonmanifold_faces, 0);
          EXPECT_TRUE(t.orientation_consistent);
          EXPECT_EQ(t.degenerate_simplices, 0);
        },
        *volume);
  }
}

INSTANTIATE_TEST_SUITE_P(SharedData, RealDataExtract, ::testing::ValuesIn(kVolumes), CaseName);

class RealDataAdaptive : public ::testing::TestWithParam<Case> {};

TEST_P(RealDataAdaptive, TopologyOfFullResolutionAndCrackFreeWithBand) {
  const Case& c = GetParam();
  auto volume = ReadVolume(testing::SharedData(c.file));
  ASSERT_TRUE(volume.ok()) << volume.status();
  for (double iso : c.isovalues) {
    SCOPED_TRACE(::testing::Message() << c.file << " at " << iso);
    std::visit(
        [&](const auto& g) {
          constexpr int D = std::decay_t<decltype(g)>::kDim;
          auto adaptive = ExtractIsosurface(g, {.isovalue = iso});
          ASSERT_TRUE(adaptive.ok()) << adaptive.status();
          const MeshTopology a = AnalyzeMesh(adaptive->mesh);
          testing::ExpectCrackFree(a);
          EXPECT_GT(a.simplices, 100);
          if constexpr (D == 3) {
            const MeshTopology f = testing::FullTopology(g, iso);
            EXPECT_EQ(a.components, f.components);
            EXPECT_EQ(SortedEuler(a), SortedEuler(f));
            EXPECT_LT(a.simplices, f.simplices);
          }
          const double width = 0.01 * (g.range.max - g.range.min);
          auto band =
              ExtractIsosurface(g, {.isovalue = iso, .band = Band{iso - width, iso + width}, .min_component = 20});
          ASSERT_TRUE(band.ok()) << band.status();
          testing::ExpectCrackFree(AnalyzeMesh(band->mesh));
        },
        *volume);
  }
}

// What a client decodes is what was computed, also for one that welds by
// position: each 3D volume's surface at its first isovalue, full,
// adaptive and adaptive in bricks of 32, written as Draco at 14 and 11 bits, decoded by Debian's
// draco_decoder, welded by VTK's vtkCleanPolyData (exact positions; edges
// counted with numpy, VTK 9.1's vtkFeatureEdges fails on 3 M triangles), has
// the computed triangles, components and Euler characteristic, no
// non-manifold edge, and boundary edges only on the grid border.
TEST_P(RealDataAdaptive, DracoWeldedByPositionKeepsTheTopology) {
  const Case& c = GetParam();
  auto volume = ReadVolume(testing::SharedData(c.file));
  ASSERT_TRUE(volume.ok()) << volume.status();
  const Grid<3>* g = std::get_if<Grid<3>>(&*volume);
  if (g == nullptr) return;  // 4D: tetrahedra go as .tet, slices are checked with the 3D surfaces
  const std::string dir = testing::TempDir();
  testing::WriteFile(dir + "/weld.py", R"(
import sys, numpy
from vtkmodules.vtkIOPLY import vtkPLYReader
from vtkmodules.vtkFiltersCore import vtkCleanPolyData, vtkPolyDataConnectivityFilter
from vtkmodules.util.numpy_support import vtk_to_numpy
r = vtkPLYReader(); r.SetFileName(sys.argv[1]); r.Update()
c = vtkCleanPolyData(); c.SetInputData(r.GetOutput()); c.SetTolerance(0.0); c.Update()
m = c.GetOutput()  # welded; triangles that lost a vertex became lines
tris = vtk_to_numpy(m.GetPolys().GetConnectivityArray()).reshape(-1, 3)
edges = numpy.sort(numpy.concatenate([tris[:, [0, 1]], tris[:, [1, 2]], tris[:, [2, 0]]]), axis=1)
_, count = numpy.unique(edges, axis=0, return_counts=True)
k = vtkPolyDataConnectivityFilter(); k.SetInputData(m); k.SetExtractionModeToAllRegions(); k.Update()
print(len(tris), k.GetNumberOfExtractedRegions(), m.GetNumberOfPoints() - len(count) + len(tris),
      int((count == 1).sum()), int((count > 2).sum()))
)");

  const double iso = c.isovalues[0];
  // Full, adaptive, adaptive in bricks of 32 (welded: a seam point is one vertex).
  for (const int kind : {0, 1, 2}) {
    const bool full = kind == 0;
    auto result = ExtractIsosurface(*g, {.isovalue = iso, .full = full, .brick = kind == 2 ? 32 : 0});
    ASSERT_TRUE(result.ok()) << result.status();
    const MeshTopology t = AnalyzeMesh(result->mesh);
    for (const int bits : {14, 11}) {
      constexpr std::array<const char*, 3> kKinds = {" full", " adaptive", " bricked"};
      SCOPED_TRACE(::testing::Message() << c.file << " at " << iso << kKinds[kind] << ", " << bits << " bits");
      DracoReport report;
      ASSERT_TRUE(WriteDraco(result->mesh, dir + "/m.drc", {.position_bits = bits}, true, &report).ok());
      EXPECT_EQ(report.shared, 0);
      const auto decoded = testing::Run("draco_decoder -i " + dir + "/m.drc -o " + dir + "/m.ply");
      ASSERT_EQ(decoded.exit_code, 0) << decoded.err;
      const auto welded = testing::Run("/usr/bin/python3 " + dir + "/weld.py " + dir + "/m.ply");
      ASSERT_EQ(welded.exit_code, 0) << welded.err;
      EXPECT_EQ(welded.out, ::testing::PrintToString(t.simplices) + " " + ::testing::PrintToString(t.components) + " " +
                                ::testing::PrintToString(t.euler) + " " +
                                ::testing::PrintToString(t.border_boundary_faces) + " 0\n")
          << "triangles, components, Euler characteristic, boundary and non-manifold edges after welding";
    }
  }
}

// Bricks of 32 and 64 cubes (bricked.h) against the unbricked surface: the
// same components and Euler characteristic per component (the
// full-resolution topology), crack-free across the seams; the count each
// costs is printed (docs/bricks.md has the table).
TEST_P(RealDataAdaptive, BricksOf32And64KeepTheTopology) {
  const Case& c = GetParam();
  auto volume = ReadVolume(testing::SharedData(c.file));
  ASSERT_TRUE(volume.ok()) << volume.status();
  const double iso = c.isovalues[0];
  std::visit(
      [&](const auto& g) {
        auto whole = ExtractIsosurface(g, {.isovalue = iso});
        ASSERT_TRUE(whole.ok()) << whole.status();
        const MeshTopology w = AnalyzeMesh(whole->mesh);
        for (const int brick : {32, 64}) {
          SCOPED_TRACE(::testing::Message() << c.file << " at " << iso << ", bricks of " << brick);
          auto bricked = ExtractIsosurface(g, {.isovalue = iso, .brick = brick});
          ASSERT_TRUE(bricked.ok()) << bricked.status();
          const MeshTopology b = AnalyzeMesh(bricked->mesh);
          testing::ExpectCrackFree(b);
          EXPECT_EQ(b.components, w.components);
          EXPECT_EQ(SortedEuler(b), SortedEuler(w));
          std::printf("%s at %g, bricks of %d: %lld simplices, %.3fx the unbricked\n", c.file, iso, brick,
                      static_cast<long long>(b.simplices),
                      static_cast<double>(b.simplices) / static_cast<double>(w.simplices));
        }
      },
      *volume);
}

INSTANTIATE_TEST_SUITE_P(SharedData, RealDataAdaptive, ::testing::ValuesIn(kVolumes), CaseName);

// The 4D volumes: crack-free tetrahedral meshes (full, adaptive, adaptive
// with a band) whose slices at frames and between frames are crack-free,
// manifold and oriented. (Named to be left out of the sanitizer run.)
TEST(RealDataAdaptive4D, TetrahedraAndSlicesAreCrackFree) {
  for (const Case& c : {kVolumes[10], kVolumes[11]}) {
    auto volume = ReadVolume(testing::SharedData(c.file));
    ASSERT_TRUE(volume.ok()) << volume.status();
    const Grid<4>& g = std::get<Grid<4>>(*volume);
    const double iso = c.isovalues[0];
    const double width = 0.01 * (g.range.max - g.range.min);
    for (const auto& [name, request] :
         {std::pair{"full", IsosurfaceRequest{.isovalue = iso, .full = true}},
          std::pair{"adaptive", IsosurfaceRequest{.isovalue = iso}},
          std::pair{"band", IsosurfaceRequest{.isovalue = iso, .band = Band{iso - width, iso + width}}}}) {
      SCOPED_TRACE(::testing::Message() << c.file << " " << name);
      auto tets = ExtractIsosurface(g, request);
      ASSERT_TRUE(tets.ok()) << tets.status();
      testing::ExpectCrackFree(AnalyzeMesh(tets->mesh));
      const SliceIndex index = IndexForSlicing(tets->mesh);
      const double last = static_cast<double>(g.dims[3] - 1);
      for (int i = 0; i <= 16; ++i) {
        const double t = last * i / 16.0;  // frames and times between them
        SCOPED_TRACE(::testing::Message() << "time " << t);
        auto slice = SliceAtTime(tets->mesh, t, &index);
        ASSERT_TRUE(slice.ok()) << slice.status();
        const MeshTopology topo = AnalyzeMesh(*slice);
        EXPECT_GT(topo.simplices, 100);
        testing::ExpectCrackFree(topo);
      }
    }
  }
}

}  // namespace
}  // namespace ariso
