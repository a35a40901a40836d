#pragma once
// Small in-memory volumes and transfer tables for the reference renderer's tests.
#include "common/transfer_function.h"
#include "common/volume.h"

#include <cstdint>
#include <functional>
#include <glm/glm.hpp>
#include <string>
#include <vector>

namespace keylight::test {

/// A volume with f(x, y, z) given per voxel index.
inline Volume volumeFrom(glm::ivec3 dims, glm::dvec3 spacing,
                         const std::function<float(int, int, int)>& f,
                         const std::string& name = "test") {
    std::vector<float> values(std::size_t(dims.x) * dims.y * dims.z);
    std::size_t i = 0;
    for (int z = 0; z < dims.z; ++z)
        for (int y = 0; y < dims.y; ++y)
            for (int x = 0; x < dims.x; ++x)
                values[i++] = f(x, y, z);
    return makeVolume(dims, spacing, std::move(values), name);
}

/// Deterministic values in [0, 1) from a voxel index (a hash, not a generator, so any subset of
/// voxels can be rebuilt after transposing).
inline float hashNoise(int x, int y, int z) {
    std::uint32_t h =
        std::uint32_t(x) * 73856093u ^ std::uint32_t(y) * 19349663u ^ std::uint32_t(z) * 83492791u;
    h ^= h >> 13;
    h *= 0x5bd1e995u;
    h ^= h >> 15;
    return float(h & 0xffffu) / 65536.0f;
}

/// hashNoise on a grid.
inline Volume noiseVolume(glm::ivec3 dims, glm::dvec3 spacing) {
    return volumeFrom(dims, spacing, hashNoise, "noise");
}

/// A table of kTransferTableSize entries, entry i from fn(f_i), f_i = i / (N - 1).
inline std::vector<glm::vec4> tableFrom(const std::function<glm::vec4(double)>& fn) {
    std::vector<glm::vec4> table(kTransferTableSize);
    for (int i = 0; i < kTransferTableSize; ++i)
        table[i] = fn(double(i) / double(kTransferTableSize - 1));
    return table;
}

/// The same colour and opacity for every f.
inline std::vector<glm::vec4> constantTable(glm::vec3 colour, float alpha) {
    return tableFrom([=](double) { return glm::vec4(colour, alpha); });
}

/// Opacity rising linearly with f up to maxAlpha; colour from blue-ish (f = 0) to orange (f = 1).
inline std::vector<glm::vec4> rampTable(float maxAlpha) {
    return tableFrom([=](double f) {
        const float t = float(f);
        return glm::vec4(0.2f + 0.8f * t, 0.5f, 0.9f - 0.7f * t, maxAlpha * t);
    });
}

} // namespace keylight::test
