// The g volume and the light volume from OpenCL against the reference (issue 3 bounds:
// g <= 1e-5, light <= 1e-4).
#include "host/renderer.h"
#include "reference/reference_renderer.h"
#include "tests/image/agreement.h"
#include "tests/support/cl_fixture.h"
#include "tests/support/volumes.h"

#include <catch2/catch.hpp>

using namespace keylight;

TEST_CASE("g volume matches the reference on random and real volumes", "[shape-agreement]") {
    std::vector<Volume> volumes = {test::randomVolume({17, 13, 11}, {1, 1, 1}, 1),
                                   test::randomVolume({8, 9, 10}, {0.5, 1, 2}, 2)};
    if (test::datasetPath("bucky"))
        volumes.push_back(test::loadDataset("bucky"));
    for (const auto& v : volumes) {
        Renderer renderer(test::testContext(), v, test::constantTf({1, 1, 1}, 0.5));
        test::applyTestVariant(renderer);
        const auto g = renderer.shapeVolume();
        const auto ref = reference::shapeVolume(v);
        INFO(v.name);
        CHECK(test::maxAbsDiff(g, ref) <= 1e-5);
    }
}

namespace {

void checkLight(const Volume& v, const TransferFunction& tf, const RenderParams& p, double bound) {
    Renderer renderer(test::testContext(), v, tf);
    test::applyTestVariant(renderer);
    const auto L = renderer.lightVolume(p);
    const auto ref = reference::lightVolume(v, renderer.transferFunction(), p.keyLight, p.light,
                                            cuesOf(p.mode).rdrs10 ? Propagation::RDRS10
                                                                  : Propagation::Scattering);
    REQUIRE(ref.L.size() == L.size());
    double m = 0.0;
    for (std::size_t i = 0; i < L.size(); ++i)
        for (int ch = 0; ch < 3; ++ch)
            m = std::max(m, std::abs(double(L[i][ch]) - ref.L[i][ch]));
    INFO(v.name << " " << modeName(p.mode) << " direction " << p.keyLight.direction.x << ","
                << p.keyLight.direction.y << "," << p.keyLight.direction.z << " scale "
                << p.light.scale << " softness " << p.light.softness << " axis blend "
                << p.light.axisBlend);
    CHECK(m <= bound);
}

} // namespace

TEST_CASE("light volume matches the reference", "[light-agreement]") {
    const std::vector<glm::dvec3> directions = {
        {1, 0, 0},        {0, -1, 0},        {0, 0, 1}, // axis-aligned
        {0.3, -0.5, 0.8}, {-0.7, 0.2, -0.4},            // oblique
        {1, 1, 0},        {0, -1, 1},                   // exactly 45 degrees between two axes
        {0.8, 0.7, 0.1},  {-1, 0.9, 0.85}};             // blending two and three axes
    const TransferFunction tf = test::rampTf({1, 0.7, 0.4}, {0.3, 0.6, 1.0}, 0.0, 0.5);
    std::vector<Volume> volumes = {test::blobVolume({20, 18, 16}, {1, 1, 1}, 4),
                                   test::blobVolume({16, 20, 10}, {1, 0.8, 2.5}, 5)};
    for (const auto& v : volumes)
        for (const auto& dir : directions)
            for (double scale : {1.0, 0.5})
                for (Mode mode : {Mode::GI, Mode::RDRS10})
                    for (bool blend : {true, false}) {
                        RenderParams p;
                        p.mode = mode;
                        p.keyLight.direction = dir;
                        p.light.scale = scale;
                        p.light.axisBlend = blend;
                        checkLight(v, tf, p, 1e-4);
                    }
    SECTION("hard and half-soft light, no chroma, coloured intensity") {
        RenderParams p;
        p.keyLight.direction = {0.2, 0.9, -0.3};
        p.keyLight.intensity = {1.0, 0.8, 0.5};
        p.light.chroma = 0.0;
        for (double softness : {0.0, 0.5}) {
            p.light.softness = softness;
            checkLight(volumes[1], tf, p, 1e-4);
        }
    }
}
