// A volume opened without reading its samples, and any box of it read on
// demand: for bricked extraction of volumes larger than memory (issue 31),
// which meshes a volume brick by brick (e.g. 256^3 samples plus a 1-sample
// overlap) and reads only what one brick needs.
//
// OpenVolumeSource picks the reader like ReadVolume (volume_io.h) does:
//   - Zarr arrays and OME-Zarr groups (ReadOptions::zarr_level): only the
//     chunks a region overlaps are read (for a sharded array the shard's
//     index and the inner chunks the region overlaps, never a whole shard).
//     Memory: the metadata, plus, during a ReadRegion, the region and one
//     chunk's stored and decoded bytes (zarr_region.h). Nothing is cached
//     between reads (a shard's index is read again by each region that
//     overlaps the shard).
//   - Uncompressed NRRD (encoding raw, attached or detached in one data file,
//     either endianness, line and byte skips) and headerless raw files
//     (OpenRawSource, RawFormat): the samples are memory-mapped, a region is
//     copied out of the mapping, and the mapped pages it touched are released
//     (madvise MADV_DONTNEED) plane by plane as it goes, so resident memory
//     does not grow with the file. Memory: address space for the file; the
//     region; at most one plane (fixed z, t) of the region's pages, plus the
//     kernel's fault-around, resident at a time. The file size is checked
//     against the header at Open (a truncated file is DataLoss there, never a
//     SIGBUS later); a file that another process truncates after Open can
//     still raise SIGBUS, as with any mapping.
//   - Everything else (gzip NRRD, NRRD split over several data files, NIfTI,
//     OpenEXR, DICOM): read whole once at Open (ReadVolume, with
//     ReadOptions::monitor), regions copied from memory. Memory: the volume.
// ReadOptions::max_bytes bounds each region's bytes (not the volume's, except
// where the volume is read whole), checked before anything is allocated.
// Open reports progress to ReadOptions::monitor only where it reads samples;
// ReadRegion reports Progress("read", fraction) to its own `monitor` argument
// (per chunk for Zarr) and returns Cancelled when it asks to stop.
//
// Errors at Open are the readers' (InvalidArgument for a malformed or
// unsupported header, DataLoss for a truncated file, NotFound for a missing
// one), naming the file.
//
//   ARISO_ASSIGN_OR_RETURN(std::unique_ptr<VolumeSource> source, OpenVolumeSource("big.nrrd"));
//   const VolumeShape& shape = source->shape();
//   ARISO_ASSIGN_OR_RETURN(Volume brick, source->ReadRegion({0, 0, 0, 0}, {257, 257, 257, 1}));
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "absl/status/statusor.h"
#include "ariso/base/grid.h"
#include "ariso/base/monitor.h"
#include "ariso/base/scalar_type.h"
#include "ariso/volumes/io_common.h"
#include "ariso/volumes/raw.h"

namespace ariso {

// What a volume is, without its samples: what ReadVolume's grid would have
// but the samples and their range. Entries past `dimension` are dims 1,
// spacing 1, origin 0, chunk 0.
struct VolumeShape {
  int dimension = 3;                        // 3 or 4
  std::array<int64_t, 4> dims{1, 1, 1, 1};  // vertex counts, x fastest; dims[3] = 1 in 3D
  ScalarType type = ScalarType::kUint8;
  std::array<double, 4> spacing{1, 1, 1, 1};
  std::array<double, 4> origin{};
  std::optional<std::array<double, 12>> index_to_world;
  // The storage chunk in samples per axis (Zarr: the chunk, or the inner
  // chunk when sharded); 0: none (contiguous files, memory).
  std::array<int64_t, 4> chunk{};

  int64_t num_vertices() const { return dims[0] * dims[1] * dims[2] * dims[3]; }
};

class VolumeSource {
 public:
  virtual ~VolumeSource() = default;
  virtual const VolumeShape& shape() const = 0;
  // The samples of vertices lo..hi-1 on each axis (half-open; only the first
  // shape().dimension entries are used) as a grid whose dims are hi - lo, of
  // the volume's type and spacing, with origin = origin + lo * spacing. Its
  // index_to_world is the volume's, NOT shifted: it maps indices of the
  // whole volume, so a region's vertex i is the volume's lo + i there. The
  // range is the region's (MakeGrid). Thread-safe: several regions may be
  // read at once from different threads. InvalidArgument for a region that
  // is empty or reaches outside the volume, or whose bytes exceed
  // ReadOptions::max_bytes; Cancelled when `monitor` asks; the reader's
  // errors otherwise.
  virtual absl::StatusOr<Volume> ReadRegion(const std::array<int64_t, 4>& lo, const std::array<int64_t, 4>& hi,
                                            const Monitor* monitor = nullptr) const = 0;
};

// The volume at `path` (a file, or a Zarr or DICOM folder), as described
// above.
absl::StatusOr<std::unique_ptr<VolumeSource>> OpenVolumeSource(const std::string& path,
                                                               const ReadOptions& options = {});
// A headerless raw file (raw.h: the same checks as ReadRaw), memory-mapped.
absl::StatusOr<std::unique_ptr<VolumeSource>> OpenRawSource(const std::string& path, const RawFormat& format,
                                                            const ReadOptions& options = {});
// A source over a grid already in memory (as OpenVolumeSource makes for the
// formats it reads whole).
// Memory: the grid.
template <int D>
std::unique_ptr<VolumeSource> InMemorySource(Grid<D> grid);

namespace io_internal {

// The shape of `grid`, without its samples.
template <int D>
VolumeShape ShapeOf(const Grid<D>& grid);

// Checks a region of `shape` (non-empty, inside) and returns its bytes;
// InvalidArgument naming `name` otherwise, or when they exceed `max_bytes`.
absl::StatusOr<int64_t> CheckRegion(const std::string& name, const VolumeShape& shape, const std::array<int64_t, 4>& lo,
                                    const std::array<int64_t, 4>& hi, int64_t max_bytes);

// The region [lo, hi) of `shape` as a grid of `samples` (x fastest over
// hi - lo): dims hi - lo, origin shifted by lo, index_to_world kept.
absl::StatusOr<Volume> RegionVolume(const VolumeShape& shape, const std::array<int64_t, 4>& lo,
                                    const std::array<int64_t, 4>& hi, Samples samples);

}  // namespace io_internal
}  // namespace ariso
