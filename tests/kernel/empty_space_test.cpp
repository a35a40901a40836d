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

TEST_CASE("the leap over an empty brick lands on the first sample past it", "[skip]") {
    // Voxels 0..1 and 17.. are semi-opaque, 2..16 empty: brick [8, 16) is empty (its trilinear
    // footprint, voxels 7..16, is 0) between two visible ones, so rays along x leap over it. With
    // steps longer than half a voxel the first sample past x = 16 can sit in [16.5, 17.5) or
    // beyond, where voxel 17 already counts: a leap that lands one sample late misses it.
    // Orthographic rays along +x, several sample spacings, both ray-cast kernels, skipping on and
    // off, each against the reference.
    auto ctx = test::testContext();
    const Volume v = test::volumeFrom(
        {32, 10, 10}, {1, 1, 1}, [](int x, int, int) { return x <= 1 || x >= 17 ? 0.6f : 0.0f; });
    // Transparent up to f = 0.2, so the zeros classify as empty (the lookup blends two entries).
    TransferFunction tf = test::rampTf({1, 0.8, 0.6}, {1, 0.8, 0.6}, 0.0, 1.0);
    tf.opacity = {{0.0, 0.0}, {0.2, 0.0}, {1.0, 0.6}};
    Renderer renderer(ctx, v, tf);
    REQUIRE(renderer.occupancy().dims == glm::ivec3(4, 2, 2));
    for (int z = 0; z < 2; ++z)
        for (int y = 0; y < 2; ++y)
            REQUIRE(renderer.occupancy().visible[(z * 2 + y) * 4 + 1] == 0); // bricks x in [8, 16)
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
