// Shared pieces of the `ariso` and `ariso-client` command lines: loading a
// volume argument, band and ROI arguments, progress on a terminal, thread
// limits, error reporting.
#pragma once

#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

#include <tbb/global_control.h>
#include <CLI/CLI.hpp>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_split.h"
#include "absl/strings/string_view.h"
#include "ariso/base/band.h"
#include "ariso/base/grid.h"
#include "ariso/base/monitor.h"
#include "ariso/base/move_rule.h"
#include "ariso/extract/isosurface.h"
#include "ariso/meshes/draco_codec.h"
#include "ariso/volumes/volume_source.h"

namespace ariso::cli {

// Splits `text` at `sep` and parses every piece as a number (T = double or
// int64_t) into `out`; false when a piece is not one.
template <class T>
bool ParseList(absl::string_view text, char sep, std::vector<T>* out) {
  out->clear();
  for (const absl::string_view piece : absl::StrSplit(text, sep)) {
    T v{};
    bool ok;
    if constexpr (std::is_floating_point_v<T>) {
      ok = absl::SimpleAtod(piece, &v);
    } else {
      ok = absl::SimpleAtoi(piece, &v);
    }
    if (!ok) return false;
    out->push_back(v);
  }
  return true;
}

// --band "LO:HI" (a valid band).
absl::StatusOr<Band> ParseBand(const std::string& text);
// --roi "X0,Y0,Z0[,T0]:X1,Y1,Z1[,T1]": the two corners.
absl::StatusOr<std::pair<std::vector<int64_t>, std::vector<int64_t>>> ParseRoi(const std::string& text);

// The pipeline's options as `ariso extract`, `ariso interval` and
// `ariso-client extract` and `prepare` take them: an IsosurfaceRequest but
// its isovalue, with the band and the ROI as typed.
struct PipelineArgs {
  std::string band, roi;  // "LO:HI", "X0,Y0,Z0[,T0]:X1,Y1,Z1[,T1]"; empty: none
  bool full = false;
  bool normals = false;
  int64_t min_component = 0;
  int max_box = IsosurfaceRequest{}.max_box;
  int ratio = IsosurfaceRequest{}.ratio;
  MoveRule move_rule = MoveRule::kChecked;
  double max_error = 0;
};
// --max-box --ratio --min-component --move-rule --max-error: what the
// partition depends on beyond the band and the ROI (which each command words
// for itself: an interval volume's band is in units of f - Sj).
void AddPartitionOptions(CLI::App* app, PipelineArgs* args);
// --full, --normals and the partition options.
void AddSurfaceOptions(CLI::App* app, PipelineArgs* args);
// --draco-bits and --draco-speed into `draco`.
void AddDracoOptions(CLI::App* app, DracoOptions* draco);
// The request of these options at `isovalue`; InvalidArgument for a band or
// ROI that does not parse.
absl::StatusOr<IsosurfaceRequest> RequestOf(const PipelineArgs& args, double isovalue);

// Options that say how to read a headerless raw file.
struct RawArgs {
  std::vector<int64_t> dims;
  std::string type;
  bool big_endian = false;
  int64_t header_bytes = 0;
  std::vector<double> spacing;
  std::string dicom_series;  // --series: which series of a DICOM folder
  int zarr_level = 0;        // --level: which level of an OME-Zarr group
};
// The raw layout options, --series for DICOM folders and --level for
// OME-Zarr groups.
void AddRawOptions(CLI::App* app, RawArgs* raw);

// A volume argument: a file (NRRD, NIfTI, OpenEXR, or raw with --raw-dims/--raw-type), a Zarr array or
// OME-Zarr group folder, a DICOM series' folder
// or a built-in synthetic volume "synth:NAME[:DIMS[:NOISE[:SEED]]]".
absl::StatusOr<Volume> LoadVolume(const std::string& spec, const RawArgs& raw, const Monitor* monitor);
// The same volume file opened to be read by region (volume_source.h): Zarr
// stores by chunk, uncompressed NRRD and raw files memory-mapped, other
// formats read whole first. Not for synthetic specs (LoadVolume makes them).
absl::StatusOr<std::unique_ptr<VolumeSource>> OpenSource(const std::string& spec, const RawArgs& raw,
                                                         const Monitor* monitor);

// Progress lines on stderr, only when stderr is a terminal:
//   "  read     42%"  rewritten in place, cleared when done.
class TerminalProgress : public Monitor {
 public:
  TerminalProgress();
  ~TerminalProgress() override;
  void Progress(std::string_view stage, double fraction) const override;

 private:
  bool enabled_;
  mutable std::mutex mutex_;
  mutable bool dirty_ = false;
};

// Limits TBB to `threads` (0: all cores) for the lifetime of the object.
class ThreadLimit {
 public:
  explicit ThreadLimit(int threads);

 private:
  std::unique_ptr<tbb::global_control> control_;
};

// Parses the command line of `program`. Returns nothing when it parsed;
// otherwise the exit code: 0 after printing --help, 2 after printing
// "<program>: <reason> (see --help)" on stderr for a bad argument.
std::optional<int> ParseArguments(CLI::App& app, int argc, char** argv, const char* program);

// Prints "ariso: <message>" on one line to stderr; returns the exit code 1.
int Fail(const absl::Status& status);
int Fail(const std::string& message);

// Writes text to a path, or to stdout for "-".
absl::Status WriteText(const std::string& path, const std::string& text);

}  // namespace ariso::cli
