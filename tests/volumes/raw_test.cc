#include "ariso/volumes/raw.h"

#include <tuple>

#include <gtest/gtest.h>

#include "absl/strings/str_cat.h"
#include "io_test_util.h"
#include "test_util.h"

namespace ariso {
namespace {

using ::ariso::testing::EncodeSamples;
using ::ariso::testing::ExpectError;
using ::ariso::testing::ExpectVolume;
using ::ariso::testing::PatternSamples;
using ::ariso::testing::SpacingOf;
using ::ariso::testing::WriteTemp;

using RawParam = std::tuple<ScalarType, bool, int, int64_t>;  // type, big endian, dimension, header bytes

class RawMatrix : public ::testing::TestWithParam<RawParam> {};

TEST_P(RawMatrix, ReadsHandWrittenFile) {
  const auto [type, big, dim, header_bytes] = GetParam();
  RawFormat format;
  format.dims = dim == 3 ? std::vector<int64_t>{3, 4, 5} : std::vector<int64_t>{3, 4, 2, 3};
  format.type = type;
  format.big_endian = big;
  format.header_bytes = header_bytes;
  format.spacing.assign(format.dims.size(), 0.75);
  const Samples samples = PatternSamples(type, dim == 3 ? 60 : 72);
  const std::string path =
      WriteTemp("v.raw", std::string(static_cast<size_t>(header_bytes), 'H') + EncodeSamples(samples, big));
  const auto v = ReadRaw(path, format);
  ExpectVolume(v, format.dims, samples);
  if (v.ok()) {
    EXPECT_EQ(SpacingOf(*v), format.spacing);
  }
}

std::string RawName(const ::testing::TestParamInfo<RawParam>& info) {
  const auto [type, big, dim, header] = info.param;
  return absl::StrCat(std::string(ScalarName(type)), big ? "_big_" : "_little_", dim, "d_header", header);
}

INSTANTIATE_TEST_SUITE_P(Raw, RawMatrix,
                         ::testing::Combine(::testing::ValuesIn(testing::kAllTypes), ::testing::Bool(),
                                            ::testing::Values(3, 4), ::testing::Values(0, 13)),
                         RawName);

RawFormat Int16Format() {
  RawFormat f;
  f.dims = {3, 4, 5};
  f.type = ScalarType::kInt16;
  return f;
}

TEST(RawRead, DefaultsToUnitSpacing) {
  const Samples samples = PatternSamples(ScalarType::kInt16, 60);
  const auto v = ReadRaw(WriteTemp("v.raw", EncodeSamples(samples, false)), Int16Format());
  ExpectVolume(v, {3, 4, 5}, samples);
  ASSERT_OK(v);
  EXPECT_EQ(SpacingOf(*v), (std::vector<double>{1, 1, 1}));
}

TEST(RawRead, TruncatedFile) {
  ExpectError(ReadRaw(WriteTemp("v.raw", std::string(50, 'x')), Int16Format()).status(), absl::StatusCode::kDataLoss,
              "truncated: expected 120 bytes of samples, got 50");
}

TEST(RawRead, HeaderLargerThanFile) {
  RawFormat f = Int16Format();
  f.header_bytes = 1000;
  ExpectError(ReadRaw(WriteTemp("v.raw", std::string(120, 'x')), f).status(), absl::StatusCode::kDataLoss,
              "truncated: expected 120 bytes of samples, got 0 after a header of 1000 bytes");
}

TEST(RawRead, ExtraBytesSuggestHeaderBytes) {
  ExpectError(ReadRaw(WriteTemp("v.raw", std::string(136, 'x')), Int16Format()).status(),
              absl::StatusCode::kInvalidArgument, "has 16 extra bytes");
  ExpectError(ReadRaw(WriteTemp("v.raw", std::string(136, 'x')), Int16Format()).status(),
              absl::StatusCode::kInvalidArgument, "set header_bytes = 16");
}

TEST(RawRead, BadFormats) {
  const std::string path = WriteTemp("v.raw", std::string(120, 'x'));
  RawFormat f = Int16Format();
  f.dims = {3, 40};
  ExpectError(ReadRaw(path, f).status(), absl::StatusCode::kInvalidArgument, "needs 3 or 4 dims");
  f = Int16Format();
  f.dims = {3, -4, 5};
  ExpectError(ReadRaw(path, f).status(), absl::StatusCode::kInvalidArgument, "size of axis 1 is -4");
  f = Int16Format();
  f.spacing = {1, 2};
  ExpectError(ReadRaw(path, f).status(), absl::StatusCode::kInvalidArgument, "3 dims but 2 spacings");
  f = Int16Format();
  f.header_bytes = -1;
  ExpectError(ReadRaw(path, f).status(), absl::StatusCode::kInvalidArgument, "header_bytes is -1");
}

TEST(RawRead, MaxBytesCheckedBeforeOpening) {
  RawFormat f = Int16Format();
  f.dims = {100000, 100000, 100000};
  ExpectError(ReadRaw(WriteTemp("v.raw", "tiny"), f).status(), absl::StatusCode::kInvalidArgument,
              "more than the limit");
}

TEST(RawRead, MissingFile) {
  ExpectError(ReadRaw(testing::TempDir() + "/none.raw", Int16Format()).status(), absl::StatusCode::kNotFound,
              "none.raw");
}

TEST(RawRead, Cancels) {
  testing::RecordingMonitor monitor(/*cancel=*/true);
  ReadOptions options;
  options.monitor = &monitor;
  EXPECT_EQ(ReadRaw(WriteTemp("v.raw", std::string(120, 'x')), Int16Format(), options).status().code(),
            absl::StatusCode::kCancelled);
}

}  // namespace
}  // namespace ariso
