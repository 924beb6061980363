#include "ariso/volumes/nifti.h"

#include <nifti2_io.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <mutex>
#include <optional>
#include <vector>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "ariso/base/status_macros.h"

namespace ariso {
namespace {

using io_internal::InputFile;

// nifti_image::byteorder of big-endian data (nifti_clib's MSB_FIRST, which
// its header defines only for nifti2_io.c).
constexpr int kBigEndian = 2;

struct FreeImage {
  void operator()(nifti_image* nim) const { nifti_image_free(nim); }
};
using Image = std::unique_ptr<nifti_image, FreeImage>;

struct FreeMalloced {
  void operator()(void* p) const { std::free(p); }
};

std::optional<ScalarType> TypeOf(int datatype) {
  switch (datatype) {
    case DT_UINT8: return ScalarType::kUint8;
    case DT_INT8: return ScalarType::kInt8;
    case DT_UINT16: return ScalarType::kUint16;
    case DT_INT16: return ScalarType::kInt16;
    case DT_UINT32: return ScalarType::kUint32;
    case DT_INT32: return ScalarType::kInt32;
    case DT_FLOAT32: return ScalarType::kFloat32;
    case DT_FLOAT64: return ScalarType::kFloat64;
    default: return std::nullopt;
  }
}

// The header as nifti_clib reads it: nifti_read_header and the conversion to
// a nifti_image, without the extensions (whose sizes a hostile file could
// inflate) and without the data.
absl::StatusOr<Image> ReadHeader(const std::string& path) {
  static std::once_flag quiet;
  std::call_once(quiet, [] { nifti_set_debug_level(0); });  // our errors say it
  const std::unique_ptr<char, FreeMalloced> header_name(nifti_findhdrname(path.c_str()));
  if (header_name == nullptr) {
    return absl::NotFoundError(absl::StrCat(path, ": no NIfTI header file (.nii, .nii.gz, .hdr) by that name"));
  }
  const std::string header_path = header_name.get();
  {
    ARISO_ASSIGN_OR_RETURN(InputFile file, InputFile::Open(header_path));  // NotFound, permissions, ...
    if (file.size() == 0) return absl::InvalidArgumentError(absl::StrCat(header_path, ": file is empty"));
  }
  int version = -1;
  const std::unique_ptr<void, FreeMalloced> header(nifti_read_header(header_path.c_str(), &version, /*check=*/0));
  if (header == nullptr || version < 0 || version > 2) {
    return absl::InvalidArgumentError(absl::StrCat(
        header_path, ": not a NIfTI-1 or NIfTI-2 header (too short, or sizeof_hdr is neither 348 nor 540)"));
  }
  if (version == 2) {
    // nifti_convert_n2hdr2nim (nifti_clib 3.0.1) loops over dim[1..dim[0]]
    // unchecked: a hostile dim[0] writes past the array (found by fuzz_nifti).
    const auto* h2 = static_cast<const nifti_2_header*>(header.get());
    int64_t dim0 = h2->dim[0];
    if (h2->sizeof_hdr != 540) dim0 = static_cast<int64_t>(__builtin_bswap64(static_cast<uint64_t>(dim0)));
    if (dim0 < 1 || dim0 > 7) {
      return absl::InvalidArgumentError(
          absl::StrCat(header_path, ": malformed NIfTI-2 header (dim[0] = ", dim0, ", outside 1..7)"));
    }
  }
  Image image(version == 2 ? nifti_convert_n2hdr2nim(*static_cast<nifti_2_header*>(header.get()), header_path.c_str())
                           : nifti_convert_n1hdr2nim(*static_cast<nifti_1_header*>(header.get()), header_path.c_str()));
  if (image == nullptr || image->iname == nullptr) {
    return absl::InvalidArgumentError(absl::StrCat(
        header_path, ": malformed NIfTI header (dim[0] outside 1..7, dim[1] < 1, or an unknown datatype)"));
  }
  return image;
}

// slope * stored + inter for every sample: float32 for small integer and
// float32 sources, float64 for 32-bit integers and float64.
Samples Rescaled(const Samples& stored, ScalarType type, double slope, double inter) {
  return std::visit(
      [&](const auto& v) -> Samples {
        const auto apply = [&](auto zero) {
          using Out = decltype(zero);
          std::vector<Out> out(v.size());
          for (size_t i = 0; i < v.size(); ++i) out[i] = static_cast<Out>(slope * static_cast<double>(v[i]) + inter);
          return out;
        };
        const bool wide = type == ScalarType::kUint32 || type == ScalarType::kInt32 || type == ScalarType::kFloat64;
        return wide ? Samples(apply(double{})) : Samples(apply(float{}));
      },
      stored);
}

// |pixdim|, or 1 when it is zero or not finite (unknown).
double SpacingOf(double pixdim) { return std::isfinite(pixdim) && pixdim != 0 ? std::abs(pixdim) : 1.0; }

}  // namespace

bool HasNiftiExtension(const std::string& path) {
  const std::string lower = absl::AsciiStrToLower(path);
  for (const char* ext : {".nii", ".nii.gz", ".hdr", ".hdr.gz", ".img", ".img.gz"}) {
    if (absl::EndsWith(lower, ext)) return true;
  }
  return false;
}

absl::StatusOr<Volume> ReadNifti(const std::string& path, const ReadOptions& options) {
  ARISO_ASSIGN_OR_RETURN(const Image nim, ReadHeader(path));
  const std::string header_path = nim->fname != nullptr ? nim->fname : path;
  const std::optional<ScalarType> type = TypeOf(nim->datatype);
  if (!type) {
    return absl::InvalidArgumentError(absl::StrCat(header_path, ": datatype ", nifti_datatype_string(nim->datatype),
                                                   " (", nim->datatype,
                                                   ") is not supported; ariso reads uint8, int8, uint16, int16, "
                                                   "uint32, int32, float32 and float64 samples"));
  }
  // dim[0] is the number of axes; sizes past the 4th must be 1.
  const int64_t ndim = nim->dim[0];
  if (ndim < 3) {
    return absl::InvalidArgumentError(
        absl::StrCat(header_path, ": a ", ndim, "D image (dim[0] = ", ndim, "); ariso needs 3D volumes or 4D series"));
  }
  for (int64_t a = 5; a <= ndim; ++a) {
    if (nim->dim[a] != 1) {
      return absl::InvalidArgumentError(absl::StrCat(header_path, ": dim[", a, "] = ", nim->dim[a],
                                                     ": datasets of more than 4 dimensions are not supported"));
    }
  }
  std::vector<int64_t> dims = {nim->dim[1], nim->dim[2], nim->dim[3]};
  std::vector<double> spacing = {SpacingOf(nim->pixdim[1]), SpacingOf(nim->pixdim[2]), SpacingOf(nim->pixdim[3])};
  if (ndim >= 4 && nim->dim[4] > 1) {
    dims.push_back(nim->dim[4]);
    spacing.push_back(SpacingOf(nim->pixdim[4]));
  }
  auto bytes = io_internal::CheckedSampleBytes(dims, *type, options.max_bytes);
  if (!bytes.ok()) return io_internal::WithPath(header_path, bytes.status());
  if (nim->iname_offset < 0) {
    return absl::InvalidArgumentError(absl::StrCat(header_path, ": vox_offset is negative"));
  }

  // The samples: from the raw file, whose size must hold them before any
  // memory is committed, or inflated as they arrive.
  ARISO_ASSIGN_OR_RETURN(InputFile data, InputFile::Open(nim->iname));
  io_internal::SampleBuffer buffer(*type, *bytes);
  io_internal::ReadProgress progress(options.monitor, *bytes);
  if (nifti_is_gzfile(nim->iname)) {
    ARISO_RETURN_IF_ERROR(io_internal::InflateSamples(data, nim->iname_offset, *bytes, buffer, progress));
  } else {
    const int64_t available = data.size() - nim->iname_offset;
    if (available < *bytes) return io_internal::TruncatedError(data, *bytes, std::max<int64_t>(0, available));
    ARISO_RETURN_IF_ERROR(data.Seek(nim->iname_offset));
    ARISO_RETURN_IF_ERROR(io_internal::ReadSampleBytes(data, *bytes, buffer, progress));
  }
  buffer.FromByteOrder(nim->byteorder == kBigEndian);
  Samples samples = buffer.Take();
  const double slope = nim->scl_slope, inter = nim->scl_inter;
  if (slope != 0 && (slope != 1 || inter != 0)) {
    if (!std::isfinite(slope) || !std::isfinite(inter)) {
      return absl::InvalidArgumentError(
          absl::StrCat(header_path, ": scl_slope ", slope, " / scl_inter ", inter, " are not finite"));
    }
    samples = Rescaled(samples, *type, slope, inter);
  }

  // sform, else qform: the world position of voxel (i, j, k).
  std::optional<std::array<double, 12>> index_to_world;
  const nifti_dmat44* affine = nim->sform_code > 0 ? &nim->sto_xyz : nim->qform_code > 0 ? &nim->qto_xyz : nullptr;
  std::vector<double> origin(dims.size(), 0.0);
  if (affine != nullptr) {
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 4; ++c) {
        if (!std::isfinite(affine->m[r][c])) {
          return absl::InvalidArgumentError(absl::StrCat(header_path, ": the ", nim->sform_code > 0 ? "sform" : "qform",
                                                         " holds a non-finite number"));
        }
      }
    }
    auto& m = index_to_world.emplace();
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 4; ++c) m[static_cast<size_t>(4 * r + c)] = affine->m[r][c];
      origin[static_cast<size_t>(r)] = affine->m[r][3];
    }
  }
  if (dims.size() == 4 && std::isfinite(nim->toffset)) origin[3] = nim->toffset;
  auto volume = io_internal::MakeVolume(dims, std::move(samples), spacing, origin);
  if (!volume.ok()) return io_internal::WithPath(header_path, volume.status());
  std::visit([&](auto& grid) { grid.index_to_world = index_to_world; }, *volume);
  return volume;
}

}  // namespace ariso
