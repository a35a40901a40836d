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
    for (VoxelType t : kVoxelTypes)
        CHECK(parseVoxelType(voxelTypeName(t)) == t);
    CHECK(voxelTypeList() == "int8, uint8, int16, uint16, int32, uint32, float32, float64");
    CHECK(voxelSize(VoxelType::Int8) == 1);
    CHECK(voxelSize(VoxelType::Int32) == 4);
    CHECK(voxelSize(VoxelType::UInt32) == 4);
    CHECK(voxelSize(VoxelType::Float64) == 8);
    CHECK(voxelSize(VoxelType::UInt8) == 1);
    CHECK(voxelSize(VoxelType::UInt16) == 2);
    CHECK(voxelSize(VoxelType::Int16) == 2);
    CHECK(voxelSize(VoxelType::Float32) == 4);
    CHECK_FALSE(parseVoxelType("double"));
    CHECK_FALSE(parseVoxelType("int64"));
    CHECK_FALSE(parseVoxelType(""));
}

TEST_CASE("RawVolume::value reads every type", "[volume]") {
    CHECK(volumeOf<std::int16_t>(VoxelType::Int16, {-5, 7}, {2, 1, 1}).value(0) == -5.0);
    CHECK(volumeOf<std::uint16_t>(VoxelType::UInt16, {65535, 7}, {2, 1, 1}).value(0) == 65535.0);
    CHECK(volumeOf<float>(VoxelType::Float32, {0.25f, 7}, {2, 1, 1}).value(0) == 0.25);
    CHECK(volumeOf<std::uint8_t>(VoxelType::UInt8, {200, 7}, {2, 1, 1}).value(0) == 200.0);
    CHECK(volumeOf<std::int8_t>(VoxelType::Int8, {-128, 7}, {2, 1, 1}).value(0) == -128.0);
    CHECK(volumeOf<std::int32_t>(VoxelType::Int32, {-2147483647 - 1, 7}, {2, 1, 1}).value(0) ==
          -2147483648.0);
    CHECK(volumeOf<std::uint32_t>(VoxelType::UInt32, {4294967295u, 7}, {2, 1, 1}).value(0) ==
          4294967295.0);
    CHECK(volumeOf<double>(VoxelType::Float64, {1e300, 7}, {2, 1, 1}).value(0) == 1e300);
}

TEST_CASE("normalize the wide types: their min..max, computed in double, stored as float",
          "[volume][M2]") {
    // int32 label map with large ids: the window is the data's min..max, exactly.
    const auto i32 = volumeOf<std::int32_t>(
        VoxelType::Int32, {-2147483647 - 1, 0, 2147483647, 1073741824}, {2, 2, 1});
    const Volume a = normalize(i32);
    CHECK(a.windowLo == -2147483648.0);
    CHECK(a.windowHi == 2147483647.0);
    CHECK(a.windowFromData);
    CHECK(a.f[0] == 0.0f);
    CHECK(a.f[2] == 1.0f);
    CHECK(a.f[1] == float(2147483648.0 / 4294967295.0));
    CHECK(a.f[3] == float(3221225472.0 / 4294967295.0));

    // uint32 near the top of its range: 24 bits of the window survive in float, so values one
    // apart in a 2^32-wide window round together (the stated precision), but an 8-bit step shows.
    const auto u32 = volumeOf<std::uint32_t>(
        VoxelType::UInt32, {0u, 4294967295u, 4000000000u, 4000000001u, 4000000256u, 7u}, {3, 2, 1});
    const Volume b = normalize(u32);
    CHECK(b.windowHi == 4294967295.0);
    CHECK(b.f[2] == b.f[3]);
    CHECK(b.f[4] > b.f[2]);
    CHECK(std::fabs(double(b.f[2]) - 4000000000.0 / 4294967295.0) < 6e-8);

    // int8: negative values.
    const Volume c =
        normalize(volumeOf<std::int8_t>(VoxelType::Int8, {-128, 127, 0, -1}, {4, 1, 1}));
    CHECK(c.windowLo == -128.0);
    CHECK(c.windowHi == 127.0);
    CHECK(c.f[2] == float(128.0 / 255.0));

    // float64 beyond float's range, and a window as wide as double allows (hi - lo overflows).
    const Volume d =
        normalize(volumeOf<double>(VoxelType::Float64, {-1e300, 1e300, 0.0, 5e299}, {4, 1, 1}));
    CHECK(d.f[0] == 0.0f);
    CHECK(d.f[1] == 1.0f);
    CHECK(d.f[2] == 0.5f);
    CHECK(d.f[3] == 0.75f);
    const double big = std::numeric_limits<double>::max();
    const Volume e = normalize(volumeOf<double>(VoxelType::Float64, {-big, big, 0.0}, {3, 1, 1}));
    CHECK(e.f[0] == 0.0f);
    CHECK(e.f[1] == 1.0f);
    CHECK(e.f[2] == 0.5f);
}

TEST_CASE("a float64 NaN or infinite voxel is an input error naming it", "[volume][M2]") {
    std::vector<double> values(24, 1.5);
    values[13] = std::numeric_limits<double>::quiet_NaN();
    requireInputError(
        [&] {
            normalize(volumeOf<double>(VoxelType::Float64, values, {3, 4, 2}));
        },
        {"memory_test.nrrd", "NaN", "x 1, y 0, z 1"});
    values[13] = std::numeric_limits<double>::infinity();
    requireInputError(
        [&] {
            normalize(volumeOf<double>(VoxelType::Float64, values, {3, 4, 2}));
        },
        {"memory_test.nrrd", "infinite"});
}

TEST_CASE("uint8 masks and label maps get their min..max, not /255", "[volume][M2][window]") {
    // A 0/1 mask: with /255 it would be f in {0, 1/255}, blank under any ordinary transfer
    // function.
    std::vector<std::uint8_t> mask(64, 0);
    for (std::size_t i = 20; i < 40; ++i)
        mask[i] = 1;
    const Volume m = normalize(volumeOf(VoxelType::UInt8, mask, {4, 4, 4}));
    CHECK(m.windowLo == 0.0);
    CHECK(m.windowHi == 1.0);
    CHECK(m.windowFromData);
    CHECK(m.f[0] == 0.0f);
    CHECK(m.f[25] == 1.0f);

    // Labels 3, 7, 200: at most kFewValues distinct values -> 3..200.
    std::vector<std::uint8_t> labels(64, 3);
    labels[5] = 7;
    labels[6] = 200;
    const Volume l = normalize(volumeOf(VoxelType::UInt8, labels, {4, 4, 4}));
    CHECK(l.windowLo == 3.0);
    CHECK(l.windowHi == 200.0);
    CHECK(l.f[5] == float(4.0 / 197.0));

    // kFewValues distinct values still count as few; one more is an image: /255.
    std::vector<std::uint8_t> few(64, 10);
    for (int i = 0; i < kFewValues; ++i)
        few[std::size_t(i)] = std::uint8_t(10 + i);
    CHECK(normalize(volumeOf(VoxelType::UInt8, few, {4, 4, 4})).windowLo == 10.0);
    few[std::size_t(kFewValues)] = 250;
    const Volume img = normalize(volumeOf(VoxelType::UInt8, few, {4, 4, 4}));
    CHECK(img.windowLo == 0.0);
    CHECK(img.windowHi == 255.0);
    CHECK_FALSE(img.windowFromData);

    // A constant uint8 volume keeps /255 (one value is not a mask), and --window still wins.
    const Volume k =
        normalize(volumeOf(VoxelType::UInt8, std::vector<std::uint8_t>(8, 9), {2, 2, 2}));
    CHECK(k.windowHi == 255.0);
    CHECK(k.f[0] == float(9.0 / 255.0));
    const Volume w = normalize(volumeOf(VoxelType::UInt8, mask, {4, 4, 4}), glm::dvec2(0.0, 255.0));
    CHECK(w.f[25] == float(1.0 / 255.0));
    CHECK_FALSE(w.windowFromData);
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

TEST_CASE("decimated keeps every stride-th voxel and the box", "[volume]") {
    std::vector<float> f(5 * 4 * 3);
    for (std::size_t i = 0; i < f.size(); ++i)
        f[i] = float(i);
    Volume full = makeVolume({5, 4, 3}, {1.0, 2.0, 0.5}, f, "ramp");
    full.windowLo = 3.0;
    full.windowHi = 9.0;
    const Volume v = decimated(full, 2);
    CHECK(v.dims == glm::ivec3(3, 2, 2));
    CHECK(v.spacing == glm::dvec3(2.0, 4.0, 1.0));
    CHECK(v.windowLo == 3.0);
    CHECK(v.windowHi == 9.0);
    CHECK(v.name == "ramp /2");
    REQUIRE(v.f.size() == 12);
    for (int z = 0; z < 2; ++z)
        for (int y = 0; y < 2; ++y)
            for (int x = 0; x < 3; ++x)
                CHECK(v.at(x, y, z) == full.at(2 * x, 2 * y, 2 * z));
    CHECK(decimated(full, 1).f == full.f);
    CHECK_THROWS(decimated(full, 0));
}
