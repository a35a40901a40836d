#include "app/commands.h"
#include "common/transfer_function.h"

#include <cstdio>
#include <memory>
#include <string>
#include <vector>

namespace keylight::cli {

namespace {

void printRow(const std::string& name, const char* source, const std::string& space,
              std::size_t colors, const std::string& opacity) {
    std::printf("%-44s %-9s %-14s %6zu  %s\n", ("'" + name + "'").c_str(), source, space.c_str(),
                colors, opacity.c_str());
}

} // namespace

void addPresetsCommand(CLI::App& app) {
    auto* cmd = app.add_subcommand("presets", "List the transfer-function presets --tf accepts by "
                                              "name, and those in a ParaView file");
    auto file = std::make_shared<std::string>();
    cmd->add_option("--json", *file, "A ParaView colour-map preset file to list as well");
    cmd->callback([file] {
        // Read the file first, so that a bad one is refused before anything is printed.
        const std::vector<PresetSummary> inFile =
            file->empty() ? std::vector<PresetSummary>{} : listParaViewPresets(*file);
        std::printf("%-44s %-9s %-14s %6s  %s\n", "name", "source", "colour space", "colors",
                    "opacity points");
        for (const auto& name : builtinTransferFunctionNames()) {
            const auto tf = builtinTransferFunction(name);
            printRow(name, "built-in", colorSpaceName(tf.colorSpace), tf.colors.size(),
                     std::to_string(tf.opacity.size()));
        }
        for (const auto& tf : paraViewPresets())
            printRow(tf.name, "ParaView", colorSpaceName(tf.colorSpace), tf.colors.size(),
                     "linear ramp");
        if (!file->empty()) {
            int usable = 0, categorical = 0;
            for (const auto& p : inFile) {
                const std::string space = p.categorical          ? "IndexedColors"
                                          : p.colorSpace.empty() ? "RGB"
                                                                 : p.colorSpace;
                const std::string opacity = p.categorical     ? "categorical: not usable"
                                            : p.opacityPoints ? std::to_string(p.opacityPoints)
                                                              : std::string("linear ramp");
                printRow(p.name, "file", space, p.colorPoints, opacity);
                (p.categorical ? categorical : usable)++;
            }
            std::printf("%s: %d continuous presets (use with --tf %s --tf-name NAME), %d "
                        "categorical\n",
                        file->c_str(), usable, file->c_str(), categorical);
        }
    });
}

} // namespace keylight::cli
