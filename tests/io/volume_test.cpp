// normalize() (M2) for every voxel type, default and explicit windows, constant volumes and
// non-finite voxels; the small voxel-type helpers.
#include "common/volume.h"
#include "tests/io/io_test_util.h"

#include <cmath>
#include <limits>

using namespace keylight;
using namespace keylight::test;

namespace {

template <typename T>
RawVolume volumeOf(VoxelType type, const std::vector<T>& values, glm::ivec3 dims) {
    RawVolume v;
    v.dims = dims;
    v.type = type;
    v.source = "memory_test.nrrd";
    v.bytes.resize(values.size() * sizeof(T));
    for (std::size_t i = 0; i < values.size(); ++i)
        store<T>(v.bytes, i, values[i]);
    return v;
}

} // namespace

TEST_CASE("voxel type names and sizes", "[volume]") {
    for (VoxelType t : {VoxelType::UInt8, VoxelType::UInt16, VoxelType::Int16, VoxelType::Float32})
        CHECK(parseVoxelType(voxelTypeName(t)) == t);
    CHECK(voxelSize(VoxelType::UInt8) == 1);
    CHECK(voxelSize(VoxelType::UInt16) == 2);
    CHECK(voxelSize(VoxelType::Int16) == 2);
    CHECK(voxelSize(VoxelType::Float32) == 4);
    CHECK_FALSE(parseVoxelType("double"));
    CHECK_FALSE(parseVoxelType(""));
}

TEST_CASE("RawVolume::value reads every type", "[volume]") {
    CHECK(volumeOf<std::int16_t>(VoxelType::Int16, {-5, 7}, {2, 1, 1}).value(0) == -5.0);
    CHECK(volumeOf<std::uint16_t>(VoxelType::UInt16, {65535, 7}, {2, 1, 1}).value(0) == 65535.0);
    CHECK(volumeOf<float>(VoxelType::Float32, {0.25f, 7}, {2, 1, 1}).value(0) == 0.25);
    CHECK(volumeOf<std::uint8_t>(VoxelType::UInt8, {200, 7}, {2, 1, 1}).value(0) == 200.0);
}

TEST_CASE("normalize uint8 divides by 255", "[volume][M2]") {
    std::vector<std::uint8_t> values(256);
    for (int i = 0; i < 256; ++i)
        values[std::size_t(i)] = std::uint8_t(i);
    const auto raw = volumeOf(VoxelType::UInt8, values, {16, 4, 4});
    const Volume v = normalize(raw);
    CHECK(v.windowLo == 0.0);
    CHECK(v.windowHi == 255.0);
    for (int i = 0; i < 256; ++i)
        CHECK(v.f[std::size_t(i)] == float(double(i) / 255.0));
    CHECK(v.name == "memory_test.nrrd");

    // An explicit window applies to uint8 too (a user's --window must not be silently dropped).
    const Volume w = normalize(raw, glm::dvec2(100.0, 200.0));
    CHECK(w.f[50] == 0.0f);
    CHECK(w.f[150] == 0.5f);
    CHECK(w.f[250] == 1.0f);
}

TEST_CASE("normalize uint16 uses the data's min and max by default", "[volume][M2]") {
    const auto raw =
        volumeOf<std::uint16_t>(VoxelType::UInt16, {100, 4929, 2514, 1307, 100, 300}, {3, 2, 1});
    const Volume v = normalize(raw);
    CHECK(v.windowLo == 100.0);
    CHECK(v.windowHi == 4929.0);
    CHECK(v.f[0] == 0.0f);
    CHECK(v.f[1] == 1.0f);
    CHECK(v.f[2] == Approx((2514.0 - 100.0) / 4829.0).epsilon(1e-7));
    CHECK(v.f[2] == float((2514.0 - 100.0) / 4829.0));

    // A 12-bit CT in 16 bits: a window set by the user clamps both ends.
    const Volume w = normalize(raw, glm::dvec2(300.0, 1307.0));
    CHECK(w.windowLo == 300.0);
    CHECK(w.windowHi == 1307.0);
    CHECK(w.f[0] == 0.0f);
    CHECK(w.f[1] == 1.0f);
    CHECK(w.f[3] == 1.0f);
    CHECK(w.f[5] == 0.0f);
    CHECK(w.f[2] == 1.0f);
}

TEST_CASE("normalize int16 handles negative values", "[volume][M2]") {
    const auto raw = volumeOf<std::int16_t>(VoxelType::Int16, {-1000, 3000, 1000, 0}, {2, 2, 1});
    const Volume v = normalize(raw);
    CHECK(v.windowLo == -1000.0);
    CHECK(v.windowHi == 3000.0);
    CHECK(v.f[0] == 0.0f);
    CHECK(v.f[1] == 1.0f);
    CHECK(v.f[2] == 0.5f);
    CHECK(v.f[3] == 0.25f);
    const Volume w = normalize(raw, glm::dvec2(-200.0, 200.0));
    CHECK(w.f[0] == 0.0f);
    CHECK(w.f[3] == 0.5f);
    CHECK(w.f[1] == 1.0f);
}

TEST_CASE("normalize float32", "[volume][M2]") {
    const auto raw = volumeOf<float>(VoxelType::Float32, {-2.5f, 7.5f, 0.0f, 5.0f}, {4, 1, 1});
    const Volume v = normalize(raw);
    CHECK(v.windowLo == -2.5);
    CHECK(v.windowHi == 7.5);
    CHECK(v.f[0] == 0.0f);
    CHECK(v.f[1] == 1.0f);
    CHECK(v.f[2] == 0.25f);
    CHECK(v.f[3] == 0.75f);
    const Volume w = normalize(raw, glm::dvec2(0.0, 1.0));
    CHECK(w.f[0] == 0.0f);
    CHECK(w.f[3] == 1.0f);
}

TEST_CASE("normalize maps a constant volume to f = 0 without dividing by zero", "[volume][M2]") {
    const auto u16 = volumeOf<std::uint16_t>(VoxelType::UInt16, {7, 7, 7, 7}, {2, 2, 1});
    const Volume v = normalize(u16);
    for (float f : v.f)
        CHECK(f == 0.0f);
    CHECK(v.windowLo == 7.0);
    CHECK(v.windowHi > v.windowLo); // stays a usable window for the transfer function
    const auto f32 = volumeOf<float>(VoxelType::Float32, {-3.0f, -3.0f}, {2, 1, 1});
    const Volume w = normalize(f32);
    CHECK(w.f[0] == 0.0f);
    CHECK(w.f[1] == 0.0f);
    CHECK(std::isfinite(w.windowHi));
}

TEST_CASE("normalize rejects an empty window", "[volume][M2][bad-input]") {
    const auto raw = volumeOf<std::uint16_t>(VoxelType::UInt16, {1, 2}, {2, 1, 1});
    requireInputError([&] { normalize(raw, glm::dvec2(5.0, 5.0)); },
                      {"memory_test.nrrd", "window"});
    requireInputError([&] { normalize(raw, glm::dvec2(9.0, 5.0)); },
                      {"memory_test.nrrd", "window"});
}

TEST_CASE("normalize names the first NaN or infinite voxel", "[volume][M2][bad-input]") {
    std::vector<float> values(3 * 4 * 2, 1.0f);
    // x 1, y 2, z 1 -> index (1*4 + 2)*3 + 1 = 19; a later bad voxel must not be the one named.
    values[19] = std::numeric_limits<float>::quiet_NaN();
    values[22] = std::numeric_limits<float>::infinity();
    const auto raw = volumeOf<float>(VoxelType::Float32, values, {3, 4, 2});
    requireInputError([&] { normalize(raw); }, {"memory_test.nrrd", "NaN", "x 1, y 2, z 1"});

    values[19] = 1.0f;
    const auto inf = volumeOf<float>(VoxelType::Float32, values, {3, 4, 2});
    requireInputError([&] { normalize(inf); }, {"memory_test.nrrd", "infinite", "x 1, y 3, z 1"});
}

TEST_CASE("makeVolume keeps what it is given", "[volume]") {
    const Volume v = makeVolume({2, 1, 1}, {1.0, 2.0, 3.0}, {0.25f, 0.75f}, "pair");
    CHECK(v.dims == glm::ivec3(2, 1, 1));
    CHECK(v.referenceStep() == 1.0);
    CHECK(v.at(1, 0, 0) == 0.75f);
    CHECK(v.name == "pair");
    CHECK_THROWS_AS(makeVolume({2, 2, 1}, {1.0, 1.0, 1.0}, {0.0f}, "short"), Error);
}
