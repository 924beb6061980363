#include "cli_common.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <mutex>

#include "absl/strings/str_cat.h"
#include "ariso/base/status_macros.h"
#include "ariso/base/synthetic.h"
#include "ariso/volumes/raw.h"
#include "ariso/volumes/volume_io.h"

namespace ariso::cli {

std::optional<int> ParseArguments(CLI::App& app, int argc, char** argv, const char* program) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "%s: %s (see --help)\n", program, e.what());
    return 2;
  }
  return std::nullopt;
}

void AddPartitionOptions(CLI::App* app, PipelineArgs* args) {
  app->add_option("--max-box", args->max_box, "Largest box side in voxels, a power of two up to 32")
      ->capture_default_str()
      ->check(CLI::Range(1, 32));
  app->add_option("--ratio", args->ratio, "Largest ratio between the sides of a box")
      ->capture_default_str()
      ->check(CLI::Range(1, 1 << 20));
  app->add_option("--min-component", args->min_component,
                  "Cleanup: connected + and - regions with fewer vertices change sign (0: none)")
      ->capture_default_str()
      ->check(CLI::Range(int64_t{0}, int64_t{1} << 40));
  app->add_option("--move-rule", args->move_rule,
                  "Which hanging-vertex moves that change a vertex's sign (for some isovalue of the band) adaptive "
                  "extraction accepts: checked (those after which the surface stays manifold for every isovalue of "
                  "the band and, without a band, keeps the full-resolution topology), strict (none: refine instead) "
                  "or paper (all; can give non-manifold edges). strict and paper are there for comparison")
      ->transform(CLI::CheckedTransformer(
          std::map<std::string, MoveRule>{
              {"checked", MoveRule::kChecked}, {"strict", MoveRule::kStrict}, {"paper", MoveRule::kPaper}},
          CLI::ignore_case))
      ->default_str("checked");
  app->add_option("--max-error", args->max_error,
                  "Error bound in voxels: without --band and --min-component (3D), refine until every vertex of "
                  "the surface lies within this of the full-resolution surface and every vertex of that one "
                  "within this of the surface, as --error measures; otherwise merge a box only where a "
                  "first-order estimate from the samples stays within it (docs/adaptive.md); 0: none")
      ->capture_default_str()
      ->check(CLI::Validator(
          [](const std::string& text) {
            double v = 0;
            return absl::SimpleAtod(text, &v) && std::isfinite(v) && v >= 0
                       ? std::string()
                       : std::string("--max-error wants a finite number of voxels >= 0, got '") + text + "'";
          },
          "VOXELS"));
}

void AddSurfaceOptions(CLI::App* app, PipelineArgs* args) {
  app->add_flag("--full", args->full,
                "Full resolution: one patch per grid cube. Default: adaptive resolution (docs/design.md §2): merged "
                "monotonic boxes, crack-free, and without --band/--min-component the same topology");
  AddPartitionOptions(app, args);
  app->add_flag("--normals", args->normals, "Add vertex normals from the field's gradient");
}

void AddRawOptions(CLI::App* app, RawArgs* raw) {
  app->add_option("--raw-dims", raw->dims,
                  "Headerless raw input: vertex counts, e.g. 64,64,93 (x fastest; 4 values for 4D)")
      ->delimiter(',')
      ->group("Raw input");
  app->add_option("--raw-type", raw->type, "Raw sample type: uint8 int8 uint16 int16 uint32 int32 float32 float64")
      ->group("Raw input");
  app->add_flag("--raw-big-endian", raw->big_endian, "Raw samples are big-endian (default little)")->group("Raw input");
  app->add_option("--raw-header-bytes", raw->header_bytes, "Bytes to skip at the start of a raw file")
      ->check(CLI::NonNegativeNumber)
      ->group("Raw input");
  app->add_option("--raw-spacing", raw->spacing, "Raw voxel spacing per axis, e.g. 1,1,1.5")
      ->delimiter(',')
      ->group("Raw input");
  app->add_option("--series", raw->dicom_series,
                  "Series Instance UID to read when the input folder holds several DICOM series")
      ->group("DICOM input");
  app->add_option("--level", raw->zarr_level,
                  "OME-Zarr group input: the multiscale level to read (0, the default, is the full resolution)")
      ->check(CLI::NonNegativeNumber)
      ->group("Zarr input");
}

namespace {

ReadOptions ReadOptionsOf(const RawArgs& raw, const Monitor* monitor) {
  ReadOptions options;
  options.monitor = monitor;
  options.dicom_series = raw.dicom_series;
  options.zarr_level = raw.zarr_level;
  return options;
}

// The raw layout of the options, or nullopt when they name none.
absl::StatusOr<std::optional<RawFormat>> RawFormatOf(const RawArgs& raw) {
  if (raw.dims.empty() && raw.type.empty()) return std::nullopt;
  if (raw.dims.empty() || raw.type.empty()) {
    return absl::InvalidArgumentError("a raw file needs both --raw-dims and --raw-type");
  }
  RawFormat format;
  format.dims = raw.dims;
  ARISO_ASSIGN_OR_RETURN(format.type, ParseScalarType(raw.type));
  format.big_endian = raw.big_endian;
  format.header_bytes = raw.header_bytes;
  format.spacing = raw.spacing;
  return format;
}

}  // namespace

absl::StatusOr<Volume> LoadVolume(const std::string& spec, const RawArgs& raw, const Monitor* monitor) {
  if (IsSyntheticSpec(spec)) return ParseSyntheticSpec(spec);
  const ReadOptions options = ReadOptionsOf(raw, monitor);
  ARISO_ASSIGN_OR_RETURN(const std::optional<RawFormat> format, RawFormatOf(raw));
  if (format) return ReadRaw(spec, *format, options);
  return ReadVolume(spec, options);
}

absl::StatusOr<std::unique_ptr<VolumeSource>> OpenSource(const std::string& spec, const RawArgs& raw,
                                                         const Monitor* monitor) {
  const ReadOptions options = ReadOptionsOf(raw, monitor);
  ARISO_ASSIGN_OR_RETURN(const std::optional<RawFormat> format, RawFormatOf(raw));
  if (format) return OpenRawSource(spec, *format, options);
  return OpenVolumeSource(spec, options);
}

TerminalProgress::TerminalProgress() : enabled_(isatty(STDERR_FILENO) == 1) {}

TerminalProgress::~TerminalProgress() {
  if (dirty_) std::fprintf(stderr, "\r\033[K");
}

void TerminalProgress::Progress(std::string_view stage, double fraction) const {
  if (!enabled_) return;
  std::lock_guard<std::mutex> lock(mutex_);
  std::fprintf(stderr, "\r\033[K  %-10.*s %3d%%", static_cast<int>(stage.size()), stage.data(),
               static_cast<int>(fraction * 100));
  std::fflush(stderr);
  dirty_ = true;
}

ThreadLimit::ThreadLimit(int threads) {
  if (threads > 0) {
    control_ = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                     static_cast<size_t>(threads));
  }
}

int Fail(const absl::Status& status) { return Fail(std::string(status.message())); }

int Fail(const std::string& message) {
  std::string line = message;
  for (char& c : line) {
    if (c == '\n') c = ' ';
  }
  std::fprintf(stderr, "ariso: %s\n", line.c_str());
  return 1;
}

absl::Status WriteText(const std::string& path, const std::string& text) {
  if (path == "-") {
    std::cout << text << std::flush;
    return absl::OkStatus();
  }
  std::ofstream out(path, std::ios::binary);
  out << text;
  out.close();
  if (!out) return absl::UnavailableError(absl::StrCat("cannot write ", path));
  return absl::OkStatus();
}

absl::StatusOr<Band> ParseBand(const std::string& text) {
  std::vector<double> ends;
  if (!ParseList(text, ':', &ends) || ends.size() != 2) {
    return absl::InvalidArgumentError(absl::StrCat("--band wants LO:HI (two numbers), not '", text, "'"));
  }
  const Band band{ends[0], ends[1]};
  ARISO_RETURN_IF_ERROR(CheckBand(band));
  return band;
}

absl::StatusOr<std::pair<std::vector<int64_t>, std::vector<int64_t>>> ParseRoi(const std::string& text) {
  const std::vector<std::string> corners = absl::StrSplit(text, ':');
  std::pair<std::vector<int64_t>, std::vector<int64_t>> roi;
  const bool ok = corners.size() == 2 && ParseList(corners[0], ',', &roi.first) &&
                  ParseList(corners[1], ',', &roi.second) && roi.first.size() == roi.second.size();
  if (!ok) {
    return absl::InvalidArgumentError(
        absl::StrCat("--roi wants X0,Y0,Z0[,T0]:X1,Y1,Z1[,T1] (grid vertex coordinates), not '", text, "'"));
  }
  return roi;
}

void AddDracoOptions(CLI::App* app, DracoOptions* draco) {
  app->add_option("--draco-bits", draco->position_bits, "Draco position quantization bits (.drc, .glb)")
      ->capture_default_str()
      ->check(CLI::Range(1, 30));
  app->add_option("--draco-speed", draco->speed,
                  "Draco speed 0 (smallest) .. 10 (fastest to encode, ~6x the bytes); 8 is smaller than 5 and faster "
                  "to decode (.drc, .glb)")
      ->capture_default_str()
      ->check(CLI::Range(0, 10));
}

absl::StatusOr<IsosurfaceRequest> RequestOf(const PipelineArgs& args, double isovalue) {
  IsosurfaceRequest r;
  r.isovalue = isovalue;
  r.normals = args.normals;
  r.full = args.full;
  if (!args.band.empty()) {
    ARISO_ASSIGN_OR_RETURN(r.band, ParseBand(args.band));
  }
  if (!args.roi.empty()) {
    ARISO_ASSIGN_OR_RETURN(auto roi, ParseRoi(args.roi));
    r.roi_lo = std::move(roi.first);
    r.roi_hi = std::move(roi.second);
  }
  r.min_component = args.min_component;
  r.max_box = args.max_box;
  r.ratio = args.ratio;
  r.move_rule = args.move_rule;
  r.max_error = args.max_error;
  return r;
}

}  // namespace ariso::cli
