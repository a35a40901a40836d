// Shape volume g = 27 f - sum of the 26 neighbours (M6, M7): exact on small analytic volumes.
#include "reference/reference_renderer.h"
#include "tests/reference/reference_fixtures.h"

#include <catch2/catch.hpp>
#include <cstdlib>

using keylight::Volume;
using keylight::reference::shapeVolume;
using keylight::test::volumeFrom;

TEST_CASE("impulse: 27 at the centre, -1 at the 26 neighbours, 0 elsewhere", "[shape]") {
    const Volume v = volumeFrom({7, 7, 7}, {1, 1, 1}, [](int x, int y, int z) {
        return x == 3 && y == 3 && z == 3 ? 1.0f : 0.0f;
    });
    const std::vector<double> g = shapeVolume(v);
    for (int z = 0; z < 7; ++z)
        for (int y = 0; y < 7; ++y)
            for (int x = 0; x < 7; ++x) {
                const int d = std::max({std::abs(x - 3), std::abs(y - 3), std::abs(z - 3)});
                const double expected = d == 0 ? 27.0 : d == 1 ? -1.0 : 0.0;
                INFO("voxel " << x << "," << y << "," << z);
                CHECK(g[v.index(x, y, z)] == expected);
            }
}

TEST_CASE("impulse in a corner: clamp-to-edge counts the corner 7 times", "[shape]") {
    // Of the 26 neighbours of (0,0,0), the 7 with offsets in {-1,0}^3 clamp back onto it.
    const Volume v = volumeFrom({5, 5, 5}, {1, 1, 1}, [](int x, int y, int z) {
        return x == 0 && y == 0 && z == 0 ? 1.0f : 0.0f;
    });
    const std::vector<double> g = shapeVolume(v);
    CHECK(g[v.index(0, 0, 0)] == 20.0);
    // Neighbours of the corner see it once per offset that clamps onto it: 4, 2 and 1 times.
    CHECK(g[v.index(1, 0, 0)] == -4.0);
    CHECK(g[v.index(1, 1, 0)] == -2.0);
    CHECK(g[v.index(1, 1, 1)] == -1.0);
    CHECK(g[v.index(2, 0, 0)] == 0.0);
}

TEST_CASE("constant volume: g = f exactly", "[shape]") {
    const float f = 0.3f;
    const Volume v = volumeFrom({4, 5, 6}, {1, 0.5, 2}, [=](int, int, int) { return f; });
    for (double g : shapeVolume(v))
        REQUIRE(g == double(f)); // 26 and 27 copies of a float sum exactly in double
}

TEST_CASE("linear ramp: g = f in the interior, not at clamped borders", "[shape]") {
    // Dyadic values are exact in float and their sums exact in double, so the interior
    // Laplacian of a linear function is exactly 0.
    const glm::ivec3 n{8, 7, 6};
    auto ramp = [](int x, int y, int z) { return float(x + 2 * y + 3 * z) / 64.0f; };
    const Volume v = volumeFrom(n, {1, 1, 1}, ramp);
    const std::vector<double> g = shapeVolume(v);
    for (int z = 1; z < n.z - 1; ++z)
        for (int y = 1; y < n.y - 1; ++y)
            for (int x = 1; x < n.x - 1; ++x) {
                INFO("voxel " << x << "," << y << "," << z);
                CHECK(g[v.index(x, y, z)] == double(ramp(x, y, z)));
            }
    // On the x = 0 face the 9 neighbours at x - 1 read f(0) instead of f(0) - 1/64: the
    // Laplacian is +9/64, so g = f - 9/64; on x = n - 1 it is -9/64.
    CHECK(g[v.index(0, 3, 3)] == Approx(double(ramp(0, 3, 3)) - 9.0 / 64.0).margin(1e-15));
    CHECK(g[v.index(n.x - 1, 3, 3)] ==
          Approx(double(ramp(n.x - 1, 3, 3)) + 9.0 / 64.0).margin(1e-15));
    // Along z the slope is 3/64.
    CHECK(g[v.index(3, 3, 0)] == Approx(double(ramp(3, 3, 0)) - 27.0 / 64.0).margin(1e-15));
}

TEST_CASE("shape volume ignores spacing (M6)", "[shape]") {
    auto noise = keylight::test::hashNoise;
    const Volume a = volumeFrom({5, 4, 3}, {1, 1, 1}, noise);
    const Volume b = volumeFrom({5, 4, 3}, {0.3, 2, 5}, noise);
    CHECK(shapeVolume(a) == shapeVolume(b));
}
