// Issue 14: a rank of a distributed render reads only its part of a NRRD or MetaImage file
// (readVolumePart). The oracle is the whole read: every part must be, bit for bit, the slices of
// readVolume's volume (after its axis reorder), for every axis, every rank of 1..4 ranks (sizes
// they do not divide), raw, gzip, bzip2 and ascii NRRD with line and byte skip (-1 included),
// multi-file data, MetaImage raw, HeaderSize and zlib, big-endian data, and flipped, permuted and
// oblique axes. Every file is generated here.
#include "common/volume_io.h"
#include "tests/io/io_test_util.h"
#include "tests/support/bzip.h"
#include "tests/support/deflate.h"
#include "tests/support/test_support.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <optional>

using namespace keylight;
using namespace keylight::test;
namespace fs = std::filesystem;

namespace {

// Slices [lo, hi) along `axis` of v.
RawVolume crop(const RawVolume& v, int axis, int lo, int hi) {
    RawVolume out = v;
    out.dims[axis] = hi - lo;
    const std::size_t w = voxelSize(v.type);
    out.bytes.clear();
    for (int z = 0; z < out.dims.z; ++z)
        for (int y = 0; y < out.dims.y; ++y)
            for (int x = 0; x < out.dims.x; ++x) {
                glm::ivec3 p(x, y, z);
                p[axis] += lo;
                const std::size_t i =
                    (std::size_t(p.z) * std::size_t(v.dims.y) + std::size_t(p.y)) *
                        std::size_t(v.dims.x) +
                    std::size_t(p.x);
                out.bytes.insert(out.bytes.end(), v.bytes.begin() + std::ptrdiff_t(i * w),
                                 v.bytes.begin() + std::ptrdiff_t((i + 1) * w));
            }
    return out;
}

// Every part of `path` against the whole read: along each axis, each rank's slices (one ghost
// layer each side) for 1..4 ranks, and the first and last slice alone.
void checkParts(const fs::path& path) {
    INFO("file " << path.filename().string());
    const RawVolume whole = readVolume(path);
    const RawVolume header = readVolumeHeader(path);
    CHECK(header.bytes.empty());
    CHECK(header.dims == whole.dims);
    CHECK(header.spacing == whole.spacing);
    CHECK(header.type == whole.type);
    CHECK(header.orientation == whole.orientation);
    CHECK(header.origin == whole.origin);
    CHECK(header.space == whole.space);
    int checked = 0;
    for (int axis = 0; axis < 3; ++axis) {
        const int n = whole.dims[axis];
        std::vector<std::pair<int, int>> ranges = {{0, 1}, {n - 1, n}};
        for (int ranks = 1; ranks <= 4; ++ranks)
            for (int r = 0; r < ranks; ++r) {
                const int base = n / ranks, extra = n % ranks;
                const int z0 = r * base + std::min(r, extra);
                const int z1 = z0 + base + (r < extra ? 1 : 0);
                if (z1 > z0)
                    ranges.emplace_back(std::max(0, z0 - 1), std::min(n, z1 + 1));
            }
        for (const auto& [lo, hi] : ranges) {
            INFO("axis " << axis << " slices " << lo << ".." << hi - 1);
            const RawVolume part = readVolumePart(path, axis, lo, hi);
            const RawVolume want = crop(whole, axis, lo, hi);
            REQUIRE(part.dims == want.dims);
            REQUIRE(part.bytes == want.bytes);
            CHECK(part.type == whole.type);
            CHECK(part.spacing == whole.spacing);
            CHECK(part.orientation == whole.orientation);
            CHECK(part.origin == whole.origin);
            ++checked;
        }
    }
    CHECK(checked > 3 * 10);
}

std::vector<std::uint8_t> cut(const std::vector<std::uint8_t>& v, std::size_t from,
                              std::size_t count) {
    return std::vector<std::uint8_t>(v.begin() + std::ptrdiff_t(from),
                                     v.begin() + std::ptrdiff_t(from + count));
}

std::vector<std::uint8_t> prefixed(const std::string& prefix, std::vector<std::uint8_t> v) {
    v.insert(v.begin(), prefix.begin(), prefix.end());
    return v;
}

std::string vec(glm::dvec3 v) {
    char buf[128];
    std::snprintf(buf, sizeof buf, "(%.17g,%.17g,%.17g)", v.x, v.y, v.z);
    return buf;
}

// 7 x 5 x 6 voxels: no axis divided by 2, 3 and 4 ranks alike.
const glm::ivec3 kDims{7, 5, 6};
const std::string kSizes = "sizes: 7 5 6\n";

std::string nrrdHead(const std::string& type, const std::string& fields) {
    return "NRRD0004\ntype: " + type + "\ndimension: 3\n" + kSizes + fields;
}

} // namespace

TEST_CASE("a NRRD part equals the slices of the whole read: raw, gzip, bzip2, ascii, skips",
          "[io][part][nrrd]") {
    const fs::path dir = scratchDir("io_part_nrrd");
    const RawVolume v = makeTestVolume(VoxelType::UInt16, kDims);
    const std::string head = nrrdHead("ushort", "spacings: 0.5 1.25 2\nendian: little\n");
    SECTION("raw, attached") {
        writeBytes(dir / "raw.nrrd", v.bytes, head + "encoding: raw\n\n");
        checkParts(dir / "raw.nrrd");
    }
    SECTION("raw, detached, line skip and byte skip") {
        writeBytes(dir / "skip.raw", prefixed("two\nlines\nXYZ", v.bytes));
        writeText(dir / "skip.nhdr",
                  head + "encoding: raw\nline skip: 2\nbyte skip: 3\ndata file: skip.raw\n");
        checkParts(dir / "skip.nhdr");
    }
    SECTION("raw, byte skip -1 (the data ends the file)") {
        writeBytes(dir / "tail.raw", prefixed("some header of unknown length", v.bytes));
        writeText(dir / "tail.nhdr", head + "encoding: raw\nbyte skip: -1\ndata file: tail.raw\n");
        checkParts(dir / "tail.nhdr");
    }
    SECTION("gzip, attached; gzip with byte skip in decoded bytes; byte skip -1") {
        writeBytes(dir / "gz.nrrd", deflated(v.bytes, true), head + "encoding: gzip\n\n");
        checkParts(dir / "gz.nrrd");
        writeBytes(dir / "gzskip.gz", deflated(prefixed("12345", v.bytes), true));
        writeText(dir / "gzskip.nhdr",
                  head + "encoding: gzip\nbyte skip: 5\ndata file: gzskip.gz\n");
        checkParts(dir / "gzskip.nhdr");
        writeText(dir / "gztail.nhdr",
                  head + "encoding: gzip\nbyte skip: -1\ndata file: gzskip.gz\n");
        checkParts(dir / "gztail.nhdr");
    }
    SECTION("bzip2") {
        writeBytes(dir / "bz.nrrd", bzipped(v.bytes), head + "encoding: bzip2\n\n");
        checkParts(dir / "bz.nrrd");
    }
    SECTION("ascii") {
        std::string text;
        for (std::size_t i = 0; i < v.voxelCount(); ++i)
            text += std::to_string(int(v.value(i))) + (i % 7 == 6 ? "\n" : " ");
        writeText(dir / "text.nrrd", head + "encoding: ascii\n\n" + text);
        checkParts(dir / "text.nrrd");
    }
    SECTION("big-endian float64") {
        RawVolume d = makeTestVolume(VoxelType::Float64, kDims);
        std::vector<std::uint8_t> big = d.bytes;
        for (std::size_t i = 0; i < big.size(); i += 8)
            std::reverse(big.begin() + std::ptrdiff_t(i), big.begin() + std::ptrdiff_t(i + 8));
        writeBytes(dir / "big.nrrd", big, nrrdHead("double", "endian: big\nencoding: raw\n\n"));
        checkParts(dir / "big.nrrd");
        CHECK(readVolume(dir / "big.nrrd").bytes == d.bytes);
    }
}

TEST_CASE("a part of multi-file data: NRRD LIST and patterns, MetaImage LIST",
          "[io][part][multi]") {
    const fs::path dir = scratchDir("io_part_multi");
    const RawVolume v = makeTestVolume(VoxelType::Int16, kDims);
    const std::size_t row = 7 * 2, sliceBytes = 7 * 5 * 2;
    SECTION("NRRD: one raw slice per file (pattern), one gzip row per file (LIST 1)") {
        for (int z = 0; z < 6; ++z)
            writeBytes(dir / ("s" + std::to_string(z) + ".raw"),
                       cut(v.bytes, z * sliceBytes, sliceBytes));
        writeText(dir / "p.nhdr", nrrdHead("short", "endian: little\nencoding: raw\n"
                                                    "data file: s%d.raw 0 5 1 2\n"));
        checkParts(dir / "p.nhdr");
        std::string list;
        for (int r = 0; r < 30; ++r) {
            const std::string name = "r" + std::to_string(r) + ".gz";
            writeBytes(dir / name, deflated(cut(v.bytes, r * row, row), true));
            list += name + "\n";
        }
        writeText(dir / "l.nhdr", nrrdHead("short", "endian: little\nencoding: gzip\n"
                                                    "data file: LIST 1\n" +
                                                        list));
        checkParts(dir / "l.nhdr");
    }
    SECTION("MetaImage: LIST of slices with HeaderSize") {
        std::string list;
        for (int z = 0; z < 6; ++z) {
            const std::string name = "m" + std::to_string(z) + ".raw";
            writeBytes(dir / name, cut(v.bytes, z * sliceBytes, sliceBytes), "HDR!");
            list += name + "\n";
        }
        writeText(dir / "l.mhd", "ObjectType = Image\nNDims = 3\nDimSize = 7 5 6\n"
                                 "ElementType = MET_SHORT\nHeaderSize = 4\n"
                                 "ElementDataFile = LIST\n" +
                                     list);
        checkParts(dir / "l.mhd");
    }
}

TEST_CASE("a MetaImage part equals the slices of the whole read: raw, HeaderSize, zlib",
          "[io][part][metaimage]") {
    const fs::path dir = scratchDir("io_part_meta");
    const RawVolume v = makeTestVolume(VoxelType::UInt8, kDims);
    const std::string head = "ObjectType = Image\nNDims = 3\nDimSize = 7 5 6\n"
                             "ElementSpacing = 1 0.8 1.3\nElementType = MET_UCHAR\n";
    writeBytes(dir / "a.mha", v.bytes, head + "ElementDataFile = LOCAL\n");
    checkParts(dir / "a.mha");
    writeBytes(dir / "h.raw", prefixed("0123456789", v.bytes));
    writeText(dir / "h.mhd", head + "HeaderSize = 10\nElementDataFile = h.raw\n");
    checkParts(dir / "h.mhd");
    writeText(dir / "t.mhd", head + "HeaderSize = -1\nElementDataFile = h.raw\n");
    checkParts(dir / "t.mhd");
    writeBytes(dir / "z.mha", deflated(v.bytes, false),
               head + "CompressedData = True\nElementDataFile = LOCAL\n");
    checkParts(dir / "z.mha");
    RawVolume w = makeTestVolume(VoxelType::Float32, kDims);
    std::vector<std::uint8_t> msb = w.bytes;
    for (std::size_t i = 0; i < msb.size(); i += 4)
        std::reverse(msb.begin() + std::ptrdiff_t(i), msb.begin() + std::ptrdiff_t(i + 4));
    writeBytes(dir / "msb.mha", msb,
               "ObjectType = Image\nNDims = 3\nDimSize = 7 5 6\nElementType = MET_FLOAT\n"
               "BinaryDataByteOrderMSB = True\nElementDataFile = LOCAL\n");
    checkParts(dir / "msb.mha");
}

TEST_CASE("a part of a flipped, permuted or oblique file is the part of the reordered volume",
          "[io][part][orientation]") {
    const fs::path dir = scratchDir("io_part_orientation");
    const RawVolume v = makeTestVolume(VoxelType::UInt16, kDims);
    const int perms[6][3] = {{0, 1, 2}, {1, 0, 2}, {2, 0, 1}, {0, 2, 1}, {1, 2, 0}, {2, 1, 0}};
    const glm::dvec3 spacing(0.5, 1.25, 2.0);
    int k = 0;
    for (const auto& perm : perms)
        for (int flips : {0, 1, 6, 7}) {
            // File axis i steps along world axis perm[i], reversed where its flip bit is set.
            glm::dvec3 dirs[3];
            for (int i = 0; i < 3; ++i) {
                dirs[i] = glm::dvec3(0.0);
                dirs[i][perm[i]] = ((flips >> i) & 1 ? -1.0 : 1.0) * spacing[i];
            }
            INFO("perm " << perm[0] << perm[1] << perm[2] << " flips " << flips);
            const std::string name = "o" + std::to_string(k++);
            const std::string space =
                "space: left-posterior-superior\nspace directions: " + vec(dirs[0]) + " " +
                vec(dirs[1]) + " " + vec(dirs[2]) + "\nspace origin: (1,2,3)\nendian: little\n";
            writeBytes(dir / (name + ".nrrd"), v.bytes,
                       nrrdHead("ushort", space + "encoding: raw\n\n"));
            checkParts(dir / (name + ".nrrd"));
            writeBytes(dir / (name + "gz.nrrd"), deflated(v.bytes, true),
                       nrrdHead("ushort", space + "encoding: gzip\n\n"));
            checkParts(dir / (name + "gz.nrrd"));
            std::string m;
            for (int i = 0; i < 3; ++i)
                for (int j = 0; j < 3; ++j)
                    m += std::to_string(dirs[i][j] / spacing[i]) + " ";
            writeBytes(dir / (name + ".mha"), v.bytes,
                       "ObjectType = Image\nNDims = 3\nTransformMatrix = " + m +
                           "\nElementSpacing = 0.5 1.25 2\nDimSize = 7 5 6\n"
                           "ElementType = MET_USHORT\nElementDataFile = LOCAL\n");
            checkParts(dir / (name + ".mha"));
        }
    // Oblique: the axes rotated 25 degrees about (1, 2, 3), then permuted: the nearest index
    // axes are reordered, the rest kept as the orientation.
    const glm::dvec3 a = glm::normalize(glm::dvec3(1, 2, 3));
    const double c = std::cos(0.4363323129985824), s = std::sin(0.4363323129985824);
    auto rotate = [&](glm::dvec3 x) {
        return x * c + glm::cross(a, x) * s + a * glm::dot(a, x) * (1 - c);
    };
    const std::string dirs =
        vec(rotate({0, 0.5, 0})) + " " + vec(rotate({-1.25, 0, 0})) + " " + vec(rotate({0, 0, 2}));
    writeBytes(dir / "oblique.nrrd", v.bytes,
               nrrdHead("ushort", "space: RAS\nspace directions: " + dirs +
                                      "\nendian: little\nencoding: raw\n\n"));
    checkParts(dir / "oblique.nrrd");
    CHECK(readVolumeHeader(dir / "oblique.nrrd").orientation != glm::dmat3(1.0));
}

TEST_CASE("a part outside the volume, or of a file that does not match its header, is refused",
          "[io][part][bad-input]") {
    const fs::path dir = scratchDir("io_part_bad");
    const RawVolume v = makeTestVolume(VoxelType::UInt16, kDims);
    writeBytes(dir / "ok.nrrd", v.bytes, nrrdHead("ushort", "endian: little\nencoding: raw\n\n"));
    CHECK_THROWS_WITH(readVolumePart(dir / "ok.nrrd", 2, 3, 7), Catch::Contains("outside"));
    // Truncated: every part fails, as the whole read does (not only the parts past the end).
    writeBytes(dir / "cut.nrrd", cut(v.bytes, 0, v.bytes.size() - 10),
               nrrdHead("ushort", "endian: little\nencoding: raw\n\n"));
    requireInputError([&] { readVolumePart(dir / "cut.nrrd", 2, 0, 2); },
                      {"cut.nrrd", "truncated"});
    writeBytes(dir / "cut.mha", cut(deflated(v.bytes, false), 0, 40),
               "ObjectType = Image\nNDims = 3\nDimSize = 7 5 6\nElementType = MET_USHORT\n"
               "CompressedData = True\nElementDataFile = LOCAL\n");
    requireInputError([&] { readVolumePart(dir / "cut.mha", 0, 0, 2); }, {"cut.mha", "zlib"});
    requireInputError([&] { readVolumeHeader(dir / "none.raw"); }, {"none.raw", ".nrrd"});
}

namespace {

// Bytes this process has read through read(2) and pread(2) so far (rchar of /proc/self/io);
// nullopt where that cannot be read.
std::optional<std::uint64_t> bytesRead() {
    std::ifstream in("/proc/self/io");
    std::string key;
    std::uint64_t value = 0;
    while (in >> key >> value)
        if (key == "rchar:")
            return value;
    return std::nullopt;
}

} // namespace

TEST_CASE("a part of raw data reads its own bytes and not the rest of the file",
          "[io][part][bytes]") {
    if (!bytesRead()) {
        WARN("/proc/self/io cannot be read here: the count of bytes read is not checked");
        return;
    }
    const fs::path dir = scratchDir("io_part_bytes");
    const RawVolume v = makeTestVolume(VoxelType::UInt16, {64, 64, 64}); // 512 KiB
    writeBytes(dir / "d.raw", v.bytes);
    writeText(dir / "d.nhdr", "NRRD0004\ntype: ushort\ndimension: 3\nsizes: 64 64 64\n"
                              "endian: little\nencoding: raw\ndata file: d.raw\n");
    writeBytes(dir / "a.mha", v.bytes,
               "ObjectType = Image\nNDims = 3\nTransformMatrix = 0 1 0 -1 0 0 0 0 1\n"
               "DimSize = 64 64 64\nElementType = MET_USHORT\nElementDataFile = LOCAL\n");
    for (const char* name : {"d.nhdr", "a.mha"}) {
        INFO(name);
        std::uint64_t before = *bytesRead();
        const RawVolume whole = readVolume(dir / name);
        CHECK(*bytesRead() - before >= v.bytes.size()); // the counter sees the reads
        for (int axis = 0; axis < 3; ++axis) {
            INFO("axis " << axis);
            before = *bytesRead();
            const RawVolume part = readVolumePart(dir / name, axis, 10, 14); // 1/16 of it
            const std::uint64_t read = *bytesRead() - before;
            CHECK(part.bytes == crop(whole, axis, 10, 14).bytes);
            // Its 32 KiB and the header's buffered reads, far from the file's 512 KiB.
            CHECK(read >= part.bytes.size());
            CHECK(read < part.bytes.size() + 48 * 1024);
        }
    }
}

TEST_CASE("sheared axes: the header warns, a part reads silently", "[io][part][orientation]") {
    const fs::path dir = scratchDir("io_part_shear");
    const RawVolume v = makeTestVolume(VoxelType::UInt16, kDims);
    writeBytes(dir / "shear.nrrd", v.bytes,
               nrrdHead("ushort", "space: LPS\nspace directions: (1,0,0) (0.2,1,0) (0,0,1)\n"
                                  "endian: little\nencoding: raw\n\n"));
    {
        CerrCapture err;
        readVolumeHeader(dir / "shear.nrrd");
        CHECK(err.text.str().find("not orthogonal") != std::string::npos);
    }
    CerrCapture err;
    checkParts(dir / "shear.nrrd"); // its whole reads warn, its parts must not add to them
    const std::string said = err.text.str();
    std::size_t warnings = 0;
    for (std::size_t at = said.find("not orthogonal"); at != std::string::npos;
         at = said.find("not orthogonal", at + 1))
        ++warnings;
    CHECK(warnings == 2); // readVolume and readVolumeHeader in checkParts, no part
}
