// ariso extract FILE --iso V: an isosurface, its stats, a mesh file; for 4D
// volumes also time slices. ariso interval FILE --isovalues S1,S2,...: the
// interval volume of a 3D volume through the 4D isosurface of its lift.
#include <chrono>
#include <cmath>
#include <cstdio>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "ariso/adaptive/cleanup.h"
#include "ariso/base/resident_memory.h"
#include "ariso/base/status_macros.h"
#include "ariso/base/synthetic.h"
#include "ariso/extract/isosurface.h"
#include "ariso/meshes/draco_codec.h"
#include "ariso/meshes/mesh_io.h"
#include "ariso/meshes/mesh_parts.h"
#include "ariso/product/extract_stats.h"
#include "ariso/product/product.h"
#include "ariso/product/work_estimate.h"
#include "ariso/volumes/zarr.h"
#include "cli_common.h"
#include "commands.h"
#include "stats_json.h"

namespace ariso::cli {
namespace {

struct ExtractArgs : PipelineArgs {
  std::string input;
  RawArgs raw;
  std::optional<double> iso;
  bool error = false;
  std::string out;
  std::string stats;
  int threads = 0;
  DracoOptions draco;  // its normals follow --normals
  std::optional<double> time;
  std::string times;
  // ariso interval
  std::vector<double> isovalues;  // empty for ariso extract
  std::string boundary;
  bool glb_plain = false;
  std::optional<int> brick;  // ariso extract --brick; unset: DefaultZarrBrick for Zarr stores, else 0
  int64_t memory_mb = BrickedOptions{}.memory_bytes >> 20;
};

// Zarr stores are meshed in bricks unless the command line says otherwise
// (docs/bricks.md): a multiple of every max box, and of the usual chunks.
// A brick of about 256^3 samples: 256 cubes a side in 3D, 64 in 4D.
constexpr int DefaultZarrBrick(int dimension) { return dimension == 3 ? 256 : 64; }

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

// Writes a mesh of `grid` to `path` by its extension with the options of the
// command; for Draco, adds what quantization did to `stats`.
template <int D, class V>
absl::Status Write(const Mesh<D>& mesh, const V& grid, const std::string& path, const ExtractArgs& args,
                   ExtractStats& stats) {
  const MeshWriteOptions options{
      .world = true, .normals = args.normals, .index_to_world = grid.index_to_world, .glb_draco = !args.glb_plain};
  if constexpr (D == 3) {
    DracoOptions draco = args.draco;
    draco.normals = args.normals;
    if (!path.ends_with(".drc")) return WriteMesh(mesh, path, options, draco);
    DracoReport report;
    ARISO_RETURN_IF_ERROR(WriteDraco(mesh, path, draco, options.world, &report));
    DracoReport& sum = stats.draco ? *stats.draco : stats.draco.emplace();
    sum.separated += report.separated;
    sum.shared += report.shared;
    return absl::OkStatus();
  } else {
    return WriteMesh(mesh, path, options);
  }
}

// The line that tells what was made.
void PrintSurface(int dimension, double isovalue, uint64_t vertices, uint64_t simplices, double seconds,
                  const char* arrow, const char* out) {
  std::fprintf(stderr, "ariso: %s isosurface at %g: %llu vertices, %llu %s in %.3f s%s%s\n",
               dimension == 3 ? "3D" : "4D", isovalue, static_cast<unsigned long long>(vertices),
               static_cast<unsigned long long>(simplices), dimension == 3 ? "triangles" : "tetrahedra", seconds, arrow,
               out);
}

// Whether the mesh goes to --out brick by brick instead of being held
// (docs/bricks.md): a bricked extraction whose mesh nothing else reads (no
// --stats topology, slices, boundary or --error) to a format written run by
// run.
template <int D>
bool InParts(const ExtractArgs& args, const ExtractQuery& query, const std::array<int64_t, D>& dims) {
  return query.request.brick > 0 && !IsOneBrick<D>(dims, query.request.brick) && !args.out.empty() &&
         args.stats.empty() && args.boundary.empty() && !args.time && args.times.empty() && !args.error &&
         args.isovalues.empty() && WritesChunks(D, args.out);
}

// The bricked extraction written to --out brick by brick (MeshPartsWriter).
template <int D>
int RunInParts(const BrickSource<D>& source, const ValidQuery<D>& valid, const ExtractArgs& args,
               const BrickedOptions& bricked, const TerminalProgress& progress) {
  Mesh<D> frame;
  frame.grid_dims = source.dims;
  frame.spacing = source.spacing;
  frame.origin = source.origin;
  const MeshWriteOptions options{.world = true, .normals = args.normals, .index_to_world = source.index_to_world};
  auto writer = MeshPartsWriter<D>::Open(args.out, frame, options);
  if (!writer.ok()) return Fail(writer.status());
  const MeshParts<D> parts = [&](Mesh<D> part) { return (*writer)->Add(part); };
  const auto iso = ExtractBricked(source, valid.query().request, bricked, &progress, parts);
  if (!iso.ok()) return Fail(iso.status());
  progress.Progress("write", 0.0);
  if (const absl::Status written = (*writer)->Close(); !written.ok()) return Fail(written);
  double seconds = 0;
  for (const auto& stage : iso->seconds) seconds += stage.second;
  PrintSurface(D, valid.query().request.isovalue, (*writer)->vertices(), (*writer)->simplices(), seconds, " -> ",
               args.out.c_str());
  return 0;
}

// --times T0:T1:STEP: T0, T0 + STEP, ... up to T1.
absl::StatusOr<std::vector<double>> ParseTimes(const std::string& text) {
  std::vector<double> v;
  if (!ParseList(text, ':', &v) || v.size() != 3 || !std::isfinite(v[0]) || !std::isfinite(v[1]) ||
      !std::isfinite(v[2])) {
    return absl::InvalidArgumentError(absl::StrCat("--times wants T0:T1:STEP, got '", text, "'"));
  }
  if (v[2] <= 0 || v[1] < v[0]) return absl::InvalidArgumentError("--times wants T0 <= T1 and STEP > 0");
  const double count = std::floor((v[1] - v[0]) / v[2] * (1 + 1e-12)) + 1;
  if (count > 100000)
    return absl::InvalidArgumentError(absl::StrCat("--times asks for ", count, " slices (at most 100000)"));
  std::vector<double> times;
  for (int64_t i = 0; i < static_cast<int64_t>(count); ++i)
    times.push_back(std::min(v[1], v[0] + static_cast<double>(i) * v[2]));
  return times;
}

// out.drc, 7 -> out_0007.drc
std::string NumberedPath(const std::string& path, size_t i) {
  const size_t slash = path.find_last_of('/');
  const size_t dot = path.find_last_of('.');
  const size_t cut = dot == std::string::npos || (slash != std::string::npos && dot < slash) ? path.size() : dot;
  char number[32];
  std::snprintf(number, sizeof number, "_%04zu", i);
  return path.substr(0, cut) + number + path.substr(cut);
}

// The bricks of the command line: --brick, or the default.
int BrickOf(const ExtractArgs& args, int dimension) {
  if (args.brick) return *args.brick;
  const bool brickable = !args.full && args.min_component <= 1 && args.isovalues.empty();
  return brickable && ZarrFolderOf(args.input) ? DefaultZarrBrick(dimension) : 0;
}

// The query of the command line: the isosurface request, the interval
// isovalues of `ariso interval`, --time (--times slices in RunSlices).
absl::StatusOr<ExtractQuery> QueryOf(const ExtractArgs& args, double isovalue, int dimension) {
  ExtractQuery q;
  ARISO_ASSIGN_OR_RETURN(q.request, RequestOf(args, isovalue));
  q.request.brick = BrickOf(args, dimension);
  q.interval_isovalues = args.isovalues;
  q.time = args.time;
  // Without a time, an interval volume's stats describe its boundary, not
  // the tetrahedra (the product then holds both).
  q.boundary = !args.isovalues.empty() && !args.time && (!args.boundary.empty() || !args.stats.empty());
  q.analyze = !args.stats.empty();
  return q;
}

// --times: slices of one 4D extraction (kept in `seams`), written and counted.
template <int D, class V, class Make>
absl::Status RunSlices(const V& grid, ExtractQuery query, const Make& make, const ExtractArgs& args,
                       ExtractStats& stats, const TerminalProgress& progress) {
  ARISO_ASSIGN_OR_RETURN(const std::vector<double> times, ParseTimes(args.times));
  if (args.out.empty()) return absl::InvalidArgumentError("--times needs --out FILE (written as FILE_0000.ext, ...)");
  query.analyze = !args.stats.empty();
  query.boundary = false;
  double slicing = 0, writing = 0, analyzing = 0;
  for (size_t i = 0; i < times.size(); ++i) {
    progress.Progress("slice", static_cast<double>(i) / static_cast<double>(times.size()));
    query.time = times[i];
    ARISO_ASSIGN_OR_RETURN(const ValidQuery<D> valid, ValidateQuery(grid, query));
    ARISO_ASSIGN_OR_RETURN(Product slice, make(valid));
    ExtractStats::Slice s{.time = times[i],
                          .file = NumberedPath(args.out, i),
                          .vertices = slice.stats.vertices,
                          .triangles = slice.stats.triangles,
                          .topology = slice.stats.topology};
    for (const auto& [stage, seconds] : slice.stats.seconds) {
      if (stage == Stage::kSlice) s.seconds = seconds;
      if (stage == Stage::kAnalyze) analyzing += seconds;
    }
    slicing += s.seconds;
    const auto w = std::chrono::steady_clock::now();
    ARISO_RETURN_IF_ERROR(Write(slice.triangles, grid, s.file, args, stats));
    writing += Seconds(w);
    stats.slices.push_back(std::move(s));
  }
  stats.seconds.emplace_back(Stage::kSlice, slicing);
  stats.seconds.emplace_back(Stage::kWrite, writing);
  if (!args.stats.empty()) stats.seconds.emplace_back(Stage::kSliceAnalyze, analyzing);
  return absl::OkStatus();
}

// `grid` is the volume in memory (Grid<D>) or read by region, bricked
// (BrickSource<D>).
template <int D, class V>
int Run(const V& grid, const ExtractArgs& args, double isovalue, double load_seconds,
        std::chrono::steady_clock::time_point start, const TerminalProgress& progress) {
  constexpr bool kInMemory = std::is_same_v<V, Grid<D>>;
  auto query = QueryOf(args, isovalue, D);
  if (!query.ok()) return Fail(query.status());
  const bool interval = !args.isovalues.empty();
  const bool slicing = args.time || !args.times.empty();
  if (slicing && D == 3 && !interval)
    return Fail(std::string("--time and --times slice 4D volumes; this volume is 3D"));
  if (args.error && (D == 4 || interval)) return Fail(std::string("--error measures 3D surfaces only"));
  // One extraction: every slice of --times is cut from the tetrahedra kept here.
  std::shared_ptr<const TetSurface> kept;
  ProductSeams<D> seams;
  seams.tets = [&kept](const Compute<TetSurface>& compute) -> absl::StatusOr<std::shared_ptr<const TetSurface>> {
    if (kept == nullptr) {
      ARISO_ASSIGN_OR_RETURN(TetSurface tets, compute());
      kept = std::make_shared<const TetSurface>(std::move(tets));
    }
    return kept;
  };
  const BrickedOptions bricked{.memory_bytes = args.memory_mb << 20};
  const auto make = [&](const ValidQuery<D>& v) {
    if constexpr (kInMemory) {
      if (v.query().request.brick > 0 && !IsOneBrick<D>(grid.dims, v.query().request.brick)) {
        return MakeProduct(SourceOf(grid), v, bricked, seams.tets, &progress);  // with --memory-mb
      }
      return MakeProduct(grid, v, seams, &progress);
    } else {
      return MakeProduct(grid, v, bricked, seams.tets, &progress);
    }
  };
  const absl::StatusOr<ValidQuery<D>> valid = ValidateQuery(grid, *query);
  if (!valid.ok()) return Fail(valid.status());
  if (InParts<D>(args, *query, grid.dims)) {
    if constexpr (kInMemory) {
      return RunInParts(SourceOf(grid), *valid, args, bricked, progress);
    } else {
      return RunInParts(grid, *valid, args, bricked, progress);
    }
  }
  // With --stats, the working memory: estimated as the server admits it, and
  // measured (the peak resident memory above what the loaded volume left).
  std::optional<WorkEstimate> estimate;
  int64_t resident = -1;
  if (!args.stats.empty()) {
    auto e = [&]() -> absl::StatusOr<WorkEstimate> {
      if constexpr (kInMemory) {
        return EstimateWork(grid, *valid, HeldStages<D>{}, &progress);
      } else {
        return EstimateBrickedWork(grid, *valid, bricked);
      }
    }();
    if (!e.ok()) return Fail(e.status());
    estimate = std::move(*e);
    ReleaseFreeMemory();
    resident = ResidentBytes();
    if (!ResetPeakResident()) resident = -1;
  }
  auto product = make(*valid);
  if (!product.ok()) return Fail(product.status());
  ExtractStats& stats = product->stats;
  stats.work = std::move(estimate);
  double extract_seconds = 0;
  for (const auto& stage : stats.seconds) extract_seconds += stage.second;
  // Bricks add their reads to the load (opening the volume).
  const auto load = std::find_if(stats.seconds.begin(), stats.seconds.end(),
                                 [](const auto& stage) { return stage.first == Stage::kLoad; });
  if (load != stats.seconds.end()) {
    load->second += load_seconds;
  } else {
    stats.seconds.insert(stats.seconds.begin(), {Stage::kLoad, load_seconds});
  }
  if (!args.boundary.empty()) {
    const auto t = std::chrono::steady_clock::now();
    absl::Status written;
    if (query->boundary) {
      written = Write(product->triangles, grid, args.boundary, args, stats);
    } else {  // --time: the boundary from the same tetrahedra, for the file alone
      ExtractQuery boundary = *query;
      boundary.time.reset();
      boundary.boundary = true;
      boundary.analyze = false;
      absl::StatusOr<ValidQuery<D>> b = ValidateQuery(grid, boundary);
      absl::StatusOr<Product> surface = b.ok() ? make(*b) : b.status();
      written = surface.ok() ? Write(surface->triangles, grid, args.boundary, args, stats) : surface.status();
    }
    if (!written.ok()) return Fail(written);
    stats.seconds.emplace_back(Stage::kWriteBoundary, Seconds(t));
  }
  if (!args.times.empty()) {
    if (auto status = RunSlices<D>(grid, *query, make, args, stats, progress); !status.ok()) return Fail(status);
  } else if (!args.out.empty()) {
    const auto t = std::chrono::steady_clock::now();
    progress.Progress("write", 0.0);  // no finer progress inside the writers
    // The tetrahedra unless a time asked for their slice (an interval
    // volume's product also holds its boundary, for --boundary).
    const absl::Status written = product->tets != nullptr && !query->time
                                     ? Write(product->tets->mesh, grid, args.out, args, stats)
                                     : Write(product->triangles, grid, args.out, args, stats);
    if (!written.ok()) return Fail(written);
    stats.seconds.emplace_back(Stage::kWrite, Seconds(t));
  }
  if (const int64_t peak = PeakResidentBytes(); resident >= 0 && peak >= 0) stats.work_peak_bytes = peak - resident;
  if constexpr (D == 3 && kInMemory) {
    if (args.error) {
      const auto t = std::chrono::steady_clock::now();
      progress.Progress("error", 0.0);
      const IsosurfaceRequest& request = query->request;
      IsosurfaceRequest full = request;
      full.full = true;
      full.brick = 0;
      auto reference = ExtractIsosurface(grid, full, &progress);
      if (!reference.ok()) return Fail(reference.status());
      auto error = CompareMeshes(reference->mesh, product->triangles);
      if (!error.ok()) return Fail(error.status());
      stats.error = *error;
      if (request.band && !args.full) {
        auto overlay = RemoveSmallComponents(grid, *request.band, request.min_component, &progress);
        if (!overlay.ok()) return Fail(overlay.status());
        auto sides = CheckBandSides(grid, *overlay, *request.band, isovalue, product->triangles, reference->mesh);
        if (!sides.ok()) return Fail(sides.status());
        stats.band_sides = *sides;
      }
      stats.seconds.emplace_back(Stage::kError, Seconds(t));
    }
  }
  stats.seconds.emplace_back(Stage::kTotal, Seconds(start));
  if (!args.stats.empty()) {
    if (auto status = WriteText(args.stats, ExtractStatsJson(stats)); !status.ok()) return Fail(status);
  }
  if (args.stats == "-") return 0;
  const char* written = args.out.empty() || !args.times.empty() ? "" : " -> ";
  const char* out = !args.times.empty() ? "" : args.out.c_str();
  if (interval) {
    std::fprintf(stderr, "ariso: interval volume of %zu isovalues: %lld tetrahedra, volume %g in %.3f s%s%s\n",
                 args.isovalues.size(), static_cast<long long>(product->tets->mesh.simplices.size()),
                 stats.interval_volume.value_or(0), extract_seconds, args.time ? "" : written, args.time ? "" : out);
  } else {
    const auto [vertices, simplices] =
        product->tets ? std::pair{product->tets->mesh.positions.size(), product->tets->mesh.simplices.size()}
                      : std::pair{product->triangles.positions.size(), product->triangles.simplices.size()};
    PrintSurface(D, isovalue, vertices, simplices, extract_seconds, args.time ? "" : written, args.time ? "" : out);
  }
  if (args.time) {
    std::fprintf(stderr, "ariso: slice at time %g: %lld vertices, %lld triangles%s%s\n", *args.time,
                 static_cast<long long>(stats.vertices), static_cast<long long>(stats.triangles), written, out);
  } else if (!stats.slices.empty()) {
    std::fprintf(stderr, "ariso: %zu slices at times %g .. %g -> %s .. %s\n", stats.slices.size(),
                 stats.slices.front().time, stats.slices.back().time, stats.slices.front().file.c_str(),
                 stats.slices.back().file.c_str());
  }
  return 0;
}

// The options `extract` and `interval` share.
void AddPipelineOptions(CLI::App* sub, ExtractArgs* args) {
  AddSurfaceOptions(sub, args);
  sub->add_option("--stats", args->stats,
                  "Write the stats JSON (counts, topology checks, timings) to FILE, or - for stdout");
  sub->add_option("--threads", args->threads, "Worker threads (default: all cores)")->check(CLI::Range(1, 1024));
  AddDracoOptions(sub, &args->draco);
  sub->add_flag("--glb-plain", args->glb_plain,
                ".glb outputs without Draco: float32 positions and uint32 indices, for readers without "
                "KHR_draco_mesh_compression (several times larger)");
  AddRawOptions(sub, &args->raw);
}

}  // namespace

Command AddExtract(CLI::App& app) {
  auto args = std::make_shared<ExtractArgs>();
  CLI::App* sub = app.add_subcommand(
      "extract",
      "Extract an isosurface: triangles from a 3D volume, tetrahedra in R^4 from a 4D (time-varying) one, or "
      "a 4D one's slices at given times.\n"
      "Example: ariso extract synth:torus --full --out torus.ply --stats -\n"
      "         ariso extract synth:moving-spheres --times 0:23:0.5 --out frame.drc");
  sub->add_option("input", args->input,
                  "Volume file (NRRD, NIfTI, OpenEXR, raw), a Zarr or OME-Zarr folder, a DICOM series folder or "
                  "synth:NAME[:DIMS[:NOISE[:SEED]]]")
      ->required();
  sub->add_option("--iso", args->iso,
                  "Isovalue: vertices with larger values are inside (+). Required for files; synthetic volumes "
                  "default to their own isovalue");
  sub->add_flag("--error", args->error,
                "Also extract at full resolution and put the distances between the two surfaces (mean, 99th "
                "percentile, max, in voxels) in the stats as \"error\"; with --band also the grid vertices the "
                "band put on the wrong side of the surface, as \"band_sides\"");
  sub->add_option("--band", args->band,
                  "Monotonicity band LO:HI around the isovalue (which must lie inside): coarser, may simplify "
                  "topology; one partition serves every isovalue in the band");
  sub->add_option("--roi", args->roi,
                  "Region of interest X0,Y0,Z0[,T0]:X1,Y1,Z1[,T1] in grid vertex coordinates, kept at full "
                  "resolution");
  sub->add_option("--out", args->out,
                  "Mesh file: .ply .obj .drc .glb .vtk for 3D and 4D slices (.glb: glTF 2.0 with Draco, its node "
                  "matrix from a NIfTI affine); for the 4D tetrahedra .vtk (4th coordinate "
                  "as point scalar w) or .tet (compact, docs/tet-format.md). With --brick and without --stats, "
                  ".ply .obj .vtk .tet are written brick by brick, the mesh never held (spooled beside FILE)");
  auto* time =
      sub->add_option("--time", args->time,
                      "4D only: output the 3D slice of the tetrahedral isosurface at this time (world units of the "
                      "4th axis, within its range) instead of the tetrahedra");
  sub->add_option("--times", args->times,
                  "4D only: slices at T0, T0+STEP, ... up to T1 (T0:T1:STEP), from one 4D extraction, written "
                  "to --out with a number: out.drc -> out_0000.drc, out_0001.drc, ...")
      ->excludes(time);
  sub->add_option("--brick", args->brick,
                  "Mesh in bricks of N cubes a side (a multiple of --max-box), one at a time, welded: the same "
                  "crack-free mesh (without --band the same topology) from memory for one brick; the cubes on "
                  "faces between bricks stay at full resolution (docs/bricks.md). 0: the whole volume at once. "
                  "Default: 256 for 3D Zarr stores, 64 for 4D ones (when adaptive without --min-component), else 0")
      ->check(CLI::Range(0, 1 << 20));
  sub->add_option("--memory-mb", args->memory_mb,
                  "With bricks: the memory for the bricks meshed at once (each takes its samples and about 16 "
                  "bytes a sample; at least one runs). A bricked volume file that can be read by region (Zarr, "
                  "uncompressed NRRD, raw) is never read whole")
      ->capture_default_str()
      ->check(CLI::Range(int64_t{1}, int64_t{1} << 30));
  AddPipelineOptions(sub, args.get());
  return [args] {
    const auto start = std::chrono::steady_clock::now();
    ThreadLimit threads(args->threads);
    TerminalProgress progress;
    double isovalue = 0;
    if (args->iso) {
      isovalue = *args->iso;
    } else if (const SyntheticField* field = SyntheticFieldOfSpec(args->input)) {
      isovalue = field->default_isovalue;
    } else if (!IsSyntheticSpec(args->input)) {
      return Fail(std::string("extract needs --iso VALUE"));
    }
    // Bricked, the volume is read brick by brick (--error compares with the
    // whole volume at full resolution: it reads it whole).
    if (BrickOf(*args, 3) > 0 /* bricked in 3D and 4D alike */ && !args->error && !IsSyntheticSpec(args->input)) {
      auto source = OpenSource(args->input, args->raw, &progress);
      if (!source.ok()) return Fail(source.status());
      const double load_seconds = Seconds(start);
      if ((*source)->shape().dimension == 3) {
        return Run<3>(BricksOf<3>(**source), *args, isovalue, load_seconds, start, progress);
      }
      return Run<4>(BricksOf<4>(**source), *args, isovalue, load_seconds, start, progress);
    }
    auto volume = LoadVolume(args->input, args->raw, &progress);
    if (!volume.ok()) return Fail(volume.status());
    const double load_seconds = Seconds(start);
    return std::visit(
        [&](const auto& g) {
          return Run<std::decay_t<decltype(g)>::kDim>(g, *args, isovalue, load_seconds, start, progress);
        },
        *volume);
  };
}

Command AddInterval(CLI::App& app) {
  auto args = std::make_shared<ExtractArgs>();
  auto isovalues = std::make_shared<std::string>();
  CLI::App* sub = app.add_subcommand(
      "interval",
      "Interval volume {S1 <= f <= Sk} of a 3D volume: lifts the field to one layer per isovalue "
      "(h(x, j) = f(x) - Sj), extracts the 4D isosurface h = 0 (full or adaptive, the options of extract) and "
      "outputs its tetrahedra projected to 3D (the point scalar w is the layer coordinate), the boundary "
      "surface, or with --time the surface that morphs between consecutive isovalues.\n"
      "Example: ariso interval synth:sphere --isovalues 0,0.25 --out shell.vtk --boundary shell.ply --stats -");
  sub->add_option("input", args->input,
                  "3D volume file (NRRD, NIfTI, OpenEXR, raw), a Zarr or OME-Zarr folder, a DICOM series folder or "
                  "synth:NAME[:DIMS[:NOISE[:SEED]]]")
      ->required();
  sub->add_option("--isovalues", *isovalues, "Two or more increasing isovalues S1,S2[,S3...]")->required();
  sub->add_option("--band", args->band,
                  "Monotonicity band LO:HI in units of h = f - Sj, the same around every isovalue (must contain "
                  "0): coarser, may simplify topology");
  sub->add_option("--roi", args->roi,
                  "Region of interest X0,Y0,Z0:X1,Y1,Z1 in grid vertex coordinates (every layer), kept at full "
                  "resolution");
  sub->add_option("--out", args->out,
                  "Tetrahedra: .vtk (ParaView; point scalar w = layer coordinate) or .tet (docs/tet-format.md); "
                  "with --time the morphing surface: .ply .obj .drc .glb .vtk");
  auto* time =
      sub->add_option("--time", args->time,
                      "Output the surface at layer coordinate T in [0, k-1] instead of the tetrahedra: the isosurface "
                      "f = S(j+1) at T = j, morphing linearly in between");
  sub->add_option("--times", args->times,
                  "Morphing surfaces at T0, T0+STEP, ... up to T1 (T0:T1:STEP), written to --out with a number")
      ->excludes(time);
  sub->add_option("--boundary", args->boundary,
                  "Also write the boundary surface of the interval volume (.ply .obj .drc .glb .vtk), closed by caps "
                  "where it meets the grid border, normals pointing out");
  AddPipelineOptions(sub, args.get());
  return [args, isovalues] {
    const auto start = std::chrono::steady_clock::now();
    ThreadLimit threads(args->threads);
    TerminalProgress progress;
    if (!ParseList(*isovalues, ',', &args->isovalues)) {
      return Fail(absl::StrCat("--isovalues wants numbers S1,S2[,...], got '", *isovalues, "'"));
    }
    auto volume = LoadVolume(args->input, args->raw, &progress);
    if (!volume.ok()) return Fail(volume.status());
    const Grid<3>* grid = std::get_if<Grid<3>>(&*volume);
    if (grid == nullptr) return Fail(std::string("interval volumes are made from 3D volumes; this one is 4D"));
    const double load_seconds = Seconds(start);
    return Run<3>(*grid, *args, 0.0, load_seconds, start, progress);
  };
}

}  // namespace ariso::cli
