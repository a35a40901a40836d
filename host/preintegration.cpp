#include "host/preintegration.h"

#include "common/error.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <string>
#include <thread>

namespace keylight {

namespace {

constexpr double kMinTransmittance = 1e-7; // M5: alpha clamped to 1 - 1e-7

struct Integrals {
    double kappa = 0.0;  // integral of kappa
    glm::dvec3 colour{}; // integral of C_tf * kappa
};

// kappa and C_tf * kappa over [u, v] inside one table interval, where y = 1 - alpha and C_tf are
// linear: y from yu to yv, C from cu to cv. y >= kMinTransmittance throughout (the caller
// splits at the clamp). With y = yu + B (f - u): the integral of -ln y is (F(yv) - F(yu)) / B,
// F(y) = y - y ln y, and of (f - u) (-ln y) is (G(yv) - G(yu)) / B^2,
// G(y) = -(y^2/2 ln y - y^2/4) + yu (y ln y - y). Where y hardly changes the differences cancel:
// 4-point Gauss-Legendre instead (the integrand is then smooth to machine precision).
Integrals unclampedPiece(double u, double v, double yu, double yv, glm::dvec3 cu, glm::dvec3 cv) {
    Integrals out;
    const double length = v - u;
    if (length <= 0.0)
        return out;
    const glm::dvec3 slope = (cv - cu) / length;
    if (std::abs(yv - yu) < 1e-2 * std::min(yu, yv)) {
        static const double x[4] = {-0.8611363115940526, -0.3399810435848563, 0.3399810435848563,
                                    0.8611363115940526};
        static const double w[4] = {0.3478548451374538, 0.6521451548625461, 0.6521451548625461,
                                    0.3478548451374538};
        for (int q = 0; q < 4; ++q) {
            const double s = 0.5 * (x[q] + 1.0); // in [0, 1]
            const double kappa = -std::log(yu + (yv - yu) * s);
            const double weight = 0.5 * w[q] * length;
            out.kappa += weight * kappa;
            out.colour += weight * kappa * (cu + (cv - cu) * s);
        }
        return out;
    }
    const double b = (yv - yu) / length;
    auto f = [](double y) { return y - y * std::log(y); };
    auto g = [yu](double y) {
        const double ln = std::log(y);
        return -(0.5 * y * y * ln - 0.25 * y * y) + yu * (y * ln - y);
    };
    out.kappa = (f(yv) - f(yu)) / b;
    out.colour = cu * out.kappa + slope * ((g(yv) - g(yu)) / (b * b));
    return out;
}

// The integrals over [u, v] inside table interval [t0, t1] with end entries e0, e1.
Integrals piece(double u, double v, double t0, double t1, glm::dvec4 e0, glm::dvec4 e1) {
    auto at = [&](double f) {
        const double w = (f - t0) / (t1 - t0);
        return (1.0 - w) * e0 + w * e1;
    };
    const glm::dvec4 a = at(u), b = at(v);
    const double ya = 1.0 - std::clamp(a.w, 0.0, 1.0), yb = 1.0 - std::clamp(b.w, 0.0, 1.0);
    const double lnMin = -std::log(kMinTransmittance);
    auto clamped = [&](double p, double q, glm::dvec3 cp, glm::dvec3 cq) {
        Integrals c;
        c.kappa = lnMin * (q - p);
        c.colour = lnMin * (q - p) * 0.5 * (cp + cq);
        return c;
    };
    if (ya >= kMinTransmittance && yb >= kMinTransmittance)
        return unclampedPiece(u, v, ya, yb, glm::dvec3(a), glm::dvec3(b));
    if (ya <= kMinTransmittance && yb <= kMinTransmittance)
        return clamped(u, v, glm::dvec3(a), glm::dvec3(b));
    // y crosses the clamp at m: one side clamped, the other not.
    const double m = u + (v - u) * (kMinTransmittance - ya) / (yb - ya);
    const glm::dvec4 cm = at(m);
    Integrals first, second;
    if (ya > kMinTransmittance) {
        first = unclampedPiece(u, m, ya, kMinTransmittance, glm::dvec3(a), glm::dvec3(cm));
        second = clamped(m, v, glm::dvec3(cm), glm::dvec3(b));
    } else {
        first = clamped(u, m, glm::dvec3(a), glm::dvec3(cm));
        second = unclampedPiece(m, v, kMinTransmittance, yb, glm::dvec3(cm), glm::dvec3(b));
    }
    return {first.kappa + second.kappa, first.colour + second.colour};
}

} // namespace

double constantCentroid(double tau) {
    if (tau < 1e-2) // the series 1/2 - tau/12 + tau^3/720 (next term tau^5/30240)
        return 0.5 - tau / 12.0 + tau * tau * tau / 720.0;
    return 1.0 / tau + 1.0 / std::expm1(-tau) + 1.0; // e^-t / (1 - e^-t) = -1 - 1 / expm1(-t)
}

std::vector<float> segmentTable(const std::vector<glm::vec4>& table, int n, double lengthRatio,
                                int subdivisions) {
    const int entries = int(table.size());
    if (entries < 2 || n < 2 || subdivisions < 1 || !(lengthRatio > 0.0))
        throw Error("segmentTable: needs at least 2 transfer entries, 2 table entries, 1 "
                    "subdivision and a positive step, got " +
                    std::to_string(entries) + ", " + std::to_string(n) + ", " +
                    std::to_string(subdivisions) + " and " + std::to_string(lengthRatio));
    const double h = 1.0 / double(entries - 1);
    // Prefix integrals from 0 to each transfer entry, then to each table node: of kappa, of
    // C_tf kappa and of f kappa (the first moment, as the "colour" f of an entry).
    auto entry = [&](int j) { return glm::dvec4(table[j]); };
    auto moment = [&](int j) { return glm::dvec4(glm::dvec3(j * h), table[j].w); };
    std::vector<Integrals> atEntry(entries);
    std::vector<double> momentAtEntry(entries);
    for (int j = 0; j + 1 < entries; ++j) {
        const Integrals p = piece(j * h, (j + 1) * h, j * h, (j + 1) * h, entry(j), entry(j + 1));
        atEntry[j + 1] = {atEntry[j].kappa + p.kappa, atEntry[j].colour + p.colour};
        momentAtEntry[j + 1] =
            momentAtEntry[j] +
            piece(j * h, (j + 1) * h, j * h, (j + 1) * h, moment(j), moment(j + 1)).colour.x;
    }
    std::vector<Integrals> prefix(n);
    std::vector<double> momentPrefix(n);
    std::vector<glm::dvec4> diagonal(n); // (C, kappa) at the nodes
    for (int i = 0; i < n; ++i) {
        const double x = double(i) / double(n - 1);
        const int j = std::min(int(std::floor(x / h)), entries - 2);
        const Integrals p = piece(j * h, x, j * h, (j + 1) * h, entry(j), entry(j + 1));
        prefix[i] = {atEntry[j].kappa + p.kappa, atEntry[j].colour + p.colour};
        momentPrefix[i] = momentAtEntry[j] +
                          piece(j * h, x, j * h, (j + 1) * h, moment(j), moment(j + 1)).colour.x;
        const double w = (x - j * h) / h;
        const glm::dvec4 e = (1.0 - w) * glm::dvec4(table[j]) + w * glm::dvec4(table[j + 1]);
        const double kappa = -std::log1p(-std::min(std::max(e.w, 0.0), 1.0 - kMinTransmittance));
        diagonal[i] = glm::dvec4(glm::dvec3(e), kappa);
    }
    std::vector<float> out(std::size_t(n) * std::size_t(n) * kSegmentEntryFloats);
    auto row = [&](int i) {
        for (int j = 0; j < n; ++j) {
            double alpha = 0.0, centroid = 0.0;
            glm::dvec3 colour(0.0);
            if (i == j) {
                const double tau = lengthRatio * diagonal[i].w;
                alpha = -std::expm1(-tau);
                colour = alpha * glm::dvec3(diagonal[i]);
                centroid = tau > 0.0 ? alpha * constantCentroid(tau) : 0.0;
            } else if (prefix[j].kappa != prefix[i].kappa) {
                // Sub-intervals between table nodes from i to j, at most `subdivisions`. On
                // each, with its optical depth tau, transmittance e = exp(-tau) and the
                // constant-kappa centroid r = 1 / tau - e / (1 - e): the colour is the
                // kappa-weighted mean plus (C_b - C_a) (r - 1/2) and the centroid the
                // kappa-weighted mean of s plus (s_b - s_a) (r - 1/2), both exact for a
                // constant kappa with C linear, and the kappa-weighted means where tau -> 0.
                const int span = std::abs(j - i), m = std::min(span, subdivisions);
                const int dir = j > i ? 1 : -1;
                const double scale = lengthRatio * double(n - 1) / double(j - i); // d tau / dP
                double transmittance = 1.0;
                int a = i;
                for (int q = 1; q <= m; ++q) {
                    const int b = i + dir * int((long(q) * span + m / 2) / m);
                    const double dp = prefix[b].kappa - prefix[a].kappa;
                    const double tau = scale * dp;
                    if (tau > 0.0) {
                        const double e = std::exp(-tau);
                        const double r = tau < 1e-2 ? 0.5 - tau / 12.0 + tau * tau * tau / 720.0
                                                    : 1.0 / tau - e / (1.0 - e);
                        const double d = transmittance * (1.0 - e);
                        const double sa = double(a - i) / double(j - i);
                        const double sb = double(b - i) / double(j - i);
                        const double fMean = (momentPrefix[b] - momentPrefix[a]) / dp;
                        const double sMean = (fMean * double(n - 1) - i) / double(j - i);
                        colour +=
                            d * ((prefix[b].colour - prefix[a].colour) / dp +
                                 (glm::dvec3(diagonal[b]) - glm::dvec3(diagonal[a])) * (r - 0.5));
                        centroid += d * (sMean + (sb - sa) * (r - 0.5));
                        alpha += d;
                        transmittance *= e;
                    }
                    a = b;
                }
                alpha = 1.0 - transmittance; // the same sum, without its rounding
            }
            float* e = &out[(std::size_t(i) * n + j) * kSegmentEntryFloats];
            e[0] = float(colour.r);
            e[1] = float(colour.g);
            e[2] = float(colour.b);
            e[3] = float(alpha);
            e[4] = float(centroid);
        }
    };
    const int threads = int(std::clamp(std::thread::hardware_concurrency(), 1u, 64u));
    std::vector<std::thread> pool;
    std::atomic<int> next{0};
    for (int t = 0; t < threads; ++t)
        pool.emplace_back([&] {
            for (int i; (i = next.fetch_add(1)) < n;)
                row(i);
        });
    for (std::thread& t : pool)
        t.join();
    return out;
}

double segmentLengthRatio(Integration integration, double stepScale) {
    return isSplit(integration) ? 0.5 * stepScale : stepScale;
}

} // namespace keylight
