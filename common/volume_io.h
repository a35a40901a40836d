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

/// A NRRD or MetaImage file's header as readVolume would return it, without the voxels: dims
/// (the whole volume's), spacing, type, origin, orientation and space after the reader's axis
/// reorder (docs/model.md "World space"); bytes empty. The data files are not opened.
RawVolume readVolumeHeader(const std::filesystem::path& path);

/// Slices [lo, hi) along index axis `axis` of the volume that readVolume(path) returns (after its
/// axis reorder), bit for bit, for NRRD and MetaImage (docs/model.md "Distributed rendering"):
/// dims are the whole volume's with dims[axis] = hi - lo; spacing, origin, orientation and space
/// the whole volume's. Raw-encoded data (NRRD raw, MetaImage uncompressed; attached, detached or
/// in several files; byte skip, line skip, HeaderSize) is read by pread of the part's bytes only;
/// gzip, bzip2 and zlib data are decoded as a stream of which only the part is kept (the file is
/// read in pieces, twice for a compressed NRRD with byte skip -1); NRRD ascii and hex are parsed
/// whole and the part kept. The size checks are readVolume's (a file that does not match its
/// header fails on every part); the warning about sheared axes is readVolumeHeader's only.
RawVolume readVolumePart(const std::filesystem::path& path, int axis, int lo, int hi);

enum class Compression { None, Gzip };
/// .nrrd writes an attached header; .nhdr writes the header plus NAME.raw (or .raw.gz) beside it.
void writeNrrd(const std::filesystem::path& path, const RawVolume& volume, Compression compression);
/// .mha attached, .mhd plus NAME.raw (or .zraw) beside it.
void writeMetaImage(const std::filesystem::path& path, const RawVolume& volume,
                    Compression compression);
void writeRaw(const std::filesystem::path& path, const RawVolume& volume);

} // namespace keylight
