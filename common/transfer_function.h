#pragma once
// Transfer functions (M4): piecewise-linear control points, ParaView colour-map preset JSON, and
// named built-in presets, sampled into a table of RGBA entries.
#include <filesystem>
#include <glm/glm.hpp>
#include <string>
#include <vector>

namespace keylight {

/// Where the x of the control points lives.
enum class TfDomain {
    Normalized, ///< x is the normalized scalar f in [0, 1] (built-in presets)
    DataValue   ///< x is a raw data value, mapped to f through the volume's window (ParaView files)
};

struct ColorPoint {
    double x;
    glm::dvec3 rgb;
};
struct OpacityPoint {
    double x;
    double alpha;           ///< opacity per reference step Delta0 (M4)
    double midpoint = 0.5;  ///< ParaView piecewise-function midpoint
    double sharpness = 0.0; ///< ParaView piecewise-function sharpness
};

struct TransferFunction {
    std::string name;
    TfDomain domain = TfDomain::Normalized;
    std::vector<ColorPoint> colors;    ///< sorted by x
    std::vector<OpacityPoint> opacity; ///< sorted by x

    /// Samples RGBA at entry i, f_i = i/(n-1), for f in [0, 1]; window maps data values to f
    /// (used only when domain is DataValue). Outside the points' range the end values hold.
    std::vector<glm::vec4> table(int entries, glm::dvec2 window = {0.0, 1.0}) const;
};

/// Default table size used by both renderers.
constexpr int kTransferTableSize = 1024;

/// Reads a ParaView colour-map preset file (an array of presets or one object with "RGBPoints"
/// and optionally "Points"); presetName picks one of several (empty: the first). Throws
/// InputError naming the file and the problem.
TransferFunction readParaViewTransferFunction(const std::filesystem::path& path,
                                              const std::string& presetName = "");
/// One ParaView preset object given as JSON text (e.g. built by the Python module from point
/// lists); `source` names it in messages as a file name would.
TransferFunction parseParaViewTransferFunction(const std::string& json, const std::string& source);
/// Writes one preset in ParaView's format (so a built-in can be edited in ParaView).
void writeParaViewTransferFunction(const std::filesystem::path& path, const TransferFunction& tf);

/// Built-in preset by name; throws InputError listing the known names.
TransferFunction builtinTransferFunction(const std::string& name);
std::vector<std::string> builtinTransferFunctionNames();

/// A file path (if it exists or ends in .json) or a built-in preset name.
TransferFunction loadTransferFunction(const std::string& fileOrPreset);

} // namespace keylight
