#pragma once
// Volume files: NRRD (.nrrd attached, .nhdr detached; raw and gzip), MetaImage (.mhd/.mha; raw
// and zlib), and headerless raw with the layout given by the caller.
#include "common/volume.h"

#include <filesystem>
#include <optional>

namespace keylight {

/// Layout of a headerless raw file (from --dims/--type/--spacing).
struct RawLayout {
    glm::ivec3 dims{0};
    VoxelType type = VoxelType::UInt8;
    glm::dvec3 spacing{1.0};
    bool bigEndian = false;
};

/// Reads by extension (.nrrd, .nhdr, .mhd, .mha; anything else needs a layout). Every error is an
/// InputError naming the file and what was expected.
RawVolume readVolume(const std::filesystem::path& path,
                     const std::optional<RawLayout>& rawLayout = std::nullopt);
RawVolume readNrrd(const std::filesystem::path& path);
RawVolume readMetaImage(const std::filesystem::path& path);
RawVolume readRaw(const std::filesystem::path& path, const RawLayout& layout);

enum class Compression { None, Gzip };
/// .nrrd writes an attached header; .nhdr writes the header plus NAME.raw (or .raw.gz) beside it.
void writeNrrd(const std::filesystem::path& path, const RawVolume& volume, Compression compression);
/// .mha attached, .mhd plus NAME.raw (or .zraw) beside it.
void writeMetaImage(const std::filesystem::path& path, const RawVolume& volume,
                    Compression compression);
void writeRaw(const std::filesystem::path& path, const RawVolume& volume);

} // namespace keylight
