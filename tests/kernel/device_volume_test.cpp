// host/device_volume.h: a device volume's stored copy is made from its float copy once per float
// copy and storage, its float copy goes where it is not sampled and not kept, its bytes are what
// it holds, and its read-back follows its layout.
#include "common/storage.h"
#include "host/cl_error.h"
#include "host/device_volume.h"
#include "host/light_volume.h"
#include "tests/support/cl_fixture.h"
#include "tests/support/test_support.h"

#include <catch2/catch.hpp>
#include <cmath>

using namespace keylight;

namespace {

const glm::ivec3 kDims{3, 2, 2};
constexpr std::size_t kCells = 12;

// Cell values that tell cells and channels apart: 100 x + 10 y + z + channel / 4.
float cellValue(glm::ivec3 p, int c) {
    return float(100 * p.x + 10 * p.y + p.z) + 0.25f * float(c);
}

// Writes cellValue into the light's float copy in layout `strides`.
void writeLight(ClContext& ctx, DeviceVolume& light, glm::ivec3 strides, float offset = 0.0f) {
    std::vector<cl_float4> cells(kCells);
    for (int z = 0; z < kDims.z; ++z)
        for (int y = 0; y < kDims.y; ++y)
            for (int x = 0; x < kDims.x; ++x)
                for (int c = 0; c < 4; ++c)
                    cells[std::size_t(x * strides.x + y * strides.y + z * strides.z)].s[c] =
                        cellValue({x, y, z}, c) + offset;
    withClErrors("writing a test light volume", [&] {
        ctx.queue().enqueueWriteBuffer(light.floatBuffer(), CL_TRUE, 0,
                                       cells.size() * sizeof(cl_float4), cells.data());
    });
    light.computed(strides);
}

// r, g, b of every cell, x fastest, as readFloat and readStored give them.
std::vector<float> expectedLight(float offset = 0.0f) {
    std::vector<float> values;
    for (int z = 0; z < kDims.z; ++z)
        for (int y = 0; y < kDims.y; ++y)
            for (int x = 0; x < kDims.x; ++x)
                for (int c = 0; c < 3; ++c)
                    values.push_back(cellValue({x, y, z}, c) + offset);
    return values;
}

void requireFormat(ClContext& ctx, Storage storage, bool rgba) {
    if (ctx.usesImages() && !imageFormatWorks(ctx, storageImageFormat(storage, rgba)))
        test::skipTest("device " + ctx.info().deviceName + " cannot sample " +
                       storageName(storage) + " images of this kind");
}

} // namespace

TEST_CASE("a stored copy is made once per float copy and storage", "[volume]") {
    auto ctx = test::testContext();
    requireFormat(*ctx, Storage::Half, true);
    DeviceAllocator memory(*ctx);
    DeviceVolume light(memory, DeviceVolume::Kind::Light, "the test light");
    light.allocateFloat(kDims);
    writeLight(*ctx, light, xFastestStrides(kDims));
    ctx->resetStats();
    CHECK_FALSE(light.isStored(Storage::Half));
    light.store(Storage::Half, true);
    light.store(Storage::Half, true);
    CHECK(ctx->enqueues("light_pack_half") == 1);
    CHECK(light.isStored(Storage::Half));
    CHECK(light.readStored() == expectedLight()); // exact in half

    // New float values (another sweep): the stored copy is stale and made again.
    writeLight(*ctx, light, xFastestStrides(kDims), 0.5f);
    CHECK_FALSE(light.isStored(Storage::Half));
    light.store(Storage::Half, true);
    CHECK(ctx->enqueues("light_pack_half") == 2);
    CHECK(light.readStored() == expectedLight(0.5f));

    // Another storage and back: each change packs again, from the same float copy.
    light.store(Storage::Float, true);
    light.store(Storage::Half, true);
    CHECK(ctx->enqueues("light_pack_half") == 3);
    CHECK(light.version() == 2);
}

TEST_CASE("the float copy goes once stored unless kept or sampled itself", "[volume]") {
    auto ctx = test::testContext();
    requireFormat(*ctx, Storage::Half, true);
    const bool images = ctx->usesImages();
    DeviceAllocator memory(*ctx);
    {
        DeviceVolume light(memory, DeviceVolume::Kind::Light, "the test light");
        light.allocateFloat(kDims);
        writeLight(*ctx, light, xFastestStrides(kDims));
        light.store(Storage::Half, true);
        CHECK(light.hasFloat());
        light.store(Storage::Float, false);
        // On buffers the float copy is what the ray cast samples; on images the image is.
        CHECK(light.hasFloat() == !images);
        CHECK(light.readStored() == expectedLight());
    }
    DeviceVolume light(memory, DeviceVolume::Kind::Light, "the test light");
    light.allocateFloat(kDims);
    writeLight(*ctx, light, xFastestStrides(kDims));
    light.store(Storage::Half, false);
    CHECK_FALSE(light.hasFloat());
    CHECK(light.bytes().working == 0);
    CHECK(light.readStored() == expectedLight()); // the stored copy stays
    CHECK(light.isStored(Storage::Half));
    CHECK_THROWS_AS(light.store(Storage::Byte, false), Error); // nothing to pack from
}

TEST_CASE("a device volume's bytes are its stored copy and the float copy kept", "[volume]") {
    auto ctx = test::testContext();
    requireFormat(*ctx, Storage::Byte, false);
    requireFormat(*ctx, Storage::Half, true);
    const bool images = ctx->usesImages();
    DeviceAllocator memory(*ctx);
    DeviceVolume g(memory, DeviceVolume::Kind::Shape, "the test g", kDims);
    CHECK(g.bytes().sampled == 0); // nothing stored yet
    CHECK(g.bytes().working == 0);
    const cl::Buffer& buffer = g.allocateFloat(kDims);
    const std::vector<float> values(kCells, 0.5f);
    ctx->queue().enqueueWriteBuffer(buffer, CL_TRUE, 0, kCells * sizeof(float), values.data());
    g.setWindow({0.0f, 1.0f});
    g.store(Storage::Byte, true);
    CHECK(g.bytes().sampled == kCells * 1);
    CHECK(g.bytes().working == kCells * 4);
    g.store(Storage::Float, true);
    CHECK(g.bytes().sampled == kCells * 4);
    CHECK(g.bytes().working == (images ? kCells * 4 : 0)); // on buffers the float copy is sampled

    DeviceVolume light(memory, DeviceVolume::Kind::Light, "the test light");
    light.allocateFloat(kDims);
    writeLight(*ctx, light, xFastestStrides(kDims));
    light.store(Storage::Half, true);
    CHECK(light.bytes().sampled == kCells * 8);
    CHECK(light.bytes().working == kCells * 16);
}

TEST_CASE("a device volume reads back x fastest whatever its layout", "[volume]") {
    auto ctx = test::testContext();
    requireFormat(*ctx, Storage::Byte, true);
    DeviceAllocator memory(*ctx);
    DeviceVolume light(memory, DeviceVolume::Kind::Light, "the test light");
    light.allocateFloat(kDims);
    // Images hold the light x fastest (the Renderer's sweeps follow their layout on buffers only).
    const glm::ivec3 layout =
        ctx->usesImages() ? xFastestStrides(kDims) : glm::ivec3{kDims.z * kDims.y, kDims.z, 1};
    writeLight(*ctx, light, layout);
    CHECK(light.strides() == layout);
    CHECK(light.readFloat() == expectedLight());
    light.store(Storage::Float, true);
    CHECK(light.readStored() == expectedLight());
    light.setIntensity({1000.0, 1000.0, 1000.0});
    light.store(Storage::Byte, true);
    const std::vector<float> stored = light.readStored(), want = expectedLight();
    REQUIRE(stored.size() == want.size());
    for (std::size_t i = 0; i < want.size(); ++i) {
        INFO("value " << i);
        CHECK(std::abs(stored[i] - want[i]) <= lightByteBound(1000.0));
    }
}
