// Volume files: every format and voxel type round-trips bit for bit; hand-written headers with the
// NRRD and MetaImage features the readers claim; and bad inputs that must fail with a message
// naming the file and the problem.
#include "common/volume_io.h"
#include "tests/io/io_test_util.h"
#include "tests/support/deflate.h"
#include "tests/support/test_support.h"

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <sstream>

using namespace keylight;
using namespace keylight::test;
namespace fs = std::filesystem;

namespace {

void requireSame(const RawVolume& a, const RawVolume& b) {
    CHECK(a.dims == b.dims);
    CHECK(a.spacing.x == b.spacing.x);
    CHECK(a.spacing.y == b.spacing.y);
    CHECK(a.spacing.z == b.spacing.z);
    CHECK(a.type == b.type);
    REQUIRE(a.bytes.size() == b.bytes.size());
    CHECK(a.bytes == b.bytes);
}

std::vector<std::uint8_t> swapped(std::vector<std::uint8_t> bytes, std::size_t width) {
    for (std::size_t i = 0; i + width <= bytes.size(); i += width)
        std::reverse(bytes.begin() + std::ptrdiff_t(i), bytes.begin() + std::ptrdiff_t(i + width));
    return bytes;
}

std::string nrrdHeader(const std::string& type, const std::string& sizes,
                       const std::string& extra = "") {
    return "NRRD0004\ntype: " + type + "\ndimension: 3\nsizes: " + sizes + "\n" + extra;
}

} // namespace

// ---------------------------------------------------------------------------------------------
// Round trips.

TEST_CASE("every format round-trips every voxel type bit for bit", "[io][roundtrip]") {
    const fs::path dir = scratchDir("io_roundtrip");
    struct Format {
        const char* name;
        const char* ext;
        bool nrrd;
        Compression compression;
    };
    const Format formats[] = {
        {"nrrd-raw", ".nrrd", true, Compression::None},
        {"nrrd-gzip", ".nrrd", true, Compression::Gzip},
        {"nhdr-raw", ".nhdr", true, Compression::None},
        {"nhdr-gzip", ".nhdr", true, Compression::Gzip},
        {"mha", ".mha", false, Compression::None},
        {"mha-zlib", ".mha", false, Compression::Gzip},
        {"mhd", ".mhd", false, Compression::None},
        {"mhd-zlib", ".mhd", false, Compression::Gzip},
    };
    for (VoxelType type : kVoxelTypes) {
        const RawVolume original = makeTestVolume(type, {7, 5, 3}, {0.5, 1.9532, 2.5000001});
        for (const auto& fmt : formats) {
            INFO(fmt.name << " " << voxelTypeName(type));
            const fs::path file =
                dir / (std::string(fmt.name) + "_" + voxelTypeName(type) + fmt.ext);
            if (fmt.nrrd)
                writeNrrd(file, original, fmt.compression);
            else
                writeMetaImage(file, original, fmt.compression);
            const RawVolume back = readVolume(file);
            requireSame(original, back);
            CHECK(back.source == file.string());
        }
        INFO("raw " << voxelTypeName(type));
        const fs::path raw = dir / (std::string("plain_") + voxelTypeName(type) + ".raw");
        writeRaw(raw, original);
        RawLayout layout{original.dims, type, original.spacing, false};
        requireSame(original, readVolume(raw, layout));
    }
    // The detached writers put the data beside the header, named after it.
    CHECK(fs::exists(dir / "nhdr-raw_uint8.raw"));
    CHECK(fs::exists(dir / "nhdr-gzip_uint8.raw.gz"));
    CHECK(fs::exists(dir / "mhd_uint8.raw"));
    CHECK(fs::exists(dir / "mhd-zlib_uint8.zraw"));
}

TEST_CASE("extensions are matched case-insensitively", "[io]") {
    const fs::path dir = scratchDir("io_case");
    const RawVolume v = makeTestVolume(VoxelType::UInt16);
    writeNrrd(dir / "upper.NRRD", v, Compression::None);
    requireSame(v, readVolume(dir / "upper.NRRD"));
    writeMetaImage(dir / "upper.MHA", v, Compression::Gzip);
    requireSame(v, readVolume(dir / "upper.MHA"));
}

// ---------------------------------------------------------------------------------------------
// Byte order.

TEST_CASE("big-endian NRRD, MetaImage and raw are swapped to native", "[io][endian]") {
    const fs::path dir = scratchDir("io_big_endian");
    for (VoxelType type : {VoxelType::UInt16, VoxelType::Int16, VoxelType::Float32}) {
        INFO(voxelTypeName(type));
        const RawVolume v = makeTestVolume(type);
        const auto big = swapped(v.bytes, voxelSize(type));
        const std::string tn = voxelTypeName(type);
        const char* nrrdName = type == VoxelType::UInt16  ? "unsigned short"
                               : type == VoxelType::Int16 ? "int16_t"
                                                          : "float";
        writeBytes(dir / (tn + ".raw"), big);
        writeText(dir / (tn + ".nhdr"),
                  nrrdHeader(nrrdName, "5 4 3",
                             "spacings: 0.5 1.9532 2.5\nendian: big\nencoding: raw\ndata file: " +
                                 tn + ".raw\n"));
        requireSame(v, readVolume(dir / (tn + ".nhdr")));

        writeBytes(dir / (tn + ".nrrd"), deflated(big, true),
                   nrrdHeader(nrrdName, "5 4 3",
                              "spacings: 0.5 1.9532 2.5\nendian: big\nencoding: gzip\n\n"));
        requireSame(v, readVolume(dir / (tn + ".nrrd")));

        const char* met = type == VoxelType::UInt16  ? "MET_USHORT"
                          : type == VoxelType::Int16 ? "MET_SHORT"
                                                     : "MET_FLOAT";
        writeBytes(dir / (tn + ".mha"), big,
                   std::string("ObjectType = Image\nNDims = 3\nDimSize = 5 4 3\nElementSpacing = "
                               "0.5 1.9532 2.5\nElementByteOrderMSB = True\nElementType = ") +
                       met + "\nElementDataFile = LOCAL\n");
        requireSame(v, readVolume(dir / (tn + ".mha")));

        RawLayout layout{v.dims, type, v.spacing, true};
        requireSame(v, readRaw(dir / (tn + ".raw"), layout));
    }
}

// ---------------------------------------------------------------------------------------------
// Header features.

TEST_CASE("NRRD header features", "[io][nrrd]") {
    const fs::path dir = scratchDir("io_nrrd_features");
    const RawVolume v = makeTestVolume(VoxelType::Int16);

    SECTION("space directions give the spacing as vector norms; harmless fields are ignored") {
        CerrCapture err; // the x axis is 53 degrees off y's normal: sheared, which is warned about
        writeBytes(dir / "data.raw", v.bytes);
        writeText(dir / "dirs.nhdr",
                  "NRRD0005\n# a comment\ntype: signed short int\ndimension: 3\n"
                  "space: left-posterior-superior\nsizes: 5 4 3\n"
                  "space directions: (0.3,0.4,0) (0, 1.9532,0) (0,0,2.5)\n"
                  "kinds: domain domain domain\nspace origin: (1,2,3)\nlabels: \"x\" \"y\" \"z\"\n"
                  "space units: \"mm\" \"mm\" \"mm\"\ncontent: test\nmin: -15000\nmax: 20000\n"
                  "old min: 0\nold max: 1\ncenters: cell cell cell\nmeasurement frame: (1,0,0) "
                  "(0,1,0) (0,0,1)\nmy key:=my value\nendian: little\nencoding: raw\n"
                  "data file: data.raw\n");
        const RawVolume back = readNrrd(dir / "dirs.nhdr");
        CHECK(back.spacing.x == Approx(0.5));
        CHECK(back.spacing.y == 1.9532);
        CHECK(back.spacing.z == 2.5);
        CHECK(back.bytes == v.bytes);
    }
    SECTION("line skip and byte skip in the data file") {
        writeBytes(dir / "skipped.raw", v.bytes, "line one\nline two\nXYZ");
        writeText(dir / "skip.nhdr", nrrdHeader("short", "5 4 3",
                                                "encoding: raw\nline skip: 2\nbyte skip: 3\n"
                                                "data file: skipped.raw\n"));
        CHECK(readNrrd(dir / "skip.nhdr").bytes == v.bytes);
    }
    SECTION("byte skip -1 takes the data from the end of the file") {
        writeBytes(dir / "tail.raw", v.bytes, "some leading junk");
        writeText(
            dir / "tail.nhdr",
            nrrdHeader("short", "5 4 3", "encoding: raw\nbyte skip: -1\ndata file: tail.raw\n"));
        CHECK(readNrrd(dir / "tail.nhdr").bytes == v.bytes);
    }
    SECTION("gzip byte skip applies to the decompressed data; a data file in a subfolder") {
        fs::create_directories(dir / "sub");
        std::vector<std::uint8_t> padded = {1, 2, 3, 4};
        padded.insert(padded.end(), v.bytes.begin(), v.bytes.end());
        writeBytes(dir / "sub" / "d.raw.gz", deflated(padded, true));
        writeText(dir / "gz.nhdr", nrrdHeader("short", "5 4 3",
                                              "endian: little\nencoding: gz\nbyte skip: 4\n"
                                              "data file: sub/d.raw.gz\n"));
        CHECK(readNrrd(dir / "gz.nhdr").bytes == v.bytes);
    }
    SECTION("CRLF line ends and no spacing (defaults to 1)") {
        writeBytes(
            dir / "crlf.nrrd", v.bytes,
            "NRRD0004\r\ntype: int16\r\ndimension: 3\r\nsizes: 5 4 3\r\nencoding: raw\r\n\r\n");
        const RawVolume back = readNrrd(dir / "crlf.nrrd");
        CHECK(back.spacing == glm::dvec3(1.0));
        CHECK(back.bytes == v.bytes);
    }
}

TEST_CASE("MetaImage header features", "[io][metaimage]") {
    const fs::path dir = scratchDir("io_meta_features");
    const RawVolume v = makeTestVolume(VoxelType::UInt16);
    SECTION("ElementSize stands in for ElementSpacing; HeaderSize skips bytes; extra keys pass") {
        writeBytes(dir / "d.bin", v.bytes, "HEADER!!");
        writeText(
            dir / "a.mhd",
            "ObjectType = Image\nNDims = 3\nBinaryData = True\nBinaryDataByteOrderMSB = "
            "False\nCompressedData = False\nTransformMatrix = 1 0 0 0 1 0 0 0 1\nOffset = 1 2 "
            "3\nCenterOfRotation = 0 0 0\nAnatomicalOrientation = LPS\nElementNumberOfChannels "
            "= 1\nElementSize = 0.5 1.9532 2.5\nDimSize = 5 4 3\nHeaderSize = 8\nModality = "
            "MET_MOD_CT\nElementType = MET_USHORT\nElementDataFile = d.bin\n");
        const RawVolume back = readMetaImage(dir / "a.mhd");
        CHECK(back.spacing == glm::dvec3(0.5, 1.9532, 2.5));
        CHECK(back.bytes == v.bytes);
    }
    SECTION("compressed LOCAL data without CompressedDataSize") {
        writeBytes(dir / "c.mha", deflated(v.bytes, false),
                   "ObjectType = Image\nNDims = 3\nDimSize = 5 4 3\nCompressedData = True\n"
                   "ElementType = MET_USHORT\nElementDataFile = LOCAL\n");
        CHECK(readMetaImage(dir / "c.mha").bytes == v.bytes);
    }
}

// ---------------------------------------------------------------------------------------------
// Bad inputs: each must be an InputError naming the file and the problem.

TEST_CASE("bad volume files are input errors naming the file and the problem", "[io][bad-input]") {
    const fs::path dir = scratchDir("io_bad_input");
    const RawVolume v = makeTestVolume(VoxelType::UInt16);
    const std::string good = "spacings: 1 1 1\nendian: little\nencoding: raw\n";
    const auto nhdr = [&](const std::string& name, const std::string& header,
                          const std::vector<std::uint8_t>& data) {
        writeBytes(dir / (name + ".raw"), data);
        writeText(dir / (name + ".nhdr"), header + "data file: " + name + ".raw\n");
        return dir / (name + ".nhdr");
    };
    auto shorter = v.bytes;
    shorter.resize(shorter.size() - 3);
    auto longer = v.bytes;
    longer.push_back(0);

    SECTION("truncated NRRD data") {
        const auto f = nhdr("truncated", nrrdHeader("ushort", "5 4 3", good), shorter);
        requireInputError([&] { readVolume(f); }, {"truncated.nhdr", "truncated", "120", "117"});
    }
    SECTION("oversized NRRD data") {
        const auto f = nhdr("oversized", nrrdHeader("ushort", "5 4 3", good), longer);
        requireInputError([&] { readVolume(f); }, {"oversized.nhdr", "oversized", "120", "121"});
    }
    SECTION("header sizes disagree with an attached NRRD's data") {
        writeBytes(dir / "disagree.nrrd", v.bytes, nrrdHeader("ushort", "5 4 4", good + "\n"));
        requireInputError([&] { readVolume(dir / "disagree.nrrd"); },
                          {"disagree.nrrd", "expected 160 bytes", "found 120"});
    }
    SECTION("MetaImage DimSize disagrees with the data") {
        writeBytes(
            dir / "disagree.mha", v.bytes,
            "NDims = 3\nDimSize = 5 4 2\nElementType = MET_USHORT\nElementDataFile = LOCAL\n");
        requireInputError([&] { readVolume(dir / "disagree.mha"); },
                          {"disagree.mha", "oversized", "expected 80"});
    }
    SECTION("unknown and unsupported NRRD encodings") {
        for (const char* enc : {"zstd", "xz", "lz4"}) {
            const auto f = nhdr(
                std::string("enc_") + enc,
                nrrdHeader("ushort", "5 4 3", std::string("encoding: ") + enc + "\n"), v.bytes);
            requireInputError([&] { readVolume(f); },
                              {"enc_" + std::string(enc) + ".nhdr", "encoding", enc, "raw, gzip"});
        }
    }
    SECTION("unsupported NRRD types") {
        for (const char* type : {"int64", "uint64", "long long", "block"}) {
            const auto f = nhdr("type", nrrdHeader(type, "5 4 3", good), v.bytes);
            requireInputError([&] { readVolume(f); }, {"type.nhdr", "type", type, "supported"});
            fs::remove(f);
            fs::remove(dir / "type.raw");
        }
    }
    SECTION("unsupported MetaImage element type and ASCII data") {
        writeBytes(
            dir / "double.mha", v.bytes,
            "NDims = 3\nDimSize = 5 4 3\nElementType = MET_ULONG_LONG\nElementDataFile = LOCAL\n");
        requireInputError([&] { readVolume(dir / "double.mha"); },
                          {"double.mha", "ElementType", "MET_ULONG_LONG", "MET_FLOAT"});
        writeBytes(dir / "ascii.mha", v.bytes,
                   "NDims = 3\nBinaryData = False\nDimSize = 5 4 3\nElementType = MET_USHORT\n"
                   "ElementDataFile = LOCAL\n");
        requireInputError([&] { readVolume(dir / "ascii.mha"); }, {"ascii.mha", "BinaryData"});
    }
    SECTION("corrupt gzip in NRRD") {
        auto gz = deflated(v.bytes, true);
        for (std::size_t i = 12; i < gz.size() - 8; ++i)
            gz[i] ^= 0x5a;
        writeBytes(dir / "corrupt.nrrd", gz,
                   nrrdHeader("ushort", "5 4 3", "endian: little\nencoding: gzip\n\n"));
        requireInputError([&] { readVolume(dir / "corrupt.nrrd"); }, {"corrupt.nrrd", "corrupt"});
    }
    SECTION("truncated gzip stream") {
        auto gz = deflated(v.bytes, true);
        gz.resize(gz.size() / 2);
        writeBytes(dir / "cut.nrrd", gz,
                   nrrdHeader("ushort", "5 4 3", "endian: little\nencoding: gzip\n\n"));
        requireInputError([&] { readVolume(dir / "cut.nrrd"); }, {"cut.nrrd", "truncated"});
    }
    SECTION("gzip data that inflates to too few or too many bytes") {
        writeBytes(dir / "gzshort.nrrd", deflated(shorter, true),
                   nrrdHeader("ushort", "5 4 3", "endian: little\nencoding: gzip\n\n"));
        requireInputError([&] { readVolume(dir / "gzshort.nrrd"); },
                          {"gzshort.nrrd", "truncated", "120", "117"});
        writeBytes(dir / "gzlong.nrrd", deflated(longer, true),
                   nrrdHeader("ushort", "5 4 3", "endian: little\nencoding: gzip\n\n"));
        requireInputError([&] { readVolume(dir / "gzlong.nrrd"); },
                          {"gzlong.nrrd", "oversized", "120"});
    }
    SECTION("corrupt zlib in MetaImage, and a cut stream with CompressedDataSize beyond the file") {
        auto z = deflated(v.bytes, false);
        z[0] = 0x12; // not a zlib header
        writeBytes(dir / "corrupt.mha", z,
                   "NDims = 3\nDimSize = 5 4 3\nCompressedData = True\nElementType = MET_USHORT\n"
                   "ElementDataFile = LOCAL\n");
        requireInputError([&] { readVolume(dir / "corrupt.mha"); },
                          {"corrupt.mha", "corrupt zlib"});
        auto cut = deflated(v.bytes, false);
        cut.resize(cut.size() / 2);
        writeBytes(
            dir / "zsize.mha", cut,
            "NDims = 3\nDimSize = 5 4 3\nCompressedData = True\nCompressedDataSize = 100000\n"
            "ElementType = MET_USHORT\nElementDataFile = LOCAL\n");
        requireInputError([&] { readVolume(dir / "zsize.mha"); },
                          {"zsize.mha", "zlib", "truncated"});
    }
    SECTION("zero and negative dimensions") {
        const auto zero = nhdr("zero", nrrdHeader("ushort", "5 0 3", good), v.bytes);
        requireInputError([&] { readVolume(zero); }, {"zero.nhdr", "size along y is 0", "> 0"});
        const auto neg = nhdr("neg", nrrdHeader("ushort", "5 4 -3", good), v.bytes);
        requireInputError([&] { readVolume(neg); }, {"neg.nhdr", "size along z is -3", "> 0"});
        writeBytes(
            dir / "neg.mha", v.bytes,
            "NDims = 3\nDimSize = -5 4 3\nElementType = MET_USHORT\nElementDataFile = LOCAL\n");
        requireInputError([&] { readVolume(dir / "neg.mha"); }, {"neg.mha", "size along x", "> 0"});
        RawLayout layout{{5, 4, 0}, VoxelType::UInt16, {1, 1, 1}, false};
        writeBytes(dir / "plain.raw", v.bytes);
        requireInputError([&] { readVolume(dir / "plain.raw", layout); },
                          {"plain.raw", "size along z is 0"});
    }
    SECTION("zero, negative and NaN spacing") {
        const auto zero =
            nhdr("sp0",
                 nrrdHeader("ushort", "5 4 3", "spacings: 1 0 1\nendian: little\nencoding: raw\n"),
                 v.bytes);
        requireInputError([&] { readVolume(zero); }, {"sp0.nhdr", "spacing along y", "> 0"});
        const auto neg =
            nhdr("spneg",
                 nrrdHeader("ushort", "5 4 3", "spacings: 1 1 -2\nendian: little\nencoding: raw\n"),
                 v.bytes);
        requireInputError([&] { readVolume(neg); }, {"spneg.nhdr", "spacing along z", "-2"});
        const auto nan = nhdr(
            "spnan",
            nrrdHeader("ushort", "5 4 3", "spacings: nan 1 1\nendian: little\nencoding: raw\n"),
            v.bytes);
        requireInputError([&] { readVolume(nan); }, {"spnan.nhdr", "spacing along x", "finite"});
        writeBytes(
            dir / "spnan.mha", v.bytes,
            "NDims = 3\nDimSize = 5 4 3\nElementSpacing = 1 inf 1\nElementType = MET_USHORT\n"
            "ElementDataFile = LOCAL\n");
        requireInputError([&] { readVolume(dir / "spnan.mha"); }, {"spnan.mha", "spacing along y"});
        RawLayout layout{{5, 4, 3}, VoxelType::UInt16, {1, std::nan(""), 1}, false};
        writeBytes(dir / "plain.raw", v.bytes);
        requireInputError([&] { readRaw(dir / "plain.raw", layout); }, {"plain.raw", "spacing"});
    }
    SECTION("dims product overflowing 64 bits") {
        const auto f = nhdr("overflow",
                            nrrdHeader("float", "2000000000 2000000000 2000000000", good), v.bytes);
        requireInputError([&] { readVolume(f); }, {"overflow.nhdr", "overflow", "64 bits"});
        const auto big = nhdr("toobig", nrrdHeader("uchar", "5000000000 1 1", good), v.bytes);
        requireInputError([&] { readVolume(big); }, {"toobig.nhdr", "size along x"});
    }
    SECTION("a float volume with a NaN voxel is refused at normalization") {
        RawVolume f = makeTestVolume(VoxelType::Float32);
        store<float>(f.bytes, 7, std::numeric_limits<float>::quiet_NaN());
        writeNrrd(dir / "nan.nrrd", f, Compression::Gzip);
        const RawVolume back = readVolume(dir / "nan.nrrd");
        requireInputError([&] { normalize(back); }, {"nan.nrrd", "NaN", "x 2, y 1, z 0"});
        store<float>(f.bytes, 7, -std::numeric_limits<float>::infinity());
        writeMetaImage(dir / "inf.mhd", f, Compression::None);
        requireInputError([&] { normalize(readVolume(dir / "inf.mhd")); },
                          {"inf.mhd", "infinite", "x 2, y 1, z 0"});
    }
    SECTION("missing data files and headers") {
        writeText(dir / "nodata.nhdr",
                  nrrdHeader("ushort", "5 4 3", good + "data file: gone.raw\n"));
        requireInputError([&] { readVolume(dir / "nodata.nhdr"); },
                          {"nodata.nhdr", "gone.raw", "does not exist"});
        writeText(
            dir / "nodata.mhd",
            "NDims = 3\nDimSize = 5 4 3\nElementType = MET_USHORT\nElementDataFile = gone.raw\n");
        requireInputError([&] { readVolume(dir / "nodata.mhd"); },
                          {"nodata.mhd", "gone.raw", "does not exist"});
        requireInputError([&] { readVolume(dir / "absent.nrrd"); },
                          {"absent.nrrd", "no such file"});
        writeText(dir / "nofield.nhdr", nrrdHeader("ushort", "5 4 3", good));
        requireInputError([&] { readVolume(dir / "nofield.nhdr"); }, {"nofield.nhdr", "data file"});
    }
    SECTION("dimension 2 and NDims 2") {
        const auto f = nhdr(
            "flat", "NRRD0004\ntype: uchar\ndimension: 2\nsizes: 5 4\nencoding: raw\n", v.bytes);
        requireInputError([&] { readVolume(f); }, {"flat.nhdr", "dimension 2", "3D"});
        writeBytes(dir / "flat.mha", v.bytes,
                   "NDims = 2\nDimSize = 5 4\nElementType = MET_UCHAR\nElementDataFile = LOCAL\n");
        requireInputError([&] { readVolume(dir / "flat.mha"); }, {"flat.mha", "NDims = 2", "3D"});
    }
    SECTION("missing required NRRD fields, a bad magic and an unknown field") {
        const auto f =
            nhdr("notype", "NRRD0004\ndimension: 3\nsizes: 5 4 3\nencoding: raw\n", v.bytes);
        requireInputError([&] { readVolume(f); }, {"notype.nhdr", "missing field 'type'"});
        writeText(dir / "magic.nrrd", "P5\n5 4\n255\n");
        requireInputError([&] { readVolume(dir / "magic.nrrd"); }, {"magic.nrrd", "NRRD000"});
        const auto u =
            nhdr("unknown", nrrdHeader("ushort", "5 4 3", good + "data offset: 7\n"), v.bytes);
        requireInputError([&] { readVolume(u); }, {"unknown.nhdr", "unknown field 'data offset'"});
    }
    SECTION("multi-file data, non-spatial axes and multi-channel MetaImage") {
        const auto list = nhdr("list", nrrdHeader("ushort", "5 4 3", good), v.bytes);
        writeText(list, nrrdHeader("ushort", "5 4 3", good + "data file: LIST\n"));
        requireInputError([&] { readVolume(list); }, {"list.nhdr", "LIST", "no file names"});
        const auto none = nhdr("none",
                               nrrdHeader("ushort", "5 4 3",
                                          "space directions: none (1,0,0) (0,1,0)\n"
                                          "endian: little\nencoding: raw\n"),
                               v.bytes);
        requireInputError([&] { readVolume(none); }, {"none.nhdr", "space directions", "spatial"});
        writeBytes(dir / "rgb.mha", v.bytes,
                   "NDims = 3\nDimSize = 5 4 3\nElementNumberOfChannels = 3\nElementType = "
                   "MET_UCHAR\nElementDataFile = LOCAL\n");
        requireInputError([&] { readVolume(dir / "rgb.mha"); },
                          {"rgb.mha", "ElementNumberOfChannels", "1 channel"});
    }
    SECTION("raw files: no layout, and a size that disagrees with the layout") {
        writeBytes(dir / "plain.dat", v.bytes);
        requireInputError([&] { readVolume(dir / "plain.dat"); },
                          {"plain.dat", "--dims and --type are needed for a raw file"});
        RawLayout layout{{5, 4, 4}, VoxelType::UInt16, {1, 1, 1}, false};
        requireInputError([&] { readVolume(dir / "plain.dat", layout); },
                          {"plain.dat", "truncated", "160", "120"});
    }
    SECTION("writers refuse to overwrite") {
        writeNrrd(dir / "once.nrrd", v, Compression::None);
        requireInputError([&] { writeNrrd(dir / "once.nrrd", v, Compression::None); },
                          {"once.nrrd", "overwrite"});
        writeText(dir / "taken.raw", "x");
        requireInputError([&] { writeNrrd(dir / "taken.nhdr", v, Compression::None); },
                          {"taken.raw", "overwrite"});
        CHECK_FALSE(fs::exists(dir / "taken.nhdr")); // nothing half-written
        writeMetaImage(dir / "once.mha", v, Compression::Gzip);
        requireInputError([&] { writeMetaImage(dir / "once.mha", v, Compression::Gzip); },
                          {"once.mha", "overwrite"});
        writeRaw(dir / "once.bin", v);
        requireInputError([&] { writeRaw(dir / "once.bin", v); }, {"once.bin", "overwrite"});
        requireInputError([&] { writeNrrd(dir / "wrong.mha", v, Compression::None); },
                          {"wrong.mha", ".nrrd"});
    }
}
