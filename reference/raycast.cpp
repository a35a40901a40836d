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

// M24 directly: the mean extinction per reference step K Delta0 over [fb, fe] of the piecewise-
// linear transfer function (the integral of kappa = -log(1 - alpha), alpha clamped as M5, divided
// by fe - fb) and the kappa-weighted mean colour, integrated adaptively in double between the
// table's entries (where kappa has kinks), with no table of segments. fb == fe: the plain sample.
} // namespace

Segment integrateSegment(const TransferTable& table, double fb, double fe) {
    fb = std::clamp(fb, 0.0, 1.0);
    fe = std::clamp(fe, 0.0, 1.0);
    if (fb == fe) {
        const detail::Classification m = detail::classify(table, fb);
        return {-detail::logTransmittancePerReferenceStep(m.alpha), m.color};
    }
    const double a = std::min(fb, fe), b = std::max(fb, fe);
    // (kappa, C kappa) at f.
    auto integrand = [&](double f) {
        const detail::Classification m = detail::classify(table, f);
        const double kappa = -detail::logTransmittancePerReferenceStep(m.alpha);
        return glm::dvec4(m.color * kappa, kappa);
    };
    // 5-point Gauss-Legendre on [u, v].
    auto gauss = [&](double u, double v) {
        static const double x[5] = {0.0, -0.5384693101056831, 0.5384693101056831,
                                    -0.9061798459386640, 0.9061798459386640};
        static const double w[5] = {0.5688888888888889, 0.4786286704993665, 0.4786286704993665,
                                    0.2369268850561891, 0.2369268850561891};
        glm::dvec4 sum(0.0);
        for (int q = 0; q < 5; ++q)
            sum += w[q] * integrand(0.5 * (u + v) + 0.5 * (v - u) * x[q]);
        return 0.5 * (v - u) * sum;
    };
    // Halves until the two halves agree with the whole to 1e-13 per unit of f.
    std::function<glm::dvec4(double, double, glm::dvec4, int)> adapt =
        [&](double u, double v, glm::dvec4 whole, int depth) {
            const double m = 0.5 * (u + v);
            const glm::dvec4 left = gauss(u, m), right = gauss(m, v);
            const glm::dvec4 d = left + right - whole;
            const double err = std::max(std::max(std::abs(d.x), std::abs(d.y)),
                                        std::max(std::abs(d.z), std::abs(d.w)));
            if (depth >= 40 || err <= 1e-13 * (v - u))
                return left + right;
            return adapt(u, m, left, depth + 1) + adapt(m, v, right, depth + 1);
        };
    const int n = int(table.size());
    const double h = 1.0 / double(n - 1);
    glm::dvec4 sum(0.0);
    for (double u = a; u < b;) {
        const double next = std::min(b, (std::floor(u / h + 1e-12) + 1.0) * h);
        const double v = next > u ? next : b;
        sum += adapt(u, v, gauss(u, v), 0);
        u = v;
    }
    const double kappa = sum.w / (b - a);
    if (!(sum.w > 0.0))
        return {0.0, detail::classify(table, fb).color};
    return {kappa, glm::dvec3(sum) / sum.w};
}

Segment integrateSegment(const std::vector<glm::vec4>& table, double fb, double fe) {
    return integrateSegment(fromSharedTable(table), fb, fe);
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
    glm::dvec3 colour(0.0);
    double transmittance = 1.0;
    // M24: f at the previous sample; the first segment of a ray (no previous sample) is constant.
    std::optional<double> previous;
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
        if (preintegrated) {
            const Segment segment = integrateSegment(scene.table, previous.value_or(f), f);
            alpha = -std::expm1(-(delta / referenceStep) * segment.kappa);
            c = segment.color;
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
                detail::trilinearCorners(scene.light, p), [&](int x, int y, int z) {
                    return scene.lightVolume.L[scene.light.index(x, y, z)];
                });
            c *= phaseFactor * light;
        }
        if (scene.cues.local)
            c *= localLight(scene, p, fillPosition, ray.direction);
        if (scene.cues.object) {
            const double g = detail::trilinear<double>(
                detail::trilinearCorners(scene.data, p),
                [&](int x, int y, int z) { return scene.shape[scene.data.index(x, y, z)]; });
            c *= std::clamp(g + params.c, 0.0, 1.0); // M8
        }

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
