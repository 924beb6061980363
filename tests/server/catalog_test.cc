// The TOML catalog: entries, paths, errors; loading keeps going past failures.
#include "catalog.h"

#include <filesystem>

#include <gtest/gtest.h>

#include "absl/strings/str_cat.h"
#include "test_util.h"

namespace ariso::server {
namespace {

TEST(Catalog, ParsesEntriesAndResolvesRelativePaths) {
  auto entries = ParseCatalog(R"(
[[volume]]
id = "head"
path = "volumes/head.nrrd"
isovalue = 1150
description = "CT head"

[[volume]]
id = "scan.2"
path = "/abs/scan.raw"
dims = [4, 5, 6]
type = "uint16"
big_endian = true
header_bytes = 16
spacing = [1.0, 1.0, 2.5]

[[volume]]
id = "torus"
path = "synth:torus:32"
)",
                              "/data/cat");
  ASSERT_OK(entries);
  ASSERT_EQ(entries->size(), 3u);
  EXPECT_EQ((*entries)[0].id, "head");
  EXPECT_EQ((*entries)[0].path, "/data/cat/volumes/head.nrrd");
  EXPECT_EQ((*entries)[0].isovalue, 1150.0);
  EXPECT_EQ((*entries)[0].description, "CT head");
  EXPECT_FALSE((*entries)[0].raw);
  const CatalogEntry& raw = (*entries)[1];
  EXPECT_EQ(raw.path, "/abs/scan.raw");
  ASSERT_TRUE(raw.raw);
  EXPECT_EQ(raw.raw->dims, (std::vector<int64_t>{4, 5, 6}));
  EXPECT_EQ(raw.raw->type, ScalarType::kUint16);
  EXPECT_TRUE(raw.raw->big_endian);
  EXPECT_EQ(raw.raw->header_bytes, 16);
  EXPECT_EQ(raw.raw->spacing, (std::vector<double>{1.0, 1.0, 2.5}));
  EXPECT_EQ((*entries)[2].path, "synth:torus:32");
}

TEST(Catalog, ErrorsNameTheProblem) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"[[volume]]\nid = \"a\"\n", "needs path"},
      {"[[volume]]\npath = \"x\"\n", "needs id"},
      {"[[volume]]\nid = \"a b\"\npath = \"x\"\n", "must be 1-64 characters"},
      {"[[volume]]\nid = \"a\"\npath = \"x\"\n[[volume]]\nid = \"a\"\npath = \"y\"\n", "used twice"},
      {"[[volume]]\nid = \"a\"\npath = \"x\"\ncolour = 1\n", "unknown key 'colour'"},
      {"[volumes]\n", "unknown key 'volumes'"},
      {"", "no [[volume]]"},
      {"[[volume]]\nid = \"a\"\npath = \"x\"\ndims = [1, 2, 3]\n", "needs both dims and type"},
      {"[[volume]]\nid = \"a\"\npath = \"x\"\ndims = [1, 2]\ntype = \"complex\"\n", "complex"},
      {"[[volume]]\nid = \"a\"\npath = \"x\"\nspacing = [1, 2, 3]\n", "for raw files"},
      {"[[volume]]\nid = \"a\"\npath = \"x\"\nisovalue = \"high\"\n", "isovalue must be a finite number"},
      {"[[volume]]\nid = \"a\"\npath = \"x\"\nisovalue = nan\n", "isovalue must be a finite number"},
      {"[[volume]\nid = 1\n", "cat.toml:1:"},
      // Floats where whole numbers belong (6e84 was undefined behaviour in
      // toml++'s conversion; found by fuzzing).
      {"[[volume]]\nid = \"a\"\npath = \"x\"\ndims = [2E9, 6e84, 93]\ntype = \"uint8\"\n",
       "'dims' must be an array of whole numbers"},
      {"[[volume]]\nid = \"a\"\npath = \"x\"\ndims = [2, 2, 2]\ntype = \"uint8\"\nheader_bytes = 1e300\n",
       "header_bytes must be a count"},
      {"[[volume]]\nid = \"a\"\npath = \"x\"\nlevel = -1\n", "level must be an OME-Zarr level"},
      {"[[volume]]\nid = \"a\"\npath = \"x\"\nlevel = 1.5\n", "level must be an OME-Zarr level"},
  };
  for (const auto& [text, needle] : cases) {
    auto entries = ParseCatalog(text, "/d", "cat.toml");
    ASSERT_FALSE(entries.ok()) << text;
    EXPECT_TRUE(absl::IsInvalidArgument(entries.status())) << entries.status();
    EXPECT_NE(entries.status().message().find(needle), std::string::npos) << entries.status() << "\nfor\n" << text;
  }
}

TEST(Catalog, ReadsAFileRelativeToItsFolder) {
  const std::string dir = testing::TempDir();
  testing::WriteFile(dir + "/catalog.toml", "[[volume]]\nid = \"head\"\npath = \"head.nrrd\"\n");
  auto entries = ReadCatalog(dir + "/catalog.toml");
  ASSERT_OK(entries);
  EXPECT_EQ((*entries)[0].path, dir + "/head.nrrd");
  EXPECT_TRUE(absl::IsNotFound(ReadCatalog(dir + "/missing.toml").status()));
}

CatalogEntry Entry(const std::string& id, const std::string& path) {
  CatalogEntry e;
  e.id = id;
  e.path = path;
  return e;
}

TEST(Catalog, LoadingKeepsTheVolumesThatLoad) {
  const std::string dir = testing::TempDir();
  testing::WriteFile(dir + "/corrupt.nrrd", "NRRD0004\ntype: float\ndimension: 3\nsizes: 4 4\n\n");
  const std::vector<CatalogEntry> entries = {
      Entry("torus", "synth:torus:16"),
      Entry("corrupt", dir + "/corrupt.nrrd"),
      Entry("missing", dir + "/missing.nrrd"),
      Entry("head", testing::SharedData("ct_head_headsq.nrrd")),
  };
  const std::vector<LoadResult> loaded = LoadCatalog(entries, ARISO_SERVER);
  ASSERT_EQ(loaded.size(), 4u);
  ASSERT_OK(loaded[0].volume);
  EXPECT_EQ(std::get<Grid<3>>((*loaded[0].volume)->volume).dims, (std::array<int64_t, 3>{16, 16, 16}));
  EXPECT_FALSE(loaded[1].volume.ok());
  EXPECT_EQ(loaded[1].id, "corrupt");
  EXPECT_FALSE(loaded[2].volume.ok());
  ASSERT_OK(loaded[3].volume);
  EXPECT_EQ(std::get<Grid<3>>((*loaded[3].volume)->volume).dims, (std::array<int64_t, 3>{64, 64, 93}));
}

TEST(Catalog, ZarrGroupLevelsLoad) {
  // An OME-Zarr v2 group of two levels with uncompressed chunks, written here.
  const std::string dir = testing::TempDir();
  const std::string group = dir + "/cells.zarr";
  const std::vector<std::vector<int64_t>> shapes = {{4, 5, 6}, {2, 3, 3}};  // z, y, x
  for (size_t level = 0; level < shapes.size(); ++level) {
    const std::vector<int64_t>& shape = shapes[level];
    const std::string array = group + "/" + std::to_string(level);
    std::filesystem::create_directories(array);
    const std::string dims = absl::StrCat("[", shape[0], ", ", shape[1], ", ", shape[2], "]");
    testing::WriteFile(array + "/.zarray",
                       absl::StrCat(R"({"zarr_format": 2, "shape": )", dims, R"(, "chunks": )", dims,
                                    R"(, "dtype": "|u1", "compressor": null, "fill_value": 0, "order": "C",)",
                                    R"( "filters": null})"));
    testing::WriteFile(array + "/0.0.0", std::string(static_cast<size_t>(shape[0] * shape[1] * shape[2]), '\x07'));
  }
  testing::WriteFile(group + "/.zgroup", R"({"zarr_format": 2})");
  testing::WriteFile(group + "/.zattrs", R"({"multiscales": [{"version": "0.4", "axes": ["z", "y", "x"],
      "datasets": [{"path": "0"}, {"path": "1"}]}]})");
  auto entries = ParseCatalog(
      "[[volume]]\nid = \"cells\"\npath = \"cells.zarr\"\n\n"
      "[[volume]]\nid = \"cells.1\"\npath = \"cells.zarr\"\nlevel = 1\n",
      dir);
  ASSERT_OK(entries);
  EXPECT_EQ((*entries)[0].zarr_level, 0);
  EXPECT_EQ((*entries)[1].zarr_level, 1);
  const std::vector<LoadResult> loaded = LoadCatalog(*entries, ARISO_SERVER);
  ASSERT_EQ(loaded.size(), 2u);
  ASSERT_OK(loaded[0].volume);
  ASSERT_OK(loaded[1].volume);
  EXPECT_EQ(std::get<Grid<3>>((*loaded[0].volume)->volume).dims, (std::array<int64_t, 3>{6, 5, 4}));
  EXPECT_EQ(std::get<Grid<3>>((*loaded[1].volume)->volume).dims, (std::array<int64_t, 3>{3, 3, 2}));
  EXPECT_EQ(std::get<Grid<3>>((*loaded[1].volume)->volume).range.max, 7.0);
}

TEST(Catalog, BuiltinHasA3DAndA4DVolumeThatLoad) {
  bool has3 = false, has4 = false;
  for (const LoadResult& r : LoadCatalog(BuiltinCatalog(), ARISO_SERVER)) {
    ASSERT_OK(r.volume);
    has3 |= std::holds_alternative<Grid<3>>((*r.volume)->volume);
    has4 |= std::holds_alternative<Grid<4>>((*r.volume)->volume);
    EXPECT_TRUE((*r.volume)->entry.isovalue);
  }
  EXPECT_TRUE(has3);
  EXPECT_TRUE(has4);
}

}  // namespace
}  // namespace ariso::server
