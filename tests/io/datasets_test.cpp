// The shared datasets' headers read as their .nhdr says (a separate ctest entry, so a machine
// without ../shared/datasets shows it as skipped rather than passed).
#include "common/volume_io.h"
#include "tests/support/test_support.h"

#include <catch2/catch.hpp>

using namespace keylight;
using namespace keylight::test;

namespace {

std::filesystem::path requireDataset(const std::string& name) {
    const auto path = datasetPath(name);
    if (!path)
        skipTest("dataset " + name + " not found under ../shared/datasets (or $KEYLIGHT_DATASETS)");
    return *path;
}

} // namespace

TEST_CASE("bonsai_zfp8 header", "[io][datasets]") {
    const RawVolume v = readVolume(requireDataset("bonsai_zfp8"));
    CHECK(v.dims == glm::ivec3(256, 256, 256));
    CHECK(v.type == VoxelType::UInt8);
    CHECK(v.spacing == glm::dvec3(1.0, 1.0, 1.0));
    CHECK(v.bytes.size() == std::size_t(256) * 256 * 256);
    const Volume f = normalize(v);
    CHECK(f.windowLo == 0.0);
    CHECK(f.windowHi == 255.0);
}

TEST_CASE("backpack_half_zfp8 header", "[io][datasets]") {
    const RawVolume v = readVolume(requireDataset("backpack_half_zfp8"));
    CHECK(v.dims == glm::ivec3(256, 256, 187));
    CHECK(v.type == VoxelType::UInt16);
    CHECK(v.spacing == glm::dvec3(1.9532, 1.9532, 2.5));
    CHECK(v.bytes.size() == std::size_t(256) * 256 * 187 * 2);
    // The "backpack" preset is placed for this default window (data min..max).
    const Volume f = normalize(v);
    CHECK(f.windowLo == 0.0);
    CHECK(f.windowHi == 4929.0);
}
