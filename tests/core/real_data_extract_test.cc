// Every real volume of ../shared/data at each suggested isovalue (from
// data/README.md): the full-resolution isosurface is manifold, crack-free
// and consistently oriented.
//
// The adaptive surface (RealDataAdaptive) without band has the
// full-resolution topology; with a band (1 % of the value range on each
// side) and a cleanup it stays crack-free and manifold; the 4D volume gives
// a closed tetrahedral mesh. The large volumes (embryo, walnut_ct,
// mri_t1_chris, mri4d_asl_mpld) take 5-40 s each there (docs/adaptive.md);
// the sanitizer run leaves this suite out.
#include <gtest/gtest.h>

#include "adaptive_test_util.h"
#include "ariso/isosurface.h"
#include "ariso/mesh_check.h"
#include "ariso/volume_io.h"
#include "test_util.h"

namespace ariso {
namespace {

struct Case {
  const char* file;
  std::vector<double> isovalues;
};

// Every volume of ../shared/data at its suggested isovalues.
const Case kVolumes[] = {
    {"ct_head_headsq.nrrd", {1150, 500}}, {"walnut_ct.nrrd", {4000, 8000}},      {"neghip.nrrd", {64, 128}},
    {"nucleon.nrrd", {128, 180}},         {"hydrogen.nrrd", {0.05, 0.1}},         {"ironprot.nrrd", {64, 128}},
    {"carotid.nrrd", {200, 100}},         {"embryo.nrrd", {34, 60}},              {"mri_t1_chris.nrrd", {55, 115}},
    {"mri4d_asl_mpld.nrrd", {615}},       {"fmri4d_nibabel_example4d.nrrd", {250}},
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

INSTANTIATE_TEST_SUITE_P(
    SharedData, RealDataExtract,
    ::testing::ValuesIn(kVolumes),
    CaseName);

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
          auto band = ExtractIsosurface(g, {.isovalue = iso, .band = Band{iso - width, iso + width}, .min_component = 20});
          ASSERT_TRUE(band.ok()) << band.status();
          testing::ExpectCrackFree(AnalyzeMesh(band->mesh));
        },
        *volume);
  }
}

INSTANTIATE_TEST_SUITE_P(
    SharedData, RealDataAdaptive,
    ::testing::ValuesIn(kVolumes),
    CaseName);

}  // namespace
}  // namespace ariso
