#pragma once
// Small volumes and transfer functions made in code for the tests.
#include "common/transfer_function.h"
#include "common/volume.h"

#include <cstdint>
#include <functional>
#include <random>

namespace keylight::test {

/// f(x, y, z) evaluated at every voxel.
inline Volume volumeFrom(glm::ivec3 dims, glm::dvec3 spacing,
                         const std::function<float(int, int, int)>& f) {
    Volume v;
    v.dims = dims;
    v.spacing = spacing;
    v.f.resize(std::size_t(dims.x) * dims.y * dims.z);
    for (int z = 0; z < dims.z; ++z)
        for (int y = 0; y < dims.y; ++y)
            for (int x = 0; x < dims.x; ++x)
                v.f[v.index(x, y, z)] = f(x, y, z);
    v.windowLo = 0.0;
    v.windowHi = 1.0;
    v.name = "test volume";
    return v;
}

/// Uniform random voxels in [lo, hi), seeded.
inline Volume randomVolume(glm::ivec3 dims, glm::dvec3 spacing, std::uint32_t seed, float lo = 0.0f,
                           float hi = 1.0f) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> dist(lo, hi);
    return volumeFrom(dims, spacing, [&](int, int, int) { return dist(rng); });
}

/// Smooth random volume: a few random Gaussian blobs, for tests where trilinear noise would
/// dominate.
inline Volume blobVolume(glm::ivec3 dims, glm::dvec3 spacing, std::uint32_t seed, int blobs = 6) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::vector<glm::dvec4> centres;
    for (int i = 0; i < blobs; ++i)
        centres.push_back({u(rng) * dims.x, u(rng) * dims.y, u(rng) * dims.z,
                           (0.15 + 0.15 * u(rng)) * std::min(dims.x, std::min(dims.y, dims.z))});
    return volumeFrom(dims, spacing, [&](int x, int y, int z) {
        double f = 0;
        for (const auto& c : centres) {
            const glm::dvec3 d = glm::dvec3(x + 0.5, y + 0.5, z + 0.5) - glm::dvec3(c);
            f += std::exp(-glm::dot(d, d) / (2 * c.w * c.w));
        }
        return float(std::min(f, 1.0));
    });
}

/// Two-point ramps: colour c0 -> c1 and opacity a0 -> a1 over f in [0, 1].
inline TransferFunction rampTf(glm::dvec3 c0, glm::dvec3 c1, double a0, double a1) {
    TransferFunction tf;
    tf.name = "test ramp";
    tf.domain = TfDomain::Normalized;
    tf.colors = {{0.0, c0}, {1.0, c1}};
    tf.opacity = {{0.0, a0}, {1.0, a1}};
    return tf;
}

/// Constant colour and opacity.
inline TransferFunction constantTf(glm::dvec3 c, double a) {
    return rampTf(c, c, a, a);
}

} // namespace keylight::test
