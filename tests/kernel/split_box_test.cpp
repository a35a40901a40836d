// Split segments with the box's ends (docs/model.md "Split segments", split-box): a ray's first
// segment runs from the box entry, its last takes on the tail to the box exit, so a ray through
// a constant medium integrates exactly the box's length in both renderers, where Riemann and
// split integrate the whole number of steps the samples stand for; and the OpenCL renderer
// agrees with the reference on a volume whose data reaches the box faces.
#include "host/renderer.h"
#include "reference/reference_renderer.h"
#include "tests/support/cl_fixture.h"
#include "tests/support/volumes.h"

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>

using namespace keylight;

namespace {

// The ray through the centre of a 1x1 orthographic image, along -x across the whole box, with
// the shading exactly 1 (LOCAL, k_a = 1 alone).
RenderParams alongX(Integration integration, double step) {
    RenderParams p;
    p.mode = Mode::Local;
    p.fill.ka = 1.0;
    p.fill.kd = 0.0;
    p.fill.ks = 0.0;
    p.camera.azimuthDeg = 0.0;
    p.camera.elevationDeg = 0.0;
    p.camera.orthographic = true;
    p.earlyTermination = 0.0;
    p.width = p.height = 1;
    p.stepScale = step;
    p.integration = integration;
    return p;
}

// PSNR (peak 1) and max abs over the rgb of two images of one size.
struct Diff {
    double psnr = 0, maxAbs = 0;
};
Diff diff(const Image& a, const Image& b) {
    double sum = 0, m = 0;
    for (std::size_t i = 0; i < a.rgb.size(); ++i) {
        const double d = double(a.rgb[i]) - double(b.rgb[i]);
        sum += d * d;
        m = std::max(m, std::abs(d));
    }
    const double mse = sum / double(a.rgb.size());
    return {mse > 0 ? 10.0 * std::log10(1.0 / mse) : 999.0, m};
}

} // namespace

TEST_CASE("split-box integrates a constant medium over exactly the box's length", "[split-box]") {
    // Constant data and a constant transfer function (alpha a per reference step, colour c):
    // along a length L the pixel is c (1 - (1 - a)^L) + background (1 - a)^L. The box is
    // nx = 16 voxels long along x; at step 0.7 Riemann and split stand for 23 steps (16.1), at
    // 2.5 for 6 (15), at 0.3 for 53 (15.9), and split-box for 16 at every step.
    const double a = 0.05;
    const glm::dvec3 c{0.9, 0.5, 0.1}, background{0.1, 0.2, 0.3};
    const int nx = 16;
    const Volume v = test::volumeFrom({nx, 8, 8}, {1, 1, 1}, [](int, int, int) { return 0.5f; });
    const TransferFunction tf = test::constantTf(c, a);
    Renderer renderer(test::testContext(), v, tf);
    test::applyTestVariant(renderer);
    for (double step : {1.0, 0.7, 2.5, 0.3}) {
        RenderParams p = alongX(Integration::SplitBox, step);
        p.background = background;
        const double t = std::pow(1.0 - a, double(nx));
        const glm::dvec3 want = c * (1.0 - t) + background * t;
        const Image gpu = renderer.render(p);
        const Image ref = reference::render(v, renderer.transferTable(), p);
        p.integration = Integration::Split;
        const Image split = reference::render(v, renderer.transferTable(), p);
        INFO("step " << step);
        for (int ch = 0; ch < 3; ++ch) {
            CHECK(gpu.pixel(0, 0)[ch] == Approx(want[ch]).epsilon(2e-5));
            CHECK(ref.pixel(0, 0)[ch] == Approx(want[ch]).epsilon(1e-6)); // a float image
        }
        // Split stands for the whole number of steps its samples do: off by more than the
        // bound above unless the box is a whole number of steps long (step 1 here).
        if (step != 1.0)
            CHECK(std::abs(split.pixel(0, 0)[0] - want[0]) > 1e-4 * want[0]);
    }
}

TEST_CASE("split-box: the entry half and the tail through a ramp against a closed form",
          "[split-box]") {
    // f rises linearly along x and alpha is constant: the entry half (f from the box face to the
    // first sample) and the tail (constant at f in its middle) colour the pixel by C_tf at f's
    // mean over each, weighed as a constant kappa does. The ray's first segment is half 2 alone
    // of length Delta / 2 from the face at u = nx, the tail of length l = u_K (the last sample's
    // data coordinate) ends at u = 0. Only the ends differ from split; the closed form of each
    // middle segment is the pre-integration test's, so here the image of split-box minus that
    // of split must match the ends' closed form (the middle segments are the same in both,
    // bar the transmittance in front of them, accounted for below).
    const double alpha = 0.3;
    const glm::dvec3 c0{1.0, 0.2, 0.0}, c1{0.0, 0.6, 1.0};
    const int nx = 16;
    auto value = [](double i) { return 0.1 + 0.05 * i; };
    const Volume v =
        test::volumeFrom({nx, 8, 8}, {1, 1, 1}, [&](int x, int, int) { return float(value(x)); });
    const TransferFunction tf = test::rampTf(c0, c1, alpha, alpha);
    Renderer renderer(test::testContext(), v, tf);
    test::applyTestVariant(renderer);
    auto f = [&](double u) { return value(std::clamp(u - 0.5, 0.0, nx - 1.0)); };
    auto centroid = [](double a) { // of a constant kappa with opacity a over the interval
        const double tau = -std::log1p(-a);
        return 1.0 / tau - (1.0 - a) / a;
    };
    for (double step : {1.0, 0.7}) {
        RenderParams p = alongX(Integration::SplitBox, step);
        p.background = {0, 0, 0};
        const Image box = renderer.render(p);
        const Image ref = reference::render(v, renderer.transferTable(), p);
        p.integration = Integration::Split;
        const Image split = reference::render(v, renderer.transferTable(), p);
        // The samples: u_k = nx - (k + 1/2) step; K the last.
        int K = 0;
        while ((K + 1.5) * step < nx)
            ++K;
        const double a = 1.0 - std::pow(1.0 - alpha, step); // a full segment
        const double ah = 1.0 - std::pow(1.0 - alpha, 0.5 * step);
        // Split: segment 0 is the constant sample at u_0 (alpha a); segments 1..K halves.
        // Split-box: segment 0 is the half from nx to u_0 (alpha ah, f linear, mean at its
        // centroid), then the same segments 1..K, then the tail of length l, constant at f in
        // its middle.
        const double u0 = nx - 0.5 * step, uK = nx - (K + 0.5) * step, l = uK;
        const glm::dvec3 colour0 = c0 + (c1 - c0) * f(u0); // split's segment 0
        const double mean0 = f(nx) + (f(u0) - f(nx)) * centroid(ah);
        const glm::dvec3 box0 = c0 + (c1 - c0) * mean0;
        const double at = 1.0 - std::pow(1.0 - alpha, l);
        const glm::dvec3 tailColour = c0 + (c1 - c0) * f(0.5 * uK);
        // Everything behind segment 0 up to the last sample (the same in both): from split's
        // image, S = split - a colour0, seen through (1 - a); in split-box through (1 - ah).
        const double tK = std::pow(1.0 - a, double(K)); // transmittance across segments 1..K
        for (int ch = 0; ch < 3; ++ch) {
            const double middle = (split.pixel(0, 0)[ch] - a * colour0[ch]) / (1.0 - a);
            const double want =
                ah * box0[ch] + (1.0 - ah) * middle + (1.0 - ah) * tK * at * tailColour[ch];
            INFO("step " << step << " channel " << ch);
            CHECK(box.pixel(0, 0)[ch] == Approx(want).epsilon(1e-4));
            CHECK(ref.pixel(0, 0)[ch] == Approx(want).epsilon(1e-5));
        }
    }
}

TEST_CASE("split-box agrees with the reference where the data reaches the box faces",
          "[split-box]") {
    // A random volume (data on every face) in every cue at step 1 and 2, perspective: the ends
    // are where split-box differs from split, so every ray has them. Bounds as the pre-
    // integrated image agreement (tests/image/image_agreement_test.cpp): the 1024^2 table's
    // error through a few segments of a ray.
    const Volume v = test::randomVolume({20, 17, 23}, {1.0, 1.2, 0.9}, 5);
    const TransferFunction tf = builtinTransferFunction("ct-bone");
    Renderer renderer(test::testContext(), v, tf);
    test::applyTestVariant(renderer);
    for (double step : {1.0, 2.0})
        for (Mode mode : {Mode::GI_L_O, Mode::Local}) {
            RenderParams p;
            p.width = 40;
            p.height = 36;
            p.mode = mode;
            p.earlyTermination = 0.0;
            p.stepScale = step;
            p.integration = Integration::SplitBox;
            const Image gpu = renderer.render(p);
            const Image ref = reference::render(v, renderer.transferTable(), p);
            const Diff m = diff(gpu, ref);
            std::printf("split-box step %g %s: psnr %.2f dB, max abs %.3g\n", step, modeName(mode),
                        m.psnr, m.maxAbs);
            INFO("step " << step << " " << modeName(mode));
            CHECK(m.psnr >= 60.0);
            CHECK(m.maxAbs <= 5e-4 + 4 * 1.0e-3);
        }
}
