#include "common/params.h"

#include <algorithm>
#include <cctype>
#include <cmath>

namespace keylight {

Cues cuesOf(Mode mode) {
    switch (mode) {
    case Mode::GI:
        return {true, false, false, false};
    case Mode::GI_L:
        return {true, true, false, false};
    case Mode::GI_O:
        return {true, false, true, false};
    case Mode::GI_L_O:
        return {true, true, true, false};
    case Mode::Local:
        return {false, true, false, false};
    case Mode::RDRS10:
        return {true, false, false, true};
    }
    return {true, false, false, false};
}

const char* modeName(Mode mode) {
    switch (mode) {
    case Mode::GI:
        return "GI";
    case Mode::GI_L:
        return "GI+L";
    case Mode::GI_O:
        return "GI+O";
    case Mode::GI_L_O:
        return "GI+L+O";
    case Mode::Local:
        return "LOCAL";
    case Mode::RDRS10:
        return "RDRS10";
    }
    return "?";
}

const std::vector<Mode>& allModes() {
    static const std::vector<Mode> modes = {Mode::GI,     Mode::GI_L,  Mode::GI_O,
                                            Mode::GI_L_O, Mode::Local, Mode::RDRS10};
    return modes;
}

const char* storageName(Storage storage) {
    switch (storage) {
    case Storage::Float:
        return "float";
    case Storage::Half:
        return "half";
    case Storage::Byte:
        return "8bit";
    }
    return "?";
}

const std::vector<Storage>& allStorages() {
    static const std::vector<Storage> storages = {Storage::Float, Storage::Half, Storage::Byte};
    return storages;
}

std::optional<Storage> parseStorage(const std::string& name) {
    std::string key = name;
    std::transform(key.begin(), key.end(), key.begin(),
                   [](unsigned char ch) { return std::tolower(ch); });
    for (Storage s : allStorages())
        if (key == storageName(s))
            return s;
    return std::nullopt;
}

const char* integrationName(Integration integration) {
    switch (integration) {
    case Integration::Preintegrated:
        return "preintegrated";
    case Integration::Split:
        return "split";
    default:
        return "riemann";
    }
}

const std::vector<Integration>& allIntegrations() {
    static const std::vector<Integration> all = {Integration::Riemann, Integration::Preintegrated,
                                                 Integration::Split};
    return all;
}

const char* integrationChoices() {
    return "riemann, preintegrated or split";
}

std::optional<Integration> parseIntegration(const std::string& name) {
    std::string key = name;
    std::transform(key.begin(), key.end(), key.begin(),
                   [](unsigned char ch) { return std::tolower(ch); });
    for (Integration i : allIntegrations())
        if (key == integrationName(i))
            return i;
    if (key == "split-box") // saved views and scripts from before split took the box's ends
        return Integration::Split;
    return std::nullopt;
}

static std::string upper(std::string s) {
    std::transform(s.begin(), s.end(), s.begin(),
                   [](unsigned char ch) { return std::toupper(ch); });
    return s;
}

std::optional<Mode> parseMode(const std::string& name) {
    const std::string key = upper(name);
    for (Mode m : allModes())
        if (key == modeName(m))
            return m;
    return std::nullopt;
}

std::optional<UpAxis> parseUpAxis(const std::string& name) {
    std::string key = name;
    std::transform(key.begin(), key.end(), key.begin(),
                   [](unsigned char ch) { return std::tolower(ch); });
    if (key == "x" || key == "+x")
        return UpAxis::PosX;
    if (key == "-x")
        return UpAxis::NegX;
    if (key == "y" || key == "+y")
        return UpAxis::PosY;
    if (key == "-y")
        return UpAxis::NegY;
    if (key == "z" || key == "+z")
        return UpAxis::PosZ;
    if (key == "-z")
        return UpAxis::NegZ;
    return std::nullopt;
}

const char* upAxisName(UpAxis axis) {
    switch (axis) {
    case UpAxis::PosX:
        return "+x";
    case UpAxis::NegX:
        return "-x";
    case UpAxis::PosY:
        return "+y";
    case UpAxis::NegY:
        return "-y";
    case UpAxis::PosZ:
        return "+z";
    case UpAxis::NegZ:
        return "-z";
    }
    return "?";
}

std::optional<glm::dvec3> unitDirection(glm::dvec3 d) {
    const double big = std::max(std::abs(d.x), std::max(std::abs(d.y), std::abs(d.z)));
    if (!std::isfinite(big) || big == 0.0)
        return std::nullopt;
    d /= big;
    return d / glm::length(d);
}

glm::ivec3 lightGridDims(glm::ivec3 dataDims, double scale) {
    glm::ivec3 m;
    for (int i = 0; i < 3; ++i)
        m[i] = std::max(1, int(std::floor(double(dataDims[i]) * scale + 0.5)));
    return m;
}

} // namespace keylight
