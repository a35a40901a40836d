#pragma once
// The parameter flags of `keylight render` and how they map to RenderParams, raw layouts, data
// windows and transfer functions. The command line and the Python module (python/) both go
// through these, so they accept, check and name the same values with the same defaults.
#include "common/params.h"
#include "common/transfer_function.h"
#include "common/volume_io.h"

#include <functional>
#include <optional>
#include <string>

namespace keylight::cli {

/// The render-parameter flags as the command line gives them (vectors as "X,Y,Z" text), with the
/// command line's defaults.
struct ParamFlags {
    std::string mode = "GI+L+O";
    std::string light = "-1,-1,-1";
    std::string lightIntensity = "1,1,1";
    std::string camera = "30,20,3.5";
    double fov = 30.0;
    bool ortho = false;
    std::string up = "+z";
    std::string size = "512x512";
    double c = 0.3;
    double step = 0.5;
    double lightScale = 1.0;
    double softness = 1.0;
    double chroma = 0.5;
    double beta = 0.5;
    std::string axisBlend = "on";
    double phaseG = 0.0;
    double ka = 0.4, kd = 0.6, ks = 0.2, shininess = 32.0;
    std::string fillPos; ///< "" keeps base's fill-light position (default: the camera)
    std::string background = "1,1,1";
    double earlyTermination = 1e-3;
    std::string lightStorage = "float";
    std::string shapeStorage = "float";
    std::string integration = "riemann";
};

/// `base` (the defaults or a saved view) with each flag for which given("--flag") holds applied;
/// InputError naming the flag and what was expected for a bad value.
RenderParams makeParams(const ParamFlags& flags, RenderParams base,
                        const std::function<bool(const char* flag)>& given);

/// Three positive numbers X,Y,Z (voxel spacing).
glm::dvec3 parseSpacing(const std::string& flag, const std::string& text);
/// --dims, --type, --spacing, --big-endian: a headerless raw file's layout; nullopt without dims
/// (InputError for a type without dims).
std::optional<RawLayout> parseRawLayout(const std::string& dims, const std::string& type,
                                        const std::string& spacing, bool bigEndian);
/// LO,HI with LO < HI; nullopt for "".
std::optional<glm::dvec2> parseWindow(const std::string& flag, const std::string& text);
/// --tf and --tf-name: a ParaView preset file (the named preset of several) or a built-in name;
/// "" picks the preset that the volume's file name suggests.
TransferFunction chooseTransferFunction(const std::string& tf, const std::string& tfName,
                                        const std::string& volumePath);

} // namespace keylight::cli
