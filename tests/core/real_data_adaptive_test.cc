// The real volumes of ../shared/data at their suggested isovalues: the
// adaptive surface without band has the full-resolution topology; with a
// band (1 % of the value range on each side) and a cleanup it stays
// crack-free and manifold; the 4D volume gives a closed tetrahedral mesh.
// embryo, walnut_ct, mri_t1_chris and mri4d_asl_mpld are left out: conforming
// takes 20-80 s on each (see docs/adaptive.md), too long for every test run.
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
            EXPECT_EQ(testing::SortedEuler(a), testing::SortedEuler(f));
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
    ::testing::Values(Case{"ct_head_headsq.nrrd", {1150, 500}}, Case{"neghip.nrrd", {64, 128}},
                      Case{"nucleon.nrrd", {128, 180}}, Case{"hydrogen.nrrd", {0.05, 0.1}},
                      Case{"ironprot.nrrd", {64, 128}}, Case{"carotid.nrrd", {200, 100}},
                      Case{"fmri4d_nibabel_example4d.nrrd", {250}}),
    [](const ::testing::TestParamInfo<Case>& param) {
      std::string name = param.param.file;
      name = name.substr(0, name.find('.'));
      for (char& ch : name) {
        if (!isalnum(static_cast<unsigned char>(ch))) ch = '_';
      }
      return name;
    });

}  // namespace
}  // namespace ariso
