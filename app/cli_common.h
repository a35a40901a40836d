#pragma once
// Command-line helpers shared by the subcommands: value parsing that names the flag, device
// flags, the output-file policy.
#include "common/params.h"
#include "host/device.h"

#include <CLI/CLI.hpp>
#include <filesystem>
#include <glm/glm.hpp>
#include <string>

namespace keylight::cli {

/// "X,Y,Z" -> vector; InputError naming the flag and what was expected (`form` names the three
/// numbers, e.g. "AZ,EL,DIST").
glm::dvec3 parseVec3(const std::string& flag, const std::string& text,
                     const std::string& form = "X,Y,Z");
/// "A,B" -> vector.
glm::dvec2 parseVec2(const std::string& flag, const std::string& text);
/// "WxH" -> size with both positive and at most 16384.
glm::ivec2 parseSize(const std::string& flag, const std::string& text);
/// A finite number in [lo, hi].
double checkRange(const std::string& flag, double value, double lo, double hi);
/// A --mode value (any case); InputError naming the flag and the six modes otherwise.
Mode parseModeFlag(const std::string& flag, const std::string& value);

/// --device and --sampling, shared by every subcommand that opens a device.
struct DeviceFlags {
    std::string device;
    std::string sampling = "auto";
    void add(CLI::App& app);
    SamplingPath samplingPath() const;
};

/// The built-in transfer-function preset a volume file's name suggests ("scene" for the built-in
/// scene, "grey" when nothing matches).
std::string presetForVolume(const std::string& volumePath);

/// Refuses to replace an existing file unless force; checks the folder exists.
void checkOutputPath(const std::string& flag, const std::filesystem::path& path, bool force);

} // namespace keylight::cli
