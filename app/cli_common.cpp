#include "app/cli_common.h"

#include "common/error.h"

#include <cmath>
#include <sstream>
#include <vector>

namespace keylight::cli {

static std::vector<double> parseList(const std::string& flag, const std::string& text,
                                     std::size_t count, const char* form) {
    std::vector<double> out;
    std::stringstream in(text);
    std::string item;
    while (std::getline(in, item, ',')) {
        std::size_t used = 0;
        double v = 0;
        try {
            v = std::stod(item, &used);
        } catch (const std::exception&) {
            used = 0;
        }
        while (used < item.size() && std::isspace(static_cast<unsigned char>(item[used])))
            ++used;
        if (item.empty() || used != item.size() || !std::isfinite(v))
            throw InputError(flag + " '" + text + "': expected " + form + " with finite numbers");
        out.push_back(v);
    }
    if (out.size() != count || (!text.empty() && text.back() == ','))
        throw InputError(flag + " '" + text + "': expected " + form);
    return out;
}

glm::dvec3 parseVec3(const std::string& flag, const std::string& text, const std::string& form) {
    const std::string expected = "three comma-separated numbers " + form;
    const auto v = parseList(flag, text, 3, expected.c_str());
    return {v[0], v[1], v[2]};
}

glm::dvec2 parseVec2(const std::string& flag, const std::string& text) {
    const auto v = parseList(flag, text, 2, "two comma-separated numbers A,B");
    return {v[0], v[1]};
}

glm::ivec2 parseSize(const std::string& flag, const std::string& text) {
    const auto x = text.find_first_of("xX");
    auto bad = [&]() {
        return InputError(flag + " '" + text +
                          "': expected WIDTHxHEIGHT, e.g. 512x512, each 1..16384");
    };
    if (x == std::string::npos)
        throw bad();
    const std::string w = text.substr(0, x), h = text.substr(x + 1);
    auto isNum = [](const std::string& s) {
        return !s.empty() && s.size() < 6 &&
               std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c); });
    };
    if (!isNum(w) || !isNum(h))
        throw bad();
    const glm::ivec2 size(std::stoi(w), std::stoi(h));
    if (size.x < 1 || size.y < 1 || size.x > 16384 || size.y > 16384)
        throw bad();
    return size;
}

Mode parseModeFlag(const std::string& flag, const std::string& value) {
    const auto mode = parseMode(value);
    if (!mode)
        throw InputError(flag + " '" + value +
                         "': expected GI, GI+L, GI+O, GI+L+O, LOCAL or RDRS10");
    return *mode;
}

double checkRange(const std::string& flag, double value, double lo, double hi) {
    if (!std::isfinite(value) || value < lo || value > hi) {
        std::ostringstream s;
        s << flag << " " << value << ": expected a number in [" << lo << ", " << hi << "]";
        throw InputError(s.str());
    }
    return value;
}

void DeviceFlags::add(CLI::App& app) {
    app.add_option("--device", device,
                   "OpenCL device: index, platform:device or part of its name (default: "
                   "$KEYLIGHT_DEVICE, else the first GPU, else the first device)");
    app.add_option(
           "--sampling", sampling,
           "How kernels read volumes: auto (images on GPUs, buffers on CPUs), image, buffer")
        ->check(CLI::IsMember({"auto", "image", "buffer"}));
}

SamplingPath DeviceFlags::samplingPath() const {
    if (sampling == "image")
        return SamplingPath::Image;
    if (sampling == "buffer")
        return SamplingPath::Buffer;
    return SamplingPath::Auto;
}

std::string presetForVolume(const std::string& volumePath) {
    if (volumePath.empty())
        return "scene";
    std::string stem = std::filesystem::path(volumePath).stem().string();
    std::transform(stem.begin(), stem.end(), stem.begin(),
                   [](unsigned char ch) { return std::tolower(ch); });
    for (const char* name : {"bonsai", "backpack", "teapot", "head"})
        if (stem.find(name) != std::string::npos)
            return name;
    return "grey";
}

void checkOutputPath(const std::string& flag, const std::filesystem::path& path, bool force) {
    std::error_code ec;
    if (std::filesystem::exists(path, ec) && !force)
        throw InputError(flag + " '" + path.string() +
                         "' already exists; pass --force to overwrite it");
    const auto parent = path.parent_path();
    if (!parent.empty() && !std::filesystem::is_directory(parent, ec))
        throw InputError(flag + " '" + path.string() + "': folder '" + parent.string() +
                         "' does not exist");
}

} // namespace keylight::cli
