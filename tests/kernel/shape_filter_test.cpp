// shape_filter.cl on small exact cases (M6, M7).
#include "host/renderer.h"
#include "tests/support/cl_fixture.h"
#include "tests/support/volumes.h"

#include <catch2/catch.hpp>

using namespace keylight;
using test::constantTf;
using test::volumeFrom;

static std::vector<float> deviceShape(const Volume& v) {
    Renderer renderer(test::testContext(), v, constantTf({1, 1, 1}, 0.5));
    return renderer.shapeVolume();
}

TEST_CASE("shape filter of an impulse is the 3x3x3 stencil", "[shape]") {
    const Volume v = volumeFrom({7, 6, 5}, {1, 1, 1}, [](int x, int y, int z) {
        return x == 3 && y == 2 && z == 2 ? 1.0f : 0.0f;
    });
    const auto g = deviceShape(v);
    for (int z = 0; z < 5; ++z)
        for (int y = 0; y < 6; ++y)
            for (int x = 0; x < 7; ++x) {
                const bool centre = x == 3 && y == 2 && z == 2;
                const bool near =
                    std::abs(x - 3) <= 1 && std::abs(y - 2) <= 1 && std::abs(z - 2) <= 1;
                const float expected = centre ? 27.0f : near ? -1.0f : 0.0f;
                INFO(x << "," << y << "," << z);
                REQUIRE(g[v.index(x, y, z)] == expected);
            }
}

TEST_CASE("shape filter keeps a constant volume, borders included", "[shape]") {
    const Volume v = volumeFrom({5, 4, 3}, {1, 2, 3}, [](int, int, int) { return 0.375f; });
    for (float value : deviceShape(v))
        REQUIRE(value == Approx(0.375f).margin(1e-6));
}

TEST_CASE("shape filter keeps a linear ramp in the interior", "[shape]") {
    auto ramp = [](int x, int y, int z) { return 0.01f * x + 0.02f * y + 0.03f * z + 0.1f; };
    const Volume v = volumeFrom({9, 8, 7}, {1, 1, 1}, ramp);
    const auto g = deviceShape(v);
    for (int z = 1; z < 6; ++z)
        for (int y = 1; y < 7; ++y)
            for (int x = 1; x < 8; ++x)
                REQUIRE(g[v.index(x, y, z)] == Approx(ramp(x, y, z)).margin(1e-5));
    // At a clamped border the Laplacian is not zero: the ramp is bent there.
    CHECK(std::abs(g[v.index(0, 4, 3)] - ramp(0, 4, 3)) > 1e-3);
}
