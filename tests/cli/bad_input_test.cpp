// The keylight command on bad input (issue 6). Each case runs the real binary under `timeout 60`
// and checks: exit code exactly 1 (an InputError/Error reported by main, not a crash, a signal, a
// hang or CLI11's own exit codes), stderr names the file or flag and what was expected, and no
// output file appears (an existing one is left byte for byte as it was). Every input is generated
// here, in the test's scratch folder.
#include "common/image.h"
#include "tests/support/deflate.h"
#include "tests/support/test_support.h"

#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <sys/wait.h>
#include <vector>

namespace fs = std::filesystem;

namespace {

using Bytes = std::vector<std::uint8_t>;
using keylight::test::deflated;

fs::path scratch() {
    static const fs::path dir = keylight::test::scratchDir("cli_bad_input");
    return dir;
}

void writeFile(const fs::path& path, const std::string& text, const Bytes& data = {}) {
    std::ofstream out(path, std::ios::binary);
    out << text;
    out.write(reinterpret_cast<const char*>(data.data()), std::streamsize(data.size()));
    REQUIRE(out.good());
}

std::string readFile(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
}

Bytes ramp(std::size_t n) {
    Bytes b(n);
    for (std::size_t i = 0; i < n; ++i)
        b[i] = std::uint8_t(i * 37 + 11);
    return b;
}

Bytes floats(std::size_t n, std::size_t badIndex, float bad) {
    Bytes b(n * 4);
    for (std::size_t i = 0; i < n; ++i) {
        const float v = i == badIndex ? bad : float(i) * 0.25f;
        std::memcpy(b.data() + i * 4, &v, 4);
    }
    return b;
}

/// "NRRD0004\n" + fields + blank line (attached header).
std::string nrrd(const std::string& fields) {
    return "NRRD0004\n" + fields + "\n";
}
const std::string kNrrdU8 = "type: uchar\ndimension: 3\nsizes: 4 4 4\nencoding: raw\n";

/// A MetaImage header ending in ElementDataFile.
std::string mhd(const std::string& fields, const std::string& dataFile = "LOCAL") {
    return "ObjectType = Image\n" + fields + "ElementDataFile = " + dataFile + "\n";
}
const std::string kMhdU8 = "NDims = 3\nDimSize = 4 4 4\nElementType = MET_UCHAR\n";

// The inputs every case reads, made once.
void makeInputs() {
    static bool made = false;
    if (made)
        return;
    made = true;
    const fs::path d = scratch();
    writeFile(d / "good.nrrd", nrrd(kNrrdU8), ramp(64));
    writeFile(d / "v1000.raw", "", ramp(1000));
    writeFile(d / "v999.raw", "", ramp(999));
    writeFile(d / "v1001.raw", "", ramp(1001));
    writeFile(d / "nan.raw", "", floats(64, 1 + 4 * 2 + 16 * 3, std::nanf("")));
    writeFile(d / "inf.raw", "", floats(64, 5, -std::numeric_limits<float>::infinity()));
    writeFile(d / "in.pfm", "", ramp(1000)); // a raw volume whose name is also an image name

    // NRRD
    writeFile(d / "trunc.nrrd", nrrd(kNrrdU8), ramp(63));
    writeFile(d / "over.nrrd", nrrd(kNrrdU8), ramp(65));
    writeFile(d / "detached.nhdr",
              "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 5 4 4\nencoding: raw\n"
              "data file: detached.raw\n");
    writeFile(d / "detached.raw", "", ramp(64)); // 64 bytes, header says 80
    writeFile(d / "nodata.nhdr",
              "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 4 4 4\nencoding: raw\n"
              "data file: missing.raw\n");
    writeFile(d / "unknown_field.nrrd", nrrd(kNrrdU8 + "frobnication: 3\n"), ramp(64));
    writeFile(d / "enc_zstd.nrrd",
              nrrd("type: uchar\ndimension: 3\nsizes: 4 4 4\nencoding: zstd\n"), ramp(64));
    writeFile(d / "enc_bzip2.nrrd",
              nrrd("type: uchar\ndimension: 3\nsizes: 4 4 4\nencoding: bzip2\n"), ramp(64));
    writeFile(d / "enc_ascii.nrrd",
              nrrd("type: uchar\ndimension: 3\nsizes: 4 4 4\nencoding: ascii\n"), {});
    {
        std::string text;
        for (int i = 0; i < 64; ++i)
            text += i == 37 ? "300 " : std::to_string(i) + " ";
        writeFile(d / "ascii_range.nrrd",
                  nrrd("type: uchar\ndimension: 3\nsizes: 4 4 4\nencoding: ascii\n") + text);
    }
    writeFile(d / "ascii_skip.nrrd",
              nrrd("type: uchar\ndimension: 3\nsizes: 4 4 4\nencoding: text\nbyte skip: -1\n"), {});
    writeFile(d / "type_int64.nrrd",
              nrrd("type: int64\ndimension: 3\nsizes: 4 4 4\nencoding: raw\n"), ramp(512));
    writeFile(d / "kind_rgb.nrrd",
              nrrd("type: uchar\ndimension: 3\nsizes: 3 3 5\nkinds: RGB-color domain domain\n"
                   "encoding: raw\n"),
              ramp(45));
    writeFile(d / "kind_vector.nrrd",
              nrrd("type: float\ndimension: 3\nsizes: 4 4 3\nkinds: domain domain 3-vector\n"
                   "encoding: raw\n"),
              ramp(192));
    writeFile(d / "dim2_dirs.nrrd",
              nrrd("type: uchar\ndimension: 2\nsizes: 8 8\nspace: left-posterior-superior\n"
                   "space directions: (1,0,0) (0,1,0)\nencoding: raw\n"),
              ramp(64));
    writeFile(d / "dim1.nrrd", nrrd("type: uchar\ndimension: 1\nsizes: 64\nencoding: raw\n"),
              ramp(64));
    writeFile(d / "multi_missing.nhdr",
              "NRRD0004\n" + kNrrdU8 + "data file: slice%03d.raw 1 4 1\n");
    writeFile(d / "multi_count.nhdr", "NRRD0004\n" + kNrrdU8 + "data file: LIST\nv999.raw\n");
    writeFile(d / "multi_nod.nhdr", "NRRD0004\n" + kNrrdU8 + "data file: slice%s.raw 1 4 1\n");
    writeFile(d / "space_time.nrrd", nrrd(kNrrdU8 + "space: right-anterior-superior-time\n"),
              ramp(64));
    writeFile(d / "dirs_flat.nrrd",
              nrrd(kNrrdU8 + "space: LPS\nspace directions: (1,0,0) (1,0,0) (0,0,1)\n"), ramp(64));
    writeFile(d / "dim4.nrrd", nrrd("type: uchar\ndimension: 4\nsizes: 4 4 4 1\nencoding: raw\n"),
              ramp(64));
    writeFile(d / "size0.nrrd", nrrd("type: uchar\ndimension: 3\nsizes: 0 4 4\nencoding: raw\n"),
              ramp(64));
    writeFile(d / "sizeneg.nrrd", nrrd("type: uchar\ndimension: 3\nsizes: 4 -4 4\nencoding: raw\n"),
              ramp(64));
    writeFile(d / "overflow.nrrd",
              nrrd("type: float\ndimension: 3\nsizes: 2147483647 2147483647 2147483647\n"
                   "encoding: raw\n"),
              ramp(64));
    writeFile(d / "huge_size.nrrd",
              nrrd("type: uchar\ndimension: 3\nsizes: 4 4 99999999999999999999\nencoding: raw\n"),
              ramp(64));
    writeFile(d / "spacing0.nrrd", nrrd(kNrrdU8 + "spacings: 0 1 1\n"), ramp(64));
    writeFile(d / "spacingneg.nrrd", nrrd(kNrrdU8 + "spacings: 1 -2 1\n"), ramp(64));
    writeFile(d / "spacingnan.nrrd", nrrd(kNrrdU8 + "spacings: 1 1 nan\n"), ramp(64));
    writeFile(d / "spacinginf.nrrd", nrrd(kNrrdU8 + "spacings: inf 1 1\n"), ramp(64));
    writeFile(d / "spacing2.nrrd", nrrd(kNrrdU8 + "spacings: 1 1\n"), ramp(64));
    writeFile(d / "noblank.nrrd", "NRRD0004\n" + kNrrdU8, ramp(64));
    writeFile(d / "badmagic.nrrd", "NRDD0004\n" + kNrrdU8 + "\n", ramp(64));
    writeFile(d / "empty.nrrd", "");
    writeFile(d / "noencoding.nrrd", nrrd("type: uchar\ndimension: 3\nsizes: 4 4 4\n"), ramp(64));
    writeFile(d / "endian.nrrd",
              nrrd("type: ushort\ndimension: 3\nsizes: 4 4 4\nendian: middle\nencoding: raw\n"),
              ramp(128));
    writeFile(d / "lineskip.nrrd", nrrd(kNrrdU8 + "line skip: 1000\n"), ramp(64));
    writeFile(d / "nanvoxel.nrrd",
              nrrd("type: float\ndimension: 3\nsizes: 4 4 4\nendian: little\nencoding: raw\n"),
              floats(64, 7, std::nanf("")));
    const Bytes gz = deflated(ramp(64), true);
    writeFile(d / "gz_corrupt.nrrd",
              nrrd("type: uchar\ndimension: 3\nsizes: 4 4 4\nencoding: gzip\n"),
              Bytes{0x1f, 0x8b, 0x08, 0x00, 0xde, 0xad, 0xbe, 0xef, 0x00, 0x03,
                    0xff, 0xff, 0xff, 0xff, 0x12, 0x34, 0x56, 0x78, 0x9a, 0xbc});
    writeFile(d / "gz_trunc.nrrd",
              nrrd("type: uchar\ndimension: 3\nsizes: 4 4 4\nencoding: gzip\n"),
              Bytes(gz.begin(), gz.begin() + std::ptrdiff_t(gz.size() / 2)));
    writeFile(d / "gz_short.nrrd",
              nrrd("type: uchar\ndimension: 3\nsizes: 8 8 8\nencoding: gzip\n"), gz);
    writeFile(d / "gz_long.nrrd", nrrd("type: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: gzip\n"),
              gz);
    // A 100-byte gzip stream whose header claims 2 GiB: must fail fast, without allocating it.
    writeFile(d / "gz_claims_2gib.nrrd",
              nrrd("type: ushort\ndimension: 3\nsizes: 1024 1024 1024\nendian: little\n"
                   "encoding: gzip\n"),
              deflated(Bytes(100, 0), true));
    writeFile(d / "gz_none.nrrd", nrrd("type: uchar\ndimension: 3\nsizes: 4 4 4\nencoding: gzip\n"),
              {});

    // MetaImage
    writeFile(d / "met_longlong.mha",
              mhd("NDims = 3\nDimSize = 4 4 4\nElementType = MET_LONG_LONG\n") + "", ramp(512));
    writeFile(d / "ndims4.mha",
              mhd("NDims = 4\nDimSize = 4 4 2 2\nElementType = MET_UCHAR_ARRAY\n"), ramp(64));
    writeFile(d / "met_pattern.mhd", mhd(kMhdU8, "slice%d.raw 1 4 1"));
    writeFile(d / "met_zlist.mhd",
              mhd(kMhdU8 + "CompressedData = True\n", "LIST\na.z\nb.z\nc.z\nd.z"));
    writeFile(d / "met_orient.mha", mhd(kMhdU8 + "AnatomicalOrientation = XYZ\n"), ramp(64));
    writeFile(d / "ndims2.mha", mhd("NDims = 2\nDimSize = 4 4\nElementType = MET_UCHAR\n"),
              ramp(16));
    writeFile(d / "dimsize0.mha", mhd("NDims = 3\nDimSize = 4 0 4\nElementType = MET_UCHAR\n"),
              ramp(16));
    writeFile(d / "dimsize_overflow.mha",
              mhd("NDims = 3\nDimSize = 2147483647 2147483647 2147483647\n"
                  "ElementType = MET_FLOAT\n"),
              ramp(16));
    writeFile(d / "spacingneg.mha", mhd(kMhdU8 + "ElementSpacing = 1 1 -1\n"), ramp(64));
    writeFile(d / "ascii.mha", mhd(kMhdU8 + "BinaryData = False\n"), ramp(64));
    writeFile(d / "channels.mha", mhd(kMhdU8 + "ElementNumberOfChannels = 3\n"), ramp(192));
    writeFile(d / "list.mhd", mhd(kMhdU8, "LIST"));
    writeFile(d / "nodatafile.mha", kMhdU8, ramp(64));
    writeFile(d / "trunc.mha", mhd(kMhdU8), ramp(60));
    writeFile(d / "over.mha", mhd(kMhdU8), ramp(70));
    writeFile(d / "missing_data.mhd", mhd(kMhdU8, "missing.raw"));
    writeFile(d / "zcorrupt.mha", mhd(kMhdU8 + "CompressedData = True\n"),
              Bytes{0x78, 0x9c, 0xde, 0xad, 0xbe, 0xef, 0x01, 0x02, 0x03});
    {
        Bytes z = deflated(ramp(64), false);
        z.resize(z.size() / 2);
        writeFile(d / "zsize.mha",
                  mhd(kMhdU8 + "CompressedData = True\nCompressedDataSize = 100000\n"), z);
    }
    writeFile(d / "badbool.mha", mhd(kMhdU8 + "CompressedData = Maybe\n"), ramp(64));
    writeFile(d / "badline.mha", "ObjectType = Image\nthis line has no equals sign\n");

    // Transfer functions
    writeFile(d / "malformed.json", "[{\"Name\": \"x\", \"RGBPoints\": [0, 1, 1, 1,]");
    writeFile(d / "rgb_order.json",
              R"([{"Name": "o", "RGBPoints": [0, 0, 0, 0, 10, 1, 1, 1, 5, 1, 0, 0]}])");
    writeFile(d / "alpha_order.json",
              R"([{"Name": "o", "RGBPoints": [0, 0, 0, 0, 10, 1, 1, 1],
                  "Points": [0, 0, 0.5, 0, 8, 1, 0.5, 0, 3, 0.5, 0.5, 0]}])");
    writeFile(d / "rgb_count.json", R"([{"Name": "c", "RGBPoints": [0, 0, 0, 0, 10, 1, 1]}])");
    writeFile(d / "alpha_range.json",
              R"([{"Name": "a", "RGBPoints": [0, 0, 0, 0, 10, 1, 1, 1],
                  "Points": [0, 0, 0.5, 0, 10, 1.5, 0.5, 0]}])");
    writeFile(d / "rgb_string.json", R"([{"Name": "s", "RGBPoints": [0, 0, "zero", 0]}])");
    writeFile(d / "no_rgb.json", R"([{"Name": "n", "Points": [0, 0, 0.5, 0]}])");
    writeFile(d / "number.json", "42");
    writeFile(d / "empty_array.json", "[]");
    writeFile(d / "colorspace.json",
              R"([{"Name": "c", "ColorSpace": "CMYK", "RGBPoints": [0, 0, 0, 0, 1, 1, 1, 1]}])");

    // Images for diff
    keylight::writeImage(d / "a4x4.pfm", keylight::Image(4, 4));
    keylight::writeImage(d / "b4x5.pfm", keylight::Image(4, 5));
    writeFile(d / "garbage.png", "this is not a PNG file");
    writeFile(d / "existing_map.png", "map that must stay");
}

struct Case {
    std::string name;
    std::vector<std::string> args;   ///< after "keylight"; "{out}" becomes this case's output
    std::vector<std::string> expect; ///< substrings stderr must contain
    std::string env = "";            ///< assignments put before the command
};

std::string quote(const std::string& s) {
    std::string q = "'";
    for (char c : s)
        q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return q + "'";
}

struct Result {
    int exitCode = -1;
    std::string out, err, command;
};

Result run(const std::vector<std::string>& args, const std::string& env) {
    const fs::path d = scratch();
    Result r;
    r.command = "cd " + quote(d.string()) + " && " + env + (env.empty() ? "" : " ") +
                "timeout 60 " + quote(KEYLIGHT_BINARY);
    for (const auto& a : args)
        r.command += " " + quote(a);
    const int status = std::system((r.command + " >stdout.txt 2>stderr.txt").c_str());
    r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : 1000 + status;
    r.out = readFile(d / "stdout.txt");
    r.err = readFile(d / "stderr.txt");
    return r;
}

int runCases(const std::string& group, const std::vector<Case>& cases) {
    makeInputs();
    const fs::path d = scratch();
    int index = 0;
    for (const auto& c : cases) {
        const std::string out = group + "_" + std::to_string(index++) + ".png";
        std::vector<std::string> args;
        for (const auto& a : c.args)
            args.push_back(a == "{out}" ? out : a);
        const Result r = run(args, c.env);
        INFO("case: " << c.name << "\ncommand: " << r.command << "\nexit code: " << r.exitCode
                      << "\nstderr: " << r.err << "stdout: " << r.out);
        CHECK(r.exitCode == 1); // 124: hang (timeout), >= 128: signal, 2: unexpected exception
        for (const auto& e : c.expect)
            CHECK_THAT(r.err, Catch::Matchers::Contains(e, Catch::CaseSensitive::No));
        CHECK_FALSE(fs::exists(d / out));
    }
    return int(cases.size());
}

int gCases = 0;

// A valid small volume, image size and output: each flag case changes one thing.
std::vector<std::string> withGood(std::vector<std::string> extra) {
    std::vector<std::string> a = {"render", "good.nrrd", "-o", "{out}", "--size", "8x8"};
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
}
std::vector<std::string> rawArgs(const std::string& file, std::vector<std::string> extra) {
    std::vector<std::string> a = {"render", file, "-o", "{out}", "--size", "8x8"};
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
}

} // namespace

TEST_CASE("the inputs of the bad-input cases are valid where they should be", "[cli]") {
    makeInputs();
    // The base command of the flag cases must succeed, or every flag case would pass vacuously.
    const Result r =
        run({"render", "good.nrrd", "-o", "base_ok.png", "--size", "8x8", "--backend", "reference"},
            "");
    INFO(r.command << "\n" << r.err);
    REQUIRE(r.exitCode == 0);
    REQUIRE(fs::exists(scratch() / "base_ok.png"));
    const Result raw = run({"render", "v1000.raw", "--dims", "10,10,10", "--type", "uint8", "-o",
                            "raw_ok.png", "--size", "8x8", "--backend", "reference"},
                           "");
    INFO(raw.command << "\n" << raw.err);
    REQUIRE(raw.exitCode == 0);
}

TEST_CASE("raw files with a bad layout or bad voxels", "[cli]") {
    const std::vector<std::string> u8 = {"--dims", "10,10,10", "--type", "uint8"};
    auto with = [&](std::vector<std::string> a) {
        a.insert(a.end(), u8.begin(), u8.end());
        return a;
    };
    gCases += runCases(
        "raw",
        {
            {"truncated raw", rawArgs("v999.raw", with({})), {"v999.raw", "truncated", "1000"}},
            {"oversized raw", rawArgs("v1001.raw", with({})), {"v1001.raw", "oversized", "1000"}},
            {"raw without --dims", rawArgs("v1000.raw", {}), {"v1000.raw", "--dims"}},
            {"--type without --dims",
             rawArgs("v1000.raw", {"--type", "uint8"}),
             {"--type", "--dims"}},
            {"--dims without --type",
             rawArgs("v1000.raw", {"--dims", "10,10,10"}),
             {"--type", "expected"}},
            {"--dims zero",
             rawArgs("v1000.raw", {"--dims", "0,10,10", "--type", "uint8"}),
             {"--dims", "positive"}},
            {"--dims negative",
             rawArgs("v1000.raw", {"--dims", "-10,10,10", "--type", "uint8"}),
             {"--dims", "positive"}},
            {"--dims two values",
             rawArgs("v1000.raw", {"--dims", "10,10", "--type", "uint8"}),
             {"--dims", "X,Y,Z"}},
            {"--dims fraction",
             rawArgs("v1000.raw", {"--dims", "10.5,10,10", "--type", "uint8"}),
             {"--dims", "integers"}},
            {"--dims text",
             rawArgs("v1000.raw", {"--dims", "ten,10,10", "--type", "uint8"}),
             {"--dims", "numbers"}},
            {"--dims beyond the limit",
             rawArgs("v1000.raw", {"--dims", "2000000,1,1", "--type", "uint8"}),
             {"--dims", "expected"}},
            {"--dims at the limit: 2^62 bytes claimed",
             rawArgs("v1000.raw", {"--dims", "1048576,1048576,1048576", "--type", "float32"}),
             {"v1000.raw", "truncated"}},
            {"--type unknown",
             rawArgs("v1000.raw", {"--dims", "10,10,10", "--type", "int64"}),
             {"--type", "int8, uint8, int16, uint16, int32, uint32, float32, float64"}},
            {"--type float64 of the wrong size",
             rawArgs("v1000.raw", {"--dims", "10,10,10", "--type", "float64"}),
             {"v1000.raw", "truncated", "8000"}},
            {"--spacing zero", rawArgs("v1000.raw", with({"--spacing", "0,1,1"})), {"--spacing"}},
            {"--spacing negative",
             rawArgs("v1000.raw", with({"--spacing", "1,-1,1"})),
             {"--spacing", "positive"}},
            {"--spacing nan", rawArgs("v1000.raw", with({"--spacing", "1,nan,1"})), {"--spacing"}},
            {"--spacing one value",
             rawArgs("v1000.raw", with({"--spacing", "1"})),
             {"--spacing", "X,Y,Z"}},
            {"float32 raw with a NaN voxel",
             rawArgs("nan.raw", {"--dims", "4,4,4", "--type", "float32"}),
             {"nan.raw", "NaN", "x 1, y 2, z 3"}},
            {"float32 raw with an infinite voxel",
             rawArgs("inf.raw", {"--dims", "4,4,4", "--type", "float32"}),
             {"inf.raw", "infinite", "x 1, y 1, z 0"}},
            {"missing volume file", rawArgs("does_not_exist.nrrd", {}), {"does_not_exist.nrrd"}},
            {"a folder as the volume", rawArgs(".", u8), {"."}},
        });
}

TEST_CASE("NRRD files with unsupported or inconsistent headers", "[cli]") {
    auto nrrdCase = [](const std::string& name, const std::string& file,
                       std::vector<std::string> expect) {
        expect.insert(expect.begin(), file);
        return Case{name, rawArgs(file, {}), expect};
    };
    gCases += runCases(
        "nrrd",
        {
            nrrdCase("attached data truncated", "trunc.nrrd", {"truncated", "64"}),
            nrrdCase("attached data oversized", "over.nrrd", {"oversized", "64"}),
            nrrdCase("detached data disagrees with sizes", "detached.nhdr",
                     {"truncated", "80", "detached.raw"}),
            nrrdCase("detached data file missing", "nodata.nhdr", {"missing.raw", "not exist"}),
            nrrdCase("unknown field", "unknown_field.nrrd", {"frobnication", "unknown field"}),
            nrrdCase("encoding zstd", "enc_zstd.nrrd", {"zstd", "raw, gzip (gz), bzip2"}),
            nrrdCase("bzip2 encoding of data that is not bzip2", "enc_bzip2.nrrd",
                     {"corrupt bzip2"}),
            nrrdCase("ascii encoding without data", "enc_ascii.nrrd", {"truncated"}),
            nrrdCase("ascii value out of the type's range", "ascii_range.nrrd",
                     {"value 38", "300", "range"}),
            nrrdCase("text encoding with byte skip -1", "ascii_skip.nrrd",
                     {"byte skip -1", "ascii"}),
            nrrdCase("type int64", "type_int64.nrrd", {"int64", "supported types"}),
            nrrdCase("RGB-color axis", "kind_rgb.nrrd", {"axis 0", "RGB-color", "scalar"}),
            nrrdCase("3-vector axis", "kind_vector.nrrd", {"axis 2", "3-vector", "scalar"}),
            nrrdCase("dimension 4", "dim4.nrrd", {"dimension 4", "3"}),
            nrrdCase("2-D with space directions: refused on its dimension", "dim2_dirs.nrrd",
                     {"dimension 2", "3D"}),
            nrrdCase("dimension 1", "dim1.nrrd", {"dimension 1", "3D"}),
            nrrdCase("multi-file data with a missing file", "multi_missing.nhdr",
                     {"slice001.raw", "does not exist"}),
            nrrdCase("LIST of fewer files than slices", "multi_count.nhdr",
                     {"1 data files", "4 pieces"}),
            nrrdCase("file pattern without %d", "multi_nod.nhdr", {"%d"}),
            nrrdCase("space with a time axis", "space_time.nrrd", {"time", "3-D"}),
            nrrdCase("linearly dependent space directions", "dirs_flat.nrrd",
                     {"space directions", "linearly dependent"}),
            nrrdCase("size zero", "size0.nrrd", {"size along x is 0", "> 0"}),
            nrrdCase("size negative", "sizeneg.nrrd", {"size along y is -4", "> 0"}),
            nrrdCase("sizes overflow 64 bits", "overflow.nrrd", {"overflow"}),
            nrrdCase("size beyond long long", "huge_size.nrrd", {"not an integer"}),
            nrrdCase("spacing zero", "spacing0.nrrd", {"spacing along x", "> 0"}),
            nrrdCase("spacing negative", "spacingneg.nrrd", {"spacing along y", "> 0"}),
            nrrdCase("spacing nan", "spacingnan.nrrd", {"spacing along z", "finite"}),
            nrrdCase("spacing inf", "spacinginf.nrrd", {"spacing along x", "finite"}),
            nrrdCase("two spacings", "spacing2.nrrd", {"spacings has 2 values"}),
            nrrdCase("attached header without the blank line", "noblank.nrrd",
                     {"binary data", "blank line"}),
            nrrdCase("bad magic", "badmagic.nrrd", {"magic"}),
            nrrdCase("empty file", "empty.nrrd", {"magic"}),
            nrrdCase("no encoding", "noencoding.nrrd", {"missing field 'encoding'"}),
            nrrdCase("endian middle", "endian.nrrd", {"middle", "little or big"}),
            nrrdCase("line skip past the end", "lineskip.nrrd", {"line skip"}),
            nrrdCase("float NaN voxel", "nanvoxel.nrrd", {"NaN", "x 3, y 1, z 0"}),
            nrrdCase("corrupt gzip", "gz_corrupt.nrrd", {"corrupt gzip"}),
            nrrdCase("truncated gzip", "gz_trunc.nrrd", {"gzip", "truncated"}),
            nrrdCase("gzip with less data than sizes", "gz_short.nrrd", {"truncated", "512"}),
            nrrdCase("gzip with more data than sizes", "gz_long.nrrd", {"oversized", "8"}),
            nrrdCase("gzip of 100 bytes claiming 2 GiB", "gz_claims_2gib.nrrd",
                     {"truncated", "2147483648"}),
            nrrdCase("gzip encoding without data", "gz_none.nrrd", {"no data"}),
        });
}

TEST_CASE("MetaImage files with unsupported or inconsistent headers", "[cli]") {
    auto mhdCase = [](const std::string& name, const std::string& file,
                      std::vector<std::string> expect) {
        expect.insert(expect.begin(), file);
        return Case{name, rawArgs(file, {}), expect};
    };
    gCases += runCases(
        "mhd",
        {
            mhdCase("MET_LONG_LONG", "met_longlong.mha", {"MET_LONG_LONG", "supported"}),
            mhdCase("NDims 2", "ndims2.mha", {"NDims", "3"}),
            mhdCase("NDims 4 (refused before its element type)", "ndims4.mha", {"NDims = 4", "3D"}),
            mhdCase("%d pattern with missing files", "met_pattern.mhd",
                    {"slice1.raw", "does not exist"}),
            mhdCase("compressed LIST", "met_zlist.mhd", {"CompressedData", "4 data files"}),
            mhdCase("AnatomicalOrientation XYZ", "met_orient.mha",
                    {"AnatomicalOrientation", "XYZ", "R/L"}),
            mhdCase("DimSize zero", "dimsize0.mha", {"size along y is 0"}),
            mhdCase("DimSize overflows 64 bits", "dimsize_overflow.mha", {"overflow"}),
            mhdCase("negative spacing", "spacingneg.mha", {"spacing along z", "> 0"}),
            mhdCase("ASCII data", "ascii.mha", {"BinaryData", "True"}),
            mhdCase("three channels", "channels.mha", {"ElementNumberOfChannels", "1 channel"}),
            mhdCase("LIST without file names", "list.mhd", {"LIST", "no file names"}),
            mhdCase("no ElementDataFile", "nodatafile.mha", {"binary data", "ElementDataFile"}),
            mhdCase("data truncated", "trunc.mha", {"truncated", "64"}),
            mhdCase("data oversized", "over.mha", {"oversized", "64"}),
            mhdCase("data file missing", "missing_data.mhd", {"missing.raw", "not exist"}),
            mhdCase("corrupt zlib", "zcorrupt.mha", {"zlib"}),
            mhdCase("cut zlib stream, CompressedDataSize beyond the file", "zsize.mha",
                    {"zlib", "truncated"}),
            mhdCase("CompressedData = Maybe", "badbool.mha", {"Maybe", "True or False"}),
            mhdCase("line without '='", "badline.mha", {"line 2", "Key = Value"}),
        });
}

TEST_CASE("transfer functions: malformed files, bad points, unknown presets", "[cli]") {
    auto tf = [](const std::string& name, const std::string& value,
                 std::vector<std::string> expect) {
        return Case{name, withGood({"--tf", value}), expect};
    };
    gCases += runCases(
        "tf",
        {
            tf("malformed JSON", "malformed.json", {"malformed.json", "JSON"}),
            tf("RGBPoints out of order", "rgb_order.json",
               {"rgb_order.json", "RGBPoints", "point 2", "non-decreasing"}),
            tf("opacity Points out of order", "alpha_order.json",
               {"alpha_order.json", "\"Points\"", "point 2", "non-decreasing"}),
            tf("RGBPoints not a multiple of 4", "rgb_count.json",
               {"rgb_count.json", "multiple of 4"}),
            tf("alpha above 1", "alpha_range.json", {"alpha_range.json", "alpha", "[0, 1]"}),
            tf("a string among the points", "rgb_string.json", {"rgb_string.json", "not a number"}),
            tf("no RGBPoints", "no_rgb.json", {"no_rgb.json", "RGBPoints"}),
            tf("a number, not a preset", "number.json", {"number.json", "expected"}),
            tf("an empty preset array", "empty_array.json", {"empty_array.json", "empty"}),
            tf("ColorSpace CMYK", "colorspace.json", {"colorspace.json", "CMYK", "expected RGB"}),
            tf("missing .json file", "nowhere.json", {"nowhere.json", "cannot open"}),
            tf("unknown preset", "no-such-preset", {"no-such-preset", "built-in presets"}),
            {"--tf-name not in the file",
             withGood({"--tf", "rgb_order.json", "--tf-name", "nope"}),
             {"rgb_order.json", "nope", "available"}},
        });
}

TEST_CASE("every render flag with a malformed value", "[cli]") {
    auto flag = [](const std::string& f, const std::string& value,
                   std::vector<std::string> expect = {}) {
        expect.insert(expect.begin(), f);
        if (f == "--size") // the base command has a --size, and CLI11 refuses two
            return Case{f + " " + value, {"render", "good.nrrd", "-o", "{out}", f, value}, expect};
        return Case{f + " " + value, withGood({f, value}), expect};
    };
    gCases += runCases(
        "flag", {
                    flag("--mode", "FOO", {"FOO", "GI+L+O"}),
                    flag("--mode", "", {"expected"}),
                    flag("--light", "0,0,0", {"zero"}),
                    flag("--light", "1,2", {"X,Y,Z"}),
                    flag("--light", "a,b,c", {"numbers"}),
                    flag("--light", "1,1,nan", {"finite"}),
                    flag("--light", "1,1,1,", {"X,Y,Z"}),
                    flag("--light", "1e400,0,0", {"finite"}),
                    flag("--light-intensity", "-1,1,1", {"[0, 1e+06]"}),
                    flag("--camera", "0,95,3", {"elevation", "[-90, 90]"}),
                    flag("--camera", "0,0,0", {"distance"}),
                    flag("--camera", "1,2", {"three", "AZ,EL,DIST"}),
                    flag("--camera", "inf,0,3", {"finite"}),
                    flag("--fov", "0", {"[0.1, 179]"}),
                    flag("--fov", "180", {"[0.1, 179]"}),
                    flag("--fov", "abc", {"abc"}),
                    flag("--fov", "nan", {"expected"}),
                    flag("--up", "w", {"+x"}),
                    flag("--size", "0x10", {"WIDTHxHEIGHT"}),
                    flag("--size", "10", {"WIDTHxHEIGHT"}),
                    flag("--size", "10x", {"WIDTHxHEIGHT"}),
                    flag("--size", "-4x4", {"WIDTHxHEIGHT"}),
                    flag("--size", "20000x10", {"16384"}),
                    flag("--size", "axb", {"WIDTHxHEIGHT"}),
                    flag("--c", "200", {"[-100, 100]"}),
                    flag("--c", "abc", {"abc"}),
                    flag("--step", "0", {"expected"}),
                    flag("--step", "-1", {"expected"}),
                    flag("--step", "inf", {"expected"}),
                    flag("--light-scale", "0", {"[0.015625, 1]"}),
                    flag("--light-scale", "2", {"[0.015625, 1]"}),
                    flag("--softness", "2", {"[0, 1]"}),
                    flag("--softness", "-0.1", {"[0, 1]"}),
                    flag("--chroma", "1.5", {"[0, 1]"}),
                    flag("--chroma", "-1", {"[0, 1]"}),
                    flag("--beta", "2", {"[0, 1]"}),
                    flag("--phase-g", "1", {"[-0.99, 0.99]"}),
                    flag("--ka", "-1", {"expected"}),
                    flag("--kd", "1e9", {"expected"}),
                    flag("--ks", "-0.5", {"expected"}),
                    flag("--shininess", "-1", {"expected"}),
                    flag("--fill-pos", "1,2", {"X,Y,Z"}),
                    flag("--background", "1,1", {"R,G,B"}),
                    flag("--background", "-1,0,0", {"expected"}),
                    flag("--early-termination", "2", {"[0, 1]"}),
                    flag("--early-termination", "-1", {"[0, 1]"}),
                    flag("--light-storage", "double", {"double", "float, half or 8bit"}),
                    flag("--light-storage", "", {"float, half or 8bit"}),
                    flag("--shape-storage", "16bit", {"16bit", "float, half or 8bit"}),
                    flag("--integration", "simpson",
                         {"simpson", "riemann, preintegrated or split"}),
                    {"--light-storage half beyond the half range",
                     withGood({"--light-storage", "half", "--light-intensity", "1e5,1,1"}),
                     {"half light storage", "65504", "float or 8bit"}},
                    flag("--window", "5,1", {"LO < HI"}),
                    flag("--window", "1", {"A,B"}),
                    flag("--window", "a,b", {"numbers"}),
                    flag("--device", "nonexistent", {"nonexistent", "matches no OpenCL device"}),
                    flag("--device", "99", {"99", "matches no OpenCL device"}),
                    flag("--sampling", "foo", {"foo", "auto"}),
                    flag("--backend", "foo", {"foo", "opencl"}),
                    flag("--threads", "abc", {"abc"}),
                    flag("--scene-size", "abc", {"abc"}),
                    {"--scene-size 0 (no volume)",
                     {"render", "-o", "{out}", "--size", "8x8", "--scene-size", "0"},
                     {"--scene-size", "expected 8..1024"}},
                    {"unknown flag", withGood({"--frobnicate", "3"}), {"--frobnicate"}},
                    {"two volumes", withGood({"good.nrrd"}), {"good.nrrd"}},
                    {"unknown subcommand", {"frobnicate"}, {"subcommand"}},
                    {"no subcommand", {}, {"subcommand"}},
                    {"KEYLIGHT_SAMPLING=bogus",
                     withGood({}),
                     {"KEYLIGHT_SAMPLING", "bogus", "image, buffer or auto"},
                     "KEYLIGHT_SAMPLING=bogus"},
                    {"KEYLIGHT_DEVICE=nonexistent",
                     withGood({}),
                     {"KEYLIGHT_DEVICE", "nonexistent"},
                     "KEYLIGHT_DEVICE=nonexistent"},
                });
}

TEST_CASE("output paths that cannot or must not be written", "[cli]") {
    makeInputs();
    const fs::path d = scratch();
    gCases += runCases(
        "output",
        {
            {"missing output folder",
             {"render", "good.nrrd", "-o", "no_such_dir/out.png", "--size", "8x8"},
             {"no_such_dir", "does not exist"}},
            {"missing --float folder",
             {"render", "good.nrrd", "-o", "{out}", "--float", "no_such_dir/out.pfm", "--size",
              "8x8"},
             {"--float", "no_such_dir", "does not exist"}},
            {"no output at all", {"render", "good.nrrd", "--size", "8x8"}, {"-o/--output"}},
            {"output with an unknown extension",
             {"render", "good.nrrd", "-o", "out.jpg", "--size", "8x8"},
             {"out.jpg", ".png or .pfm"}},
            {"--float not .pfm",
             {"render", "good.nrrd", "-o", "{out}", "--float", "out.exr", "--size", "8x8"},
             {"--float", "out.exr", ".pfm"}},
            {"output is the input volume (with --force)",
             {"render", "in.pfm", "--dims", "10,10,10", "--type", "uint8", "-o", "in.pfm",
              "--force", "--size", "8x8"},
             {"in.pfm", "input volume"}},
            {"output is the input volume (another spelling)",
             {"render", "in.pfm", "--dims", "10,10,10", "--type", "uint8", "-o", "./in.pfm",
              "--force", "--size", "8x8"},
             {"in.pfm", "input volume"}},
            {"output named only '.png'",
             {"render", "good.nrrd", "-o", ".png", "--size", "8x8"},
             {".png"}},
        });
    // in.pfm is the raw volume that must survive being named as the output.
    CHECK(readFile(d / "in.pfm").size() == 1000);

    SECTION("an existing output without --force is left untouched") {
        for (const std::string flag : {"-o", "--float"}) {
            const std::string name = flag == "-o" ? "exists.png" : "exists.pfm";
            writeFile(d / name, "precious bytes");
            std::vector<std::string> args = {"render", "good.nrrd", "--size", "8x8"};
            if (flag == "--float")
                args.insert(args.end(), {"-o", "fresh_for_float.png"});
            args.insert(args.end(), {flag, name});
            const Result r = run(args, "");
            INFO(r.command << "\n" << r.err);
            CHECK(r.exitCode == 1);
            CHECK_THAT(r.err, Catch::Matchers::Contains(name) &&
                                  Catch::Matchers::Contains("already exists") &&
                                  Catch::Matchers::Contains("--force"));
            CHECK(readFile(d / name) == "precious bytes");
            CHECK_FALSE(fs::exists(d / "fresh_for_float.png"));
            ++gCases;
        }
    }
}

TEST_CASE("keylight diff with mismatched or missing images", "[cli]") {
    makeInputs();
    const fs::path d = scratch();
    gCases += runCases(
        "diff",
        {
            {"sizes differ", {"diff", "a4x4.pfm", "b4x5.pfm"}, {"4x4", "4x5", "different sizes"}},
            {"missing file", {"diff", "a4x4.pfm", "missing.pfm"}, {"missing.pfm"}},
            {"not an image", {"diff", "a4x4.pfm", "garbage.png"}, {"garbage.png"}},
            {"one argument", {"diff", "a4x4.pfm"}, {"b"}},
            {"abs map exists",
             {"diff", "a4x4.pfm", "a4x4.pfm", "--abs-map", "existing_map.png"},
             {"existing_map.png", "--force"}},
            {"abs map folder missing",
             {"diff", "a4x4.pfm", "a4x4.pfm", "--abs-map", "no_such_dir/map.png"},
             {"no_such_dir", "does not exist"}},
            {"negative amplify",
             {"diff", "a4x4.pfm", "a4x4.pfm", "--amplify", "-1"},
             {"--amplify"}},
        });
    CHECK(readFile(d / "existing_map.png") == "map that must stay");
}

TEST_CASE("no OpenCL platform at all", "[cli]") {
    const std::string env = "OCL_ICD_VENDORS=/nonexistent-empty-dir";
    gCases += runCases("noplatform", {
                                         {"render", withGood({}), {"no OpenCL platform"}, env},
                                         {"devices", {"devices"}, {"no OpenCL platform"}, env},
                                     });
}

// Last in file order (Catch2 runs test cases in declaration order by default).
TEST_CASE("at least 40 bad inputs were tried", "[cli]") {
    INFO("cases run: " << gCases);
    if (gCases > 0) // only when the whole file ran, not a filtered subset
        CHECK(gCases >= 40);
    std::printf("cli_bad_input: %d bad-input cases\n", gCases);
}
