// Images from OpenCL against the reference renderer at identical parameters (METHOD.md E1):
// every mode, on the built-in scene and on shared datasets, PSNR >= 60 dB on the float images
// and a stated max abs bound.
#include "common/scene.h"
#include "compare/image_diff.h"
#include "host/renderer.h"
#include "reference/reference_renderer.h"
#include "tests/image/agreement.h"
#include "tests/support/cl_fixture.h"

#include <catch2/catch.hpp>
#include <cstdio>
#include <cstdlib>

using namespace keylight;

namespace {

// Float rounding of sample positions moves samples by ~1e-6 voxels; across a steep transfer
// function edge that changes a pixel by far less than this. Measured values are printed.
constexpr double kMinPsnr = 60.0;
constexpr double kMaxAbs = 5e-4;
// Pre-integrated (M24 as extended in docs/model.md): the OpenCL renderer reads a 1024^2 segment
// table, the reference integrates directly. The table's error per segment at that resolution,
// measured against the direct integral (preintegration_test at step 1: max |d(alpha c)| 1.0e-3
// on the scene's transfer function, 1.2e-4 on the CT presets, |d(alpha s_c)| 1.5e-4), reaches a
// pixel through the few segments of a ray that cross a steep edge of the transfer function: up
// to four such segments on top of kMaxAbs.
constexpr double kPreintegratedMaxAbs = kMaxAbs + 4 * 1.0e-3;

// raw: the OpenCL renderer gets the data as stored (its type on the device where it reads it so,
// host/device_data.h) with v's window, as keylight render does; the reference gets v.
void compareModes(const Volume& v, const TransferFunction& tf, RenderParams p,
                  const RawVolume* raw = nullptr, const std::vector<Mode>& modes = allModes()) {
    Renderer renderer =
        raw ? Renderer(test::testContext(), v, *raw, tf) : Renderer(test::testContext(), v, tf);
    test::applyTestVariant(renderer);
    p.earlyTermination = 0.0; // the reference never terminates early (M21)
    const std::string pre = p.integration == Integration::Riemann
                                ? ""
                                : std::string(" ") + integrationName(p.integration);
    for (Mode mode : modes) {
        p.mode = mode;
        const Image gpu = renderer.render(p);
        const Image ref = reference::render(v, renderer.transferFunction(), p);
        const DiffMetrics m = compareImages(gpu, ref);
        std::printf("%-24s %-7s %s%s [%s] psnr %7.2f dB  max abs %.3g  mean abs %.3g\n",
                    v.name.c_str(), modeName(mode), p.camera.orthographic ? "ortho" : "persp",
                    pre.c_str(), test::testVariant().name().c_str(), m.psnr, m.maxAbs, m.meanAbs);
        INFO(v.name << " " << modeName(mode) << pre << ": psnr " << m.psnr << " max abs "
                    << m.maxAbs);
        CHECK(m.psnr >= kMinPsnr);
        CHECK(m.maxAbs <= (pre.empty() ? kMaxAbs : kPreintegratedMaxAbs));
    }
}

std::string presetFor(const std::string& dataset) {
    if (dataset.find("bonsai") != std::string::npos)
        return "bonsai";
    if (dataset.find("teapot") != std::string::npos)
        return "teapot";
    if (dataset.find("head") != std::string::npos)
        return "ct-skin";
    if (dataset.find("walnut") != std::string::npos)
        return "ct-bone";
    return "grey";
}

} // namespace

TEST_CASE("built-in scene: every mode agrees with the reference", "[scene-agreement]") {
    const Volume scene = makeBuiltinScene(64);
    RenderParams p;
    p.width = 96;
    p.height = 80;
    p.keyLight.direction = {-0.6, -0.3, -0.75};
    compareModes(scene, builtinTransferFunction("scene"), p);
    RenderParams pre = p;
    pre.stepScale = 1.0;
    for (Integration i : {Integration::Preintegrated, Integration::Split}) {
        pre.integration = i;
        compareModes(scene, builtinTransferFunction("scene"), pre, nullptr,
                     {Mode::GI_L_O, Mode::Local});
    }
    p.camera.orthographic = true;
    p.camera.azimuthDeg = 200;
    p.camera.elevationDeg = 35;
    p.light.scale = 1.0;
    p.c = 0.1;
    p.phaseG = 0.3;
    compareModes(scene, builtinTransferFunction("scene"), p);
}

TEST_CASE("shared dataset: every mode agrees with the reference", "[dataset-agreement]") {
    const char* name = std::getenv("KEYLIGHT_TEST_DATASET");
    REQUIRE(name != nullptr);
    const std::string dataset = name;
    // Decimate the large ones so the double-precision reference stays within seconds.
    const Volume probe = test::loadDataset(dataset, 1);
    const int largest = std::max(probe.dims.x, std::max(probe.dims.y, probe.dims.z));
    const int stride = largest > 128 ? 4 : 1;
    const Volume v = stride == 1 ? probe : test::loadDataset(dataset, stride);
    RenderParams p;
    p.width = 96;
    p.height = 96;
    p.keyLight.direction = {-0.5, -0.4, -0.77};
    if (dataset.find("bonsai") != std::string::npos)
        p.camera.up = UpAxis::PosY;
    const RawVolume raw = test::loadRawDataset(dataset, stride);
    compareModes(v, builtinTransferFunction(presetFor(dataset)), p, &raw);
    // Pre-integrated (M24) and split at step 1: the full mode, and LOCAL (no light volume).
    p.stepScale = 1.0;
    for (Integration i : {Integration::Preintegrated, Integration::Split}) {
        p.integration = i;
        compareModes(v, builtinTransferFunction(presetFor(dataset)), p, &raw,
                     {Mode::GI_L_O, Mode::Local});
    }
}
