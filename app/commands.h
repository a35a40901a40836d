#pragma once
// The subcommands; each registers itself with a callback that runs it.
#include <CLI/CLI.hpp>

namespace keylight::cli {

void addRenderCommand(CLI::App& app);
void addDevicesCommand(CLI::App& app);
void addDiffCommand(CLI::App& app);
void addBenchCommand(CLI::App& app);
void addViewCommand(CLI::App& app);
void addSelftestCommand(CLI::App& app);
void addPresetsCommand(CLI::App& app);

} // namespace keylight::cli
