#include "ariso/volumes/volume_io.h"

#include <array>
#include <filesystem>
#include <optional>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/string_view.h"
#include "ariso/base/status_macros.h"
#include "ariso/volumes/dicom_series.h"
#include "ariso/volumes/exr_volume.h"
#include "ariso/volumes/nifti.h"
#include "ariso/volumes/nrrd.h"
#include "ariso/volumes/zarr.h"

namespace ariso {
namespace {

// A NIfTI-1 (348) or NIfTI-2 (540) sizeof_hdr in either byte order.
bool IsNiftiSizeofHdr(absl::string_view start) {
  if (start.size() < 4) return false;
  for (const uint32_t size : {348u, 540u}) {
    const char le[4] = {static_cast<char>(size & 0xff), static_cast<char>(size >> 8), 0, 0};
    const char be[4] = {0, 0, static_cast<char>(size >> 8), static_cast<char>(size & 0xff)};
    if (start.substr(0, 4) == absl::string_view(le, 4) || start.substr(0, 4) == absl::string_view(be, 4)) return true;
  }
  return false;
}

}  // namespace

absl::StatusOr<Volume> ReadVolume(const std::string& path, const ReadOptions& options) {
  std::error_code ec;
  if (const std::optional<std::string> zarr = ZarrFolderOf(path)) return ReadZarr(*zarr, options);
  if (std::filesystem::is_directory(path, ec)) return ReadDicomSeries(path, options);
  // A NIfTI image file (.img) has no header of its own: its name says it.
  if (HasNiftiExtension(path)) return ReadNifti(path, options);
  std::array<char, 8> magic{};
  int64_t got = 0;
  {
    ARISO_ASSIGN_OR_RETURN(io_internal::InputFile file, io_internal::InputFile::Open(path));
    ARISO_ASSIGN_OR_RETURN(got, file.Read(magic.data(), static_cast<int64_t>(magic.size())));
  }
  const absl::string_view start(magic.data(), static_cast<size_t>(got));
  if (absl::StartsWith(start, "NRRD000")) return ReadNrrd(path, options);
  if (absl::StartsWith(start, absl::string_view("\x76\x2f\x31\x01", 4))) return ReadExrVolume(path, options);
  if (IsNiftiSizeofHdr(start)) return ReadNifti(path, options);
  if (got == 0) return absl::InvalidArgumentError(absl::StrCat(path, ": file is empty, not a volume"));
  return absl::InvalidArgumentError(
      absl::StrCat(path, ": unknown volume format (the file starts with ", io_internal::Quote(start),
                   "); supported: NRRD (.nrrd, .nhdr), NIfTI-1/2 (.nii, .nii.gz, .hdr/.img), OpenEXR volumes "
                   "(.exr), Zarr v2/v3 arrays and OME-Zarr groups (give their folder) and DICOM series (give their "
                   "folder); headerless raw samples need their dims and type "
                   "(ReadRaw; with the ariso command, --raw-dims and --raw-type)"));
}

template <int D>
absl::Status WriteVolume(const Grid<D>& grid, const std::string& path) {
  if (absl::EndsWithIgnoreCase(path, ".nrrd") || absl::EndsWithIgnoreCase(path, ".nhdr")) {
    return WriteNrrd(grid, path, /*gzip=*/true);
  }
  if (absl::EndsWithIgnoreCase(path, ".exr")) return WriteExrVolume(grid, path);
  if (absl::EndsWithIgnoreCase(path, ".zarr")) return WriteZarr(grid, path);
  return absl::InvalidArgumentError(absl::StrCat(
      path, ": unknown volume extension; use .nrrd, .nhdr (with a .raw.gz data file), .exr or .zarr (a folder)"));
}

template absl::Status WriteVolume<3>(const Grid<3>&, const std::string&);
template absl::Status WriteVolume<4>(const Grid<4>&, const std::string&);

absl::Status WriteVolume(const Volume& volume, const std::string& path) {
  return std::visit([&](const auto& grid) { return WriteVolume(grid, path); }, volume);
}

}  // namespace ariso
