// Split segments (docs/model.md "Split segments") where the data reaches the box faces: a ray's
// first segment runs from the box entry and its last takes on the tail to the box exit, and the
// OpenCL renderer agrees with the reference there. The closed forms of split (a constant medium
// over exactly the box's length, the ends through a ramp, the cues at the centroid) are in
// preintegration_test.cpp beside pre-integration's.
#include "host/renderer.h"
#include "reference/reference_renderer.h"
#include "tests/support/cl_fixture.h"
#include "tests/support/volumes.h"

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>

using namespace keylight;

namespace {

// PSNR (peak 1) and max abs over the rgb of two images of one size.
struct Diff {
    double psnr = 0, maxAbs = 0;
};
Diff diff(const Image& a, const Image& b) {
    double sum = 0, m = 0;
    for (std::size_t i = 0; i < a.rgb.size(); ++i) {
        const double d = double(a.rgb[i]) - double(b.rgb[i]);
        sum += d * d;
        m = std::max(m, std::abs(d));
    }
    const double mse = sum / double(a.rgb.size());
    return {mse > 0 ? 10.0 * std::log10(1.0 / mse) : 999.0, m};
}

} // namespace

TEST_CASE("split agrees with the reference where the data reaches the box faces", "[split]") {
    // A random volume (data on every face) in every cue at step 1 and 2, perspective: every ray
    // has the box's ends (the entry half and the tail). Bounds as the pre-integrated image
    // agreement (tests/image/image_agreement_test.cpp): the 1024^2 table's error through a few
    // segments of a ray.
    const Volume v = test::randomVolume({20, 17, 23}, {1.0, 1.2, 0.9}, 5);
    const TransferFunction tf = builtinTransferFunction("ct-bone");
    Renderer renderer(test::testContext(), v, tf);
    test::applyTestVariant(renderer);
    for (double step : {1.0, 2.0})
        for (Mode mode : {Mode::GI_L_O, Mode::Local}) {
            RenderParams p;
            p.width = 40;
            p.height = 36;
            p.mode = mode;
            p.earlyTermination = 0.0;
            p.stepScale = step;
            p.integration = Integration::Split;
            const Image gpu = renderer.render(p);
            const Image ref = reference::render(v, renderer.transferTable(), p);
            const Diff m = diff(gpu, ref);
            std::printf("split step %g %s: psnr %.2f dB, max abs %.3g\n", step, modeName(mode),
                        m.psnr, m.maxAbs);
            INFO("step " << step << " " << modeName(mode));
            CHECK(m.psnr >= 60.0);
            CHECK(m.maxAbs <= 5e-4 + 4 * 1.0e-3);
        }
}
