#include "ariso/volumes/nrrd.h"

#include <sys/resource.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <tuple>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "io_test_util.h"
#include "test_util.h"

namespace ariso {
namespace {

using ::ariso::testing::DimsOf;
using ::ariso::testing::EncodeSamples;
using ::ariso::testing::ExpectError;
using ::ariso::testing::ExpectVolume;
using ::ariso::testing::Gzip;
using ::ariso::testing::OriginOf;
using ::ariso::testing::PatternSamples;
using ::ariso::testing::RecordingMonitor;
using ::ariso::testing::SamplesOf;
using ::ariso::testing::SpacingOf;
using ::ariso::testing::TempDir;
using ::ariso::testing::WriteFile;
using ::ariso::testing::WriteTemp;
using ::testing::HasSubstr;

// NRRD spellings that differ from ScalarName, to test the parser with them.
std::string HandSpelling(ScalarType type) {
  switch (type) {
    case ScalarType::kUint8: return "uchar";
    case ScalarType::kInt8: return "signed char";
    case ScalarType::kUint16: return "unsigned short";
    case ScalarType::kInt16: return "short";
    case ScalarType::kUint32: return "uint";
    case ScalarType::kInt32: return "int";
    case ScalarType::kFloat32: return "float";
    case ScalarType::kFloat64: return "double";
  }
  return "?";
}

int64_t Product(const std::vector<int64_t>& dims) {
  int64_t n = 1;
  for (int64_t d : dims) n *= d;
  return n;
}

// An attached NRRD: the magic, the given field lines, a blank line, the data.
std::string Nrrd(const std::vector<std::string>& fields, const std::string& data) {
  return absl::StrCat("NRRD0004\n", absl::StrJoin(fields, "\n"), "\n\n", data);
}

// Peak resident memory of this process, in bytes.
int64_t PeakRss() {
  struct rusage usage {};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<int64_t>(usage.ru_maxrss) * 1024;
}

// --- Every type x byte order x encoding x dimension, from hand-made bytes.

using MatrixParam = std::tuple<ScalarType, bool, bool, int>;  // type, big endian, gzip, dimension

class NrrdMatrix : public ::testing::TestWithParam<MatrixParam> {};

TEST_P(NrrdMatrix, ReadsHandWrittenFile) {
  const auto [type, big, gzip, dim] = GetParam();
  const std::vector<int64_t> dims = dim == 3 ? std::vector<int64_t>{3, 4, 5} : std::vector<int64_t>{3, 4, 2, 3};
  const Samples expected = PatternSamples(type, static_cast<size_t>(Product(dims)));
  std::string data = EncodeSamples(expected, big);
  if (gzip) data = Gzip(data);
  const std::string path = WriteTemp(
      "m.nrrd",
      Nrrd({"type: " + HandSpelling(type), absl::StrCat("dimension: ", dim), "sizes: " + absl::StrJoin(dims, " "),
            std::string("endian: ") + (big ? "big" : "little"), std::string("encoding: ") + (gzip ? "gzip" : "raw")},
           data));
  const auto v = ReadNrrd(path);
  ExpectVolume(v, dims, expected);
  if (v.ok()) {
    const ValueRange range = std::visit([](const auto& g) { return g.range; }, *v);
    const ValueRange want = ComputeValueRange(expected);
    EXPECT_EQ(range.min, want.min);
    EXPECT_EQ(range.max, want.max);
  }
}

std::string MatrixName(const ::testing::TestParamInfo<MatrixParam>& info) {
  const auto [type, big, gzip, dim] = info.param;
  return absl::StrCat(std::string(ScalarName(type)), big ? "_big" : "_little", gzip ? "_gzip_" : "_raw_", dim, "d");
}

INSTANTIATE_TEST_SUITE_P(Nrrd, NrrdMatrix,
                         ::testing::Combine(::testing::ValuesIn(testing::kAllTypes), ::testing::Bool(),
                                            ::testing::Bool(), ::testing::Values(3, 4)),
                         MatrixName);

// --- Our writer, read back: every type x encoding x dimension x attached/detached.

using WriterParam = std::tuple<ScalarType, bool, int, std::string>;  // type, gzip, dimension, extension

class NrrdWriter : public ::testing::TestWithParam<WriterParam> {};

TEST_P(NrrdWriter, RoundTrips) {
  const auto [type, gzip, dim, extension] = GetParam();
  const std::string path = TempDir() + "/w" + extension;
  Volume written;
  if (dim == 3) {
    auto g = MakeGrid<3>({4, 3, 5}, PatternSamples(type, 60), {0.5, 2, 3.25}, {-1.5, 2, 1e-3});
    ASSERT_OK(g);
    written = *std::move(g);
  } else {
    auto g = MakeGrid<4>({4, 3, 2, 3}, PatternSamples(type, 72), {0.5, 2, 3.25, 7}, {-1.5, 2, 1e-3, 10});
    ASSERT_OK(g);
    written = *std::move(g);
  }
  ASSERT_OK(WriteNrrd(written, path, gzip));
  const std::string bytes = testing::ReadFile(path);
  EXPECT_EQ(bytes.substr(0, 9), "NRRD0004\n");
  if (extension == ".nhdr") {
    EXPECT_TRUE(std::filesystem::exists(std::filesystem::path(path).replace_extension(gzip ? ".raw.gz" : ".raw")));
  }
  const auto read = ReadNrrd(path);
  ExpectVolume(read, DimsOf(written), SamplesOf(written));
  if (read.ok()) {
    EXPECT_EQ(SpacingOf(*read), SpacingOf(written));
    EXPECT_EQ(OriginOf(*read), OriginOf(written));
  }
}

std::string WriterName(const ::testing::TestParamInfo<WriterParam>& info) {
  const auto [type, gzip, dim, extension] = info.param;
  return absl::StrCat(std::string(ScalarName(type)), gzip ? "_gzip_" : "_raw_", dim, "d_", extension.substr(1));
}

INSTANTIATE_TEST_SUITE_P(Nrrd, NrrdWriter,
                         ::testing::Combine(::testing::ValuesIn(testing::kAllTypes), ::testing::Bool(),
                                            ::testing::Values(3, 4), ::testing::Values(".nrrd", ".nhdr")),
                         WriterName);

TEST(NrrdWriter, WritesGridOverload) {
  auto g = MakeGrid<3>({2, 2, 2}, PatternSamples(ScalarType::kFloat32, 8));
  ASSERT_OK(g);
  const std::string path = TempDir() + "/g.nrrd";
  ASSERT_OK(WriteNrrd(*g, path, /*gzip=*/false));
  ExpectVolume(ReadNrrd(path), {2, 2, 2}, g->samples);
}

TEST(NrrdWriter, ReportsUnwritablePath) {
  auto g = MakeGrid<3>({1, 1, 1}, std::vector<uint8_t>{1});
  ASSERT_OK(g);
  ExpectError(WriteNrrd(*g, "/nonexistent-folder/x.nrrd"), absl::StatusCode::kNotFound, "/nonexistent-folder/x.nrrd");
}

// --- Detached headers.

const std::vector<int64_t> kDims = {3, 4, 5};
const Samples& Int16Samples() {
  static const Samples s = PatternSamples(ScalarType::kInt16, 60);
  return s;
}
std::string Int16Bytes(bool big, size_t first = 0, size_t count = 60) {
  return EncodeSamples(Int16Samples(), big).substr(first * 2, count * 2);
}
const std::vector<std::string> kInt16Fields = {"type: int16", "dimension: 3", "sizes: 3 4 5", "endian: big"};

std::string DetachedHeader(const std::vector<std::string>& extra, const std::string& encoding = "raw") {
  std::vector<std::string> lines = kInt16Fields;
  lines.push_back("encoding: " + encoding);
  lines.insert(lines.end(), extra.begin(), extra.end());
  return absl::StrCat("NRRD0004\n", absl::StrJoin(lines, "\n"), "\n");
}

TEST(NrrdDetached, DataFileRelativeToHeader) {
  const std::string dir = TempDir();
  WriteFile(dir + "/vol.raw", Int16Bytes(true));
  WriteFile(dir + "/a.nhdr", DetachedHeader({"data file: vol.raw"}));
  WriteFile(dir + "/b.nhdr", DetachedHeader({"datafile: ./vol.raw"}));
  WriteFile(dir + "/c.nhdr", DetachedHeader({"data file: " + dir + "/vol.raw"}));
  for (const char* name : {"/a.nhdr", "/b.nhdr", "/c.nhdr"}) {
    SCOPED_TRACE(name);
    ExpectVolume(ReadNrrd(dir + name), kDims, Int16Samples());
  }
}

TEST(NrrdDetached, ListOfGzipSlices) {
  const std::string dir = TempDir();
  std::vector<std::string> fields = {"data file: LIST"};
  for (int z = 0; z < 5; ++z) {
    const std::string name = absl::StrCat("slice", z, ".raw.gz");
    WriteFile(dir + "/" + name, Gzip(Int16Bytes(true, z * 12, 12)));
    fields.push_back(name);
  }
  WriteFile(dir + "/l.nhdr", DetachedHeader(fields, "gzip"));
  ExpectVolume(ReadNrrd(dir + "/l.nhdr"), kDims, Int16Samples());
}

TEST(NrrdDetached, ListWithSubdimension) {
  const std::string dir = TempDir();
  const std::vector<int64_t> dims = {3, 4, 2, 3};
  const Samples samples = PatternSamples(ScalarType::kFloat32, 72);
  const std::string bytes = EncodeSamples(samples, false);
  std::string header =
      "NRRD0004\ntype: float\ndimension: 4\nsizes: 3 4 2 3\nendian: little\nencoding: raw\n"
      "data file: LIST 3\n";
  for (int t = 0; t < 3; ++t) {
    WriteFile(dir + absl::StrCat("/t", t, ".raw"), bytes.substr(t * 96, 96));
    absl::StrAppend(&header, "t", t, ".raw\n");
  }
  WriteFile(dir + "/l.nhdr", header);
  ExpectVolume(ReadNrrd(dir + "/l.nhdr"), dims, samples);
}

TEST(NrrdDetached, FormatWithPaddedNumbers) {
  const std::string dir = TempDir();
  for (int z = 1; z <= 5; ++z) WriteFile(dir + absl::StrCat("/s00", z, ".raw"), Int16Bytes(true, (z - 1) * 12, 12));
  WriteFile(dir + "/f.nhdr", DetachedHeader({"data file: s%03d.raw 1 5 1"}));
  ExpectVolume(ReadNrrd(dir + "/f.nhdr"), kDims, Int16Samples());
}

TEST(NrrdDetached, FormatWithNegativeStepAndSubdim) {
  const std::string dir = TempDir();
  // Files 9, 7, 5, 3, 1 hold z = 0 ... 4.
  for (int z = 0; z < 5; ++z) WriteFile(dir + absl::StrCat("/s", 9 - 2 * z, ".raw"), Int16Bytes(true, z * 12, 12));
  WriteFile(dir + "/f.nhdr", DetachedHeader({"data file: s%d.raw 9 1 -2 2"}));
  ExpectVolume(ReadNrrd(dir + "/f.nhdr"), kDims, Int16Samples());
}

TEST(NrrdDetached, WrongFileCount) {
  const std::string dir = TempDir();
  std::vector<std::string> fields = {"data file: LIST"};
  for (int z = 0; z < 4; ++z) {
    WriteFile(dir + absl::StrCat("/s", z), Int16Bytes(true, z * 12, 12));
    fields.push_back(absl::StrCat("s", z));
  }
  WriteFile(dir + "/l.nhdr", DetachedHeader(fields));
  ExpectError(ReadNrrd(dir + "/l.nhdr").status(), absl::StatusCode::kInvalidArgument, "names 4 files");
}

TEST(NrrdDetached, MissingDataFileIsNotFound) {
  const std::string dir = TempDir();
  WriteFile(dir + "/a.nhdr", DetachedHeader({"data file: missing.raw"}));
  ExpectError(ReadNrrd(dir + "/a.nhdr").status(), absl::StatusCode::kNotFound, dir + "/missing.raw");
}

TEST(NrrdDetached, BadFormatString) {
  const std::string dir = TempDir();
  WriteFile(dir + "/a.nhdr", DetachedHeader({"data file: s%s%d.raw 1 5 1"}));
  ExpectError(ReadNrrd(dir + "/a.nhdr").status(), absl::StatusCode::kInvalidArgument, "exactly one %d");
}

TEST(NrrdDetached, LineAndByteSkip) {
  const std::string dir = TempDir();
  WriteFile(dir + "/vol.pgm", "P5\n# comment\n3 20\n255\nXYZ" + Int16Bytes(true));
  WriteFile(dir + "/a.nhdr", DetachedHeader({"data file: vol.pgm", "line skip: 4", "byte skip: 3"}));
  ExpectVolume(ReadNrrd(dir + "/a.nhdr"), kDims, Int16Samples());
}

TEST(NrrdDetached, LineSkipPastEnd) {
  const std::string dir = TempDir();
  WriteFile(dir + "/vol.txt", "one line\n");
  WriteFile(dir + "/a.nhdr", DetachedHeader({"data file: vol.txt", "line skip: 3"}));
  ExpectError(ReadNrrd(dir + "/a.nhdr").status(), absl::StatusCode::kDataLoss, "'line skip' is 3");
}

// --- Skips, geometry and tolerated header content (attached).

TEST(NrrdRead, ByteSkipRaw) {
  std::vector<std::string> fields = kInt16Fields;
  fields.insert(fields.end(), {"encoding: raw", "byte skip: 7"});
  ExpectVolume(ReadNrrd(WriteTemp("a.nrrd", Nrrd(fields, "1234567" + Int16Bytes(true)))), kDims, Int16Samples());
}

TEST(NrrdRead, ByteSkipMinusOneReadsTheEnd) {
  std::vector<std::string> fields = kInt16Fields;
  fields.insert(fields.end(), {"encoding: raw", "byte skip: -1"});
  ExpectVolume(ReadNrrd(WriteTemp("a.nrrd", Nrrd(fields, "junk before the samples" + Int16Bytes(true)))), kDims,
               Int16Samples());
}

TEST(NrrdRead, ByteSkipGzipAppliesToDecompressedBytes) {
  std::vector<std::string> fields = kInt16Fields;
  fields.insert(fields.end(), {"encoding: gzip", "byte skip: 5"});
  ExpectVolume(ReadNrrd(WriteTemp("a.nrrd", Nrrd(fields, Gzip("12345" + Int16Bytes(true))))), kDims, Int16Samples());
}

TEST(NrrdRead, ByteSkipMinusOneNeedsRaw) {
  std::vector<std::string> fields = kInt16Fields;
  fields.insert(fields.end(), {"encoding: gzip", "byte skip: -1"});
  ExpectError(ReadNrrd(WriteTemp("a.nrrd", Nrrd(fields, Gzip(Int16Bytes(true))))).status(),
              absl::StatusCode::kInvalidArgument, "byte skip");
}

TEST(NrrdRead, SpacingsWithNanAreUnknown) {
  std::vector<std::string> fields = kInt16Fields;
  fields.insert(fields.end(), {"encoding: raw", "spacings: 2.5 nan 1.5"});
  const auto v = ReadNrrd(WriteTemp("a.nrrd", Nrrd(fields, Int16Bytes(true))));
  ASSERT_OK(v);
  EXPECT_EQ(SpacingOf(*v), (std::vector<double>{2.5, 1.0, 1.5}));
  EXPECT_EQ(OriginOf(*v), (std::vector<double>{0, 0, 0}));
}

TEST(NrrdRead, SpaceDirectionsOriginAndKinds) {
  std::vector<std::string> fields = kInt16Fields;
  fields.insert(fields.end(),
                {"encoding: raw", "space: left-posterior-superior", "space directions: (0,0.5,0) ( 2, 0, 0 ) (0,0,-3)",
                 "space origin: (10,-20,30.5)", "kinds: domain space domain", "space units: \"mm\" \"mm\" \"mm\""});
  const auto v = ReadNrrd(WriteTemp("a.nrrd", Nrrd(fields, Int16Bytes(true))));
  ASSERT_OK(v);
  EXPECT_EQ(SpacingOf(*v), (std::vector<double>{0.5, 2, 3}));
  EXPECT_EQ(OriginOf(*v), (std::vector<double>{10, -20, 30.5}));
}

TEST(NrrdRead, FourDimensionalGeometry) {
  const Samples samples = PatternSamples(ScalarType::kUint8, 72);
  const auto v = ReadNrrd(
      WriteTemp("a.nrrd", Nrrd({"type: uint8", "dimension: 4", "sizes: 3 4 2 3", "encoding: raw", "space dimension: 3",
                                "space directions: (1,0,0) (0,1,0) (0,0,2) none", "spacings: nan nan nan 0.25",
                                "axis mins: nan nan nan 5", "space origin: (1,2,3)", "kinds: space space space time"},
                               EncodeSamples(samples, false))));
  ExpectVolume(v, {3, 4, 2, 3}, samples);
  ASSERT_OK(v);
  EXPECT_EQ(SpacingOf(*v), (std::vector<double>{1, 1, 2, 0.25}));
  EXPECT_EQ(OriginOf(*v), (std::vector<double>{1, 2, 3, 5}));
}

TEST(NrrdRead, FourDimensionalWithOneStepLoadsAs3D) {
  const Samples samples = PatternSamples(ScalarType::kUint8, 24);
  const auto v = ReadNrrd(WriteTemp(
      "a.nrrd", Nrrd({"type: uint8", "dimension: 4", "sizes: 3 4 2 1", "spacings: 1 2 3 nan", "encoding: raw"},
                     EncodeSamples(samples, false))));
  ExpectVolume(v, {3, 4, 2}, samples);
  ASSERT_OK(v);
  EXPECT_EQ(SpacingOf(*v), (std::vector<double>{1, 2, 3}));
}

TEST(NrrdRead, ToleratesCommentsKeyValuesUnknownFieldsAndCrlf) {
  const std::string header =
      "NRRD0001\r\n# a comment\r\ncontent: a: strange: content\r\ntype: short\r\n# another\r\ndimension: 3\r\n"
      "my key:=some value: with colons\r\nsizes:   3  4\t5 \r\ncenters: cell cell cell\r\nthicknesses: 1 1 1\r\n"
      "min: -3\r\nold max: 9\r\nsome future field: 42\r\nENDIAN: big\r\nencoding: raw\r\n\r\n";
  ExpectVolume(ReadNrrd(WriteTemp("a.nrrd", header + Int16Bytes(true))), kDims, Int16Samples());
}

TEST(NrrdRead, GzipTrailingGarbageIsIgnored) {
  std::vector<std::string> fields = kInt16Fields;
  fields.push_back("encoding: gz");
  ExpectVolume(ReadNrrd(WriteTemp("a.nrrd", Nrrd(fields, Gzip(Int16Bytes(true)) + std::string("\n\0garbage", 9)))),
               kDims, Int16Samples());
}

TEST(NrrdRead, GzipMultipleMembers) {
  std::vector<std::string> fields = kInt16Fields;
  fields.push_back("encoding: gzip");
  const std::string data = Gzip(Int16Bytes(true, 0, 25)) + Gzip(Int16Bytes(true, 25, 35));
  ExpectVolume(ReadNrrd(WriteTemp("a.nrrd", Nrrd(fields, data))), kDims, Int16Samples());
}

TEST(NrrdRead, ReportsProgress) {
  std::vector<std::string> fields = kInt16Fields;
  fields.push_back("encoding: gzip");
  RecordingMonitor monitor;
  ReadOptions options;
  options.monitor = &monitor;
  ASSERT_OK(ReadNrrd(WriteTemp("a.nrrd", Nrrd(fields, Gzip(Int16Bytes(true)))), options));
  ASSERT_FALSE(monitor.fractions().empty());
  EXPECT_EQ(monitor.fractions().back(), 1.0);
  for (const std::string& stage : monitor.stages()) EXPECT_EQ(stage, "read");
}

TEST(NrrdRead, Cancels) {
  std::vector<std::string> fields = kInt16Fields;
  fields.push_back("encoding: raw");
  RecordingMonitor monitor(/*cancel=*/true);
  ReadOptions options;
  options.monitor = &monitor;
  EXPECT_EQ(ReadNrrd(WriteTemp("a.nrrd", Nrrd(fields, Int16Bytes(true))), options).status().code(),
            absl::StatusCode::kCancelled);
}

// --- Malformed files: each fails with a specific code and message.

struct BadCase {
  std::string name;
  std::string bytes;
  absl::StatusCode code;
  std::string message;
};

std::vector<BadCase> BadCases() {
  const std::string data = Int16Bytes(true);
  std::string corrupt_gzip = Gzip(data);
  corrupt_gzip.replace(10, 8, 8, '\xff');  // the first deflate block header
  std::string bad_crc = Gzip(data);
  bad_crc[bad_crc.size() - 8] ^= 0x55;
  auto with = [](std::vector<std::string> replace) {
    std::vector<std::string> f = {"type: int16", "dimension: 3", "sizes: 3 4 5", "endian: big", "encoding: raw"};
    for (const std::string& r : replace) {
      const std::string key = r.substr(0, r.find(':'));
      bool done = false;
      for (std::string& line : f) {
        if (line.substr(0, line.find(':')) == key) {
          line = r;
          done = true;
        }
      }
      if (!done) f.push_back(r);
    }
    f.erase(std::remove_if(f.begin(), f.end(), [](const std::string& l) { return l.back() == ':'; }), f.end());
    return f;
  };
  const auto kInvalid = absl::StatusCode::kInvalidArgument;
  const auto kDataLoss = absl::StatusCode::kDataLoss;
  return {
      {"Empty", "", kInvalid, "empty"},
      {"GarbageMagic", "\x89PNG\r\n\x1a\n rest", kInvalid, "not a NRRD file"},
      {"FutureMagic", "NRRD0009\ntype: int16\n\n", kInvalid, "unsupported NRRD magic"},
      {"GarbageHeader", "NRRD0004\ntype: int16\n\x01\x02\xff\xfe garbage\n\n", kInvalid, "expected 'field: value'"},
      {"TruncatedRaw", Nrrd(with({}), data.substr(0, 50)), kDataLoss,
       "truncated: expected 120 bytes of samples, got 50"},
      {"TruncatedGzip", Nrrd(with({"encoding: gzip"}), Gzip(data).substr(0, 30)), kDataLoss, "truncated"},
      {"CorruptGzip", Nrrd(with({"encoding: gzip"}), corrupt_gzip), kDataLoss, "corrupt gzip data after 0 of 120"},
      {"GzipBadChecksum", Nrrd(with({"encoding: gzip"}), bad_crc), kDataLoss, "corrupt gzip data after 120 of 120"},
      {"GzipHoldsMoreThanDeclared", Nrrd(with({"encoding: gzip"}), Gzip(data + "extra")), kInvalid,
       "more than the 120 bytes"},
      {"HeaderWithoutEnd", "NRRD0004\ntype: int16\ndimension: 3\nsizes: 3 4 5\n", kDataLoss, "truncated"},
      {"Int64Type", Nrrd(with({"type: int64"}), data), kInvalid, "'int64'"},
      {"BlockType", Nrrd(with({"type: block", "block size: 4"}), data), kInvalid, "'block'"},
      {"MissingType", Nrrd(with({"type:"}), data), kInvalid, "missing required field 'type'"},
      {"Dimension2", Nrrd(with({"dimension: 2", "sizes: 3 4"}), data), kInvalid, "dimension' 2 is not supported"},
      {"Dimension5", Nrrd(with({"dimension: 5", "sizes: 3 4 5 1 1"}), data), kInvalid, "5 is not supported"},
      {"NegativeSize", Nrrd(with({"sizes: 3 -4 5"}), data), kInvalid, "size of axis 1 is -4"},
      {"ZeroSize", Nrrd(with({"sizes: 3 4 0"}), data), kInvalid, "size of axis 2 is 0"},
      {"NonIntegerSize", Nrrd(with({"sizes: 3 four 5"}), data), kInvalid, "'four' is not an integer"},
      {"UnrepresentableSize", Nrrd(with({"sizes: 3 99999999999999999999 5"}), data), kInvalid, "not an integer"},
      {"WrongSizeCount", Nrrd(with({"sizes: 3 4"}), data), kInvalid, "'sizes' has 2 values"},
      {"OverflowingSizes", Nrrd(with({"sizes: 4294967296 4294967296 4294967296"}), data), kInvalid, "overflow"},
      {"MissingSizes", Nrrd(with({"sizes:"}), data), kInvalid, "missing required field 'sizes'"},
      {"MissingEncoding", Nrrd(with({"encoding:"}), data), kInvalid, "missing required field 'encoding'"},
      {"AsciiEncoding", Nrrd(with({"encoding: ascii"}), "1 2 3"), kInvalid, "'ascii' is not supported"},
      {"MissingEndian", Nrrd(with({"endian:"}), data), kInvalid, "missing field 'endian'"},
      {"BadEndian", Nrrd(with({"endian: middle"}), data), kInvalid, "'middle' must be little or big"},
      {"BadSpacings", Nrrd(with({"spacings: 1 x 1"}), data), kInvalid, "'x' is not a number"},
      {"SpacingsCount", Nrrd(with({"spacings: 1 1"}), data), kInvalid, "'spacings' has 2 values"},
      {"LeadingVectorKind",
       Nrrd(with({"dimension: 4", "sizes: 3 4 5 1", "kinds: 3-vector domain domain domain"}), data), kInvalid,
       "'3-vector'"},
      {"LeadingNoneDirection",
       Nrrd(with({"dimension: 4", "sizes: 1 3 4 5", "space dimension: 3",
                  "space directions: none (1,0,0) (0,1,0) (0,0,1)"}),
            data),
       kInvalid, "'none' for axis 0"},
      {"BadDirection", Nrrd(with({"space directions: (1,0,0) (0,1) (0,0,1)"}), data), kInvalid, "has 2 components"},
      {"NegativeByteSkip", Nrrd(with({"byte skip: -2"}), data), kInvalid, "'byte skip' must be an integer >= -1"},
      {"ByteSkipPastData", Nrrd(with({"byte skip: 100"}), data), kDataLoss,
       "truncated: expected 120 bytes of samples, got 20"},
      {"HugeByteSkip", Nrrd(with({"byte skip: 9223372036854775807"}), data), kDataLoss,
       "truncated: expected 120 bytes of samples, got 0"},
      {"HugeByteSkipGzip", Nrrd(with({"encoding: gzip", "byte skip: 9223372036854775807"}), Gzip(data)), kDataLoss,
       "truncated"},
      {"FormatAtInt64Limits", Nrrd(with({"data file: s%d.raw -9223372036854775808 -9223372036854775808 1"}), ""),
       kInvalid, "names 1 files"},
      {"FormatRangeOverflow", Nrrd(with({"data file: s%d.raw -9223372036854775808 9223372036854775807 1"}), ""),
       kInvalid, "must step from min towards max"},
  };
}

void PrintTo(const BadCase& c, std::ostream* os) { *os << c.name; }

class NrrdMalformed : public ::testing::TestWithParam<BadCase> {};

TEST_P(NrrdMalformed, FailsWithSpecificError) {
  const BadCase& c = GetParam();
  const std::string path = WriteTemp("bad.nrrd", c.bytes);
  const absl::Status status = ReadNrrd(path).status();
  ExpectError(status, c.code, c.message);
  EXPECT_THAT(std::string(status.message()), HasSubstr(path)) << "the message should name the file";
}

INSTANTIATE_TEST_SUITE_P(Nrrd, NrrdMalformed, ::testing::ValuesIn(BadCases()),
                         [](const ::testing::TestParamInfo<BadCase>& param) { return param.param.name; });

TEST(NrrdMalformed, MissingFileIsNotFound) {
  ExpectError(ReadNrrd(TempDir() + "/none.nrrd").status(), absl::StatusCode::kNotFound, "none.nrrd");
}

TEST(NrrdMalformed, DirectoryIsRefused) {
  ExpectError(ReadNrrd(TempDir()).status(), absl::StatusCode::kInvalidArgument, "not a regular file");
}

TEST(NrrdMalformed, MaxBytesIsEnforced) {
  std::vector<std::string> fields = kInt16Fields;
  fields.push_back("encoding: raw");
  ReadOptions options;
  options.max_bytes = 100;
  ExpectError(ReadNrrd(WriteTemp("a.nrrd", Nrrd(fields, Int16Bytes(true))), options).status(),
              absl::StatusCode::kInvalidArgument, "more than the limit of 100 bytes");
}

// --- Headers that lie about their size: quick errors, no big allocation.

class NrrdLyingHeader : public ::testing::Test {
 protected:
  // Reads `bytes` and checks that neither time nor memory grew with the claim.
  absl::Status Read(const std::string& bytes, int64_t max_bytes) {
    const std::string path = WriteTemp("lie.nrrd", bytes);
    ReadOptions options;
    options.max_bytes = max_bytes;
    const int64_t rss_before = PeakRss();
    const auto start = std::chrono::steady_clock::now();
    const absl::Status status = ReadNrrd(path, options).status();
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    EXPECT_LT(seconds, 2.0);
    EXPECT_LT(PeakRss() - rss_before, int64_t{64} << 20) << "peak memory grew";
    return status;
  }
  const std::vector<std::string> raw_ = {"type: uint8", "dimension: 3", "sizes: 10000 10000 10000", "encoding: raw"};
  const std::vector<std::string> gzip_ = {"type: uint8", "dimension: 3", "sizes: 10000 10000 10000", "encoding: gzip"};
};

TEST_F(NrrdLyingHeader, DefaultLimitRefusesBeforeReading) {
  ExpectError(Read(Nrrd(raw_, std::string(100, 'x')), ReadOptions().max_bytes), absl::StatusCode::kInvalidArgument,
              "need 1000000000000 bytes, more than the limit");
}

TEST_F(NrrdLyingHeader, RawPayloadCheckedAgainstFileSize) {
  ExpectError(Read(Nrrd(raw_, std::string(100, 'x')), std::numeric_limits<int64_t>::max()), absl::StatusCode::kDataLoss,
              "truncated: expected 1000000000000 bytes of samples, got 100");
}

TEST_F(NrrdLyingHeader, GzipBufferGrowsOnlyWithData) {
  ExpectError(Read(Nrrd(gzip_, Gzip(std::string(100, 'x'))), std::numeric_limits<int64_t>::max()),
              absl::StatusCode::kDataLoss, "truncated: expected 1000000000000 bytes of samples, got 100");
  // Highly compressible data: memory follows what decompresses (4 MiB).
  ExpectError(Read(Nrrd(gzip_, Gzip(std::string(size_t{4} << 20, '\0'))), std::numeric_limits<int64_t>::max()),
              absl::StatusCode::kDataLoss, "got 4194304");
}

// --- Every prefix of a valid file is an error, never a crash.

void ExpectEveryPrefixFails(const std::string& bytes) {
  const std::string dir = TempDir();
  ASSERT_OK(ReadNrrd(WriteTemp("full.nrrd", bytes)));
  for (size_t n = 0; n < bytes.size(); ++n) {
    const std::string path = dir + absl::StrCat("/prefix", n, ".nrrd");
    WriteFile(path, bytes.substr(0, n));
    const auto v = ReadNrrd(path);
    EXPECT_FALSE(v.ok()) << "prefix of " << n << " of " << bytes.size() << " bytes was accepted";
    std::filesystem::remove(path);
  }
}

TEST(NrrdPrefix, EveryTruncatedRawFileFails) {
  std::vector<std::string> fields = kInt16Fields;
  fields.push_back("encoding: raw");
  ExpectEveryPrefixFails(Nrrd(fields, Int16Bytes(true)));
}

TEST(NrrdPrefix, EveryTruncatedGzipFileFails) {
  std::vector<std::string> fields = kInt16Fields;
  fields.push_back("encoding: gzip");
  ExpectEveryPrefixFails(Nrrd(fields, Gzip(Int16Bytes(true))));
}

}  // namespace
}  // namespace ariso
