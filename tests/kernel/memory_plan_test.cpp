// host/memory_plan.h: the plan's volumes against what the Renderer holds after a frame, and the
// Renderer's released float copies (setKeepFloatCopies(false), what a plan that does not fit
// otherwise picks) against the kept ones: the same images, no extra sweeps or filter passes.
#include "common/error.h"
#include "host/memory_plan.h"
#include "host/renderer.h"
#include "reference/reference_renderer.h"
#include "tests/support/cl_fixture.h"
#include "tests/support/test_support.h"
#include "tests/support/volumes.h"

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <optional>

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
        const std::uint64_t shapeStored =
            entryBytes(plan,
                       "g volume (" + std::string(storageName(c.shape)) +
                           (images ? ", image)" : ")"),
                       true) +
            entryBytes(plan, "g volume (" + std::string(storageName(c.shape)) + ", straight", true);
        const glm::ivec3 m = r.lightDims(p);
        CHECK(lightFloat == std::uint64_t(m.x) * m.y * m.z * 16);
        // Released on buffers: the lane filter writes half or 8-bit g with no float copy.
        const bool direct = !images && !c.keepFloat && c.shape != Storage::Float;
        CHECK(shapeFloat == (direct ? 0 : std::uint64_t(v.voxelCount()) * 4));
        if (direct)
            CHECK(entryBytes(plan,
                             "g volume (" + std::string(storageName(c.shape)) +
                                 ", straight from the filter)",
                             true) == b.shapeSampled);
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
    // 8-bit g with the float released: on buffers the lane filter writes it after a pass that
    // finds g's range (shape_filter_range, shape_filter_byte), on images the float is packed.
    const int byteGFilters = ctx->usesImages() ? 1 : 2;
    const auto filterPasses = [&] {
        return ctx->enqueues("shape_filter") + ctx->enqueues("shape_filter_range") +
               ctx->enqueues("shape_filter_byte") + ctx->enqueues("shape_filter_half");
    };
    const std::vector<std::tuple<RenderParams, int, int>> frames = {
        {frameParams(Storage::Half, Storage::Byte, 1.0), 1, byteGFilters},
        {turned, 0, 0},                                           // camera only
        {moved, 1, 0},                                            // a new light
        {frameParams(Storage::Float, Storage::Float, 1.0), 1, 1}, // float copies were released
        {frameParams(Storage::Byte, Storage::Byte, 0.5), 1, floatGFilters}, // new scale
        {frameParams(Storage::Byte, Storage::Byte, 0.5), 0, 0}};            // nothing new
    for (std::size_t i = 0; i < frames.size(); ++i) {
        INFO("frame " << i);
        const auto& [p, sweeps, filters] = frames[i];
        const Image a = kept.render(p);
        const std::uint64_t sweeps0 = ctx->enqueues("light_volume"), filters0 = filterPasses();
        const Image b = released.render(p);
        CHECK(int(ctx->enqueues("light_volume") - sweeps0) == sweeps);
        CHECK(int(filterPasses() - filters0) == filters);
        CHECK(a.rgb == b.rgb);
    }
    const Renderer::VolumeBytes b = released.volumeBytes();
    CHECK(b.lightFloat == 0);
    CHECK(b.shapeFloat == 0);
}

TEST_CASE("the g the lane filter stores itself is the packed float g, byte for byte",
          "[memory][shape]") {
    // Renderer::ensureShape with the float copies released on buffers: shape_filter_lanes with
    // KL_SHAPE_RANGE (the 8-bit window), KL_SHAPE_BYTE and KL_SHAPE_HALF against the float g
    // packed by storage.cl, for float and uint8 data, on a grid that is no multiple of the 16
    // lanes, the 8 rows or the 16 planes per work-item.
    auto ctx = test::testContext();
    if (ctx->usesImages())
        test::skipTest("image sampling: the g image is made from the float g");
    const Volume v = test::blobVolume({37, 21, 19}, {1, 1, 1}, 9);
    RawVolume raw;
    raw.dims = v.dims;
    raw.spacing = v.spacing;
    raw.type = VoxelType::UInt8;
    for (float f : v.f)
        raw.bytes.push_back(std::uint8_t(std::lround(std::clamp(f, 0.0f, 1.0f) * 255.0f)));
    Volume window = v;
    window.windowLo = 0;
    window.windowHi = 255;
    const TransferFunction tf = test::constantTf({1, 0.8, 0.6}, 0.4);
    for (bool typed : {false, true})
        for (Storage storage : {Storage::Byte, Storage::Half}) {
            INFO((typed ? "uint8" : "float") << " data, " << storageName(storage) << " g");
            auto make = [&] {
                return typed ? Renderer(ctx, window, raw, tf) : Renderer(ctx, v, tf);
            };
            Renderer kept = make(), direct = make();
            direct.setKeepFloatCopies(false);
            const std::uint64_t before = ctx->enqueues("shape_filter");
            const std::vector<float> a = kept.storedShapeVolume(storage);
            const std::uint64_t keptFilters = ctx->enqueues("shape_filter") - before;
            const std::vector<float> b = direct.storedShapeVolume(storage);
            CHECK(ctx->enqueues("shape_filter") - before == keptFilters); // no float g made
            CHECK(direct.volumeBytes().shapeFloat == 0);
            REQUIRE(a.size() == b.size());
            std::size_t differ = 0;
            for (std::size_t i = 0; i < a.size(); ++i)
                differ += a[i] != b[i];
            CHECK(differ == 0);
            if (storage == Storage::Byte) {
                CHECK(kept.shapeWindow().lo == direct.shapeWindow().lo);
                CHECK(kept.shapeWindow().hi == direct.shapeWindow().hi);
            }
        }
}

TEST_CASE("--storage auto: a coarser light only with 8-bit g and light, within 4 bytes per "
          "voxel at 1024^3",
          "[memory]") {
    const StorageChoice requested{Storage::Float, Storage::Float, 1.0, true};
    const std::vector<StorageChoice> ladder = storageLadder(requested, true);
    for (const StorageChoice& c : ladder)
        if (c.lightScale != 1.0) {
            CHECK(c.shape == Storage::Byte);
            CHECK(c.light == Storage::Byte);
        }
    CHECK(ladder.back().lightScale == 1.0 / 64.0);
    // The case: 1024^3 uint8, GI+L+O at 512^2, on this 24 GB machine's 20.5 GiB.
    RenderParams p = frameParams(Storage::Float, Storage::Float, 1.0);
    p.width = p.height = 512;
    MemoryDemand d = memoryDemand({1024, 1024, 1024}, false, {p});
    d.dataBytesPerVoxel = 1;
    MemoryBudget budget;
    budget.globalBytes = budget.maxAllocBytes = std::uint64_t(21.5 * (1ull << 30));
    budget.maxAllocBytes = 8ull << 30;
    budget.hostAvailable = std::uint64_t(20.5 * (1ull << 30));
    std::optional<MemoryPlan> chosen;
    for (const StorageChoice& c : ladder)
        if (const MemoryPlan plan = planMemory(d, c); plan.fits(budget)) {
            chosen = plan;
            break;
        }
    REQUIRE(chosen);
    CHECK(chosen->choice.lightScale == 0.5);
    CHECK(chosen->choice.shape == Storage::Byte);
    CHECK(chosen->choice.light == Storage::Byte);
    const std::uint64_t voxelBytes = 1ull << 30;
    CHECK(chosen->peak <= std::uint64_t(3.6 * double(voxelBytes))); // room for the process
    CHECK(chosen->resident <= 3 * voxelBytes);
}

TEST_CASE("the lane ray cast with 64-bit indices is the 32-bit one and the reference",
          "[memory][lanes]") {
    // KL_INDEX64 (kernels/lanes.clh), which the Renderer picks by itself only where the data or
    // the light has 2^31 values or more, forced on a small volume: the same corners and weights
    // with wider indices, so the same image bit for bit, for float and uint8 data, the light and
    // g in every storage, the light in the sweep's layout (scale 1) and x fastest (scale 1/2);
    // and at float storage the reference's image within the agreement bound.
    auto ctx = test::testContext();
    if (ctx->usesImages())
        test::skipTest("image sampling: the lane ray cast is for buffer devices only");
    const Volume v = test::blobVolume({37, 21, 19}, {1, 0.9, 1.2}, 5);
    RawVolume raw;
    raw.dims = v.dims;
    raw.spacing = v.spacing;
    raw.type = VoxelType::UInt8;
    Volume window = v;
    for (float& f : window.f) { // window.f is the uint8 data as the host normalizes it
        raw.bytes.push_back(std::uint8_t(std::lround(std::clamp(f, 0.0f, 1.0f) * 255.0f)));
        f = float(raw.bytes.back()) / 255.0f;
    }
    window.windowLo = 0;
    window.windowHi = 255;
    const TransferFunction tf = test::rampTf({1, 0.7, 0.4}, {0.3, 0.6, 1.0}, 0.0, 0.6);
    int frames = 0;
    for (bool typed : {false, true}) {
        Renderer renderer = typed ? Renderer(ctx, window, raw, tf) : Renderer(ctx, v, tf);
        for (Mode mode : {Mode::GI_L_O, Mode::Local})
            for (double scale : {1.0, 0.5})
                for (Storage storage : allStorages()) {
                    RenderParams p = frameParams(storage, storage, scale);
                    p.mode = mode;
                    p.width = 29;
                    p.height = 13;
                    p.earlyTermination = 0.0;
                    p.keyLight.direction = {0.3, -0.8, -0.4};
                    INFO((typed ? "uint8" : "float") << " data, " << modeName(mode) << ", scale "
                                                     << scale << ", " << storageName(storage));
                    renderer.setIndex64(false);
                    const Image narrow = renderer.render(p);
                    renderer.setIndex64(true);
                    const Image wide = renderer.render(p);
                    REQUIRE(wide.rgb.size() == narrow.rgb.size());
                    std::size_t differ = 0;
                    for (std::size_t i = 0; i < wide.rgb.size(); ++i)
                        differ += wide.rgb[i] != narrow.rgb[i];
                    CHECK(differ == 0);
                    if (storage == Storage::Float && scale == 1.0) {
                        const Image ref =
                            reference::render(typed ? window : v, renderer.transferFunction(), p);
                        double m = 0.0;
                        for (std::size_t i = 0; i < wide.rgb.size(); ++i)
                            m = std::max(m, double(std::abs(wide.rgb[i] - ref.rgb[i])));
                        CHECK(m <= 5e-4); // the image agreement bound (tests/image)
                    }
                    ++frames;
                }
    }
    CHECK(frames == 24);
}

TEST_CASE("the lane ray cast takes 64-bit indices from 2^31 voxels or light floats on",
          "[memory]") {
    const std::uint64_t limit = std::uint64_t(1) << 31;
    CHECK_FALSE(Renderer::needsIndex64(limit - 1, limit - 1));
    CHECK(Renderer::needsIndex64(limit, 0));
    CHECK(Renderer::needsIndex64(0, limit));
    // 1024^3 at light scale 1: 2^30 voxels, 2^32 light floats; at light scale 1/2: 2^29 floats.
    CHECK(Renderer::needsIndex64(std::uint64_t(1) << 30, std::uint64_t(4) << 30));
    CHECK_FALSE(Renderer::needsIndex64(std::uint64_t(1) << 30, std::uint64_t(4) << 27));
    CHECK(Renderer::needsIndex64(std::uint64_t(2048) * 2048 * 2048, 0));
}

TEST_CASE("on CPU devices the file's bytes are free again after their upload", "[memory]") {
    // 1024^3 uint8 with 8-bit g, 8-bit light at scale 1/2 (plan peak 3.51 GiB) where the host has
    // 3 GiB available while the file's 1 GiB is held: it fits only with that 1 GiB counted as
    // free after the upload; an upload larger than the available memory is a clear error; a GPU
    // (no host bound) is left alone.
    RenderParams p = frameParams(Storage::Byte, Storage::Byte, 0.5);
    p.width = p.height = 512;
    MemoryDemand d = memoryDemand({1024, 1024, 1024}, false, {p});
    d.dataBytesPerVoxel = 1;
    const MemoryPlan plan = planMemory(d, {Storage::Byte, Storage::Byte, 0.5, false});
    const std::uint64_t file = 1ull << 30;
    MemoryBudget budget;
    budget.globalBytes = 64ull << 30;
    budget.maxAllocBytes = 8ull << 30;
    budget.hostAvailable = 3ull << 30;
    REQUIRE(plan.peak > *budget.hostAvailable);
    REQUIRE(plan.peak <= *budget.hostAvailable + file);
    CHECK_FALSE(plan.fits(budget));
    creditUploadedFile(budget, file, "big.nhdr");
    CHECK(*budget.hostAvailable == (3ull << 30) + file);
    CHECK(plan.fits(budget));
    budget.limit = 3ull << 30; // a user's cap is a cap on everything held, the file's room too
    CHECK_FALSE(plan.fits(budget));

    MemoryBudget small;
    small.globalBytes = 64ull << 30;
    small.hostAvailable = file - 1;
    try {
        creditUploadedFile(small, file, "big.nhdr");
        FAIL("an upload larger than the available memory was accepted");
    } catch (const InputError& e) {
        const std::string what = e.what();
        CHECK(what.find("big.nhdr") != std::string::npos);
        CHECK(what.find("1.00 GiB") != std::string::npos);
    }
    CHECK(*small.hostAvailable == file - 1);

    MemoryBudget gpu;
    gpu.globalBytes = 16ull << 30;
    creditUploadedFile(gpu, file, "big.nhdr");
    CHECK_FALSE(gpu.hostAvailable);
    CHECK(gpu.usable() == 16ull << 30);
}

TEST_CASE("the memory plan names the data copy the scale-1 light sweeps read", "[memory]") {
    // docs/model.md "Layout of the light volume": a sweep reads its slices with rows along u, the
    // data itself for u = x, else a copy with u fastest. A single x-sweep and an xz blend read
    // the y-fastest copy, an xy blend the z-fastest one (the blend turns u to the third axis), a
    // z-sweep the data itself.
    const glm::ivec3 dims{32, 24, 20};
    auto copies = [&](glm::dvec3 direction) {
        RenderParams p;
        p.mode = Mode::GI_L_O;
        p.keyLight.direction = direction;
        return sliceCopyAxes(dims, {1, 1, 1}, glm::dmat3(1.0), {p});
    };
    CHECK(copies({-1, 0, 0}) == 2);
    CHECK(copies({-1, 0, -0.9}) == 2);
    CHECK(copies({-1, -0.9, 0}) == 4);
    CHECK(copies({0, 0, -1}) == 0);
    // An oblique orientation turns the world light into the box's frame first: world +z is the
    // box's x here.
    const glm::dmat3 zToX(glm::dvec3(0, 0, 1), glm::dvec3(0, 1, 0), glm::dvec3(-1, 0, 0));
    RenderParams p;
    p.mode = Mode::GI_L_O;
    p.keyLight.direction = {0, 0, -1};
    CHECK(sliceCopyAxes(dims, {1, 1, 1}, zToX, {p}) == 2);
    p.mode = Mode::Local; // no light volume, no copy
    CHECK(sliceCopyAxes(dims, {1, 1, 1}, glm::dmat3(1.0), {p}) == 0);

    MemoryDemand d = memoryDemand(dims, false, {RenderParams{}});
    const StorageChoice c{Storage::Float, Storage::Float, 1.0, true};
    auto copyEntry = [&](int sliceCopies) {
        d.sliceCopies = sliceCopies;
        for (const auto& e : planMemory(d, c).entries)
            if (e.what.find("data volume, ") == 0)
                return e;
        return MemoryPlan::Entry{};
    };
    CHECK(copyEntry(2).what.find("y-fastest copy") != std::string::npos);
    CHECK(copyEntry(4).what.find("z-fastest copy") != std::string::npos);
    CHECK(copyEntry(6).what.find("y- then z-fastest") != std::string::npos);
    CHECK(copyEntry(-1).what.find("y- or z-fastest") != std::string::npos);
    // The room is the same whichever copy it is.
    CHECK(copyEntry(0).bytes == copyEntry(2).bytes);
    CHECK(copyEntry(4).bytes == std::uint64_t(dims.x) * dims.y * dims.z * 4);
}
