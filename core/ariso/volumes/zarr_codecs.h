// Step 2 of reading Zarr (zarr.h): one chunk's stored bytes to its decoded
// bytes, through the bytes-to-bytes codecs of its metadata (blosc, zstd,
// gzip, crc32c), undone in reverse order. Safe for untrusted input: every
// size is checked, and a zstd or gzip stream's output starts small and grows
// as its data really decode (doubling, up to the expected size plus one
// byte to see an overlong stream), so a chunk that lies about its size
// costs what it decodes to.
//
// Memory: the stored bytes plus the decoded bytes of one chunk (and, between
// two codecs, the output of each).
//
//   ARISO_ASSIGN_OR_RETURN(std::string raw, zarr_internal::DecodeBytes(std::move(stored), codecs.bytes, bytes));
//
// For the Zarr reader's steps; not a stable API.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "ariso/volumes/zarr_metadata.h"

namespace ariso::zarr_internal {

// Undoes `codecs` (in encoding order) on `data`; the result must be `decoded`
// bytes. Errors are InvalidArgument (ResourceExhausted when a codec cannot
// get memory) with a message that names no chunk: the caller adds it.
absl::StatusOr<std::string> DecodeBytes(std::string data, const std::vector<BytesCodec>& codecs, int64_t decoded);

// `data` without its last 4 bytes, which must be the crc32c (little endian)
// of the rest.
absl::StatusOr<std::string> CheckCrc(std::string data);

}  // namespace ariso::zarr_internal
