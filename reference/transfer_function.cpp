// The reference renderer's own transfer function (M4): evaluated from the control points in double
// precision, written from VTK 9.1's vtkColorTransferFunction::GetTable and
// vtkPiecewiseFunction::GetTable (what docs/model.md "Transfer function" specifies) without
// common/transfer_function.cpp's table, so a wrong table entry there shows as a disagreement.
#include "reference/transfer_function.h"

#include "common/error.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace keylight::reference {

namespace {

constexpr double kPi = 3.14159265358979323846;

// ---- colour conversions of vtkMath (VTK 9.1): sRGB with its gamma, D65 white 0.9505/1/1.089,
// ---- VTK's four-digit matrices.

struct Hsv {
    double h, s, v;
};

Hsv toHsv(const glm::dvec3& c) {
    const double hi = std::max(c.r, std::max(c.g, c.b));
    const double lo = std::min(c.r, std::min(c.g, c.b));
    Hsv out{0.0, hi > 0.0 ? (hi - lo) / hi : 0.0, hi};
    if (out.s > 0.0) {
        const double span = hi - lo;
        // The sector of the largest channel, then the signed offset of the other two inside it.
        double h = c.r == hi   ? (c.g - c.b) / span
                   : c.g == hi ? 2.0 + (c.b - c.r) / span
                               : 4.0 + (c.r - c.g) / span;
        h /= 6.0;
        out.h = h < 0.0 ? h + 1.0 : h;
    }
    return out;
}

glm::dvec3 fromHsv(const Hsv& c) {
    // Pure hue on the colour wheel: six ramps, each ending at (and including) its upper edge,
    // as vtkMath::HSVToRGB cuts them; anything else (h <= 1/6 or h > 1) is the red-green ramp.
    const double h = c.h;
    glm::dvec3 pure;
    if (h > 1.0 / 6.0 && h <= 2.0 / 6.0)
        pure = {(2.0 / 6.0 - h) * 6.0, 1.0, 0.0};
    else if (h > 2.0 / 6.0 && h <= 3.0 / 6.0)
        pure = {0.0, 1.0, (h - 2.0 / 6.0) * 6.0};
    else if (h > 3.0 / 6.0 && h <= 4.0 / 6.0)
        pure = {0.0, (4.0 / 6.0 - h) * 6.0, 1.0};
    else if (h > 4.0 / 6.0 && h <= 5.0 / 6.0)
        pure = {(h - 4.0 / 6.0) * 6.0, 0.0, 1.0};
    else if (h > 5.0 / 6.0 && h <= 1.0)
        pure = {1.0, 0.0, (1.0 - h) * 6.0};
    else
        pure = {1.0, h * 6.0, 0.0};
    return c.v * (c.s * pure + glm::dvec3(1.0 - c.s));
}

constexpr double kWhite[3] = {0.9505, 1.000, 1.089};

glm::dvec3 toLab(const glm::dvec3& c) {
    double lin[3];
    for (int i = 0; i < 3; ++i)
        lin[i] = c[i] > 0.04045 ? std::pow((c[i] + 0.055) / 1.055, 2.4) : c[i] / 12.92;
    const double xyz[3] = {0.4124 * lin[0] + 0.3576 * lin[1] + 0.1805 * lin[2],
                           0.2126 * lin[0] + 0.7152 * lin[1] + 0.0722 * lin[2],
                           0.0193 * lin[0] + 0.1192 * lin[1] + 0.9505 * lin[2]};
    double f[3];
    for (int i = 0; i < 3; ++i) {
        const double t = xyz[i] / kWhite[i];
        f[i] = t > 0.008856 ? std::pow(t, 1.0 / 3.0) : 7.787 * t + 16.0 / 116.0;
    }
    return {116.0 * f[1] - 16.0, 500.0 * (f[0] - f[1]), 200.0 * (f[1] - f[2])};
}

glm::dvec3 fromLab(const glm::dvec3& lab) {
    const double fy = (lab.x + 16.0) / 116.0;
    const double f[3] = {fy + lab.y / 500.0, fy, fy - lab.z / 200.0};
    double xyz[3];
    for (int i = 0; i < 3; ++i) {
        const double cube = f[i] * f[i] * f[i];
        xyz[i] = kWhite[i] * (cube > 0.008856 ? cube : (f[i] - 16.0 / 116.0) / 7.787);
    }
    const double lin[3] = {3.2406 * xyz[0] - 1.5372 * xyz[1] - 0.4986 * xyz[2],
                           -0.9689 * xyz[0] + 1.8758 * xyz[1] + 0.0415 * xyz[2],
                           0.0557 * xyz[0] - 0.2040 * xyz[1] + 1.0570 * xyz[2]};
    glm::dvec3 c;
    for (int i = 0; i < 3; ++i)
        c[i] = lin[i] > 0.0031308 ? 1.055 * std::pow(lin[i], 1.0 / 2.4) - 0.055 : 12.92 * lin[i];
    // Out of gamut: VTK scales so the largest channel is 1, then drops negative channels.
    const double top = std::max(c.r, std::max(c.g, c.b));
    if (top > 1.0)
        c /= top;
    return glm::max(c, glm::dvec3(0.0));
}

// ---- Moreland's diverging interpolation in Msh (polar Lab), as VTK 9.1 does it.

glm::dvec3 toMsh(const glm::dvec3& lab) {
    const double m = std::sqrt(lab.x * lab.x + lab.y * lab.y + lab.z * lab.z);
    const double s = m > 0.001 ? std::acos(lab.x / m) : 0.0;
    return {m, s, s > 0.001 ? std::atan2(lab.z, lab.y) : 0.0};
}

glm::dvec3 fromMsh(const glm::dvec3& msh) {
    const double r = msh.x * std::sin(msh.y);
    return {msh.x * std::cos(msh.y), r * std::cos(msh.z), r * std::sin(msh.z)};
}

double hueDistance(double a, double b) { // in [0, pi]
    const double d = std::fmod(std::fabs(a - b), 2.0 * kPi);
    return d > kPi ? 2.0 * kPi - d : d;
}

// Hue for the unsaturated end so that the walk from the saturated end looks even.
double spunHue(const glm::dvec3& saturated, double unsaturatedM) {
    if (saturated.x >= unsaturatedM - 0.1)
        return saturated.z;
    const double spin = saturated.y *
                        std::sqrt(unsaturatedM * unsaturatedM - saturated.x * saturated.x) /
                        (saturated.x * std::sin(saturated.y));
    return saturated.z > -0.3 * kPi ? saturated.z + spin : saturated.z - spin;
}

glm::dvec3 diverging(double s, const glm::dvec3& c1, const glm::dvec3& c2) {
    glm::dvec3 a = toMsh(toLab(c1)), b = toMsh(toLab(c2));
    // Two distinct saturated ends get a white (at least M = 88) in the middle.
    if (a.y > 0.05 && b.y > 0.05 && hueDistance(a.z, b.z) > 0.33 * kPi) {
        const double white = std::max(88.0, std::max(a.x, b.x));
        if (s < 0.5) {
            b = {white, 0.0, 0.0};
            s *= 2.0;
        } else {
            a = {white, 0.0, 0.0};
            s = 2.0 * s - 1.0;
        }
    }
    if (a.y < 0.05 && b.y > 0.05)
        a.z = spunHue(b, a.x);
    else if (b.y < 0.05 && a.y > 0.05)
        b.z = spunHue(a, b.x);
    return fromLab(fromMsh((1.0 - s) * a + s * b));
}

// ---- Where a sample falls among the points, and the midpoint / sharpness shaping.

// VTK's rule: the segment [x_{k-1}, x_k] with k the first point at or after x, so a sample on a
// point uses the segment that ends there. Returns k; 0 means at or before the first point.
template <class Points> std::size_t segmentEnd(const Points& points, double x) {
    std::size_t k = 0;
    while (k < points.size() && x > points[k].x)
        ++k;
    return k;
}

// The position s in [0, 1] inside a segment after the midpoint's piecewise-linear remap.
double midpointRemap(double s, double midpoint) {
    const double m = std::clamp(midpoint, 0.00001, 0.99999);
    return s < m ? 0.5 * s / m : 0.5 + 0.5 * (s - m) / (1.0 - m);
}

// The sharpness Hermite blend of VTK (0.01 <= sharpness <= 0.99): the weights of the two ends
// and of the shared tangent (1 - sharpness)(y2 - y1).
struct Hermite {
    double w1, w2, wt;
};
Hermite hermite(double s, double sharpness) {
    const double e = 1.0 + 10.0 * sharpness;
    if (s < 0.5)
        s = 0.5 * std::pow(2.0 * s, e);
    else if (s > 0.5)
        s = 1.0 - 0.5 * std::pow(2.0 * (1.0 - s), e);
    const double s2 = s * s, s3 = s2 * s;
    return {2.0 * s3 - 3.0 * s2 + 1.0, 3.0 * s2 - 2.0 * s3, (s3 - 2.0 * s2 + s) + (s3 - s2)};
}

// Colour between two points at remapped position s, in the function's colour space (linear
// interpolation of the points' colours there; ParaView colour points have sharpness 0).
glm::dvec3 interpolateColour(const TransferFunction& tf, double s, const glm::dvec3& c1,
                             const glm::dvec3& c2) {
    switch (tf.colorSpace) {
    case ColorSpace::RGB:
        return (1.0 - s) * c1 + s * c2;
    case ColorSpace::Step:
        return c2; // no interpolation: the colour of the point that ends the segment
    case ColorSpace::HSV: {
        Hsv a = toHsv(c1), b = toHsv(c2);
        if (tf.hsvWrap && std::fabs(a.h - b.h) > 0.5)
            (a.h > b.h ? a.h : b.h) -= 1.0; // go the short way round
        double h = (1.0 - s) * a.h + s * b.h;
        if (h < 0.0)
            h += 1.0;
        return fromHsv({h, (1.0 - s) * a.s + s * b.s, (1.0 - s) * a.v + s * b.v});
    }
    case ColorSpace::Lab:
        return fromLab((1.0 - s) * toLab(c1) + s * toLab(c2));
    case ColorSpace::Diverging:
        return diverging(s, c1, c2);
    }
    throw Error("reference transfer function: unknown colour space");
}

} // namespace

glm::dvec3 colourAt(const TransferFunction& tf, double x) {
    const auto& p = tf.colors;
    KEYLIGHT_CHECK(!p.empty(), "reference transfer function '" + tf.name + "' has no colours");
    if (x > p.back().x)
        return p.back().rgb;
    const std::size_t k = segmentEnd(p, x);
    if (k == 0)
        return p.front().rgb; // before or on the first point
    const double width = p[k].x - p[k - 1].x;
    const double s = midpointRemap(width != 0.0 ? (x - p[k - 1].x) / width : 0.0, 0.5);
    return interpolateColour(tf, s, p[k - 1].rgb, p[k].rgb);
}

double opacityAt(const TransferFunction& tf, double x) {
    const auto& p = tf.opacity;
    KEYLIGHT_CHECK(!p.empty(), "reference transfer function '" + tf.name + "' has no opacity");
    const std::size_t k = segmentEnd(p, x);
    if (k >= p.size())
        return p.back().alpha;
    if (k == 0)
        return p.front().alpha;
    const OpacityPoint& a = p[k - 1];
    const OpacityPoint& b = p[k];
    const double width = b.x - a.x;
    const double s = midpointRemap(width != 0.0 ? (x - a.x) / width : 0.0, a.midpoint);
    if (a.sharpness > 0.99)
        return s < 0.5 ? a.alpha : b.alpha;
    if (a.sharpness < 0.01)
        return (1.0 - s) * a.alpha + s * b.alpha;
    const Hermite w = hermite(s, a.sharpness);
    const double value =
        w.w1 * a.alpha + w.w2 * b.alpha + w.wt * (1.0 - a.sharpness) * (b.alpha - a.alpha);
    return std::clamp(value, std::min(a.alpha, b.alpha), std::max(a.alpha, b.alpha));
}

TransferTable transferTable(const TransferFunction& tf, glm::dvec2 window, int entries) {
    KEYLIGHT_CHECK(entries >= 2, "reference transfer function: " + std::to_string(entries) +
                                     " entries; expected at least 2");
    TransferTable table(static_cast<std::size_t>(entries));
    for (int i = 0; i < entries; ++i) {
        const double f = double(i) / double(entries - 1);
        const double x =
            tf.domain == TfDomain::DataValue ? window.x + f * (window.y - window.x) : f;
        table[std::size_t(i)] = glm::dvec4(colourAt(tf, x), opacityAt(tf, x));
    }
    return table;
}

TransferTable transferTable(const TransferFunction& tf, const Volume& volume) {
    return transferTable(tf, {volume.windowLo, volume.windowHi}, kTransferTableSize);
}

TransferTable fromSharedTable(const std::vector<glm::vec4>& table) {
    return TransferTable(table.begin(), table.end());
}

} // namespace keylight::reference
