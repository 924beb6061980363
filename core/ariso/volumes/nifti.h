// NIfTI-1 and NIfTI-2 volumes (https://nifti.nimh.nih.gov), through
// Debian's nifti_clib (libnifti2-dev): `.nii`, `.nii.gz` and `.hdr`/`.img`
// pairs (also gzip-compressed), either byte order.
//
// ReadNifti reads the header with nifti_clib (nifti_image_read without the
// data) and then the samples itself, so that memory grows only with data
// that really arrive (a header that lies about its sizes costs no
// allocation; the file or the compressed stream must hold them):
//   - `dim`: 3D volumes, and 4D time series (a 4th size of 1, and sizes 5-7
//     of 1, load as 3D); a 2D image or a 5D+ dataset is refused;
//   - `datatype`: uint8, int8, uint16, int16, uint32, int32, float32,
//     float64; others (int64, complex, RGB) are refused, naming the type;
//   - `scl_slope` / `scl_inter`: when the slope is not 0 and the pair is not
//     (1, 0), samples become slope * stored + inter (the NIfTI rule), stored
//     as float32 for 8- and 16-bit and float32 data and as float64 for 32-bit
//     integers and float64 (no precision lost beyond the rule's own);
//   - spacing: |pixdim[1..3]| (a zero or non-finite one becomes 1), and
//     pixdim[4] for time (origin `toffset`), in the file's units;
//   - geometry: the sform when sform_code > 0, else the qform when
//     qform_code > 0, becomes Grid::index_to_world; the grid's origin is its
//     translation (the world position of voxel 0). Without either, origin 0
//     and no index_to_world.
// Errors name the file and the problem: InvalidArgument for what is not a
// readable NIfTI header or is unsupported, DataLoss for truncated or corrupt
// samples ("truncated: expected N bytes of samples, got M"), NotFound for a
// missing file.
//
//   ARISO_ASSIGN_OR_RETURN(Volume v, ReadNifti("T1w.nii.gz"));
#pragma once

#include <string>

#include "absl/status/statusor.h"
#include "ariso/base/grid.h"
#include "ariso/volumes/io_common.h"

namespace ariso {

absl::StatusOr<Volume> ReadNifti(const std::string& path, const ReadOptions& options = {});

// Whether `path` names a NIfTI file by its extension (.nii, .nii.gz, .hdr,
// .hdr.gz, .img, .img.gz; any case).
bool HasNiftiExtension(const std::string& path);

}  // namespace ariso
