// Helpers for the volume I/O tests: sample patterns, file bytes built
// independently of the library's writers (byte order by shifting, gzip by
// zlib directly) so readers are checked against bytes they did not make,
// volume accessors and expectations, and a monitor that records progress.
//
//   std::vector<int16_t> v = ariso::testing::Pattern<int16_t>(24);
//   std::string bytes = ariso::testing::EncodeSamples(v, /*big_endian=*/true);
//   std::string gz = ariso::testing::Gzip(bytes);
#pragma once

#include <zlib.h>

#include <bit>
#include <cstdint>
#include <limits>
#include <mutex>
#include <ostream>
#include <string>
#include <string_view>
#include <type_traits>
#include <variant>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "ariso/base/grid.h"
#include "ariso/base/monitor.h"
#include "ariso/base/scalar_type.h"
#include "test_util.h"

namespace ariso {
// How test listings print a sample type (its name, not its byte).
inline void PrintTo(ScalarType type, std::ostream* out) { *out << ScalarName(type); }
}  // namespace ariso

namespace ariso::testing {

// `n` samples covering the type's extremes, zero, negatives (if signed) and
// fractions (if floating).
template <class T>
std::vector<T> Pattern(size_t n) {
  std::vector<T> v(n);
  for (size_t i = 0; i < n; ++i) {
    if constexpr (std::is_floating_point_v<T>) {
      v[i] = static_cast<T>((static_cast<double>(i) - 7.25) * 1.5e3 / 7.0);
    } else {
      v[i] = static_cast<T>(static_cast<int64_t>(i * 37 + 11) - (std::is_signed_v<T> ? 100 : 0));
    }
  }
  if (n > 2) {
    v[0] = std::numeric_limits<T>::lowest();
    v[1] = std::numeric_limits<T>::max();
    v[2] = T(0);
  }
  return v;
}

// The samples as file bytes in the given byte order.
template <class T>
std::string EncodeSamples(const std::vector<T>& values, bool big_endian) {
  std::string out;
  for (T value : values) {
    using Bits = std::conditional_t<
        sizeof(T) == 1, uint8_t,
        std::conditional_t<sizeof(T) == 2, uint16_t, std::conditional_t<sizeof(T) == 4, uint32_t, uint64_t>>>;
    const uint64_t bits = std::bit_cast<Bits>(value);
    for (size_t b = 0; b < sizeof(T); ++b) {
      const size_t shift = 8 * (big_endian ? sizeof(T) - 1 - b : b);
      out.push_back(static_cast<char>((bits >> shift) & 0xff));
    }
  }
  return out;
}

// A gzip member holding `data`.
inline std::string Gzip(const std::string& data) {
  z_stream zs{};
  deflateInit2(&zs, 6, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY);
  std::string out(deflateBound(&zs, data.size()) + 32, '\0');
  zs.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(data.data()));
  zs.avail_in = static_cast<uInt>(data.size());
  zs.next_out = reinterpret_cast<Bytef*>(out.data());
  zs.avail_out = static_cast<uInt>(out.size());
  deflate(&zs, Z_FINISH);
  out.resize(zs.total_out);
  deflateEnd(&zs);
  return out;
}

// Pattern() samples of a run-time type.
inline Samples PatternSamples(ScalarType type, size_t n) {
  switch (type) {
    case ScalarType::kUint8: return Pattern<uint8_t>(n);
    case ScalarType::kInt8: return Pattern<int8_t>(n);
    case ScalarType::kUint16: return Pattern<uint16_t>(n);
    case ScalarType::kInt16: return Pattern<int16_t>(n);
    case ScalarType::kUint32: return Pattern<uint32_t>(n);
    case ScalarType::kInt32: return Pattern<int32_t>(n);
    case ScalarType::kFloat32: return Pattern<float>(n);
    case ScalarType::kFloat64: return Pattern<double>(n);
  }
  return Pattern<uint8_t>(n);
}

inline std::string EncodeSamples(const Samples& samples, bool big_endian) {
  return std::visit([&](const auto& v) { return EncodeSamples(v, big_endian); }, samples);
}

inline constexpr ScalarType kAllTypes[] = {ScalarType::kUint8,   ScalarType::kInt8,   ScalarType::kUint16,
                                           ScalarType::kInt16,   ScalarType::kUint32, ScalarType::kInt32,
                                           ScalarType::kFloat32, ScalarType::kFloat64};

// A file in a fresh folder holding `bytes`.
inline std::string WriteTemp(const std::string& name, const std::string& bytes) {
  const std::string path = TempDir() + "/" + name;
  WriteFile(path, bytes);
  return path;
}

inline std::vector<int64_t> DimsOf(const Volume& v) {
  return std::visit([](const auto& g) { return std::vector<int64_t>(g.dims.begin(), g.dims.end()); }, v);
}
inline std::vector<double> SpacingOf(const Volume& v) {
  return std::visit([](const auto& g) { return std::vector<double>(g.spacing.begin(), g.spacing.end()); }, v);
}
inline std::vector<double> OriginOf(const Volume& v) {
  return std::visit([](const auto& g) { return std::vector<double>(g.origin.begin(), g.origin.end()); }, v);
}
inline const Samples& SamplesOf(const Volume& v) {
  return std::visit([](const auto& g) -> const Samples& { return g.samples; }, v);
}

inline void ExpectVolume(const absl::StatusOr<Volume>& v, const std::vector<int64_t>& dims, const Samples& samples) {
  ASSERT_OK(v);
  EXPECT_EQ(VolumeDimension(*v), static_cast<int>(dims.size()));
  EXPECT_EQ(DimsOf(*v), dims);
  EXPECT_EQ(SamplesType(SamplesOf(*v)), SamplesType(samples));
  EXPECT_TRUE(SamplesOf(*v) == samples) << "samples differ";
}

inline void ExpectError(const absl::Status& status, absl::StatusCode code, const std::string& part) {
  EXPECT_EQ(status.code(), code) << status;
  EXPECT_THAT(std::string(status.message()), ::testing::HasSubstr(part)) << status;
}

// Records every Progress() call; Cancelled() answers `cancel`.
class RecordingMonitor : public Monitor {
 public:
  explicit RecordingMonitor(bool cancel = false) : cancel_(cancel) {}
  void Progress(std::string_view stage, double fraction) const override {
    std::lock_guard<std::mutex> lock(mu_);
    stages_.emplace_back(stage);
    fractions_.push_back(fraction);
  }
  bool Cancelled() const override { return cancel_; }
  std::vector<std::string> stages() const { return stages_; }
  std::vector<double> fractions() const { return fractions_; }

 private:
  bool cancel_;
  mutable std::mutex mu_;
  mutable std::vector<std::string> stages_;
  mutable std::vector<double> fractions_;
};

}  // namespace ariso::testing
