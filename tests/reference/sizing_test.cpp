// The light-grid size both renderers take from common/ (lightGridDims, docs/model.md: m =
// max(1, floor(n r + 0.5)) per axis), pinned by values worked out by hand, so that a change there
// cannot hide in both renderers at once. The reference's light volume has the same dims.
#include "common/params.h"
#include "common/volume.h"
#include "reference/reference_renderer.h"
#include "tests/reference/reference_fixtures.h"

#include <catch2/catch.hpp>
#include <cstdint>
#include <cstring>
#include <optional>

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

namespace {

// A 4x1x1 raw volume of `type` holding `values` (stored exactly in that type).
template <typename T> RawVolume rawOf(VoxelType type, std::vector<T> values) {
    RawVolume r;
    r.dims = {int(values.size()), 1, 1};
    r.type = type;
    r.bytes.resize(values.size() * sizeof(T));
    std::memcpy(r.bytes.data(), values.data(), r.bytes.size());
    return r;
}

} // namespace

TEST_CASE("windows and normalized values, worked out by hand", "[sizing]") {
    // The window (M2) both renderers see through Volume::f: pinned here so that a change in
    // common/volume.cpp cannot hide in both.
    struct Case {
        const char* what;
        RawVolume raw;
        std::optional<glm::dvec2> window;
        double lo, hi;
        std::vector<float> f;
    };
    const std::vector<Case> cases = {
        {"int16 min..max",
         rawOf<std::int16_t>(VoxelType::Int16, {-100, 0, 300, 100}),
         {},
         -100,
         300,
         {0.0f, 0.25f, 1.0f, 0.5f}},
        // 4 distinct values: a label map, min..max (more than 16 would be an image: below).
        {"uint8 labels: min..max",
         rawOf<std::uint8_t>(VoxelType::UInt8, {2, 4, 6, 10}),
         {},
         2,
         10,
         {0.0f, 0.25f, 0.5f, 1.0f}},
        {"uint8 constant: v / 255",
         rawOf<std::uint8_t>(VoxelType::UInt8, {51, 51, 51, 51}),
         {},
         0,
         255,
         {0.2f, 0.2f, 0.2f, 0.2f}},
        {"float32 --window, clamped",
         rawOf<float>(VoxelType::Float32, {-5.0f, 0.0f, 2.5f, 15.0f}),
         glm::dvec2(0.0, 10.0),
         0,
         10,
         {0.0f, 0.0f, 0.25f, 1.0f}},
        {"float64 constant: hi = lo + 1",
         rawOf<double>(VoxelType::Float64, {3.0, 3.0, 3.0, 3.0}),
         {},
         3,
         4,
         {0.0f, 0.0f, 0.0f, 0.0f}},
    };
    // 20 distinct values 10..29: an image, v / 255 (min..max would give 10 -> 0).
    std::vector<std::uint8_t> image(20);
    for (int i = 0; i < 20; ++i)
        image[std::size_t(i)] = std::uint8_t(10 + i);
    const Volume img = normalize(rawOf<std::uint8_t>(VoxelType::UInt8, image));
    CHECK(img.windowLo == 0.0);
    CHECK(img.windowHi == 255.0);
    CHECK(img.f[0] == float(10.0 / 255.0));
    CHECK(img.f[19] == float(29.0 / 255.0));
    for (const auto& c : cases) {
        INFO(c.what);
        const Volume v = normalize(c.raw, c.window);
        CHECK(v.windowLo == c.lo);
        CHECK(v.windowHi == c.hi);
        CHECK(v.f == c.f);
    }
}
