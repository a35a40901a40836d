// light_sweep.cl against the light-volume invariants of M16.
#include "host/light_volume.h"
#include "host/renderer.h"
#include "tests/support/cl_fixture.h"
#include "tests/support/test_support.h"
#include "tests/support/volumes.h"

#include <catch2/catch.hpp>
#include <cmath>

using namespace keylight;
using test::constantTf;
using test::rampTf;
using test::volumeFrom;

namespace {

RenderParams lightParams(glm::dvec3 direction, double scale = 1.0, double softness = 1.0,
                         double chroma = 0.5, Mode mode = Mode::GI) {
    RenderParams p;
    p.mode = mode;
    p.keyLight.direction = direction;
    p.light.scale = scale;
    p.light.softness = softness;
    p.light.chroma = chroma;
    p.light.axisBlend = false; // these checks are about one sweep (M11-M16)
    return p;
}

std::size_t cellIndex(glm::ivec3 m, int x, int y, int z) {
    return (std::size_t(z) * m.y + y) * m.x + x;
}

// The largest |a - b| over the rgb channels of two light volumes of the same grid.
template <class Light> double maxRgbDifference(const Light& a, const Light& b) {
    REQUIRE(a.size() == b.size());
    double worst = 0.0;
    for (std::size_t i = 0; i < a.size(); ++i)
        for (int ch = 0; ch < 3; ++ch)
            worst = std::max(worst, double(std::abs(a[i][ch] - b[i][ch])));
    return worst;
}

} // namespace

TEST_CASE("an empty volume lets the full key light through", "[light]") {
    const Volume v = volumeFrom({9, 7, 5}, {1, 1, 1}, [](int, int, int) { return 0.0f; });
    Renderer renderer(test::testContext(), v, rampTf({1, 1, 1}, {1, 1, 1}, 0.0, 1.0));
    for (Mode mode : {Mode::GI, Mode::RDRS10})
        for (glm::dvec3 dir :
             {glm::dvec3(1, 0, 0), glm::dvec3(-0.3, 0.8, 0.2), glm::dvec3(0, 0, -1)}) {
            const auto L = renderer.lightVolume(lightParams(dir, 1.0, 1.0, 0.5, mode));
            for (const auto& l : L)
                REQUIRE(l == glm::vec3(1.0f));
        }
}

// M16 says the slice maximum never rises along the sweep. With M12's border (light from outside the
// box is I) that holds only where a cell's taps stay inside the slice: a cell at the lateral edge
// blurs in unattenuated light from outside. So the test checks the local form, which implies the
// M16 statement away from the border: each cell is at most the largest value its taps read in the
// previous slice (I for a tap outside it). The literal form is checked for hard axis-aligned light.
TEST_CASE("light stays in [0, I] and never exceeds what its taps read", "[light]") {
    const Volume v = test::randomVolume({12, 10, 9}, {1, 1.5, 0.8}, 7);
    Renderer renderer(test::testContext(), v, rampTf({1, 0.5, 0.2}, {0.2, 0.9, 1}, 0.0, 0.6));
    const std::vector<glm::dvec3> dirs = {{1, 0, 0},        {-1, 0, 0}, {0, 1, 0},
                                          {0, 0, -1},       {1, 1, 1},  {-0.4, 0.7, -0.2},
                                          {0.1, -0.2, 0.95}};
    for (Mode mode : {Mode::GI, Mode::RDRS10})
        for (const auto& dir : dirs)
            for (double scale : {1.0, 0.5}) {
                const RenderParams p = lightParams(dir, scale, 1.0, 0.5, mode);
                const auto L = renderer.lightVolume(p);
                const SweepPlan plan = planSweep(v.dims, v.spacing, p.keyLight, p.light, 1024);
                const glm::ivec3 m = plan.lightDims;
                const int mu = m[plan.axisU], mv = m[plan.axisV];
                INFO("direction " << dir.x << "," << dir.y << "," << dir.z << " scale " << scale
                                  << " " << modeName(mode));
                auto at = [&](int k, int a, int b) {
                    glm::ivec3 c;
                    c[plan.axisK] = k;
                    c[plan.axisU] = a;
                    c[plan.axisV] = b;
                    return L[cellIndex(m, c.x, c.y, c.z)];
                };
                for (int s = 0; s < m[plan.axisK]; ++s) {
                    const int k = plan.firstSlice + s * plan.direction;
                    for (int b = 0; b < mv; ++b)
                        for (int a = 0; a < mu; ++a) {
                            const glm::vec3 l = at(k, a, b);
                            float bound = 1.0f;
                            if (s > 0) {
                                bound = 0.0f;
                                const int a0 = int(std::floor(a - plan.offset.x)) - 1;
                                const int b0 = int(std::floor(b - plan.offset.y)) - 1;
                                for (int bb = b0; bb <= b0 + 3; ++bb)
                                    for (int aa = a0; aa <= a0 + 3; ++aa) {
                                        const bool inside =
                                            aa >= 0 && aa < mu && bb >= 0 && bb < mv;
                                        const glm::vec3 r = inside ? at(k - plan.direction, aa, bb)
                                                                   : glm::vec3(1.0f);
                                        bound = std::max({bound, r.x, r.y, r.z});
                                    }
                            }
                            for (int ch = 0; ch < 3; ++ch) {
                                REQUIRE(l[ch] >= 0.0f);
                                REQUIRE(l[ch] <= bound + 1e-6f);
                            }
                        }
                }
            }
}

TEST_CASE("hard axis-aligned light: the slice maximum never rises along the sweep", "[light]") {
    const Volume v = test::randomVolume({12, 10, 9}, {1, 1, 1}, 8);
    Renderer renderer(test::testContext(), v, rampTf({1, 0.5, 0.2}, {0.2, 0.9, 1}, 0.0, 0.6));
    const auto L = renderer.lightVolume(lightParams({0, -1, 0}, 1.0, 0.0));
    float previous = 1.0f;
    for (int y = 9; y >= 0; --y) {
        float sliceMax = 0.0f;
        for (int z = 0; z < 9; ++z)
            for (int x = 0; x < 12; ++x)
                sliceMax = std::max(sliceMax, L[cellIndex(v.dims, x, y, z)].x);
        REQUIRE(sliceMax <= previous);
        previous = sliceMax;
    }
    CHECK(previous < 0.5f);
}

TEST_CASE("hard light in a homogeneous medium decays as (1 - alpha')^cells", "[light]") {
    const double alpha = 0.1;
    const Volume v = volumeFrom({16, 8, 6}, {1, 1, 1}, [](int, int, int) { return 0.5f; });
    Renderer renderer(test::testContext(), v, constantTf({1, 1, 1}, alpha));
    SECTION("along an axis, at every cell") {
        const auto L = renderer.lightVolume(lightParams({1, 0, 0}, 1.0, 0.0));
        for (int z = 0; z < 6; ++z)
            for (int y = 0; y < 8; ++y)
                for (int x = 0; x < 16; ++x)
                    REQUIRE(L[cellIndex(v.dims, x, y, z)].x ==
                            Approx(std::pow(1 - alpha, x)).epsilon(1e-5));
    }
    SECTION("obliquely, where no light from the border has arrived") {
        // omega = (1, 0.5, 0)/|.|: path per slice 1/|omega_x| voxels, offset 0.5 cells per slice.
        const glm::dvec3 dir(1, 0.5, 0);
        const double pathPerSlice = glm::length(dir) / dir.x;
        const auto L = renderer.lightVolume(lightParams(dir, 1.0, 0.0));
        int checked = 0;
        for (int x = 0; x < 16; ++x)
            for (int y = 0; y < 8; ++y)
                if (y >= x - 1) { // taps reach back one cell per slice; slice 0 is all I
                    const double expected = std::exp(x * pathPerSlice * std::log(1 - alpha));
                    REQUIRE(L[cellIndex(v.dims, x, y, 3)].x == Approx(expected).epsilon(1e-5));
                    ++checked;
                }
        CHECK(checked > 20);
    }
    SECTION("coarser light grids give the same exp(-sigma d) at their cell centres") {
        for (double scale : {0.5, 0.25}) {
            const auto L = renderer.lightVolume(lightParams({1, 0, 0}, scale, 0.0));
            const glm::ivec3 m = lightGridDims(v.dims, scale);
            const double cell = 16.0 / m.x;
            for (int x = 0; x < m.x; ++x)
                REQUIRE(L[cellIndex(m, x, 0, 0)].x ==
                        Approx(std::pow(1 - alpha, x * cell)).epsilon(1e-5));
        }
    }
}

TEST_CASE("chroma 0 gives grey light; chroma tints it towards the material", "[light]") {
    const Volume v = volumeFrom({10, 6, 6}, {1, 1, 1}, [](int, int, int) { return 0.5f; });
    Renderer renderer(test::testContext(), v, constantTf({1.0, 0.5, 0.0}, 0.2));
    const auto grey = renderer.lightVolume(lightParams({1, 0, 0}, 1.0, 1.0, 0.0));
    for (const auto& l : grey) {
        REQUIRE(l.y == Approx(l.x).epsilon(1e-6));
        REQUIRE(l.z == Approx(l.x).epsilon(1e-6));
    }
    const auto tinted = renderer.lightVolume(lightParams({1, 0, 0}, 1.0, 1.0, 1.0));
    const glm::vec3 last = tinted[cellIndex(v.dims, 9, 3, 3)];
    CHECK(last.x > last.y);
    CHECK(last.y > last.z);
    // Never lighter than grey light (M14: the exponent is at least 1).
    CHECK(last.x <= grey[cellIndex(v.dims, 9, 3, 3)].x + 1e-6f);
}

TEST_CASE("transposing volume and light transposes the light volume", "[light]") {
    const Volume v = test::blobVolume({12, 9, 7}, {1, 1, 1}, 3);
    const Volume t =
        volumeFrom({9, 12, 7}, {1, 1, 1}, [&](int x, int y, int z) { return v.at(y, x, z); });
    const TransferFunction tf = rampTf({1, 0.8, 0.6}, {0.4, 0.6, 1}, 0.0, 0.7);
    Renderer a(test::testContext(), v, tf), b(test::testContext(), t, tf);
    for (glm::dvec3 dir : {glm::dvec3(0.9, 0.3, -0.2), glm::dvec3(-0.2, 0.3, 0.9)}) {
        const auto La = a.lightVolume(lightParams(dir));
        const auto Lb = b.lightVolume(lightParams({dir.y, dir.x, dir.z}));
        for (int z = 0; z < 7; ++z)
            for (int y = 0; y < 9; ++y)
                for (int x = 0; x < 12; ++x)
                    for (int ch = 0; ch < 3; ++ch)
                        REQUIRE(La[cellIndex({12, 9, 7}, x, y, z)][ch] ==
                                Approx(Lb[cellIndex({9, 12, 7}, y, x, z)][ch]).margin(1e-5));
    }
}

TEST_CASE("a sweep along x through the slice ring equals the transposed sweep along y", "[light]") {
    // A single sweep stores the light in its own order (k slowest), so along x the gather
    // writes the volume as it does along y. In a blend of three sweeps the layout is x fastest:
    // the sweep along x keeps slices in a ring of kRingSlots and light_flush writes them. 37
    // slices: two full rings and a partial one.
    REQUIRE(LightPropagationKernels::kRingSlots == 16);
    const Volume v = test::blobVolume({37, 9, 6}, {1, 1, 1}, 8);
    const Volume t =
        volumeFrom({9, 37, 6}, {1, 1, 1}, [&](int x, int y, int z) { return v.at(y, x, z); });
    const TransferFunction tf = rampTf({1, 0.8, 0.6}, {0.4, 0.6, 1}, 0.0, 0.7);
    Renderer a(test::testContext(), v, tf), b(test::testContext(), t, tf);
    for (bool blend : {false, true})
        for (Mode mode : {Mode::GI, Mode::RDRS10})
            for (glm::dvec3 dir : {glm::dvec3(0.9, 0.3, -0.2), glm::dvec3(-1, -0.2, 0.4),
                                   glm::dvec3(0.9, 0.8, -0.75)}) {
                RenderParams pa = lightParams(dir, 1.0, 1.0, 0.5, mode);
                RenderParams pb = lightParams({dir.y, dir.x, dir.z}, 1.0, 1.0, 0.5, mode);
                pa.light.axisBlend = pb.light.axisBlend = blend;
                const std::uint64_t flushes = a.context().enqueues("light_flush");
                const auto La = a.lightVolume(pa);
                const auto Lb = b.lightVolume(pb);
                const bool blended = blend && dir.y == 0.8; // sweeps along x, y and z
                CHECK((a.context().enqueues("light_flush") > flushes) == blended);
                double worst = 0.0;
                for (int z = 0; z < 6; ++z)
                    for (int y = 0; y < 9; ++y)
                        for (int x = 0; x < 37; ++x)
                            for (int ch = 0; ch < 3; ++ch)
                                worst = std::max(
                                    worst,
                                    double(std::abs(La[cellIndex({37, 9, 6}, x, y, z)][ch] -
                                                    Lb[cellIndex({9, 37, 6}, y, x, z)][ch])));
                INFO(modeName(mode) << " direction " << dir.x << "," << dir.y << "," << dir.z
                                    << " blend " << blend);
                CHECK(worst <= 1e-5);
            }
}

TEST_CASE("the light layout follows the sweep", "[light]") {
    // A single sweep: k slowest, then v, then u (each slice one contiguous block). Two sweeps:
    // the third axis fastest, the first sweep's axis slowest. Three: x fastest, z slowest.
    const glm::ivec3 n{6, 5, 4};
    auto strides = [&](glm::dvec3 dir, bool blend) {
        LightVolumeParams lp;
        lp.scale = 1.0;
        lp.axisBlend = blend;
        return sweepStrides(planSweeps(n, {1, 1, 1}, {dir}, lp, 16));
    };
    CHECK(strides({1, 0.1, 0.2}, false) == glm::ivec3(5 * 4, 1, 5));
    CHECK(strides({0.1, -1, 0.2}, false) == glm::ivec3(1, 6 * 4, 6));
    CHECK(strides({0.1, 0.2, 1}, false) == glm::ivec3(1, 6, 6 * 5));
    CHECK(strides({1, 0.95, 0.1}, true) == glm::ivec3(4 * 5, 4, 1));
    CHECK(strides({0.1, 0.95, 1}, true) == glm::ivec3(1, 6 * 4, 6));
    CHECK(strides({1, 0.95, 0.9}, true) == glm::ivec3(1, 6, 6 * 5));
    CHECK(strides({1, 0.1, 0.95}, true) == glm::ivec3(5 * 4, 1, 5));
    CHECK(xFastestStrides(n) == glm::ivec3(1, 6, 30));
}

TEST_CASE("at a direction exactly between two axes both sweep axes nearly agree", "[light]") {
    const Volume v = test::blobVolume({24, 24, 16}, {1, 1, 1}, 11);
    Renderer renderer(test::testContext(), v, rampTf({1, 1, 1}, {1, 1, 1}, 0.0, 0.3));
    const glm::dvec3 tie(1, 1, 0.3);
    const glm::dvec3 towardsY(1, 1 + 1e-9, 0.3);
    REQUIRE(planSweep(v.dims, v.spacing, {tie}, {}, 1024).axisK == 0);
    REQUIRE(planSweep(v.dims, v.spacing, {towardsY}, {}, 1024).axisK == 1);
    const auto La = renderer.lightVolume(lightParams(tie));
    const auto Lb = renderer.lightVolume(lightParams(towardsY));
    double maxDiff = 0, meanDiff = 0;
    for (std::size_t i = 0; i < La.size(); ++i) {
        const double d = std::abs(double(La[i].x) - double(Lb[i].x));
        maxDiff = std::max(maxDiff, d);
        meanDiff += d / double(La.size());
    }
    WARN("45-degree axis switch: max |dL| " << maxDiff << ", mean " << meanDiff);
    // The two sweeps blur along different lateral axes, so they are not identical; they must
    // still describe the same shadow.
    CHECK(meanDiff < 0.02);
    CHECK(maxDiff < 0.15);
}

TEST_CASE("the lane-packed sweep equals the one-cell sweep", "[light][lanes]") {
    // kernels/light_sweep_lanes.cl (eight cells per work-item, planar slices) against
    // light_propagation.cl on the same device: the same arithmetic per cell, so equal up to
    // rounding (fused multiply-adds may differ). Sizes that are not multiples of 8, sweeps along
    // x (ring and flush), y and z, both directions, blending, RDRS10, hard and soft light,
    // skipping.
    const Volume v = test::blobVolume({21, 13, 11}, {1, 0.8, 1.3}, 6);
    const TransferFunction tf = rampTf({1, 0.8, 0.6}, {0.4, 0.6, 1}, 0.0, 0.8);
    Renderer lanes(test::testContext(), v, tf), cells(test::testContext(), v, tf);
    if (lanes.context().usesImages()) {
        test::skipTest("image sampling: the lane sweep is for buffer devices only (the "
                       "image-sampling ctest entries leave out [lanes])");
    }
    cells.setLaneSweep(false);
    int compared = 0;
    for (bool skip : {true, false}) {
        lanes.setEmptySpaceSkipping(skip);
        cells.setEmptySpaceSkipping(skip);
        for (Mode mode : {Mode::GI, Mode::RDRS10})
            for (glm::dvec3 dir : {glm::dvec3(1, 0.3, -0.2), glm::dvec3(-0.2, -1, 0.4),
                                   glm::dvec3(0.3, 0.2, -1), glm::dvec3(-1, 0.9, 0.95)})
                for (double softness : {1.0, 0.0}) {
                    RenderParams p = lightParams(dir, 1.0, softness, 0.5, mode);
                    p.light.axisBlend = dir.y == 0.9;
                    const double worst =
                        maxRgbDifference(lanes.lightVolume(p), cells.lightVolume(p));
                    INFO(modeName(mode) << " direction " << dir.x << "," << dir.y << "," << dir.z
                                        << " softness " << softness << " skip " << skip);
                    CHECK(worst <= 1e-6);
                    ++compared;
                }
    }
    CHECK(compared == 32);
}

TEST_CASE("the lane sweep at a coarser light scale equals the one-cell sweep", "[light][lanes]") {
    // With lanes, a light scale other than 1 reads each slice's taps from two data planes
    // (kl_scaled_sample), along x through chunks of planes with y fastest that are made again as
    // the slices move (light_transpose_planes): float data gives 16-plane chunks, so the 70 planes
    // along x take several, in both directions. The one-cell sweep samples the volume itself
    // (kl_sample_data, skipping empty bricks): the same trilinear rule, so equal up to rounding.
    const Volume v = test::blobVolume({70, 13, 11}, {1, 0.8, 1.3}, 6);
    REQUIRE(LightPropagationKernels::chunkPlanes(v.dims.x, sizeof(float)) == 16);
    const TransferFunction tf = rampTf({1, 0.8, 0.6}, {0.4, 0.6, 1}, 0.0, 0.8);
    Renderer lanes(test::testContext(), v, tf), cells(test::testContext(), v, tf);
    if (lanes.context().usesImages()) {
        test::skipTest("image sampling: the lane sweep is for buffer devices only (the "
                       "image-sampling ctest entries leave out [lanes])");
    }
    cells.setLaneSweep(false);
    int compared = 0;
    for (double scale : {0.5, 0.25})
        for (Mode mode : {Mode::GI, Mode::RDRS10})
            for (glm::dvec3 dir :
                 {glm::dvec3(1, 0.3, -0.2), glm::dvec3(-1, 0.2, 0.1), glm::dvec3(-0.2, -1, 0.4),
                  glm::dvec3(0.3, 0.2, -1), glm::dvec3(-1, 0.9, 0.95)}) {
                RenderParams p = lightParams(dir, scale, 1.0, 0.5, mode);
                p.light.axisBlend = dir.y == 0.9;
                const auto b = cells.lightVolume(p);
                const double worst = maxRgbDifference(lanes.lightVolume(p), b);
                double largest = 0.0;
                for (const auto& cell : b)
                    for (int ch = 0; ch < 3; ++ch)
                        largest = std::max(largest, double(std::abs(1.0f - cell[ch])));
                INFO(modeName(mode) << " direction " << dir.x << "," << dir.y << "," << dir.z
                                    << " scale " << scale);
                CHECK(worst <= 1e-6);
                CHECK(largest > 0.05); // the volume casts a shadow: the taps matter
                ++compared;
            }
    CHECK(compared == 20);
    CHECK(lanes.context().enqueues("light_transpose_planes") > 8);
}

TEST_CASE("the light in the sweep's layout equals the light stored x fastest", "[light]") {
    // The layout (sweepStrides, u turned to its fastest axis, the data copies with u fastest)
    // changes where the sweep writes and the ray cast reads, never the numbers: light and image
    // against the x-fastest layout, for single sweeps along each axis, blends of two (each pair)
    // and three, scales 1 and 1/2 (at 1/2 single sweeps follow, blends stay x fastest), GI+L+O
    // and RDRS10. A single sweep writes its slices straight into the volume, no light_flush, at
    // either scale.
    const Volume v = test::blobVolume({19, 14, 11}, {1, 0.9, 1.2}, 5);
    const TransferFunction tf = rampTf({1, 0.8, 0.6}, {0.4, 0.6, 1}, 0.0, 0.8);
    Renderer follow(test::testContext(), v, tf), fixed(test::testContext(), v, tf);
    if (follow.context().usesImages())
        test::skipTest("image sampling: the light is x fastest on images");
    fixed.setSweepLayout(false);
    for (Mode mode : {Mode::GI_L_O, Mode::RDRS10})
        for (double scale : {1.0, 0.5})
            for (glm::dvec3 dir :
                 {glm::dvec3(-1, 0.2, 0.1), glm::dvec3(0.2, 1, -0.3), glm::dvec3(0.1, -0.3, 1),
                  glm::dvec3(1, -0.9, 0.2), glm::dvec3(-0.95, 0.1, 1), glm::dvec3(0.1, 1, 0.9),
                  glm::dvec3(-1, -1, -1)}) {
                RenderParams p = lightParams(dir, scale, 1.0, 0.5, mode);
                p.light.axisBlend = true;
                p.width = p.height = 24;
                const bool single = planSweeps(v.dims, v.spacing, {dir}, p.light, 16).size() == 1;
                const std::uint64_t flushes = follow.context().enqueues("light_flush");
                const auto La = follow.lightVolume(p);
                if (single)
                    CHECK(follow.context().enqueues("light_flush") == flushes);
                const double worst = maxRgbDifference(La, fixed.lightVolume(p));
                const Image ia = follow.render(p), ib = fixed.render(p);
                double image = 0.0;
                for (std::size_t i = 0; i < ia.rgb.size(); ++i)
                    image = std::max(image, double(std::abs(ia.rgb[i] - ib.rgb[i])));
                INFO(modeName(mode) << " scale " << scale << " direction " << dir.x << "," << dir.y
                                    << "," << dir.z);
                CHECK(worst <= 1e-6);
                CHECK(image <= 1e-5);
            }
}

TEST_CASE("the lane sweep's 16 x 16 register transposes equal the one-cell sweep",
          "[light][lanes]") {
    // light_flush (three-sweep blends at light scale 1: the sweep along x goes through the ring)
    // and light_transpose_planes (light scale 1/2 along x) move 16 x 16 blocks through registers
    // where 16 cells or rows are left and copy the rest value by value: 37 cells along y are two
    // blocks and 5 more, 70 slices along x four full rings and 6, in both directions.
    const Volume v = test::blobVolume({70, 37, 11}, {1, 1, 1}, 6);
    REQUIRE(LightPropagationKernels::kRingSlots == 16);
    REQUIRE(LightPropagationKernels::chunkPlanes(v.dims.x, sizeof(float)) == 16);
    const TransferFunction tf = rampTf({1, 0.8, 0.6}, {0.4, 0.6, 1}, 0.0, 0.8);
    Renderer lanes(test::testContext(), v, tf), cells(test::testContext(), v, tf);
    if (lanes.context().usesImages()) {
        test::skipTest("image sampling: the lane sweep is for buffer devices only (the "
                       "image-sampling ctest entries leave out [lanes])");
    }
    cells.setLaneSweep(false);
    int compared = 0;
    for (double scale : {1.0, 0.5})
        for (Mode mode : {Mode::GI, Mode::RDRS10})
            for (double sign : {1.0, -1.0}) {
                // A blend of three sweeps at scale 1, a single sweep along x at 1/2.
                const glm::dvec3 dir =
                    scale == 1.0 ? glm::dvec3(sign, 0.9, 0.95) : glm::dvec3(sign, 0.3, -0.2);
                RenderParams p = lightParams(dir, scale, 1.0, 0.5, mode);
                p.light.axisBlend = scale == 1.0;
                const std::uint64_t flushes = lanes.context().enqueues("light_flush");
                const std::uint64_t chunks = lanes.context().enqueues("light_transpose_planes");
                const auto b = cells.lightVolume(p);
                const double worst = maxRgbDifference(lanes.lightVolume(p), b);
                INFO(modeName(mode) << " direction " << dir.x << " scale " << scale);
                CHECK(worst <= 1e-6);
                if (scale == 1.0)
                    CHECK(lanes.context().enqueues("light_flush") > flushes);
                else
                    CHECK(lanes.context().enqueues("light_transpose_planes") > chunks);
                ++compared;
            }
    CHECK(compared == 8);
}

TEST_CASE("the 8-bit light the last sweep stores equals the packed float light", "[light]") {
    // Where the float light is released once stored (setKeepFloatCopies(false)), an 8-bit light
    // is written by its last sweep itself where that sweep's rows run along x and it is not along
    // x: the sum of the sweeps rounded by light_pack_byte's rule, no float copy packed. The same
    // bytes and images as the float light packed afterwards, for blends of three and two sweeps
    // (the last one adding) and single sweeps (writing), scales 1 and 1/2 (26 cells along x at
    // 1/2: a lane block and a partial one per row), GI+L+O and RDRS10; where the last sweep is
    // along x, or along y with rows along z (the blend of x and y at scale 1), the float light is
    // packed as before. The lane sweep (light_step) and the one-cell sweep (light_gather) alike.
    const Volume v = test::blobVolume({52, 30, 22}, {1, 0.9, 1.1}, 5);
    const TransferFunction tf = rampTf({1, 0.8, 0.6}, {0.4, 0.6, 1}, 0.0, 0.8);
    int compared = 0, written = 0;
    bool images = false;
    for (bool lanes : {true, false}) {
        Renderer direct(test::testContext(), v, tf), packed(test::testContext(), v, tf);
        direct.setKeepFloatCopies(false);
        if (!lanes)
            direct.setLaneSweep(false), packed.setLaneSweep(false);
        images = direct.context().usesImages();
        for (Mode mode : {Mode::GI_L_O, Mode::RDRS10})
            for (double scale : {1.0, 0.5})
                for (glm::dvec3 dir : {glm::dvec3(-1, -1, -1), glm::dvec3(0.9, -1, 0.1),
                                       glm::dvec3(0.2, 1, -0.3), glm::dvec3(-1, 0.2, 0.1)}) {
                    RenderParams p = lightParams(dir, scale, 1.0, 0.5, mode);
                    p.light.axisBlend = true;
                    p.lightStorage = Storage::Byte;
                    p.keyLight.intensity = {1.0, 0.8, 1.3};
                    p.width = p.height = 24;
                    INFO(modeName(mode)
                         << " scale " << scale << " direction " << dir.x << "," << dir.y << ","
                         << dir.z << (lanes ? " lanes" : " one cell"));
                    const std::uint64_t packs = direct.context().enqueues("light_pack_byte");
                    const auto La = direct.storedLightVolume(p);
                    // (the renderers may share one context)
                    const bool wrote = direct.context().enqueues("light_pack_byte") == packs;
                    written += wrote;
                    if (dir.x == -1 && dir.y == -1) { // the three-sweep blend
                        CHECK(planSweeps(v.dims, v.spacing, {dir}, p.light, 16).size() == 3);
                        CHECK(wrote != images);
                    }
                    const auto Lb = packed.storedLightVolume(p);
                    REQUIRE(La.size() == Lb.size());
                    std::size_t differ = 0;
                    for (std::size_t i = 0; i < La.size(); ++i)
                        differ += La[i] != Lb[i];
                    CHECK(differ == 0);
                    const Image ia = direct.render(p), ib = packed.render(p);
                    CHECK(ia.rgb == ib.rgb);
                    ++compared;
                }
    }
    CHECK(compared == 32);
    CHECK(written == (images ? 0 : 20)); // images pack as before
}
