#include "ariso/volumes/dicom_series.h"

#include <gdcmDirectory.h>
#include <gdcmExplicitDataElement.h>
#include <gdcmImage.h>
#include <gdcmImageReader.h>
#include <gdcmImplicitDataElement.h>
#include <gdcmScanner.h>
#include <gdcmTag.h>
#include <gdcmTrace.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <mutex>
#include <optional>
#include <vector>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"
#include "ariso/base/status_macros.h"
#include "ariso/volumes/dicom_structure.h"
#include "ariso/volumes/file_bytes.h"
#include "ariso/volumes/isolated_read.h"

namespace ariso {
namespace {

const gdcm::Tag kSeriesUid(0x0020, 0x000e), kSeriesDescription(0x0008, 0x103e), kPosition(0x0020, 0x0032),
    kOrientation(0x0020, 0x0037), kRows(0x0028, 0x0010), kColumns(0x0028, 0x0011), kPixelSpacing(0x0028, 0x0030);
const gdcm::Tag kScanned[] = {kSeriesUid, kSeriesDescription, kPosition, kOrientation, kRows, kColumns, kPixelSpacing};

using Vec3 = std::array<double, 3>;

double Dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
Vec3 Cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

// A DICOM multi-value ("1.5\2\-3"): the numbers, or none when one is not.
std::vector<double> Numbers(const char* value) {
  std::vector<double> out;
  if (value == nullptr) return out;
  for (absl::string_view part : absl::StrSplit(value, '\\')) {
    double v = 0;
    if (!absl::SimpleAtod(absl::StripAsciiWhitespace(part), &v) || !std::isfinite(v)) return {};
    out.push_back(v);
  }
  return out;
}

std::string Text(const char* value) { return value == nullptr ? "" : std::string(absl::StripAsciiWhitespace(value)); }

struct Slice {
  std::string file;
  Vec3 position;
  double along = 0;  // position . normal
};

// The stored type of a slice's samples.
absl::StatusOr<ScalarType> StoredType(const gdcm::PixelFormat& pf, const std::string& file) {
  if (pf.GetSamplesPerPixel() != 1) {
    return absl::InvalidArgumentError(
        absl::StrCat(file, ": ", pf.GetSamplesPerPixel(), " samples per pixel (color); ariso reads grayscale series"));
  }
  const bool is_signed = pf.GetPixelRepresentation() == 1;
  switch (pf.GetBitsAllocated()) {
    case 8: return is_signed ? ScalarType::kInt8 : ScalarType::kUint8;
    case 16: return is_signed ? ScalarType::kInt16 : ScalarType::kUint16;
    case 32:
      if (pf.GetScalarType() == gdcm::PixelFormat::FLOAT32) return ScalarType::kFloat32;
      return is_signed ? ScalarType::kInt32 : ScalarType::kUint32;
    default:
      return absl::InvalidArgumentError(
          absl::StrCat(file, ": ", pf.GetBitsAllocated(), " bits allocated per sample; ariso reads 8, 16 and 32"));
  }
}

// Keeps the low `bits` of integer samples, sign-extended when signed.
void MaskToBitsStored(Samples& samples, int bits) {
  std::visit(
      [bits](auto& v) {
        using T = typename std::decay_t<decltype(v)>::value_type;
        if constexpr (std::is_integral_v<T>) {
          if (bits <= 0 || bits >= static_cast<int>(8 * sizeof(T))) return;
          using U = std::make_unsigned_t<T>;
          const U mask = static_cast<U>((U{1} << bits) - 1), sign = static_cast<U>(U{1} << (bits - 1));
          for (T& x : v) {
            U u = static_cast<U>(static_cast<U>(x) & mask);
            if constexpr (std::is_signed_v<T>) {
              if (u & sign) u = static_cast<U>(u | static_cast<U>(~mask));
            }
            x = static_cast<T>(u);
          }
        }
      },
      samples);
}

// Rescale slope and intercept per slice (DICOM's modality LUT).
absl::StatusOr<Samples> Rescaled(Samples stored, const std::vector<std::pair<double, double>>& rescale,
                                 int64_t slice_samples) {
  const bool identity =
      std::all_of(rescale.begin(), rescale.end(), [](auto r) { return r.first == 1 && r.second == 0; });
  if (identity) return stored;
  for (const auto& [slope, intercept] : rescale) {
    if (!std::isfinite(slope) || !std::isfinite(intercept) || slope == 0) {
      return absl::InvalidArgumentError(
          absl::StrCat("Rescale Slope ", slope, " / Intercept ", intercept, " do not give values"));
    }
  }
  return std::visit(
      [&](const auto& v) -> Samples {
        // slope * stored + intercept into `out`, slice by slice; false as
        // soon as a value does not fit Out.
        const auto fill = [&](auto& out) {
          using Out = typename std::decay_t<decltype(out)>::value_type;
          out.resize(v.size());
          const auto n = static_cast<size_t>(slice_samples);
          for (size_t s = 0; s < rescale.size(); ++s) {
            const auto [slope, intercept] = rescale[s];
            for (size_t i = s * n; i < (s + 1) * n; ++i) {
              const double x = slope * static_cast<double>(v[i]) + intercept;
              if constexpr (std::is_integral_v<Out>) {
                if (x < std::numeric_limits<Out>::min() || x > std::numeric_limits<Out>::max()) return false;
              }
              out[i] = static_cast<Out>(x);
            }
          }
          return true;
        };
        using T = typename std::decay_t<decltype(v)>::value_type;
        if (std::is_integral_v<T> && std::all_of(rescale.begin(), rescale.end(), [](auto r) {
              return r.first == 1 && r.second == std::round(r.second);
            })) {
          std::vector<int16_t> hu;
          if (fill(hu)) return hu;
        }
        std::vector<float> out;
        fill(out);
        return out;
      },
      stored);
}

// What GDCM's scanner reads of the tags above, file by file (so that a
// file it dies on is named): the files it takes for DICOM and their values.
struct ScannedHeaders {
  std::map<std::string, std::map<gdcm::Tag, std::string>> values;
  // The tag's value, or nullptr when the file does not have it.
  const char* Get(const std::string& file, const gdcm::Tag& tag) const {
    const auto& v = values.at(file);
    const auto it = v.find(tag);
    return it == v.end() ? nullptr : it->second.c_str();
  }
};

absl::StatusOr<ScannedHeaders> ScanHeaders(const std::vector<std::string>& files) {
  ScannedHeaders out;
  for (const std::string& file : files) {
    io_internal::NoteReading(file);
    gdcm::Scanner scanner;
    for (const gdcm::Tag& t : kScanned) scanner.AddTag(t);
    if (!scanner.Scan({file})) return absl::InvalidArgumentError(absl::StrCat(file, ": GDCM could not scan it"));
    if (!scanner.IsKey(file.c_str())) continue;  // not a DICOM file to GDCM
    auto& values = out.values[file];
    for (const gdcm::Tag& t : kScanned) {
      if (const char* v = scanner.GetValue(file.c_str(), t)) values[t] = v;
    }
  }
  return out;
}

// The folder's DICOM Part 10 files; files without "DICM" after their
// preamble are not DICOM and are left out. A file that claims to be one
// but is malformed is an error that names it.
absl::StatusOr<std::vector<std::string>> WellFormedDicomFiles(const std::vector<std::string>& files) {
  std::vector<std::string> dicom;
  std::string head(132, '\0');
  for (const std::string& file : files) {
    ARISO_ASSIGN_OR_RETURN(io_internal::InputFile in, io_internal::InputFile::Open(file));
    ARISO_ASSIGN_OR_RETURN(const int64_t n, in.Read(head.data(), static_cast<int64_t>(head.size())));
    if (!IsDicomPart10(absl::string_view(head).substr(0, static_cast<size_t>(n)))) continue;
    ARISO_ASSIGN_OR_RETURN(const std::string bytes, ReadFileBytes(file));
    const absl::Status structure = CheckDicomStructure(bytes);
    if (!structure.ok()) return io_internal::WithPath(file, structure);
    dicom.push_back(file);
  }
  return dicom;
}

// The DICOM files of the folder in one series, and the series' description
// (Series Description of its last file, in file name order).
struct SeriesFiles {
  std::vector<std::string> files;
  std::string description;
};
using SeriesByUid = std::map<std::string, SeriesFiles>;  // "" for files without a UID

// Phase 1: the scanned files grouped by Series Instance UID.
SeriesByUid GroupBySeries(const ScannedHeaders& scanned) {
  SeriesByUid series;
  for (const auto& [file, values] : scanned.values) {
    SeriesFiles& s = series[Text(scanned.Get(file, kSeriesUid))];
    s.files.push_back(file);
    s.description = Text(scanned.Get(file, kSeriesDescription));
  }
  return series;
}

// The series for an error message: "UID: N file(s), "description"; ...".
std::string ListSeries(const SeriesByUid& series) {
  std::vector<std::string> lines;
  for (const auto& [uid, s] : series) {
    lines.push_back(absl::StrCat(uid.empty() ? "(no Series Instance UID)" : uid, ": ", s.files.size(), " file(s)",
                                 s.description.empty() ? "" : absl::StrCat(", \"", s.description, "\"")));
  }
  return absl::StrJoin(lines, "; ");
}

// Phase 2: the UID of the series to read: `wanted` (ReadOptions::dicom_series)
// when given, NotFound when the folder does not hold it; else the folder's
// only series, InvalidArgument listing them when it holds several. An error
// too when it holds no DICOM file among its `folder_files` files.
absl::StatusOr<std::string> ChooseSeries(const std::string& folder, size_t folder_files, const SeriesByUid& series,
                                         const std::string& wanted) {
  if (series.empty()) {
    return absl::InvalidArgumentError(
        absl::StrCat(folder, ": no DICOM file among its ", folder_files, " files (a series is read from its folder)"));
  }
  if (wanted.empty()) {
    if (series.size() > 1) {
      return absl::InvalidArgumentError(absl::StrCat(folder, ": ", series.size(),
                                                     " series in the folder; pick one with its UID (--series UID, "
                                                     "or `series` in the catalog): ",
                                                     ListSeries(series)));
    }
    return series.begin()->first;
  }
  if (!series.contains(wanted)) {
    return absl::NotFoundError(
        absl::StrCat(folder, ": no series ", wanted, " in the folder; it holds ", ListSeries(series)));
  }
  return wanted;
}

// The slices of a series in file name order, and the orientation they share
// (Image Orientation (Patient): row direction, then column direction).
struct PlacedSlices {
  std::vector<Slice> slices;
  std::vector<double> orientation;
};

// Phase 3: each file's position, from the headers; InvalidArgument naming
// the file when one has no valid position or orientation, or when its
// orientation or its rows and columns differ from the first file's.
absl::StatusOr<PlacedSlices> PlaceSlices(const std::vector<std::string>& files, const ScannedHeaders& scanned) {
  PlacedSlices placed;
  std::vector<Slice>& slices = placed.slices;
  std::vector<double>& orientation = placed.orientation;
  std::string rows, columns;
  for (const std::string& file : files) {
    const std::vector<double> position = Numbers(scanned.Get(file, kPosition));
    const std::vector<double> o = Numbers(scanned.Get(file, kOrientation));
    if (position.size() != 3 || o.size() != 6) {
      return absl::InvalidArgumentError(
          absl::StrCat(file, ": no valid Image Position / Orientation (Patient), so its place is unknown"));
    }
    const std::string r = Text(scanned.Get(file, kRows)), c = Text(scanned.Get(file, kColumns));
    if (slices.empty()) {
      orientation = o;
      rows = r;
      columns = c;
    } else {
      for (int k = 0; k < 6; ++k) {
        if (std::abs(o[static_cast<size_t>(k)] - orientation[static_cast<size_t>(k)]) > 1e-4) {
          return absl::InvalidArgumentError(
              absl::StrCat(file, ": its Image Orientation differs from ", slices[0].file, "'s (mixed series?)"));
        }
      }
      if (r != rows || c != columns) {
        return absl::InvalidArgumentError(absl::StrCat(file, ": ", c, " x ", r, " pixels, but ", slices[0].file,
                                                       " has ", columns, " x ", rows, " (mixed series?)"));
      }
    }
    slices.push_back({file, {position[0], position[1], position[2]}, 0});
  }
  return placed;
}

// The geometry of a series: its slices sorted along the slice normal with
// equal gaps, and the grid's axes and spacing in the patient's coordinates.
struct Stack {
  std::vector<Slice> slices;  // by `along`
  Vec3 row_dir, col_dir, normal;
  double dx = 1, dy = 1, dz = 0;  // mm between columns, rows and slices
};

// Phase 4: the slices sorted along the normal (row x column direction), the
// spacing (Pixel Spacing of the first sorted slice, 1 when absent; the median
// gap between slices). InvalidArgument for a degenerate orientation, a single
// slice (series `uid` of `folder`), two slices at one position, a gap
// unlike the median (a missing slice) and a stack that is not perpendicular
// to its slices (gantry tilt).
absl::StatusOr<Stack> SortSlices(const std::string& folder, const std::string& uid, PlacedSlices placed,
                                 const ScannedHeaders& scanned) {
  const std::vector<double>& orientation = placed.orientation;
  Stack stack;
  stack.slices = std::move(placed.slices);
  stack.row_dir = {orientation[0], orientation[1], orientation[2]};
  stack.col_dir = {orientation[3], orientation[4], orientation[5]};
  std::vector<Slice>& slices = stack.slices;
  Vec3& normal = stack.normal;
  normal = Cross(stack.row_dir, stack.col_dir);
  const double length = std::sqrt(Dot(normal, normal));
  if (!(length > 0.5))
    return absl::InvalidArgumentError(absl::StrCat(slices[0].file, ": degenerate Image Orientation"));
  for (double& x : normal) x /= length;
  if (slices.size() < 2) {
    return absl::InvalidArgumentError(
        absl::StrCat(folder, ": series ", uid, " has one slice, a 2D image; ariso needs a stack of slices"));
  }
  for (Slice& s : slices) s.along = Dot(s.position, normal);
  std::sort(slices.begin(), slices.end(), [](const Slice& a, const Slice& b) { return a.along < b.along; });
  // The spacing is the median gap; a gap unlike it is the error reported.
  std::vector<double> gaps;
  for (size_t k = 0; k + 1 < slices.size(); ++k) gaps.push_back(slices[k + 1].along - slices[k].along);
  std::nth_element(gaps.begin(), gaps.begin() + static_cast<ptrdiff_t>(gaps.size() / 2), gaps.end());
  const double dz = gaps[gaps.size() / 2];
  for (size_t k = 0; k + 1 < slices.size(); ++k) {
    const Slice &a = slices[k], &b = slices[k + 1];
    const double gap = b.along - a.along;
    if (gap < 1e-4) {
      return absl::InvalidArgumentError(
          absl::StrCat(b.file, " and ", a.file, " are at one position along the slice normal (duplicate slices?)"));
    }
    if (std::abs(gap - dz) > std::max(1e-3 * dz, 1e-4)) {
      return absl::InvalidArgumentError(absl::StrCat(folder, ": unequal slice spacing: ", gap, " mm from ", a.file,
                                                     " to ", b.file, ", ", dz,
                                                     " mm elsewhere (a missing slice?); ariso needs equal spacing"));
    }
    const Vec3 d{b.position[0] - a.position[0], b.position[1] - a.position[1], b.position[2] - a.position[2]};
    const Vec3 off{d[0] - gap * normal[0], d[1] - gap * normal[1], d[2] - gap * normal[2]};
    if (std::sqrt(Dot(off, off)) > 1e-3 * gap + 1e-4) {
      return absl::InvalidArgumentError(
          absl::StrCat(b.file, ": the stack is not perpendicular to its slices (gantry ", "tilt?): not supported"));
    }
  }
  const std::vector<double> pixel_spacing = Numbers(scanned.Get(slices[0].file, kPixelSpacing));
  stack.dy = pixel_spacing.size() == 2 && pixel_spacing[0] > 0 ? pixel_spacing[0] : 1.0;
  stack.dx = pixel_spacing.size() == 2 && pixel_spacing[1] > 0 ? pixel_spacing[1] : 1.0;
  stack.dz = dz;
  return stack;
}

// The samples of a series as stored, slice after slice, and what turns them
// into values.
struct StoredPixels {
  std::vector<int64_t> dims;  // columns, rows, slices
  Samples samples;
  int bits_stored = 0;                             // of the first slice
  std::vector<std::pair<double, double>> rescale;  // slope, intercept per slice
};

// Phase 5: the pixel data of the sorted slices, decoded by GDCM into one
// buffer (at most options.max_bytes; progress "read"). DataLoss naming the
// file for one GDCM cannot read or decode, or whose data are cut off;
// InvalidArgument for a color or multi-frame image, or a slice of another
// size or type than the first.
absl::StatusOr<StoredPixels> ReadPixels(const std::vector<Slice>& slices, const ReadOptions& options) {
  StoredPixels pixels;
  std::vector<int64_t>& dims = pixels.dims;
  std::optional<io_internal::SampleBuffer> buffer;
  std::optional<io_internal::ReadProgress> progress;
  ScalarType type = ScalarType::kUint8;
  int64_t slice_bytes = 0;
  for (const Slice& s : slices) {
    io_internal::NoteReading(s.file);
    gdcm::ImageReader reader;
    reader.SetFileName(s.file.c_str());
    if (!reader.Read()) return absl::DataLossError(absl::StrCat(s.file, ": GDCM cannot read it as an image"));
    // GDCM pads a cut-off Pixel Data element (and only warns): the file must
    // hold every element its header and lengths announce.
    const gdcm::File& file = reader.GetFile();
    const gdcm::DataSet& data = file.GetDataSet();
    const uint64_t needed =
        file.GetHeader().GetFullLength() + (file.GetHeader().GetDataSetTransferSyntax().IsImplicit()
                                                ? static_cast<uint64_t>(data.GetLength<gdcm::ImplicitDataElement>())
                                                : static_cast<uint64_t>(data.GetLength<gdcm::ExplicitDataElement>()));
    std::error_code ec;
    const uintmax_t size = std::filesystem::file_size(s.file, ec);
    if (ec || size < needed) {
      return absl::DataLossError(
          absl::StrCat(s.file, ": truncated: its data elements need ", needed, " bytes, the file has ", size));
    }
    const gdcm::Image& image = reader.GetImage();
    ARISO_ASSIGN_OR_RETURN(const ScalarType t, StoredType(image.GetPixelFormat(), s.file));
    const auto cols = static_cast<int64_t>(image.GetDimension(0)), rows_n = static_cast<int64_t>(image.GetDimension(1));
    if (image.GetNumberOfDimensions() == 3 && image.GetDimension(2) > 1) {
      return absl::InvalidArgumentError(absl::StrCat(s.file, ": a multi-frame image; ariso reads series of slices"));
    }
    if (!buffer) {
      type = t;
      pixels.bits_stored = image.GetPixelFormat().GetBitsStored();
      dims = {cols, rows_n, static_cast<int64_t>(slices.size())};
      ARISO_ASSIGN_OR_RETURN(const int64_t total, io_internal::CheckedSampleBytes(dims, type, options.max_bytes));
      slice_bytes = total / dims[2];
      buffer.emplace(type, total);
      progress.emplace(options.monitor, total);
    } else if (t != type || cols != dims[0] || rows_n != dims[1]) {
      return absl::InvalidArgumentError(absl::StrCat(s.file, ": ", cols, " x ", rows_n, " ", std::string(ScalarName(t)),
                                                     " pixels, unlike the series' ", dims[0], " x ", dims[1], " ",
                                                     std::string(ScalarName(type))));
    }
    if (static_cast<int64_t>(image.GetBufferLength()) != slice_bytes) {
      return absl::DataLossError(absl::StrCat(s.file, ": its pixel data hold ", image.GetBufferLength(),
                                              " bytes, not the ", slice_bytes, " its header gives"));
    }
    char* dst = buffer->Reserve(slice_bytes);
    if (!image.GetBuffer(dst)) {
      return absl::DataLossError(absl::StrCat(s.file, ": GDCM cannot decode its pixel data (transfer syntax ",
                                              image.GetTransferSyntax().GetString(), ")"));
    }
    buffer->Commit(slice_bytes);
    ARISO_RETURN_IF_ERROR(progress->Update(buffer->filled_bytes()));
    pixels.rescale.emplace_back(image.GetSlope(), image.GetIntercept());
  }
  pixels.samples = buffer->Take();
  return pixels;
}

// Phase 6: the volume: samples masked to Bits Stored and rescaled
// (Rescaled), the stack's spacing, the first slice's position as origin and
// Grid::index_to_world from the slice axes. Errors name the folder.
absl::StatusOr<Volume> SeriesVolume(const std::string& folder, const Stack& stack, StoredPixels pixels) {
  const std::vector<int64_t>& dims = pixels.dims;
  MaskToBitsStored(pixels.samples, pixels.bits_stored);
  auto rescaled = Rescaled(std::move(pixels.samples), pixels.rescale, dims[0] * dims[1]);
  if (!rescaled.ok()) return io_internal::WithPath(folder, rescaled.status());

  const Vec3& p0 = stack.slices[0].position;
  const double dx = stack.dx, dy = stack.dy, dz = stack.dz;
  auto volume = io_internal::MakeVolume(dims, std::move(*rescaled), std::vector<double>{dx, dy, dz},
                                        std::vector<double>{p0[0], p0[1], p0[2]});
  if (!volume.ok()) return io_internal::WithPath(folder, volume.status());
  std::array<double, 12> m{};
  for (size_t r = 0; r < 3; ++r) {
    m[4 * r + 0] = dx * stack.row_dir[r];
    m[4 * r + 1] = dy * stack.col_dir[r];
    m[4 * r + 2] = dz * stack.normal[r];
    m[4 * r + 3] = p0[r];
  }
  std::get<Grid<3>>(*volume).index_to_world = m;
  return volume;
}

// The series of `files` (the well-formed DICOM files of `folder`, which
// holds `folder_files` files), read here by GDCM (ReadDicomSeries runs
// this in a child): the phases above in order.
absl::StatusOr<Volume> ReadSeries(const std::string& folder, const std::vector<std::string>& files, size_t folder_files,
                                  const ReadOptions& options) {
  static std::once_flag quiet;  // GDCM's warnings and errors on stderr: ours say it
  std::call_once(quiet, [] {
    gdcm::Trace::WarningOff();
    gdcm::Trace::ErrorOff();
    gdcm::Trace::DebugOff();
  });
  ARISO_ASSIGN_OR_RETURN(const ScannedHeaders scanned, ScanHeaders(files));
  const SeriesByUid series = GroupBySeries(scanned);
  ARISO_ASSIGN_OR_RETURN(const std::string uid, ChooseSeries(folder, folder_files, series, options.dicom_series));
  ARISO_ASSIGN_OR_RETURN(PlacedSlices placed, PlaceSlices(series.at(uid).files, scanned));
  ARISO_ASSIGN_OR_RETURN(const Stack stack, SortSlices(folder, uid, std::move(placed), scanned));
  ARISO_ASSIGN_OR_RETURN(StoredPixels pixels, ReadPixels(stack.slices, options));
  return SeriesVolume(folder, stack, std::move(pixels));
}

}  // namespace

absl::StatusOr<Volume> ReadDicomSeries(const std::string& folder, const ReadOptions& options) {
  std::error_code ec;
  if (!std::filesystem::is_directory(folder, ec)) {
    return absl::NotFoundError(absl::StrCat(folder, ": not a folder (a DICOM series is read from its folder)"));
  }
  gdcm::Directory directory;
  directory.Load(folder, /*recursive=*/false);
  const gdcm::Directory::FilenamesType& all_files = directory.GetFilenames();
  // GDCM sees only files that pass our walk of their structure
  // (dicom_structure.h), and only in a child: its assertions abort on some
  // malformed files, and on damaged compressed data.
  ARISO_ASSIGN_OR_RETURN(const std::vector<std::string> files, WellFormedDicomFiles(all_files));
  return ReadIsolated(
      folder, [&](const ReadOptions& o) { return ReadSeries(folder, files, all_files.size(), o); }, options);
}

}  // namespace ariso
