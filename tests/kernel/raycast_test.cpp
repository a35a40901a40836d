// raycast.cl on an empty volume and on a homogeneous slab against the closed form (M21).
#include "host/renderer.h"
#include "tests/support/cl_fixture.h"
#include "tests/support/test_support.h"
#include "tests/support/volumes.h"

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>

using namespace keylight;
using test::constantTf;
using test::volumeFrom;

TEST_CASE("an empty volume renders the background in every mode and camera", "[raycast]") {
    const Volume v = volumeFrom({8, 9, 10}, {1, 2, 0.5}, [](int, int, int) { return 0.7f; });
    Renderer renderer(test::testContext(), v, constantTf({1, 0, 0}, 0.0));
    for (Mode mode : allModes())
        for (bool ortho : {false, true}) {
            RenderParams p;
            p.mode = mode;
            p.width = 33;
            p.height = 17;
            p.camera.orthographic = ortho;
            p.background = {0.25, 0.5, 0.75};
            const Image image = renderer.render(p);
            INFO(modeName(mode) << (ortho ? " ortho" : " perspective"));
            for (int y = 0; y < p.height; ++y)
                for (int x = 0; x < p.width; ++x) {
                    const float* px = image.pixel(x, y);
                    REQUIRE(px[0] == 0.25f);
                    REQUIRE(px[1] == 0.5f);
                    REQUIRE(px[2] == 0.75f);
                }
        }
}

namespace {

// A homogeneous cube seen along -x; LOCAL with k_a = 1, k_d = k_s = 0 makes the shading exactly 1,
// so a pixel is C (1 - (1 - a')^N) + (1 - a')^N bg with N samples of opacity a'.
struct Slab {
    double alpha = 0.2;
    glm::dvec3 colour{0.8, 0.6, 0.4};
    glm::dvec3 background{0.1, 0.2, 0.3};
    Volume volume = volumeFrom({16, 16, 16}, {1, 1, 1}, [](int, int, int) { return 0.5f; });

    RenderParams params(bool ortho, double step, double early) const {
        RenderParams p;
        p.mode = Mode::Local;
        p.fill.ka = 1.0;
        p.fill.kd = 0.0;
        p.fill.ks = 0.0;
        p.camera.azimuthDeg = 0.0;
        p.camera.elevationDeg = 0.0;
        p.camera.orthographic = ortho;
        p.width = 31;
        p.height = 31;
        p.stepScale = step;
        p.earlyTermination = early;
        p.background = background;
        return p;
    }
    // Closed form for a ray crossing `length` of material, with early termination.
    glm::dvec3 expected(double length, double step, double early) const {
        const double a = 1.0 - std::pow(1.0 - alpha, step);
        glm::dvec3 acc(0.0);
        double t = 1.0;
        for (double s = 0.5 * step; s < length; s += step) {
            acc += t * a * colour;
            t *= 1.0 - a;
            if (t < early)
                break;
        }
        return acc + t * background;
    }
};

} // namespace

TEST_CASE("a homogeneous slab matches the closed-form transmittance", "[raycast]") {
    Slab slab;
    Renderer renderer(test::testContext(), slab.volume, constantTf(slab.colour, slab.alpha));
    for (bool ortho : {true, false})
        for (double step : {0.5, 0.25, 1.0}) {
            const Image image = renderer.render(slab.params(ortho, step, 0.0));
            const glm::dvec3 want = slab.expected(16.0, step, 0.0);
            const float* centre = image.pixel(15, 15);
            INFO((ortho ? "ortho" : "perspective") << " step " << step);
            for (int ch = 0; ch < 3; ++ch)
                REQUIRE(centre[ch] == Approx(want[ch]).epsilon(1e-5));
            if (ortho) // every ray through the x faces crosses the same 16 units
                for (int y = 10; y <= 20; ++y)
                    for (int x = 10; x <= 20; ++x)
                        REQUIRE(image.pixel(x, y)[0] == Approx(want[0]).epsilon(1e-5));
        }
}

TEST_CASE("early ray termination stops where the transmittance falls below the threshold",
          "[raycast]") {
    Slab slab;
    slab.alpha = 0.6;
    Renderer renderer(test::testContext(), slab.volume, constantTf(slab.colour, slab.alpha));
    const Image full = renderer.render(slab.params(true, 0.5, 0.0));
    const Image early = renderer.render(slab.params(true, 0.5, 0.05));
    const glm::dvec3 want = slab.expected(16.0, 0.5, 0.05);
    for (int ch = 0; ch < 3; ++ch)
        REQUIRE(early.pixel(15, 15)[ch] == Approx(want[ch]).epsilon(1e-5));
    // The background shows through more where the ray stopped early.
    CHECK(std::abs(early.pixel(15, 15)[2] - full.pixel(15, 15)[2]) > 1e-3);
}

namespace {

// Max abs difference between the lane-packed ray cast and the one-ray form for the same frame.
double laneDifference(Renderer& renderer, const RenderParams& p) {
    renderer.setLaneRaycast(true);
    const Image a = renderer.render(p);
    renderer.setLaneRaycast(false);
    const Image b = renderer.render(p);
    renderer.setLaneRaycast(true);
    double m = 0.0;
    for (std::size_t i = 0; i < a.rgb.size(); ++i)
        m = std::max(m, double(std::abs(a.rgb[i] - b.rgb[i])));
    return m;
}

} // namespace

TEST_CASE("the lane-packed ray cast equals the one-ray ray cast", "[raycast][lanes]") {
    // kernels/raycast.cl at KL_LANES 8 (eight rays per work-item) against KL_LANES 1 on the same
    // device and the same light and g volumes: the same samples and the same arithmetic per sample,
    // so equal up to rounding (normalize and length against sqrt, fused multiply-adds). Widths that
    // are not multiples of 8, every mode, both cameras, skipping on and off, early termination.
    const Volume v = test::blobVolume({24, 20, 17}, {1, 0.9, 1.2}, 4);
    const TransferFunction tf = test::rampTf({1, 0.7, 0.4}, {0.3, 0.6, 1.0}, 0.0, 0.6);
    Renderer renderer(test::testContext(), v, tf);
    if (renderer.context().usesImages()) {
        test::skipTest("image sampling: the lane ray cast is for buffer devices only (the "
                       "image-sampling ctest entries leave out [lanes])");
    }
    double worst = 0.0;
    int frames = 0;
    for (bool skip : {true, false}) {
        renderer.setEmptySpaceSkipping(skip);
        for (Mode mode : allModes())
            for (bool ortho : {false, true})
                for (double et : {0.0, 1e-3}) {
                    RenderParams p;
                    p.mode = mode;
                    p.width = 37;
                    p.height = 11;
                    p.camera.orthographic = ortho;
                    p.camera.azimuthDeg = ortho ? 140 : 25;
                    p.earlyTermination = et;
                    p.keyLight.direction = {0.3, -0.8, -0.4};
                    const double m = laneDifference(renderer, p);
                    INFO(modeName(mode) << (ortho ? " ortho" : " perspective") << " skip " << skip
                                        << " early termination " << et);
                    // Rounding alone, except where a ray's transmittance crosses the early
                    // termination threshold in one variant and not the other (at most T < et).
                    CHECK(m <= (et > 0 ? 1e-4 + et : 1e-4));
                    worst = std::max(worst, et > 0 ? 0.0 : m);
                    ++frames;
                }
    }
    std::printf("lane vs one-ray ray cast: max abs %.3g over %d frames without early termination\n",
                worst, frames / 2);
    CHECK(frames == 48);
}

TEST_CASE(
    "the lane-packed ray cast decodes the stored light and g volumes as the one-ray form does",
    "[raycast][lanes]") {
    const Volume v = test::blobVolume({24, 20, 17}, {1, 0.9, 1.2}, 4);
    Renderer renderer(test::testContext(), v,
                      test::rampTf({1, 0.7, 0.4}, {0.3, 0.6, 1.0}, 0.0, 0.6));
    if (renderer.context().usesImages()) {
        test::skipTest("image sampling: the lane ray cast is for buffer devices only (the "
                       "image-sampling ctest entries leave out [lanes])");
    }
    for (Storage light : allStorages())
        for (Storage shape : allStorages()) {
            RenderParams p;
            p.mode = Mode::GI_L_O;
            p.width = 29;
            p.height = 13;
            p.earlyTermination = 0.0;
            p.lightStorage = light;
            p.shapeStorage = shape;
            INFO("light " << storageName(light) << " g " << storageName(shape));
            CHECK(laneDifference(renderer, p) <= 1e-4);
        }
}
