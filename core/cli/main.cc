// ariso: adaptive-resolution isosurfaces of 3D and 4D volumes, on the command
// line. See README.md, "The ariso command".
#include <algorithm>
#include <cstdio>
#include <map>
#include <optional>
#include <string>

#include "ariso/base/resident_memory.h"
#include "cli_common.h"
#include "commands.h"

int main(int argc, char** argv) {
  // As the server does: the peak `extract --stats` measures is the one its
  // working-memory estimate is made for.
  ariso::ConfigureAllocator(2, argv);
  CLI::App app{
      "ariso: isosurfaces of 3D and 4D scalar volumes (NRRD, NIfTI, OpenEXR, raw, Zarr/OME-Zarr, DICOM, or built-in "
      "synth:NAME volumes).\n"
      "Run 'ariso COMMAND --help' for the options of a command."};
  app.require_subcommand(1);
  std::map<CLI::App*, ariso::cli::Command> commands;
  auto add = [&](ariso::cli::Command (*adder)(CLI::App&)) {
    const size_t before = app.get_subcommands({}).size();
    ariso::cli::Command run = adder(app);
    commands[app.get_subcommands({})[before]] = std::move(run);
  };
  add(ariso::cli::AddInfo);
  add(ariso::cli::AddSynth);
  add(ariso::cli::AddConvert);
  add(ariso::cli::AddExtract);
  add(ariso::cli::AddInterval);
  add(ariso::cli::AddCompare);
  const bool known = argc >= 2 && std::any_of(commands.begin(), commands.end(),
                                              [&](const auto& c) { return c.first->get_name() == argv[1]; });
  if (argc >= 2 && argv[1][0] != '-' && !known) {
    std::string names;
    for (const CLI::App* sub : app.get_subcommands({})) names += (names.empty() ? "" : ", ") + sub->get_name();
    std::fprintf(stderr, "ariso: unknown command '%s' (commands: %s; see --help)\n", argv[1], names.c_str());
    return 2;
  }
  if (const std::optional<int> code = ariso::cli::ParseArguments(app, argc, argv, "ariso")) return *code;
  for (auto& [sub, run] : commands) {
    if (sub->parsed()) return run();
  }
  return 2;
}
