// shape_filter.cl on small exact cases (M6, M7).
#include "host/renderer.h"
#include "host/shape_volume.h"
#include "reference/reference_renderer.h"
#include "tests/support/cl_fixture.h"
#include "tests/support/volumes.h"

#include <catch2/catch.hpp>
#include <cstring>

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

namespace {

std::vector<float> filterWith(const Volume& v, bool lanes) {
    auto ctx = test::testContext();
    const std::size_t bytes = v.f.size() * sizeof(float);
    cl::Buffer f(ctx->context(), CL_MEM_READ_WRITE | CL_MEM_COPY_HOST_PTR, bytes,
                 const_cast<float*>(v.f.data()));
    cl::Buffer g(ctx->context(), CL_MEM_READ_WRITE, bytes);
    ShapeFilterKernel(*ctx, lanes)(f, g, v.dims);
    std::vector<float> out(v.f.size());
    ctx->queue().enqueueReadBuffer(g, CL_TRUE, 0, bytes, out.data());
    return out;
}

} // namespace

// The lane form (KL_LANES voxels per step along x, gathers at the x borders) sums the same 27
// values in the same order: bit for bit the per-voxel form, on grids whose rows are shorter than,
// equal to and longer than the lanes, not multiples of them, and one voxel thin, and whose rows
// and planes fill several of a work-item's blocks and a part of one (8 rows, 16 planes); and the
// reference's g within issue 3's bound.
TEST_CASE("shape filter in lanes is the per-voxel filter bit for bit", "[shape]") {
    for (const glm::ivec3 dims :
         {glm::ivec3{37, 5, 4}, glm::ivec3{16, 3, 2}, glm::ivec3{17, 2, 3}, glm::ivec3{1, 4, 3},
          glm::ivec3{5, 1, 1}, glm::ivec3{33, 9, 1}, glm::ivec3{2, 2, 2}, glm::ivec3{32, 3, 2},
          glm::ivec3{48, 2, 3}, glm::ivec3{19, 21, 37}, glm::ivec3{33, 17, 16}}) {
        const Volume v = test::randomVolume(dims, {1, 1, 1}, std::uint32_t(dims.x * 7 + dims.y));
        INFO(dims.x << "x" << dims.y << "x" << dims.z);
        const auto lanes = filterWith(v, true);
        const auto voxels = filterWith(v, false);
        REQUIRE(lanes.size() == voxels.size());
        std::size_t differ = 0;
        for (std::size_t i = 0; i < lanes.size(); ++i)
            differ += std::memcmp(&lanes[i], &voxels[i], sizeof(float)) != 0;
        CHECK(differ == 0);
        const auto ref = reference::shapeVolume(v);
        double worst = 0;
        for (std::size_t i = 0; i < lanes.size(); ++i)
            worst = std::max(worst, std::abs(double(lanes[i]) - ref[i]));
        CHECK(worst <= 1e-5);
    }
}
