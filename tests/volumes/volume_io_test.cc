#include "ariso/volumes/volume_io.h"

#include <filesystem>

#include <gtest/gtest.h>

#include "io_test_util.h"
#include "test_util.h"

namespace ariso {
namespace {

using ::ariso::testing::ExpectError;
using ::ariso::testing::ExpectVolume;
using ::ariso::testing::PatternSamples;
using ::ariso::testing::TempDir;
using ::ariso::testing::WriteTemp;

Volume TestVolume() {
  auto g = MakeGrid<4>({3, 4, 2, 2}, PatternSamples(ScalarType::kInt16, 48), {1, 2, 3, 4});
  EXPECT_OK(g);
  return *std::move(g);
}

TEST(VolumeIo, RoundTripsByExtension) {
  const Volume v = TestVolume();
  for (const char* name : {"v.nrrd", "v.NRRD", "v.nhdr"}) {
    SCOPED_TRACE(name);
    const std::string dir = TempDir();
    ASSERT_OK(WriteVolume(v, dir + "/" + name));
    ExpectVolume(ReadVolume(dir + "/" + name), {3, 4, 2, 2}, std::get<Grid<4>>(v).samples);
  }
  const std::string dir = TempDir();
  ASSERT_OK(WriteVolume(v, dir + "/d.nhdr"));
  EXPECT_TRUE(std::filesystem::exists(dir + "/d.raw.gz"));
}

TEST(VolumeIo, ExrStoresFloat) {
  const Volume v = TestVolume();
  const std::string path = TempDir() + "/v.exr";
  ASSERT_OK(WriteVolume(v, path));
  const auto read = ReadVolume(path);
  ASSERT_OK(read);
  const auto& g = std::get<Grid<4>>(*read);
  EXPECT_EQ(g.type(), ScalarType::kFloat32);
  const auto& ints = std::get<std::vector<int16_t>>(std::get<Grid<4>>(v).samples);
  for (int64_t i = 0; i < g.num_vertices(); ++i) EXPECT_EQ(g.Value(i), ints[static_cast<size_t>(i)]);
}

TEST(VolumeIo, WritesGridWithoutCopyingIntoVolume) {
  auto g = MakeGrid<3>({2, 2, 2}, PatternSamples(ScalarType::kUint8, 8));
  ASSERT_OK(g);
  const std::string path = TempDir() + "/g.nrrd";
  ASSERT_OK(WriteVolume(*g, path));
  ExpectVolume(ReadVolume(path), {2, 2, 2}, g->samples);
}

TEST(VolumeIo, UnknownFormats) {
  ExpectError(ReadVolume(WriteTemp("v.bin", "\x89PNG\r\n\x1a\nxxxx")).status(), absl::StatusCode::kInvalidArgument,
              "unknown volume format");
  ExpectError(ReadVolume(WriteTemp("v.raw", std::string(64, '\0'))).status(), absl::StatusCode::kInvalidArgument,
              "ReadRaw");
  ExpectError(ReadVolume(WriteTemp("v.nrrd", "")).status(), absl::StatusCode::kInvalidArgument, "empty");
  ExpectError(ReadVolume(TempDir() + "/missing.nrrd").status(), absl::StatusCode::kNotFound, "missing.nrrd");
  ExpectError(WriteVolume(TestVolume(), TempDir() + "/v.vtk"), absl::StatusCode::kInvalidArgument,
              "unknown volume extension");
}

TEST(VolumeIo, PassesOptionsThrough) {
  const std::string path = TempDir() + "/v.nrrd";
  ASSERT_OK(WriteVolume(TestVolume(), path));
  ReadOptions options;
  options.max_bytes = 10;
  ExpectError(ReadVolume(path, options).status(), absl::StatusCode::kInvalidArgument, "limit of 10 bytes");
}

}  // namespace
}  // namespace ariso
