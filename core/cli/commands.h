// The `ariso` subcommands. Each Add* registers its subcommand and returns
// the function that runs it once parsing succeeded (returns the exit code).
#pragma once

#include <functional>

#include <CLI/CLI.hpp>

namespace ariso::cli {

using Command = std::function<int()>;

Command AddInfo(CLI::App& app);
Command AddSynth(CLI::App& app);
Command AddConvert(CLI::App& app);
Command AddExtract(CLI::App& app);
Command AddInterval(CLI::App& app);
Command AddCompare(CLI::App& app);

}  // namespace ariso::cli
