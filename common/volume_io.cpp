#include "common/volume_io.h"

#include "common/error.h"
#include "common/progress.h"
#include "common/text.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <zlib.h>

namespace keylight {

namespace fs = std::filesystem;

namespace {

// ---------------------------------------------------------------------------------------------
// Small text helpers. Numbers go through from_chars/to_chars so that a user's locale can never
// turn "1.5" into 1 or write "1,5" into a header.

std::string trim(const std::string& s) {
    const char* ws = " \t\r\n\f\v";
    const auto b = s.find_first_not_of(ws);
    if (b == std::string::npos)
        return "";
    const auto e = s.find_last_not_of(ws);
    return s.substr(b, e - b + 1);
}

// A header line that holds control bytes is binary data read as text: the header did not end where
// it should have. Quoting such a line in a message would print garbage, so callers say so instead.
bool isBinaryLine(const std::string& line) {
    return std::any_of(line.begin(), line.end(), [](unsigned char c) {
        return (c < 0x20 && c != '\t' && c != '\r') || c == 0x7f;
    });
}

// A header line for a message: at most 80 characters.
std::string quoteLine(const std::string& line) {
    return "'" + (line.size() > 80 ? line.substr(0, 77) + "..." : line) + "'";
}

std::vector<std::string> splitWords(const std::string& s) {
    std::vector<std::string> words;
    std::istringstream in(s);
    for (std::string w; in >> w;)
        words.push_back(w);
    return words;
}

bool parseInt(std::string tok, long long& out) {
    if (!tok.empty() && tok[0] == '+')
        tok.erase(0, 1);
    const char* end = tok.data() + tok.size();
    auto [p, ec] = std::from_chars(tok.data(), end, out);
    return ec == std::errc() && p == end && !tok.empty();
}

bool parseDouble(std::string tok, double& out) {
    if (!tok.empty() && tok[0] == '+')
        tok.erase(0, 1);
    const char* end = tok.data() + tok.size();
    auto [p, ec] = std::from_chars(tok.data(), end, out);
    return ec == std::errc() && p == end && !tok.empty();
}

std::string formatDouble(double v) {
    char buf[64];
    auto [p, ec] = std::to_chars(buf, buf + sizeof(buf), v); // shortest exact round trip
    return std::string(buf, p);
}

[[noreturn]] void fail(const fs::path& file, const std::string& what) {
    throw InputError(file.string() + ": " + what);
}

bool hostIsBigEndian() {
    const std::uint16_t probe = 1;
    std::uint8_t first;
    std::memcpy(&first, &probe, 1);
    return first == 0;
}

void swapBytes(std::vector<std::uint8_t>& bytes, std::size_t width) {
    if (width < 2)
        return;
    for (std::size_t i = 0; i + width <= bytes.size(); i += width)
        std::reverse(bytes.begin() + std::ptrdiff_t(i), bytes.begin() + std::ptrdiff_t(i + width));
}

// ---------------------------------------------------------------------------------------------
// Files.

std::uint64_t fileSize(const fs::path& file, const fs::path& header) {
    std::error_code ec;
    if (!fs::is_regular_file(file, ec)) {
        if (file == header)
            fail(header, "no such file");
        fail(header, "data file " + file.string() + " does not exist");
    }
    const auto size = fs::file_size(file, ec);
    if (ec)
        fail(header, "cannot read the size of " + file.string() + ": " + ec.message());
    return size;
}

std::vector<std::uint8_t> readBytes(const fs::path& file, std::uint64_t offset, std::uint64_t count,
                                    const fs::path& header) {
    std::ifstream in(file, std::ios::binary);
    if (!in)
        fail(header, "cannot open " + file.string());
    const ProgressStage stage("reading " + file.filename().string());
    std::vector<std::uint8_t> bytes;
    try {
        bytes.resize(std::size_t(count));
    } catch (const std::bad_alloc&) {
        fail(header, "cannot allocate " + std::to_string(count) + " bytes for the data");
    }
    in.seekg(std::streamoff(offset));
    // In 64 MiB pieces, so that a long read reports its progress (common/progress.h).
    std::uint64_t done = 0;
    for (constexpr std::uint64_t kPiece = 1u << 26; in && done < count;) {
        const std::uint64_t n = std::min(kPiece, count - done);
        in.read(reinterpret_cast<char*>(bytes.data() + done), std::streamsize(n));
        done += std::uint64_t(in.gcount());
        stage.update(double(done) / double(count));
    }
    if (!in || done != count)
        fail(header, "read error in " + file.string() + " (wanted " + std::to_string(count) +
                         " bytes at offset " + std::to_string(offset) + ")");
    return bytes;
}

// NRRD's "line skip": the data starts after that many newlines.
std::uint64_t skipLines(const fs::path& file, std::uint64_t offset, long long lines,
                        const fs::path& header) {
    if (lines <= 0)
        return offset;
    std::ifstream in(file, std::ios::binary);
    if (!in)
        fail(header, "cannot open " + file.string());
    in.seekg(std::streamoff(offset));
    long long seen = 0;
    std::uint64_t pos = offset;
    for (char c; seen < lines && in.get(c);) {
        ++pos;
        if (c == '\n')
            ++seen;
    }
    if (seen < lines)
        fail(header, "line skip: " + std::to_string(lines) + " but " + file.string() +
                         " has only " + std::to_string(seen) + " lines");
    return pos;
}

// Opens for writing only if the file does not exist yet ("x": O_EXCL), so a test or a user can
// never lose data to a typo, and two writers cannot race.
struct FileCloser {
    void operator()(std::FILE* f) const {
        if (f)
            std::fclose(f);
    }
};
using FilePtr = std::unique_ptr<std::FILE, FileCloser>;

void refuseExisting(const fs::path& file) {
    std::error_code ec;
    if (fs::exists(file, ec))
        throw InputError(file.string() + ": refusing to overwrite an existing file");
}

void writeFile(const fs::path& file, const std::string& text,
               const std::vector<std::uint8_t>* data) {
    FilePtr f(std::fopen(file.string().c_str(), "wbx"));
    if (!f) {
        if (errno == EEXIST)
            throw InputError(file.string() + ": refusing to overwrite an existing file");
        throw InputError(file.string() + ": cannot create: " + std::strerror(errno));
    }
    bool ok = std::fwrite(text.data(), 1, text.size(), f.get()) == text.size();
    if (data && !data->empty())
        ok = ok && std::fwrite(data->data(), 1, data->size(), f.get()) == data->size();
    ok = std::fclose(f.release()) == 0 && ok;
    if (!ok)
        throw InputError(file.string() + ": write failed: " + std::strerror(errno));
}

// ---------------------------------------------------------------------------------------------
// Layout checks shared by every reader and writer.

std::uint64_t checkLayout(const fs::path& file, const long long dims[3], const glm::dvec3& spacing,
                          VoxelType type) {
    const char* axis = "xyz";
    std::uint64_t bytes = voxelSize(type);
    for (int i = 0; i < 3; ++i) {
        if (dims[i] <= 0)
            fail(file, std::string("size along ") + axis[i] + " is " + std::to_string(dims[i]) +
                           "; dimensions must be > 0");
        if (dims[i] > INT_MAX)
            fail(file, std::string("size along ") + axis[i] + " is " + std::to_string(dims[i]) +
                           "; at most " + std::to_string(INT_MAX) + " is supported");
        if (__builtin_mul_overflow(bytes, std::uint64_t(dims[i]), &bytes))
            fail(file, "sizes " + std::to_string(dims[0]) + " x " + std::to_string(dims[1]) +
                           " x " + std::to_string(dims[2]) + " x " +
                           std::to_string(voxelSize(type)) +
                           " bytes overflow 64 bits; the header is corrupt");
    }
    for (int i = 0; i < 3; ++i)
        if (!std::isfinite(spacing[i]) || !(spacing[i] > 0.0))
            fail(file, std::string("spacing along ") + axis[i] + " is " + formatDouble(spacing[i]) +
                           "; spacing must be finite and > 0");
    return bytes;
}

std::uint64_t checkLayout(const fs::path& file, glm::ivec3 dims, const glm::dvec3& spacing,
                          VoxelType type) {
    const long long d[3] = {dims.x, dims.y, dims.z};
    return checkLayout(file, d, spacing, type);
}

void checkVolumeBytes(const fs::path& file, const RawVolume& v) {
    const std::uint64_t expected = checkLayout(file, v.dims, v.spacing, v.type);
    if (v.bytes.size() != expected)
        throw Error(file.string() + ": volume holds " + std::to_string(v.bytes.size()) +
                    " bytes, dims x voxel size = " + std::to_string(expected));
}

std::string sizeMismatch(std::uint64_t expected, std::uint64_t actual, const fs::path& data) {
    std::string what = actual < expected ? "data is truncated" : "data is oversized";
    return what + ": expected " + std::to_string(expected) + " bytes (sizes x voxel size), found " +
           std::to_string(actual) + " bytes in " + data.string();
}

// ---------------------------------------------------------------------------------------------
// zlib. gzip is NRRD's wrapper; MetaImage stores a bare zlib stream.

struct InflateGuard {
    z_stream* zs;
    ~InflateGuard() { inflateEnd(zs); }
};

// Inflates `in`, drops the first `skip` output bytes and returns exactly `expected` more; more or
// less output than that is an error, since a wrong size means a wrong header.
std::vector<std::uint8_t> inflateBytes(const std::vector<std::uint8_t>& in, bool gzip,
                                       std::uint64_t skip, std::uint64_t expected,
                                       const fs::path& header, const fs::path& data) {
    z_stream zs{};
    if (inflateInit2(&zs, gzip ? 16 + MAX_WBITS : MAX_WBITS) != Z_OK)
        throw Error("zlib inflateInit2 failed");
    InflateGuard guard{&zs};

    // The header's sizes are only a claim until the stream delivers the bytes: the buffer grows as
    // data arrives (doubling, at most to `expected`), so a few corrupt bytes that claim gigabytes
    // fail as truncated instead of first allocating and zero-filling the claimed size.
    std::vector<std::uint8_t> out;
    const auto grow = [&](std::uint64_t need) {
        if (need <= out.size())
            return;
        const std::uint64_t doubled = std::max<std::uint64_t>(2 * out.size(), 1u << 24);
        try {
            out.resize(std::size_t(std::max(need, std::min(doubled, expected))));
        } catch (const std::bad_alloc&) {
            fail(header, "cannot allocate " + std::to_string(expected) + " bytes for the data");
        }
    };
    std::vector<std::uint8_t> scratch(1 << 16);
    const char* kind = gzip ? "gzip" : "zlib";
    const ProgressStage stage(std::string("decompressing ") + data.filename().string());
    const std::uint64_t total = skip + expected;
    std::uint64_t produced = 0, consumed = 0;
    constexpr std::uint64_t kChunk = 1u << 30;         // avail_in/avail_out are 32-bit
    constexpr std::uint64_t kProgressChunk = 1u << 26; // output per inflate call: progress steps
    for (;;) {
        if (zs.avail_in == 0 && consumed < in.size()) {
            zs.next_in = const_cast<Bytef*>(in.data() + consumed);
            zs.avail_in = uInt(std::min<std::uint64_t>(in.size() - consumed, kChunk));
            consumed += zs.avail_in;
        }
        std::uint8_t* dst;
        std::uint64_t room;
        if (produced < skip) {
            dst = scratch.data();
            room = std::min<std::uint64_t>(skip - produced, scratch.size());
        } else if (produced < total) {
            grow(produced - skip + 1);
            dst = out.data() + (produced - skip);
            room = std::min<std::uint64_t>(out.size() - (produced - skip), kProgressChunk);
        } else {
            dst = scratch.data(); // anything written here is surplus data
            room = scratch.size();
        }
        zs.next_out = dst;
        zs.avail_out = uInt(room);
        const int rc = inflate(&zs, Z_NO_FLUSH);
        produced += room - zs.avail_out;
        stage.update(double(produced) / double(std::max<std::uint64_t>(total, 1)));
        if (produced > total)
            fail(header, std::string("data is oversized: the ") + kind + " stream in " +
                             data.string() + " holds more than the expected " +
                             std::to_string(total) + " bytes (sizes x voxel size)");
        if (rc == Z_STREAM_END)
            break;
        if (rc == Z_NEED_DICT || rc == Z_DATA_ERROR || rc == Z_MEM_ERROR || rc == Z_STREAM_ERROR)
            fail(header, std::string("corrupt ") + kind + " stream in " + data.string() + ": " +
                             (zs.msg ? zs.msg : "zlib error " + std::to_string(rc)));
        if (rc == Z_BUF_ERROR && zs.avail_in == 0 && consumed >= in.size())
            fail(header, std::string("corrupt ") + kind + " stream in " + data.string() +
                             ": it ends early (truncated) after " + std::to_string(produced) +
                             " of " + std::to_string(total) + " expected bytes");
    }
    if (produced < total)
        fail(header, "data is truncated: expected " + std::to_string(total) +
                         " bytes (sizes x voxel size), the " + kind + " stream in " +
                         data.string() + " holds " + std::to_string(produced));
    KEYLIGHT_CHECK(out.size() == expected, "inflated " + std::to_string(out.size()) +
                                               " bytes, expected " + std::to_string(expected));
    return out;
}

std::vector<std::uint8_t> deflateBytes(const std::vector<std::uint8_t>& in, bool gzip) {
    z_stream zs{};
    if (deflateInit2(&zs, Z_DEFAULT_COMPRESSION, Z_DEFLATED, gzip ? 16 + MAX_WBITS : MAX_WBITS, 8,
                     Z_DEFAULT_STRATEGY) != Z_OK)
        throw Error("zlib deflateInit2 failed");
    std::vector<std::uint8_t> out(std::size_t(deflateBound(&zs, uLong(in.size()))) + 64);
    std::uint64_t consumed = 0;
    constexpr std::uint64_t kChunk = 1u << 30;
    int rc = Z_OK;
    while (rc != Z_STREAM_END) {
        if (zs.avail_in == 0 && consumed < in.size()) {
            zs.next_in = const_cast<Bytef*>(in.data() + consumed);
            zs.avail_in = uInt(std::min<std::uint64_t>(in.size() - consumed, kChunk));
            consumed += zs.avail_in;
        }
        if (zs.total_out == out.size())
            out.resize(out.size() * 2);
        zs.next_out = out.data() + zs.total_out;
        zs.avail_out = uInt(std::min<std::uint64_t>(out.size() - zs.total_out, kChunk));
        rc = deflate(&zs, consumed >= in.size() ? Z_FINISH : Z_NO_FLUSH);
        if (rc != Z_OK && rc != Z_STREAM_END && rc != Z_BUF_ERROR) {
            deflateEnd(&zs);
            throw Error("zlib deflate failed: " + std::to_string(rc));
        }
    }
    out.resize(std::size_t(zs.total_out));
    deflateEnd(&zs);
    return out;
}

// Reads `expected` bytes of uncompressed data that start at `offset`; the file must end right
// there, so a header that disagrees with its data is caught instead of rendering garbage.
std::vector<std::uint8_t> readExactRaw(const fs::path& data, std::uint64_t offset,
                                       std::uint64_t expected, const fs::path& header) {
    const std::uint64_t size = fileSize(data, header);
    const std::uint64_t actual = size > offset ? size - offset : 0;
    if (actual != expected)
        fail(header, sizeMismatch(expected, actual, data) +
                         (offset ? " after its first " + std::to_string(offset) + " bytes" : ""));
    return readBytes(data, offset, expected, header);
}

RawVolume finish(const fs::path& header, const long long dims[3], glm::dvec3 spacing,
                 VoxelType type, std::vector<std::uint8_t> bytes, bool bigEndian) {
    if (bigEndian != hostIsBigEndian())
        swapBytes(bytes, voxelSize(type));
    RawVolume v;
    v.dims = glm::ivec3(int(dims[0]), int(dims[1]), int(dims[2]));
    v.spacing = spacing;
    v.type = type;
    v.bytes = std::move(bytes);
    v.source = header.string();
    return v;
}

fs::path besideHeader(const fs::path& header, const std::string& name) {
    fs::path p(name);
    return p.is_absolute() ? p : header.parent_path() / p;
}

// ---------------------------------------------------------------------------------------------
// NRRD (http://teem.sourceforge.net/nrrd/format.html).

std::optional<VoxelType> nrrdType(const std::string& name) {
    static const std::map<std::string, VoxelType> types = {
        {"uchar", VoxelType::UInt8},
        {"unsigned char", VoxelType::UInt8},
        {"uint8", VoxelType::UInt8},
        {"uint8_t", VoxelType::UInt8},
        {"ushort", VoxelType::UInt16},
        {"unsigned short", VoxelType::UInt16},
        {"unsigned short int", VoxelType::UInt16},
        {"uint16", VoxelType::UInt16},
        {"uint16_t", VoxelType::UInt16},
        {"short", VoxelType::Int16},
        {"short int", VoxelType::Int16},
        {"signed short", VoxelType::Int16},
        {"signed short int", VoxelType::Int16},
        {"int16", VoxelType::Int16},
        {"int16_t", VoxelType::Int16},
        {"float", VoxelType::Float32}};
    // Collapse runs of blanks so "unsigned  short" matches too.
    std::string joined;
    for (const auto& w : splitWords(toLower(name)))
        joined += (joined.empty() ? "" : " ") + w;
    const auto it = types.find(joined);
    return it == types.end() ? std::nullopt : std::optional<VoxelType>(it->second);
}

const char* nrrdTypeName(VoxelType t) {
    switch (t) {
    case VoxelType::UInt8:
        return "uchar";
    case VoxelType::UInt16:
        return "ushort";
    case VoxelType::Int16:
        return "short";
    case VoxelType::Float32:
        return "float";
    }
    return "?";
}

// Fields that only describe the data (names, units, orientation, value ranges): the spec lets a
// reader that does not use them ignore them without changing the voxels it reads.
const std::set<std::string>& harmlessNrrdFields() {
    static const std::set<std::string> fields = {"content",
                                                 "min",
                                                 "max",
                                                 "old min",
                                                 "oldmin",
                                                 "old max",
                                                 "oldmax",
                                                 "sample units",
                                                 "sampleunits",
                                                 "units",
                                                 "space units",
                                                 "spaceunits",
                                                 "labels",
                                                 "kinds",
                                                 "centers",
                                                 "centerings",
                                                 "thicknesses",
                                                 "axis mins",
                                                 "axismins",
                                                 "axis maxs",
                                                 "axismaxs",
                                                 "space origin",
                                                 "spaceorigin",
                                                 "space",
                                                 "space dimension",
                                                 "spacedimension",
                                                 "measurement frame",
                                                 "measurementframe",
                                                 "number"};
    return fields;
}

std::vector<double> parseNumbers(const fs::path& file, const std::string& field,
                                 const std::string& value, int line) {
    std::vector<double> out;
    for (const auto& w : splitWords(value)) {
        double d;
        if (!parseDouble(w, d))
            fail(file, "line " + std::to_string(line) + ": '" + field + ": " + value + "': '" + w +
                           "' is not a number");
        out.push_back(d);
    }
    return out;
}

std::vector<long long> parseInts(const fs::path& file, const std::string& field,
                                 const std::string& value, int line) {
    std::vector<long long> out;
    for (const auto& w : splitWords(value)) {
        long long v;
        if (!parseInt(w, v))
            fail(file, "line " + std::to_string(line) + ": '" + field + ": " + value + "': '" + w +
                           "' is not an integer");
        out.push_back(v);
    }
    return out;
}

// "(1,0,0) (0,1.5,0) (0,0,2)" -> the norm of each vector; "none" marks a non-spatial axis.
std::vector<double> parseSpaceDirections(const fs::path& file, const std::string& value, int line) {
    std::vector<double> norms;
    std::size_t i = 0;
    const auto bad = [&](const std::string& why) {
        fail(file, "line " + std::to_string(line) + ": 'space directions: " + value + "': " + why);
    };
    while (i < value.size()) {
        if (std::isspace(static_cast<unsigned char>(value[i]))) {
            ++i;
            continue;
        }
        if (value.compare(i, 4, "none") == 0)
            bad("axis " + std::to_string(norms.size()) +
                " is not spatial ('none'); all 3 axes must be spatial");
        if (value[i] != '(')
            bad("expected '(' at character " + std::to_string(i));
        const auto close = value.find(')', i);
        if (close == std::string::npos)
            bad("missing ')'");
        std::string inner = value.substr(i + 1, close - i - 1);
        std::replace(inner.begin(), inner.end(), ',', ' ');
        double sum = 0.0;
        int count = 0;
        for (const auto& w : splitWords(inner)) {
            double d;
            if (!parseDouble(w, d))
                bad("'" + w + "' is not a number");
            sum += d * d;
            ++count;
        }
        if (count != 3)
            bad("each direction needs 3 components, found " + std::to_string(count));
        norms.push_back(std::sqrt(sum));
        i = close + 1;
    }
    return norms;
}

} // namespace

RawVolume readNrrd(const fs::path& path) {
    const std::uint64_t size = fileSize(path, path);
    std::ifstream in(path, std::ios::binary);
    if (!in)
        fail(path, "cannot open");
    std::string line;
    std::getline(in, line);
    if (line.size() < 8 || line.compare(0, 7, "NRRD000") != 0 ||
        !std::isdigit(static_cast<unsigned char>(line[7])))
        fail(path, "not a NRRD file: the first line must be the magic 'NRRD000X'");

    std::optional<VoxelType> type;
    std::optional<long long> dimension;
    std::vector<long long> sizes;
    std::optional<std::vector<double>> spacings, directions;
    std::optional<bool> bigEndian;
    std::optional<bool> gzip;
    long long byteSkip = 0, lineSkip = 0;
    std::optional<std::string> dataFile;
    std::uint64_t dataOffset = size; // no blank line: the header fills the file
    int lineNo = 1;
    while (std::getline(in, line)) {
        ++lineNo;
        if (!line.empty() && line.back() == '\r')
            line.pop_back();
        if (line.empty()) {
            dataOffset = std::uint64_t(in.tellg());
            break;
        }
        if (line[0] == '#')
            continue;
        if (line.find(":=") != std::string::npos)
            continue; // key/value pairs carry no layout information
        if (isBinaryLine(line))
            fail(path, "line " + std::to_string(lineNo) +
                           " holds binary data: an attached header must end with a blank line "
                           "before the data (and a detached one needs 'data file')");
        const auto colon = line.find(':');
        if (colon == std::string::npos)
            fail(path, "line " + std::to_string(lineNo) + ": " + quoteLine(line) +
                           " is neither a comment nor 'field: value'");
        const std::string field = toLower(trim(line.substr(0, colon)));
        const std::string value = trim(line.substr(colon + 1));
        const auto where = [&] { return "line " + std::to_string(lineNo) + ": "; };

        if (field == "type") {
            type = nrrdType(value);
            if (!type)
                fail(path, where() + "type '" + value +
                               "' is not supported; supported types: uchar/uint8, "
                               "ushort/uint16, short/int16, float");
        } else if (field == "dimension") {
            long long d;
            if (!parseInt(value, d))
                fail(path, where() + "dimension '" + value + "' is not an integer");
            dimension = d;
        } else if (field == "sizes") {
            sizes = parseInts(path, field, value, lineNo);
        } else if (field == "spacings") {
            spacings = parseNumbers(path, field, value, lineNo);
        } else if (field == "space directions" || field == "spacedirections") {
            directions = parseSpaceDirections(path, value, lineNo);
        } else if (field == "endian") {
            const std::string e = toLower(value);
            if (e != "little" && e != "big")
                fail(path, where() + "endian '" + value + "'; expected little or big");
            bigEndian = (e == "big");
        } else if (field == "encoding") {
            const std::string e = toLower(value);
            if (e == "raw")
                gzip = false;
            else if (e == "gzip" || e == "gz")
                gzip = true;
            else
                fail(path, where() + "encoding '" + value +
                               "' is not supported; supported encodings: raw, gzip");
        } else if (field == "byte skip" || field == "byteskip") {
            if (!parseInt(value, byteSkip) || byteSkip < -1)
                fail(path, where() + "byte skip '" + value + "'; expected an integer >= -1");
        } else if (field == "line skip" || field == "lineskip") {
            if (!parseInt(value, lineSkip) || lineSkip < 0)
                fail(path, where() + "line skip '" + value + "'; expected an integer >= 0");
        } else if (field == "data file" || field == "datafile") {
            if (value.rfind("LIST", 0) == 0 || value.find('%') != std::string::npos)
                fail(path, where() + "data file '" + value +
                               "': multi-file data (LIST or a %d pattern) is not supported; "
                               "expected one file name");
            if (value.empty())
                fail(path, where() + "data file is empty");
            dataFile = value;
        } else if (harmlessNrrdFields().count(field)) {
            continue;
        } else {
            fail(path, where() + "unknown field '" + field +
                           "'; it may change how the data is read, so it is not ignored");
        }
    }

    if (!type)
        fail(path, "missing field 'type'");
    if (!dimension)
        fail(path, "missing field 'dimension'");
    if (*dimension != 3)
        fail(path, "dimension " + std::to_string(*dimension) +
                       ": only 3D volumes are supported (expected 'dimension: 3')");
    if (sizes.empty())
        fail(path, "missing field 'sizes'");
    if (sizes.size() != 3)
        fail(path, "sizes has " + std::to_string(sizes.size()) + " values; dimension 3 needs 3");
    if (!gzip)
        fail(path, "missing field 'encoding'");

    glm::dvec3 spacing(1.0);
    if (directions) {
        if (directions->size() != 3)
            fail(path, "space directions has " + std::to_string(directions->size()) +
                           " vectors; dimension 3 needs 3");
        spacing = glm::dvec3((*directions)[0], (*directions)[1], (*directions)[2]);
    } else if (spacings) {
        if (spacings->size() != 3)
            fail(path, "spacings has " + std::to_string(spacings->size()) +
                           " values; dimension 3 needs 3");
        spacing = glm::dvec3((*spacings)[0], (*spacings)[1], (*spacings)[2]);
    }
    const std::uint64_t expected = checkLayout(path, sizes.data(), spacing, *type);

    // Hand-written headers often leave out "endian"; the data then is almost always from a
    // little-endian machine, so that is the default (the spec requires the field for >8-bit data).
    const bool big = bigEndian.value_or(false);

    fs::path data = path;
    std::uint64_t offset = dataOffset;
    if (dataFile) {
        data = besideHeader(path, *dataFile);
        offset = 0;
    } else if (dataOffset >= size && expected > 0) {
        fail(path, "no data after the header and no 'data file' field");
    }
    fileSize(data, path); // a clear "does not exist" before anything else
    offset = skipLines(data, offset, lineSkip, path);

    std::vector<std::uint8_t> bytes;
    if (!*gzip) {
        if (byteSkip == -1) {
            // -1: the data is the last `expected` bytes of the file.
            const std::uint64_t dsize = fileSize(data, path);
            if (dsize < offset + expected)
                fail(path, sizeMismatch(expected, dsize > offset ? dsize - offset : 0, data));
            offset = dsize - expected;
        } else {
            offset += std::uint64_t(byteSkip);
        }
        bytes = readExactRaw(data, offset, expected, path);
    } else {
        if (byteSkip == -1)
            fail(path, "byte skip -1 is not allowed with gzip encoding");
        const std::uint64_t dsize = fileSize(data, path);
        if (offset >= dsize)
            fail(path, "data is truncated: no gzip data in " + data.string());
        const auto compressed = readBytes(data, offset, dsize - offset, path);
        // NRRD applies byte skip to the decompressed stream.
        bytes = inflateBytes(compressed, true, std::uint64_t(byteSkip), expected, path, data);
    }
    return finish(path, sizes.data(), spacing, *type, std::move(bytes), big);
}

// ---------------------------------------------------------------------------------------------
// MetaImage (https://itk.org/Wiki/ITK/MetaIO/Documentation).

namespace {

std::optional<VoxelType> metaType(const std::string& name) {
    if (name == "MET_UCHAR")
        return VoxelType::UInt8;
    if (name == "MET_USHORT")
        return VoxelType::UInt16;
    if (name == "MET_SHORT")
        return VoxelType::Int16;
    if (name == "MET_FLOAT")
        return VoxelType::Float32;
    return std::nullopt;
}

const char* metaTypeName(VoxelType t) {
    switch (t) {
    case VoxelType::UInt8:
        return "MET_UCHAR";
    case VoxelType::UInt16:
        return "MET_USHORT";
    case VoxelType::Int16:
        return "MET_SHORT";
    case VoxelType::Float32:
        return "MET_FLOAT";
    }
    return "?";
}

bool parseBool(const fs::path& file, const std::string& key, const std::string& value) {
    const std::string v = toLower(value);
    if (v == "true" || v == "1")
        return true;
    if (v == "false" || v == "0")
        return false;
    fail(file, key + " = " + value + ": expected True or False");
}

} // namespace

RawVolume readMetaImage(const fs::path& path) {
    const std::uint64_t size = fileSize(path, path);
    std::ifstream in(path, std::ios::binary);
    if (!in)
        fail(path, "cannot open");

    std::optional<long long> ndims;
    std::vector<long long> dims;
    std::optional<std::vector<double>> elementSpacing, elementSize;
    std::optional<VoxelType> type;
    bool bigEndian = false, compressed = false;
    std::optional<long long> compressedSize;
    long long headerSize = 0;
    std::optional<std::string> dataFile;
    std::uint64_t localOffset = 0;
    int lineNo = 0;
    for (std::string line; std::getline(in, line);) {
        ++lineNo;
        const std::string text = trim(line);
        if (text.empty())
            continue;
        const auto eq = text.find('=');
        if (isBinaryLine(text))
            fail(path, "line " + std::to_string(lineNo) +
                           " holds binary data before any ElementDataFile; expected "
                           "ElementDataFile (LOCAL or a file name) as the last header key");
        if (eq == std::string::npos)
            fail(path, "line " + std::to_string(lineNo) + ": " + quoteLine(text) +
                           " is not 'Key = Value'");
        const std::string key = trim(text.substr(0, eq));
        const std::string k = toLower(key);
        const std::string value = trim(text.substr(eq + 1));
        const auto where = [&] { return "line " + std::to_string(lineNo) + ": "; };

        if (k == "objecttype") {
            if (toLower(value) != "image")
                fail(path, where() + "ObjectType = " + value + "; expected Image");
        } else if (k == "ndims") {
            long long n;
            if (!parseInt(value, n))
                fail(path, where() + "NDims = " + value + " is not an integer");
            ndims = n;
        } else if (k == "dimsize") {
            dims = parseInts(path, key, value, lineNo);
        } else if (k == "elementspacing") {
            elementSpacing = parseNumbers(path, key, value, lineNo);
        } else if (k == "elementsize") {
            elementSize = parseNumbers(path, key, value, lineNo);
        } else if (k == "elementtype") {
            type = metaType(value);
            if (!type)
                fail(path, where() + "ElementType = " + value +
                               " is not supported; supported: MET_UCHAR, MET_USHORT, MET_SHORT, "
                               "MET_FLOAT");
        } else if (k == "binarydata") {
            if (!parseBool(path, key, value))
                fail(path, where() + "BinaryData = False (ASCII data) is not supported; expected "
                                     "BinaryData = True");
        } else if (k == "binarydatabyteordermsb" || k == "elementbyteordermsb") {
            bigEndian = parseBool(path, key, value);
        } else if (k == "compresseddata") {
            compressed = parseBool(path, key, value);
        } else if (k == "compresseddatasize") {
            long long n;
            if (!parseInt(value, n) || n <= 0)
                fail(path,
                     where() + "CompressedDataSize = " + value + "; expected a positive integer");
            compressedSize = n;
        } else if (k == "headersize") {
            if (!parseInt(value, headerSize) || headerSize < -1)
                fail(path, where() + "HeaderSize = " + value + "; expected an integer >= -1");
        } else if (k == "elementnumberofchannels") {
            long long n;
            if (!parseInt(value, n) || n != 1)
                fail(path, where() + "ElementNumberOfChannels = " + value +
                               "; only scalar volumes (1 channel) are supported");
        } else if (k == "elementdatafile") {
            // The last key by definition: for LOCAL the data starts on the next byte.
            dataFile = value;
            localOffset = std::uint64_t(in.tellg());
            if (in.tellg() < 0)
                localOffset = size;
            break;
        }
        // Every other key (Offset, TransformMatrix, CenterOfRotation, AnatomicalOrientation,
        // ElementMin/Max, user fields, ...) describes placement or metadata, not the voxels; MetaIO
        // itself keeps unknown keys as user fields.
    }

    if (!dataFile)
        fail(path, "missing ElementDataFile (it must be the last key of the header)");
    if (!ndims)
        fail(path, "missing NDims");
    if (*ndims != 3)
        fail(path, "NDims = " + std::to_string(*ndims) +
                       ": only 3D volumes are supported (expected NDims = 3)");
    if (dims.size() != 3)
        fail(path, dims.empty()
                       ? std::string("missing DimSize")
                       : "DimSize has " + std::to_string(dims.size()) + " values; NDims 3 needs 3");
    if (!type)
        fail(path, "missing ElementType");
    glm::dvec3 spacing(1.0);
    const auto& sp = elementSpacing ? elementSpacing : elementSize;
    if (sp) {
        if (sp->size() != 3)
            fail(path, std::string(elementSpacing ? "ElementSpacing" : "ElementSize") + " has " +
                           std::to_string(sp->size()) + " values; NDims 3 needs 3");
        spacing = glm::dvec3((*sp)[0], (*sp)[1], (*sp)[2]);
    }
    const std::uint64_t expected = checkLayout(path, dims.data(), spacing, *type);

    fs::path data = path;
    std::uint64_t offset = localOffset;
    if (toLower(*dataFile) != "local") {
        if (toLower(*dataFile).rfind("list", 0) == 0 || dataFile->find('%') != std::string::npos ||
            splitWords(*dataFile).size() > 1)
            fail(path, "ElementDataFile = " + *dataFile +
                           ": multi-file data (LIST or a pattern) is not supported; expected LOCAL "
                           "or one file name");
        data = besideHeader(path, *dataFile);
        offset = 0;
        const std::uint64_t dsize = fileSize(data, path);
        if (headerSize == -1) {
            if (compressed)
                fail(path, "HeaderSize = -1 is not allowed with CompressedData = True");
            offset = dsize >= expected ? dsize - expected : 0;
        } else {
            offset = std::uint64_t(headerSize);
        }
    }

    std::vector<std::uint8_t> bytes;
    if (!compressed) {
        bytes = readExactRaw(data, offset, expected, path);
    } else {
        const std::uint64_t dsize = fileSize(data, path);
        const std::uint64_t available = dsize > offset ? dsize - offset : 0;
        std::uint64_t count = available;
        if (compressedSize) {
            if (std::uint64_t(*compressedSize) > available)
                fail(path, "data is truncated: CompressedDataSize = " +
                               std::to_string(*compressedSize) + " but " + data.string() +
                               " holds " + std::to_string(available) + " bytes of data");
            count = std::uint64_t(*compressedSize);
        }
        if (count == 0)
            fail(path, "data is truncated: no compressed data in " + data.string());
        const auto zbytes = readBytes(data, offset, count, path);
        bytes = inflateBytes(zbytes, false, 0, expected, path, data);
    }
    return finish(path, dims.data(), spacing, *type, std::move(bytes), bigEndian);
}

// ---------------------------------------------------------------------------------------------
// Headerless raw.

RawVolume readRaw(const fs::path& path, const RawLayout& layout) {
    const std::uint64_t expected = checkLayout(path, layout.dims, layout.spacing, layout.type);
    auto bytes = readExactRaw(path, 0, expected, path);
    const long long d[3] = {layout.dims.x, layout.dims.y, layout.dims.z};
    return finish(path, d, layout.spacing, layout.type, std::move(bytes), layout.bigEndian);
}

RawVolume readVolume(const fs::path& path, const std::optional<RawLayout>& rawLayout) {
    const std::string ext = toLower(path.extension().string());
    if (ext == ".nrrd" || ext == ".nhdr")
        return readNrrd(path);
    if (ext == ".mha" || ext == ".mhd")
        return readMetaImage(path);
    if (!rawLayout)
        fail(path, "not a .nrrd, .nhdr, .mha or .mhd file; --dims and --type are needed for a raw "
                   "file");
    return readRaw(path, *rawLayout);
}

// ---------------------------------------------------------------------------------------------
// Writers. Data is written in the host's byte order and the header says which.

namespace {

std::string joinDims(glm::ivec3 d) {
    return std::to_string(d.x) + " " + std::to_string(d.y) + " " + std::to_string(d.z);
}

std::string joinSpacing(glm::dvec3 s) {
    return formatDouble(s.x) + " " + formatDouble(s.y) + " " + formatDouble(s.z);
}

} // namespace

void writeNrrd(const fs::path& path, const RawVolume& volume, Compression compression) {
    checkVolumeBytes(path, volume);
    const std::string ext = toLower(path.extension().string());
    if (ext != ".nrrd" && ext != ".nhdr")
        fail(path, "a NRRD file name must end in .nrrd (attached) or .nhdr (detached)");
    const bool gzip = compression == Compression::Gzip;
    const bool detached = ext == ".nhdr";
    const std::string dataName = path.stem().string() + (gzip ? ".raw.gz" : ".raw");
    const fs::path dataPath = path.parent_path() / dataName;
    refuseExisting(path);
    if (detached)
        refuseExisting(dataPath);

    std::ostringstream h;
    h << "NRRD0004\n"
      << "# written by keylight\n"
      << "type: " << nrrdTypeName(volume.type) << "\n"
      << "dimension: 3\n"
      << "sizes: " << joinDims(volume.dims) << "\n"
      << "spacings: " << joinSpacing(volume.spacing) << "\n";
    if (voxelSize(volume.type) > 1)
        h << "endian: " << (hostIsBigEndian() ? "big" : "little") << "\n";
    h << "encoding: " << (gzip ? "gzip" : "raw") << "\n";
    if (detached)
        h << "data file: " << dataName << "\n";
    else
        h << "\n"; // the blank line that ends an attached header

    const std::vector<std::uint8_t> packed = gzip ? deflateBytes(volume.bytes, true) : volume.bytes;
    if (detached) {
        writeFile(dataPath, "", &packed);
        writeFile(path, h.str(), nullptr);
    } else {
        writeFile(path, h.str(), &packed);
    }
}

void writeMetaImage(const fs::path& path, const RawVolume& volume, Compression compression) {
    checkVolumeBytes(path, volume);
    const std::string ext = toLower(path.extension().string());
    if (ext != ".mha" && ext != ".mhd")
        fail(path, "a MetaImage file name must end in .mha (attached) or .mhd (detached)");
    const bool compressed = compression == Compression::Gzip;
    const bool detached = ext == ".mhd";
    const std::string dataName = path.stem().string() + (compressed ? ".zraw" : ".raw");
    const fs::path dataPath = path.parent_path() / dataName;
    refuseExisting(path);
    if (detached)
        refuseExisting(dataPath);

    const std::vector<std::uint8_t> packed =
        compressed ? deflateBytes(volume.bytes, false) : volume.bytes;
    std::ostringstream h;
    h << "ObjectType = Image\n"
      << "NDims = 3\n"
      << "BinaryData = True\n"
      << "BinaryDataByteOrderMSB = " << (hostIsBigEndian() ? "True" : "False") << "\n"
      << "CompressedData = " << (compressed ? "True" : "False") << "\n";
    if (compressed)
        h << "CompressedDataSize = " << packed.size() << "\n";
    h << "TransformMatrix = 1 0 0 0 1 0 0 0 1\n"
      << "Offset = 0 0 0\n"
      << "CenterOfRotation = 0 0 0\n"
      << "AnatomicalOrientation = RAI\n"
      << "ElementSpacing = " << joinSpacing(volume.spacing) << "\n"
      << "DimSize = " << joinDims(volume.dims) << "\n"
      << "ElementType = " << metaTypeName(volume.type) << "\n"
      << "ElementDataFile = " << (detached ? dataName : std::string("LOCAL")) << "\n";
    if (detached) {
        writeFile(dataPath, "", &packed);
        writeFile(path, h.str(), nullptr);
    } else {
        writeFile(path, h.str(), &packed);
    }
}

void writeRaw(const fs::path& path, const RawVolume& volume) {
    checkVolumeBytes(path, volume);
    writeFile(path, "", &volume.bytes);
}

} // namespace keylight
