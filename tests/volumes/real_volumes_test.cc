// The real volumes in the shared folder load with exactly the sizes, types,
// spacings and value ranges that the folder's README.md documents. The
// numbers below are copied from that README (an independent source), not
// from what the reader returns. A missing shared folder fails the tests.
#include <filesystem>
#include <set>

#include <gtest/gtest.h>

#include "ariso/volumes/volume_io.h"
#include "io_test_util.h"
#include "test_util.h"

namespace ariso {
namespace {

struct Documented {
  std::string file;
  std::vector<int64_t> dims;
  ScalarType type;
  std::vector<double> spacing;  // x, y, z
  double min, max;
};

// /work/shared/data/README.md, table "Real volumes for tests and benchmarks".
const std::vector<Documented>& Table() {
  static const std::vector<Documented> table = {
      {"ct_head_headsq.nrrd", {64, 64, 93}, ScalarType::kInt16, {3.2, 3.2, 1.5}, 0, 3926},
      {"ct_head_cranium0051.nrrd", {256, 256, 108}, ScalarType::kInt16, {0.957031, 0.957031, 1.5}, -1024, 2986},
      {"walnut_ct.nrrd", {128, 96, 114}, ScalarType::kUint16, {1, 1, 1}, 0, 22526},
      {"neghip.nrrd", {66, 66, 66}, ScalarType::kUint8, {1, 1, 1}, 0, 255},
      {"nucleon.nrrd", {41, 41, 41}, ScalarType::kUint8, {1, 1, 1}, 0, 249},
      {"hydrogen.nrrd", {64, 64, 64}, ScalarType::kFloat32, {1, 1, 1}, 0, 1},
      {"ironprot.nrrd", {68, 68, 68}, ScalarType::kUint8, {1, 1, 1}, 0, 255},
      {"carotid.nrrd", {76, 49, 45}, ScalarType::kFloat32, {1, 1, 1}, 0, 580},
      {"embryo.nrrd", {256, 256, 256}, ScalarType::kUint8, {1, 1, 1}, 0, 197},
      {"mri_t1_chris.nrrd", {188, 256, 190}, ScalarType::kUint8, {0.88, 0.88, 0.88}, 0, 255},
      {"mri4d_asl_mpld.nrrd", {64, 64, 24, 25}, ScalarType::kFloat32, {3.4375, 3.4375, 4.95}, 0, 2839},
      {"fmri4d_nibabel_example4d.nrrd", {128, 96, 24, 2}, ScalarType::kInt16, {2.0, 2.0, 2.2}, 0, 1162},
  };
  return table;
}

std::string DataDir() { return testing::SharedDir() + "/data"; }

std::string MissingFolderMessage() {
  return "the shared data folder " + DataDir() +
         " is missing: the real-volume tests need it (set ARISO_SHARED_DIR to the folder holding data/)";
}

TEST(RealVolumes, SharedFolderExists) {
  ASSERT_TRUE(std::filesystem::is_directory(DataDir())) << MissingFolderMessage();
}

TEST(RealVolumes, EveryFileInTheFolderIsChecked) {
  ASSERT_TRUE(std::filesystem::is_directory(DataDir())) << MissingFolderMessage();
  std::set<std::string> documented;
  for (const Documented& d : Table()) documented.insert(d.file);
  std::set<std::string> present;
  for (const auto& entry : std::filesystem::directory_iterator(DataDir())) {
    const std::string name = entry.path().filename().string();
    if (name != "README.md") present.insert(name);
  }
  EXPECT_EQ(present, documented) << "the files in " << DataDir() << " differ from the README table copied here";
}

class RealVolume : public ::testing::TestWithParam<Documented> {};

TEST_P(RealVolume, LoadsAsDocumented) {
  const Documented& d = GetParam();
  const std::string path = testing::SharedData(d.file);
  ASSERT_TRUE(std::filesystem::exists(path)) << path << " is missing. " << MissingFolderMessage();
  const auto volume = ReadVolume(path);
  ASSERT_OK(volume);
  EXPECT_EQ(VolumeDimension(*volume), static_cast<int>(d.dims.size()));
  EXPECT_EQ(testing::DimsOf(*volume), d.dims);
  const ValueRange range = std::visit([](const auto& g) { return g.range; }, *volume);
  const ScalarType type = std::visit([](const auto& g) { return g.type(); }, *volume);
  EXPECT_EQ(type, d.type) << ScalarName(type);
  EXPECT_DOUBLE_EQ(range.min, d.min);
  EXPECT_DOUBLE_EQ(range.max, d.max);
  EXPECT_EQ(range.non_finite, 0);
  const std::vector<double> spacing = testing::SpacingOf(*volume);
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(spacing[a], d.spacing[a], 1e-12) << "axis " << a;
}

void PrintTo(const Documented& d, std::ostream* os) { *os << d.file; }

std::string TestName(const ::testing::TestParamInfo<Documented>& info) {
  return info.param.file.substr(0, info.param.file.find('.'));
}

INSTANTIATE_TEST_SUITE_P(RealVolumes, RealVolume, ::testing::ValuesIn(Table()), TestName);

}  // namespace
}  // namespace ariso
