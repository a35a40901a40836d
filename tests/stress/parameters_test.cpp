// Extreme transfer functions and render parameters (issue 6): all transparent, all opaque (alpha
// exactly 1), a spike one table entry wide, colours at 0 and 1; steps from 1/64 to 4, c from -1
// to 2, softness and chroma at 0 and 1, light scales down to a 2x2x2 (and 1x1x1) light volume,
// images of 1x1 and 4096x64, cameras at the poles and inside the volume.
#include "tests/stress/stress.h"
#include "tests/support/volumes.h"

using namespace keylight;

namespace {

void allModes(Renderer& r, const Volume& v, RenderParams p, test::Worst& worst,
              const std::string& where, int threads = 1) {
    for (Mode mode : keylight::allModes()) {
        p.mode = mode;
        const std::string w = where + " " + modeName(mode);
        if (mode == Mode::GI || mode == Mode::RDRS10)
            test::checkLight(r, v, p, worst, w);
        test::checkRender(r, v, p, worst, w, threads);
    }
}

TransferFunction spikeTf(int entry) {
    const double h = 1.0 / (kTransferTableSize - 1), x = entry * h;
    TransferFunction tf;
    tf.name = "spike at entry " + std::to_string(entry);
    tf.domain = TfDomain::Normalized;
    tf.colors = {{0.0, {1, 0, 0}}, {1.0, {0, 0, 1}}};
    tf.opacity = {{x - h, 0.0}, {x, 1.0}, {x + h, 0.0}};
    return tf;
}

} // namespace

TEST_CASE("extreme transfer functions", "[tf]") {
    test::Worst worst("transfer functions");
    const Volume v = test::blobVolume({10, 9, 8}, {1, 1, 1}, 41);
    // A ramp along x hits every table entry, so a one-entry spike is sampled somewhere.
    const Volume rampX =
        test::volumeFrom({32, 6, 5}, {1, 1, 1}, [](int x, int, int) { return float(x) / 31.0f; });
    std::vector<std::pair<const Volume*, TransferFunction>> cases = {
        {&v, test::constantTf({0.5, 0.5, 0.5}, 0.0)},
        {&v, test::constantTf({0.8, 0.6, 0.4}, 1.0)},
        {&rampX, test::constantTf({0.8, 0.6, 0.4}, 1.0)},
        {&v, test::constantTf({0, 0, 0}, 0.7)},
        {&v, test::constantTf({1, 1, 1}, 0.7)},
        {&v, test::rampTf({0, 0, 0}, {1, 1, 1}, 0.0, 1.0)},
        {&v, test::rampTf({1, 0, 0}, {0, 1, 0}, 1.0, 0.0)},
        {&rampX, spikeTf(512)},
        {&rampX, spikeTf(1)},
        {&rampX, spikeTf(1022)},
    };
    cases[0].second.name = "all transparent";
    cases[1].second.name = "all opaque";
    cases[2].second.name = "all opaque";
    cases[3].second.name = "black";
    cases[4].second.name = "white";
    cases[5].second.name = "black to white, alpha 0 to 1";
    cases[6].second.name = "red to green, alpha 1 to 0";
    // A step: two points at the same x.
    TransferFunction step;
    step.name = "step at 0.5";
    step.domain = TfDomain::Normalized;
    step.colors = {{0.0, {0, 1, 1}}, {0.5, {0, 1, 1}}, {0.5, {1, 0, 1}}, {1.0, {1, 0, 1}}};
    step.opacity = {{0.0, 0.0}, {0.5, 0.0}, {0.5, 1.0}, {1.0, 1.0}};
    cases.push_back({&rampX, step});
    for (const auto& [vol, tf] : cases) {
        Renderer r(test::testContext(), *vol, tf);
        test::applyTestVariant(r);
        for (double chroma : {0.0, 1.0}) {
            RenderParams p = test::smallParams();
            p.light.chroma = chroma;
            allModes(r, *vol, p, worst,
                     tf.name + " on " + vol->name + " chroma " + std::to_string(chroma));
        }
    }
    SECTION("all transparent: the image is the background, the light is I") {
        Renderer r(test::testContext(), v, test::constantTf({0.5, 0.5, 0.5}, 0.0));
        test::applyTestVariant(r);
        RenderParams p = test::smallParams();
        p.background = {0.1, 0.2, 0.3};
        for (Mode mode : keylight::allModes()) {
            p.mode = mode;
            const Image img = r.render(p);
            double off = 0;
            for (std::size_t i = 0; i < img.rgb.size(); ++i)
                off = std::max(off, std::abs(img.rgb[i] - p.background[int(i % 3)]));
            CHECK(off <= 1e-7);
            for (const auto& l : r.lightVolume(p))
                CHECK(std::abs(l.x - 1.0f) + std::abs(l.y - 1.0f) + std::abs(l.z - 1.0f) <= 1e-6);
        }
    }
}

TEST_CASE("extreme render parameters", "[params]") {
    test::Worst worst("parameters");
    const Volume v = test::blobVolume({10, 9, 8}, {1, 1.2, 0.8}, 42);
    const TransferFunction tf = test::rampTf({1, 0.7, 0.4}, {0.3, 0.6, 1.0}, 0.0, 0.8);
    Renderer r(test::testContext(), v, tf);
    test::applyTestVariant(r);

    for (double step : {1.0 / 64, 1.0 / 16, 0.25, 0.5, 1.0, 2.0, 4.0}) {
        RenderParams p = test::smallParams();
        p.stepScale = step;
        allModes(r, v, p, worst, "step " + std::to_string(step));
    }
    for (double c : {-1.0, -0.5, 0.0, 0.3, 1.0, 2.0})
        for (Mode mode : {Mode::GI_O, Mode::GI_L_O}) {
            RenderParams p = test::smallParams();
            p.c = c;
            p.mode = mode;
            test::checkRender(r, v, p, worst, "c " + std::to_string(c) + " " + modeName(mode));
        }
    for (double softness : {0.0, 1.0})
        for (double chroma : {0.0, 1.0})
            for (double beta : {0.0, 1.0}) {
                RenderParams p = test::smallParams();
                p.light.softness = softness;
                p.light.chroma = chroma;
                p.light.rdrsBeta = beta;
                allModes(r, v, p, worst,
                         "softness " + std::to_string(softness) + " chroma " +
                             std::to_string(chroma) + " beta " + std::to_string(beta));
            }
    for (double phaseG : {-0.9, 0.9}) {
        RenderParams p = test::smallParams();
        p.phaseG = phaseG;
        allModes(r, v, p, worst, "phase g " + std::to_string(phaseG));
    }
    {
        RenderParams p = test::smallParams();
        p.keyLight.intensity = {0, 0, 0};
        allModes(r, v, p, worst, "key light intensity 0");
        p.keyLight.intensity = {1000, 0.001, 1};
        allModes(r, v, p, worst, "key light intensity 1000,0.001,1");
    }
    {
        RenderParams p = test::smallParams();
        p.fill = {0, 0, 0, 0, std::nullopt};
        allModes(r, v, p, worst, "fill ka kd ks shininess 0");
        p.fill = {0, 1, 1, 10000, glm::dvec3(0.0)}; // fill light at the volume centre
        allModes(r, v, p, worst, "fill at the centre, shininess 10000");
        // Shininess 0 with a specular weight: max(N.h, 0)^0 = 1 everywhere, also where N.h <= 0
        // (pow(0, 0) = 1), so the specular term is k_s whatever the normal.
        p.fill = {0.1, 0.3, 0.8, 0, std::nullopt};
        allModes(r, v, p, worst, "fill shininess 0 with k_s 0.8");
    }
    for (double et : {1e-3, 0.5, 1.0}) {
        RenderParams p = test::smallParams();
        p.earlyTermination = et;
        allModes(r, v, p, worst, "early termination " + std::to_string(et));
    }
    {
        RenderParams p = test::smallParams();
        p.background = {0, 0, 0};
        allModes(r, v, p, worst, "black background");
        p.background = {1000, 0, 1};
        allModes(r, v, p, worst, "background 1000,0,1");
    }
}

TEST_CASE("light volumes down to 2x2x2 and 1x1x1", "[params]") {
    test::Worst worst("light scales");
    const Volume v = test::blobVolume({8, 8, 8}, {1, 1, 1}, 43);
    const TransferFunction tf = test::rampTf({1, 0.7, 0.4}, {0.3, 0.6, 1.0}, 0.0, 0.9);
    Renderer r(test::testContext(), v, tf);
    test::applyTestVariant(r);
    for (double scale : {1.0, 0.5, 0.25, 1.0 / 8, 1.0 / 64}) {
        RenderParams p = test::smallParams();
        p.light.scale = scale;
        const glm::ivec3 m = r.lightDims(p);
        CHECK(m == lightGridDims(v.dims, scale));
        if (scale == 0.25)
            CHECK(m == glm::ivec3(2));
        if (scale == 1.0 / 64)
            CHECK(m == glm::ivec3(1));
        for (const glm::dvec3 dir :
             {glm::dvec3(1, 0, 0), glm::dvec3(-1, 1, 1), glm::dvec3(0.2, -0.3, 0.9)}) {
            p.keyLight.direction = dir;
            allModes(r, v, p, worst, "light scale " + std::to_string(scale));
        }
    }
}

TEST_CASE("images of 1x1 and 4096x64, extreme cameras", "[params]") {
    test::Worst worst("image sizes and cameras");
    const Volume v = test::blobVolume({8, 7, 6}, {1, 1, 1}, 44);
    const TransferFunction tf = test::rampTf({1, 0.7, 0.4}, {0.3, 0.6, 1.0}, 0.0, 0.8);
    Renderer r(test::testContext(), v, tf);
    test::applyTestVariant(r);
    for (const glm::ivec2 size :
         {glm::ivec2(1, 1), glm::ivec2(1, 7), glm::ivec2(4096, 64), glm::ivec2(64, 4096)})
        for (bool ortho : {false, true}) {
            RenderParams p = test::smallParams(size.x, size.y);
            p.camera.orthographic = ortho;
            p.mode = Mode::GI_L_O;
            test::checkRender(r, v, p, worst,
                              "size " + std::to_string(size.x) + "x" + std::to_string(size.y) +
                                  (ortho ? " ortho" : " persp"),
                              0);
        }
    for (UpAxis up :
         {UpAxis::PosX, UpAxis::NegX, UpAxis::PosY, UpAxis::NegY, UpAxis::PosZ, UpAxis::NegZ})
        for (double el : {-90.0, 0.0, 90.0})
            for (bool ortho : {false, true}) {
                RenderParams p = test::smallParams();
                p.camera.up = up;
                p.camera.elevationDeg = el;
                p.camera.orthographic = ortho;
                allModes(r, v, p, worst,
                         std::string("up ") + upAxisName(up) + " elevation " + std::to_string(el) +
                             (ortho ? " ortho" : " persp"));
            }
    for (double dist : {1e-3, 0.3, 1.0, 1e6})
        for (double fov : {0.1, 30.0, 179.0}) {
            RenderParams p = test::smallParams();
            p.camera.distance = dist;
            p.camera.fovDeg = fov;
            p.camera.azimuthDeg = 123;
            allModes(r, v, p, worst,
                     "camera distance " + std::to_string(dist) + " fov " + std::to_string(fov));
        }
}
