#include "ariso/base/scalar_type.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <utility>

#include "absl/strings/str_cat.h"

namespace ariso {

size_t ScalarSize(ScalarType type) {
  switch (type) {
    case ScalarType::kUint8:
    case ScalarType::kInt8: return 1;
    case ScalarType::kUint16:
    case ScalarType::kInt16: return 2;
    case ScalarType::kUint32:
    case ScalarType::kInt32:
    case ScalarType::kFloat32: return 4;
    case ScalarType::kFloat64: return 8;
  }
  return 0;
}

std::string_view ScalarName(ScalarType type) {
  switch (type) {
    case ScalarType::kUint8: return "uint8";
    case ScalarType::kInt8: return "int8";
    case ScalarType::kUint16: return "uint16";
    case ScalarType::kInt16: return "int16";
    case ScalarType::kUint32: return "uint32";
    case ScalarType::kInt32: return "int32";
    case ScalarType::kFloat32: return "float32";
    case ScalarType::kFloat64: return "float64";
  }
  return "?";
}

absl::StatusOr<ScalarType> ParseScalarType(std::string_view name) {
  // Spellings from the NRRD format specification, plus our canonical names.
  static const std::array<std::pair<std::string_view, ScalarType>, 32> kNames = {{
      {"uint8", ScalarType::kUint8},
      {"uchar", ScalarType::kUint8},
      {"unsigned char", ScalarType::kUint8},
      {"uint8_t", ScalarType::kUint8},
      {"int8", ScalarType::kInt8},
      {"signed char", ScalarType::kInt8},
      {"int8_t", ScalarType::kInt8},
      {"uint16", ScalarType::kUint16},
      {"ushort", ScalarType::kUint16},
      {"unsigned short", ScalarType::kUint16},
      {"unsigned short int", ScalarType::kUint16},
      {"uint16_t", ScalarType::kUint16},
      {"int16", ScalarType::kInt16},
      {"short", ScalarType::kInt16},
      {"short int", ScalarType::kInt16},
      {"signed short", ScalarType::kInt16},
      {"signed short int", ScalarType::kInt16},
      {"int16_t", ScalarType::kInt16},
      {"uint32", ScalarType::kUint32},
      {"uint", ScalarType::kUint32},
      {"unsigned int", ScalarType::kUint32},
      {"uint32_t", ScalarType::kUint32},
      {"int32", ScalarType::kInt32},
      {"int", ScalarType::kInt32},
      {"signed int", ScalarType::kInt32},
      {"int32_t", ScalarType::kInt32},
      {"float32", ScalarType::kFloat32},
      {"float", ScalarType::kFloat32},
      {"float64", ScalarType::kFloat64},
      {"double", ScalarType::kFloat64},
      {"f32", ScalarType::kFloat32},
      {"f64", ScalarType::kFloat64},
  }};
  std::string lower(name);
  std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return std::tolower(c); });
  for (const auto& [n, t] : kNames) {
    if (lower == n) return t;
  }
  return absl::InvalidArgumentError(
      absl::StrCat("unsupported sample type '", std::string(name),
                   "' (supported: uint8, int8, uint16, int16, uint32, int32, float32, float64)"));
}

}  // namespace ariso
