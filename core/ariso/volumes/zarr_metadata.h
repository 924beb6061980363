// Step 1 of reading Zarr (zarr.h): the metadata. Finds the array a path
// names (a plain Zarr v2/v3 array, or the level of an OME-Zarr group),
// parses its `.zarray` / `zarr.json` into an ArrayMeta (shape, chunks, type,
// fill value, codecs, sharding, chunk keys) and the axes into the volume's
// (which array axes it keeps, their scale and translation). Nothing of the
// chunks is read. What is supported and refused is listed in zarr.h; errors
// are InvalidArgument naming the array's folder, NotFound when there is no
// Zarr metadata at all.
//
// Memory: the metadata documents, each at most 16 MiB; nothing per voxel.
//
//   ARISO_ASSIGN_OR_RETURN(zarr_internal::VolumeArray array,
//                          zarr_internal::OpenVolumeArray(store, "", options));
//
// For the Zarr reader's steps (zarr_region.h, zarr.cc, zarr_writer.cc); not a
// stable API.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "ariso/base/scalar_type.h"
#include "ariso/volumes/io_common.h"
#include "ariso/volumes/zarr.h"

namespace ariso::zarr_internal {

enum class BytesCodec { kBlosc, kZstd, kGzip, kCrc32c };

const char* BytesCodecName(BytesCodec c);

// How a chunk's array is stored: its axes permuted (stored axis j holds
// array axis perm[j]; the stored bytes are C order over the permuted shape),
// in a byte order, through bytes-to-bytes codecs (in encoding order).
struct ChunkCodecs {
  std::vector<int> perm;
  bool big_endian = false;
  std::vector<BytesCodec> bytes;
};

struct Sharding {
  std::vector<int64_t> inner;  // inner chunk shape
  ChunkCodecs codecs;          // of the inner chunks
  bool index_at_end = true;
  bool index_big_endian = false;
  int index_crcs = 0;
};

struct ArrayMeta {
  std::string name;    // the array's folder, for messages
  std::string prefix;  // key prefix: "" or "a/b/"
  int format = 2;
  std::vector<int64_t> shape, chunks;  // chunks: the shards' shape when sharded
  ScalarType type = ScalarType::kUint8;
  std::array<char, 8> fill{};  // one sample of the fill value, native order
  ChunkCodecs codecs;
  std::optional<Sharding> sharding;
  bool c_prefix = false;  // v3 default chunk keys: "c/0/1/2"
  char separator = '.';
};

enum class AxisKind { kSpace, kTime, kChannel, kOther };

struct AxesInfo {
  std::vector<AxisKind> kinds;  // empty: not known (a plain array)
  std::vector<std::string> names;
  std::vector<double> scale, translation;
};

// The array a Zarr path stands for, as a volume: the volume's grid axis g
// (x = 0) is array axis kept[kept.size() - 1 - g]; the array's other axes
// have size 1.
struct VolumeArray {
  ArrayMeta meta;
  AxesInfo axes;
  std::vector<size_t> kept;

  int dimension() const { return static_cast<int>(kept.size()); }
  // The grid's dims, spacing and origin (x first).
  std::vector<int64_t> GridDims() const;
  std::vector<double> GridSpacing() const;
  std::vector<double> GridOrigin() const;
};

// The array or OME-Zarr group level (ReadOptions::zarr_level) at `prefix`
// ("" for the root, else "a/b") of `store`, its metadata parsed and its axes
// checked before any chunk is read.
absl::StatusOr<VolumeArray> OpenVolumeArray(ZarrStore& store, const std::string& prefix, const ReadOptions& options);

// "a/b/" for "a/b" ("" stays "").
std::string PrefixOf(const std::string& prefix);

}  // namespace ariso::zarr_internal
