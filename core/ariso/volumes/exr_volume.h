// Volumes stored as multi-part OpenEXR files.
//
// Layout: one scanline part per z slice; for 4D one part per time step and
// z slice, t-major (part index = t * nz + z). Every part is nx wide, ny high
// and has exactly one channel, FLOAT or HALF, of any name (WriteExrVolume
// writes "Y" and names the parts "z0000" or "t0000_z0000"). Part 0 carries
// string attributes with numbers separated by spaces:
//   ariso.dims     "nx ny nz" or "nx ny nz nt"
//   ariso.spacing  one number per axis (optional; default 1)
//   ariso.origin   one number per axis (optional; default 0)
// A file without ariso.dims reads as a 3D volume with nz = number of parts
// (a plain single-part image is one slice).
//
// ReadExrVolume returns float32 samples (HALF is converted) and checks that
// all parts agree in size and have one FLOAT or HALF channel. A missing file
// is NotFound; a file that is not a volume (several channels, mismatched
// parts, bad ariso.* attributes, deep data) is InvalidArgument; a corrupt or
// truncated file is DataLoss. OpenEXR's exceptions never escape. Parts
// wider or higher than kMaxExrSide are refused before OpenEXR allocates for
// them (Imf::Header::setMaxImageSize, which applies to the whole process).
// WriteExrVolume converts any sample type to float (or half) and writes
// ZIP-compressed parts.
//
//   ARISO_RETURN_IF_ERROR(WriteExrVolume(volume, "/tmp/v.exr", /*half=*/true));
//   ARISO_ASSIGN_OR_RETURN(Volume back, ReadExrVolume("/tmp/v.exr"));
#pragma once

#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "ariso/base/grid.h"
#include "ariso/volumes/io_common.h"

namespace ariso {

inline constexpr int kMaxExrSide = 1 << 16;

absl::StatusOr<Volume> ReadExrVolume(const std::string& path, const ReadOptions& options = {});

template <int D>
absl::Status WriteExrVolume(const Grid<D>& grid, const std::string& path, bool half = false);
absl::Status WriteExrVolume(const Volume& volume, const std::string& path, bool half = false);

}  // namespace ariso
