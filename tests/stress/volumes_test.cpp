// Extreme volumes (issue 6): empty, constant, a single opaque voxel, checkerboard, white noise,
// one-voxel slabs, 1x1x1 and 2x2x2, odd sizes, 1:1:10 spacing, full-range integers and floats
// with huge and tiny ranges through keylight::normalize. Every mode is rendered with both
// renderers and both light propagations are compared.
#include "tests/stress/stress.h"
#include "tests/support/volumes.h"

#include <cfloat>
#include <cstring>
#include <random>

using namespace keylight;

namespace {

template <typename T> RawVolume rawFrom(glm::ivec3 dims, VoxelType type, std::vector<T> values) {
    RawVolume r;
    r.dims = dims;
    r.type = type;
    r.spacing = {1, 1, 1};
    r.bytes.resize(values.size() * sizeof(T));
    std::memcpy(r.bytes.data(), values.data(), r.bytes.size());
    r.source = "stress raw";
    return r;
}

/// Every mode, both renderers; light volumes for both propagations.
void stressVolume(const Volume& v, const TransferFunction& tf, test::Worst& worst,
                  RenderParams p = test::smallParams()) {
    Renderer renderer(test::testContext(), v, tf);
    test::applyTestVariant(renderer);
    for (Mode mode : allModes()) {
        p.mode = mode;
        const std::string where = test::describe(v) + " " + tf.name + " " + modeName(mode);
        if (mode == Mode::GI || mode == Mode::RDRS10)
            test::checkLight(renderer, v, p, worst, where);
        test::checkRender(renderer, v, p, worst, where);
    }
}

std::vector<float> uniform(std::size_t n, std::uint32_t seed, float lo, float hi) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> d(lo, hi);
    std::vector<float> out(n);
    for (auto& x : out)
        x = d(rng);
    return out;
}

void checkNormalized(const Volume& v) {
    float lo = 1, hi = 0;
    for (float f : v.f) {
        REQUIRE(std::isfinite(f));
        lo = std::min(lo, f);
        hi = std::max(hi, f);
    }
    CHECK(lo >= 0.0f);
    CHECK(hi <= 1.0f);
}

} // namespace

TEST_CASE("extreme volumes agree with the reference in every mode", "[volumes]") {
    test::Worst worst("volumes");
    const TransferFunction ramp = test::rampTf({1, 0.7, 0.4}, {0.3, 0.6, 1.0}, 0.0, 0.8);
    const TransferFunction fog = test::rampTf({0.9, 0.9, 0.9}, {1, 0.2, 0.1}, 0.2, 0.9);
    auto vol = [](const std::string& name, glm::ivec3 d, glm::dvec3 s,
                  std::function<float(int, int, int)> f) {
        Volume v = test::volumeFrom(d, s, f);
        v.name = name;
        return v;
    };
    const glm::dvec3 iso(1, 1, 1);
    std::vector<Volume> volumes = {
        vol("empty", {9, 8, 7}, iso, [](int, int, int) { return 0.f; }),
        vol("constant 1", {9, 8, 7}, iso, [](int, int, int) { return 1.f; }),
        vol("single opaque voxel", {9, 9, 9}, iso,
            [](int x, int y, int z) { return x == 4 && y == 4 && z == 4 ? 1.f : 0.f; }),
        vol("corner voxel", {6, 6, 6}, iso,
            [](int x, int y, int z) { return x + y + z == 0 ? 1.f : 0.f; }),
        vol("checkerboard", {8, 8, 8}, iso,
            [](int x, int y, int z) { return float((x + y + z) % 2); }),
        test::randomVolume({11, 9, 7}, iso, 21),
        vol("slab x", {9, 9, 9}, iso, [](int x, int, int) { return x == 4 ? 1.f : 0.f; }),
        vol("slab y", {9, 9, 9}, iso, [](int, int y, int) { return y == 0 ? 1.f : 0.f; }),
        vol("slab z", {9, 9, 9}, iso, [](int, int, int z) { return z == 8 ? 1.f : 0.f; }),
        vol("1x1x1", {1, 1, 1}, iso, [](int, int, int) { return 0.7f; }),
        vol("1x1x1 opaque", {1, 1, 1}, iso, [](int, int, int) { return 1.f; }),
        vol("1x5x1 line", {1, 5, 1}, iso, [](int, int y, int) { return 0.2f * y; }),
        test::randomVolume({2, 2, 2}, iso, 22),
        test::randomVolume({13, 7, 5}, iso, 23),
        test::blobVolume({13, 7, 5}, {0.7, 1.3, 2.1}, 24),
        test::blobVolume({8, 8, 4}, {1, 1, 10}, 25),
        test::blobVolume({4, 8, 8}, {10, 1, 1}, 26),
        test::randomVolume({6, 7, 5}, {1, 10, 1}, 27),
    };
    volumes[5].name = "white noise";
    volumes[12].name = "2x2x2 noise";
    volumes[13].name = "13x7x5 noise";
    volumes[14].name = "13x7x5 blobs anisotropic";
    volumes[15].name = "spacing 1:1:10";
    volumes[16].name = "spacing 10:1:1";
    volumes[17].name = "noise spacing 1:10:1";
    for (const auto& v : volumes)
        for (const auto* tf : {&ramp, &fog})
            stressVolume(v, *tf, worst);

    SECTION("constant 0 under a transfer function that is opaque at 0") {
        const Volume v = vol("constant 0", {7, 7, 7}, iso, [](int, int, int) { return 0.f; });
        stressVolume(v, fog, worst);
    }
}

TEST_CASE("an empty volume shows the background and passes I", "[volumes]") {
    test::Worst worst("empty volume");
    const Volume v = test::volumeFrom({7, 6, 5}, {1, 2, 0.5}, [](int, int, int) { return 0.f; });
    const TransferFunction tf = test::rampTf({1, 0, 0}, {0, 0, 1}, 0.0, 1.0);
    Renderer renderer(test::testContext(), v, tf);
    test::applyTestVariant(renderer);
    for (Mode mode : allModes()) {
        RenderParams p = test::smallParams();
        p.mode = mode;
        p.background = {0.25, 0.5, 1.0};
        const Image img = renderer.render(p);
        double off = 0;
        for (std::size_t i = 0; i < img.rgb.size(); ++i)
            off = std::max(off, std::abs(img.rgb[i] - p.background[int(i % 3)]));
        INFO(modeName(mode));
        CHECK(off <= 1e-7);
        test::checkRender(renderer, v, p, worst, std::string("empty ") + modeName(mode));
    }
}

TEST_CASE("normalize: full-range integers and floats with huge and tiny ranges", "[volumes]") {
    test::Worst worst("normalized volumes");
    const glm::ivec3 d(7, 6, 5);
    const std::size_t n = std::size_t(d.x) * d.y * d.z;
    const TransferFunction tf = test::rampTf({1, 0.7, 0.4}, {0.3, 0.6, 1.0}, 0.0, 0.8);
    std::vector<std::pair<std::string, RawVolume>> raws;
    {
        std::vector<std::uint16_t> u(n);
        for (std::size_t i = 0; i < n; ++i)
            u[i] = std::uint16_t((i * 2654435761u) & 0xffff);
        u[0] = 0;
        u[n - 1] = 65535;
        raws.push_back({"uint16 full range", rawFrom(d, VoxelType::UInt16, u)});
        raws.push_back({"uint16 constant 65535",
                        rawFrom(d, VoxelType::UInt16, std::vector<std::uint16_t>(n, 65535))});
        std::vector<std::int16_t> s(n);
        for (std::size_t i = 0; i < n; ++i)
            s[i] = std::int16_t(int((i * 40503u) & 0xffff) - 32768);
        s[0] = -32768;
        s[1] = 32767;
        raws.push_back({"int16 full range", rawFrom(d, VoxelType::Int16, s)});
    }
    for (float scale : {1e30f, 1e-30f, FLT_MAX, 1e-38f, FLT_TRUE_MIN}) {
        std::vector<float> f = uniform(n, 31, -1.0f, 1.0f);
        for (auto& x : f)
            x *= scale;
        std::ostringstream name;
        name << "float32 range +-" << scale;
        raws.push_back({name.str(), rawFrom(d, VoxelType::Float32, f)});
    }
    {
        std::vector<float> f = uniform(n, 32, 0.0f, 1.0f);
        for (auto& x : f)
            x = 1e30f + x * 1e23f; // a tiny range far from zero
        raws.push_back({"float32 1e30 + [0, 1e23)", rawFrom(d, VoxelType::Float32, f)});
        raws.push_back({"float32 -FLT_MAX and FLT_MAX only",
                        rawFrom(d, VoxelType::Float32, std::vector<float>(n, -FLT_MAX))});
        float big = FLT_MAX;
        std::memcpy(raws.back().second.bytes.data() + 4 * (n / 2), &big, 4);
    }
    for (auto& [name, raw] : raws) {
        INFO(name);
        raw.source = name;
        Volume v = normalize(raw);
        v.name = name;
        checkNormalized(v);
        stressVolume(v, tf, worst);
    }
}
