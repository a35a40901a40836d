// The reference sweep against the analytic spread of a point of light through empty slices
// (tests/support/light_blur.h has the derivation): mass kept, mean moved by the lateral offset,
// variance grown by sigma/2 + f(1 - f) cell^2 per slice and axis.
#include "reference/reference_renderer.h"
#include "tests/support/light_blur.h"

#include <catch2/catch.hpp>

using namespace keylight;
namespace blur = keylight::test::blur;

TEST_CASE("reference: a point of light spreads by the binomial blur", "[light-blur]") {
    // alpha = f, white: tau = 1 where f = 0 (built by hand, not by common/'s table).
    std::vector<glm::vec4> table(kTransferTableSize);
    for (int i = 0; i < kTransferTableSize; ++i)
        table[i] = glm::vec4(1, 1, 1, float(i) / float(kTransferTableSize - 1));
    int checked = 0;
    for (const auto& c : blur::cases()) {
        const Volume v = blur::pointOfLight(c.sz < 0);
        KeyLight key;
        key.direction = blur::directionFor(c.ou, c.ov, c.sz);
        key.intensity = {1, 1, 1};
        LightVolumeParams lp;
        lp.scale = 1.0;
        lp.softness = c.sigma;
        lp.chroma = 0.5;
        lp.axisBlend = false;
        const auto ref = reference::lightVolume(v, table, key, lp, Propagation::Scattering, 1);
        REQUIRE(ref.dims == v.dims);
        checked += blur::checkSpread([&](int x, int y, int z) { return ref.L[v.index(x, y, z)].x; },
                                     c.ou, c.ov, c.sz, c.sigma, 1e-9);
    }
    CHECK(checked == int(blur::cases().size()) * (blur::kSlices - 2));
}
