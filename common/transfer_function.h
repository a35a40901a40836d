#pragma once
// Transfer functions (M4): piecewise-linear control points, ParaView colour-map preset JSON, and
// named built-in presets, sampled into a table of RGBA entries.
#include <filesystem>
#include <glm/glm.hpp>
#include <optional>
#include <string>
#include <vector>

namespace keylight {

/// Where the x of the control points lives.
enum class TfDomain {
    Normalized, ///< x is the normalized scalar f in [0, 1] (built-in presets)
    DataValue   ///< x is a raw data value, mapped to f through the volume's window (ParaView files)
};

/// How colours between two points are interpolated: vtkColorTransferFunction's ColorSpace
/// (ParaView's "Lab" and "CIELAB" are both Lab).
enum class ColorSpace { RGB, HSV, Lab, Diverging, Step };

/// The ParaView spelling ("RGB", "HSV", "Lab", "Diverging", "Step").
const char* colorSpaceName(ColorSpace space);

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
    ColorSpace colorSpace = ColorSpace::RGB;
    bool hsvWrap = false; ///< HSV: go the short way round the hue circle (ParaView's HSVWrap)
    /// ParaView's NanColor, kept so that an export carries it; never sampled, because keylight
    /// refuses volumes with NaN voxels when it loads them (normalize, M2).
    std::optional<glm::dvec3> nanColor;

    /// Colour at x (in the points' own units) as vtkColorTransferFunction::GetColor gives it.
    glm::dvec3 color(double x) const;
    /// Opacity at x as vtkPiecewiseFunction::GetValue gives it.
    double alpha(double x) const;

    /// Samples RGBA at entry i, f_i = i/(n-1), for f in [0, 1]; window maps f to the data value
    /// lo + f (hi - lo) (used only when domain is DataValue), as vtkColorTransferFunction::
    /// GetTable(lo, hi, n) samples. Outside the points' range the end values hold.
    std::vector<glm::vec4> table(int entries, glm::dvec2 window = {0.0, 1.0}) const;
};

/// Default table size used by both renderers.
constexpr int kTransferTableSize = 1024;

/// Reads a ParaView colour-map preset file (an array of presets or one object with "RGBPoints"
/// and optionally "Points"); presetName picks one of several (empty: the first continuous one;
/// where several presets share the name, the continuous one). Categorical (IndexedColors)
/// presets and bad files throw InputError naming the file and the problem.
TransferFunction readParaViewTransferFunction(const std::filesystem::path& path,
                                              const std::string& presetName = "");
/// One ParaView preset object given as JSON text (e.g. built by the Python module from point
/// lists); `source` names it in messages as a file name would.
TransferFunction parseParaViewTransferFunction(const std::string& json, const std::string& source);

/// One entry of a preset file, for listings (`keylight presets`).
struct PresetSummary {
    std::string name;
    std::string colorSpace; ///< as written in the file ("Lab", "CIELAB", ...); "" when absent
    std::size_t colorPoints = 0;
    std::size_t opacityPoints = 0; ///< 0 where the preset has no "Points"
    bool categorical = false;      ///< IndexedColors: not usable as a continuous map
};
/// Every preset in a ParaView file, in file order, usable or not.
std::vector<PresetSummary> listParaViewPresets(const std::filesystem::path& path);
/// Writes one preset in ParaView's format (so a built-in can be edited in ParaView).
void writeParaViewTransferFunction(const std::filesystem::path& path, const TransferFunction& tf);

/// Built-in preset by name; throws InputError listing the known names.
TransferFunction builtinTransferFunction(const std::string& name);
std::vector<std::string> builtinTransferFunctionNames();

/// The continuous colour maps ParaView 5.11 ships (data/paraview_presets.json, embedded), each
/// rescaled to normalized x in [0, 1] as ParaView rescales a preset to the data range, with a
/// linear opacity ramp 0 -> 1.
const std::vector<TransferFunction>& paraViewPresets();

/// A file path (if it exists or ends in .json), a built-in preset name or the name of one of
/// paraViewPresets().
TransferFunction loadTransferFunction(const std::string& fileOrPreset);

} // namespace keylight
