// The data on the device in its file's type (host/device_data.h, kernels/data.clh): uint8, uint16
// and int16 uploaded as stored and normalized by the kernels give the images, g and light of the
// host-normalized float data within float rounding, in the one-ray / one-cell kernels and the lane
// kernels, at light scale 1 (the sweep's slice path) and 0.5 (its trilinear path), with 1 or 2
// bytes per voxel on the device.
#include "common/scene.h"
#include "common/volume_io.h"
#include "host/memory_plan.h"
#include "host/renderer.h"
#include "tests/support/cl_fixture.h"
#include "tests/support/test_support.h"
#include "tests/support/volumes.h"

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>

using namespace keylight;

namespace {

// Every k-th voxel of raw along each axis (a small copy of a shared dataset).
RawVolume subsample(const RawVolume& raw, int k) {
    RawVolume out = raw;
    out.dims = (raw.dims + k - 1) / k;
    const std::size_t vs = voxelSize(raw.type);
    out.bytes.assign(out.voxelCount() * vs, 0);
    std::size_t o = 0;
    for (int z = 0; z < raw.dims.z; z += k)
        for (int y = 0; y < raw.dims.y; y += k)
            for (int x = 0; x < raw.dims.x; x += k, o += vs)
                std::memcpy(&out.bytes[o],
                            &raw.bytes[((std::size_t(z) * raw.dims.y + y) * raw.dims.x + x) * vs],
                            vs);
    out.spacing = raw.spacing * double(k);
    return out;
}

// The built-in scene quantized to `type` (uint8: v = round(255 f); 16-bit: a 12-bit range offset
// by `base`, so the window comes from the data).
RawVolume quantizedScene(VoxelType type, int base) {
    const Volume scene = makeBuiltinScene(40);
    RawVolume raw;
    raw.dims = scene.dims;
    raw.spacing = scene.spacing;
    raw.type = type;
    raw.source = "scene";
    raw.bytes.resize(scene.voxelCount() * voxelSize(type));
    for (std::size_t i = 0; i < scene.voxelCount(); ++i) {
        if (type == VoxelType::UInt8) {
            raw.bytes[i] = std::uint8_t(std::lround(255.0 * scene.f[i]));
        } else {
            const std::int32_t v = base + std::int32_t(std::lround(4095.0 * scene.f[i]));
            const std::uint16_t u = std::uint16_t(v); // int16: two's complement
            std::memcpy(&raw.bytes[i * 2], &u, 2);
        }
    }
    return raw;
}

double maxDiff(const std::vector<float>& a, const std::vector<float>& b) {
    REQUIRE(a.size() == b.size());
    double d = 0.0;
    for (std::size_t i = 0; i < a.size(); ++i)
        d = std::max(d, double(std::fabs(a[i] - b[i])));
    return d;
}

// bothForms: the one-ray / one-cell kernels too (each new window is a kernel build: kept few).
// someEmpty: the transfer function leaves some bricks empty (the scene).
void checkTypedAgrees(const RawVolume& raw, const std::string& what, bool bothForms,
                      bool someEmpty) {
    INFO(what << " (" << voxelTypeName(raw.type) << ", " << raw.dims.x << "x" << raw.dims.y << "x"
              << raw.dims.z << ")");
    auto ctx = test::testContext();
    const Volume f = normalize(raw);
    const Volume window = normalizedWindow(raw);
    REQUIRE(window.f.empty());
    // Transparent below f = 0.2, so that some bricks are empty (skipped).
    TransferFunction tf = test::rampTf({1, 0.9, 0.7}, {0.9, 0.5, 0.3}, 0.0, 0.6);
    tf.opacity = {{0.0, 0.0}, {0.2, 0.0}, {1.0, 0.6}};
    const std::uint64_t u0 = ctx->uploadBytes();
    Renderer floats(ctx, f, tf);
    const std::uint64_t u1 = ctx->uploadBytes();
    Renderer typed(ctx, window, raw, tf);
    const std::uint64_t u2 = ctx->uploadBytes();
    REQUIRE_FALSE(floats.dataFormat().typed());
    if (ctx->usesImages()) { // images hold float f: the typed constructor falls back to it
        CHECK_FALSE(typed.dataFormat().typed());
    } else {
        CHECK(typed.dataFormat().typed());
        CHECK(typed.dataFormat().bytesPerVoxel() == voxelSize(raw.type));
        // The same uploads but the data's, which is its stored bytes instead of 4 per voxel.
        CHECK((u1 - u0) - (u2 - u1) == raw.voxelCount() * (4 - voxelSize(raw.type)));
    }
    // The brick grid from the stored values (host/device_data.cpp) classifies as the float one.
    CHECK(typed.occupancy().visible == floats.occupancy().visible);
    if (someEmpty)
        CHECK(std::count(floats.occupancy().visible.begin(), floats.occupancy().visible.end(), 0) >
              0);
    // g over the whole grid: 28 f - 27 sums of f, so f's rounding (a few ulps) grows ~60x.
    CHECK(maxDiff(floats.shapeVolume(), typed.shapeVolume()) < 1e-5);
    for (const bool lanes : {true, false}) {
        if (!lanes && !bothForms)
            continue;
        floats.setLaneRaycast(lanes);
        floats.setLaneSweep(lanes);
        typed.setLaneRaycast(lanes);
        typed.setLaneSweep(lanes);
        for (const double scale : {1.0, 0.5}) {
            RenderParams p;
            p.width = 40;
            p.height = 32;
            p.mode = Mode::GI_L_O;
            p.light.scale = scale;
            p.keyLight.direction = {0.8, 0.3, -0.5}; // sweeps along x: the transposed copy
            const Image a = floats.render(p), b = typed.render(p);
            INFO("lanes " << lanes << ", light scale " << scale);
            double sum = 0.0;
            for (float v : a.rgb)
                sum += v;
            CHECK(sum > 1.0); // something is drawn
            CHECK(maxDiff(a.rgb, b.rgb) < 1e-4);
        }
    }
}

RawVolume dataset(const std::string& name, int k) {
    const auto path = test::datasetPath(name);
    if (!path)
        test::skipTest("dataset " + name + " not found under ../shared/datasets");
    return subsample(readVolume(*path), k);
}

} // namespace

TEST_CASE("typed data on the device agrees with float data: built-in scene", "[data]") {
    checkTypedAgrees(quantizedScene(VoxelType::UInt8, 0), "scene as uint8", true, true);
    checkTypedAgrees(quantizedScene(VoxelType::Int16, -1000), "scene as int16", false, true);
}

TEST_CASE("typed data on the device agrees with float data: datasets", "[data][datasets]") {
    // bucky's window is uint8's default [0, 255]: the scene case's kernels.
    checkTypedAgrees(dataset("bucky", 1), "bucky", true, false);
    checkTypedAgrees(dataset("walnut_ct", 2), "walnut_ct", false, false);
}

TEST_CASE("the kernels' decode is the host's M2 window within rounding", "[data]") {
    // uint8 under the default window: v / 255; uint16 under a window with clamping.
    const auto u8 = typedDataFormat(VoxelType::UInt8, 0.0, 255.0, false);
    REQUIRE(u8);
    for (int v = 0; v < 256; ++v)
        CHECK(std::fabs(u8->decode(float(v)) - float(v / 255.0)) <= 1.2e-7);
    const auto u16 = typedDataFormat(VoxelType::UInt16, 100.0, 4195.0, false);
    REQUIRE(u16);
    CHECK(u16->decode(0.0f) == 0.0f);
    CHECK(u16->decode(65535.0f) == 1.0f);
    CHECK(std::fabs(u16->decode(2000.0f) - float(1900.0 / 4095.0)) <= 2.5e-7);
    CHECK_FALSE(typedDataFormat(VoxelType::Float32, 0.0, 1.0, false));
    CHECK_FALSE(typedDataFormat(VoxelType::UInt8, 0.0, 255.0, true)); // images: float f
    CHECK(u8->options().find("-DKL_DATA_UINT8") == 0);
}

TEST_CASE("the memory plan counts the data in its stored type", "[data]") {
    RenderParams p;
    p.mode = Mode::GI_L_O;
    MemoryDemand d = memoryDemand({64, 32, 16}, false, {p});
    const StorageChoice c{Storage::Float, Storage::Float, 1.0, true};
    const MemoryPlan asFloat = planMemory(d, c);
    d.dataBytesPerVoxel = 1;
    const MemoryPlan asBytes = planMemory(d, c);
    // The data and its y-fastest copy (light scale 1 on buffers) shrink from 4 bytes to 1.
    CHECK(asFloat.peak - asBytes.peak == 2u * 64 * 32 * 16 * 3);
    bool named = false;
    for (const auto& e : asBytes.entries)
        if (e.what.find("data volume (1 byte per voxel") == 0) {
            named = true;
            CHECK(e.bytes == 64u * 32 * 16);
        }
    CHECK(named);
}
