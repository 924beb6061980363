// The sample types a volume may store, in their native width.
//
//   ARISO_ASSIGN_OR_RETURN(ScalarType t, ParseScalarType("unsigned short"));
//   size_t bytes = ScalarSize(t);  // 2
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "absl/status/statusor.h"

namespace ariso {

enum class ScalarType : uint8_t {
  kUint8,
  kInt8,
  kUint16,
  kInt16,
  kUint32,
  kInt32,
  kFloat32,
  kFloat64,
};

// Bytes per sample.
size_t ScalarSize(ScalarType type);

// Canonical lower-case name: "uint8", "int8", ..., "float32", "float64".
std::string_view ScalarName(ScalarType type);

// Accepts the canonical names and the NRRD spellings ("uchar", "unsigned
// short", "int16_t", "float", "double", ...). Unknown or unsupported names
// (int64, block, ...) give InvalidArgument naming the type.
absl::StatusOr<ScalarType> ParseScalarType(std::string_view name);

// The ScalarType of a C++ sample type.
template <class T>
constexpr ScalarType ScalarTypeOf();
template <>
constexpr ScalarType ScalarTypeOf<uint8_t>() {
  return ScalarType::kUint8;
}
template <>
constexpr ScalarType ScalarTypeOf<int8_t>() {
  return ScalarType::kInt8;
}
template <>
constexpr ScalarType ScalarTypeOf<uint16_t>() {
  return ScalarType::kUint16;
}
template <>
constexpr ScalarType ScalarTypeOf<int16_t>() {
  return ScalarType::kInt16;
}
template <>
constexpr ScalarType ScalarTypeOf<uint32_t>() {
  return ScalarType::kUint32;
}
template <>
constexpr ScalarType ScalarTypeOf<int32_t>() {
  return ScalarType::kInt32;
}
template <>
constexpr ScalarType ScalarTypeOf<float>() {
  return ScalarType::kFloat32;
}
template <>
constexpr ScalarType ScalarTypeOf<double>() {
  return ScalarType::kFloat64;
}

}  // namespace ariso
