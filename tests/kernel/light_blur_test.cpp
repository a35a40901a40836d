// The OpenCL sweep, through the renderer's public light-volume API, against the analytic spread
// of a point of light through empty slices (tests/support/light_blur.h has the derivation): mass
// kept, mean moved by the lateral offset, variance grown by sigma/2 + f(1 - f) cell^2 per slice
// and axis. Every sweep variant: lanes (buffer devices) and one cell per work-item, skipping on
// and off. Float rounding: 1e-4 on the moments.
#include "host/renderer.h"
#include "tests/support/cl_fixture.h"
#include "tests/support/light_blur.h"

#include <catch2/catch.hpp>

using namespace keylight;
namespace blur = keylight::test::blur;

TEST_CASE("a point of light spreads by the binomial blur", "[light][light-blur]") {
    const TransferFunction tf = test::rampTf({1, 1, 1}, {1, 1, 1}, 0.0, 1.0); // alpha = f
    int checked = 0;
    for (bool negative : {false, true}) {
        const Volume v = blur::pointOfLight(negative);
        Renderer renderer(test::testContext(), v, tf);
        for (bool lanes : {true, false})
            for (bool skip : {true, false}) {
                renderer.setLaneSweep(lanes);
                renderer.setEmptySpaceSkipping(skip);
                for (const auto& c : blur::cases()) {
                    if ((c.sz < 0) != negative)
                        continue;
                    RenderParams p;
                    p.mode = Mode::GI;
                    p.keyLight.direction = blur::directionFor(c.ou, c.ov, c.sz);
                    p.keyLight.intensity = {1, 1, 1};
                    p.light.scale = 1.0;
                    p.light.softness = c.sigma;
                    p.light.axisBlend = false;
                    REQUIRE(renderer.lightDims(p) == v.dims);
                    const auto L = renderer.lightVolume(p);
                    INFO((lanes ? "lanes" : "one cell per work-item")
                         << (skip ? ", skipping" : ", no skipping"));
                    checked += blur::checkSpread(
                        [&](int x, int y, int z) { return double(L[v.index(x, y, z)].x); }, c.ou,
                        c.ov, c.sz, c.sigma, 1e-4);
                }
            }
    }
    CHECK(checked == 4 * int(blur::cases().size()) * (blur::kSlices - 2));
}
