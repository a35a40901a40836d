#pragma once
// Volumes as read from disk (RawVolume) and as rendered (Volume: normalized scalar f, METHOD
// M1/M2).
#include <cstddef>
#include <cstdint>
#include <glm/glm.hpp>
#include <optional>
#include <string>
#include <vector>

namespace keylight {

enum class VoxelType { UInt8, UInt16, Int16, Float32 };

/// Size of one voxel of the type in bytes.
std::size_t voxelSize(VoxelType type);
/// "uint8", "uint16", "int16", "float32".
const char* voxelTypeName(VoxelType type);
/// Parses the names above; nullopt for anything else.
std::optional<VoxelType> parseVoxelType(const std::string& name);

/// Voxels exactly as stored, in native byte order, x fastest (M1).
struct RawVolume {
    glm::ivec3 dims{0};
    glm::dvec3 spacing{1.0};
    VoxelType type = VoxelType::UInt8;
    std::vector<std::uint8_t> bytes; ///< dims.x*dims.y*dims.z*voxelSize(type) bytes
    std::string source;              ///< file it came from, for messages

    std::size_t voxelCount() const {
        return std::size_t(dims.x) * std::size_t(dims.y) * std::size_t(dims.z);
    }
    /// Voxel i as double, whatever the type.
    double value(std::size_t i) const;
};

/// Normalized scalar volume f in [0, 1] (M2), x fastest.
struct Volume {
    glm::ivec3 dims{0};
    glm::dvec3 spacing{1.0};
    std::vector<float> f;
    double windowLo = 0.0; ///< raw value that maps to f = 0
    double windowHi = 1.0; ///< raw value that maps to f = 1
    std::string name;

    std::size_t voxelCount() const {
        return std::size_t(dims.x) * std::size_t(dims.y) * std::size_t(dims.z);
    }
    std::size_t index(int x, int y, int z) const {
        return (std::size_t(z) * std::size_t(dims.y) + std::size_t(y)) * std::size_t(dims.x) +
               std::size_t(x);
    }
    float at(int x, int y, int z) const { return f[index(x, y, z)]; }
    /// Physical extent n*s of the box (M1), centred at the origin.
    glm::dvec3 extent() const { return glm::dvec3(dims) * spacing; }
    /// Smallest spacing: the reference step Delta0 (M4).
    double referenceStep() const { return std::min(spacing.x, std::min(spacing.y, spacing.z)); }
};

/// M2: uint8 / 255; other types through [lo, hi] (default: the data's min and max), clamped.
/// Throws InputError naming the first NaN/Inf voxel.
Volume normalize(const RawVolume& raw, std::optional<glm::dvec2> window = std::nullopt);

/// A volume made in memory from a function, for tests and the built-in scene.
Volume makeVolume(glm::ivec3 dims, glm::dvec3 spacing, std::vector<float> f, std::string name);

} // namespace keylight
