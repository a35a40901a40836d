// Ray march invariants (M17-M22) in closed form: empty media, homogeneous slabs seen along an
// axis, the cue factors, the phase function, early termination and the camera's orientation.
#include "reference/reference_renderer.h"
#include "tests/reference/reference_fixtures.h"

#include <catch2/catch.hpp>
#include <cmath>

using keylight::Image;
using keylight::Mode;
using keylight::RenderParams;
using keylight::UpAxis;
using keylight::Volume;
using keylight::reference::render;
using namespace keylight::test;

namespace {

glm::dvec3 pixel(const Image& image, int i, int j) {
    const float* p = image.pixel(i, j);
    return {p[0], p[1], p[2]};
}

// Orthographic, looking down an axis, no early termination; the shading factor of LOCAL is
// exactly 1 (ka = 1, kd = ks = 0).
RenderParams axisView(double azimuth, double elevation, UpAxis up, int width, int height) {
    RenderParams p;
    p.mode = Mode::Local;
    p.width = width;
    p.height = height;
    p.camera.azimuthDeg = azimuth;
    p.camera.elevationDeg = elevation;
    p.camera.up = up;
    p.camera.orthographic = true;
    p.camera.fovDeg = 10.0; // the whole view lies inside the box's face
    p.earlyTermination = 0.0;
    p.background = {0.2, 0.5, 0.9};
    p.fill.ka = 1.0;
    p.fill.kd = 0.0;
    p.fill.ks = 0.0;
    return p;
}

// Number of samples t0 + (k + 0.5) delta < t0 + length.
int sampleCount(double length, double delta) {
    const double x = length / delta - 0.5;
    REQUIRE(std::abs(x - std::round(x)) > 1e-6); // away from a tie, so the count is unambiguous
    return int(std::ceil(x));
}

// 16 x 12 x 10 cells of spacing (1, 0.8, 1.2): extent (16, 9.6, 12), Delta0 = 0.8.
const glm::ivec3 kSlabDims{16, 12, 10};
const glm::dvec3 kSlabSpacing{1, 0.8, 1.2};
const glm::dvec3 kSlabExtent{16, 9.6, 12};
constexpr double kDelta0 = 0.8;

Volume slab(float f = 0.5f) {
    return volumeFrom(kSlabDims, kSlabSpacing, [=](int, int, int) { return f; });
}

} // namespace

TEST_CASE("empty medium: every pixel is the background exactly", "[raycast]") {
    const Volume v = noiseVolume({10, 9, 8}, {1, 0.9, 1.3});
    const auto table = constantTable({0.9f, 0.4f, 0.1f}, 0.0f);
    for (Mode mode : keylight::allModes()) {
        RenderParams p;
        p.mode = mode;
        p.width = 24;
        p.height = 18;
        p.earlyTermination = 0.0;
        p.background = {0.25, 0.5, 0.75};
        const Image image = render(v, table, p);
        REQUIRE(image.width == 24);
        REQUIRE(image.height == 18);
        for (int j = 0; j < p.height; ++j)
            for (int i = 0; i < p.width; ++i)
                REQUIRE(pixel(image, i, j) == glm::dvec3(glm::vec3(p.background)));
    }
}

TEST_CASE("homogeneous slab along an axis: C (1 - T) + T bg with T = (1 - alpha')^N", "[raycast]") {
    const glm::vec3 colour{0.9f, 0.6f, 0.3f};
    const float alpha = 0.05f;
    const auto table = constantTable(colour, alpha);
    const Volume v = slab();
    struct View {
        const char* name;
        double azimuth, elevation;
        UpAxis up;
        int axis;
    };
    // Along x; along y (az = 90, so cos(az) is 6e-17, not 0); along z from above (F x U = 0, so
    // the right vector falls back to A); along -x.
    for (const View& view :
         {View{"+x", 0, 0, UpAxis::PosZ, 0}, View{"+y", 90, 0, UpAxis::PosZ, 1},
          View{"+z", 0, 90, UpAxis::PosZ, 2}, View{"-x", 180, 0, UpAxis::NegZ, 0}}) {
        for (double stepScale : {0.3, 0.5, 1.0}) {
            RenderParams p = axisView(view.azimuth, view.elevation, view.up, 9, 7);
            p.stepScale = stepScale;
            const Image image = render(v, table, p);
            const int n = sampleCount(kSlabExtent[view.axis], stepScale * kDelta0);
            const double t = std::pow(1.0 - double(alpha), stepScale * n);
            INFO("view " << view.name << ", step " << stepScale << ", N = " << n);
            for (int j = 0; j < p.height; ++j)
                for (int i = 0; i < p.width; ++i)
                    for (int ch = 0; ch < 3; ++ch) {
                        const double expected = colour[ch] * (1.0 - t) + t * p.background[ch];
                        REQUIRE(pixel(image, i, j)[ch] == Approx(expected).epsilon(1e-6));
                    }
        }
    }
}

TEST_CASE("early termination stops at the first sample with T < threshold", "[raycast]") {
    const glm::vec3 colour{0.9f, 0.6f, 0.3f};
    const float alpha = 0.3f;
    const auto table = constantTable(colour, alpha);
    const Volume v = slab();
    RenderParams p = axisView(0, 0, UpAxis::PosZ, 5, 5);
    p.stepScale = 0.3;
    const double keep = std::pow(1.0 - double(alpha), p.stepScale); // 1 - alpha' per sample
    const int n = sampleCount(kSlabExtent.x, p.stepScale * kDelta0);
    for (double threshold : {0.0, 0.05, 0.2}) {
        p.earlyTermination = threshold;
        // Samples taken: the smallest M with keep^M < threshold, at most N.
        int m = n;
        if (threshold > 0.0) {
            const double x = std::log(threshold) / std::log(keep);
            REQUIRE(std::abs(x - std::round(x)) > 1e-6);
            m = std::min(n, int(std::floor(x)) + 1);
        }
        const double t = std::pow(keep, m);
        const Image image = render(v, table, p);
        INFO("threshold " << threshold << ": " << m << " of " << n << " samples");
        for (int ch = 0; ch < 3; ++ch)
            REQUIRE(pixel(image, 2, 2)[ch] ==
                    Approx(colour[ch] * (1.0 - t) + t * p.background[ch]).epsilon(1e-6));
    }
}

TEST_CASE("cue factors multiply in: [L] = ka + kd without a normal, [S] = clamp(g + c)",
          "[raycast]") {
    // Homogeneous f = 0.5: the gradient vanishes (M17) and g = f, so every sample of a mode is
    // the GI sample times a constant. Background 0, so the pixel is the composited colour.
    const Volume v = slab(0.5f);
    const auto table = constantTable({0.8f, 0.7f, 0.2f}, 0.1f);
    RenderParams p;
    p.width = 20;
    p.height = 16;
    p.background = {0, 0, 0};
    p.earlyTermination = 0.0;
    p.fill.ka = 0.5;
    p.fill.kd = 0.25;
    p.fill.ks = 0.7;
    p.c = 0.3;
    p.mode = Mode::GI;
    const Image gi = render(v, table, p);
    struct Case {
        Mode mode;
        double factor;
    };
    for (const Case& c : {Case{Mode::GI_L, 0.75}, Case{Mode::GI_O, 0.8}, Case{Mode::GI_L_O, 0.6}}) {
        p.mode = c.mode;
        const Image image = render(v, table, p);
        INFO("mode " << keylight::modeName(c.mode));
        for (int j = 0; j < p.height; ++j)
            for (int i = 0; i < p.width; ++i)
                for (int ch = 0; ch < 3; ++ch)
                    REQUIRE(pixel(image, i, j)[ch] ==
                            Approx(c.factor * pixel(gi, i, j)[ch]).epsilon(1e-6).margin(1e-12));
    }
}

TEST_CASE("normal and specular: N = -grad f, |N.l| and max(N.h, 0)^n (M17, M18)", "[raycast]") {
    // A ramp along x seen from +x: the ray, the fill light (at the eye) and the normal all lie on
    // the x axis, so L_local is ka + kd + ks where f falls towards the eye, ka + kd where it rises.
    const float alpha = 0.1f;
    const glm::vec3 colour{0.5f, 0.8f, 0.4f};
    const auto table = constantTable(colour, alpha);
    RenderParams p = axisView(0, 0, UpAxis::PosZ, 9, 9);
    p.fill.ka = 0.1;
    p.fill.kd = 0.2;
    p.fill.ks = 0.4;
    p.fill.shininess = 8;
    const int n = sampleCount(kSlabExtent.x, p.stepScale * kDelta0);
    const double t = std::pow(1.0 - double(alpha), p.stepScale * n);
    for (bool fallsTowardsEye : {true, false}) {
        const Volume v = volumeFrom(kSlabDims, kSlabSpacing, [=](int x, int, int) {
            const float ramp = float(x) / 16.0f;
            return fallsTowardsEye ? 1.0f - ramp : ramp;
        });
        const double local = fallsTowardsEye ? 0.7 : 0.3;
        const Image image = render(v, table, p);
        INFO("falls towards the eye: " << fallsTowardsEye);
        for (int ch = 0; ch < 3; ++ch)
            REQUIRE(pixel(image, 4, 4)[ch] ==
                    Approx(colour[ch] * local * (1.0 - t) + t * p.background[ch]).epsilon(1e-6));
    }
}

TEST_CASE("phase function: Henyey-Greenstein with cos theta = omega . (-d) (M19)", "[raycast]") {
    // Orthographic along -x: every ray has d = (-1, 0, 0). Background 0: pixel = composited colour.
    const Volume v = slab(0.5f);
    const auto table = constantTable({0.8f, 0.7f, 0.2f}, 0.1f);
    RenderParams p = axisView(0, 0, UpAxis::PosZ, 5, 5);
    p.mode = Mode::GI;
    p.background = {0, 0, 0};
    const double g = 0.5;
    // Light travelling with the ray (back scattering towards the eye) and against it (forward).
    struct Case {
        glm::dvec3 omega;
        double cosTheta;
    };
    for (const Case& c : {Case{{-1, 0, 0}, -1.0}, Case{{1, 0, 0}, 1.0}}) {
        p.keyLight.direction = c.omega;
        p.phaseG = 0.0;
        const Image isotropic = render(v, table, p);
        p.phaseG = g;
        const Image anisotropic = render(v, table, p);
        const double phase = (1 - g * g) / std::pow(1 + g * g - 2 * g * c.cosTheta, 1.5);
        INFO("cos theta " << c.cosTheta << ", P = " << phase);
        for (int ch = 0; ch < 3; ++ch) {
            REQUIRE(pixel(isotropic, 2, 2)[ch] > 0.0);
            REQUIRE(pixel(anisotropic, 2, 2)[ch] ==
                    Approx(phase * pixel(isotropic, 2, 2)[ch]).epsilon(1e-6));
        }
    }
}

TEST_CASE("orthographic and perspective agree on the centre pixel of an axis view", "[raycast]") {
    const Volume v = noiseVolume(kSlabDims, kSlabSpacing);
    const auto table = rampTable(0.3f);
    for (Mode mode : keylight::allModes()) {
        RenderParams p;
        p.mode = mode;
        p.width = 33;
        p.height = 33;
        p.camera.azimuthDeg = 0;
        p.camera.elevationDeg = 0;
        p.earlyTermination = 0.0;
        p.camera.orthographic = false;
        const Image perspective = render(v, table, p);
        p.camera.orthographic = true;
        const Image orthographic = render(v, table, p);
        INFO("mode " << keylight::modeName(mode));
        const glm::dvec3 a = pixel(perspective, 16, 16), b = pixel(orthographic, 16, 16);
        for (int ch = 0; ch < 3; ++ch)
            CHECK(a[ch] == Approx(b[ch]).epsilon(1e-12));
        // Off-centre the two cameras see different rays.
        CHECK(pixel(perspective, 12, 14) != pixel(orthographic, 12, 14));
    }
}

TEST_CASE("image orientation: row 0 at the top, right is F x U (M22)", "[raycast]") {
    // 8^3 unit cells, material in the upper (z >= 4) or the +y half only, seen from +x with up +z.
    const auto table = tableFrom([](double f) { return glm::vec4(1, 1, 1, 0.5f * float(f)); });
    RenderParams p;
    p.mode = Mode::Local;
    p.width = 21;
    p.height = 21;
    p.camera.azimuthDeg = 0;
    p.camera.elevationDeg = 0;
    p.camera.fovDeg = 40; // rows 6 and 14 look through z = +-3.4 (and columns through y = +-3.4)
    p.camera.orthographic = true;
    p.background = {0, 0, 0};
    const Volume upper =
        volumeFrom({8, 8, 8}, {1, 1, 1}, [](int, int, int z) { return z >= 4 ? 1.0f : 0.0f; });
    const Image top = render(upper, table, p);
    CHECK(pixel(top, 10, 6).x > 0.1);
    CHECK(pixel(top, 10, 14) == glm::dvec3(0.0));
    const Volume right =
        volumeFrom({8, 8, 8}, {1, 1, 1}, [](int, int y, int) { return y >= 4 ? 1.0f : 0.0f; });
    const Image side = render(right, table, p);
    CHECK(pixel(side, 14, 10).x > 0.1);
    CHECK(pixel(side, 6, 10) == glm::dvec3(0.0));
}

TEST_CASE("RDRS10 mode uses the M15 light volume", "[raycast]") {
    const Volume v = noiseVolume({12, 10, 9}, {1, 1, 1});
    const auto table = rampTable(0.6f);
    RenderParams p;
    p.width = 16;
    p.height = 12;
    p.mode = Mode::GI;
    const Image gi = render(v, table, p);
    // beta = 1 keeps only the scattered term, which is the GI light volume exactly.
    p.mode = Mode::RDRS10;
    p.light.rdrsBeta = 1.0;
    CHECK(render(v, table, p).rgb == gi.rgb);
    p.light.rdrsBeta = 0.5;
    CHECK(render(v, table, p).rgb != gi.rgb);
}

TEST_CASE("every mode gives finite, non-negative pixels, whatever the thread count", "[raycast]") {
    const Volume v = noiseVolume({12, 11, 10}, {1, 0.8, 1.2});
    const auto table = rampTable(0.5f);
    for (Mode mode : keylight::allModes()) {
        RenderParams p;
        p.mode = mode;
        p.width = 20;
        p.height = 14;
        const Image one = render(v, table, p, 1);
        const Image many = render(v, table, p, 3);
        INFO("mode " << keylight::modeName(mode));
        CHECK(one.rgb == many.rgb);
        for (float x : one.rgb) {
            REQUIRE(std::isfinite(x));
            REQUIRE(x >= 0.0f);
        }
    }
}
