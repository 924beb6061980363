#include "ariso/volumes/exr_volume.h"

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <tuple>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "absl/strings/str_cat.h"
#include "io_test_util.h"
#include "test_util.h"

namespace ariso {
namespace {

using ::ariso::testing::DimsOf;
using ::ariso::testing::ExpectError;
using ::ariso::testing::ExpectVolume;
using ::ariso::testing::OriginOf;
using ::ariso::testing::SamplesOf;
using ::ariso::testing::SpacingOf;
using ::ariso::testing::TempDir;
using ::ariso::testing::WriteFile;
using ::ariso::testing::WriteTemp;

// --- A minimal OpenEXR encoder (uncompressed FLOAT scanlines), written from
// the file format description so the reader is tested against bytes the
// library did not produce.

struct PlainPart {
  int nx = 1, ny = 1;
  int x0 = 0, y0 = 0;  // data window origin
  std::vector<std::string> channels = {"Y"};
  std::vector<float> values;  // nx * ny, the same for every channel
  std::vector<std::pair<std::string, std::string>> string_attributes;
};

void Put32(std::string& out, uint32_t v) {
  for (int b = 0; b < 4; ++b) out.push_back(static_cast<char>((v >> (8 * b)) & 0xff));
}
void Put64(std::string& out, uint64_t v) {
  for (int b = 0; b < 8; ++b) out.push_back(static_cast<char>((v >> (8 * b)) & 0xff));
}
void PutAttribute(std::string& out, const std::string& name, const std::string& type, const std::string& value) {
  out += name + '\0' + type + '\0';
  Put32(out, static_cast<uint32_t>(value.size()));
  out += value;
}
std::string Ints(std::initializer_list<int32_t> values) {
  std::string s;
  for (int32_t v : values) Put32(s, static_cast<uint32_t>(v));
  return s;
}
std::string Float(float f) { return Ints({std::bit_cast<int32_t>(f)}); }

std::string PlainExr(const std::vector<PlainPart>& parts) {
  const bool multipart = parts.size() > 1;
  std::string out = "\x76\x2f\x31\x01";
  Put32(out, multipart ? 2 | 0x1000 : 2);
  for (const PlainPart& p : parts) {
    std::string chlist;
    for (const std::string& c : p.channels) chlist += c + '\0' + Ints({2}) + std::string(4, '\0') + Ints({1, 1});
    chlist.push_back('\0');
    PutAttribute(out, "channels", "chlist", chlist);
    PutAttribute(out, "compression", "compression", std::string(1, '\0'));
    PutAttribute(out, "dataWindow", "box2i", Ints({p.x0, p.y0, p.x0 + p.nx - 1, p.y0 + p.ny - 1}));
    // Parts of one file must share their display window.
    const PlainPart& q = parts[0];
    PutAttribute(out, "displayWindow", "box2i", Ints({q.x0, q.y0, q.x0 + q.nx - 1, q.y0 + q.ny - 1}));
    PutAttribute(out, "lineOrder", "lineOrder", std::string(1, '\0'));
    PutAttribute(out, "pixelAspectRatio", "float", Float(1));
    PutAttribute(out, "screenWindowCenter", "v2f", Float(0) + Float(0));
    PutAttribute(out, "screenWindowWidth", "float", Float(1));
    for (const auto& [name, value] : p.string_attributes) PutAttribute(out, name, "string", value);
    if (multipart) {
      PutAttribute(out, "name", "string", absl::StrCat("part", &p - parts.data()));
      PutAttribute(out, "type", "string", "scanlineimage");
      PutAttribute(out, "chunkCount", "int", Ints({p.ny}));
    }
    out.push_back('\0');
  }
  if (multipart) out.push_back('\0');
  // Offset tables, then the chunks (one scanline each).
  size_t position = out.size();
  for (const PlainPart& p : parts) position += 8 * static_cast<size_t>(p.ny);
  std::string chunks;
  for (size_t i = 0; i < parts.size(); ++i) {
    const PlainPart& p = parts[i];
    for (int y = 0; y < p.ny; ++y) {
      Put64(out, position + chunks.size());
      if (multipart) Put32(chunks, static_cast<uint32_t>(i));
      Put32(chunks, static_cast<uint32_t>(p.y0 + y));
      Put32(chunks, static_cast<uint32_t>(4 * p.nx * p.channels.size()));
      for (size_t c = 0; c < p.channels.size(); ++c) {
        for (int x = 0; x < p.nx; ++x) chunks += Float(p.values[static_cast<size_t>(y * p.nx + x)]);
      }
    }
  }
  return out + chunks;
}

PlainPart Part(int nx, int ny, float first) {
  PlainPart p;
  p.nx = nx;
  p.ny = ny;
  for (int i = 0; i < nx * ny; ++i) p.values.push_back(first + 0.5f * static_cast<float>(i));
  return p;
}

std::vector<float> Concat(const std::vector<PlainPart>& parts) {
  std::vector<float> all;
  for (const PlainPart& p : parts) all.insert(all.end(), p.values.begin(), p.values.end());
  return all;
}

// --- Round trips through our writer.

using RoundTripParam = std::tuple<bool, int, ScalarType>;  // half, dimension, source type

class ExrRoundTrip : public ::testing::TestWithParam<RoundTripParam> {};

TEST_P(ExrRoundTrip, PreservesSamplesAndGeometry) {
  const auto [half, dim, type] = GetParam();
  const std::vector<int64_t> dims = dim == 3 ? std::vector<int64_t>{5, 3, 4} : std::vector<int64_t>{5, 3, 2, 3};
  size_t n = 1;
  for (int64_t d : dims) n *= static_cast<size_t>(d);
  // Values exactly representable as half: multiples of 0.5 in [-64, 64).
  std::vector<float> expected(n);
  for (size_t i = 0; i < n; ++i) expected[i] = static_cast<float>(static_cast<int>(i % 256) - 128) * 0.5f;
  Samples source;
  if (type == ScalarType::kInt16) {
    std::vector<int16_t> ints(n);
    for (size_t i = 0; i < n; ++i) {
      ints[i] = static_cast<int16_t>(static_cast<int>(i * 7 % 300) - 150);
      expected[i] = static_cast<float>(ints[i]);
    }
    source = ints;
  } else {
    source = expected;
  }
  Volume volume;
  if (dim == 3) {
    auto g = MakeGrid<3>({5, 3, 4}, source, {0.5, 2, 1.25}, {-3, 4.5, 1e-3});
    ASSERT_OK(g);
    volume = *std::move(g);
  } else {
    auto g = MakeGrid<4>({5, 3, 2, 3}, source, {0.5, 2, 1.25, 0.1}, {-3, 4.5, 1e-3, 7});
    ASSERT_OK(g);
    volume = *std::move(g);
  }
  const std::string path = TempDir() + "/v.exr";
  ASSERT_OK(WriteExrVolume(volume, path, half));
  const auto read = ReadExrVolume(path);
  ExpectVolume(read, dims, Samples(expected));
  ASSERT_OK(read);
  EXPECT_EQ(SpacingOf(*read), SpacingOf(volume));
  EXPECT_EQ(OriginOf(*read), OriginOf(volume));
}

std::string RoundTripName(const ::testing::TestParamInfo<RoundTripParam>& info) {
  const auto [half, dim, type] = info.param;
  return absl::StrCat(half ? "half_" : "float_", dim, "d_from_", std::string(ScalarName(type)));
}

INSTANTIATE_TEST_SUITE_P(Exr, ExrRoundTrip,
                         ::testing::Combine(::testing::Bool(), ::testing::Values(3, 4),
                                            ::testing::Values(ScalarType::kFloat32, ScalarType::kInt16)),
                         RoundTripName);

TEST(ExrWrite, FloatKeepsFullPrecision) {
  std::vector<float> values = {1.0f / 3.0f, -1e30f, 1e-30f, 123456.789f, 0, 0, 0, 0};
  auto g = MakeGrid<3>({2, 2, 2}, values);
  ASSERT_OK(g);
  const std::string path = TempDir() + "/v.exr";
  ASSERT_OK(WriteExrVolume(*g, path));
  ExpectVolume(ReadExrVolume(path), {2, 2, 2}, Samples(values));
}

TEST(ExrWrite, UnwritablePath) {
  auto g = MakeGrid<3>({1, 1, 1}, std::vector<float>{1});
  ASSERT_OK(g);
  ExpectError(WriteExrVolume(*g, "/nonexistent-folder/v.exr"), absl::StatusCode::kNotFound, "nonexistent-folder");
}

// --- Plain EXR files without ariso attributes.

TEST(ExrPlain, SinglePartIsOneSlice) {
  PlainPart p = Part(4, 3, -2.0f);
  p.x0 = -7;  // a data window that does not start at 0
  p.y0 = 11;
  const auto v = ReadExrVolume(WriteTemp("p.exr", PlainExr({p})));
  ExpectVolume(v, {4, 3, 1}, Samples(p.values));
  ASSERT_OK(v);
  EXPECT_EQ(SpacingOf(*v), (std::vector<double>{1, 1, 1}));
}

TEST(ExrPlain, MultiPartIsOneSlicePerPart) {
  const std::vector<PlainPart> parts = {Part(3, 2, 0), Part(3, 2, 100), Part(3, 2, -100)};
  ExpectVolume(ReadExrVolume(WriteTemp("p.exr", PlainExr(parts))), {3, 2, 3}, Samples(Concat(parts)));
}

TEST(ExrPlain, AnyChannelNameAndHandWrittenAttributes) {
  std::vector<PlainPart> parts = {Part(2, 2, 0), Part(2, 2, 4), Part(2, 2, 8), Part(2, 2, 12)};
  for (PlainPart& p : parts) p.channels = {"density"};
  parts[0].string_attributes = {{"ariso.dims", "2 2 2 2"}, {"ariso.spacing", "1.5 2 3 0.25"}};
  const auto v = ReadExrVolume(WriteTemp("p.exr", PlainExr(parts)));
  ExpectVolume(v, {2, 2, 2, 2}, Samples(Concat(parts)));
  ASSERT_OK(v);
  EXPECT_EQ(SpacingOf(*v), (std::vector<double>{1.5, 2, 3, 0.25}));
  EXPECT_EQ(OriginOf(*v), (std::vector<double>{0, 0, 0, 0}));
}

// --- Files that are not volumes, or are damaged.

TEST(ExrBad, SeveralChannels) {
  PlainPart p = Part(2, 2, 0);
  p.channels = {"B", "G", "R"};
  ExpectError(ReadExrVolume(WriteTemp("p.exr", PlainExr({p}))).status(), absl::StatusCode::kInvalidArgument,
              "part 0 has 3 channels (B, G, R)");
}

TEST(ExrBad, PartsOfDifferentSizes) {
  ExpectError(ReadExrVolume(WriteTemp("p.exr", PlainExr({Part(3, 2, 0), Part(2, 3, 0)}))).status(),
              absl::StatusCode::kInvalidArgument, "part 1 is 2x3 but the slices are 3x2");
}

TEST(ExrBad, DimsDisagreeWithParts) {
  PlainPart p = Part(2, 2, 0);
  p.string_attributes = {{"ariso.dims", "2 2 5"}};
  ExpectError(ReadExrVolume(WriteTemp("p.exr", PlainExr({p}))).status(), absl::StatusCode::kInvalidArgument,
              "needs 5 parts");
  p.string_attributes = {{"ariso.dims", "2 2 one"}};
  ExpectError(ReadExrVolume(WriteTemp("p.exr", PlainExr({p}))).status(), absl::StatusCode::kInvalidArgument,
              "non-number");
  p.string_attributes = {{"ariso.dims", "2 2 1"}, {"ariso.origin", "1 2"}};
  ExpectError(ReadExrVolume(WriteTemp("p.exr", PlainExr({p}))).status(), absl::StatusCode::kInvalidArgument,
              "ariso.origin has 2 numbers for 3 axes");
}

TEST(ExrBad, MaxBytes) {
  ReadOptions options;
  options.max_bytes = 15;
  ExpectError(ReadExrVolume(WriteTemp("p.exr", PlainExr({Part(2, 2, 0)})), options).status(),
              absl::StatusCode::kInvalidArgument, "more than the limit of 15 bytes");
}

TEST(ExrBad, NotAnExrFile) {
  ExpectError(ReadExrVolume(WriteTemp("p.exr", "NRRD0004\n")).status(), absl::StatusCode::kInvalidArgument,
              "not an OpenEXR file");
  ExpectError(ReadExrVolume(WriteTemp("p.exr", "")).status(), absl::StatusCode::kInvalidArgument,
              "not an OpenEXR file");
  ExpectError(ReadExrVolume(TempDir() + "/none.exr").status(), absl::StatusCode::kNotFound, "none.exr");
}

TEST(ExrBad, GarbageAfterMagic) {
  ExpectError(ReadExrVolume(WriteTemp("p.exr", std::string("\x76\x2f\x31\x01", 4) + std::string(200, '\x5a'))).status(),
              absl::StatusCode::kDataLoss, "corrupt or unreadable OpenEXR file");
}

std::string SmallWrittenExr() {
  auto g = MakeGrid<3>({6, 5, 3}, std::vector<float>(90, 2.5f));
  EXPECT_OK(g);
  const std::string path = TempDir() + "/small.exr";
  EXPECT_OK(WriteExrVolume(*g, path));
  return testing::ReadFile(path);
}

TEST(ExrBad, CorruptChunks) {
  std::string bytes = SmallWrittenExr();
  // Overwrite the last chunks (compressed pixel data) with garbage.
  for (size_t i = bytes.size() - 40; i < bytes.size(); ++i) bytes[i] = static_cast<char>(i * 77);
  const absl::Status status = ReadExrVolume(WriteTemp("c.exr", bytes)).status();
  EXPECT_FALSE(status.ok());
  EXPECT_EQ(status.code(), absl::StatusCode::kDataLoss) << status;
}

// OpenEXR reads most attribute types by their own layout, not by the size
// the file gives (a fuzzed channel list one byte short made it read on and
// allocate 1.7 GB): a size other than the type's is refused before OpenEXR
// reads the file.
TEST(ExrBad, AnAttributeSizeOtherThanItsTypesIsRefused) {
  const std::string good = SmallWrittenExr();
  for (const auto& [name, type] : std::vector<std::pair<std::string, std::string>>{
           {"channels", "chlist"}, {"dataWindow", "box2i"}, {"compression", "compression"}, {"chunkCount", "int"}}) {
    const std::string attribute = name + '\0' + type + '\0';
    const size_t at = good.find(attribute) + attribute.size();
    ASSERT_NE(at, std::string::npos + attribute.size()) << name;
    for (const int change : {-1, 1}) {
      std::string bytes = good;
      int32_t size = 0;
      std::memcpy(&size, bytes.data() + at, 4);
      size += change;
      std::memcpy(bytes.data() + at, &size, 4);
      ExpectError(ReadExrVolume(WriteTemp("s.exr", bytes)).status(), absl::StatusCode::kInvalidArgument,
                  absl::StrCat("of type ", type, " is not the ", size, " bytes its size says"));
    }
  }
}

// OpenEXR 3.1 releases disagree on how many bytes an idmanifest takes (a
// fuzzed one made OpenEXR read its next attribute's size from a string and
// allocate 540 MB).
TEST(ExrBad, AnIdManifestIsRefused) {
  std::string bytes = SmallWrittenExr();
  const std::string dims = std::string("ariso.dims") + '\0' + "string";
  const size_t at = bytes.find(dims);
  ASSERT_NE(at, std::string::npos);
  bytes.replace(at, dims.size(), std::string("ariso.dims") + '\0' + "idmanifest");
  ExpectError(ReadExrVolume(WriteTemp("m.exr", bytes)).status(), absl::StatusCode::kInvalidArgument,
              "'ariso.dims' of type idmanifest is not supported");
}

void ExpectEveryPrefixFails(const std::string& bytes) {
  const std::string dir = TempDir();
  ASSERT_OK(ReadExrVolume(WriteTemp("full.exr", bytes)));
  for (size_t n = 0; n < bytes.size(); ++n) {
    const std::string path = dir + absl::StrCat("/prefix", n, ".exr");
    WriteFile(path, bytes.substr(0, n));
    EXPECT_FALSE(ReadExrVolume(path).ok()) << "prefix of " << n << " of " << bytes.size() << " bytes was accepted";
  }
}

TEST(ExrBad, EveryTruncatedPrefixOfAWrittenFileFails) { ExpectEveryPrefixFails(SmallWrittenExr()); }

TEST(ExrBad, EveryTruncatedPrefixOfAnUncompressedFileFails) {
  ExpectEveryPrefixFails(PlainExr({Part(3, 1, 0), Part(3, 1, 1)}));
  ExpectEveryPrefixFails(PlainExr({Part(4, 1, 0)}));
}

}  // namespace
}  // namespace ariso
