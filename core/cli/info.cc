// ariso info FILE: what a volume holds.
#include <cstdio>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "cli_common.h"
#include "commands.h"
#include "stats_json.h"

namespace ariso::cli {
namespace {

struct InfoArgs {
  std::string input;
  RawArgs raw;
  bool json = false;
};

template <int D>
std::string Describe(const Grid<D>& g, const std::string& input, bool json) {
  if (json) {
    VolumeFacts facts;
    facts.input = input;
    facts.dimension = D;
    facts.grid = {g.dims.begin(), g.dims.end()};
    facts.type = std::string(ScalarName(g.type()));
    facts.spacing = {g.spacing.begin(), g.spacing.end()};
    facts.origin = {g.origin.begin(), g.origin.end()};
    facts.min = g.range.min;
    facts.max = g.range.max;
    facts.non_finite = g.range.non_finite;
    facts.bytes = static_cast<int64_t>(g.sample_bytes());
    if (g.index_to_world) facts.index_to_world.assign(g.index_to_world->begin(), g.index_to_world->end());
    return VolumeFactsJson(facts);
  }
  std::string s =
      absl::StrCat(input, "\n  dimension   ", D, D == 4 ? " (last axis is time)" : "", "\n  grid        ",
                   absl::StrJoin(g.dims, " x "), " vertices\n  type        ", std::string(ScalarName(g.type())),
                   "\n  spacing     ", absl::StrJoin(g.spacing, " x "), "\n  origin      ",
                   absl::StrJoin(g.origin, ", "), "\n  values      ", g.range.min, " .. ", g.range.max, "\n");
  if (const auto& m = g.index_to_world) {
    const auto row = [&](int r) { return absl::StrJoin(m->begin() + 4 * r, m->begin() + 4 * r + 4, " "); };
    absl::StrAppend(
        &s, "  world       the file's affine, (x y z) = M (i j k 1), rows of M: ", row(0), " | ", row(1), " | ", row(2),
        "\n              (meshes are in origin + index * spacing; .glb outputs carry the map to this frame)\n");
  }
  if (g.range.non_finite > 0) {
    absl::StrAppend(&s, "  non-finite  ", g.range.non_finite,
                    " samples (NaN or inf; they count as below any isovalue)\n");
  }
  absl::StrAppend(&s, "  memory      ", g.sample_bytes(), " bytes (", ScalarSize(g.type()), " per vertex)\n");
  return s;
}

}  // namespace

Command AddInfo(CLI::App& app) {
  auto args = std::make_shared<InfoArgs>();
  CLI::App* sub = app.add_subcommand("info", "Print a volume's grid size, sample type, spacing and value range");
  sub->add_option("input", args->input,
                  "Volume file (NRRD, NIfTI, OpenEXR, raw), a Zarr or OME-Zarr folder, a DICOM series folder or "
                  "synth:NAME[:DIMS[:NOISE[:SEED]]]")
      ->required();
  sub->add_flag("--json", args->json, "Print one JSON object instead of text");
  AddRawOptions(sub, &args->raw);
  return [args] {
    TerminalProgress progress;
    auto volume = LoadVolume(args->input, args->raw, &progress);
    if (!volume.ok()) return Fail(volume.status());
    const std::string text = std::visit([&](const auto& g) { return Describe(g, args->input, args->json); }, *volume);
    std::fputs(text.c_str(), stdout);
    return 0;
  };
}

}  // namespace ariso::cli
