// Step 3 of reading Zarr (zarr.h): a box of an array from the chunks that
// overlap it. ReadZarr reads the box that is the whole array; a VolumeSource
// (volume_source.h) reads bricks. Either way each chunk is fetched from the
// store, decoded (zarr_codecs.h), byte-swapped to the host's order and copied
// into the box through its transpose, clipped to the box; a missing chunk
// (or shard, or empty inner chunk) leaves the fill value. For a sharded
// array only the shard index and the inner chunks the box overlaps are
// fetched (ranged Get), never a whole shard.
//
// Memory: the box's samples (prod(hi - lo) * sample size) plus one chunk at
// a time (its stored and decoded bytes; for a sharded array also the shard's
// index, 16 bytes per inner chunk of the shard). Nothing is kept between
// calls.
//
//   ARISO_RETURN_IF_ERROR(zarr_internal::CheckChunkLimits(meta, options.max_bytes));
//   ARISO_ASSIGN_OR_RETURN(Samples box, zarr_internal::ReadArrayBox(store, meta, lo, hi, monitor));
//
// For the Zarr reader's steps; not a stable API.
#pragma once

#include <cstdint>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "ariso/base/grid.h"
#include "ariso/base/monitor.h"
#include "ariso/volumes/zarr.h"
#include "ariso/volumes/zarr_metadata.h"

namespace ariso::zarr_internal {

inline constexpr int64_t kMaxChunkBytes = int64_t{1} << 30;
// Chunks may exceed ReadOptions::max_bytes up to this (a small array in one
// larger chunk is common).
inline constexpr int64_t kMinChunkLimitBytes = int64_t{64} << 20;
inline constexpr int64_t kMaxChunks = int64_t{1} << 26;
inline constexpr int64_t kMaxShardEntries = int64_t{1} << 20;
// A shard index entry (offset and size both) for an empty inner chunk.
inline constexpr uint64_t kEmptyEntry = ~uint64_t{0};

// Refuses, before anything is read, chunks (inner chunks when sharded) above
// min(1 GiB, max(max_bytes, 64 MiB)) decoded, more than 2^26 chunks (or inner
// chunks), and shard indexes of more than 2^20 entries. InvalidArgument
// naming the array.
absl::Status CheckChunkLimits(const ArrayMeta& meta, int64_t max_bytes);

// The samples of the array's box [lo, hi) (per array axis, 0 <= lo < hi <=
// shape; the caller checks it and its byte size), C order over hi - lo, in
// the host's byte order. Progress("read", fraction) once per chunk (inner
// chunk when sharded) the box overlaps; `monitor` may cancel between chunks.
// Errors: the store's, and InvalidArgument naming the array and the chunk's
// key for chunk data that is truncated, corrupt or of the wrong size.
// Thread-safe when the store is.
absl::StatusOr<Samples> ReadArrayBox(ZarrStore& store, const ArrayMeta& meta, const std::vector<int64_t>& lo,
                                     const std::vector<int64_t>& hi, const Monitor* monitor);

// Advances `idx` over a grid of `counts` in C order; false after the last.
bool Next(std::vector<int64_t>& idx, const std::vector<int64_t>& counts);
int64_t ElementCount(const std::vector<int64_t>& shape);
// Number of chunks of `chunk` covering `shape` (per axis in `counts`), or -1
// above kMaxChunks.
int64_t ChunkCount(const std::vector<int64_t>& shape, const std::vector<int64_t>& chunk, std::vector<int64_t>* counts);

}  // namespace ariso::zarr_internal
