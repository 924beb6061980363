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

}  // namespace ariso
