#pragma once
// Shared checks of the stress tests (issue 6): the OpenCL renderer against the reference on
// small, extreme inputs. Every result is checked for finite values, non-negative pixels, the M16
// bounds of the light volume, and agreement with the reference; the worst agreement seen is kept
// per test and printed, so the report can state measured numbers.
#include "common/image.h"
#include "common/params.h"
#include "common/transfer_function.h"
#include "common/volume.h"
#include "compare/image_diff.h"
#include "host/renderer.h"
#include "reference/reference_renderer.h"
#include "tests/support/cl_fixture.h"

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

namespace keylight::test {

// Image agreement, one rule for every image (issue 18): max abs <= kMaxAbs * peak AND PSNR >=
// kMinPsnr (relative to the peak), both over every pixel not excluded by the rule below; no
// escape after the comparison.
//
// Where kMaxAbs comes from (float rounding, u = 2^-24 = 6.0e-8): a pixel is sum_k T_k a_k c_k +
// T background. Each sample's a_k c_k carries a relative error of at most m u with m ~ 64 (the
// trilinear blend, the table lookup, log1p/exp at <= 4 ulp each in OpenCL C, phase and shading),
// and T_k the product of k factors, 2 k u; with sum_k T_k a_k <= 1 that is at most
// peak (m + 2 N) u = 2.4e-4 peak for N = 2000 samples (the stress volumes are <= 12 cells a side,
// so N stays below 2000 down to step scale 1/64), plus the light volume's error (kLightMaxAbs =
// 1e-4 per cell, the trilinear read does not enlarge it) times C P L_local <= 2.6 for the
// stress cases' defaults: 2.4e-4 + 2.6e-4 = 5e-4. Pixel values above 1 (a bright phase function,
// k_a + k_d + k_s > 1) scale the rounding, so both bounds are relative to the brightest pixel
// when that exceeds 1. kMinPsnr asks the RMS error to stay below the light volume's per-cell bound
// (1e-4 of the peak: 80 dB): rounding does not make every pixel reach its worst case.
//
// The exclusion rule, decided before the OpenCL image is rendered and from the reference alone:
// a pixel is ill-conditioned when the reference itself moves by more than a quarter of the max
// abs bound under nudges of its inputs the size of float rounding (step and camera distance by
// 1e-6 relative, the camera angles by 1e-5 degrees, the early-termination threshold by 1e-4;
// referenceSpread). Such a pixel sits on a discontinuity of the model (the sample count changes
// where (t1 - t0) / step crosses a half-integer, a ray grazes the box, T crosses the early
// termination threshold) or behind a one-entry spike of the table, where the float path's own
// rounding moves it as far, so its difference is no evidence either way. Excluded pixels are
// counted and printed per test (Worst); every other pixel of the image must meet both bounds.
constexpr double kMinPsnr = 80.0;
constexpr double kMaxAbs = 5e-4;
constexpr double kSpreadShare = 0.25;
// Light volume agreement (issue 3's bound), by the same rule (checkLight). From float rounding:
// each slice adds a relative error of at most m u, m ~ 40 (the bilinear read, the trilinear data
// sample, the table, log1p and exp, the 9 weighted taps), over at most 32 slices in these tests
// (volumes <= 32 cells a side): 32 * 40 * u = 7.6e-5 of I, below 1e-4.
constexpr double kLightMaxAbs = 1e-4;
// How far above I a float light value may be (rounding of weights that sum to 1).
constexpr double kLightSlack = 1e-5;

/// Worst agreement seen, printed at the end of each test case, with the number of pixels (and
/// of images with any) that the exclusion rule above left out.
struct Worst {
    std::string what;
    double minPsnr = std::numeric_limits<double>::infinity();
    double maxAbs = 0.0;
    double lightMaxAbs = 0.0;
    std::string minPsnrAt, maxAbsAt, lightAt;
    int images = 0, lights = 0, illConditioned = 0;
    std::size_t pixels = 0, excludedPixels = 0, cells = 0, excludedCells = 0;

    explicit Worst(std::string name) : what(std::move(name)) {}
    ~Worst() {
        std::printf("%s: %d images, min PSNR %.2f dB (%s), max abs %.3g (%s); %d light volumes, "
                    "max abs %.3g (%s); excluded as ill-conditioned: %zu of %zu pixels, in %d "
                    "images\n",
                    what.c_str(), images, minPsnr, minPsnrAt.c_str(), maxAbs, maxAbsAt.c_str(),
                    lights, lightMaxAbs, lightAt.c_str(), excludedPixels, pixels, illConditioned);
        std::fflush(stdout);
    }
};

/// Per value of the image (rgb, as Image::rgb): how far the reference moves when the step, the
/// camera and the early-termination threshold are nudged by about float rounding (1e-6 relative;
/// 1e-5 degrees for the angles; 1e-4 for the threshold). See the exclusion rule above.
inline std::vector<double> referenceSpread(const Volume& v, const TransferFunction& table,
                                           const RenderParams& p, const Image& ref, int threads) {
    std::vector<RenderParams> nudges;
    for (double f : {1 - 1e-6, 1 + 1e-6}) {
        RenderParams q = p;
        q.stepScale *= f;
        nudges.push_back(q);
        q = p;
        q.camera.distance *= f;
        nudges.push_back(q);
    }
    for (double d : {-1e-5, 1e-5}) {
        RenderParams q = p;
        q.camera.azimuthDeg += d;
        nudges.push_back(q);
        // Not at a pole: there the camera basis falls back to a fixed axis (docs/model.md), so a
        // nudge would turn the whole image.
        if (std::abs(p.camera.elevationDeg) < 90.0) {
            q = p;
            q.camera.elevationDeg = std::clamp(q.camera.elevationDeg + d, -90.0, 90.0);
            nudges.push_back(q);
        }
    }
    if (p.earlyTermination > 0.0)
        for (double f : {1 - 1e-4, 1 + 1e-4}) {
            RenderParams q = p;
            q.earlyTermination *= f;
            nudges.push_back(q);
        }
    std::vector<double> spread(ref.rgb.size(), 0.0);
    for (const auto& q : nudges) {
        const Image n = reference::render(v, table, q, threads);
        for (std::size_t i = 0; i < n.rgb.size(); ++i)
            spread[i] = std::max(spread[i], double(std::abs(n.rgb[i] - ref.rgb[i])));
    }
    return spread;
}

inline std::string describe(const RenderParams& p) {
    std::ostringstream s;
    s.precision(17);
    s << modeName(p.mode) << " size " << p.width << "x" << p.height << " light "
      << p.keyLight.direction.x << "," << p.keyLight.direction.y << "," << p.keyLight.direction.z
      << " I " << p.keyLight.intensity.x << "," << p.keyLight.intensity.y << ","
      << p.keyLight.intensity.z << " scale " << p.light.scale << " softness " << p.light.softness
      << " chroma " << p.light.chroma << " beta " << p.light.rdrsBeta
      << (p.light.axisBlend ? " blend" : " no-blend") << " camera " << p.camera.azimuthDeg << ","
      << p.camera.elevationDeg << "," << p.camera.distance << " fov " << p.camera.fovDeg
      << (p.camera.orthographic ? " ortho" : " persp") << " up " << upAxisName(p.camera.up)
      << " step " << p.stepScale << " c " << p.c << " g " << p.phaseG << " fill " << p.fill.ka
      << "," << p.fill.kd << "," << p.fill.ks << "," << p.fill.shininess << " background "
      << p.background.x << "," << p.background.y << "," << p.background.z << " early "
      << p.earlyTermination;
    return s.str();
}

inline std::string describe(const Volume& v) {
    std::ostringstream s;
    s << v.name << " " << v.dims.x << "x" << v.dims.y << "x" << v.dims.z << " spacing "
      << v.spacing.x << "," << v.spacing.y << "," << v.spacing.z;
    return s.str();
}

/// Counts of non-finite, negative and above-bound values.
struct LightCheck {
    std::size_t nonFinite = 0, negative = 0, aboveI = 0, subnormal = 0, zero = 0;
    double maxOverI = 0.0;
};

template <typename Vec> LightCheck checkLightValues(const std::vector<Vec>& L, glm::dvec3 I) {
    LightCheck c;
    for (const auto& l : L)
        for (int ch = 0; ch < 3; ++ch) {
            const auto v = l[ch];
            if (!std::isfinite(v)) {
                ++c.nonFinite;
                continue;
            }
            if (v < 0)
                ++c.negative;
            if (double(v) > I[ch] * (1.0 + kLightSlack) + 1e-30)
                ++c.aboveI;
            if (std::fpclassify(v) == FP_SUBNORMAL)
                ++c.subnormal;
            if (v == 0)
                ++c.zero;
            if (I[ch] > 0)
                c.maxOverI = std::max(c.maxOverI, double(v) / I[ch]);
        }
    return c;
}

inline Propagation propagationOf(Mode mode) {
    return cuesOf(mode).rdrs10 ? Propagation::RDRS10 : Propagation::Scattering;
}

/// Max abs difference between the OpenCL and reference light volumes (sizes must match).
inline double lightDiff(const std::vector<glm::vec3>& cl, const reference::LightVolume& ref) {
    REQUIRE(cl.size() == ref.L.size());
    double m = 0.0;
    for (std::size_t i = 0; i < cl.size(); ++i)
        for (int ch = 0; ch < 3; ++ch) {
            const double d = std::abs(double(cl[i][ch]) - ref.L[i][ch]);
            m = std::isnan(d) ? std::numeric_limits<double>::infinity() : std::max(m, d);
        }
    return m;
}

/// Light volume from both renderers: checks M16's [0, I] bound and finiteness on both, and their
/// agreement. Returns the reference light volume for further checks.
inline reference::LightVolume checkLight(Renderer& renderer, const Volume& v, const RenderParams& p,
                                         Worst& worst, const std::string& where) {
    const auto cl = renderer.lightVolume(p);
    const auto ref = reference::lightVolume(v, renderer.transferFunction(), p.keyLight, p.light,
                                            propagationOf(p.mode), 1);
    INFO(where);
    const LightCheck a = checkLightValues(cl, p.keyLight.intensity);
    const LightCheck b = checkLightValues(ref.L, p.keyLight.intensity);
    CHECK(a.nonFinite == 0);
    CHECK(a.negative == 0);
    CHECK(a.aboveI == 0);
    CHECK(b.nonFinite == 0);
    CHECK(b.negative == 0);
    CHECK(b.aboveI == 0);
    // The same rule as for images: max abs <= kLightMaxAbs * max(1, I) on every cell that the
    // exclusion rule keeps. A cell is ill-conditioned when the reference light there moves by more
    // than kSpreadShare of the bound under nudges of the light direction the size of float
    // rounding (each component by +-1e-6 of the largest): behind a one-entry spike or a step of the
    // table, float rounding of the tap positions moves it as far. Decided from the reference
    // alone, before comparing; counted.
    const double iMax =
        std::max({1.0, p.keyLight.intensity.x, p.keyLight.intensity.y, p.keyLight.intensity.z});
    const double bound = kLightMaxAbs * iMax;
    std::vector<double> spread(ref.L.size(), 0.0);
    // |omega| by its largest component: glm::length overflows for directions near 1e200.
    const glm::dvec3 w = glm::abs(p.keyLight.direction);
    const double len = std::max({w.x, w.y, w.z});
    for (int axis = 0; axis < 3; ++axis)
        for (double sign : {-1.0, 1.0}) {
            KeyLight k = p.keyLight;
            k.direction[axis] += sign * 1e-6 * len;
            const auto n = reference::lightVolume(v, renderer.transferFunction(), k, p.light,
                                                  propagationOf(p.mode), 1);
            if (n.L.size() != ref.L.size())
                continue; // cannot happen: the grid depends on the data and the scale only
            for (std::size_t i = 0; i < n.L.size(); ++i)
                for (int ch = 0; ch < 3; ++ch)
                    spread[i] = std::max(spread[i], std::abs(n.L[i][ch] - ref.L[i][ch]));
        }
    double d = 0.0;
    std::size_t excluded = 0;
    REQUIRE(cl.size() == ref.L.size());
    for (std::size_t i = 0; i < cl.size(); ++i) {
        if (spread[i] > kSpreadShare * bound) {
            ++excluded;
            continue;
        }
        for (int ch = 0; ch < 3; ++ch) {
            const double e = std::abs(double(cl[i][ch]) - ref.L[i][ch]);
            d = std::isnan(e) ? std::numeric_limits<double>::infinity() : std::max(d, e);
        }
    }
    INFO("light max abs " << d << ", bound " << bound << "; " << excluded << " of " << cl.size()
                          << " cells excluded as ill-conditioned");
    CHECK(d <= bound);
    worst.cells += cl.size();
    worst.excludedCells += excluded;
    ++worst.lights;
    if (d > worst.lightMaxAbs) {
        worst.lightMaxAbs = d;
        worst.lightAt = where;
    }
    return ref;
}

struct ImageCheck {
    std::size_t nonFinite = 0, negative = 0;
    double peak = 0.0;
};

inline ImageCheck checkImageValues(const Image& img) {
    ImageCheck c;
    for (float v : img.rgb) {
        if (!std::isfinite(v))
            ++c.nonFinite;
        else if (v < 0.0f)
            ++c.negative;
        else
            c.peak = std::max(c.peak, double(v));
    }
    return c;
}

struct RenderCheck {
    double psnr = std::numeric_limits<double>::infinity(), maxAbs = 0.0;
    std::size_t excluded = 0; ///< image values (rgb) left out by the exclusion rule
};

/// Renders with both renderers and checks finiteness, pixels >= 0, and agreement by the one rule
/// above (the reference and its exclusions first, then the OpenCL image). Returns the metrics
/// over the pixels compared.
inline RenderCheck checkRender(Renderer& renderer, const Volume& v, const RenderParams& p,
                               Worst& worst, const std::string& where, int threads = 1) {
    const Image ref = reference::render(v, renderer.transferFunction(), p, threads);
    const ImageCheck b = checkImageValues(ref);
    const double refScale = std::max(1.0, b.peak);
    // Decided before the OpenCL image exists: the exclusion rule (see the header comment). The
    // bound it compares with uses the reference's own peak.
    const std::vector<double> spread =
        referenceSpread(v, renderer.transferFunction(), p, ref, threads);
    const Image cl = renderer.render(p);
    INFO(where);
    REQUIRE(cl.width == p.width);
    REQUIRE(cl.height == p.height);
    const ImageCheck a = checkImageValues(cl);
    CHECK(a.nonFinite == 0);
    CHECK(a.negative == 0);
    CHECK(b.nonFinite == 0);
    CHECK(b.negative == 0);
    const double scale = std::max(refScale, a.peak);
    RenderCheck r;
    double sumSq = 0.0;
    std::size_t compared = 0;
    for (std::size_t i = 0; i < ref.rgb.size(); ++i) {
        if (spread[i] > kSpreadShare * kMaxAbs * refScale) {
            ++r.excluded;
            continue;
        }
        const double d = std::abs(double(cl.rgb[i]) - double(ref.rgb[i]));
        r.maxAbs = std::isnan(d) ? std::numeric_limits<double>::infinity() : std::max(r.maxAbs, d);
        sumSq += d * d;
        ++compared;
    }
    const double mse = compared ? sumSq / double(compared) : 0.0;
    r.psnr =
        mse > 0 ? 10.0 * std::log10(scale * scale / mse) : std::numeric_limits<double>::infinity();
    INFO("psnr " << r.psnr << " dB (bound " << kMinPsnr << "), max abs " << r.maxAbs << " (bound "
                 << kMaxAbs * scale << "), peak " << scale << "; " << r.excluded << " of "
                 << ref.rgb.size() << " values excluded as ill-conditioned");
    CHECK(r.maxAbs <= kMaxAbs * scale);
    CHECK(r.psnr >= kMinPsnr);
    ++worst.images;
    worst.pixels += ref.rgb.size();
    worst.excludedPixels += r.excluded;
    if (r.excluded > 0)
        ++worst.illConditioned;
    if (r.psnr < worst.minPsnr) {
        worst.minPsnr = r.psnr;
        worst.minPsnrAt = where;
    }
    if (r.maxAbs / scale > worst.maxAbs) {
        worst.maxAbs = r.maxAbs / scale;
        worst.maxAbsAt = where;
    }
    return r;
}

/// Small default frame for the stress cases: every mode's cues on, no early termination (the
/// reference compares best without it; early termination has its own cases).
inline RenderParams smallParams(int w = 12, int h = 10) {
    RenderParams p;
    p.width = w;
    p.height = h;
    p.earlyTermination = 0.0;
    p.keyLight.direction = {-0.6, -0.3, -0.75};
    return p;
}

} // namespace keylight::test
