// kernels/storage.cl: the stored g and light volumes, read back as the ray cast samples them (the
// buffer, or the image on the image path) and decoded, against the float volumes within the
// quantization bound of each format (docs/model.md "Storage precision").
#include "common/error.h"
#include "common/storage.h"
#include "host/renderer.h"
#include "host/storage.h"
#include "tests/support/cl_fixture.h"
#include "tests/support/test_support.h"
#include "tests/support/volumes.h"

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>

using namespace keylight;

namespace {

// Values from -26 to 27 (a random volume's g), and a faint one whose g is mostly subnormal in half.
std::vector<Volume> shapeVolumes() {
    return {test::randomVolume({13, 11, 9}, {1, 1, 1}, 3),
            test::randomVolume({9, 8, 7}, {1, 2, 0.5}, 4, 0.0f, 2e-6f),
            test::blobVolume({16, 12, 10}, {1, 1, 1}, 5)};
}

} // namespace

TEST_CASE("half g is the float g rounded to nearest even", "[storage-half-g]") {
    auto ctx = test::testContext();
    if (ctx->usesImages() && !imageFormatWorks(*ctx, storageImageFormat(Storage::Half, false)))
        test::skipTest("device " + ctx->info().deviceName +
                       " samples single-channel CL_HALF_FLOAT images wrongly or not at all "
                       "(PoCL 3.1 does); the renderer refuses half g on the image path there");
    for (const Volume& v : shapeVolumes()) {
        Renderer renderer(ctx, v, test::constantTf({1, 1, 1}, 0.5));
        const auto g = renderer.shapeVolume();
        const auto stored = renderer.storedShapeVolume(Storage::Half);
        REQUIRE(stored.size() == g.size());
        std::size_t subnormal = 0;
        for (std::size_t i = 0; i < g.size(); ++i) {
            INFO(v.name << " voxel " << i << " g " << g[i] << " stored " << stored[i]);
            REQUIRE(stored[i] == halfToFloat(floatToHalf(g[i])));
            REQUIRE(std::abs(double(stored[i]) - g[i]) <= halfBound(g[i]));
            subnormal += g[i] != 0.0f && std::abs(g[i]) < 6.1e-5f;
        }
        INFO(v.name);
        CHECK(stored != g); // half really rounds (a float copy would pass the bound)
        if (v.dims.x == 9)
            CHECK(subnormal > g.size() / 2);
    }
}

TEST_CASE("8-bit g spans the volume's own range within half a step", "[storage]") {
    auto ctx = test::testContext();
    for (const Volume& v : shapeVolumes()) {
        Renderer renderer(ctx, v, test::constantTf({1, 1, 1}, 0.5));
        const auto g = renderer.shapeVolume();
        const ByteWindow window = renderer.shapeWindow();
        CHECK(window.lo == *std::min_element(g.begin(), g.end()));
        CHECK(window.hi == *std::max_element(g.begin(), g.end()));
        const auto stored = renderer.storedShapeVolume(Storage::Byte);
        double worst = 0.0;
        for (std::size_t i = 0; i < g.size(); ++i) {
            const double error = std::abs(double(stored[i]) - g[i]);
            worst = std::max(worst, error);
            INFO(v.name << " voxel " << i << " g " << g[i] << " stored " << stored[i]);
            REQUIRE(error <= window.bound());
        }
        std::printf("%-24s 8-bit g window [%g, %g]: max error %.3g, bound %.3g\n", v.name.c_str(),
                    window.lo, window.hi, worst, window.bound());
        // The extremes are codes 0 and 255: nothing saturates, and the bound is nearly reached.
        CHECK(*std::min_element(stored.begin(), stored.end()) == window.lo);
        CHECK(worst > 0.3 * window.bound());
    }
    SECTION("a constant volume decodes exactly") {
        const Volume v = test::volumeFrom({6, 5, 4}, {1, 1, 1}, [](int, int, int) { return 0.3f; });
        Renderer renderer(ctx, v, test::constantTf({1, 1, 1}, 0.5));
        const auto g = renderer.shapeVolume();
        CHECK(renderer.storedShapeVolume(Storage::Byte) == g);
    }
}

TEST_CASE("float storage samples the computed volumes themselves", "[storage]") {
    auto ctx = test::testContext();
    const Volume v = test::blobVolume({14, 12, 10}, {1, 1, 1}, 6);
    Renderer renderer(ctx, v, test::rampTf({1, 0.7, 0.4}, {0.3, 0.6, 1.0}, 0.0, 0.5));
    RenderParams p;
    p.keyLight.direction = {0.3, -0.5, 0.8};
    CHECK(renderer.storedShapeVolume(Storage::Float) == renderer.shapeVolume());
    CHECK(renderer.storedLightVolume(p) == renderer.lightVolume(p));
}

TEST_CASE("stored light decodes within its quantization bound", "[storage]") {
    auto ctx = test::testContext();
    const Volume v = test::blobVolume({18, 14, 12}, {1, 1, 1.5}, 7);
    Renderer renderer(ctx, v, test::rampTf({1, 0.7, 0.4}, {0.3, 0.6, 1.0}, 0.0, 0.6));
    RenderParams p;
    p.light.scale = 1.0;
    for (glm::dvec3 intensity : {glm::dvec3(1.0), glm::dvec3(2.5, 0.6, 0.0)})
        for (Mode mode : {Mode::GI, Mode::RDRS10}) {
            p.mode = mode;
            p.keyLight.direction = {0.4, -0.8, 0.3};
            p.keyLight.intensity = intensity;
            p.lightStorage = Storage::Float;
            const auto L = renderer.lightVolume(p);
            for (Storage storage : {Storage::Half, Storage::Byte}) {
                p.lightStorage = storage;
                const auto stored = renderer.storedLightVolume(p);
                REQUIRE(stored.size() == L.size());
                double worst = 0.0;
                for (std::size_t i = 0; i < L.size(); ++i)
                    for (int c = 0; c < 3; ++c) {
                        const double error = std::abs(double(stored[i][c]) - L[i][c]);
                        worst = std::max(worst, error / std::max(intensity[c], 1e-30));
                        INFO(storageName(storage)
                             << " " << modeName(mode) << " cell " << i << " channel " << c << " L "
                             << L[i][c] << " stored " << stored[i][c]);
                        if (storage == Storage::Half) {
                            REQUIRE(stored[i][c] == halfToFloat(floatToHalf(L[i][c])));
                            REQUIRE(error <= halfBound(L[i][c]));
                        } else {
                            REQUIRE(error <= lightByteBound(intensity[c]));
                            if (intensity[c] == 0.0)
                                REQUIRE(stored[i][c] == 0.0f);
                        }
                    }
                std::printf("light %-5s %-6s I %g,%g,%g: max error / I %.3g\n",
                            storageName(storage), modeName(mode), intensity.x, intensity.y,
                            intensity.z, worst);
                CHECK(worst > 0.0); // it really is quantized
            }
        }
}

TEST_CASE("8-bit light is the float light rounded to nearest in every cell", "[storage]") {
    // light_pack_byte: code = L_c * (255 / I_c) rounded to nearest even, saturated. On CPU devices
    // it packs 16 cells per work-item and the rest one by one: 19 x 13 x 11 = 2717 cells are 169
    // blocks of 16 and 13 more.
    auto ctx = test::testContext();
    const Volume v = test::blobVolume({19, 13, 11}, {1, 1, 1.5}, 7);
    Renderer renderer(ctx, v, test::rampTf({1, 0.7, 0.4}, {0.3, 0.6, 1.0}, 0.0, 0.6));
    RenderParams p;
    p.light.scale = 1.0;
    p.mode = Mode::RDRS10;
    p.keyLight.direction = {0.4, -0.8, 0.3};
    p.keyLight.intensity = {2.5, 0.6, 1.0};
    p.lightStorage = Storage::Float;
    const auto L = renderer.lightVolume(p);
    p.lightStorage = Storage::Byte;
    const auto stored = renderer.storedLightVolume(p);
    REQUIRE(stored.size() == L.size());
    REQUIRE(L.size() % 16 != 0);
    std::size_t mismatches = 0;
    for (std::size_t i = 0; i < L.size(); ++i)
        for (int c = 0; c < 3; ++c) {
            const float intensity = float(p.keyLight.intensity[c]);
            const float code = std::nearbyint(L[i][c] * float(255.0 / intensity));
            const auto byte = std::uint8_t(std::clamp(code, 0.0f, 255.0f));
            if (stored[i][c] != decodeLightByte(byte, intensity))
                ++mismatches;
        }
    CHECK(mismatches == 0);
}

TEST_CASE("half light storage refuses light beyond the half range", "[storage]") {
    const Volume v = test::blobVolume({8, 8, 8}, {1, 1, 1}, 8);
    Renderer renderer(test::testContext(), v, test::constantTf({1, 1, 1}, 0.2));
    RenderParams p;
    p.width = p.height = 8;
    p.mode = Mode::GI;
    p.lightStorage = Storage::Half;
    p.keyLight.intensity = {1e5, 1, 1};
    CHECK_THROWS_AS(renderer.render(p), InputError);
    p.keyLight.intensity = {65504, 1, 1};
    CHECK_NOTHROW(renderer.render(p));
}
