#include "common/transfer_function.h"

#include "common/error.h"
#include "common/text.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

namespace keylight {

namespace fs = std::filesystem;

namespace {

std::string num(double v) {
    std::ostringstream s;
    s << v;
    return s.str();
}

glm::dvec3 evalColor(const std::vector<ColorPoint>& pts, double x) {
    if (pts.empty())
        return glm::dvec3(1.0);
    if (x <= pts.front().x)
        return pts.front().rgb;
    if (x >= pts.back().x)
        return pts.back().rgb;
    // First point strictly right of x: x0 <= x < x1, so x1 > x0 even with repeated x (a step).
    const auto hi = std::upper_bound(pts.begin(), pts.end(), x,
                                     [](double v, const ColorPoint& p) { return v < p.x; });
    const auto lo = hi - 1;
    const double w = (x - lo->x) / (hi->x - lo->x);
    return (1.0 - w) * lo->rgb + w * hi->rgb;
}

// vtkPiecewiseFunction::GetTable's interpolation: the left node's midpoint moves where the curve
// reaches half way, its sharpness bends the segment from linear (0) to a step at the midpoint (1).
double evalOpacity(const std::vector<OpacityPoint>& pts, double x) {
    if (x <= pts.front().x)
        return pts.front().alpha;
    if (x >= pts.back().x)
        return pts.back().alpha;
    const auto hi = std::upper_bound(pts.begin(), pts.end(), x,
                                     [](double v, const OpacityPoint& p) { return v < p.x; });
    const auto lo = hi - 1;
    const double y1 = lo->alpha, y2 = hi->alpha;
    const double midpoint = std::clamp(lo->midpoint, 0.00001, 0.99999);
    const double sharpness = lo->sharpness;
    double s = (x - lo->x) / (hi->x - lo->x);
    s = s < midpoint ? 0.5 * s / midpoint : 0.5 + 0.5 * (s - midpoint) / (1.0 - midpoint);
    if (sharpness > 0.99)
        return s < 0.5 ? y1 : y2;
    if (sharpness < 0.01)
        return (1.0 - s) * y1 + s * y2;
    if (s < 0.5)
        s = 0.5 * std::pow(s * 2.0, 1.0 + 10.0 * sharpness);
    else if (s > 0.5)
        s = 1.0 - 0.5 * std::pow((1.0 - s) * 2.0, 1.0 + 10.0 * sharpness);
    const double ss = s * s, sss = ss * s;
    const double h1 = 2 * sss - 3 * ss + 1;
    const double h2 = -2 * sss + 3 * ss;
    const double h3 = sss - 2 * ss + s;
    const double h4 = sss - ss;
    const double t = (1.0 - sharpness) * (y2 - y1);
    const double v = h1 * y1 + h2 * y2 + h3 * t + h4 * t;
    return std::clamp(v, std::min(y1, y2), std::max(y1, y2));
}

template <typename P> void requireSorted(const std::vector<P>& pts, const std::string& what) {
    for (std::size_t i = 1; i < pts.size(); ++i)
        if (!(pts[i].x >= pts[i - 1].x))
            throw InputError(what + ": point " + std::to_string(i) + " has x = " + num(pts[i].x) +
                             ", less than the previous x = " + num(pts[i - 1].x) +
                             "; points must be in non-decreasing x order");
}

} // namespace

std::vector<glm::vec4> TransferFunction::table(int entries, glm::dvec2 window) const {
    KEYLIGHT_CHECK(entries >= 2, "a transfer-function table needs at least 2 entries, asked for " +
                                     std::to_string(entries));
    const std::string what = "transfer function '" + name + "'";
    if (opacity.empty())
        throw InputError(what + ": no opacity Points");
    requireSorted(colors, what + " colours");
    requireSorted(opacity, what + " opacity");

    std::vector<ColorPoint> c = colors;
    std::vector<OpacityPoint> o = opacity;
    if (domain == TfDomain::DataValue) {
        const double lo = window.x, hi = window.y;
        if (!std::isfinite(lo) || !std::isfinite(hi) || !(lo < hi))
            throw InputError(what + ": data window [" + num(lo) + ", " + num(hi) +
                             "] is invalid; expected finite lo < hi");
        for (auto& p : c)
            p.x = (p.x - lo) / (hi - lo);
        for (auto& p : o)
            p.x = (p.x - lo) / (hi - lo);
    }

    std::vector<glm::vec4> out(static_cast<std::size_t>(entries));
    for (int i = 0; i < entries; ++i) {
        const double f = double(i) / double(entries - 1);
        const glm::dvec3 rgb = glm::clamp(evalColor(c, f), 0.0, 1.0);
        const double a = std::clamp(evalOpacity(o, f), 0.0, 1.0);
        out[std::size_t(i)] = glm::vec4(glm::vec3(rgb), float(a));
    }
    return out;
}

// ---------------------------------------------------------------------------------------------
// ParaView colour-map presets ("Save preset" / "Export" in the Color Map Editor).

namespace {

// Written next to the ParaView keys by writeParaViewTransferFunction, so a built-in preset (whose
// x is the normalized f) reads back as normalized instead of as data values. ParaView ignores it.
constexpr const char* kDomainKey = "keylight.Domain";

std::vector<double> numberArray(const fs::path& file, const std::string& preset,
                                const nlohmann::json& obj, const char* key) {
    const std::string where = file.string() + ": preset '" + preset + "': \"" + key + "\"";
    const auto& arr = obj.at(key);
    if (!arr.is_array())
        throw InputError(where + " must be an array of numbers");
    if (arr.size() % 4 != 0)
        throw InputError(
            where + " has " + std::to_string(arr.size()) + " numbers; expected a multiple of 4 (" +
            (std::string(key) == "RGBPoints" ? "x, r, g, b" : "x, alpha, midpoint, sharpness") +
            " per point)");
    if (arr.empty())
        throw InputError(where + " is empty; expected at least one point");
    std::vector<double> out;
    out.reserve(arr.size());
    for (std::size_t i = 0; i < arr.size(); ++i) {
        if (!arr[i].is_number())
            throw InputError(where + "[" + std::to_string(i) + "] is not a number");
        const double v = arr[i].get<double>();
        if (!std::isfinite(v))
            throw InputError(where + "[" + std::to_string(i) + "] is not finite");
        out.push_back(v);
    }
    return out;
}

void checkRange(const std::string& where, std::size_t point, const char* what, double v) {
    if (v < 0.0 || v > 1.0)
        throw InputError(where + ": point " + std::to_string(point) + " has " + what + " = " +
                         num(v) + "; expected a value in [0, 1]");
}

void checkOrder(const std::string& where, std::size_t point, double x, double prev) {
    if (x < prev)
        throw InputError(where + ": point " + std::to_string(point) + " (index " +
                         std::to_string(point * 4) + ") has x = " + num(x) +
                         ", less than the previous x = " + num(prev) +
                         "; points must be in non-decreasing x order");
}

TransferFunction parsePreset(const fs::path& file, const nlohmann::json& obj,
                             const std::string& presetName) {
    TransferFunction tf;
    tf.name = presetName.empty() ? file.stem().string() : presetName;
    tf.domain = TfDomain::DataValue;
    const std::string preset = tf.name;

    if (obj.contains("ColorSpace")) {
        if (!obj["ColorSpace"].is_string())
            throw InputError(file.string() + ": preset '" + preset +
                             "': \"ColorSpace\" must be a string");
        const std::string space = obj["ColorSpace"].get<std::string>();
        const std::string s = toLower(space);
        if (s == "lab" || s == "diverging" || s == "hsv") {
            std::cerr << "keylight: warning: " << file.string() << ": preset '" << preset
                      << "': ColorSpace '" << space << "' is interpolated in RGB\n";
        } else if (s != "rgb") {
            throw InputError(file.string() + ": preset '" + preset + "': ColorSpace '" + space +
                             "' is not supported; expected RGB (Lab, Diverging and HSV are read "
                             "as RGB)");
        }
    }
    if (!obj.contains("RGBPoints"))
        throw InputError(file.string() + ": preset '" + preset +
                         "' has no \"RGBPoints\"; expected [x, r, g, b, ...]");

    const std::string rgbWhere = file.string() + ": preset '" + preset + "': \"RGBPoints\"";
    const auto rgb = numberArray(file, preset, obj, "RGBPoints");
    for (std::size_t p = 0; p < rgb.size() / 4; ++p) {
        const double* v = &rgb[p * 4];
        if (p > 0)
            checkOrder(rgbWhere, p, v[0], rgb[(p - 1) * 4]);
        checkRange(rgbWhere, p, "red", v[1]);
        checkRange(rgbWhere, p, "green", v[2]);
        checkRange(rgbWhere, p, "blue", v[3]);
        tf.colors.push_back({v[0], glm::dvec3(v[1], v[2], v[3])});
    }

    if (obj.contains("Points")) {
        const std::string where = file.string() + ": preset '" + preset + "': \"Points\"";
        const auto pts = numberArray(file, preset, obj, "Points");
        for (std::size_t p = 0; p < pts.size() / 4; ++p) {
            const double* v = &pts[p * 4];
            if (p > 0)
                checkOrder(where, p, v[0], pts[(p - 1) * 4]);
            checkRange(where, p, "alpha", v[1]);
            checkRange(where, p, "midpoint", v[2]);
            checkRange(where, p, "sharpness", v[3]);
            tf.opacity.push_back({v[0], v[1], v[2], v[3]});
        }
    } else {
        const double x0 = tf.colors.front().x, x1 = tf.colors.back().x;
        std::cerr << "keylight: note: " << file.string() << ": preset '" << preset
                  << "' has no \"Points\"; using a linear opacity ramp 0 -> 1 over [" << x0 << ", "
                  << x1 << "]\n";
        tf.opacity = {{x0, 0.0}, {x1, 1.0}};
    }

    if (obj.contains(kDomainKey) && obj[kDomainKey].is_string() &&
        toLower(obj[kDomainKey].get<std::string>()) == "normalized")
        tf.domain = TfDomain::Normalized;
    return tf;
}

std::string presetNameOf(const nlohmann::json& obj) {
    if (obj.is_object() && obj.contains("Name") && obj["Name"].is_string())
        return obj["Name"].get<std::string>();
    return "";
}

} // namespace

TransferFunction readParaViewTransferFunction(const fs::path& path, const std::string& presetName) {
    std::ifstream in(path);
    if (!in)
        throw InputError(path.string() + ": cannot open the transfer-function file");
    nlohmann::json doc;
    try {
        doc = nlohmann::json::parse(in);
    } catch (const nlohmann::json::parse_error& e) {
        throw InputError(path.string() + ": malformed JSON: " + e.what());
    } catch (const nlohmann::json::exception& e) {
        // e.g. out_of_range 406: a number too large for a double (found by fuzz_tf_json)
        throw InputError(path.string() + ": unreadable JSON: " + e.what());
    }

    std::vector<const nlohmann::json*> presets;
    if (doc.is_array()) {
        for (std::size_t i = 0; i < doc.size(); ++i) {
            if (!doc[i].is_object())
                throw InputError(path.string() + ": element " + std::to_string(i) +
                                 " of the preset array is not an object");
            presets.push_back(&doc[i]);
        }
    } else if (doc.is_object()) {
        presets.push_back(&doc);
    } else {
        throw InputError(path.string() +
                         ": expected a ParaView preset object or an array of presets");
    }
    if (presets.empty())
        throw InputError(path.string() + ": the preset array is empty");

    const nlohmann::json* chosen = presets.front();
    if (!presetName.empty()) {
        chosen = nullptr;
        std::string names;
        for (const auto* p : presets) {
            const std::string n = presetNameOf(*p);
            if (n == presetName)
                chosen = p;
            names += (names.empty() ? "" : ", ") + ("'" + n + "'");
        }
        if (!chosen)
            throw InputError(path.string() + ": no preset named '" + presetName +
                             "'; available: " + names);
    }
    return parsePreset(path, *chosen, presetNameOf(*chosen));
}

TransferFunction parseParaViewTransferFunction(const std::string& json, const std::string& source) {
    nlohmann::json obj;
    try {
        obj = nlohmann::json::parse(json);
    } catch (const nlohmann::json::exception& e) {
        throw InputError(source + ": malformed JSON: " + e.what());
    }
    if (!obj.is_object())
        throw InputError(source + ": expected a ParaView preset object");
    return parsePreset(source, obj, presetNameOf(obj));
}

void writeParaViewTransferFunction(const fs::path& path, const TransferFunction& tf) {
    nlohmann::json obj;
    obj["Name"] = tf.name;
    obj["ColorSpace"] = "RGB";
    nlohmann::json rgb = nlohmann::json::array();
    for (const auto& c : tf.colors) {
        rgb.push_back(c.x);
        rgb.push_back(c.rgb.r);
        rgb.push_back(c.rgb.g);
        rgb.push_back(c.rgb.b);
    }
    nlohmann::json pts = nlohmann::json::array();
    for (const auto& o : tf.opacity) {
        pts.push_back(o.x);
        pts.push_back(o.alpha);
        pts.push_back(o.midpoint);
        pts.push_back(o.sharpness);
    }
    obj["RGBPoints"] = rgb;
    obj["Points"] = pts;
    if (tf.domain == TfDomain::Normalized)
        obj[kDomainKey] = "Normalized";
    const std::string text = nlohmann::json::array({obj}).dump(2) + "\n";

    // "x": never replace a file the user already has.
    std::FILE* f = std::fopen(path.string().c_str(), "wx");
    if (!f) {
        if (errno == EEXIST)
            throw InputError(path.string() + ": refusing to overwrite an existing file");
        throw InputError(path.string() + ": cannot create: " + std::strerror(errno));
    }
    const bool ok = std::fwrite(text.data(), 1, text.size(), f) == text.size();
    if (std::fclose(f) != 0 || !ok)
        throw InputError(path.string() + ": write failed");
}

// ---------------------------------------------------------------------------------------------
// Built-in presets, x = normalized f. Opacity is per reference step (one voxel), so a surface
// a couple of voxels thick needs 0.3-0.9 to read as a surface; ranges meant to be empty are
// exactly 0 so that air noise never fogs the image. The ramps were placed from each dataset's
// histogram; the comments give the ranges found.

namespace {

struct Rgb {
    double x, r, g, b;
};
struct Alpha {
    double x, a;
};

TransferFunction preset(std::string name, std::vector<Rgb> rgb, std::vector<Alpha> alpha) {
    TransferFunction tf;
    tf.name = std::move(name);
    tf.domain = TfDomain::Normalized;
    for (const auto& c : rgb)
        tf.colors.push_back({c.x, glm::dvec3(c.r, c.g, c.b)});
    for (const auto& a : alpha)
        tf.opacity.push_back({a.x, a.a});
    return tf;
}

std::vector<TransferFunction> makeBuiltins() {
    std::vector<TransferFunction> all;
    all.push_back(preset("grey", {{0.0, 0.0, 0.0, 0.0}, {1.0, 1.0, 1.0, 1.0}},
                         {{0.0, 0.0}, {0.1, 0.0}, {1.0, 0.8}}));

    // Generic CT in normalized units: soft tissue below ~0.3 is empty, bone ramps in above it.
    all.push_back(preset("ct-bone",
                         {{0.0, 0.8, 0.7, 0.6}, {0.5, 0.95, 0.9, 0.82}, {1.0, 1.0, 1.0, 1.0}},
                         {{0.0, 0.0}, {0.3, 0.0}, {0.45, 0.55}, {1.0, 0.9}}));
    // Skin is the air/tissue boundary band (partial-volume voxels between air and soft tissue);
    // the soft-tissue plateau itself stays empty so the skin reads as a thin shell.
    all.push_back(preset("ct-skin",
                         {{0.0, 0.85, 0.6, 0.5},
                          {0.22, 0.9, 0.68, 0.58},
                          {0.35, 0.9, 0.85, 0.75},
                          {1.0, 1.0, 1.0, 0.95}},
                         {{0.0, 0.0},
                          {0.08, 0.0},
                          {0.14, 0.2},
                          {0.2, 0.2},
                          {0.24, 0.0},
                          {0.34, 0.0},
                          {0.45, 0.6},
                          {1.0, 0.9}}));

    // bonsai_zfp8 (uint8): air 0 and a CT field-of-view artifact at 0.15-0.19 in the corners,
    // whose tail reaches ~0.21 and showed as a grey speckled floor (kept empty up to 0.215);
    // leaves 0.2-0.3, trunk 0.3-0.5, soil and stones 0.45-0.75, pot shell ~0.81.
    all.push_back(preset("bonsai",
                         {{0.0, 0.25, 0.6, 0.15},
                          {0.2, 0.25, 0.6, 0.15},
                          {0.32, 0.3, 0.5, 0.12},
                          {0.45, 0.38, 0.42, 0.15},
                          {0.5, 0.55, 0.38, 0.2},
                          {0.7, 0.6, 0.42, 0.25},
                          {0.82, 0.72, 0.45, 0.3},
                          {1.0, 0.9, 0.85, 0.8}},
                         {{0.0, 0.0},
                          {0.215, 0.0},
                          {0.27, 0.3},
                          {0.34, 0.45},
                          {0.45, 0.55},
                          {0.6, 0.7},
                          {0.8, 0.85},
                          {1.0, 0.9}}));

    // backpack_half_zfp8 (uint16, window 0..4929): air is exactly 0, fabric 0.02-0.25 (kept
    // faint: it fills much of the bag), plastics 0.3-0.45, metal 0.75-0.85.
    all.push_back(preset("backpack",
                         {{0.0, 0.45, 0.55, 0.75},
                          {0.25, 0.5, 0.6, 0.8},
                          {0.35, 0.95, 0.6, 0.3},
                          {0.5, 1.0, 0.85, 0.6},
                          {0.75, 1.0, 1.0, 0.95},
                          {1.0, 1.0, 1.0, 1.0}},
                         {{0.0, 0.0},
                          {0.03, 0.0},
                          {0.08, 0.008},
                          {0.25, 0.015},
                          {0.35, 0.3},
                          {0.5, 0.7},
                          {0.75, 0.9},
                          {1.0, 0.95}}));

    // boston_teapot (uint8): teapot shell 0.43-0.48, its edges 0.1-0.43, lobster 0.5-0.6 and
    // above; the container around the lobster (~0.05) stays empty.
    all.push_back(
        preset("teapot",
               {{0.0, 0.75, 0.82, 0.9},
                {0.48, 0.75, 0.82, 0.9},
                {0.51, 0.9, 0.25, 0.1},
                {0.7, 1.0, 0.45, 0.2},
                {1.0, 1.0, 0.7, 0.4}},
               {{0.0, 0.0}, {0.3, 0.0}, {0.4, 0.12}, {0.49, 0.12}, {0.53, 0.85}, {1.0, 0.9}}));

    // vis_male_head_zfp8 (uint8): air ~0, soft tissue plateau 0.25-0.28 (empty, it fills the
    // head), skin = the air/tissue boundary band 0.12-0.22, bone 0.35-0.65.
    all.push_back(preset("head",
                         {{0.0, 0.9, 0.62, 0.5},
                          {0.22, 0.92, 0.7, 0.6},
                          {0.35, 0.92, 0.86, 0.76},
                          {1.0, 1.0, 1.0, 0.95}},
                         {{0.0, 0.0},
                          {0.08, 0.0},
                          {0.13, 0.35},
                          {0.2, 0.35},
                          {0.24, 0.0},
                          {0.32, 0.0},
                          {0.42, 0.8},
                          {1.0, 0.9}}));

    // The procedural scene: soft ~0.35, medium ~0.6, hard ~0.85, empty below 0.15.
    all.push_back(preset("scene",
                         {{0.0, 0.95, 0.55, 0.45},
                          {0.45, 0.95, 0.55, 0.45},
                          {0.5, 0.35, 0.65, 0.95},
                          {0.7, 0.35, 0.65, 0.95},
                          {0.75, 0.95, 0.9, 0.7},
                          {1.0, 0.95, 0.9, 0.7}},
                         {{0.0, 0.0},
                          {0.15, 0.0},
                          {0.25, 0.3},
                          {0.45, 0.3},
                          {0.5, 0.6},
                          {0.7, 0.6},
                          {0.75, 0.9},
                          {1.0, 0.9}}));
    return all;
}

const std::vector<TransferFunction>& builtins() {
    static const std::vector<TransferFunction> all = makeBuiltins();
    return all;
}

} // namespace

std::vector<std::string> builtinTransferFunctionNames() {
    std::vector<std::string> names;
    for (const auto& tf : builtins())
        names.push_back(tf.name);
    return names;
}

TransferFunction builtinTransferFunction(const std::string& name) {
    std::string known;
    for (const auto& tf : builtins()) {
        if (tf.name == name)
            return tf;
        known += (known.empty() ? "" : ", ") + tf.name;
    }
    throw InputError("unknown transfer function '" + name + "'; built-in presets: " + known +
                     " (or give a ParaView .json file)");
}

TransferFunction loadTransferFunction(const std::string& fileOrPreset) {
    std::error_code ec;
    const fs::path p(fileOrPreset);
    const std::string ext = toLower(p.extension().string());
    if (fs::is_regular_file(p, ec) || ext == ".json")
        return readParaViewTransferFunction(p);
    return builtinTransferFunction(fileOrPreset);
}

} // namespace keylight
