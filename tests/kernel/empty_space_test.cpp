// Empty-space skipping (issue 5) changes no pixel and no light cell: the classification is
// conservative and samples keep their positions.
#include "common/scene.h"
#include "host/empty_space.h"
#include "host/renderer.h"
#include "tests/support/cl_fixture.h"
#include "tests/support/volumes.h"

#include <catch2/catch.hpp>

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
