// Whole files as bytes, with errors that name the path and the OS error:
// for the codecs' file forms, and for the token, certificate and catalog
// files of the server and the clients.
//
//   ARISO_ASSIGN_OR_RETURN(std::string token, ReadFileBytes("/etc/ariso/token"));
#pragma once

#include <string>
#include <string_view>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

namespace ariso {

// The whole file.
absl::StatusOr<std::string> ReadFileBytes(const std::string& path);
// Writes `bytes` to `path`, replacing it.
absl::Status WriteFileBytes(const std::string& path, std::string_view bytes);

}  // namespace ariso
