#include "ariso/volumes/file_bytes.h"

#include "ariso/base/status_macros.h"
#include "ariso/volumes/io_common.h"

namespace ariso {

absl::StatusOr<std::string> ReadFileBytes(const std::string& path) {
  ARISO_ASSIGN_OR_RETURN(io_internal::InputFile file, io_internal::InputFile::Open(path));
  std::string bytes(static_cast<size_t>(file.size()), '\0');
  ARISO_ASSIGN_OR_RETURN(const int64_t got, file.Read(bytes.data(), file.size()));
  bytes.resize(static_cast<size_t>(got));
  return bytes;
}

absl::Status WriteFileBytes(const std::string& path, std::string_view bytes) {
  ARISO_ASSIGN_OR_RETURN(io_internal::OutputFile file, io_internal::OutputFile::Open(path));
  ARISO_RETURN_IF_ERROR(file.Write(bytes.data(), bytes.size()));
  return file.Close();
}

}  // namespace ariso
