// host/memory_plan.h: the plan's volumes against what the Renderer holds after a frame, and the
// Renderer's released float copies (setKeepFloatCopies(false), what a plan that does not fit
// otherwise picks) against the kept ones: the same images, no extra sweeps or filter passes.
#include "host/memory_plan.h"
#include "host/renderer.h"
#include "tests/support/cl_fixture.h"
#include "tests/support/volumes.h"

#include <catch2/catch.hpp>

using namespace keylight;

namespace {

RenderParams frameParams(Storage light, Storage shape, double scale) {
    RenderParams p;
    p.mode = Mode::GI_L_O;
    p.width = 24;
    p.height = 20;
    p.lightStorage = light;
    p.shapeStorage = shape;
    p.light.scale = scale;
    return p;
}

std::uint64_t entryBytes(const MemoryPlan& plan, const std::string& prefix, bool residentOnly) {
    std::uint64_t bytes = 0;
    for (const auto& e : plan.entries)
        if (e.what.rfind(prefix, 0) == 0 && (e.resident || !residentOnly))
            bytes += e.bytes;
    return bytes;
}

} // namespace

TEST_CASE("the memory plan's light and g volumes are what the renderer holds", "[memory]") {
    auto ctx = test::testContext();
    const Volume v = test::blobVolume({20, 17, 13}, {1, 1, 1}, 7);
    const bool images = ctx->usesImages();
    for (const StorageChoice& c : {StorageChoice{Storage::Float, Storage::Float, 1.0, true},
                                   StorageChoice{Storage::Half, Storage::Byte, 1.0, true},
                                   StorageChoice{Storage::Half, Storage::Byte, 1.0, false},
                                   StorageChoice{Storage::Byte, Storage::Float, 0.5, false},
                                   StorageChoice{Storage::Float, Storage::Float, 0.25, false}}) {
        INFO("light " << storageName(c.light) << " g " << storageName(c.shape) << " scale "
                      << c.lightScale << (c.keepFloat ? " kept" : " released"));
        Renderer r(ctx, v, test::constantTf({1, 0.8, 0.6}, 0.4));
        r.setKeepFloatCopies(c.keepFloat);
        const RenderParams p = frameParams(c.light, c.shape, c.lightScale);
        r.render(p);
        const Renderer::VolumeBytes b = r.volumeBytes();
        const MemoryPlan plan = planMemory(memoryDemand(v.dims, images, {p}), c);
        const std::uint64_t lightFloat = entryBytes(plan, "light volume (float, the sweep", false);
        const std::uint64_t lightFloatHeld = entryBytes(plan, "light volume (float, the", true);
        const std::uint64_t lightStored = entryBytes(
            plan,
            "light volume (" + std::string(storageName(c.light)) + (images ? ", image)" : ")"),
            true);
        const std::uint64_t shapeFloat = entryBytes(plan, "g volume (float, the filter", false);
        const std::uint64_t shapeFloatHeld = entryBytes(plan, "g volume (float, the", true);
        const std::uint64_t shapeStored = entryBytes(
            plan, "g volume (" + std::string(storageName(c.shape)) + (images ? ", image)" : ")"),
            true);
        const glm::ivec3 m = r.lightDims(p);
        CHECK(lightFloat == std::uint64_t(m.x) * m.y * m.z * 16);
        CHECK(shapeFloat == std::uint64_t(v.voxelCount()) * 4);
        // The sampled copy: the packed one, or the float one where the ray cast samples it.
        CHECK(b.lightSampled == (lightStored ? lightStored : lightFloatHeld));
        CHECK(b.lightFloat == (lightStored ? lightFloatHeld : 0));
        CHECK(b.shapeSampled == (shapeStored ? shapeStored : shapeFloatHeld));
        CHECK(b.shapeFloat == (shapeStored ? shapeFloatHeld : 0));
        CHECK(plan.peak >= plan.resident);
    }
}

TEST_CASE("released float copies change no image and cost no sweep while the storage stays",
          "[memory]") {
    auto ctx = test::testContext();
    const Volume v = test::blobVolume({18, 15, 12}, {1, 1, 1}, 8);
    const TransferFunction tf = test::rampTf({0.2, 0.4, 1}, {1, 0.6, 0.2}, 0.0, 0.6);
    Renderer kept(ctx, v, tf), released(ctx, v, tf);
    released.setKeepFloatCopies(false);
    RenderParams turned = frameParams(Storage::Half, Storage::Byte, 1.0);
    turned.camera.azimuthDeg += 40;
    RenderParams moved = turned;
    moved.keyLight.direction = {1, -0.5, -1};
    // (params, the light sweeps and g filter passes it costs the released renderer)
    // Float g is the sampled copy on buffers, kept; on images its image is, and the float goes.
    const int floatGFilters = ctx->usesImages() ? 1 : 0;
    const std::vector<std::tuple<RenderParams, int, int>> frames = {
        {frameParams(Storage::Half, Storage::Byte, 1.0), 1, 1},
        {turned, 0, 0},                                           // camera only
        {moved, 1, 0},                                            // a new light
        {frameParams(Storage::Float, Storage::Float, 1.0), 1, 1}, // float copies were released
        {frameParams(Storage::Byte, Storage::Byte, 0.5), 1, floatGFilters}, // new scale
        {frameParams(Storage::Byte, Storage::Byte, 0.5), 0, 0}};            // nothing new
    for (std::size_t i = 0; i < frames.size(); ++i) {
        INFO("frame " << i);
        const auto& [p, sweeps, filters] = frames[i];
        const Image a = kept.render(p);
        const std::uint64_t sweeps0 = ctx->enqueues("light_volume"),
                            filters0 = ctx->enqueues("shape_filter");
        const Image b = released.render(p);
        CHECK(int(ctx->enqueues("light_volume") - sweeps0) == sweeps);
        CHECK(int(ctx->enqueues("shape_filter") - filters0) == filters);
        CHECK(a.rgb == b.rgb);
    }
    const Renderer::VolumeBytes b = released.volumeBytes();
    CHECK(b.lightFloat == 0);
    CHECK(b.shapeFloat == 0);
}
