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

/// The scalar types the readers accept. Every one is normalized to float f (M2) before it reaches
/// a renderer, so the device never sees the stored type.
enum class VoxelType { UInt8, UInt16, Int16, Float32, Int8, Int32, UInt32, Float64 };

/// Every voxel type, in the order the messages list them.
inline constexpr VoxelType kVoxelTypes[] = {
    VoxelType::Int8,  VoxelType::UInt8,  VoxelType::Int16,   VoxelType::UInt16,
    VoxelType::Int32, VoxelType::UInt32, VoxelType::Float32, VoxelType::Float64};

/// Size of one voxel of the type in bytes.
std::size_t voxelSize(VoxelType type);
/// "int8", "uint8", "int16", "uint16", "int32", "uint32", "float32", "float64".
const char* voxelTypeName(VoxelType type);
/// The names above joined by ", " (for messages).
std::string voxelTypeList();
/// Parses the names above; nullopt for anything else.
std::optional<VoxelType> parseVoxelType(const std::string& name);

/// Voxels exactly as stored, in native byte order, x fastest (M1).
struct RawVolume {
    glm::ivec3 dims{0};
    glm::dvec3 spacing{1.0};
    VoxelType type = VoxelType::UInt8;
    std::vector<std::uint8_t> bytes; ///< dims.x*dims.y*dims.z*voxelSize(type) bytes
    std::string source;              ///< file it came from, for messages
    /// World position of the centre of voxel (0, 0, 0) after the reader reordered the voxels so
    /// that index axis k runs along +world axis k (docs/model.md "World space").
    glm::dvec3 origin{0.0};
    /// World direction (unit) of index axes x, y, z, as columns: identity unless the file's
    /// directions are oblique, then the rotation left after the reorder (docs/model.md "World
    /// space and orientation"). world(voxel i) = origin + orientation * (i * spacing).
    glm::dmat3 orientation{1.0};
    /// The world frame: "LPS" (MetaImage; NRRD LPS, RAS or LAS converted), NRRD's own
    /// "scanner-xyz", "3d-right-handed", "3d-left-handed", or "unnamed"/"space dimension 3";
    /// empty when the header gave no orientation (raw files, NRRD with spacings only).
    std::string space;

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
    double windowLo = 0.0;       ///< raw value that maps to f = 0
    double windowHi = 1.0;       ///< raw value that maps to f = 1
    bool windowFromData = false; ///< the window is the data's own min..max (M2, not a --window)
    std::string name;
    /// Index-to-world rotation (RawVolume::orientation): both renderers turn the world-space
    /// camera and lights into the box's own frame with its transpose (docs/model.md "World space").
    glm::dmat3 orientation{1.0};
    glm::dvec3 origin{0.0}; ///< world centre of voxel (0, 0, 0) (RawVolume::origin)
    std::string space;      ///< world frame name (RawVolume::space); empty: none given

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
/// uint8 data with at most kFewValues distinct values (a mask or label map) also gets its min..max,
/// so a 0/1 mask is not rendered as f in {0, 1/255}. Arithmetic is in double; f is stored as
/// float, so any type keeps 24 bits of the window's range. Throws InputError naming the first
/// NaN/Inf voxel.
inline constexpr int kFewValues = 16;
Volume normalize(const RawVolume& raw, std::optional<glm::dvec2> window = std::nullopt);
/// normalize() without f (left empty): the checks, the window and the metadata, for data that
/// goes to the device in its own type (host/device_data.h).
Volume normalizedWindow(const RawVolume& raw, std::optional<glm::dvec2> window = std::nullopt);

/// The world-space bounding box [lo, hi] of the volume's box (voxel faces, not centres): origin
/// and orientation applied, so an oblique volume gives the box around its rotated box.
struct WorldBox {
    glm::dvec3 lo, hi;
};
WorldBox worldBox(const Volume& volume);
/// Largest angle in degrees between an index axis and the world axis of the same number (0 for a
/// volume whose directions lie along the world axes).
double obliqueDegrees(const Volume& volume);

/// A volume made in memory from a function, for tests and the built-in scene.
Volume makeVolume(glm::ivec3 dims, glm::dvec3 spacing, std::vector<float> f, std::string name);

/// Every stride-th voxel per axis (from voxel 0), the spacing times stride so the box keeps its
/// size within a voxel; everything else as `full`. For quick reference renders of big volumes.
Volume decimated(const Volume& full, int stride);

} // namespace keylight
