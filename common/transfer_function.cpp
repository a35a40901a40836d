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
#include <string_view>

namespace keylight {

/// data/paraview_presets.json, embedded at build time (cmake/embed_file.cmake).
std::string_view embeddedParaViewPresets();

namespace fs = std::filesystem;

namespace {

std::string num(double v) {
    std::ostringstream s;
    s << v;
    return s.str();
}

// ---------------------------------------------------------------------------------------------
// Colour spaces, as VTK 9.1's vtkMath converts them (sRGB with its gamma, D65 white 0.9505/1/1.089,
// VTK's rounded matrix coefficients): the same constants give the same colours as ParaView.

glm::dvec3 rgbToHsv(const glm::dvec3& c) {
    const double cmax = std::max({c.r, c.g, c.b}), cmin = std::min({c.r, c.g, c.b});
    const double v = cmax;
    const double s = v > 0.0 ? (cmax - cmin) / cmax : 0.0;
    if (!(s > 0.0))
        return {0.0, s, v};
    double h;
    if (c.r == cmax)
        h = (1.0 / 6.0) * (c.g - c.b) / (cmax - cmin);
    else if (c.g == cmax)
        h = 1.0 / 3.0 + (1.0 / 6.0) * (c.b - c.r) / (cmax - cmin);
    else
        h = 2.0 / 3.0 + (1.0 / 6.0) * (c.r - c.g) / (cmax - cmin);
    return {h < 0.0 ? h + 1.0 : h, s, v};
}

glm::dvec3 hsvToRgb(const glm::dvec3& hsv) {
    const double h = hsv.x, s = hsv.y, v = hsv.z;
    constexpr double third = 1.0 / 3.0, sixth = 1.0 / 6.0;
    glm::dvec3 c;
    if (h > sixth && h <= third)
        c = {(third - h) / sixth, 1.0, 0.0};
    else if (h > third && h <= 0.5)
        c = {0.0, 1.0, (h - third) / sixth};
    else if (h > 0.5 && h <= 2.0 * third)
        c = {0.0, (2.0 * third - h) / sixth, 1.0};
    else if (h > 2.0 * third && h <= 5.0 * sixth)
        c = {(h - 2.0 * third) / sixth, 0.0, 1.0};
    else if (h > 5.0 * sixth && h <= 1.0)
        c = {1.0, 0.0, (1.0 - h) / sixth};
    else
        c = {1.0, h / sixth, 0.0};
    return (s * c + (1.0 - s)) * v;
}

constexpr glm::dvec3 kD65{0.9505, 1.000, 1.089};

glm::dvec3 rgbToLab(const glm::dvec3& c) {
    const auto linear = [](double u) {
        return u > 0.04045 ? std::pow((u + 0.055) / 1.055, 2.4) : u / 12.92;
    };
    const double r = linear(c.r), g = linear(c.g), b = linear(c.b);
    const glm::dvec3 xyz{r * 0.4124 + g * 0.3576 + b * 0.1805, r * 0.2126 + g * 0.7152 + b * 0.0722,
                         r * 0.0193 + g * 0.1192 + b * 0.9505};
    const auto f = [](double t) {
        return t > 0.008856 ? std::pow(t, 1.0 / 3.0) : 7.787 * t + 16.0 / 116.0;
    };
    const double fx = f(xyz.x / kD65.x), fy = f(xyz.y / kD65.y), fz = f(xyz.z / kD65.z);
    return {116.0 * fy - 16.0, 500.0 * (fx - fy), 200.0 * (fy - fz)};
}

glm::dvec3 labToRgb(const glm::dvec3& lab) {
    const double fy = (lab.x + 16.0) / 116.0;
    const double fx = lab.y / 500.0 + fy, fz = fy - lab.z / 200.0;
    const auto finv = [](double t) {
        const double t3 = std::pow(t, 3);
        return t3 > 0.008856 ? t3 : (t - 16.0 / 116.0) / 7.787;
    };
    const double x = kD65.x * finv(fx), y = kD65.y * finv(fy), z = kD65.z * finv(fz);
    const auto gamma = [](double u) {
        return u > 0.0031308 ? 1.055 * std::pow(u, 1.0 / 2.4) - 0.055 : 12.92 * u;
    };
    glm::dvec3 c{gamma(x * 3.2406 + y * -1.5372 + z * -0.4986),
                 gamma(x * -0.9689 + y * 1.8758 + z * 0.0415),
                 gamma(x * 0.0557 + y * -0.2040 + z * 1.0570)};
    // VTK clips out-of-gamut colours by scaling the largest channel to 1, then cuts negatives.
    const double top = std::max({c.r, c.g, c.b});
    if (top > 1.0)
        c /= top;
    return glm::max(c, glm::dvec3(0.0));
}

// Moreland's diverging maps ("Diverging Color Maps for Scientific Visualization", 2009): Lab in
// polar form, magnitude M, saturation s (angle from the L axis) and hue h.
glm::dvec3 labToMsh(const glm::dvec3& lab) {
    const double m = glm::length(lab);
    const double s = m > 0.001 ? std::acos(lab.x / m) : 0.0;
    const double h = s > 0.001 ? std::atan2(lab.z, lab.y) : 0.0;
    return {m, s, h};
}

glm::dvec3 mshToLab(const glm::dvec3& msh) {
    return {msh.x * std::cos(msh.y), msh.x * std::sin(msh.y) * std::cos(msh.z),
            msh.x * std::sin(msh.y) * std::sin(msh.z)};
}

/// The smaller angle between two hues, in [0, pi].
double angleDiff(double a1, double a2) {
    constexpr double pi = 3.14159265358979323846;
    double d = std::abs(a1 - a2);
    while (d >= 2.0 * pi)
        d -= 2.0 * pi;
    return d > pi ? 2.0 * pi - d : d;
}

/// A hue for an unsaturated end so that the path from the saturated end spins evenly.
double adjustHue(const glm::dvec3& msh, double unsatM) {
    constexpr double pi = 3.14159265358979323846;
    if (msh.x >= unsatM - 0.1)
        return msh.z;
    const double spin =
        msh.y * std::sqrt(unsatM * unsatM - msh.x * msh.x) / (msh.x * std::sin(msh.y));
    return msh.z > -0.3 * pi ? msh.z + spin : msh.z - spin;
}

glm::dvec3 interpolateDiverging(double s, const glm::dvec3& rgb1, const glm::dvec3& rgb2) {
    constexpr double pi = 3.14159265358979323846;
    glm::dvec3 m1 = labToMsh(rgbToLab(rgb1)), m2 = labToMsh(rgbToLab(rgb2));
    // Two distinct saturated ends: pass through white (at least M = 88) half way.
    if (m1.y > 0.05 && m2.y > 0.05 && angleDiff(m1.z, m2.z) > 0.33 * pi) {
        const double mid = std::max({m1.x, m2.x, 88.0});
        if (s < 0.5) {
            m2 = {mid, 0.0, 0.0};
            s = 2.0 * s;
        } else {
            m1 = {mid, 0.0, 0.0};
            s = 2.0 * s - 1.0;
        }
    }
    // An unsaturated end has no meaningful hue: borrow one from the saturated end.
    if (m1.y < 0.05 && m2.y > 0.05)
        m1.z = adjustHue(m2, m1.x);
    else if (m2.y < 0.05 && m1.y > 0.05)
        m2.z = adjustHue(m1, m2.x);
    // VTK 9.1 (ParaView 5.11) blends the hue linearly; VTK 9.6 takes the short way round.
    const glm::dvec3 m = (1 - s) * m1 + s * m2;
    return labToRgb(mshToLab(m));
}

/// The colour a fraction s of the way from rgb1 to rgb2 (ParaView's points have midpoint 0.5 and
/// sharpness 0, so this is VTK's piecewise-linear branch).
glm::dvec3 interpolate(ColorSpace space, bool hsvWrap, double s, const glm::dvec3& rgb1,
                       const glm::dvec3& rgb2) {
    switch (space) {
    case ColorSpace::RGB:
        return (1 - s) * rgb1 + s * rgb2;
    case ColorSpace::Step:
        return rgb2; // an interval takes the colour of its right point
    case ColorSpace::HSV: {
        glm::dvec3 h1 = rgbToHsv(rgb1), h2 = rgbToHsv(rgb2);
        if (hsvWrap && std::abs(h1.x - h2.x) > 0.5)
            (h1.x > h2.x ? h1.x : h2.x) -= 1.0;
        glm::dvec3 h = (1 - s) * h1 + s * h2;
        if (h.x < 0.0)
            h.x += 1.0;
        return hsvToRgb(h);
    }
    case ColorSpace::Lab:
        return labToRgb((1 - s) * rgbToLab(rgb1) + s * rgbToLab(rgb2));
    case ColorSpace::Diverging:
        return interpolateDiverging(s, rgb1, rgb2);
    }
    return rgb1;
}

// vtkColorTransferFunction::GetTable's rule: below the first point or at it, the first colour;
// above the last, the last; otherwise the segment that ends at the first point with x >= x, so a
// sample exactly on a point takes that point's colour (what Step maps rely on).
glm::dvec3 evalColor(const TransferFunction& tf, const std::vector<ColorPoint>& pts, double x) {
    if (pts.empty())
        return glm::dvec3(1.0);
    if (x > pts.back().x)
        return pts.back().rgb;
    if (x <= pts.front().x)
        return pts.front().rgb;
    const auto hi = std::lower_bound(pts.begin(), pts.end(), x,
                                     [](const ColorPoint& p, double v) { return p.x < v; });
    const auto lo = hi - 1;
    const double s = hi->x != lo->x ? (x - lo->x) / (hi->x - lo->x) : 0.0;
    return glm::clamp(interpolate(tf.colorSpace, tf.hsvWrap, s, lo->rgb, hi->rgb), 0.0, 1.0);
}

// vtkPiecewiseFunction::GetTable's interpolation (VTK 9.1, the VTK of ParaView 5.11): the
// segment is chosen as for colours; the left node's midpoint moves where the curve reaches half
// way, its sharpness bends the segment from linear (0) to a step at the midpoint (1).
double evalOpacity(const std::vector<OpacityPoint>& pts, double x) {
    if (x > pts.back().x)
        return pts.back().alpha;
    if (x <= pts.front().x)
        return pts.front().alpha;
    const auto hi = std::lower_bound(pts.begin(), pts.end(), x,
                                     [](const OpacityPoint& p, double v) { return p.x < v; });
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

const char* colorSpaceName(ColorSpace space) {
    switch (space) {
    case ColorSpace::RGB:
        return "RGB";
    case ColorSpace::HSV:
        return "HSV";
    case ColorSpace::Lab:
        return "Lab";
    case ColorSpace::Diverging:
        return "Diverging";
    case ColorSpace::Step:
        return "Step";
    }
    return "RGB";
}

glm::dvec3 TransferFunction::color(double x) const {
    return evalColor(*this, colors, x);
}

double TransferFunction::alpha(double x) const {
    return opacity.empty() ? 1.0 : std::clamp(evalOpacity(opacity, x), 0.0, 1.0);
}

std::vector<glm::vec4> TransferFunction::table(int entries, glm::dvec2 window) const {
    KEYLIGHT_CHECK(entries >= 2, "a transfer-function table needs at least 2 entries, asked for " +
                                     std::to_string(entries));
    const std::string what = "transfer function '" + name + "'";
    if (opacity.empty())
        throw InputError(what + ": no opacity Points");
    requireSorted(colors, what + " colours");
    requireSorted(opacity, what + " opacity");

    double lo = 0.0, hi = 1.0;
    if (domain == TfDomain::DataValue) {
        lo = window.x;
        hi = window.y;
        if (!std::isfinite(lo) || !std::isfinite(hi) || !(lo < hi))
            throw InputError(what + ": data window [" + num(lo) + ", " + num(hi) +
                             "] is invalid; expected finite lo < hi");
    }
    // The points stay in their own units and the samples move, as in VTK's GetTable: a sample
    // that lands on a point (a Step map's edge) compares equal to it.
    std::vector<glm::vec4> out(static_cast<std::size_t>(entries));
    for (int i = 0; i < entries; ++i) {
        const double x = lo + (double(i) / double(entries - 1)) * (hi - lo);
        out[std::size_t(i)] = glm::vec4(glm::vec3(color(x)), float(alpha(x)));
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

/// ParaView's ColorSpace strings (vtkSMTransferFunctionProxy's enumeration, and "CIELAB" as
/// some presets spell Lab). Lab/CIEDE2000 has no equivalent here.
std::optional<ColorSpace> parseColorSpace(const std::string& text) {
    const std::string s = toLower(text);
    if (s == "rgb")
        return ColorSpace::RGB;
    if (s == "hsv")
        return ColorSpace::HSV;
    if (s == "lab" || s == "cielab")
        return ColorSpace::Lab;
    if (s == "diverging")
        return ColorSpace::Diverging;
    if (s == "step")
        return ColorSpace::Step;
    return std::nullopt;
}

bool isCategorical(const nlohmann::json& obj) {
    return obj.contains("IndexedColors") && !obj.contains("RGBPoints");
}

struct ParseOptions {
    bool quiet = false; ///< no note about a missing "Points" (the embedded presets)
};

TransferFunction parsePreset(const fs::path& file, const nlohmann::json& obj,
                             const std::string& presetName, ParseOptions options = {}) {
    TransferFunction tf;
    tf.name = presetName.empty() ? file.stem().string() : presetName;
    tf.domain = TfDomain::DataValue;
    const std::string preset = tf.name;
    const std::string where = file.string() + ": preset '" + preset + "'";

    if (isCategorical(obj))
        throw InputError(where + " is categorical (IndexedColors: one colour per annotated "
                                 "value); keylight maps continuous data and needs a preset "
                                 "with \"RGBPoints\" (`keylight presets` lists them)");
    if (obj.contains("ColorSpace")) {
        if (!obj["ColorSpace"].is_string())
            throw InputError(where + ": \"ColorSpace\" must be a string");
        const std::string space = obj["ColorSpace"].get<std::string>();
        const auto parsed = parseColorSpace(space);
        if (!parsed)
            throw InputError(where + ": ColorSpace '" + space +
                             "' is not supported; expected RGB, HSV, Lab (or CIELAB), Diverging "
                             "or Step");
        tf.colorSpace = *parsed;
    }
    if (obj.contains("HSVWrap")) {
        const auto& w = obj["HSVWrap"];
        if (!w.is_boolean() && !w.is_number())
            throw InputError(where + ": \"HSVWrap\" must be 0 or 1");
        tf.hsvWrap = w.is_boolean() ? w.get<bool>() : w.get<double>() != 0.0;
    }
    if (obj.contains("UseLogScale")) {
        const auto& l = obj["UseLogScale"];
        if ((l.is_boolean() && l.get<bool>()) || (l.is_number() && l.get<double>() != 0.0))
            throw InputError(where + ": \"UseLogScale\" is on; keylight interpolates points in "
                                     "linear data values only");
    }
    if (!obj.contains("RGBPoints"))
        throw InputError(where + " has no \"RGBPoints\"; expected [x, r, g, b, ...]");

    const std::string rgbWhere = where + ": \"RGBPoints\"";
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
    if (obj.contains("NanColor")) {
        const auto& n = obj["NanColor"];
        if (!n.is_array() || n.size() != 3 || !n[0].is_number() || !n[1].is_number() ||
            !n[2].is_number())
            throw InputError(where + ": \"NanColor\" must be [r, g, b]");
        glm::dvec3 c(n[0].get<double>(), n[1].get<double>(), n[2].get<double>());
        for (int k = 0; k < 3; ++k)
            if (!(c[k] >= 0.0 && c[k] <= 1.0))
                throw InputError(where + ": \"NanColor\"[" + std::to_string(k) +
                                 "] = " + num(c[k]) + "; expected a value in [0, 1]");
        tf.nanColor = c;
    }

    if (obj.contains("Points")) {
        const std::string ptsWhere = where + ": \"Points\"";
        const auto pts = numberArray(file, preset, obj, "Points");
        for (std::size_t p = 0; p < pts.size() / 4; ++p) {
            const double* v = &pts[p * 4];
            if (p > 0)
                checkOrder(ptsWhere, p, v[0], pts[(p - 1) * 4]);
            checkRange(ptsWhere, p, "alpha", v[1]);
            checkRange(ptsWhere, p, "midpoint", v[2]);
            checkRange(ptsWhere, p, "sharpness", v[3]);
            tf.opacity.push_back({v[0], v[1], v[2], v[3]});
        }
    } else {
        const double x0 = tf.colors.front().x, x1 = tf.colors.back().x;
        if (!options.quiet)
            std::cerr << "keylight: note: " << where << " has no \"Points\"; using a linear "
                      << "opacity ramp 0 -> 1 over [" << x0 << ", " << x1 << "]\n";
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

nlohmann::json parseJsonFile(const fs::path& path) {
    std::ifstream in(path);
    if (!in)
        throw InputError(path.string() + ": cannot open the transfer-function file");
    try {
        return nlohmann::json::parse(in);
    } catch (const nlohmann::json::parse_error& e) {
        throw InputError(path.string() + ": malformed JSON: " + e.what());
    } catch (const nlohmann::json::exception& e) {
        // e.g. out_of_range 406: a number too large for a double (found by fuzz_tf_json)
        throw InputError(path.string() + ": unreadable JSON: " + e.what());
    }
}

/// The preset objects of a document: an array of them, or one object.
std::vector<const nlohmann::json*> presetObjects(const fs::path& path, const nlohmann::json& doc) {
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
    return presets;
}

/// Picks the preset to read: by name (the continuous one where a categorical one shares it), or
/// the first continuous one.
std::size_t choosePreset(const fs::path& path, const std::vector<const nlohmann::json*>& presets,
                         const std::string& presetName) {
    std::vector<std::size_t> named, usable;
    for (std::size_t i = 0; i < presets.size(); ++i) {
        const bool match = presetName.empty() || presetNameOf(*presets[i]) == presetName;
        if (match)
            named.push_back(i);
        if (match && !isCategorical(*presets[i]))
            usable.push_back(i);
    }
    if (named.empty()) {
        std::string names;
        for (const auto* p : presets)
            names += (names.empty() ? "" : ", ") + ("'" + presetNameOf(*p) + "'");
        throw InputError(path.string() + ": no preset named '" + presetName +
                         "'; available: " + names);
    }
    if (usable.empty())
        return named.front(); // parsePreset says why it is unusable
    if (usable.size() > 1 && !presetName.empty()) {
        std::string list;
        for (std::size_t i : usable)
            list += (list.empty() ? "" : ", ") + ("element " + std::to_string(i));
        std::cerr << "keylight: warning: " << path.string() << ": " << usable.size()
                  << " continuous presets are named '" << presetName << "' (" << list
                  << "); using element " << usable.front() << "\n";
    }
    return usable.front();
}

} // namespace

TransferFunction readParaViewTransferFunction(const fs::path& path, const std::string& presetName) {
    const nlohmann::json doc = parseJsonFile(path);
    const auto presets = presetObjects(path, doc);
    const std::size_t i = choosePreset(path, presets, presetName);
    return parsePreset(path, *presets[i], presetNameOf(*presets[i]));
}

std::vector<PresetSummary> listParaViewPresets(const fs::path& path) {
    const nlohmann::json doc = parseJsonFile(path);
    std::vector<PresetSummary> out;
    for (const auto* p : presetObjects(path, doc)) {
        PresetSummary s;
        s.name = presetNameOf(*p);
        s.categorical = isCategorical(*p);
        if (p->contains("ColorSpace") && (*p)["ColorSpace"].is_string())
            s.colorSpace = (*p)["ColorSpace"].get<std::string>();
        const auto count = [&](const char* key, std::size_t per) {
            return p->contains(key) && (*p)[key].is_array() ? (*p)[key].size() / per : 0;
        };
        s.colorPoints = s.categorical ? count("IndexedColors", 3) : count("RGBPoints", 4);
        s.opacityPoints = count("Points", 4);
        out.push_back(s);
    }
    return out;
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
    obj["ColorSpace"] = colorSpaceName(tf.colorSpace);
    if (tf.hsvWrap)
        obj["HSVWrap"] = 1;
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
    if (tf.nanColor)
        obj["NanColor"] = {tf.nanColor->r, tf.nanColor->g, tf.nanColor->b};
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
// ParaView 5.11's continuous colour maps, embedded from data/paraview_presets.json.

const std::vector<TransferFunction>& paraViewPresets() {
    static const std::vector<TransferFunction> all = [] {
        const fs::path source = "data/paraview_presets.json (embedded)";
        const nlohmann::json doc = nlohmann::json::parse(embeddedParaViewPresets());
        std::vector<TransferFunction> out;
        for (const auto* p : presetObjects(source, doc)) {
            TransferFunction tf = parsePreset(source, *p, presetNameOf(*p), {true});
            // Rescale to [0, 1] as ParaView rescales a preset to the data range on apply.
            const double x0 = tf.colors.front().x, x1 = tf.colors.back().x;
            const double span = x1 > x0 ? x1 - x0 : 1.0;
            for (auto& c : tf.colors)
                c.x = (c.x - x0) / span;
            tf.opacity = {{0.0, 0.0}, {1.0, 1.0}};
            tf.domain = TfDomain::Normalized;
            out.push_back(std::move(tf));
        }
        return out;
    }();
    return all;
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
    for (const auto& tf : builtins())
        if (tf.name == fileOrPreset)
            return tf;
    for (const auto& tf : paraViewPresets())
        if (tf.name == fileOrPreset)
            return tf;
    std::string known;
    for (const auto& tf : builtins())
        known += (known.empty() ? "" : ", ") + tf.name;
    throw InputError("unknown transfer function '" + fileOrPreset + "'; built-in presets: " +
                     known + ", and ParaView's " + std::to_string(paraViewPresets().size()) +
                     " colour maps by name (`keylight presets` lists them), or a ParaView .json "
                     "file");
}

} // namespace keylight
