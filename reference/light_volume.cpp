// The key light's light volume (M10-M16): a slice-by-slice sweep along the axis closest to the
// light direction, either the paper's scattering-only recurrence (M13, M14) or the RDRS10 split
// into a hard direct term and the scattered term (M15). docs/model.md "Light volume".
#include "common/error.h"
#include "reference/detail.h"
#include "reference/reference_renderer.h"

#include <algorithm>
#include <cmath>
#include <utility>

namespace keylight::reference {

namespace {

using detail::GridGeometry;

// Axes and offsets of the sweep (M11) for a light grid.
struct Sweep {
    int k = 0, u = 1, v = 2; ///< propagation axis and the two lateral axes, in increasing order
    glm::dvec2 offset{0.0};  ///< o: lateral shift per slice, in cells
    int step = 1;            ///< +1: increasing k-index
    double lengthRatio = 1;  ///< Delta_l / Delta0
};

// The axis of the single sweep (M11): largest |w_i|, ties to the lowest index.
int dominantAxis(const glm::dvec3& w) {
    int k = 0;
    for (int a = 1; a < 3; ++a)
        if (std::abs(w[a]) > std::abs(w[k]))
            k = a; // strict: ties go to the lowest axis index
    return k;
}

// Axis blending (docs/model.md): s_i = smoothstep((r_i - rho0) / (1 - rho0)), r_i = |w_i| / max|w|,
// W_i = s_i / sum s.
glm::dvec3 blendWeights(const glm::dvec3& w) {
    const double rho0 = 0.75;
    const double largest = std::max({std::abs(w.x), std::abs(w.y), std::abs(w.z)});
    glm::dvec3 s;
    double sum = 0.0;
    for (int i = 0; i < 3; ++i) {
        double x = (std::abs(w[i]) / largest - rho0) / (1.0 - rho0);
        x = x < 0.0 ? 0.0 : (x > 1.0 ? 1.0 : x);
        s[i] = x * x * (3.0 - 2.0 * x);
        sum += s[i];
    }
    return s / sum;
}

Sweep makeSweep(const GridGeometry& grid, const glm::dvec3& omega, double referenceStep, int k) {
    Sweep s;
    const glm::dvec3 w = omega / grid.cell;
    s.k = k;
    s.u = s.k == 0 ? 1 : 0;
    s.v = s.k == 2 ? 1 : 2;
    s.offset = {w[s.u] / std::abs(w[s.k]), w[s.v] / std::abs(w[s.k])};
    s.step = w[s.k] >= 0.0 ? 1 : -1;
    s.lengthRatio = grid.cell[s.k] / std::abs(omega[s.k]) / referenceStep;
    return s;
}

// One slice of the light grid, indexed (a, b) along (u, v).
struct Slice {
    int mu = 0, mv = 0;
    std::vector<glm::dvec3> values;

    Slice(int uCells, int vCells, glm::dvec3 fill)
        : mu(uCells), mv(vCells), values(std::size_t(uCells) * std::size_t(vCells), fill) {}
    glm::dvec3& at(int a, int b) { return values[std::size_t(b) * mu + a]; }

    // Bilinear read at continuous cell indices; corners outside the slice see the border value
    // I, so no shadow is dragged in from beyond the box (M12).
    glm::dvec3 bilinear(glm::dvec2 q, const glm::dvec3& border) const {
        const double fa = std::floor(q.x), fb = std::floor(q.y);
        const int a0 = int(fa), b0 = int(fb);
        const double wa = q.x - fa, wb = q.y - fb;
        auto corner = [&](int a, int b) {
            if (a < 0 || a >= mu || b < 0 || b >= mv)
                return border;
            return values[std::size_t(b) * mu + a];
        };
        return (1.0 - wa) * (1.0 - wb) * corner(a0, b0) + wa * (1.0 - wb) * corner(a0 + 1, b0) +
               (1.0 - wa) * wb * corner(a0, b0 + 1) + wa * wb * corner(a0 + 1, b0 + 1);
    }
};

// Everything a tap needs to know about the medium.
struct Medium {
    const Volume& volume;
    const TransferTable& table;
    GridGeometry data;
    GridGeometry light;
    double chroma;

    // Data classification at continuous light-cell indices (q along u, v; slice index along k).
    detail::Classification classifyAt(const Sweep& s, glm::dvec2 q, int slice) const {
        glm::dvec3 index;
        index[s.u] = q.x;
        index[s.v] = q.y;
        index[s.k] = double(slice);
        const glm::dvec3 p = (index + 0.5) * light.cell - light.halfExtent;
        if (!detail::insideBox(p, data.halfExtent))
            return {glm::dvec3(0.0), 0.0};
        return detail::classify(table, detail::sampleScalar(volume, data, p));
    }

    // tau of M14 for one slice-to-slice path: colours the material lacks are absorbed more.
    glm::dvec3 transmittance(const detail::Classification& m, double lengthRatio) const {
        const double logT = lengthRatio * detail::logTransmittancePerReferenceStep(m.alpha);
        glm::dvec3 tau;
        for (int ch = 0; ch < 3; ++ch)
            tau[ch] = std::exp((1.0 + chroma * (1.0 - m.color[ch])) * logT);
        return tau;
    }
};

double binomial(int t) {
    return t == 0 ? 2.0 : 1.0;
}

// One sweep along s.k: L of every light cell (M12-M15).
std::vector<glm::dvec3> sweepLight(const Medium& medium, const Sweep& s,
                                   const glm::dvec3& intensity, const LightVolumeParams& params,
                                   Propagation propagation, int threads) {
    const GridGeometry& grid = medium.light;
    const int mk = grid.dims[s.k], mu = grid.dims[s.u], mv = grid.dims[s.v];
    const bool rdrs10 = propagation == Propagation::RDRS10;
    const double beta = params.rdrsBeta;

    double weight[3][3];
    for (int tu = -1; tu <= 1; ++tu)
        for (int tv = -1; tv <= 1; ++tv)
            weight[tu + 1][tv + 1] = params.softness * binomial(tu) * binomial(tv) / 16.0 +
                                     (1.0 - params.softness) * (tu == 0 && tv == 0 ? 1.0 : 0.0);

    std::vector<glm::dvec3> L(std::size_t(grid.dims.x) * grid.dims.y * grid.dims.z, intensity);

    auto store = [&](int slice, const Slice& scattered, const Slice& direct) {
        for (int b = 0; b < mv; ++b)
            for (int a = 0; a < mu; ++a) {
                glm::ivec3 cell;
                cell[s.k] = slice;
                cell[s.u] = a;
                cell[s.v] = b;
                const std::size_t i = std::size_t(b) * mu + a;
                L[grid.index(cell.x, cell.y, cell.z)] =
                    rdrs10 ? (1.0 - beta) * direct.values[i] + beta * scattered.values[i]
                           : scattered.values[i];
            }
    };

    // The entry slice holds I (M12); for RDRS10 both recurrences start there.
    Slice prevS(mu, mv, intensity), prevD(mu, mv, intensity);
    Slice curS = prevS, curD = prevD;
    int prevSlice = s.step > 0 ? 0 : mk - 1;
    store(prevSlice, prevS, prevD);

    // Tap t of cell (a, b) is tap (0, 0) of cell (a + t_u, b + t_v), so each slice first
    // attenuates the previous slice's light once per tap point q = (a', b') - o of the lattice
    // a' in [-1, mu], b' in [-1, mv], then blurs those products (M13).
    const int lu = mu + 2, lv = mv + 2;
    std::vector<glm::dvec3> scatteredIn(std::size_t(lu) * lv);
    std::vector<glm::dvec3> directIn(rdrs10 ? std::size_t(lu) * lv : 0);
    auto lattice = [&](int a, int b) { return std::size_t(b + 1) * lu + std::size_t(a + 1); };

    for (int step = 1; step < mk; ++step) {
        const int slice = prevSlice + s.step;
        // A slice depends only on the previous one: rows in parallel.
        detail::parallelFor(lv, threads, [&](int row) {
            const int b = row - 1;
            for (int a = -1; a <= mu; ++a) {
                const glm::dvec2 q = glm::dvec2(a, b) - s.offset;
                const detail::Classification m = medium.classifyAt(s, q, prevSlice);
                scatteredIn[lattice(a, b)] =
                    prevS.bilinear(q, intensity) * medium.transmittance(m, s.lengthRatio);
                if (rdrs10) // M15's direct term: one grey tap, a hard shadow
                    directIn[lattice(a, b)] =
                        prevD.bilinear(q, intensity) *
                        (1.0 - detail::correctedOpacity(m.alpha, s.lengthRatio));
            }
        });
        detail::parallelFor(mv, threads, [&](int b) {
            for (int a = 0; a < mu; ++a) {
                glm::dvec3 sum(0.0);
                for (int tu = -1; tu <= 1; ++tu)
                    for (int tv = -1; tv <= 1; ++tv)
                        sum += weight[tu + 1][tv + 1] * scatteredIn[lattice(a + tu, b + tv)];
                curS.at(a, b) = sum;
                if (rdrs10)
                    curD.at(a, b) = directIn[lattice(a, b)];
            }
        });
        store(slice, curS, curD);
        std::swap(prevS, curS);
        std::swap(prevD, curD);
        prevSlice = slice;
    }
    return L;
}

} // namespace

LightVolume lightVolume(const Volume& volume, const TransferFunction& tf, const KeyLight& keyLight,
                        const LightVolumeParams& params, Propagation propagation, int threads) {
    detail::checkVolume(volume);
    return lightVolume(volume, transferTable(tf, volume), keyLight, params, propagation, threads);
}

LightVolume lightVolume(const Volume& volume, const std::vector<glm::vec4>& tfTable,
                        const KeyLight& keyLight, const LightVolumeParams& params,
                        Propagation propagation, int threads) {
    return lightVolume(volume, fromSharedTable(tfTable), keyLight, params, propagation, threads);
}

LightVolume lightVolume(const Volume& volume, const TransferTable& tfTable,
                        const KeyLight& keyLight, const LightVolumeParams& params,
                        Propagation propagation, int threads) {
    detail::checkVolume(volume);
    detail::checkTable(tfTable);
    const auto unit = unitDirection(keyLight.direction);
    KEYLIGHT_CHECK(unit.has_value(), "reference light volume: zero or non-finite direction");

    const Medium medium{volume, tfTable, detail::dataGrid(volume),
                        detail::lightGrid(volume, params.scale), params.chroma};
    const glm::dvec3 omega = detail::toBoxFrame(volume, *unit); // the sweep is in index space
    const glm::dvec3 w = omega / medium.light.cell;
    LightVolume result;
    result.dims = medium.light.dims;
    if (!params.axisBlend) {
        result.L = sweepLight(
            medium, makeSweep(medium.light, omega, volume.referenceStep(), dominantAxis(w)),
            keyLight.intensity, params, propagation, threads);
        return result;
    }
    // Axis blending: L = sum over the axes of non-zero weight of W_k times the sweep along k.
    const glm::dvec3 weight = blendWeights(w);
    result.L.assign(std::size_t(result.dims.x) * result.dims.y * result.dims.z, glm::dvec3(0.0));
    for (int k = 0; k < 3; ++k) {
        if (!(weight[k] > 0.0))
            continue;
        const std::vector<glm::dvec3> L =
            sweepLight(medium, makeSweep(medium.light, omega, volume.referenceStep(), k),
                       keyLight.intensity, params, propagation, threads);
        for (std::size_t i = 0; i < L.size(); ++i)
            result.L[i] += weight[k] * L[i];
    }
    return result;
}

} // namespace keylight::reference
