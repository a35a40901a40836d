// Empty-space skipping (issue 5) changes no pixel and no light cell: the classification is
// conservative and samples keep their positions.
#include "common/scene.h"
#include "host/empty_space.h"
#include "host/renderer.h"
#include "reference/reference_renderer.h"
#include "tests/support/cl_fixture.h"
#include "tests/support/volumes.h"

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>

using namespace keylight;

TEST_CASE("the min-max grid covers each brick's trilinear footprint", "[skip]") {
    // A single bright voxel just outside brick 0 (at x = 8) must make brick 0 visible too.
    const Volume v = test::volumeFrom({20, 9, 9}, {1, 1, 1}, [](int x, int y, int z) {
        return x == kBrickEdge && y == 4 && z == 4 ? 1.0f : 0.0f;
    });
    const MinMaxGrid grid = buildMinMaxGrid(v);
    const Occupancy occ =
        classify(grid, test::rampTf({1, 1, 1}, {1, 1, 1}, 0.0, 1.0).table(1024), v.dims);
    CHECK(occ.visible[0] == 1);
    CHECK(occ.visible[1] == 1);
    CHECK(occ.any);
    const Occupancy none = classify(grid, test::constantTf({1, 1, 1}, 0.0).table(1024), v.dims);
    CHECK_FALSE(none.any);
}

TEST_CASE("skipping empty space gives the same image and light volume", "[skip]") {
    auto ctx = test::testContext();
    const Volume scene = makeBuiltinScene(48);
    const Volume blobs = test::blobVolume({30, 26, 21}, {1, 1.3, 0.9}, 21, 4);
    // Opacity starts above 0.3, so most bricks are empty.
    TransferFunction tf = test::rampTf({1, 0.6, 0.3}, {0.3, 0.7, 1}, 0.0, 0.9);
    tf.opacity = {{0.0, 0.0}, {0.3, 0.0}, {0.6, 0.8}, {1.0, 0.9}};
    for (const Volume* v : {&scene, &blobs}) {
        Renderer skip(ctx, *v, v == &scene ? builtinTransferFunction("scene") : tf);
        Renderer full(ctx, *v, v == &scene ? builtinTransferFunction("scene") : tf);
        full.setEmptySpaceSkipping(false);
        for (Mode mode : allModes())
            for (bool ortho : {false, true}) {
                RenderParams p;
                p.mode = mode;
                p.width = 40;
                p.height = 36;
                p.camera.orthographic = ortho;
                p.camera.azimuthDeg = ortho ? 125 : 30;
                p.keyLight.direction = {0.3, -0.8, 0.5};
                const Image a = skip.render(p), b = full.render(p);
                INFO(v->name << " " << modeName(mode) << (ortho ? " ortho" : ""));
                REQUIRE(a.rgb == b.rgb);
                if (cuesOf(mode).lightVolume)
                    REQUIRE(skip.lightVolume(p) == full.lightVolume(p));
            }
    }
}

TEST_CASE("the leap grid is the Chebyshev distance to the nearest visible brick", "[skip]") {
    // A few bright voxels scattered in a volume of zeros: every empty brick's leap is the
    // distance, in bricks, to the nearest visible one, counted by brute force (a larger value
    // would leap over visible bricks, a smaller one only costs leaps).
    const glm::ivec3 n(7 * kBrickEdge + 3, 5 * kBrickEdge + 1, 6 * kBrickEdge);
    const std::vector<glm::ivec3> bright = {
        {1, 2, 3}, {n.x - 1, n.y / 2, n.z / 3}, {4 * kBrickEdge, 3 * kBrickEdge - 1, n.z - 2}};
    const Volume v = test::volumeFrom(n, {1, 1, 1}, [&](int x, int y, int z) {
        return std::count(bright.begin(), bright.end(), glm::ivec3(x, y, z)) ? 1.0f : 0.0f;
    });
    TransferFunction tf = test::rampTf({1, 1, 1}, {1, 1, 1}, 0.0, 1.0);
    tf.opacity = {{0.0, 0.0}, {0.2, 0.0}, {1.0, 0.6}};
    const Occupancy occ = classify(buildMinMaxGrid(v), tf.table(1024), v.dims);
    const glm::ivec3 d = occ.dims;
    REQUIRE(occ.leap.size() == occ.visible.size());
    const auto at = [&](int x, int y, int z) { return (std::size_t(z) * d.y + y) * d.x + x; };
    long visible = 0, far = 0;
    for (int z = 0; z < d.z; ++z)
        for (int y = 0; y < d.y; ++y)
            for (int x = 0; x < d.x; ++x) {
                int nearest = 255;
                for (int vz = 0; vz < d.z; ++vz)
                    for (int vy = 0; vy < d.y; ++vy)
                        for (int vx = 0; vx < d.x; ++vx)
                            if (occ.visible[at(vx, vy, vz)] != 0)
                                nearest =
                                    std::min(nearest, std::max({std::abs(x - vx), std::abs(y - vy),
                                                                std::abs(z - vz)}));
                INFO("brick " << x << " " << y << " " << z);
                REQUIRE(int(occ.leap[at(x, y, z)]) == nearest);
                visible += nearest == 0;
                far += nearest >= 3;
            }
    CHECK(visible > 0);
    CHECK(far > 0); // some leaps cross several bricks
    const std::vector<std::uint8_t> bytes = deviceOccupancy(occ);
    REQUIRE(bytes.size() == kOccupancyBytesPerBrick * occ.visible.size());
    CHECK(std::equal(occ.visible.begin(), occ.visible.end(), bytes.begin()));
    CHECK(std::equal(occ.leap.begin(), occ.leap.end(), bytes.begin() + occ.visible.size()));
}

TEST_CASE("the leap over empty bricks lands on the first sample past them", "[skip]") {
    // With e = kBrickEdge: voxels x <= 1 and x > 4e are semi-opaque, the rest empty: bricks
    // [e, 2e), [2e, 3e) and [3e, 4e) are empty (their trilinear footprints, voxels e - 1 .. 4e,
    // are 0) between two visible ones, and the middle one leaps over all three at once (its
    // leap is 2), so rays along x cross them in two leaps. With steps longer than half a voxel
    // the first sample past x = 4e can sit in [4e + 0.5, 4e + 1.5) or beyond, where voxel 4e + 1
    // already counts: a leap that lands one sample late (or a brick too far) misses it.
    // Orthographic rays along +x, several sample spacings, both ray-cast kernels, skipping on and
    // off, each against the reference.
    auto ctx = test::testContext();
    const int e = kBrickEdge;
    const Volume v = test::volumeFrom({6 * e, 10, 10}, {1, 1, 1}, [&](int x, int, int) {
        return x <= 1 || x > 4 * e ? 0.6f : 0.0f;
    });
    // Transparent up to f = 0.2, so the zeros classify as empty (the lookup blends two entries).
    TransferFunction tf = test::rampTf({1, 0.8, 0.6}, {1, 0.8, 0.6}, 0.0, 1.0);
    tf.opacity = {{0.0, 0.0}, {0.2, 0.0}, {1.0, 0.6}};
    Renderer renderer(ctx, v, tf);
    const Occupancy& occ = renderer.occupancy();
    REQUIRE(occ.dims.x == 6);
    for (int z = 0; z < occ.dims.z; ++z)
        for (int y = 0; y < occ.dims.y; ++y)
            for (int x = 1; x <= 3; ++x) {
                const std::size_t i = (std::size_t(z) * occ.dims.y + y) * occ.dims.x + x;
                REQUIRE(occ.visible[i] == 0);
                REQUIRE(int(occ.leap[i]) == std::min(x, 4 - x)); // bricks x in [e, 4e)
            }
    int compared = 0;
    for (bool lanes : {true, false})
        for (bool skip : {true, false})
            for (double step : {0.6, 0.9, 1.3, 1.7, 2.5, 3.3}) {
                renderer.setLaneRaycast(lanes);
                renderer.setEmptySpaceSkipping(skip);
                RenderParams p;
                p.mode = Mode::GI;
                p.width = 9;
                p.height = 7;
                p.camera.orthographic = true;
                p.camera.azimuthDeg = 180; // eye on -x, looking along +x
                p.camera.elevationDeg = 0;
                p.stepScale = step;
                p.earlyTermination = 0.0;
                p.keyLight.direction = {1, 0.1, 0.05};
                const Image a = renderer.render(p);
                const Image ref = reference::render(v, renderer.transferFunction(), p, 1);
                double m = 0.0;
                for (std::size_t i = 0; i < a.rgb.size(); ++i)
                    m = std::max(m, double(std::abs(a.rgb[i] - ref.rgb[i])));
                INFO((lanes ? "lanes" : "one ray per work-item")
                     << (skip ? ", skipping" : ", no skipping") << ", step " << step << ": max abs "
                     << m);
                CHECK(m <= 5e-4); // the image agreement bound (tests/image)
                ++compared;
            }
    CHECK(compared == 24);
}

namespace {

// A 8e x 4e x 4e box (e = kBrickEdge) whose voxels x <= 1 and x >= 7e + 2 are semi-opaque under
// twoSlabTf, the bricks between them empty.
Volume twoSlabBox() {
    const int e = kBrickEdge;
    return test::volumeFrom({8 * e, 4 * e, 4 * e}, {1, 1, 1}, [&](int x, int, int) {
        return x <= 1 || x >= 7 * e + 2 ? 0.6f : 0.0f;
    });
}

TransferFunction twoSlabTf() {
    TransferFunction tf = test::rampTf({1, 0.8, 0.6}, {0.4, 0.8, 1}, 0.0, 1.0);
    tf.opacity = {{0.0, 0.0}, {0.2, 0.0}, {1.0, 0.6}};
    return tf;
}

} // namespace

TEST_CASE("a lane whose ray misses the volume adds nothing beside one that hits", "[skip]") {
    // An orthographic 3 x 3 view along x of a 8e x 4e x 4e box: the middle row's side rays
    // leave the lanes of a row half hit, half missed (t0 = inf; the padding lanes past the
    // image's edge miss too). A missed lane's sample point is not finite, so its colour is
    // not either; it must not reach the pixel (0 * NaN once made the third pixel NaN with
    // pre-integration and lanes).
    auto ctx = test::testContext();
    const Volume v = twoSlabBox();
    const TransferFunction tf = twoSlabTf();
    Renderer renderer(ctx, v, tf);
    int missed = 0;
    for (Integration integration : allIntegrations())
        for (bool lanes : {true, false})
            for (bool skip : {true, false}) {
                renderer.setLaneRaycast(lanes);
                renderer.setEmptySpaceSkipping(skip);
                RenderParams p;
                p.mode = Mode::Local;
                p.width = p.height = 3;
                p.camera.orthographic = true;
                p.camera.azimuthDeg = 0;
                p.camera.elevationDeg = 0;
                p.earlyTermination = 0.0;
                p.integration = integration;
                const Image a = renderer.render(p);
                const Image ref = reference::render(v, renderer.transferTable(), p);
                INFO(integrationName(integration)
                     << (lanes ? " lanes" : " one ray per work-item") << (skip ? " skipping" : ""));
                for (int y = 0; y < 3; ++y)
                    for (int x = 0; x < 3; ++x)
                        for (int c = 0; c < 3; ++c) {
                            INFO("pixel " << x << ", " << y << " channel " << c);
                            const float got = a.pixel(x, y)[c];
                            REQUIRE(std::isfinite(got));
                            if (ref.pixel(x, y)[c] == float(p.background[c])) {
                                CHECK(got == ref.pixel(x, y)[c]);
                                ++missed;
                            }
                        }
            }
    CHECK(missed > 0); // some pixels are background (their rays miss)
}

TEST_CASE("a ray along a brick face leaps and ends", "[skip]") {
    // With e = kBrickEdge: voxels x <= 1 and x >= 7e + 2 are semi-opaque, bricks 1 .. 6 between
    // them empty (leaps 1, 2, 3, 3, 2, 1). The centre ray of an odd image along +-x runs on the
    // faces y = z = 2e between bricks, its direction's y and z are +0 or -0, so the leap's slab
    // test there is 0 * inf; a leap computed from it went back before the ray, and the march
    // never ended (the pre-integration tests' thin shell hung so). Every integration, lanes and
    // one ray per work-item: the same image as without skipping, and the reference's. (One
    // pixel: the 3 x 3 image's side rays graze the volume's own faces, a case of its own.)
    auto ctx = test::testContext();
    const Volume v = twoSlabBox();
    const TransferFunction tf = twoSlabTf();
    Renderer renderer(ctx, v, tf);
    const Occupancy& occ = renderer.occupancy();
    REQUIRE(occ.dims == glm::ivec3(8, 4, 4));
    REQUIRE(int(occ.leap[(2 * 4 + 2) * 8 + 6]) == 1); // the brick next to the near plane
    int compared = 0;
    for (Integration integration : allIntegrations())
        for (bool lanes : {true, false})
            for (double azimuth : {0.0, 180.0})
                for (bool ortho : {true, false}) {
                    renderer.setLaneRaycast(lanes);
                    RenderParams p;
                    p.mode = Mode::Local;
                    p.width = p.height = 1;
                    p.camera.orthographic = ortho;
                    p.camera.azimuthDeg = azimuth;
                    p.camera.elevationDeg = 0;
                    p.earlyTermination = 0.0;
                    p.integration = integration;
                    renderer.setEmptySpaceSkipping(true);
                    const Image a = renderer.render(p);
                    renderer.setEmptySpaceSkipping(false);
                    const Image b = renderer.render(p);
                    const Image ref = reference::render(v, renderer.transferTable(), p);
                    double m = 0.0;
                    for (std::size_t i = 0; i < a.rgb.size(); ++i)
                        m = std::fmax(m, double(std::abs(a.rgb[i] - ref.rgb[i])));
                    INFO(integrationName(integration)
                         << (lanes ? " lanes" : " one ray per work-item") << " azimuth " << azimuth
                         << (ortho ? " ortho" : " perspective") << ": max abs " << m);
                    CHECK(a.rgb == b.rgb);
                    CHECK(std::isfinite(a.rgb[0]));
                    CHECK(m <= 5e-4); // the image agreement bound (tests/image)
                    ++compared;
                }
    CHECK(compared == 8 * int(allIntegrations().size()));
}

TEST_CASE("a segment that cuts a visible brick's corner is not leapt over", "[skip]") {
    // Bright 2 x 2 x 2 voxel cores (offsets 1, 2 in their brick, outside every neighbour's
    // one-voxel apron) in a quarter of the bricks, zeros elsewhere: every other brick is empty,
    // and oblique rays at long steps have consecutive samples in two empty bricks while the
    // segment between them (its midpoint, for split) cuts a visible one.
    const int e = kBrickEdge;
    const Volume v = test::volumeFrom({6 * e, 6 * e, 6 * e}, {1, 1, 1}, [&](int x, int y, int z) {
        const int bx = x / e, by = y / e, bz = z / e;
        const bool lit = (bx * 7 + by * 13 + bz * 5) % 4 == 0;
        const auto core = [&](int c) { return c % e == 1 || c % e == 2; };
        return lit && core(x) && core(y) && core(z) ? 0.8f : 0.0f;
    });
    TransferFunction tf = test::rampTf({1, 0.8, 0.6}, {0.4, 0.8, 1}, 0.0, 1.0);
    tf.opacity = {{0.0, 0.0}, {0.05, 0.0}, {0.3, 0.9}, {1.0, 0.9}};
    Renderer renderer(test::testContext(), v, tf);
    test::applyTestVariant(renderer);
    int differing = 0;
    for (Integration integration : {Integration::Preintegrated, Integration::Split})
        for (double step : {1.5, 2.5, 3.3})
            for (bool ortho : {true, false}) {
                RenderParams p;
                p.mode = Mode::Local;
                p.width = p.height = 48;
                p.camera.orthographic = ortho;
                p.camera.azimuthDeg = 37;
                p.camera.elevationDeg = 23;
                p.earlyTermination = 0.0;
                p.stepScale = step;
                p.integration = integration;
                renderer.setEmptySpaceSkipping(true);
                const Image a = renderer.render(p);
                renderer.setEmptySpaceSkipping(false);
                const Image b = renderer.render(p);
                int pixels = 0;
                for (std::size_t i = 0; i < a.rgb.size(); i += 3)
                    pixels += a.rgb[i] != b.rgb[i] || a.rgb[i + 1] != b.rgb[i + 1] ||
                              a.rgb[i + 2] != b.rgb[i + 2];
                INFO(integrationName(integration)
                     << " step " << step << (ortho ? " ortho" : " perspective") << ": " << pixels
                     << " pixels differ");
                CHECK(pixels == 0);
                differing += pixels;
            }
    CHECK(differing == 0);
}
