// Reading and writing volumes in whichever supported format a file has.
//
// ReadVolume picks the reader by the file's first bytes: "NRRD000" (NRRD,
// attached or detached header: ReadNrrd), the OpenEXR magic 76 2f 31 01
// (ReadExrVolume) or a NIfTI sizeof_hdr (348 or 540, either byte order),
// or by a NIfTI extension (.nii, .nii.gz, .hdr, .img, also gzipped:
// ReadNifti). A folder holding `.zarray`, `.zgroup` or `zarr.json` is a Zarr
// array or OME-Zarr group (ReadZarr, level ReadOptions::zarr_level; its
// `.zarray`, `.zgroup` or `zarr.json` file stands for it too); another
// folder is a DICOM series (ReadDicomSeries). Anything else is InvalidArgument naming the file;
// headerless raw files carry no signature and need ReadRaw with a RawFormat.
// To read a volume region by region instead of whole (volumes larger than
// memory), open it with OpenVolumeSource (volume_source.h), which picks the
// reader the same way.
// WriteVolume picks the writer by extension: ".nrrd" (gzip NRRD), ".nhdr"
// (detached header + ".raw.gz" data), ".exr" (float OpenEXR volume), ".zarr"
// (a new folder: a sharded OME-Zarr 0.5 group, WriteZarr).
//
//   ReadOptions options;
//   options.monitor = &progress;
//   ARISO_ASSIGN_OR_RETURN(Volume v, ReadVolume(path, options));
//   ARISO_RETURN_IF_ERROR(WriteVolume(v, "/tmp/out.exr"));
#pragma once

#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "ariso/base/grid.h"
#include "ariso/volumes/io_common.h"

namespace ariso {

absl::StatusOr<Volume> ReadVolume(const std::string& path, const ReadOptions& options = {});

absl::Status WriteVolume(const Volume& volume, const std::string& path);
template <int D>
absl::Status WriteVolume(const Grid<D>& grid, const std::string& path);

}  // namespace ariso
