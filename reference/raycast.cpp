// The ray march (M17-M21): front-to-back compositing of C_tf * [P L_lv] * [L_local] * [S] along
// each primary ray. docs/model.md "Ray march".
#include "common/error.h"
#include "reference/detail.h"
#include "reference/reference_renderer.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <optional>
#include <string>

namespace keylight::reference {

namespace {

using detail::GridGeometry;

// What every ray of a frame reads; the cue volumes are empty when the mode does not use them.
struct Scene {
    const Volume& volume;
    const TransferTable& table;
    const RenderParams& params;
    Cues cues;
    GridGeometry data;
    GridGeometry light;
    LightVolume lightVolume;
    std::vector<double> shape;
    glm::dvec3 omega;
};

// Henyey-Greenstein scaled so that isotropic scattering is 1 (M19).
double phase(double g, double cosTheta) {
    return (1.0 - g * g) / std::pow(1.0 + g * g - 2.0 * g * cosTheta, 1.5);
}

glm::dvec3 gradient(const Scene& scene, const glm::dvec3& p) {
    const glm::dvec3 s = scene.volume.spacing;
    glm::dvec3 grad;
    for (int a = 0; a < 3; ++a) {
        glm::dvec3 e(0.0);
        e[a] = s[a];
        grad[a] = (detail::sampleScalar(scene.volume, scene.data, p + e) -
                   detail::sampleScalar(scene.volume, scene.data, p - e)) /
                  (2.0 * s[a]);
    }
    return grad;
}

// The fill light's Blinn-Phong with |N.l| (M17, M18).
double localLight(const Scene& scene, const glm::dvec3& p, const glm::dvec3& fillPosition,
                  const glm::dvec3& direction) {
    const FillLight& fill = scene.params.fill;
    const glm::dvec3 grad = gradient(scene, p);
    const double magnitude = glm::length(grad);
    // Undefined normal: diffuse as if facing the light and no specular, so no NaN (M17).
    if (magnitude * scene.volume.referenceStep() < 1e-4)
        return fill.ka + fill.kd;
    const glm::dvec3 n = -grad / magnitude;
    const glm::dvec3 l = glm::normalize(fillPosition - p);
    const glm::dvec3 h = glm::normalize(l + -direction);
    return fill.ka + fill.kd * std::abs(glm::dot(n, l)) +
           fill.ks * std::pow(std::max(glm::dot(n, h), 0.0), fill.shininess);
}

// The mean of -ln y over y linear from y0 to y1 (both > 0): (Phi(y1) - Phi(y0)) / (y1 - y0),
// Phi(y) = y - y ln y, or its series about the midpoint where the difference would cancel.
double meanMinusLog(double y0, double y1) {
    const double d = y1 - y0, m = 0.5 * (y0 + y1);
    if (std::abs(d) < 1e-3 * m) {
        const double r = (d / m) * (d / m);
        return -std::log(m) + r / 24.0 + r * r / 320.0;
    }
    auto phi = [](double y) { return y - y * std::log(y); };
    return (phi(y1) - phi(y0)) / d;
}

// The opacity centroid of a constant kappa of optical depth tau > 0 (docs/model.md).
double constantCentroid(double tau) {
    if (tau < 1e-2)
        return 0.5 - tau / 12.0 + tau * tau * tau / 720.0;
    return 1.0 / tau - std::exp(-tau) / -std::expm1(-tau);
}

} // namespace

// docs/model.md "Pre-integrated segments" directly: f linear in s from f_b to f_e over the
// segment, tau(s) = lengthRatio * integral_0^s kappa(f(u)) du with kappa = -ln(1 - alpha) (alpha
// linear between the table's entries, clamped as M5), d alpha = lengthRatio kappa exp(-tau) ds;
// alpha = 1 - exp(-tau(1)), colour = integral C_tf d alpha / alpha, centroid = integral s
// d alpha / alpha. On each piece between the table's entries (and the clamp) 1 - alpha is linear
// in s, so tau is a closed form there, and the two integrals are adaptive Gauss-Legendre in
// double. No table of segments.
Segment integrateSegment(const TransferTable& table, double fb, double fe, double lengthRatio) {
    fb = std::clamp(fb, 0.0, 1.0);
    fe = std::clamp(fe, 0.0, 1.0);
    const double minY = 1e-7; // M5
    if (fb == fe) {
        const detail::Classification m = detail::classify(table, fb);
        const double tau = -lengthRatio * detail::logTransmittancePerReferenceStep(m.alpha);
        return {-std::expm1(-tau), m.color, tau > 0.0 ? constantCentroid(tau) : 0.5};
    }
    const int n = int(table.size());
    const double h = 1.0 / double(n - 1);
    auto fAt = [&](double s) { return fb + (fe - fb) * s; };
    // Piece boundaries in s: the table's entries between f_b and f_e.
    std::vector<double> cuts{0.0};
    {
        const double lo = std::min(fb, fe), hi = std::max(fb, fe);
        std::vector<double> fs;
        for (long k = long(std::floor(lo / h)) + 1; double(k) * h < hi; ++k)
            fs.push_back(double(k) * h);
        if (fe < fb)
            std::reverse(fs.begin(), fs.end());
        for (double f : fs)
            cuts.push_back((f - fb) / (fe - fb));
        cuts.push_back(1.0);
    }
    // 1 - alpha at f, unclamped (linear on a piece).
    auto y = [&](double s) {
        return 1.0 - std::clamp(detail::classify(table, fAt(s)).alpha, 0.0, 1.0);
    };
    double tauStart = 0.0; // tau at the piece's start
    double colourR = 0, colourG = 0, colourB = 0, centroid = 0;
    for (std::size_t c = 0; c + 1 < cuts.size(); ++c) {
        // Split the piece where 1 - alpha crosses the clamp.
        const double sa = cuts[c], sb = cuts[c + 1];
        const double ya = y(sa), yb = y(sb);
        std::vector<double> sub{sa};
        if ((ya - minY) * (yb - minY) < 0.0)
            sub.push_back(sa + (sb - sa) * (minY - ya) / (yb - ya));
        sub.push_back(sb);
        for (std::size_t k = 0; k + 1 < sub.size(); ++k) {
            const double u = sub[k], v = sub[k + 1];
            if (v <= u)
                continue;
            const double yu = std::max(y(u), minY), yv = std::max(y(v), minY);
            const bool clamped = y(0.5 * (u + v)) <= minY;
            // tau from u to s inside [u, v].
            auto tauTo = [&](double s) {
                if (s <= u)
                    return 0.0;
                if (clamped)
                    return lengthRatio * (s - u) * -std::log(minY);
                const double ys = yu + (yv - yu) * (s - u) / (v - u);
                return lengthRatio * (s - u) * meanMinusLog(yu, std::max(ys, minY));
            };
            // (C, s) d alpha / ds at s.
            auto integrand = [&](double s) {
                const detail::Classification m = detail::classify(table, fAt(s));
                const double kappa = -detail::logTransmittancePerReferenceStep(m.alpha);
                const double w = lengthRatio * kappa * std::exp(-(tauStart + tauTo(s)));
                return glm::dvec4(m.color * w, s * w);
            };
            auto gauss = [&](double a, double b) {
                static const double x[5] = {0.0, -0.5384693101056831, 0.5384693101056831,
                                            -0.9061798459386640, 0.9061798459386640};
                static const double wq[5] = {0.5688888888888889, 0.4786286704993665,
                                             0.4786286704993665, 0.2369268850561891,
                                             0.2369268850561891};
                glm::dvec4 sum(0.0);
                for (int q = 0; q < 5; ++q)
                    sum += wq[q] * integrand(0.5 * (a + b) + 0.5 * (b - a) * x[q]);
                return 0.5 * (b - a) * sum;
            };
            std::function<glm::dvec4(double, double, glm::dvec4, int)> adapt =
                [&](double a, double b, glm::dvec4 whole, int depth) {
                    const double m = 0.5 * (a + b);
                    const glm::dvec4 left = gauss(a, m), right = gauss(m, b);
                    const glm::dvec4 d = left + right - whole;
                    const double err = std::max(std::max(std::abs(d.x), std::abs(d.y)),
                                                std::max(std::abs(d.z), std::abs(d.w)));
                    if (depth >= 30 || err <= 1e-13 * (b - a))
                        return left + right;
                    return adapt(a, m, left, depth + 1) + adapt(m, b, right, depth + 1);
                };
            const glm::dvec4 part = adapt(u, v, gauss(u, v), 0);
            colourR += part.x;
            colourG += part.y;
            colourB += part.z;
            centroid += part.w;
            tauStart += tauTo(v);
        }
    }
    const double alpha = -std::expm1(-tauStart);
    if (!(alpha > 0.0))
        return {0.0, detail::classify(table, fb).color, 0.5};
    return {alpha, glm::dvec3(colourR, colourG, colourB) / alpha, centroid / alpha};
}

Segment integrateSegment(const std::vector<glm::vec4>& table, double fb, double fe,
                         double lengthRatio) {
    return integrateSegment(fromSharedTable(table), fb, fe, lengthRatio);
}

namespace {

glm::dvec3 march(const Scene& scene, const detail::Ray& ray, const glm::dvec3& fillPosition) {
    const RenderParams& params = scene.params;
    double t0, t1;
    if (!detail::intersectBox(ray, scene.data.halfExtent, t0, t1))
        return params.background;
    t0 = std::max(t0, 0.0);
    if (t1 <= t0)
        return params.background;

    const double referenceStep = scene.volume.referenceStep();
    const double delta = params.stepScale * referenceStep;
    const double phaseFactor = phase(params.phaseG, glm::dot(scene.omega, -ray.direction));
    const bool preintegrated = params.integration == Integration::Preintegrated;
    const bool split = params.integration == Integration::Split;
    glm::dvec3 colour(0.0);
    double transmittance = 1.0;
    auto shapeAt = [&](const glm::dvec3& x) {
        return detail::trilinear<double>(
            detail::trilinearCorners(scene.data, x),
            [&](int a, int b, int c) { return scene.shape[scene.data.index(a, b, c)]; });
    };
    // Pre-integration: f (and g) at the previous sample.
    std::optional<double> previous, previousShape;
    for (long k = 0;; ++k) {
        const double t = t0 + (double(k) + 0.5) * delta;
        if (!(t < t1))
            break;
        const glm::dvec3 p = ray.origin + t * ray.direction;
        if (!detail::insideBox(p, scene.data.halfExtent)) {
            previous.reset();
            continue; // empty outside the box (M3)
        }
        const double f = detail::sampleScalar(scene.volume, scene.data, p);
        double alpha;
        glm::dvec3 c;
        glm::dvec3 q = p;   // where the light and the fill light are sampled
        double shade = 1.0; // S, where the object cue applies
        bool shadeDone = false;
        if (preintegrated) {
            const Segment segment =
                integrateSegment(scene.table, previous.value_or(f), f, delta / referenceStep);
            alpha = segment.alpha;
            c = segment.color;
            q = p - (1.0 - segment.centroid) * delta * ray.direction;
        } else if (split) {
            // docs/model.md "Pre-integrated segments": the segment from x_{k-1} to x_k is two
            // halves through the data at its midpoint x_m, each pre-integrated over Delta / 2;
            // S per half at the half's centroid, from g linear between the three points; the
            // light and the fill light once, at the segment's opacity centroid.
            // The ray's first segment is half 2 alone, from the box entry (its midpoint x_0 -
            // Delta / 2 = the entry), and the last sample's takes on the tail to the box exit
            // (below). A segment with no previous sample elsewhere (after a point outside the
            // box) is constant: f_b = f_m = f_e.
            const bool entry = k == 0;
            const glm::dvec3 pm = p - 0.5 * delta * ray.direction;
            const double fm =
                previous || entry ? detail::sampleScalar(scene.volume, scene.data, pm) : f;
            const double fb = previous.value_or(fm);
            const double half = 0.5 * delta / referenceStep;
            const Segment h1 = entry ? Segment{0.0, glm::dvec3(0.0), 0.5}
                                     : integrateSegment(scene.table, fb, fm, half);
            const Segment h2 = integrateSegment(scene.table, fm, f, half);
            alpha = 1.0 - (1.0 - h1.alpha) * (1.0 - h2.alpha);
            double w1 = h1.alpha, w2 = (1.0 - h1.alpha) * h2.alpha;
            double s1 = 1.0, s2 = 1.0;
            if (scene.cues.object) {
                const double ge = shapeAt(p), gm = previous || entry ? shapeAt(pm) : ge;
                const double gb = previous ? previousShape.value() : gm;
                previousShape = ge;
                s1 = std::clamp(gb + (gm - gb) * h1.centroid + params.c, 0.0, 1.0);
                s2 = std::clamp(gm + (ge - gm) * h2.centroid + params.c, 0.0, 1.0);
                shadeDone = true;
            }
            glm::dvec3 weighted = w1 * s1 * h1.color + w2 * s2 * h2.color;
            double centroid = w1 * 0.5 * h1.centroid + w2 * (0.5 + 0.5 * h2.centroid);
            const double tail = t1 - t; // to the box exit
            if (tail <= delta) {
                // The last sample: the tail from x_K to the box exit, constant at f and g at its
                // middle (the plain sample's alpha over its length, centroid at the middle),
                // seen through the segment.
                const glm::dvec3 pt = p + 0.5 * tail * ray.direction;
                const detail::Classification m = detail::classify(
                    scene.table, detail::sampleScalar(scene.volume, scene.data, pt));
                const double at = detail::correctedOpacity(m.alpha, tail / referenceStep);
                const double wt = (1.0 - alpha) * at;
                const double st =
                    scene.cues.object ? std::clamp(shapeAt(pt) + params.c, 0.0, 1.0) : 1.0;
                weighted += wt * st * m.color;
                centroid += wt * (1.0 + 0.5 * tail / delta);
                alpha = 1.0 - (1.0 - alpha) * (1.0 - at);
            }
            if (!(alpha > 0.0)) {
                previous = f;
                continue;
            }
            c = weighted / alpha;
            q = p - (1.0 - centroid / alpha) * delta * ray.direction;
        } else {
            const detail::Classification m = detail::classify(scene.table, f);
            alpha = detail::correctedOpacity(m.alpha, delta / referenceStep);
            c = m.color;
        }
        previous = f;
        if (alpha == 0.0)
            continue;

        if (scene.cues.lightVolume) {
            const glm::dvec3 light = detail::trilinear<glm::dvec3>(
                detail::trilinearCorners(scene.light, q), [&](int x, int y, int z) {
                    return scene.lightVolume.L[scene.light.index(x, y, z)];
                });
            c *= phaseFactor * light;
        }
        if (scene.cues.local)
            c *= localLight(scene, q, fillPosition, ray.direction);
        if (scene.cues.object && !shadeDone)
            shade = std::clamp(shapeAt(q) + params.c, 0.0, 1.0); // M8
        c *= shade;

        colour += transmittance * alpha * c;
        transmittance *= 1.0 - alpha;
        if (transmittance < params.earlyTermination)
            break;
    }
    return colour + transmittance * params.background;
}

} // namespace

Image render(const Volume& volume, const TransferFunction& tf, const RenderParams& params,
             int threads) {
    detail::checkVolume(volume);
    return render(volume, transferTable(tf, volume), params, threads);
}

Image render(const Volume& volume, const std::vector<glm::vec4>& tfTable,
             const RenderParams& params, int threads) {
    return render(volume, fromSharedTable(tfTable), params, threads);
}

Image render(const Volume& volume, const TransferTable& tfTable, const RenderParams& params,
             int threads) {
    detail::checkVolume(volume);
    detail::checkTable(tfTable);
    KEYLIGHT_CHECK(params.width > 0 && params.height > 0, "reference render: image size " +
                                                              std::to_string(params.width) + "x" +
                                                              std::to_string(params.height));
    KEYLIGHT_CHECK(params.stepScale > 0.0,
                   "reference render: stepScale " + std::to_string(params.stepScale));

    const Cues cues = cuesOf(params.mode);
    Scene scene{
        volume,
        tfTable,
        params,
        cues,
        detail::dataGrid(volume),
        detail::lightGrid(volume, params.light.scale),
        {},
        {},
        detail::toBoxFrame(
            volume, unitDirection(params.keyLight.direction).value_or(glm::dvec3(0, 0, -1)))};
    // A cue the mode does not use is neither computed nor sampled (METHOD "what is recomputed").
    if (cues.lightVolume)
        scene.lightVolume =
            lightVolume(volume, tfTable, params.keyLight, params.light,
                        cues.rdrs10 ? Propagation::RDRS10 : Propagation::Scattering, threads);
    if (cues.object)
        scene.shape = shapeVolume(volume);

    // The camera and the fill light are world space; the march is in the box's frame.
    detail::ViewFrame frame = detail::viewFrame(params.camera, volume.extent());
    const glm::dvec3 fillPosition =
        detail::toBoxFrame(volume, params.fill.position.value_or(frame.eye));
    for (glm::dvec3* v : {&frame.eye, &frame.forward, &frame.right, &frame.up})
        *v = detail::toBoxFrame(volume, *v);

    Image image(params.width, params.height);
    detail::parallelFor(params.height, threads, [&](int j) {
        for (int i = 0; i < params.width; ++i) {
            const glm::dvec3 rgb = march(
                scene, detail::primaryRay(frame, i, j, params.width, params.height), fillPosition);
            float* out = image.pixel(i, j);
            for (int ch = 0; ch < 3; ++ch)
                out[ch] = float(rgb[ch]);
        }
    });
    return image;
}

} // namespace keylight::reference
