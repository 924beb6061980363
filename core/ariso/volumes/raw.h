// Headerless ("raw") volumes: samples only, x fastest, described by the
// caller.
//
// The file must hold exactly header_bytes + prod(dims) * ScalarSize(type)
// bytes. A shorter file is DataLoss ("truncated: expected N bytes of
// samples, got M"); a longer one is InvalidArgument telling how many bytes
// are extra (often a header: set header_bytes). dims has 3 (x, y, z) or 4
// (x, y, z, t) entries; spacing is empty (unit) or has one entry per axis.
//
//   RawFormat format{.dims = {128, 96, 114}, .type = ScalarType::kUint16};
//   ARISO_ASSIGN_OR_RETURN(Volume v, ReadRaw("walnut.raw", format));
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "ariso/base/grid.h"
#include "ariso/base/scalar_type.h"
#include "ariso/volumes/io_common.h"

namespace ariso {

struct RawFormat {
  std::vector<int64_t> dims;
  ScalarType type = ScalarType::kUint8;
  bool big_endian = false;
  int64_t header_bytes = 0;     // bytes to skip before the samples
  std::vector<double> spacing;  // empty: unit spacing
};

absl::StatusOr<Volume> ReadRaw(const std::string& path, const RawFormat& format, const ReadOptions& options = {});

namespace io_internal {

// ReadRaw's checks, for the mapped source (volume_source.h) too. The bytes of
// the samples `format` describes, once it is checked (dims, spacing,
// header_bytes, sizes against `max_bytes`); errors name `path`.
absl::StatusOr<int64_t> CheckRawFormat(const std::string& path, const RawFormat& format, int64_t max_bytes);
// DataLoss when a file of `file_size` bytes is too short for the header and
// `bytes` of samples, InvalidArgument (with the header_bytes that would fit)
// when it is longer.
absl::Status CheckRawFileSize(const std::string& path, const RawFormat& format, int64_t bytes, int64_t file_size);

}  // namespace io_internal

}  // namespace ariso
