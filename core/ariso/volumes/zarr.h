// Zarr v2 and v3 arrays and OME-Zarr multiscale groups (https://zarr.dev,
// https://ngff.openmicroscopy.org), read chunk by chunk from a ZarrStore (a
// local folder today: LocalZarrStore), and a sharded Zarr v3 writer.
//
// ReadZarr(path) takes the folder of an array (`.zarray`, or `zarr.json`
// with node_type "array") or of an OME-Zarr group (`.zgroup` + `.zattrs`
// with `multiscales`, or `zarr.json` with node_type "group" whose attributes
// hold `multiscales`, under "ome" for OME-Zarr 0.5):
//   - Zarr v2: dtype |u1 |i1 and <u2 >u2 <i2 >i2 <u4 >u4 <i4 >i4 <f4 >f4 <f8 >f8
//     (either byte order); order C or F; compressor null, blosc, zstd, gzip,
//     zlib; filters null (others are refused); dimension_separator "." or "/";
//     fill_value a number, null (0), "NaN", "Infinity", "-Infinity".
//   - Zarr v3: data_type uint8 int8 uint16 int16 uint32 int32 float32
//     float64; chunk_grid regular; chunk_key_encoding default ("c" prefix) or
//     v2, separator "/" or "."; fill_value (numbers, "NaN", "Infinity",
//     "-Infinity", "0x..." bit patterns); codecs transpose, bytes (endian),
//     blosc, zstd, gzip, crc32c, and sharding_indexed as the array->bytes
//     codec (inner codecs of the same kinds but sharding; index_codecs bytes
//     and crc32c, checked; index_location end or start; an inner chunk whose
//     offset and size are 2^64-1 holds the fill value).
//   - OME-Zarr: multiscales[0].datasets[ReadOptions::zarr_level].path is the
//     array; axes [t,] [c,] z, y, x (space axes last, as OME-Zarr stores
//     them); a channel axis must have size 1 and is dropped; a time axis of
//     size > 1 makes a 4D volume. The dataset's scale and translation, then
//     the multiscale's own when present, give the spacing and the origin.
//   - A plain array has 3 or 4 axes (leading axes of size 1 are dropped, so
//     (1, Z, Y, X) is 3D); unit spacing, zero origin.
// Axes: an array of shape (Z, Y, X) in C order is x-fastest already, so the
// grid has dims {X, Y, Z} (and {X, Y, Z, T} for (T, Z, Y, X)).
// A missing chunk (or shard, or empty inner chunk) holds the fill value.
//
// ReadZarr reads the box that is the whole array, with the same chunk path
// as a region read (OpenZarrSource, volume_source.h), which reads only the
// chunks a region overlaps. The steps live in zarr_metadata.h (metadata,
// axes), zarr_codecs.h (one chunk's bytes decoded) and zarr_region.h (a box
// from its chunks); the writer is zarr_writer.cc.
//
// Memory: the volume's samples (prod(shape) * sample size, checked against
// ReadOptions::max_bytes before anything is allocated; for a source, each
// region's) plus one chunk at a time: its stored bytes and its decoded bytes
// (for a sharded array, the shard's index and one inner chunk; a shard is
// never read whole; a chunk's decoded bytes grow as its data decode, so a
// chunk that lies costs what it holds). Chunks (inner chunks when sharded)
// larger than min(1 GiB, max(ReadOptions::max_bytes, 64 MiB)) decoded, more
// than 2^26 chunks, stored chunks larger than twice their decoded size plus
// 1 MiB, and shard indexes above 2^20 entries are refused before anything is
// read. Progress("read", fraction) is reported per chunk and a monitor may
// cancel between chunks.
//
// Errors are InvalidArgument naming the array's folder and, for chunk data,
// the chunk's key: metadata that is not JSON or not a supported array, a
// truncated or corrupt chunk, a chunk whose decoded size is not its shape's,
// an unknown codec or data type. NotFound when the folder holds no Zarr
// metadata.
//
// WriteZarr writes an OME-Zarr 0.5 group (Zarr v3): `zarr.json` with the
// multiscales (one level, axes [t,] z, y, x, scale = spacing, translation =
// origin) and the array "0" in shards of `chunks_per_shard`^3 inner chunks of
// `chunk`^3 samples (1 along time), codecs sharding_indexed{bytes little,
// zstd or gzip; index bytes little + crc32c at the end}. Inner chunks that
// hold only the fill value (0) are left empty, shards that are empty are not
// written. Memory: one shard's encoded bytes on top of the volume.
//
//   ReadOptions options;
//   options.zarr_level = 1;  // the second resolution of an OME-Zarr group
//   ARISO_ASSIGN_OR_RETURN(Volume v, ReadZarr("cells.ome.zarr", options));
//   ARISO_RETURN_IF_ERROR(WriteZarr(v, "/tmp/copy.zarr"));
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "ariso/base/grid.h"
#include "ariso/volumes/io_common.h"
#include "ariso/volumes/volume_source.h"

namespace ariso {

// Where a Zarr hierarchy's keys live ("0/.zarray", "0/c/1/2/3", ...). An
// object store can implement it later; ReadZarr needs only these three. A
// source (OpenZarrSource) calls them from every thread that reads a region,
// so a store given to one must be safe to call concurrently (LocalZarrStore
// is: it keeps no state but its root).
class ZarrStore {
 public:
  virtual ~ZarrStore() = default;
  // How `key` is named in error messages (a path, a URL).
  virtual std::string Name(std::string_view key) const = 0;
  // The size in bytes of the value under `key`; nullopt when there is none.
  virtual absl::StatusOr<std::optional<int64_t>> Size(std::string_view key) = 0;
  // Bytes [offset, offset + length) of the value under `key` (length -1: to
  // the end); fewer when the value ends first; nullopt when there is none.
  virtual absl::StatusOr<std::optional<std::string>> Get(std::string_view key, int64_t offset = 0,
                                                         int64_t length = -1) = 0;
};

// Keys are paths relative to `root`, a folder.
class LocalZarrStore : public ZarrStore {
 public:
  explicit LocalZarrStore(std::string root) : root_(std::move(root)) {}
  std::string Name(std::string_view key) const override;
  absl::StatusOr<std::optional<int64_t>> Size(std::string_view key) override;
  absl::StatusOr<std::optional<std::string>> Get(std::string_view key, int64_t offset = 0,
                                                 int64_t length = -1) override;

 private:
  std::string root_;
};

// Whether `path` is a folder holding `.zarray`, `.zgroup` or `zarr.json`.
bool IsZarrFolder(const std::string& path);

// The array or OME-Zarr group at the folder `path`.
absl::StatusOr<Volume> ReadZarr(const std::string& path, const ReadOptions& options = {});
// The array or group at `prefix` ("" for the root, else "a/b") of `store`.
absl::StatusOr<Volume> ReadZarr(ZarrStore& store, const std::string& prefix, const ReadOptions& options = {});
// `path` itself when it is a Zarr folder, its folder when it is the
// `.zarray`, `.zgroup` or `zarr.json` of one; nullopt otherwise.
std::optional<std::string> ZarrFolderOf(const std::string& path);

// The same array, opened for region reads (volume_source.h): the metadata
// and limits are checked as ReadZarr checks them, except that the volume may
// exceed ReadOptions::max_bytes (each region may not).
absl::StatusOr<std::unique_ptr<VolumeSource>> OpenZarrSource(const std::string& path, const ReadOptions& options = {});
absl::StatusOr<std::unique_ptr<VolumeSource>> OpenZarrSource(std::shared_ptr<ZarrStore> store,
                                                             const std::string& prefix,
                                                             const ReadOptions& options = {});

struct ZarrWriteOptions {
  int64_t chunk = 32;            // inner chunk side (space axes)
  int64_t chunks_per_shard = 2;  // inner chunks per shard side
  std::string codec = "zstd";    // inner chunks' compressor: "zstd" or "gzip"
};

// Writes `volume` as a sharded OME-Zarr 0.5 group at the folder `path`
// (which must not exist, or be empty).
absl::Status WriteZarr(const Volume& volume, const std::string& path, const ZarrWriteOptions& options = {});
template <int D>
absl::Status WriteZarr(const Grid<D>& grid, const std::string& path, const ZarrWriteOptions& options = {});

// CRC-32C (Castagnoli), as the crc32c codec stores it.
uint32_t Crc32c(std::string_view bytes);

}  // namespace ariso
