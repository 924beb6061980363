#include "ariso/volumes/raw.h"

#include <algorithm>

#include "absl/strings/str_cat.h"
#include "ariso/base/status_macros.h"

namespace ariso {

namespace io_internal {

absl::StatusOr<int64_t> CheckRawFormat(const std::string& path, const RawFormat& format, int64_t max_bytes) {
  if (format.dims.size() != 3 && format.dims.size() != 4) {
    return absl::InvalidArgumentError(
        absl::StrCat(path, ": raw format needs 3 or 4 dims (x y z [t]), got ", format.dims.size()));
  }
  if (!format.spacing.empty() && format.spacing.size() != format.dims.size()) {
    return absl::InvalidArgumentError(
        absl::StrCat(path, ": raw format has ", format.dims.size(), " dims but ", format.spacing.size(), " spacings"));
  }
  if (format.header_bytes < 0) {
    return absl::InvalidArgumentError(
        absl::StrCat(path, ": header_bytes is ", format.header_bytes, "; it must be >= 0"));
  }
  auto bytes = CheckedSampleBytes(format.dims, format.type, max_bytes);
  if (!bytes.ok()) return WithPath(path, bytes.status());
  return bytes;
}

absl::Status CheckRawFileSize(const std::string& path, const RawFormat& format, int64_t bytes, int64_t file_size) {
  const int64_t after_header = file_size - format.header_bytes;
  if (after_header < bytes) {
    return absl::DataLossError(absl::StrCat(
        path, ": truncated: expected ", bytes, " bytes of samples, got ", std::max<int64_t>(0, after_header),
        format.header_bytes > 0 ? absl::StrCat(" after a header of ", format.header_bytes, " bytes") : ""));
  }
  if (after_header > bytes) {
    const int64_t extra = after_header - bytes;
    return absl::InvalidArgumentError(
        absl::StrCat(path, ": the file has ", extra, " extra bytes: ", file_size, " bytes, but a header of ",
                     format.header_bytes, " bytes and ", bytes,
                     " bytes of samples were expected; check dims and type, or if the file starts with a "
                     "header set header_bytes = ",
                     format.header_bytes + extra));
  }
  return absl::OkStatus();
}

}  // namespace io_internal

absl::StatusOr<Volume> ReadRaw(const std::string& path, const RawFormat& format, const ReadOptions& options) {
  ARISO_ASSIGN_OR_RETURN(const int64_t bytes, io_internal::CheckRawFormat(path, format, options.max_bytes));
  ARISO_ASSIGN_OR_RETURN(io_internal::InputFile file, io_internal::InputFile::Open(path));
  ARISO_RETURN_IF_ERROR(io_internal::CheckRawFileSize(path, format, bytes, file.size()));
  io_internal::SampleBuffer buffer(format.type, bytes);
  io_internal::ReadProgress progress(options.monitor, bytes);
  ARISO_RETURN_IF_ERROR(file.Seek(format.header_bytes));
  ARISO_RETURN_IF_ERROR(io_internal::ReadSampleBytes(file, bytes, buffer, progress));
  buffer.FromByteOrder(format.big_endian);
  auto volume = io_internal::MakeVolume(format.dims, buffer.Take(), format.spacing, {});
  if (!volume.ok()) return io_internal::WithPath(path, volume.status());
  return volume;
}

}  // namespace ariso
