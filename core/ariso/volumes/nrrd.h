// NRRD volumes (http://teem.sourceforge.net/nrrd/format.html).
//
// ReadNrrd reads 3D volumes and 4D time series (`dimension: 3` or `4`; a 4D
// file whose last size is 1 loads as 3D) with attached or detached headers:
//   - magic NRRD0001 ... NRRD0005; `#` comments, `key:=value` lines and
//     fields it does not know are skipped;
//   - `type`: the eight ScalarType types in any NRRD spelling;
//   - `encoding`: raw, gzip (gz); `endian`: little or big (required for
//     types wider than one byte);
//   - `data file` / `datafile`: one file, `LIST [subdim]` (the file names
//     follow, one a line) or `FORMAT min max step [subdim]` with one printf
//     integer conversion (%d, %03d, %i, %u); names are relative to the
//     header's folder; each file holds an equal slab along the last axes;
//   - `line skip`, `byte skip` (-1 with raw: the samples end the file; with
//     gzip the skip applies to the decompressed bytes);
//   - geometry: the spacing of an axis is the length of its `space
//     directions` vector, else its `spacings` value (nan means unknown and
//     becomes 1); the origin comes from `space origin`, else `axis mins`.
//     Only the last axis of a 4D volume may be non-spatial (`none`); an axis
//     whose `kinds` entry is a vector, color, tensor, ... kind is refused.
// Errors name the file and the problem: InvalidArgument for a header that is
// malformed, unsupported or asks for more than ReadOptions::max_bytes;
// DataLoss for truncated or corrupt data ("truncated: expected N bytes of
// samples, got M"); NotFound for a missing file. Sizes are checked against
// the file (raw) or grown as data decompresses (gzip) before memory is
// committed, so a header that lies about its sizes costs no allocation.
//
// WriteNrrd writes a NRRD0004 file, little-endian, gzip or raw, with
// `space directions`/`space origin` for x, y, z (and `spacings`/`axis mins`
// for the time axis of a 4D grid). A path ending in ".nhdr" gets a detached
// header next to a data file of the same stem (".raw" or ".raw.gz").
//
//   ARISO_ASSIGN_OR_RETURN(Volume v, ReadNrrd("ct_head.nrrd"));
//   ARISO_RETURN_IF_ERROR(WriteNrrd(std::get<Grid<3>>(v), "/tmp/copy.nrrd"));
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "ariso/base/grid.h"
#include "ariso/base/scalar_type.h"
#include "ariso/volumes/io_common.h"

namespace ariso {

absl::StatusOr<Volume> ReadNrrd(const std::string& path, const ReadOptions& options = {});

template <int D>
absl::Status WriteNrrd(const Grid<D>& grid, const std::string& path, bool gzip = true);
absl::Status WriteNrrd(const Volume& volume, const std::string& path, bool gzip = true);

namespace io_internal {

// Where the samples of a NRRD file lie when they can be read in place
// (volume_source.h maps them): encoding raw, attached, or detached in one
// data file.
struct NrrdRawSamples {
  std::string data_path;  // the header's file when attached
  int64_t offset = 0;     // of the first sample in data_path (after line and byte skips)
  int64_t bytes = 0;      // of all samples
  ScalarType type = ScalarType::kUint8;
  bool big_endian = false;
  // As ReadNrrd's grid has them (a 4D file whose last size is 1 is 3D), but
  // unknown spacings and origins are nan (MakeGrid: 1 and 0).
  std::vector<int64_t> dims;
  std::vector<double> spacing, origin;
};

// The header at `path` parsed as ReadNrrd parses it, with its errors (sizes
// checked against `max_bytes`); for raw samples, whether the data file
// holds them (DataLoss "truncated: ..." when it is shorter). nullopt for
// gzip data or data in several files.
absl::StatusOr<std::optional<NrrdRawSamples>> LocateRawNrrdSamples(const std::string& path, int64_t max_bytes);

}  // namespace io_internal

}  // namespace ariso
