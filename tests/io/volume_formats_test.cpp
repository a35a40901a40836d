// Issue 17: what other tools write. Every voxel type in every format; NRRD encodings (raw, gzip,
// bzip2, ascii, hex) with line and byte skip (-1 included) and multi-file data; MetaImage LIST,
// %d patterns and a wrong CompressedDataSize; refusals that name the dimension or the axis kind;
// and orientation: the same object stored flipped or permuted reads as the same voxels and renders
// the same image. Every file is generated here.
#include "common/transfer_function.h"
#include "common/volume_io.h"
#include "compare/image_diff.h"
#include "reference/reference_renderer.h"
#include "tests/io/io_test_util.h"
#include "tests/support/bzip.h"
#include "tests/support/deflate.h"
#include "tests/support/test_support.h"

#include <cstdio>
#include <iostream>
#include <sstream>

using namespace keylight;
using namespace keylight::test;
namespace fs = std::filesystem;

namespace {

std::vector<std::uint8_t> concat(std::vector<std::uint8_t> a, const std::vector<std::uint8_t>& b) {
    a.insert(a.end(), b.begin(), b.end());
    return a;
}

std::vector<std::uint8_t> slice(const std::vector<std::uint8_t>& v, std::size_t from,
                                std::size_t count) {
    return std::vector<std::uint8_t>(v.begin() + std::ptrdiff_t(from),
                                     v.begin() + std::ptrdiff_t(from + count));
}

std::string nrrd(const std::string& type, const std::string& fields) {
    return "NRRD0004\ntype: " + type + "\ndimension: 3\nsizes: 5 4 3\n" + fields;
}

// The test volume's values as text, one per voxel.
std::string asText(const RawVolume& v, const std::string& sep) {
    std::ostringstream out;
    out.precision(17);
    for (std::size_t i = 0; i < v.voxelCount(); ++i) {
        if (v.type == VoxelType::Int8 || v.type == VoxelType::UInt8)
            out << int(v.value(i));
        else
            out << v.value(i);
        out << sep;
    }
    return out.str();
}

} // namespace

// ---------------------------------------------------------------------------------------------
// 1. Types.

TEST_CASE("NRRD and MetaImage type names of all eight types", "[io][types]") {
    const fs::path dir = scratchDir("io_formats_types");
    struct Names {
        VoxelType type;
        std::vector<std::string> nrrd;
        std::vector<std::string> meta;
    };
    const Names names[] = {
        {VoxelType::Int8, {"signed char", "int8", "int8_t"}, {"MET_CHAR"}},
        {VoxelType::UInt8, {"uchar", "unsigned char", "uint8", "uint8_t"}, {"MET_UCHAR"}},
        {VoxelType::Int16, {"short", "short int", "signed short", "int16"}, {"MET_SHORT"}},
        {VoxelType::UInt16, {"ushort", "unsigned short int", "uint16_t"}, {"MET_USHORT"}},
        {VoxelType::Int32, {"int", "signed int", "int32", "int32_t"}, {"MET_INT", "MET_LONG"}},
        {VoxelType::UInt32,
         {"uint", "unsigned int", "uint32", "uint32_t"},
         {"MET_UINT", "MET_ULONG"}},
        {VoxelType::Float32, {"float"}, {"MET_FLOAT"}},
        {VoxelType::Float64, {"double"}, {"MET_DOUBLE"}},
    };
    int k = 0;
    for (const auto& n : names) {
        const RawVolume v = makeTestVolume(n.type);
        for (const auto& name : n.nrrd) {
            INFO("NRRD type " << name);
            const fs::path f = dir / ("t" + std::to_string(k++) + ".nrrd");
            writeBytes(f, v.bytes, nrrd(name, "endian: little\nencoding: raw\n\n"));
            const RawVolume back = readVolume(f);
            CHECK(back.type == n.type);
            CHECK(back.bytes == v.bytes);
        }
        for (const auto& name : n.meta) {
            INFO("MetaImage type " << name);
            const fs::path f = dir / ("t" + std::to_string(k++) + ".mha");
            writeBytes(f, v.bytes,
                       "ObjectType = Image\nNDims = 3\nDimSize = 5 4 3\nElementType = " + name +
                           "\nElementDataFile = LOCAL\n");
            const RawVolume back = readVolume(f);
            CHECK(back.type == n.type);
            CHECK(back.bytes == v.bytes);
        }
        INFO("raw --type " << voxelTypeName(n.type));
        const fs::path raw = dir / ("t" + std::to_string(k++) + ".raw");
        writeBytes(raw, v.bytes);
        CHECK(readVolume(raw, RawLayout{v.dims, n.type, {1, 1, 1}, false}).bytes == v.bytes);
        // Normalizing uses the full [0, 1] (uint8 with many values is /255, M2).
        const Volume norm = normalize(readVolume(raw, RawLayout{v.dims, n.type, {1, 1, 1}, false}));
        if (n.type != VoxelType::UInt8) {
            CHECK(*std::min_element(norm.f.begin(), norm.f.end()) == 0.0f);
            CHECK(*std::max_element(norm.f.begin(), norm.f.end()) == 1.0f);
        }
    }
    for (const char* t : {"int64", "unsigned long long", "block"}) {
        writeBytes(dir / "t64.nrrd", {}, nrrd(t, "encoding: raw\n\n"));
        requireInputError([&] { readVolume(dir / "t64.nrrd"); }, {"t64.nrrd", t, "not supported"});
        fs::remove(dir / "t64.nrrd");
    }
    writeBytes(
        dir / "t64.mha", {},
        "NDims = 3\nDimSize = 5 4 3\nElementType = MET_LONG_LONG\nElementDataFile = LOCAL\n");
    requireInputError([&] { readVolume(dir / "t64.mha"); },
                      {"t64.mha", "MET_LONG_LONG", "MET_DOUBLE"});
}

// ---------------------------------------------------------------------------------------------
// 2. Encodings, skips, multi-file data.

TEST_CASE("NRRD encodings: raw, gzip, bzip2, ascii, hex, attached and detached", "[io][nrrd]") {
    const fs::path dir = scratchDir("io_formats_encodings");
    for (VoxelType type : kVoxelTypes) {
        const RawVolume v = makeTestVolume(type);
        const std::string tn = voxelTypeName(type);
        const std::string head = nrrd(tn == "float32"   ? "float"
                                      : tn == "float64" ? "double"
                                                        : tn,
                                      "endian: little\n");
        INFO(tn);
        struct Enc {
            std::string name;
            std::vector<std::uint8_t> data;
        };
        std::string hex;
        for (std::uint8_t b : v.bytes) {
            char buf[4];
            std::snprintf(buf, sizeof buf, "%02x", b);
            hex += buf;
            hex += (hex.size() % 50 == 0) ? "\n" : "";
        }
        const std::string text = asText(v, " ");
        const Enc encs[] = {
            {"raw", v.bytes},
            {"gzip", deflated(v.bytes, true)},
            {"gz", deflated(v.bytes, true)},
            {"bzip2", bzipped(v.bytes)},
            {"bz2", bzipped(v.bytes)},
            {"ascii", std::vector<std::uint8_t>(text.begin(), text.end())},
            {"text", std::vector<std::uint8_t>(text.begin(), text.end())},
            {"hex", std::vector<std::uint8_t>(hex.begin(), hex.end())},
        };
        for (const auto& e : encs) {
            INFO("encoding " << e.name);
            const fs::path attached = dir / (tn + "_" + e.name + ".nrrd");
            writeBytes(attached, e.data, head + "encoding: " + e.name + "\n\n");
            CHECK(readVolume(attached).bytes == v.bytes);
            const fs::path data = dir / (tn + "_" + e.name + ".data");
            writeBytes(data, e.data);
            const fs::path detached = dir / (tn + "_" + e.name + ".nhdr");
            writeText(detached, head + "encoding: " + e.name +
                                    "\ndata file: " + data.filename().string() + "\n");
            CHECK(readVolume(detached).bytes == v.bytes);
        }
    }
}

TEST_CASE("NRRD ascii in 3-D: commas, CRLF, line skip; bad values are named", "[io][nrrd]") {
    const fs::path dir = scratchDir("io_formats_ascii");
    const RawVolume v = makeTestVolume(VoxelType::Int16);
    const std::string crlf = asText(v, ",\r\n");
    writeBytes(dir / "crlf.nrrd", std::vector<std::uint8_t>(crlf.begin(), crlf.end()),
               "NRRD0005\r\ntype: short\r\ndimension: 3\r\nsizes: 5 4 3\r\nencoding: ascii\r\n"
               "line skip: 2\r\n\r\n# a comment line\r\nanother\r\n");
    CHECK(readVolume(dir / "crlf.nrrd").bytes == v.bytes);

    writeText(dir / "few.txt", "1 2 3");
    writeText(dir / "few.nhdr", nrrd("short", "encoding: ascii\ndata file: few.txt\n"));
    requireInputError([&] { readVolume(dir / "few.nhdr"); }, {"few.nhdr", "truncated", "60", "3"});
    writeText(dir / "many.txt", asText(v, " ") + "7");
    writeText(dir / "many.nhdr", nrrd("short", "encoding: ascii\ndata file: many.txt\n"));
    requireInputError([&] { readVolume(dir / "many.nhdr"); }, {"many.nhdr", "oversized", "60"});
    writeText(dir / "word.txt", "1 2 x3");
    writeText(dir / "word.nhdr", nrrd("short", "encoding: ascii\ndata file: word.txt\n"));
    requireInputError([&] { readVolume(dir / "word.nhdr"); },
                      {"word.nhdr", "value 3", "x3", "integer"});
    writeText(dir / "range.txt", "1 2 70000");
    writeText(dir / "range.nhdr", nrrd("short", "encoding: ascii\ndata file: range.txt\n"));
    requireInputError([&] { readVolume(dir / "range.nhdr"); }, {"range.nhdr", "70000", "range"});
    writeText(dir / "skip.nhdr",
              nrrd("short", "encoding: ascii\nbyte skip: -1\ndata file: few.txt\n"));
    requireInputError([&] { readVolume(dir / "skip.nhdr"); },
                      {"skip.nhdr", "byte skip -1", "ascii"});
}

TEST_CASE("NRRD byte skip and line skip with every binary encoding", "[io][nrrd][skip]") {
    const fs::path dir = scratchDir("io_formats_skip");
    const RawVolume v = makeTestVolume(VoxelType::UInt16);
    const std::vector<std::uint8_t> junk = {'J', 'U', 'N', 'K', 0, 1, 2};
    const auto head = [&](const std::string& enc, const std::string& skip,
                          const std::string& file) {
        return nrrd("ushort",
                    "endian: little\nencoding: " + enc + "\n" + skip + "data file: " + file + "\n");
    };
    // -1: the data is the last bytes of the (decoded) data, whatever precedes it.
    writeBytes(dir / "r.raw", concat(junk, v.bytes), "line 1\n");
    writeText(dir / "r.nhdr", head("raw", "byte skip: -1\n", "r.raw"));
    CHECK(readVolume(dir / "r.nhdr").bytes == v.bytes);
    writeBytes(dir / "g.gz", deflated(concat(junk, v.bytes), true));
    writeText(dir / "g.nhdr", head("gzip", "byte skip: -1\n", "g.gz"));
    CHECK(readVolume(dir / "g.nhdr").bytes == v.bytes);
    writeBytes(dir / "b.bz2", bzipped(concat(junk, v.bytes)));
    writeText(dir / "b.nhdr", head("bzip2", "byte skip: -1\n", "b.bz2"));
    CHECK(readVolume(dir / "b.nhdr").bytes == v.bytes);
    // -1 with a decoded stream much longer than the data (the ring of the last bytes wraps).
    std::vector<std::uint8_t> longJunk(100000, 7);
    writeBytes(dir / "gl.gz", deflated(concat(longJunk, v.bytes), true));
    writeText(dir / "gl.nhdr", head("gzip", "byte skip: -1\n", "gl.gz"));
    CHECK(readVolume(dir / "gl.nhdr").bytes == v.bytes);
    // -1 with too little data is truncated.
    writeBytes(dir / "gs.gz", deflated(slice(v.bytes, 0, 50), true));
    writeText(dir / "gs.nhdr", head("gzip", "byte skip: -1\n", "gs.gz"));
    requireInputError([&] { readVolume(dir / "gs.nhdr"); }, {"gs.nhdr", "truncated", "120", "50"});
    // Positive skips on the decoded data; line skip on the file, before a compressed stream.
    writeBytes(dir / "bp.bz2", bzipped(concat(junk, v.bytes)));
    writeText(dir / "bp.nhdr", head("bzip2", "byte skip: 7\n", "bp.bz2"));
    CHECK(readVolume(dir / "bp.nhdr").bytes == v.bytes);
    writeBytes(dir / "lg.gz", deflated(v.bytes, true), "text header\nsecond line\n");
    writeText(dir / "lg.nhdr", head("gzip", "line skip: 2\n", "lg.gz"));
    CHECK(readVolume(dir / "lg.nhdr").bytes == v.bytes);
    // Corrupt and truncated bzip2.
    auto bz = bzipped(v.bytes);
    writeBytes(dir / "cut.bz2", slice(bz, 0, bz.size() / 2));
    writeText(dir / "cut.nhdr", head("bzip2", "", "cut.bz2"));
    requireInputError([&] { readVolume(dir / "cut.nhdr"); }, {"cut.nhdr", "bzip2", "truncated"});
    writeBytes(dir / "bad.bz2", deflated(v.bytes, true));
    writeText(dir / "bad.nhdr", head("bzip2", "", "bad.bz2"));
    requireInputError([&] { readVolume(dir / "bad.nhdr"); }, {"bad.nhdr", "corrupt bzip2"});
}

TEST_CASE("NRRD multi-file data: %d patterns and LIST, with sub-dimensions", "[io][nrrd][multi]") {
    const fs::path dir = scratchDir("io_formats_multi");
    const RawVolume v = makeTestVolume(VoxelType::Int16); // 5 x 4 x 3, 40 bytes per slice
    const std::size_t sliceBytes = 5 * 4 * 2;
    SECTION("one slice per file, %03d, step 2, gzip each, line skip in each") {
        for (int z = 0; z < 3; ++z) {
            char name[32];
            std::snprintf(name, sizeof name, "sl%03d.gz", 1 + 2 * z);
            writeBytes(dir / name, deflated(slice(v.bytes, z * sliceBytes, sliceBytes), true),
                       "skip me\n");
        }
        writeText(dir / "p.nhdr", nrrd("short", "endian: little\nencoding: gzip\nline skip: 1\n"
                                                "data file: sl%03d.gz 1 5 2\n"));
        CHECK(readVolume(dir / "p.nhdr").bytes == v.bytes);
    }
    SECTION("a negative step reads the files in descending order") {
        for (int z = 0; z < 3; ++z)
            writeBytes(dir / ("d" + std::to_string(10 - z) + ".raw"),
                       slice(v.bytes, z * sliceBytes, sliceBytes));
        writeText(dir / "n.nhdr", nrrd("short", "encoding: raw\ndata file: d%d.raw 10 8 -1 2\n"));
        CHECK(readVolume(dir / "n.nhdr").bytes == v.bytes);
    }
    SECTION("LIST with sub-dimension 1 (one row per file), CRLF, bzip2 and byte skip -1") {
        std::string list;
        for (int r = 0; r < 12; ++r) {
            const std::string name = "row" + std::to_string(r) + ".bz2";
            writeBytes(dir / name, bzipped(concat({9, 9, 9}, slice(v.bytes, r * 10, 10))));
            list += name + "\r\n";
        }
        writeText(dir / "l.nhdr", "NRRD0004\r\ntype: short\r\ndimension: 3\r\nsizes: 5 4 3\r\n"
                                  "encoding: bzip2\r\nbyte skip: -1\r\ndata file: LIST 1\r\n" +
                                      list);
        CHECK(readVolume(dir / "l.nhdr").bytes == v.bytes);
    }
    SECTION("LIST of ascii slices; wrong counts and bad patterns are named") {
        std::string list;
        for (int z = 0; z < 3; ++z) {
            RawVolume s = v;
            s.bytes = slice(v.bytes, z * sliceBytes, sliceBytes);
            s.dims = {5, 4, 1};
            writeText(dir / ("a" + std::to_string(z) + ".txt"), asText(s, "\n"));
            list += "a" + std::to_string(z) + ".txt\n";
        }
        writeText(dir / "a.nhdr", nrrd("short", "encoding: ascii\ndata file: LIST\n" + list));
        CHECK(readVolume(dir / "a.nhdr").bytes == v.bytes);
        writeText(dir / "two.nhdr",
                  nrrd("short", "encoding: ascii\ndata file: LIST\na0.txt\na1.txt\n"));
        requireInputError([&] { readVolume(dir / "two.nhdr"); },
                          {"two.nhdr", "2 data files", "3 pieces"});
        writeText(dir / "none.nhdr", nrrd("short", "encoding: raw\ndata file: LIST\n"));
        requireInputError([&] { readVolume(dir / "none.nhdr"); },
                          {"none.nhdr", "LIST", "no file names"});
        writeText(dir / "pat.nhdr", nrrd("short", "encoding: raw\ndata file: d%s.raw 1 3 1\n"));
        requireInputError([&] { readVolume(dir / "pat.nhdr"); }, {"pat.nhdr", "%d"});
        writeText(dir / "step.nhdr", nrrd("short", "encoding: raw\ndata file: d%d.raw 1 3 -1\n"));
        requireInputError([&] { readVolume(dir / "step.nhdr"); }, {"step.nhdr", "STEP"});
        writeText(dir / "gone.nhdr", nrrd("short", "encoding: raw\ndata file: gone%d.raw 1 3 1\n"));
        requireInputError([&] { readVolume(dir / "gone.nhdr"); },
                          {"gone.nhdr", "gone1.raw", "does not exist"});
    }
}

TEST_CASE("MetaImage data files: LIST, %d patterns, CompressedDataSize", "[io][metaimage]") {
    const fs::path dir = scratchDir("io_formats_meta");
    const RawVolume v = makeTestVolume(VoxelType::Float64);
    const std::size_t sliceBytes = 5 * 4 * 8;
    const std::string head = "ObjectType = Image\r\nNDims = 3\r\nDimSize = 5 4 3\r\n"
                             "ElementType = MET_DOUBLE\r\n";
    SECTION("LIST (CRLF) and LIST 2D") {
        for (int z = 0; z < 3; ++z)
            writeBytes(dir / ("s" + std::to_string(z) + ".raw"),
                       slice(v.bytes, z * sliceBytes, sliceBytes));
        writeText(dir / "l.mhd", head + "ElementDataFile = LIST\r\ns0.raw\r\ns1.raw\r\ns2.raw\r\n");
        CHECK(readVolume(dir / "l.mhd").bytes == v.bytes);
        writeText(dir / "l2.mhd", head + "ElementDataFile = LIST 2D\ns0.raw\ns1.raw\ns2.raw\n");
        CHECK(readVolume(dir / "l2.mhd").bytes == v.bytes);
    }
    SECTION("%d pattern with HeaderSize per file") {
        for (int z = 0; z < 3; ++z)
            writeBytes(dir / ("img." + std::to_string(z + 1)),
                       slice(v.bytes, z * sliceBytes, sliceBytes), "HDR");
        writeText(dir / "p.mhd", head + "HeaderSize = 3\nElementDataFile = img.%d 1 3 1\n");
        CHECK(readVolume(dir / "p.mhd").bytes == v.bytes);
        writeText(dir / "p4.mhd", head + "HeaderSize = 3\nElementDataFile = img.%d 1 4 1\n");
        requireInputError([&] { readVolume(dir / "p4.mhd"); },
                          {"p4.mhd", "4 data files", "3 pieces"});
    }
    SECTION("CompressedDataSize missing, too small or too large: the stream is read to its end") {
        const auto z = deflated(v.bytes, false);
        const std::string chead = head + "CompressedData = True\n";
        for (long long claimed : {0LL, 20LL, (long long)z.size() + 1000}) {
            INFO("CompressedDataSize " << claimed);
            const std::string size =
                claimed ? "CompressedDataSize = " + std::to_string(claimed) + "\n" : "";
            writeBytes(dir / "c.mha", z, chead + size + "ElementDataFile = LOCAL\n");
            CerrCapture err;
            CHECK(readVolume(dir / "c.mha").bytes == v.bytes);
            const std::string said = err.text.str();
            INFO("stderr: " << said);
            if (claimed)
                CHECK(said.find("CompressedDataSize = " + std::to_string(claimed) +
                                " but the zlib stream") != std::string::npos);
            else
                CHECK(said.empty());
            fs::remove(dir / "c.mha");
        }
        // The right size: no warning.
        writeBytes(dir / "ok.mha", z,
                   chead + "CompressedDataSize = " + std::to_string(z.size()) +
                       "\nElementDataFile = LOCAL\n");
        CerrCapture err;
        CHECK(readVolume(dir / "ok.mha").bytes == v.bytes);
        CHECK(err.text.str().empty());
        // A stream that really ends early is still truncated.
        writeBytes(dir / "cut.mha", slice(z, 0, z.size() / 2),
                   chead + "CompressedDataSize = 99999\nElementDataFile = LOCAL\n");
        requireInputError([&] { readVolume(dir / "cut.mha"); }, {"cut.mha", "zlib", "truncated"});
    }
}

// ---------------------------------------------------------------------------------------------
// 3. Refusals that say why.

TEST_CASE("non-scalar axis kinds are refused naming the axis and its kind", "[io][bad-input]") {
    const fs::path dir = scratchDir("io_formats_kinds");
    const std::vector<std::uint8_t> data(45, 1);
    const char* kinds[] = {"RGB-color",  "RGBA-color",       "vector",   "list",
                           "complex",    "2-vector",         "3-vector", "3-color",
                           "4-color",    "covariant-vector", "normal",   "3D-symmetric-matrix",
                           "quaternion", "HSV-color",        "point"};
    for (const char* k : kinds) {
        INFO(k);
        writeBytes(dir / "k.nrrd", data,
                   std::string("NRRD0004\ntype: uchar\ndimension: 3\nsizes: 3 3 5\nkinds: ") + k +
                       " domain domain\nencoding: raw\n\n");
        requireInputError([&] { readVolume(dir / "k.nrrd"); }, {"k.nrrd", "axis 0", k, "scalar"});
        fs::remove(dir / "k.nrrd");
    }
    writeBytes(dir / "k2.nrrd", data,
               "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 5 3 3\nkinds: space space RGB-color\n"
               "encoding: raw\n\n");
    requireInputError([&] { readVolume(dir / "k2.nrrd"); }, {"k2.nrrd", "axis 2", "RGB-color"});
    // Spatial kinds pass.
    writeBytes(dir / "ok.nrrd", data,
               "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 5 3 3\nkinds: domain space ???\n"
               "encoding: raw\n\n");
    CHECK(readVolume(dir / "ok.nrrd").dims == glm::ivec3(5, 3, 3));
}

TEST_CASE("a 1-D, 2-D or 4-D file is refused on its dimension before anything else",
          "[io][bad-input]") {
    const fs::path dir = scratchDir("io_formats_dimension");
    // Each header also has something a 3-D reader would question (directions of the wrong count,
    // a colour kind, an unknown type or field); the dimension must be what the message names.
    const std::pair<std::string, std::string> cases[] = {
        {"1", "type: uchar\nsizes: 10\nspace directions: (1,0,0)\nencoding: raw\n"},
        {"2", "type: uchar\nsizes: 5 4\nspace: left-posterior-superior\n"
              "space directions: (1,0,0) (0,1,0)\nencoding: raw\n"},
        {"2", "type: uchar\nsizes: 3 5 4\nkinds: RGB-color domain\nencoding: bzip2\n"},
        {"4", "type: block\nsizes: 5 4 3 2\nframe rate: 7\nencoding: zstd\n"},
    };
    int k = 0;
    for (const auto& [d, fields] : cases) {
        const fs::path f = dir / ("d" + std::to_string(k++) + ".nrrd");
        writeBytes(f, std::vector<std::uint8_t>(60, 0),
                   "NRRD0004\ndimension: " + d + "\n" + fields + "\n");
        requireInputError([&] { readVolume(f); }, {f.filename().string(), "dimension " + d, "3D"});
    }
    writeBytes(dir / "m2.mha", std::vector<std::uint8_t>(20, 0),
               "ElementType = MET_COMPLEX\nDimSize = 5 4\nElementSpacing = 1\nNDims = 2\n"
               "ElementDataFile = LOCAL\n");
    requireInputError([&] { readVolume(dir / "m2.mha"); }, {"m2.mha", "NDims = 2", "3D"});
    writeBytes(dir / "m4.mha", std::vector<std::uint8_t>(20, 0),
               "NDims = 4\nDimSize = 5 4 3 2\nElementType = MET_UCHAR\nElementDataFile = LOCAL\n");
    requireInputError([&] { readVolume(dir / "m4.mha"); }, {"m4.mha", "NDims = 4", "3D"});
}

// ---------------------------------------------------------------------------------------------
// 5. Orientation.

namespace {

// The object: a 6 x 5 x 4 volume (index axis k along world +k), spacing 1, 1.5, 2, voxel 0 at
// world (10, 20, 30), written with its file axes permuted by `perm` (file axis i = world axis
// perm[i]) and flipped where `flip[i]`; returns the header's directions and origin for it.
struct Stored {
    glm::ivec3 dims;
    std::vector<std::uint8_t> bytes;
    glm::dvec3 dirs[3];
    glm::dvec3 origin;
};

RawVolume canonicalObject() {
    RawVolume v = makeTestVolume(VoxelType::UInt16, {6, 5, 4}, {1.0, 1.5, 2.0});
    v.origin = {10, 20, 30};
    return v;
}

Stored store(const RawVolume& c, const int perm[3], const bool flip[3]) {
    Stored s;
    for (int i = 0; i < 3; ++i) {
        s.dims[i] = c.dims[perm[i]];
        glm::dvec3 d(0.0);
        d[perm[i]] = flip[i] ? -c.spacing[perm[i]] : c.spacing[perm[i]];
        s.dirs[i] = d;
    }
    s.origin = c.origin;
    for (int i = 0; i < 3; ++i)
        if (flip[i])
            s.origin[perm[i]] += double(c.dims[perm[i]] - 1) * c.spacing[perm[i]];
    s.bytes.resize(c.bytes.size());
    int idx[3];
    std::size_t out = 0;
    for (idx[2] = 0; idx[2] < s.dims[2]; ++idx[2])
        for (idx[1] = 0; idx[1] < s.dims[1]; ++idx[1])
            for (idx[0] = 0; idx[0] < s.dims[0]; ++idx[0], ++out) {
                int w[3];
                for (int i = 0; i < 3; ++i)
                    w[perm[i]] = flip[i] ? s.dims[i] - 1 - idx[i] : idx[i];
                const std::size_t src =
                    (std::size_t(w[2]) * c.dims[1] + std::size_t(w[1])) * c.dims[0] +
                    std::size_t(w[0]);
                std::memcpy(s.bytes.data() + out * 2, c.bytes.data() + src * 2, 2);
            }
    return s;
}

std::string vec(glm::dvec3 v) {
    std::ostringstream o;
    o.precision(17);
    o << "(" << v.x << "," << v.y << "," << v.z << ")";
    return o.str();
}

Image renderSmall(const RawVolume& raw) {
    const Volume vol = normalize(raw);
    RenderParams p;
    p.width = 40;
    p.height = 32;
    p.mode = Mode::GI_L_O;
    p.keyLight.direction = glm::normalize(glm::dvec3(1.0, -0.6, -0.4));
    p.camera.azimuthDeg = 35;
    p.camera.elevationDeg = 20;
    const TransferFunction tf = builtinTransferFunction("grey");
    return reference::render(vol, tf, p);
}

} // namespace

TEST_CASE("flipped and permuted storage reads as the same voxels, placed in world space",
          "[io][orientation]") {
    const fs::path dir = scratchDir("io_formats_orientation");
    const RawVolume c = canonicalObject();
    const int perms[6][3] = {{0, 1, 2}, {1, 0, 2}, {2, 0, 1}, {0, 2, 1}, {1, 2, 0}, {2, 1, 0}};
    int k = 0;
    for (const auto& perm : perms)
        for (int flips = 0; flips < 8; ++flips) {
            const bool flip[3] = {bool(flips & 1), bool(flips & 2), bool(flips & 4)};
            const Stored s = store(c, perm, flip);
            INFO("perm " << perm[0] << perm[1] << perm[2] << " flips " << flips);
            const std::string sizes = std::to_string(s.dims[0]) + " " + std::to_string(s.dims[1]) +
                                      " " + std::to_string(s.dims[2]);
            // NRRD in LPS.
            const fs::path n = dir / ("o" + std::to_string(k) + ".nrrd");
            writeBytes(n, s.bytes,
                       "NRRD0004\ntype: ushort\ndimension: 3\nsizes: " + sizes +
                           "\nspace: left-posterior-superior\nspace directions: " + vec(s.dirs[0]) +
                           " " + vec(s.dirs[1]) + " " + vec(s.dirs[2]) + "\nspace origin: " +
                           vec(s.origin) + "\nendian: little\nencoding: raw\n\n");
            const RawVolume a = readVolume(n);
            CHECK(a.dims == c.dims);
            CHECK(a.spacing == c.spacing);
            CHECK(glm::length(a.origin - c.origin) < 1e-12);
            CHECK(a.space == "LPS");
            CHECK(a.bytes == c.bytes);
            // The same storage as RAS: x and y of every vector and the origin negated.
            const glm::dvec3 ras(-1, -1, 1);
            const fs::path r = dir / ("o" + std::to_string(k) + "ras.nrrd");
            writeBytes(r, s.bytes,
                       "NRRD0004\ntype: ushort\ndimension: 3\nsizes: " + sizes +
                           "\nspace: RAS\nspace directions: " + vec(s.dirs[0] * ras) + " " +
                           vec(s.dirs[1] * ras) + " " + vec(s.dirs[2] * ras) + "\nspace origin: " +
                           vec(s.origin * ras) + "\nendian: little\nencoding: raw\n\n");
            const RawVolume b = readVolume(r);
            CHECK(b.bytes == c.bytes);
            CHECK(glm::length(b.origin - c.origin) < 1e-12);
            // MetaImage: TransformMatrix rows are the unit axis vectors, ElementSpacing the
            // lengths.
            std::ostringstream m;
            for (int i = 0; i < 3; ++i)
                for (int j = 0; j < 3; ++j)
                    m << (s.dirs[i][j] / glm::length(s.dirs[i])) << " ";
            const fs::path mh = dir / ("o" + std::to_string(k) + ".mha");
            writeBytes(mh, s.bytes,
                       "ObjectType = Image\nNDims = 3\nTransformMatrix = " + m.str() +
                           "\nOffset = " + std::to_string(s.origin.x) + " " +
                           std::to_string(s.origin.y) + " " + std::to_string(s.origin.z) +
                           "\nElementSpacing = " + std::to_string(glm::length(s.dirs[0])) + " " +
                           std::to_string(glm::length(s.dirs[1])) + " " +
                           std::to_string(glm::length(s.dirs[2])) + "\nDimSize = " + sizes +
                           "\nElementType = MET_USHORT\nElementDataFile = LOCAL\n");
            const RawVolume mm = readVolume(mh);
            CHECK(mm.bytes == c.bytes);
            CHECK(mm.spacing == c.spacing);
            CHECK(glm::length(mm.origin - c.origin) < 1e-9);
            ++k;
        }
}

TEST_CASE("the same object stored flipped or permuted renders the same image",
          "[io][orientation]") {
    const fs::path dir = scratchDir("io_formats_orientation_render");
    const RawVolume c = canonicalObject();
    const int identity[3] = {0, 1, 2}, swapXY[3] = {1, 0, 2};
    const bool none[3] = {false, false, false}, flipX[3] = {true, false, false};
    const auto write = [&](const std::string& name, const Stored& s) {
        writeBytes(dir / name, s.bytes,
                   "NRRD0004\ntype: ushort\ndimension: 3\nsizes: " + std::to_string(s.dims[0]) +
                       " " + std::to_string(s.dims[1]) + " " + std::to_string(s.dims[2]) +
                       "\nspace: LPS\nspace directions: " + vec(s.dirs[0]) + " " + vec(s.dirs[1]) +
                       " " + vec(s.dirs[2]) + "\nspace origin: " + vec(s.origin) +
                       "\nendian: little\nencoding: raw\n\n");
        return readVolume(dir / name);
    };
    const Image truth = renderSmall(write("plain.nrrd", store(c, identity, none)));
    const double flipped =
        compareImages(truth, renderSmall(write("flipx.nrrd", store(c, identity, flipX)))).psnr;
    const double swapped =
        compareImages(truth, renderSmall(write("swapxy.nrrd", store(c, swapXY, none)))).psnr;
    std::printf("orientation: PSNR flipped-x vs plain %g dB, x/y swapped vs plain %g dB\n", flipped,
                swapped);
    CHECK(flipped >= 60.0);
    CHECK(swapped >= 60.0);
}

TEST_CASE("AnatomicalOrientation without a TransformMatrix; oblique and sheared directions",
          "[io][orientation]") {
    const fs::path dir = scratchDir("io_formats_anatomical");
    const RawVolume c = canonicalObject();
    // LAI in ITK's letters: x from left to right, i.e. world -x: the file holds x flipped.
    const int identity[3] = {0, 1, 2};
    const bool flipX[3] = {true, false, false};
    const Stored s = store(c, identity, flipX);
    writeBytes(dir / "lai.mha", s.bytes,
               "NDims = 3\nAnatomicalOrientation = LAI\nElementSpacing = 1 1.5 2\n"
               "DimSize = 6 5 4\nElementType = MET_USHORT\nElementDataFile = LOCAL\n");
    CHECK(readVolume(dir / "lai.mha").bytes == c.bytes);
    writeBytes(dir / "bad.mha", s.bytes,
               "NDims = 3\nAnatomicalOrientation = LXI\nDimSize = 6 5 4\nElementType = "
               "MET_USHORT\nElementDataFile = LOCAL\n");
    requireInputError([&] { readVolume(dir / "bad.mha"); },
                      {"bad.mha", "AnatomicalOrientation", "LXI"});

    // 10 degrees about z: the voxels stay as stored (the nearest axes are the file's own) and
    // the rotation is kept in the orientation, without a warning.
    const double a = 10.0 * 3.14159265358979323846 / 180.0;
    std::ostringstream dirs;
    dirs.precision(17);
    dirs << "(" << std::cos(a) << "," << std::sin(a) << ",0) (" << -1.5 * std::sin(a) << ","
         << 1.5 * std::cos(a) << ",0) (0,0,2)";
    writeBytes(
        dir / "oblique.nrrd", c.bytes,
        "NRRD0004\ntype: ushort\ndimension: 3\nsizes: 6 5 4\nspace: LPS\nspace directions: " +
            dirs.str() + "\nendian: little\nencoding: raw\n\n");
    {
        CerrCapture err;
        const RawVolume o = readVolume(dir / "oblique.nrrd");
        CHECK(o.bytes == c.bytes);
        CHECK(o.spacing.y == Approx(1.5));
        CHECK(glm::length(o.orientation[0] - glm::dvec3(std::cos(a), std::sin(a), 0)) < 1e-15);
        CHECK(glm::length(o.orientation[1] - glm::dvec3(-std::sin(a), std::cos(a), 0)) < 1e-15);
        CHECK(o.orientation[2] == glm::dvec3(0, 0, 1));
        CHECK(normalize(o).orientation == o.orientation);
        INFO("stderr: " << err.text.str());
        CHECK(err.text.str().find("warning") == std::string::npos);
        // Written back, the directions and the voxels read as they were.
        fs::remove(dir / "oblique_back.nrrd");
        writeNrrd(dir / "oblique_back.nrrd", o, Compression::None);
        const RawVolume back = readVolume(dir / "oblique_back.nrrd");
        CHECK(back.bytes == o.bytes);
        for (int k = 0; k < 3; ++k)
            CHECK(glm::length(back.orientation[k] - o.orientation[k]) < 1e-15);
        fs::remove(dir / "oblique_back.mha");
        writeMetaImage(dir / "oblique_back.mha", o, Compression::None);
        const RawVolume meta = readVolume(dir / "oblique_back.mha");
        CHECK(meta.bytes == o.bytes);
        for (int k = 0; k < 3; ++k)
            CHECK(glm::length(meta.orientation[k] - o.orientation[k]) < 1e-15);
    }
    // Sheared directions (y 10 degrees off x's normal) have no rotation: the nearest orthonormal
    // frame is used, with a warning that gives the angle.
    std::ostringstream sheared;
    sheared.precision(17);
    sheared << "(1,0,0) (" << 1.5 * std::sin(a) << "," << 1.5 * std::cos(a) << ",0) (0,0,2)";
    writeBytes(dir / "sheared.nrrd", c.bytes,
               "NRRD0004\ntype: ushort\ndimension: 3\nsizes: 6 5 4\nspace: LPS\n"
               "space directions: " +
                   sheared.str() + "\nendian: little\nencoding: raw\n\n");
    {
        CerrCapture err;
        const RawVolume o = readVolume(dir / "sheared.nrrd");
        CHECK(o.bytes == c.bytes);
        const glm::dmat3 q = o.orientation;
        CHECK(std::fabs(glm::dot(q[0], q[1])) < 1e-12);
        CHECK(std::fabs(glm::determinant(q) - 1.0) < 1e-12);
        INFO("stderr: " << err.text.str());
        CHECK(err.text.str().find("not orthogonal") != std::string::npos);
        CHECK(err.text.str().find("up to 5 degrees") != std::string::npos);
    }
    // Directions that span no volume are an error.
    writeBytes(dir / "flat.nrrd", c.bytes,
               "NRRD0004\ntype: ushort\ndimension: 3\nsizes: 6 5 4\nspace: LPS\n"
               "space directions: (1,0,0) (2,0,0) (0,0,1)\nendian: little\nencoding: raw\n\n");
    requireInputError([&] { readVolume(dir / "flat.nrrd"); }, {"flat.nrrd", "linearly dependent"});
}

TEST_CASE("writers record the world placement and read it back", "[io][orientation]") {
    const fs::path dir = scratchDir("io_formats_write_orientation");
    RawVolume c = canonicalObject();
    c.space = "LPS";
    writeNrrd(dir / "w.nhdr", c, Compression::Gzip);
    writeMetaImage(dir / "w.mha", c, Compression::None);
    for (const char* f : {"w.nhdr", "w.mha"}) {
        INFO(f);
        const RawVolume b = readVolume(dir / f);
        CHECK(b.bytes == c.bytes);
        CHECK(b.origin == c.origin);
        CHECK(b.space == "LPS");
    }
}

TEST_CASE("a uint8 0/1 mask file renders visibly under the default window", "[io][window]") {
    const fs::path dir = scratchDir("io_formats_mask_render");
    RawVolume mask;
    mask.dims = {12, 12, 12};
    mask.type = VoxelType::UInt8;
    mask.bytes.assign(mask.voxelCount(), 0);
    for (int z = 0; z < 12; ++z)
        for (int y = 0; y < 12; ++y)
            for (int x = 0; x < 12; ++x)
                if ((x - 5.5) * (x - 5.5) + (y - 5.5) * (y - 5.5) + (z - 5.5) * (z - 5.5) < 16)
                    mask.bytes[std::size_t((z * 12 + y) * 12 + x)] = 1;
    writeNrrd(dir / "mask.nrrd", mask, Compression::Gzip);
    RawVolume empty = mask;
    std::fill(empty.bytes.begin(), empty.bytes.end(), std::uint8_t(0));
    const Image shown = renderSmall(readVolume(dir / "mask.nrrd"));
    const Image blank = renderSmall(empty);
    const DiffMetrics d = compareImages(shown, blank);
    std::printf("mask: max abs difference to an empty volume's image %g\n", d.maxAbs);
    CHECK(d.maxAbs > 0.2);
}
