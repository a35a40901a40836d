// The viewer's interaction level of detail (issue 5): the preview (half the image size, twice the
// step, upscaled bilinearly as the display does) against the full-quality frame, on the built-in
// scene and on a shared dataset. Prints PSNR / SSIM and the frame times; checks a loose floor so
// that a broken preview (wrong camera, wrong step correction) fails.
#include "common/scene.h"
#include "common/transfer_function.h"
#include "common/volume_io.h"
#include "compare/image_diff.h"
#include "host/renderer.h"
#include "tests/support/cl_fixture.h"
#include "tests/support/test_support.h"
#include "viewer/view_controls.h"

#include <catch2/catch.hpp>
#include <chrono>
#include <cstdio>

using namespace keylight;

namespace {

double msOf(Renderer& r, const RenderParams& p, Image& out) {
    const auto t0 = std::chrono::steady_clock::now();
    out = r.render(p);
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

DiffMetrics measure(const char* name, const Volume& volume, const TransferFunction& tf,
                    const RenderParams& full) {
    Renderer renderer(test::testContext(), volume, tf);
    Image warm, fullImage, previewImage;
    renderer.render(full); // builds kernels, g and light volumes
    renderer.render(viewer::previewParams(full));
    const double fullMs = msOf(renderer, full, fullImage);
    const double previewMs = msOf(renderer, viewer::previewParams(full), previewImage);
    const Image shown = viewer::upscale(previewImage, full.width, full.height);
    const DiffMetrics m = compareImages(fullImage, shown);
    std::printf("LOD %-8s %s %dx%d step %.2f: preview %.1f ms vs full %.1f ms (%.1fx); "
                "PSNR %.2f dB, SSIM %.4f, max abs %.3f, mean abs %.4f, %.1f%% of pixels > 1/255\n",
                name, modeName(full.mode), full.width, full.height, full.stepScale, previewMs,
                fullMs, fullMs / previewMs, m.psnr, m.ssim, m.maxAbs, m.meanAbs,
                100.0 * m.overThreshold);
    return m;
}

} // namespace

TEST_CASE("the preview stays close to the full frame", "[lod]") {
    RenderParams p; // 512x512, GI+L+O, the viewer's defaults
    const Volume scene = makeBuiltinScene(160);
    const DiffMetrics s = measure("scene", scene, builtinTransferFunction("scene"), p);
    CHECK(s.psnr > 25.0);
    CHECK(s.ssim > 0.85);
}

TEST_CASE("the preview stays close to the full frame on bonsai", "[lod-bonsai]") {
    const auto bonsai = test::datasetPath("bonsai_zfp8");
    if (!bonsai)
        test::skipTest("dataset bonsai_zfp8 not found under ../shared/datasets (set "
                       "KEYLIGHT_DATASETS)");
    RenderParams b; // 512x512, GI+L+O, the viewer's defaults
    b.camera.up = UpAxis::PosY;
    b.camera.azimuthDeg = 20;
    b.camera.elevationDeg = 15;
    b.camera.distance = 3.2;
    b.keyLight.direction = {1, -1, -1};
    const DiffMetrics d =
        measure("bonsai", normalize(readVolume(*bonsai)), builtinTransferFunction("bonsai"), b);
    CHECK(d.psnr > 20.0);
    CHECK(d.ssim > 0.7);
}
