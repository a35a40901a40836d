// The light-grid size both renderers take from common/ (lightGridDims, docs/model.md: m =
// max(1, floor(n r + 0.5)) per axis), pinned by values worked out by hand, so that a change there
// cannot hide in both renderers at once. The reference's light volume has the same dims.
#include "common/params.h"
#include "reference/reference_renderer.h"
#include "tests/reference/reference_fixtures.h"

#include <catch2/catch.hpp>

using namespace keylight;

TEST_CASE("light grid sizes, worked out by hand", "[sizing]") {
    struct Case {
        glm::ivec3 n;
        double r;
        glm::ivec3 m;
    };
    const std::vector<Case> cases = {
        {{64, 64, 64}, 1.0, {64, 64, 64}},
        {{64, 63, 65}, 0.5, {32, 32, 33}},   // 31.5 + 0.5 = 32; 32.5 + 0.5 = 33: halves round up
        {{7, 1, 200}, 0.5, {4, 1, 100}},     // 3.5 -> 4; 0.5 -> 1
        {{7, 1, 200}, 0.25, {2, 1, 50}},     // 1.75 -> 2; 0.25 -> 0 -> at least 1
        {{31, 33, 96}, 1.0 / 64, {1, 1, 2}}, // 0.484 -> 0 -> 1; 0.516 -> 1; 1.5 -> 2
        {{5, 3, 2}, 0.5, {3, 2, 1}},         // 2.5 -> 3; 1.5 -> 2; 1 -> 1
    };
    for (const auto& c : cases) {
        INFO("n " << c.n.x << "," << c.n.y << "," << c.n.z << " scale " << c.r);
        CHECK(lightGridDims(c.n, c.r) == c.m);
        LightVolumeParams lp;
        lp.scale = c.r;
        KeyLight key;
        key.direction = {0.3, -0.2, 0.9};
        const Volume v = test::volumeFrom(c.n, {1, 1, 1}, [](int, int, int) { return 0.0f; });
        CHECK(reference::lightVolume(v, test::constantTable({1, 1, 1}, 0.0f), key, lp,
                                     Propagation::Scattering, 1)
                  .dims == c.m);
    }
}
