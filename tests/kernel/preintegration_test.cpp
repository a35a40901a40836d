// Pre-integrated and split segments (METHOD.md M24 as extended in docs/model.md: self-attenuated
// colour, cues at the opacity centroid; split through the data at each segment's midpoint, with
// the box's ends) in both renderers: the segment table against the reference's direct integral,
// equality with the plain sample where the data and the shading are constant (split: the box's
// length exactly), a segment of constant kappa against the closed form, the cues at the centroid
// against a closed form, and a thin sphere shell that a step-1 Riemann march misses and
// pre-integration does not.
#include "host/preintegration.h"
#include "host/renderer.h"
#include "reference/detail.h"
#include "reference/reference_renderer.h"
#include "tests/support/cl_fixture.h"
#include "tests/support/volumes.h"

#include <algorithm>
#include <catch2/catch.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>

using namespace keylight;

namespace {

// One entry of the segment table: (alpha c, alpha, alpha s_c).
struct Entry {
    glm::dvec3 colour{0.0};
    double alpha = 0, centroid = 0;
};
Entry entry(const std::vector<float>& table, int n, int i, int j) {
    const float* e = &table[(std::size_t(i) * n + j) * kSegmentEntryFloats];
    return {{e[0], e[1], e[2]}, e[3], e[4]};
}

// The kernel's lookup (raycast.cl, KL_PREINTEGRATED) in double: bilinear in the table at
// (f_b, f_e).
Entry lookup(const std::vector<float>& table, int n, double fb, double fe) {
    const double xb = std::clamp(fb, 0.0, 1.0) * (n - 1), xe = std::clamp(fe, 0.0, 1.0) * (n - 1);
    const int ib = std::min(int(xb), n - 2), ie = std::min(int(xe), n - 2);
    const double wb = xb - ib, we = xe - ie;
    Entry out;
    for (int q = 0; q < 4; ++q) {
        const double w = (q & 1 ? we : 1 - we) * (q & 2 ? wb : 1 - wb);
        const Entry e = entry(table, n, ib + (q >> 1), ie + (q & 1));
        out.colour += w * e.colour;
        out.alpha += w * e.alpha;
        out.centroid += w * e.centroid;
    }
    return out;
}

// Max over segment pairs of |alpha_seg|, |alpha_seg * c_seg| and |alpha_seg * s_c| differences
// between the table of n entries and the reference's direct integral.
struct TableError {
    double alpha = 0, premultiplied = 0, centroid = 0;
};
TableError tableError(const std::vector<glm::vec4>& tf, const std::vector<float>& table, int n,
                      double ratio) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    TableError e;
    for (int q = 0; q < 6000; ++q) {
        // Half anywhere, half within 8 transfer entries of the diagonal (where the steep parts
        // of kappa are not averaged away).
        const double fb = u(rng);
        const double fe =
            q % 2 ? u(rng) : std::clamp(fb + (u(rng) - 0.5) * 16.0 / 1023.0, 0.0, 1.0);
        if (fb == fe)
            continue;
        const Entry t = lookup(table, n, fb, fe);
        const reference::Segment r = reference::integrateSegment(tf, fb, fe, ratio);
        e.alpha = std::max(e.alpha, std::abs(t.alpha - r.alpha));
        e.centroid = std::max(e.centroid, std::abs(t.centroid - r.alpha * r.centroid));
        for (int c = 0; c < 3; ++c)
            e.premultiplied =
                std::max(e.premultiplied, std::abs(t.colour[c] - r.alpha * r.color[c]));
    }
    return e;
}

double maxAbs(const Image& a, const Image& b) {
    double m = 0;
    for (std::size_t i = 0; i < a.rgb.size(); ++i)
        m = std::max(m, double(std::abs(a.rgb[i] - b.rgb[i])));
    return m;
}

// The two integrations that read the segment table.
const Integration kSegmentIntegrations[] = {Integration::Preintegrated, Integration::Split};

RenderParams shadingOne(Integration integration) {
    RenderParams p;
    p.mode = Mode::Local; // k_a = 1 alone: the shading is exactly 1
    p.fill.ka = 1.0;
    p.fill.kd = 0.0;
    p.fill.ks = 0.0;
    p.camera.azimuthDeg = 0.0; // looking along -x
    p.camera.elevationDeg = 0.0;
    p.camera.orthographic = true;
    p.earlyTermination = 0.0;
    p.integration = integration;
    return p;
}

} // namespace

TEST_CASE("the segment table matches the reference's direct integral", "[preintegration]") {
    // The table size and the sub-intervals are chosen by this measurement (docs/model.md): error
    // against the direct integral, memory, build time. At the chosen size the error must stay
    // within the bound of bilinear interpolation over cells of h = 1 / (n - 1): |d alpha| <=
    // h * L * ratio, L the largest slope of kappa = -ln(1 - alpha) on a transfer interval
    // (kappa's change across a cell of the table), capped at 1, and the same for alpha c and
    // alpha s_c (both are integrals of weights in [0, 1] against d alpha).
    for (const std::string name : {"scene", "ct-bone", "bonsai"}) {
        const std::vector<glm::vec4> tf =
            builtinTransferFunction(name).table(kTransferTableSize, {0.0, 1.0});
        double slope = 0;
        for (std::size_t j = 0; j + 1 < tf.size(); ++j) {
            auto kappa = [](double a) { return -std::log(std::max(1.0 - a, 1e-7)); };
            slope = std::max(slope,
                             std::abs(kappa(tf[j + 1].w) - kappa(tf[j].w)) * double(tf.size() - 1));
        }
        for (double ratio : {1.0, 0.5}) {
            for (int n : {256, 512, 1024})
                for (int sub : {4, 8, 16}) {
                    if (n != kSegmentTableSize && sub != kSegmentSubdivisions)
                        continue;
                    const auto start = std::chrono::steady_clock::now();
                    const std::vector<float> table = segmentTable(tf, n, ratio, sub);
                    const double ms = std::chrono::duration<double, std::milli>(
                                          std::chrono::steady_clock::now() - start)
                                          .count();
                    const TableError e = tableError(tf, table, n, ratio);
                    std::printf("segment table %-8s step %.1f n %4d sub %2d: %6.2f MiB, build "
                                "%7.2f ms, max |d alpha| %.3g, max |d alpha c| %.3g, max |d "
                                "alpha s_c| %.3g\n",
                                name.c_str(), ratio, n, sub,
                                double(table.size() * sizeof(float)) / (1 << 20), ms, e.alpha,
                                e.premultiplied, e.centroid);
                    if (n == kSegmentTableSize && sub == kSegmentSubdivisions) {
                        const double bound = std::min(1.0, ratio * slope / double(n - 1));
                        INFO(name << ": kappa slope " << slope);
                        CHECK(e.alpha <= bound);
                        CHECK(e.premultiplied <= bound);
                        CHECK(e.centroid <= bound);
                    }
                }
            // At the transfer table's own nodes alpha is the direct integral (float rounding):
            // the optical depth is a difference of exact prefix integrals; within a span of at
            // most kSegmentSubdivisions nodes so are the colour and centroid up to the
            // constant-kappa rule on one transfer interval.
            const std::vector<float> table = segmentTable(tf, kSegmentTableSize, ratio);
            for (int i = 0; i < kSegmentTableSize; i += 37)
                for (int j = 0; j < kSegmentTableSize; j += (i % 2 ? 41 : 3)) {
                    const double fb = double(i) / (kSegmentTableSize - 1);
                    const double fe = double(j) / (kSegmentTableSize - 1);
                    const reference::Segment r = reference::integrateSegment(tf, fb, fe, ratio);
                    const Entry t = entry(table, kSegmentTableSize, i, j);
                    INFO(name << " node (" << i << ", " << j << ") step " << ratio);
                    REQUIRE(t.alpha == Approx(r.alpha).epsilon(1e-5).margin(1e-6));
                    if (std::abs(j - i) <= kSegmentSubdivisions) {
                        for (int c = 0; c < 3; ++c)
                            REQUIRE(t.colour[c] ==
                                    Approx(r.alpha * r.color[c]).epsilon(1e-3).margin(1e-5));
                        REQUIRE(t.centroid ==
                                Approx(r.alpha * r.centroid).epsilon(1e-3).margin(1e-5));
                    }
                }
        }
    }
}

TEST_CASE("where the data is constant the pre-integrated image is the plain one",
          "[preintegration]") {
    // f constant along every ray: each segment has f_b = f_e, which the model makes the plain
    // sample's alpha and colour of M21, so where the shading is constant too (LOCAL: an
    // undefined normal gives k_a + k_d everywhere) both integrations give the same image,
    // skipping on and off. (Elsewhere the cues are sampled at the segment's centroid, not at
    // the sample.) Split's middle segments are the plain sample's too, but its ends are not: the
    // ray's first segment is the half from the box entry, its last sample takes on the tail to
    // the box exit, so with the shading 1 (k_a alone) a pixel integrates exactly the ray's
    // length L in the box, at every step: C (1 - (1 - a)^(L / Delta0)) + background (1 -
    // a)^(L / Delta0), a per Delta0. (Riemann stands for the whole number of steps its samples
    // do.) A ray shorter than Delta / 2 in the box has no sample: the background.
    const Volume v =
        test::volumeFrom({14, 12, 10}, {1, 0.8, 1.3}, [](int, int, int) { return 0.6f; });
    const TransferFunction tf = test::rampTf({1, 0.7, 0.4}, {0.3, 0.6, 1.0}, 0.0, 0.5);
    Renderer renderer(test::testContext(), v, tf);
    test::applyTestVariant(renderer);
    // C_tf and alpha at f = 0.6 as both renderers read the transfer table (linear in it).
    const std::vector<glm::vec4>& table = renderer.transferTable();
    const double x = double(0.6f) * double(table.size() - 1);
    const std::size_t i0 = std::min(std::size_t(x), table.size() - 2);
    const glm::dvec4 tf06 = glm::mix(glm::dvec4(table[i0]), glm::dvec4(table[i0 + 1]), x - i0);
    for (bool skip : {true, false}) {
        renderer.setEmptySpaceSkipping(skip);
        const Mode mode = Mode::Local;
        RenderParams p;
        p.mode = mode;
        p.width = 23;
        p.height = 17;
        p.stepScale = 1.0;
        p.camera.azimuthDeg = 35;
        p.earlyTermination = 0.0;
        const Image riemann = renderer.render(p);
        p.integration = Integration::Preintegrated;
        const Image pre = renderer.render(p);
        INFO("skip " << skip);
        // Exactly on buffers; an image sampler's blend of equal corners may differ from them in
        // the last bit, so f_b = f_e can fail there by an ulp.
        CHECK(maxAbs(riemann, pre) <= (renderer.context().usesImages() ? 1e-6 : 0.0));
        if (skip) {
            p.integration = Integration::Riemann;
            const Image refRiemann = reference::render(v, renderer.transferTable(), p);
            p.integration = Integration::Preintegrated;
            const Image refPre = reference::render(v, renderer.transferTable(), p);
            // The reference's trilinear weights sum to 1 only up to rounding.
            CHECK(maxAbs(refRiemann, refPre) <= 1e-12);
        }
        // Split: the box's length.
        p.integration = Integration::Split;
        p.fill.ka = 1.0;
        p.fill.kd = 0.0;
        p.fill.ks = 0.0;
        p.background = {0.1, 0.2, 0.3};
        const reference::detail::ViewFrame frame =
            reference::detail::viewFrame(p.camera, v.extent());
        for (double step : {1.0, 0.7, 2.5}) {
            p.stepScale = step;
            const double delta = step * v.referenceStep();
            const Image gpu = renderer.render(p);
            const Image ref = reference::render(v, renderer.transferTable(), p);
            int hits = 0;
            for (int j = 0; j < p.height; ++j)
                for (int i = 0; i < p.width; ++i) {
                    const reference::detail::Ray ray =
                        reference::detail::primaryRay(frame, i, j, p.width, p.height);
                    double t0 = 0, t1 = 0, length = 0;
                    if (reference::detail::intersectBox(ray, 0.5 * v.extent(), t0, t1))
                        length = std::max(t1 - std::max(t0, 0.0), 0.0);
                    if (std::abs(length - 0.5 * delta) < 1e-4)
                        continue; // a sample or none, as rounding goes
                    const double t = length > 0.5 * delta
                                         ? std::pow(1.0 - tf06.a, length / v.referenceStep())
                                         : 1.0;
                    hits += t < 1.0;
                    const glm::dvec3 want = glm::dvec3(tf06) * (1.0 - t) + p.background * t;
                    INFO("split step " << step << " pixel " << i << ", " << j << " length "
                                       << length);
                    for (int ch = 0; ch < 3; ++ch) {
                        CHECK(gpu.pixel(i, j)[ch] == Approx(want[ch]).epsilon(2e-5));
                        CHECK(ref.pixel(i, j)[ch] == Approx(want[ch]).epsilon(1e-6));
                    }
                }
            CHECK(hits > p.width * p.height / 4);
        }
    }
}

// The ray of the two closed-form cases below: f rises linearly along x (f = 0.1 + 0.05 x at
// voxel x of 16 x 8 x 8), alpha is constant and C_tf linear from kC0 to kC1; one pixel, the ray
// through the centre along -x from x = +8, with shading 1 (shadingOne).
constexpr int kLinearNx = 16;
const glm::dvec3 kC0{1.0, 0.2, 0.0}, kC1{0.0, 0.6, 1.0};
double linearValue(double x) {
    return 0.1 + 0.05 * x;
}
Volume linearVolume() {
    return test::volumeFrom({kLinearNx, 8, 8}, {1, 1, 1},
                            [](int x, int, int) { return float(linearValue(x)); });
}
RenderParams linearRay(Integration integration, double step) {
    RenderParams p = shadingOne(integration);
    p.width = p.height = 1;
    p.stepScale = step;
    return p;
}
// One composited piece of a segment of the linear ray: its alpha' and the mean f that colours
// it (C_tf is linear in f and kappa constant: f at the piece's opacity centroid).
struct Piece {
    double alpha, mean;
};
// The segments of that ray at the step for an opacity alpha per Delta0, front to back: each
// segment's pieces (composited in turn) and u_c, the data cell coordinate of its opacity
// centroid, where the cues are sampled. f is clamped at the border, so the segment that crosses
// x = nx - 1/2 at step 0.7 is not linear; both renderers take f linear between their samples.
// Pre-integration: one piece from the previous sample (the first segment is the plain sample
// at its first point, f_b = f_e). Split: two halves through f at the midpoint, each of alpha'
// over Delta / 2; the first segment is half 2 alone from the box entry u = nx (the midpoint of
// the first sample), and the last sample, at u_K <= Delta, takes on the tail of length u_K to
// the box exit u = 0, constant at f in its middle, with its centroid there.
struct LinearSegment {
    std::vector<Piece> pieces;
    double centroidU = 0;
};
template <class Segment>
void forEachLinearSegment(Integration integration, double alpha, double step, Segment segment) {
    auto f = [](double u) { return linearValue(std::clamp(u - 0.5, 0.0, kLinearNx - 1.0)); };
    auto centroid = [](double a) { // of a constant kappa with opacity a over the interval
        const double tau = -std::log1p(-a);
        return 1.0 / tau - (1.0 - a) / a;
    };
    auto mean = [](double fb, double fe, double s) {
        return std::clamp(fb + (fe - fb) * s, 0.0, 1.0);
    };
    const double a = 1.0 - std::pow(1.0 - alpha, step),
                 ah = 1.0 - std::pow(1.0 - alpha, 0.5 * step);
    double previous = 0.0;
    for (int k = 0; (k + 0.5) * step < kLinearNx; ++k) {
        const double u = kLinearNx - (k + 0.5) * step;
        const double fe = f(u);
        LinearSegment out;
        // (piece, where its weight sits as a fraction of the step from the previous sample)
        std::vector<std::pair<Piece, double>> pieces;
        if (integration != Integration::Split) {
            pieces.push_back({{a, mean(k == 0 ? fe : previous, fe, centroid(a))}, centroid(a)});
        } else {
            const double fm = f(u + 0.5 * step), sh = centroid(ah);
            if (k > 0)
                pieces.push_back({{ah, mean(previous, fm, sh)}, 0.5 * sh});
            pieces.push_back({{ah, mean(fm, fe, sh)}, 0.5 * (1.0 + sh)});
            if (u <= step) // the last sample
                pieces.push_back(
                    {{1.0 - std::pow(1.0 - alpha, u), f(0.5 * u)}, 1.0 + 0.5 * u / step});
        }
        double t = 1.0, weight = 0.0, at = 0.0;
        for (const auto& [piece, position] : pieces) {
            out.pieces.push_back(piece);
            weight += t * piece.alpha;
            at += t * piece.alpha * position;
            t *= 1.0 - piece.alpha;
        }
        out.centroidU = u + (1.0 - at / weight) * step;
        segment(out);
        previous = fe;
    }
}

TEST_CASE("a segment of constant kappa matches the closed form", "[preintegration]") {
    // The linear ray (above): a segment has alpha' = 1 - (1 - alpha)^(Delta / Delta0) and the
    // self-attenuated c_seg = C_tf at f_b + (f_e - f_b) s_c, s_c = 1 / tau - e^-tau / (1 -
    // e^-tau) the centroid of tau = -ln(1 - alpha'). Split: the halves through f at the
    // midpoint, the entry half and the tail (forEachLinearSegment).
    const double alpha = 0.3;
    const glm::dvec3 background{0.1, 0.2, 0.3};
    const Volume v = linearVolume();
    const TransferFunction tf = test::rampTf(kC0, kC1, alpha, alpha);
    Renderer renderer(test::testContext(), v, tf);
    test::applyTestVariant(renderer);
    for (Integration integration : kSegmentIntegrations)
        for (double step : {1.0, 0.7, 2.5}) {
            RenderParams p = linearRay(integration, step);
            p.background = background;
            glm::dvec3 want(0.0);
            double t = 1.0;
            forEachLinearSegment(integration, alpha, step, [&](const LinearSegment& segment) {
                for (const Piece& piece : segment.pieces) {
                    want += t * piece.alpha * (kC0 + (kC1 - kC0) * piece.mean);
                    t *= 1.0 - piece.alpha;
                }
            });
            want += t * background;
            const Image gpu = renderer.render(p);
            const Image ref = reference::render(v, renderer.transferTable(), p);
            INFO(integrationName(integration) << " step " << step);
            for (int ch = 0; ch < 3; ++ch) {
                CHECK(gpu.pixel(0, 0)[ch] == Approx(want[ch]).epsilon(2e-5));
                CHECK(ref.pixel(0, 0)[ch] == Approx(want[ch]).epsilon(1e-6)); // a float image
            }
        }
}

TEST_CASE("the cues are sampled at the segment's opacity centroid", "[preintegration]") {
    // The linear ray (above) with the fill light's diffuse term alone (k_a = k_s = 0, k_d = 1)
    // and the light beside the ray at (0, 3, 0): f rises along x, so N = -x everywhere (the
    // clamped border taps keep the gradient along +x) and the shading is |l_x| = |q_x| /
    // |(0, 3, 0) - q|, far from linear along the ray. Each segment's colour is shaded at
    // q = x_k + (1 - s_c) Delta (the ray runs along -x), s_c = 1 / tau - e^-tau / (1 - e^-tau);
    // split: s_c of its pieces together (forEachLinearSegment), the tail's included.
    const double alpha = 0.4;
    const Volume v = linearVolume();
    const TransferFunction tf = test::rampTf(kC0, kC1, alpha, alpha);
    Renderer renderer(test::testContext(), v, tf);
    test::applyTestVariant(renderer);
    for (Integration integration : kSegmentIntegrations)
        for (double step : {1.0, 0.7, 2.5}) {
            RenderParams p = linearRay(integration, step);
            p.fill.ka = 0.0;
            p.fill.kd = 1.0;
            p.fill.position = glm::dvec3(0.0, 3.0, 0.0);
            p.background = {0, 0, 0};
            glm::dvec3 want(0.0);
            double t = 1.0;
            forEachLinearSegment(integration, alpha, step, [&](const LinearSegment& segment) {
                const double qx = segment.centroidU - 0.5 * kLinearNx; // box frame, centred
                const double shading = std::abs(qx) / std::sqrt(qx * qx + 9.0);
                for (const Piece& piece : segment.pieces) {
                    want += t * piece.alpha * shading * (kC0 + (kC1 - kC0) * piece.mean);
                    t *= 1.0 - piece.alpha;
                }
            });
            const Image gpu = renderer.render(p);
            const Image ref = reference::render(v, renderer.transferTable(), p);
            INFO(integrationName(integration) << " step " << step);
            for (int ch = 0; ch < 3; ++ch) {
                CHECK(gpu.pixel(0, 0)[ch] == Approx(want[ch]).epsilon(1e-4));
                CHECK(ref.pixel(0, 0)[ch] == Approx(want[ch]).epsilon(1e-6));
            }
        }
}

TEST_CASE("a thin sphere shell: a step-1 Riemann march misses it, pre-integration does not",
          "[preintegration]") {
    // f = f0 + s (r - r0) around the volume centre, s = 0.05 per voxel; the transfer function is
    // a triangle of opacity (peak 0.9, base 10 table entries wide, on table nodes), so the shell
    // is about 0.2 voxels thick. The ray through the centre crosses it twice along the radius:
    // optical depth per crossing tau = (w I) / (s dr/dt), I = 1 + (1 - a) ln(1 - a) / a for the
    // triangle, and the pixel (white shell, black background, shading 1) is 1 - exp(-2 tau).
    const double h = 1.0 / (kTransferTableSize - 1), f0 = 512 * h, w = 10 * h, a = 0.9, s = 0.05;
    TransferFunction tf;
    tf.name = "thin shell";
    tf.domain = TfDomain::Normalized;
    tf.colors = {{0.0, {1, 1, 1}}, {1.0, {1, 1, 1}}};
    tf.opacity = {{0.0, 0.0}, {f0 - 0.5 * w, 0.0}, {f0, a}, {f0 + 0.5 * w, 0.0}, {1.0, 0.0}};
    const double integral = w * (1.0 + (1.0 - a) * std::log(1.0 - a) / a);
    int riemannMisses = 0, radii = 0;
    double worstPre = 0, worstRef = 0;
    for (double r0 = 10.0; r0 < 10.95; r0 += 0.1) {
        const int n = 40;
        const Volume v = test::volumeFrom({n, n, n}, {1, 1, 1}, [&](int x, int y, int z) {
            const glm::dvec3 d = glm::dvec3(x, y, z) + 0.5 - 0.5 * n;
            return float(std::clamp(f0 + s * (glm::length(d) - r0), 0.0, 1.0));
        });
        // The centre ray runs between the voxel rows at y, z = +-0.5: r = sqrt(x^2 + 0.5).
        const double drdt = r0 / std::sqrt(r0 * r0 + 0.5);
        const double want = 1.0 - std::exp(-2.0 * integral / (s * drdt));
        Renderer renderer(test::testContext(), v, tf);
        test::applyTestVariant(renderer);
        RenderParams p = shadingOne(Integration::Riemann);
        p.width = p.height = 1;
        p.stepScale = 1.0;
        p.background = {0, 0, 0};
        const double riemann = renderer.render(p).pixel(0, 0)[0];
        riemannMisses += std::abs(riemann - want) > 0.1;
        for (Integration integration : kSegmentIntegrations) {
            p.integration = integration;
            const double pre = renderer.render(p).pixel(0, 0)[0];
            const double ref = reference::render(v, renderer.transferTable(), p).pixel(0, 0)[0];
            std::printf("shell r0 %.1f: analytic %.4f  riemann %.4f  %s %.4f  reference %.4f\n", r0,
                        want, riemann, integrationName(integration), pre, ref);
            worstPre = std::max(worstPre, std::abs(pre - want));
            worstRef = std::max(worstRef, std::abs(ref - want));
        }
        ++radii;
    }
    CHECK(radii == 10);
    CHECK(worstPre <= 0.01);
    CHECK(worstRef <= 0.01);
    CHECK(riemannMisses >= 5);
}

TEST_CASE("empty-space skipping changes no pre-integrated pixel", "[preintegration]") {
    // A segment from a visible sample into an empty brick, or from an empty brick into a
    // visible one, is composited whether skipping is on or not (raycast.cl), so the images
    // are the same bit for bit.
    // One plane of voxels at x = 14, the rest 0: brick x 8..15 is visible, bricks 0..7 and
    // 16..23 are empty (their one-voxel aprons hold only 0), and a ray along +x has an opaque
    // sample in x 15..15.5 whose next segment ends in the empty brick.
    const Volume v = test::volumeFrom({24, 12, 12}, {1, 1, 1},
                                      [](int x, int, int) { return x == 14 ? 0.9f : 0.0f; });
    TransferFunction tf = test::rampTf({1, 0.5, 0.2}, {0.2, 0.6, 1.0}, 0.0, 0.0);
    tf.opacity = {{0.0, 0.0}, {0.35, 0.0}, {0.55, 0.9}, {1.0, 0.9}};
    Renderer renderer(test::testContext(), v, tf);
    test::applyTestVariant(renderer);
    const Occupancy& occ = renderer.occupancy();
    const long visible = std::count(occ.visible.begin(), occ.visible.end(), 1);
    REQUIRE(visible > 0);
    REQUIRE(visible < long(occ.visible.size())); // some bricks are leapt over
    for (Integration integration : kSegmentIntegrations)
        for (Mode mode : {Mode::GI_L_O, Mode::Local})
            for (bool ortho : {false, true})
                for (double step : {1.0, 0.7}) {
                    RenderParams p;
                    p.mode = mode;
                    p.width = 41;
                    p.height = 29;
                    p.camera.orthographic = ortho;
                    p.camera.azimuthDeg = ortho ? 180 : 170; // looking along +x
                    p.camera.elevationDeg = ortho ? 0 : 10;
                    p.stepScale = step;
                    p.integration = integration;
                    renderer.setEmptySpaceSkipping(true);
                    const Image skipped = renderer.render(p);
                    renderer.setEmptySpaceSkipping(false);
                    const Image full = renderer.render(p);
                    INFO(integrationName(integration)
                         << " " << modeName(mode) << (ortho ? " ortho" : " perspective") << " step "
                         << step);
                    CHECK(maxAbs(skipped, full) == 0.0);
                }
}
