// Half and 8-bit storage of the light and g volumes against the reference renderer (which stays in
// double precision: the ground truth) with bounds derived from the quantization (docs/model.md
// "Storage precision"). A stored value changes only the colour factor of a sample,
// c = C [P L] [L_local] [S], never its opacity, so with sum T_k alpha_k <= 1 a pixel moves by at
// most max |delta c| <= C_max P L_local,max (eps_L S_max + (L_max + eps_L) eps_S), where eps_L
// and eps_S are the per-sample errors of L and S: a trilinear blend of decoded corners is off by
// at most the largest corner error, and the clamp of S is 1-Lipschitz. That bound comes on top of
// the float-path agreement bound (image_agreement_test.cpp). The g term L_max eps_S is replaced by
// a per-pixel bound from the reference (gBound), which is 3-5 times tighter where it matters.
#include "common/scene.h"
#include "common/storage.h"
#include "compare/image_diff.h"
#include "host/renderer.h"
#include "host/storage.h"
#include "reference/reference_renderer.h"
#include "tests/image/agreement.h"
#include "tests/support/cl_fixture.h"

#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <map>

using namespace keylight;

namespace {

constexpr double kFloatMaxAbs = 5e-4; // the float path against the reference (image_agreement)

// Largest per-sample error of the decoded light (any channel, intensity I) and of S.
double lightError(Storage storage, double intensity) {
    return storage == Storage::Float  ? 0.0
           : storage == Storage::Half ? halfBound(intensity)
                                      : lightByteBound(intensity);
}

double shapeError(Storage storage, Renderer& renderer) {
    if (storage == Storage::Float)
        return 0.0;
    if (storage == Storage::Byte)
        return renderer.shapeWindow().bound();
    const ByteWindow range = renderer.shapeWindow(); // g's own range
    return halfBound(std::max(std::abs(double(range.lo)), std::abs(double(range.hi))));
}

// The light part of the header comment's bound for a mode and a storage choice, plus the cross
// term eps_L eps_S; the g part is per pixel (gBound).
double storageBound(Renderer& renderer, const RenderParams& p) {
    const Cues cues = cuesOf(p.mode);
    double cMax = 0.0;
    for (const auto& e : renderer.transferTable())
        cMax = std::max({cMax, double(e.r), double(e.g), double(e.b)});
    const glm::dvec3 i = p.keyLight.intensity;
    const double iMax = std::max({i.x, i.y, i.z});
    const double phase = 1.0; // g = 0 in these tests
    REQUIRE(p.phaseG == 0.0);
    const double local = cues.local ? p.fill.ka + p.fill.kd + p.fill.ks : 1.0;
    const double epsL = cues.lightVolume ? lightError(p.lightStorage, iMax) : 0.0;
    const double epsS = cues.object ? shapeError(p.shapeStorage, renderer) : 0.0;
    return cMax * phase * local * (epsL + epsL * epsS);
}

// The g part, per image value, tighter than C_max P L_max L_local,max eps_S and still a bound:
// sample k adds T_k alpha_k C_k P L_k L_local,k S_k, where only S_k = clamp(G_k + c, 0, 1) sees
// the stored g, and a stored G_k off by at most eps_S moves S_k by at most
// max(up_k, down_k) <= up_k + down_k, up_k = S(G_k + c + eps_S) - S(G_k + c) and down_k =
// S(G_k + c) - S(G_k + c - eps_S) (the clamp is monotone and 1-Lipschitz). The weights
// T_k alpha_k C_k P L_k L_local,k >= 0 do not depend on S, so the pixel moves by at most
// sum_k w_k (up_k + down_k) = (ref(c + eps_S) - ref(c)) + (ref(c) - ref(c - eps_S)): two more
// reference images, each difference >= 0. The stored light's error is the other term
// (storageBound): the weights there use the exact L.
std::vector<double> gBound(const Volume& v, Renderer& renderer, const RenderParams& p,
                           const Image& ref) {
    std::vector<double> bound(ref.rgb.size(), 0.0);
    if (!cuesOf(p.mode).object || p.shapeStorage == Storage::Float)
        return bound;
    const double epsS = shapeError(p.shapeStorage, renderer);
    for (double sign : {-1.0, 1.0}) {
        RenderParams q = p;
        q.c += sign * epsS;
        const Image shifted = reference::render(v, renderer.transferFunction(), q);
        for (std::size_t i = 0; i < bound.size(); ++i)
            bound[i] += std::abs(double(shifted.rgb[i]) - double(ref.rgb[i]));
    }
    return bound;
}

// Every mode that samples a stored volume, each storage pair, against one reference per mode.
void checkStorage(const Volume& v, const TransferFunction& tf, RenderParams p,
                  const std::vector<std::pair<Storage, Storage>>& storages) {
    Renderer renderer(test::testContext(), v, tf);
    test::applyTestVariant(renderer);
    p.earlyTermination = 0.0; // the reference never terminates early (M21)
    for (Mode mode : {Mode::GI, Mode::GI_O, Mode::GI_L_O, Mode::RDRS10}) {
        p.mode = mode;
        const Cues cues = cuesOf(mode);
        const Image ref = reference::render(v, renderer.transferFunction(), p);
        p.lightStorage = p.shapeStorage = Storage::Float;
        const Image floatImage = renderer.render(p);
        std::map<Storage, std::vector<double>> gBounds; // by g storage
        for (const auto& [light, shape] : storages) {
            if (!cues.lightVolume && light != Storage::Float)
                continue;
            if (!cues.object && light == Storage::Float)
                continue; // this storage pair changes nothing the mode samples
            p.lightStorage = light;
            p.shapeStorage = shape;
            if (!gBounds.count(shape))
                gBounds[shape] = gBound(v, renderer, p, ref);
            const std::vector<double>& g = gBounds[shape];
            const Image image = renderer.render(p);
            const DiffMetrics m = compareImages(image, ref);
            const double uniform = kFloatMaxAbs + storageBound(renderer, p);
            // Worst ratio of the difference to the per-value bound, and the largest bound.
            double ratio = 0.0, gMax = 0.0;
            for (std::size_t i = 0; i < ref.rgb.size(); ++i) {
                const double d = std::abs(double(image.rgb[i]) - double(ref.rgb[i]));
                ratio = std::max(ratio, std::isnan(d) ? 1e30 : d / (uniform + g[i]));
                gMax = std::max(gMax, g[i]);
            }
            const double fromFloat = compareImages(image, floatImage).maxAbs;
            std::printf("%-24s %-7s light %-5s g %-5s [%s] psnr %7.2f dB  max abs %.3g  bound "
                        "%.3g + per-pixel g part <= %.3g: worst difference/bound %.2f  from "
                        "float %.3g\n",
                        v.name.c_str(), modeName(mode), storageName(light), storageName(shape),
                        test::testVariant().name().c_str(), m.psnr, m.maxAbs, uniform, gMax, ratio,
                        fromFloat);
            INFO(v.name << " " << modeName(mode) << " light " << storageName(light) << " g "
                        << storageName(shape) << ": max abs " << m.maxAbs << ", worst "
                        << "difference/bound " << ratio);
            CHECK(ratio <= 1.0);
            CHECK(fromFloat > 0.0); // the stored format is what the ray cast sampled
        }
    }
}

Volume bonsaiQuarter() {
    return test::loadDataset("bonsai_zfp8", 4);
}

RenderParams sceneParams() {
    RenderParams p;
    p.width = 96;
    p.height = 80;
    p.keyLight.direction = {-0.6, -0.3, -0.75};
    p.keyLight.intensity = {1.0, 0.9, 0.7};
    return p;
}

} // namespace

TEST_CASE("half and 8-bit light, 8-bit g agree with the reference within the quantization",
          "[storage-agreement]") {
    const std::vector<std::pair<Storage, Storage>> storages = {{Storage::Half, Storage::Float},
                                                               {Storage::Byte, Storage::Float},
                                                               {Storage::Float, Storage::Byte},
                                                               {Storage::Byte, Storage::Byte}};
    checkStorage(makeBuiltinScene(64), builtinTransferFunction("scene"), sceneParams(), storages);
    if (test::datasetPath("bonsai_zfp8")) {
        RenderParams p = sceneParams();
        p.camera.up = UpAxis::PosY;
        p.light.scale = 1.0;
        checkStorage(bonsaiQuarter(), builtinTransferFunction("bonsai"), p, storages);
    }
}

TEST_CASE("half g agrees with the reference within the quantization",
          "[storage-agreement-half-g]") {
    auto ctx = test::testContext();
    if (ctx->usesImages() && !imageFormatWorks(*ctx, storageImageFormat(Storage::Half, false)))
        test::skipTest("device " + ctx->info().deviceName +
                       " samples single-channel CL_HALF_FLOAT images wrongly or not at all "
                       "(PoCL 3.1 does); the renderer refuses half g on the image path there");
    const std::vector<std::pair<Storage, Storage>> storages = {{Storage::Float, Storage::Half},
                                                               {Storage::Half, Storage::Half}};
    checkStorage(makeBuiltinScene(64), builtinTransferFunction("scene"), sceneParams(), storages);
    if (test::datasetPath("bonsai_zfp8")) {
        RenderParams p = sceneParams();
        p.camera.up = UpAxis::PosY;
        checkStorage(bonsaiQuarter(), builtinTransferFunction("bonsai"), p, storages);
    }
}
