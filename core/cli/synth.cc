// ariso synth NAME --dims ... --out FILE: write a synthetic volume.
#include <cstdio>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "ariso/base/synthetic.h"
#include "ariso/volumes/volume_io.h"
#include "ariso/volumes/zarr.h"
#include "cli_common.h"
#include "commands.h"

namespace ariso::cli {

Command AddSynth(CLI::App& app) {
  struct Args {
    std::string name;
    std::vector<int64_t> dims;
    SynthOptions synth;
    std::string out;
    bool list = false;
  };
  auto args = std::make_shared<Args>();
  CLI::App* sub = app.add_subcommand("synth",
                                     "Write a synthetic volume (sphere, torus, genus2, gyroid, "
                                     "marschner-lobb, tangle, moving-spheres); --list describes them");
  sub->add_option("name", args->name, "Field name");
  sub->add_option("--dims", args->dims,
                  "Vertex counts: one size (a cube) or one per axis, e.g. 64,64,64 or 48,48,48,24")
      ->delimiter(',');
  sub->add_option("--noise", args->synth.noise, "Add uniform noise of this amplitude")->check(CLI::NonNegativeNumber);
  sub->add_option("--seed", args->synth.seed, "Seed of the noise");
  sub->add_option("--out", args->out, "Output volume: .nrrd (gzip) or .exr");
  sub->add_flag("--list", args->list, "List the fields with their default sizes and isovalues");
  return [args] {
    if (args->list || args->name.empty()) {
      for (const auto& f : SyntheticFields()) {
        std::printf("%-15s %dD  default %s, isovalue %g: %s\n", std::string(f.name).c_str(), f.dimension,
                    absl::StrJoin(f.default_dims, "x").c_str(), f.default_isovalue, std::string(f.description).c_str());
      }
      return args->list ? 0 : Fail(std::string("give a field name (see the list above) and --out FILE"));
    }
    if (args->out.empty()) return Fail(std::string("synth needs --out FILE.nrrd or FILE.exr"));
    auto volume = MakeSynthetic(args->name, args->dims, args->synth);
    if (!volume.ok()) return Fail(volume.status());
    if (auto status = WriteVolume(*volume, args->out); !status.ok()) return Fail(status);
    return 0;
  };
}

Command AddConvert(CLI::App& app) {
  struct Args {
    std::string input, output;
    RawArgs raw;
    ZarrWriteOptions zarr;
  };
  auto args = std::make_shared<Args>();
  CLI::App* sub = app.add_subcommand("convert",
                                     "Convert a volume (NRRD, NIfTI, OpenEXR, raw, Zarr/OME-Zarr, DICOM inputs) "
                                     "(writes .nrrd, .exr or .zarr: a sharded OME-Zarr 0.5 folder)");
  sub->add_option("input", args->input, "Volume file or folder, or synth:NAME...")->required();
  sub->add_option("output", args->output, "Output .nrrd, .exr or .zarr (a new folder)")->required();
  AddRawOptions(sub, &args->raw);
  sub->add_option("--zarr-chunk", args->zarr.chunk, "A .zarr output's inner chunk side in samples (default 32)")
      ->check(CLI::Range(1, 1024))
      ->group("Zarr output");
  sub->add_option("--zarr-shard", args->zarr.chunks_per_shard,
                  "A .zarr output's inner chunks per shard side (default 2: shards of 2x2x2 chunks)")
      ->check(CLI::Range(1, 64))
      ->group("Zarr output");
  sub->add_option("--zarr-codec", args->zarr.codec, "A .zarr output's inner chunk compressor: zstd (default) or gzip")
      ->check(CLI::IsMember({"zstd", "gzip"}))
      ->group("Zarr output");
  return [args] {
    TerminalProgress progress;
    auto volume = LoadVolume(args->input, args->raw, &progress);
    if (!volume.ok()) return Fail(volume.status());
    const bool zarr = absl::EndsWithIgnoreCase(args->output, ".zarr");
    if (auto status = zarr ? WriteZarr(*volume, args->output, args->zarr) : WriteVolume(*volume, args->output);
        !status.ok()) {
      return Fail(status);
    }
    return 0;
  };
}

}  // namespace ariso::cli
