#include "app/render_flags.h"

#include "app/cli_common.h"
#include "common/error.h"
#include "common/storage.h"

#include <algorithm>
#include <cmath>
#include <tuple>

namespace keylight::cli {

RenderParams makeParams(const ParamFlags& o, RenderParams p,
                        const std::function<bool(const char* flag)>& given) {
    if (given("--mode"))
        p.mode = parseModeFlag("--mode", o.mode);
    if (given("--light")) {
        p.keyLight.direction = parseVec3("--light", o.light);
        if (!unitDirection(p.keyLight.direction))
            throw InputError("--light '" + o.light + "': the direction must not be zero");
    }
    if (given("--light-intensity")) {
        p.keyLight.intensity = parseVec3("--light-intensity", o.lightIntensity, "R,G,B");
        for (int i = 0; i < 3; ++i)
            checkRange("--light-intensity", p.keyLight.intensity[i], 0.0, 1e6);
    }
    if (given("--camera")) {
        const glm::dvec3 cam = parseVec3("--camera", o.camera, "AZ,EL,DIST");
        p.camera.azimuthDeg = cam.x;
        p.camera.elevationDeg = checkRange("--camera elevation", cam.y, -90.0, 90.0);
        p.camera.distance = checkRange("--camera distance", cam.z, 1e-3, 1e6);
    }
    if (given("--fov"))
        p.camera.fovDeg = checkRange("--fov", o.fov, 0.1, 179.0);
    if (given("--ortho"))
        p.camera.orthographic = o.ortho;
    if (given("--up")) {
        auto up = parseUpAxis(o.up);
        if (!up)
            throw InputError("--up '" + o.up + "': expected +x, -x, +y, -y, +z or -z");
        p.camera.up = *up;
    }
    if (given("--size")) {
        const glm::ivec2 size = parseSize("--size", o.size);
        p.width = size.x;
        p.height = size.y;
    }
    auto number = [&](const char* flag, double value, double lo, double hi, double& target) {
        if (given(flag))
            target = checkRange(flag, value, lo, hi);
    };
    number("--c", o.c, -100.0, 100.0, p.c);
    number("--step", o.step, 1.0 / 1024.0, 64.0, p.stepScale);
    number("--light-scale", o.lightScale, 1.0 / 64.0, 1.0, p.light.scale);
    number("--softness", o.softness, 0.0, 1.0, p.light.softness);
    number("--chroma", o.chroma, 0.0, 1.0, p.light.chroma);
    number("--beta", o.beta, 0.0, 1.0, p.light.rdrsBeta);
    if (given("--axis-blend")) {
        if (o.axisBlend != "on" && o.axisBlend != "off")
            throw InputError("--axis-blend '" + o.axisBlend + "': expected on or off");
        p.light.axisBlend = o.axisBlend == "on";
    }
    number("--phase-g", o.phaseG, -0.99, 0.99, p.phaseG);
    number("--ka", o.ka, 0.0, 100.0, p.fill.ka);
    number("--kd", o.kd, 0.0, 100.0, p.fill.kd);
    number("--ks", o.ks, 0.0, 100.0, p.fill.ks);
    number("--shininess", o.shininess, 0.0, 10000.0, p.fill.shininess);
    number("--early-termination", o.earlyTermination, 0.0, 1.0, p.earlyTermination);
    if (!o.fillPos.empty())
        p.fill.position = parseVec3("--fill-pos", o.fillPos);
    for (const auto& [flag, text, target] : {std::tuple<const char*, const std::string&, Storage&>{
                                                 "--light-storage", o.lightStorage, p.lightStorage},
                                             {"--shape-storage", o.shapeStorage, p.shapeStorage}}) {
        if (!given(flag))
            continue;
        auto storage = parseStorage(text);
        if (!storage)
            throw InputError(std::string(flag) + " '" + text + "': expected float, half or 8bit");
        target = *storage;
    }
    if (given("--integration")) {
        auto integration = parseIntegration(o.integration);
        if (!integration)
            throw InputError("--integration '" + o.integration + "': expected " +
                             integrationChoices());
        p.integration = *integration;
    }
    const glm::dvec3& intensity = p.keyLight.intensity;
    if (p.lightStorage == Storage::Half &&
        std::max({intensity.x, intensity.y, intensity.z}) > kHalfMax)
        throw InputError("--light-storage half: half light storage holds light up to 65504, but "
                         "the key light intensity (--light-intensity) reaches " +
                         std::to_string(std::max({intensity.x, intensity.y, intensity.z})) +
                         "; use float or 8bit light storage");
    if (given("--background")) {
        p.background = parseVec3("--background", o.background, "R,G,B");
        for (int i = 0; i < 3; ++i)
            checkRange("--background", p.background[i], 0.0, 1e6);
    }
    return p;
}

glm::dvec3 parseSpacing(const std::string& flag, const std::string& text) {
    const glm::dvec3 s = parseVec3(flag, text);
    if (!(s.x > 0 && s.y > 0 && s.z > 0))
        throw InputError(flag + " '" + text + "': expected three positive numbers");
    return s;
}

std::optional<RawLayout> parseRawLayout(const std::string& dims, const std::string& type,
                                        const std::string& spacing, bool bigEndian) {
    if (dims.empty()) {
        if (!type.empty())
            throw InputError("--type needs --dims (both describe a headerless raw file)");
        return std::nullopt;
    }
    const glm::dvec3 d = parseVec3("--dims", dims);
    for (int i = 0; i < 3; ++i)
        if (d[i] < 1 || d[i] > 1 << 20 || d[i] != std::floor(d[i]))
            throw InputError("--dims '" + dims + "': expected three positive integers X,Y,Z");
    auto voxelType = parseVoxelType(type);
    if (!voxelType)
        throw InputError("--type '" + type + "': expected one of " + voxelTypeList());
    return RawLayout{glm::ivec3(d), *voxelType, parseSpacing("--spacing", spacing), bigEndian};
}

std::optional<glm::dvec2> parseWindow(const std::string& flag, const std::string& text) {
    if (text.empty())
        return std::nullopt;
    const glm::dvec2 window = parseVec2(flag, text);
    if (!(window.y > window.x))
        throw InputError(flag + " '" + text + "': expected LO,HI with LO < HI");
    return window;
}

TransferFunction chooseTransferFunction(const std::string& tf, const std::string& tfName,
                                        const std::string& volumePath) {
    if (tf.empty())
        return builtinTransferFunction(presetForVolume(volumePath));
    if (!tfName.empty())
        return readParaViewTransferFunction(tf, tfName);
    return loadTransferFunction(tf);
}

} // namespace keylight::cli
