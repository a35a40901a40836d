#include "common/volume_io.h"

#include "common/error.h"
#include "common/progress.h"
#include "common/text.h"

#include <algorithm>
#include <bzlib.h>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <tuple>
#include <type_traits>
#include <unistd.h>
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

// ---------------------------------------------------------------------------------------------
// Parts (readVolumePart): slices [a, b) along one axis of the file's voxel stream are runs of
// bytes at a fixed period: run k is bytes [k * period + start, k * period + start + length).

struct Runs {
    std::uint64_t period = 0, start = 0, length = 0, count = 0;
};

// Slices [a, b) along file axis `axis` of dims n (x fastest), voxels of vs bytes.
Runs slabRuns(const long long n[3], std::uint64_t vs, int axis, long long a, long long b) {
    const std::uint64_t row = std::uint64_t(n[0]) * vs, slice = row * std::uint64_t(n[1]);
    const std::uint64_t ua = std::uint64_t(a), ub = std::uint64_t(b);
    if (axis == 2)
        return {slice * std::uint64_t(n[2]), ua * slice, (ub - ua) * slice, 1};
    if (axis == 1)
        return {slice, ua * row, (ub - ua) * row, std::uint64_t(n[2])};
    return {row, ua * vs, (ub - ua) * vs, std::uint64_t(n[1]) * std::uint64_t(n[2])};
}

// Calls f(position, length) for each piece of the runs within stream bytes [from, to), in order.
template <class F> void forRuns(const Runs& r, std::uint64_t from, std::uint64_t to, F&& f) {
    if (r.count == 0 || r.length == 0 || from >= to)
        return;
    for (std::uint64_t k = from > r.start ? (from - r.start) / r.period : 0; k < r.count; ++k) {
        const std::uint64_t s = k * r.period + r.start;
        if (s >= to)
            break;
        const std::uint64_t lo = std::max(s, from), hi = std::min(s + r.length, to);
        if (lo < hi)
            f(lo, hi - lo);
    }
}

// Appends the bytes of the runs that lie in stream bytes [base, base + count) of `data` (which
// holds those stream bytes, in order) to out.
void appendRuns(const std::uint8_t* data, std::uint64_t base, std::uint64_t count, const Runs& r,
                std::vector<std::uint8_t>& out) {
    forRuns(r, base, base + count, [&](std::uint64_t pos, std::uint64_t n) {
        const std::uint8_t* p = data + (pos - base);
        out.insert(out.end(), p, p + n);
    });
}

// Reads the runs within stream bytes [base, base + count), which the file holds from `offset`
// on, with pread (a part along x is one short run per row: too many for a stream's seeks).
void preadRuns(const fs::path& file, std::uint64_t offset, std::uint64_t base, std::uint64_t count,
               const Runs& r, std::vector<std::uint8_t>& out, const fs::path& header) {
    const int fd = ::open(file.c_str(), O_RDONLY);
    if (fd < 0)
        fail(header, "cannot open " + file.string() + ": " + std::strerror(errno));
    bool ok = true;
    forRuns(r, base, base + count, [&](std::uint64_t pos, std::uint64_t n) {
        const std::size_t at = out.size();
        if (ok)
            out.resize(at + std::size_t(n));
        std::uint64_t done = 0;
        while (ok && done < n) {
            const ssize_t got = ::pread(fd, out.data() + at + done, std::size_t(n - done),
                                        off_t(offset + (pos - base) + done));
            ok = got > 0;
            done += ok ? std::uint64_t(got) : 0;
        }
    });
    ::close(fd);
    if (!ok)
        fail(header, "read error in " + file.string() + " (reading a part of its " +
                         std::to_string(count) + " bytes at offset " + std::to_string(offset) +
                         ")");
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
// Compressed data: gzip and bzip2 (NRRD), zlib (MetaImage).

enum class Codec { Gzip, Zlib, Bzip2 };

const char* codecName(Codec c) {
    switch (c) {
    case Codec::Gzip:
        return "gzip";
    case Codec::Zlib:
        return "zlib";
    case Codec::Bzip2:
        return "bzip2";
    }
    return "?";
}

// Keeps the decoded bytes [skip, skip + expected), or with skip -1 (NRRD: the data is the last
// `expected` bytes) a ring of the last `expected` bytes. The buffer grows as data arrives, so a
// few corrupt bytes that claim gigabytes fail as truncated instead of first allocating the claim.
// With `runs` (a part, readVolumePart) only the data bytes whose stream position (base + their
// place in the data) lies in the runs are kept; with skip -1 and runs, it only counts.
class ByteWindow {
public:
    ByteWindow(long long skip, std::uint64_t expected, const fs::path& header, std::string where,
               const Runs* runs = nullptr, std::uint64_t base = 0)
        : skip_(skip), expected_(expected), header_(header), where_(std::move(where)), runs_(runs),
          base_(base) {}

    void put(const std::uint8_t* p, std::size_t n) {
        try {
            if (skip_ < 0 && runs_)
                ; // counting only (the first of two passes)
            else if (skip_ < 0)
                putTail(p, n);
            else
                putRange(p, n);
        } catch (const std::bad_alloc&) {
            fail(header_, "cannot allocate " + std::to_string(expected_) + " bytes for the data");
        }
        produced_ += n;
    }

    std::uint64_t produced() const { return produced_; }

    std::vector<std::uint8_t> take() {
        const std::uint64_t total = skip_ < 0 ? expected_ : std::uint64_t(skip_) + expected_;
        if (produced_ < total)
            fail(header_, "data is truncated: expected " + std::to_string(total) +
                              " bytes (sizes x voxel size" + (skip_ > 0 ? " + byte skip" : "") +
                              "), " + where_ + " holds " + std::to_string(produced_));
        if (skip_ < 0 && !runs_)
            std::rotate(out_.begin(), out_.begin() + std::ptrdiff_t(ring_), out_.end());
        return std::move(out_);
    }

private:
    void putRange(const std::uint8_t* p, std::size_t n) {
        const std::uint64_t begin = std::uint64_t(skip_), end = begin + expected_;
        const std::uint64_t from = std::max(produced_, begin);
        const std::uint64_t to = std::min<std::uint64_t>(produced_ + n, end);
        if (from < to && !runs_)
            out_.insert(out_.end(), p + (from - produced_), p + (to - produced_));
        if (from < to && runs_) // decoded byte d is stream byte base + d - skip
            appendRuns(p + (from - produced_), base_ + from - begin, to - from, *runs_, out_);
        if (produced_ + n > end)
            fail(header_, "data is oversized: " + where_ + " holds more than the expected " +
                              std::to_string(end) + " bytes (sizes x voxel size" +
                              (skip_ > 0 ? " + byte skip" : "") + ")");
    }
    void putTail(const std::uint8_t* p, std::size_t n) {
        if (out_.size() < expected_) {
            const std::size_t k = std::size_t(std::min<std::uint64_t>(n, expected_ - out_.size()));
            out_.insert(out_.end(), p, p + k);
            p += k;
            n -= k;
        }
        while (n > 0) {
            const std::size_t k = std::size_t(std::min<std::uint64_t>(n, expected_ - ring_));
            std::memcpy(out_.data() + ring_, p, k);
            ring_ = (ring_ + k) % expected_;
            p += k;
            n -= k;
        }
    }

    long long skip_;
    std::uint64_t expected_;
    const fs::path& header_;
    std::string where_;
    const Runs* runs_;
    std::uint64_t base_;
    std::vector<std::uint8_t> out_;
    std::uint64_t produced_ = 0;
    std::uint64_t ring_ = 0; // with skip -1: where the oldest kept byte is
};

struct InflateGuard {
    z_stream* zs;
    ~InflateGuard() { inflateEnd(zs); }
};
struct Bz2Guard {
    bz_stream* bs;
    ~Bz2Guard() { BZ2_bzDecompressEnd(bs); }
};

// Decodes one compressed stream, file `data` from `offset` to its end, into `window`; returns the
// compressed bytes it used (the stream may end before the file does). A corrupt or early-ending
// stream is an InputError. The file is read in pieces of 4 MiB: neither the compressed nor (with
// a part's window) the decoded volume is ever held whole.
std::uint64_t decodeStream(const fs::path& data, std::uint64_t offset, Codec codec,
                           ByteWindow& window, const fs::path& header) {
    const std::string kind = codecName(codec);
    const ProgressStage stage("decompressing " + data.filename().string());
    const std::uint64_t dsize = fileSize(data, header);
    const std::uint64_t total = dsize > offset ? dsize - offset : 0;
    std::ifstream file(data, std::ios::binary);
    if (!file)
        fail(header, "cannot open " + data.string());
    file.seekg(std::streamoff(offset));
    std::vector<std::uint8_t> scratch(1 << 18),
        in(std::size_t(std::min<std::uint64_t>(total, 1u << 22)));
    std::uint64_t fed = 0; // compressed bytes read from the file
    // The next piece of the file into `in`; returns its size.
    const auto next = [&]() -> std::size_t {
        const std::size_t n = std::size_t(std::min<std::uint64_t>(in.size(), total - fed));
        file.read(reinterpret_cast<char*>(in.data()), std::streamsize(n));
        if (std::uint64_t(file.gcount()) != n)
            fail(header, "read error in " + data.string() + " (wanted " + std::to_string(n) +
                             " bytes at offset " + std::to_string(offset + fed) + ")");
        fed += n;
        return n;
    };
    const auto corrupt = [&](const std::string& why) {
        fail(header, "corrupt " + kind + " stream in " + data.string() + ": " + why);
    };
    const auto early = [&] {
        fail(header, "corrupt " + kind + " stream in " + data.string() +
                         ": it ends early (truncated) after " + std::to_string(window.produced()) +
                         " decoded bytes");
    };
    if (codec == Codec::Bzip2) {
        bz_stream bs{};
        if (BZ2_bzDecompressInit(&bs, 0, 0) != BZ_OK)
            throw Error("libbz2 BZ2_bzDecompressInit failed");
        Bz2Guard guard{&bs};
        for (;;) {
            if (bs.avail_in == 0 && fed < total) {
                bs.avail_in = unsigned(next());
                bs.next_in = reinterpret_cast<char*>(in.data());
            }
            bs.next_out = reinterpret_cast<char*>(scratch.data());
            bs.avail_out = unsigned(scratch.size());
            const int rc = BZ2_bzDecompress(&bs);
            const std::size_t got = scratch.size() - bs.avail_out;
            window.put(scratch.data(), got);
            stage.update(double(fed - bs.avail_in) / double(std::max<std::uint64_t>(total, 1)));
            if (rc == BZ_STREAM_END)
                return (std::uint64_t(bs.total_in_hi32) << 32) | bs.total_in_lo32;
            if (rc == BZ_DATA_ERROR_MAGIC)
                corrupt("not bzip2 data (bad magic)");
            if (rc != BZ_OK)
                corrupt("libbz2 error " + std::to_string(rc));
            if (got == 0 && bs.avail_in == 0 && fed >= total)
                early();
        }
    }
    z_stream zs{};
    // 32 + MAX_WBITS: gzip or zlib, told by its header (some writers mix the two up).
    if (inflateInit2(&zs, 32 + MAX_WBITS) != Z_OK)
        throw Error("zlib inflateInit2 failed");
    InflateGuard guard{&zs};
    for (;;) {
        if (zs.avail_in == 0 && fed < total) {
            zs.avail_in = uInt(next());
            zs.next_in = in.data();
        }
        zs.next_out = scratch.data();
        zs.avail_out = uInt(scratch.size());
        const int rc = inflate(&zs, Z_NO_FLUSH);
        window.put(scratch.data(), scratch.size() - zs.avail_out);
        stage.update(double(fed - zs.avail_in) / double(std::max<std::uint64_t>(total, 1)));
        if (rc == Z_STREAM_END)
            return std::uint64_t(zs.total_in);
        if (rc == Z_NEED_DICT || rc == Z_DATA_ERROR || rc == Z_MEM_ERROR || rc == Z_STREAM_ERROR)
            corrupt(zs.msg ? zs.msg : "zlib error " + std::to_string(rc));
        if (rc == Z_BUF_ERROR && zs.avail_in == 0 && fed >= total)
            early();
    }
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

// The same check, then appends the data to out: all of it, or with `runs` only the runs' bytes
// (the data is stream bytes [base, base + expected)), read with pread.
void readRawPiece(const fs::path& data, std::uint64_t offset, std::uint64_t expected,
                  const fs::path& header, const Runs* runs, std::uint64_t base,
                  std::vector<std::uint8_t>& out) {
    if (!runs) {
        auto piece = readExactRaw(data, offset, expected, header);
        if (out.empty())
            out = std::move(piece);
        else
            out.insert(out.end(), piece.begin(), piece.end());
        return;
    }
    const std::uint64_t size = fileSize(data, header);
    const std::uint64_t actual = size > offset ? size - offset : 0;
    if (actual != expected)
        fail(header, sizeMismatch(expected, actual, data) +
                         (offset ? " after its first " + std::to_string(offset) + " bytes" : ""));
    preadRuns(data, offset, base, expected, *runs, out, header);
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

// Text data (NRRD ascii): numbers separated by white space or commas, stored in native order.
template <typename T>
void storeText(const fs::path& header, const fs::path& data, const std::string& tok,
               std::uint64_t index, std::uint8_t* dst) {
    const auto bad = [&](const std::string& why) {
        fail(header, "value " + std::to_string(index + 1) + " ('" + tok.substr(0, 40) + "') in " +
                         data.string() + " " + why);
    };
    T v{};
    if constexpr (std::is_integral_v<T>) {
        long long i;
        double d;
        if (parseInt(tok, i)) {
        } else if (parseDouble(tok, d) && std::isfinite(d) && d == std::floor(d) &&
                   std::fabs(d) < 9.2e18) {
            i = (long long)d;
        } else {
            bad("is not an integer");
        }
        if (i < (long long)std::numeric_limits<T>::min() ||
            i > (long long)std::numeric_limits<T>::max())
            bad("is out of the range of the file's type");
        v = T(i);
    } else {
        double d;
        if (!parseDouble(tok, d))
            bad("is not a number");
        if (std::is_same_v<T, float> && std::isfinite(d) &&
            std::fabs(d) > double(std::numeric_limits<float>::max()))
            bad("is out of the range of float");
        v = T(d);
    }
    std::memcpy(dst, &v, sizeof(T));
}

std::vector<std::uint8_t> parseAscii(const std::vector<std::uint8_t>& text, VoxelType type,
                                     std::uint64_t expected, const fs::path& header,
                                     const fs::path& data) {
    const std::size_t width = voxelSize(type);
    const std::uint64_t count = expected / width;
    std::vector<std::uint8_t> out;
    out.reserve(std::size_t(std::min<std::uint64_t>(expected, text.size() * width)));
    std::uint64_t n = 0;
    std::size_t i = 0;
    std::string tok;
    const auto sep = [](unsigned char c) { return std::isspace(c) || c == ','; };
    while (i < text.size()) {
        while (i < text.size() && sep(text[i]))
            ++i;
        if (i == text.size())
            break;
        const std::size_t b = i;
        while (i < text.size() && !sep(text[i]))
            ++i;
        if (n == count)
            fail(header, "data is oversized: " + data.string() + " holds more than the expected " +
                             std::to_string(count) + " values (sizes)");
        tok.assign(reinterpret_cast<const char*>(text.data() + b), i - b);
        out.resize(out.size() + width);
        switch (type) {
        case VoxelType::Int8:
            storeText<std::int8_t>(header, data, tok, n, out.data() + n * width);
            break;
        case VoxelType::UInt8:
            storeText<std::uint8_t>(header, data, tok, n, out.data() + n * width);
            break;
        case VoxelType::Int16:
            storeText<std::int16_t>(header, data, tok, n, out.data() + n * width);
            break;
        case VoxelType::UInt16:
            storeText<std::uint16_t>(header, data, tok, n, out.data() + n * width);
            break;
        case VoxelType::Int32:
            storeText<std::int32_t>(header, data, tok, n, out.data() + n * width);
            break;
        case VoxelType::UInt32:
            storeText<std::uint32_t>(header, data, tok, n, out.data() + n * width);
            break;
        case VoxelType::Float32:
            storeText<float>(header, data, tok, n, out.data() + n * width);
            break;
        case VoxelType::Float64:
            storeText<double>(header, data, tok, n, out.data() + n * width);
            break;
        }
        ++n;
    }
    if (n < count)
        fail(header, "data is truncated: expected " + std::to_string(count) +
                         " values (sizes), found " + std::to_string(n) + " in " + data.string());
    return out;
}

// NRRD hex: two hex digits per byte, white space anywhere.
std::vector<std::uint8_t> parseHex(const std::vector<std::uint8_t>& text, std::uint64_t expected,
                                   const fs::path& header, const fs::path& data) {
    std::vector<std::uint8_t> out;
    int half = -1;
    for (std::size_t i = 0; i < text.size(); ++i) {
        const unsigned char c = text[i];
        if (std::isspace(c))
            continue;
        int v;
        if (c >= '0' && c <= '9')
            v = c - '0';
        else if (c >= 'a' && c <= 'f')
            v = c - 'a' + 10;
        else if (c >= 'A' && c <= 'F')
            v = c - 'A' + 10;
        else
            fail(header, "byte " + std::to_string(i) + " of " + data.string() +
                             " is not a hex digit; hex encoding holds 0-9, a-f and white space");
        if (half < 0) {
            half = v;
            continue;
        }
        if (out.size() == expected)
            fail(header, "data is oversized: " + data.string() + " holds more than the expected " +
                             std::to_string(expected) + " bytes (sizes x voxel size)");
        out.push_back(std::uint8_t(half * 16 + v));
        half = -1;
    }
    if (out.size() < expected)
        fail(header, "data is truncated: expected " + std::to_string(expected) +
                         " bytes (sizes x voxel size), found " + std::to_string(out.size()) +
                         " in " + data.string());
    return out;
}

// ---------------------------------------------------------------------------------------------
// Multi-file data: NRRD "data file: FORMAT MIN MAX STEP [SUBDIM]" and MetaImage
// "ElementDataFile = FORMAT MIN MAX STEP"; the format holds one %d (optionally %0Nd or %Nd).

std::vector<std::string> expandPattern(const fs::path& header, const std::string& field,
                                       const std::string& format, long long min, long long max,
                                       long long step) {
    const auto bad = [&](const std::string& why) {
        fail(header, field + " '" + format + " " + std::to_string(min) + " " + std::to_string(max) +
                         " " + std::to_string(step) + "': " + why);
    };
    std::string before, after;
    bool zero = false, found = false;
    int width = 0;
    for (std::size_t i = 0; i < format.size(); ++i) {
        std::string& part = found ? after : before;
        if (format[i] != '%') {
            part += format[i];
            continue;
        }
        if (i + 1 < format.size() && format[i + 1] == '%') {
            part += '%';
            ++i;
            continue;
        }
        if (found)
            bad("the file name format holds more than one %d");
        std::size_t j = i + 1;
        if (j < format.size() && format[j] == '0') {
            zero = true;
            ++j;
        }
        while (j < format.size() && std::isdigit(static_cast<unsigned char>(format[j])) &&
               width < 100)
            width = width * 10 + (format[j++] - '0');
        if (j >= format.size() || (format[j] != 'd' && format[j] != 'i' && format[j] != 'u'))
            bad("expected one %d (or %0Nd) in the file name format");
        found = true;
        i = j;
    }
    if (!found)
        bad("the file name format holds no %d");
    if (step == 0 || (step > 0 && min > max) || (step < 0 && min < max))
        bad("STEP must be non-zero and lead from MIN to MAX");
    // In 128 bits: MAX - MIN of two extreme 64-bit values overflows.
    const __int128 count = (__int128(max) - __int128(min)) / step + 1;
    if (count > (1 << 20))
        bad("more than 2^20 files; at most 2^20 are supported");
    std::vector<std::string> names;
    for (long long k = 0; k < count; ++k) {
        const long long v = min + k * step;
        std::string digits = std::to_string(v < 0 ? -v : v);
        const std::size_t signWidth = v < 0 ? 1 : 0;
        while (zero && digits.size() + signWidth < std::size_t(width))
            digits.insert(digits.begin(), '0');
        std::string num = (v < 0 ? "-" : "") + digits;
        while (num.size() < std::size_t(width))
            num.insert(num.begin(), ' ');
        names.push_back(before + num + after);
    }
    return names;
}

// The dimension given after LIST or the pattern: "2", "2D" (MetaIO) or absent.
std::optional<long long> parseSubdim(const fs::path& header, const std::string& field,
                                     const std::string& word) {
    std::string w = word;
    if (!w.empty() && (w.back() == 'D' || w.back() == 'd'))
        w.pop_back();
    long long d;
    if (!parseInt(w, d) || d < 1 || d > 3)
        fail(header, field + ": sub-dimension '" + word + "' must be 1, 2 or 3");
    return d;
}

// How many bytes each of `files` data files holds when each holds the fastest `subdim` axes.
std::uint64_t bytesPerFile(const fs::path& header, const long long dims[3], VoxelType type,
                           long long subdim, std::size_t files) {
    std::uint64_t slab = voxelSize(type), slabs = 1;
    for (int i = 0; i < 3; ++i)
        (i < subdim ? slab : slabs) *= std::uint64_t(dims[i]);
    if (slabs != files)
        fail(header, std::to_string(files) + " data files, but the sizes hold " +
                         std::to_string(slabs) + " pieces of dimension " + std::to_string(subdim) +
                         " (the fastest " + std::to_string(subdim) +
                         " axes per file); expected one file per piece");
    return slab;
}

// ---------------------------------------------------------------------------------------------
// Orientation. The readers reorder the voxels so that index axis k runs along (or, for oblique
// directions, nearest to) +world axis k; then a flipped or permuted storage of the same object
// gives the same RawVolume. The rotation left over is RawVolume::orientation.

// Where the file's axes go: new index axis to[i] is file axis i, reversed where flip[i].
struct Placement {
    int to[3] = {0, 1, 2};
    bool flip[3] = {false, false, false};
    glm::dmat3 orientation{1.0};
    glm::dvec3 spacing{1.0};
    glm::dvec3 origin{0.0};
    bool identity() const {
        return to[0] == 0 && to[1] == 1 && to[2] == 2 && !flip[0] && !flip[1] && !flip[2];
    }
};

// The placement of a file whose header gives no axis directions.
Placement unplaced(glm::dvec3 spacing, glm::dvec3 origin) {
    Placement p;
    p.spacing = spacing;
    p.origin = origin;
    return p;
}

// dirs[i]: world vector of one step along file axis i (its length is the spacing); oldDims: the
// file's sizes.
Placement placement(const glm::dvec3 dirs[3], glm::ivec3 oldDims, glm::dvec3 origin,
                    const fs::path& header, const std::string& field, bool warn = true) {
    glm::dvec3 unit[3];
    for (int i = 0; i < 3; ++i) {
        const double n = glm::length(dirs[i]);
        if (!std::isfinite(n) || !(n > 0.0))
            fail(header, field + ": the vector of axis " + std::to_string(i) + " has length " +
                             formatDouble(n) + "; expected finite and > 0");
        unit[i] = dirs[i] / n;
    }
    const double det = glm::dot(unit[0], glm::cross(unit[1], unit[2]));
    if (!(std::fabs(det) > 1e-6))
        fail(header,
             field + ": the three axis vectors are linearly dependent (they span no volume)");
    // The world axis of each file axis: the permutation with the largest |cosines|.
    static const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2},
                                    {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
    int best = 0;
    double bestScore = -1.0;
    for (int p = 0; p < 6; ++p) {
        double s = 0.0;
        for (int i = 0; i < 3; ++i)
            s += std::fabs(unit[i][perms[p][i]]);
        if (s > bestScore) {
            bestScore = s;
            best = p;
        }
    }
    const int* to = perms[best];

    Placement out;
    bool* flip = out.flip;
    glm::dvec3 newSpacing;
    glm::dmat3 rotation(0.0); // column k: the unit world direction of new index axis k
    for (int i = 0; i < 3; ++i) {
        out.to[i] = to[i];
        flip[i] = dirs[i][to[i]] < 0.0;
        newSpacing[to[i]] = glm::length(dirs[i]);
        rotation[to[i]] = flip[i] ? -unit[i] : unit[i];
        if (flip[i])
            origin += double(oldDims[i] - 1) * dirs[i];
    }
    // What is left after the reorder is a rotation near the identity when the directions are
    // orthogonal: the renderers take it into their camera and light setup, so an oblique volume
    // renders where it is. Sheared directions have no such rotation: they are rendered along
    // their nearest orthonormal frame (the polar factor), with a warning giving the angle.
    glm::dmat3 q = rotation;
    for (int it = 0; it < 100; ++it) {
        const glm::dmat3 next = 0.5 * (q + glm::transpose(glm::inverse(q)));
        double change = 0.0;
        for (int c = 0; c < 3; ++c)
            change = std::max(change, glm::length(next[c] - q[c]));
        q = next;
        if (change < 1e-15)
            break;
    }
    double shearDeg = 0.0;
    for (int c = 0; c < 3; ++c)
        shearDeg = std::max(shearDeg, std::acos(std::min(1.0, glm::dot(q[c], rotation[c]))) *
                                          180.0 / 3.14159265358979323846);
    if (shearDeg > 1e-4 && warn) {
        std::ostringstream msg;
        msg << "keylight: warning: " << header.string() << ": " << field
            << " are not orthogonal (an axis is up to " << shearDeg
            << " degrees from the nearest orthonormal frame); keylight renders boxes, so the "
               "volume is rendered along that frame and the image is sheared by up to that "
               "angle\n";
        std::cerr << msg.str();
    }
    double fromIdentity = 0.0;
    for (int c = 0; c < 3; ++c)
        for (int r = 0; r < 3; ++r)
            fromIdentity = std::max(fromIdentity, std::fabs(q[c][r] - (r == c ? 1.0 : 0.0)));
    out.orientation = fromIdentity < 1e-12 ? glm::dmat3(1.0) : q; // axis-aligned stays exact
    out.spacing = newSpacing;
    out.origin = origin;
    return out;
}

// The header of the whole volume after a placement: v (read with no voxels) given the whole
// file's sizes in its axes, reordered, and the placement's orientation, spacing and origin.
void placeHeader(RawVolume& v, const Placement& p, const std::vector<long long>& fileSizes) {
    for (int i = 0; i < 3; ++i)
        v.dims[p.to[i]] = int(fileSizes[i]);
    v.orientation = p.orientation;
    v.spacing = p.spacing;
    v.origin = p.origin;
}

// Applies a placement to v, whose dims are those of a box of the file (the whole file, or a
// part: one axis cut to a range of it) in the file's axes: its voxels reordered, the placement's
// orientation, spacing and origin (the whole file's) set.
void place(RawVolume& v, const Placement& p) {
    v.orientation = p.orientation;
    v.spacing = p.spacing;
    v.origin = p.origin;
    if (p.identity())
        return;
    const int* to = p.to;
    const bool* flip = p.flip;
    const glm::ivec3 oldDims = v.dims;
    glm::ivec3 newDims;
    for (int i = 0; i < 3; ++i)
        newDims[to[i]] = oldDims[i];
    const std::size_t w = voxelSize(v.type);
    std::vector<std::uint8_t> out(v.bytes.size());
    // New linear index = sum over file axes of (index or flipped index) * new stride of its axis.
    const std::size_t newStride[3] = {1, std::size_t(newDims.x),
                                      std::size_t(newDims.x) * std::size_t(newDims.y)};
    std::ptrdiff_t step[3], start = 0;
    for (int i = 0; i < 3; ++i) {
        const auto s = std::ptrdiff_t(newStride[to[i]]);
        step[i] = flip[i] ? -s : s;
        if (flip[i])
            start += std::ptrdiff_t(oldDims[i] - 1) * s;
    }
    std::size_t src = 0;
    for (int z = 0; z < oldDims.z; ++z)
        for (int y = 0; y < oldDims.y; ++y) {
            std::ptrdiff_t dst = start + z * step[2] + y * step[1];
            for (int x = 0; x < oldDims.x; ++x, ++src, dst += step[0])
                std::memcpy(out.data() + std::size_t(dst) * w, v.bytes.data() + src * w, w);
        }
    v.dims = newDims;
    v.bytes = std::move(out);
}

// ---------------------------------------------------------------------------------------------
// NRRD (http://teem.sourceforge.net/nrrd/format.html).

std::optional<VoxelType> nrrdType(const std::string& name) {
    static const std::map<std::string, VoxelType> types = {
        {"signed char", VoxelType::Int8},
        {"int8", VoxelType::Int8},
        {"int8_t", VoxelType::Int8},
        {"uchar", VoxelType::UInt8},
        {"unsigned char", VoxelType::UInt8},
        {"uint8", VoxelType::UInt8},
        {"uint8_t", VoxelType::UInt8},
        {"short", VoxelType::Int16},
        {"short int", VoxelType::Int16},
        {"signed short", VoxelType::Int16},
        {"signed short int", VoxelType::Int16},
        {"int16", VoxelType::Int16},
        {"int16_t", VoxelType::Int16},
        {"ushort", VoxelType::UInt16},
        {"unsigned short", VoxelType::UInt16},
        {"unsigned short int", VoxelType::UInt16},
        {"uint16", VoxelType::UInt16},
        {"uint16_t", VoxelType::UInt16},
        {"int", VoxelType::Int32},
        {"signed int", VoxelType::Int32},
        {"int32", VoxelType::Int32},
        {"int32_t", VoxelType::Int32},
        {"uint", VoxelType::UInt32},
        {"unsigned int", VoxelType::UInt32},
        {"uint32", VoxelType::UInt32},
        {"uint32_t", VoxelType::UInt32},
        {"float", VoxelType::Float32},
        {"double", VoxelType::Float64}};
    // Collapse runs of blanks so "unsigned  short" matches too.
    std::string joined;
    for (const auto& w : splitWords(toLower(name)))
        joined += (joined.empty() ? "" : " ") + w;
    const auto it = types.find(joined);
    return it == types.end() ? std::nullopt : std::optional<VoxelType>(it->second);
}

const char* nrrdTypeName(VoxelType t) {
    switch (t) {
    case VoxelType::Int8:
        return "signed char";
    case VoxelType::UInt8:
        return "uchar";
    case VoxelType::Int16:
        return "short";
    case VoxelType::UInt16:
        return "ushort";
    case VoxelType::Int32:
        return "int";
    case VoxelType::UInt32:
        return "uint";
    case VoxelType::Float32:
        return "float";
    case VoxelType::Float64:
        return "double";
    }
    return "?";
}

enum class NrrdEncoding { Raw, Gzip, Bzip2, Ascii, Hex };

// Fields that only describe the data (names, units, value ranges): the spec lets a reader that
// does not use them ignore them without changing the voxels it reads.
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
                                                 "centers",
                                                 "centerings",
                                                 "thicknesses",
                                                 "axis mins",
                                                 "axismins",
                                                 "axis maxs",
                                                 "axismaxs",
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

// "(1,0,0) (0,1.5,0) (0,0,2)" -> the vectors; "none" marks a non-spatial axis (refused).
std::vector<glm::dvec3> parseVectors(const fs::path& file, const std::string& field,
                                     const std::string& value, int line) {
    std::vector<glm::dvec3> vectors;
    std::size_t i = 0;
    const auto bad = [&](const std::string& why) {
        fail(file, "line " + std::to_string(line) + ": '" + field + ": " + value + "': " + why);
    };
    while (i < value.size()) {
        if (std::isspace(static_cast<unsigned char>(value[i]))) {
            ++i;
            continue;
        }
        if (value.compare(i, 4, "none") == 0)
            bad("axis " + std::to_string(vectors.size()) +
                " is not spatial ('none'); all 3 axes must be spatial");
        if (value[i] != '(')
            bad("expected '(' at character " + std::to_string(i));
        const auto close = value.find(')', i);
        if (close == std::string::npos)
            bad("missing ')'");
        std::string inner = value.substr(i + 1, close - i - 1);
        std::replace(inner.begin(), inner.end(), ',', ' ');
        std::vector<double> c;
        for (const auto& w : splitWords(inner)) {
            double d;
            if (!parseDouble(w, d) || !std::isfinite(d))
                bad("'" + w + "' is not a finite number");
            c.push_back(d);
        }
        if (c.size() != 3)
            bad("each vector needs 3 components (a 3-D space), found " + std::to_string(c.size()));
        vectors.emplace_back(c[0], c[1], c[2]);
        i = close + 1;
    }
    return vectors;
}

// The world frame of a NRRD "space": keylight's world is LPS (DICOM, ITK); RAS and LAS are
// converted by negating the axes they disagree on. Returns the signs and the frame's name.
std::pair<glm::dvec3, std::string> nrrdSpace(const fs::path& file, const std::string& value,
                                             int line) {
    const std::string s = toLower(value);
    if (s == "left-posterior-superior" || s == "lps")
        return {{1, 1, 1}, "LPS"};
    if (s == "right-anterior-superior" || s == "ras")
        return {{-1, -1, 1}, "LPS"};
    if (s == "left-anterior-superior" || s == "las")
        return {{1, -1, 1}, "LPS"};
    if (s == "scanner-xyz" || s == "3d-right-handed" || s == "3d-left-handed")
        return {{1, 1, 1}, s};
    if (s.find("time") != std::string::npos)
        fail(file, "line " + std::to_string(line) + ": space '" + value +
                       "' has a time axis; only 3-D spaces are supported");
    fail(file, "line " + std::to_string(line) + ": space '" + value +
                   "' is not known; expected right-anterior-superior, left-anterior-superior, "
                   "left-posterior-superior, scanner-xyz, 3D-right-handed or 3D-left-handed");
}

struct HeaderField {
    std::string name; // as written (lower case), for messages
    std::string value;
    int line = 0;
};

// Reads one data file's share (`expected` decoded bytes) of a NRRD volume, as stored on disk
// (ascii is parsed into native order), and appends it to out; with `runs`, only the bytes of the
// runs (the share is stream bytes [base, base + expected)): raw data is read with pread, gzip and
// bzip2 decoded as a stream of which only those bytes are kept, ascii and hex parsed whole.
void readNrrdPiece(const fs::path& header, const fs::path& data, std::uint64_t offset,
                   long long lineSkip, long long byteSkip, NrrdEncoding enc, VoxelType type,
                   std::uint64_t expected, const Runs* runs, std::uint64_t base,
                   std::vector<std::uint8_t>& out) {
    const std::uint64_t dsize = fileSize(data, header); // a clear "does not exist" first
    offset = skipLines(data, offset, lineSkip, header);
    const bool text = enc == NrrdEncoding::Ascii || enc == NrrdEncoding::Hex;
    if (enc == NrrdEncoding::Raw) {
        if (byteSkip == -1) {
            // -1: the data is the last `expected` bytes of the file.
            if (dsize < offset + expected)
                fail(header, sizeMismatch(expected, dsize > offset ? dsize - offset : 0, data));
            offset = dsize - expected;
        } else {
            offset += std::uint64_t(byteSkip);
        }
        readRawPiece(data, offset, expected, header, runs, base, out);
        return;
    }
    if (text && byteSkip == -1)
        fail(header, "byte skip -1 (data at the end of the file) counts binary bytes; it has no "
                     "meaning for the text encodings ascii and hex");
    if (text)
        offset += std::uint64_t(byteSkip);
    if (offset >= dsize)
        fail(header, "data is truncated: no data in " + data.string() +
                         (offset ? " after its first " + std::to_string(offset) + " bytes" : ""));
    if (text) {
        const auto stored = readBytes(data, offset, dsize - offset, header);
        auto piece = enc == NrrdEncoding::Ascii ? parseAscii(stored, type, expected, header, data)
                                                : parseHex(stored, expected, header, data);
        if (runs)
            appendRuns(piece.data(), base, expected, *runs, out);
        else if (out.empty())
            out = std::move(piece);
        else
            out.insert(out.end(), piece.begin(), piece.end());
        return;
    }
    // Compressed: byte skip counts decoded bytes (-1: the data ends the decoded stream; for a
    // part, a first pass counts the decoded bytes, so that the second keeps only the part).
    const Codec codec = enc == NrrdEncoding::Gzip ? Codec::Gzip : Codec::Bzip2;
    const std::string where =
        std::string("the ") + codecName(codec) + " stream in " + data.string();
    long long skip = byteSkip;
    if (runs && skip == -1) {
        ByteWindow count(-1, expected, header, where, runs, base);
        decodeStream(data, offset, codec, count, header);
        if (count.produced() < expected)
            count.take(); // fails as truncated
        skip = (long long)(count.produced() - expected);
    }
    ByteWindow window(skip, expected, header, where, runs, base);
    decodeStream(data, offset, codec, window, header);
    auto piece = window.take();
    if (out.empty())
        out = std::move(piece);
    else
        out.insert(out.end(), piece.begin(), piece.end());
}

// What a reader returns: the whole volume; with headerOnly, everything but the voxels (bytes
// empty, dims the whole volume's); with axis 0..2, slices [lo, hi) along that index axis of the
// reordered volume (readVolumePart).
struct Want {
    bool headerOnly = false;
    int axis = -1;
    int lo = 0, hi = 0;
};

// For a part: the file axis and range that `want` is in the file's own axes, the file's runs,
// and the box's sizes in the file's axes (`sizes` cut to the range).
struct FilePart {
    Runs runs;
    long long box[3];
};
FilePart filePart(const fs::path& path, const Want& want, const long long sizes[3],
                  const Placement& p, VoxelType type) {
    int axis = 0;
    while (p.to[axis] != want.axis)
        ++axis;
    const long long n = sizes[axis];
    if (want.lo < 0 || want.hi > n || want.lo >= want.hi)
        throw Error(path.string() + ": part " + std::to_string(want.lo) + ".." +
                    std::to_string(want.hi - 1) + " along " + std::string(1, "xyz"[want.axis]) +
                    " is outside the volume's 0.." + std::to_string(n - 1));
    const long long a = p.flip[axis] ? n - want.hi : want.lo;
    const long long b = p.flip[axis] ? n - want.lo : want.hi;
    FilePart out;
    out.runs = slabRuns(sizes, voxelSize(type), axis, a, b);
    for (int i = 0; i < 3; ++i)
        out.box[i] = i == axis ? b - a : sizes[i];
    return out;
}

RawVolume readNrrdImpl(const fs::path& path, const Want& want) {
    const std::uint64_t size = fileSize(path, path);
    std::ifstream in(path, std::ios::binary);
    if (!in)
        fail(path, "cannot open");
    std::string line;
    std::getline(in, line);
    if (line.size() < 8 || line.compare(0, 7, "NRRD000") != 0 ||
        !std::isdigit(static_cast<unsigned char>(line[7])))
        fail(path, "not a NRRD file: the first line must be the magic 'NRRD000X'");

    // First every field, then their meaning, starting with the dimension: a 2-D or 4-D file is
    // told about its dimension, not about some field that only a 3-D reader would question.
    std::map<std::string, HeaderField> fields;
    std::vector<std::string> listedFiles;
    bool list = false;
    std::uint64_t dataOffset = size; // no blank line: the header fills the file
    int lineNo = 1;
    while (std::getline(in, line)) {
        ++lineNo;
        if (!line.empty() && line.back() == '\r')
            line.pop_back();
        if (list) { // "data file: LIST": the remaining lines name the data files
            const std::string name = trim(line);
            if (name.empty())
                break;
            listedFiles.push_back(name);
            continue;
        }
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
        const std::string name = toLower(trim(line.substr(0, colon)));
        std::string field = name; // "space directions" and "spacedirections" alike
        field.erase(std::remove(field.begin(), field.end(), ' '), field.end());
        const std::string value = trim(line.substr(colon + 1));
        fields[field] = {name, value, lineNo};
        const auto words = splitWords(value);
        if (field == "datafile" && !words.empty() && toLower(words[0]) == "list")
            list = true;
    }
    const auto get = [&](const char* name) -> const HeaderField* {
        const auto it = fields.find(name);
        return it == fields.end() ? nullptr : &it->second;
    };
    const auto where = [](const HeaderField& f) { return "line " + std::to_string(f.line) + ": "; };

    const HeaderField* dimension = get("dimension");
    if (!dimension)
        fail(path, "missing field 'dimension'");
    long long dim;
    if (!parseInt(dimension->value, dim))
        fail(path, where(*dimension) + "dimension '" + dimension->value + "' is not an integer");
    if (dim != 3)
        fail(path, "dimension " + std::to_string(dim) +
                       ": only 3D volumes are supported (expected 'dimension: 3'; a 2-D image, "
                       "a 4-D series or a multi-component volume cannot be rendered)");

    // Fields read below ("block size" goes with type block, which is refused by name).
    static const std::set<std::string> known = {
        "dimension", "type",           "sizes",       "spacings", "spacedirections",
        "space",     "spacedimension", "spaceorigin", "kinds",    "endian",
        "encoding",  "byteskip",       "lineskip",    "datafile", "blocksize"};
    for (const auto& [name, f] : fields) {
        bool harmless = false;
        for (const auto& h : harmlessNrrdFields()) {
            std::string c = h;
            c.erase(std::remove(c.begin(), c.end(), ' '), c.end());
            harmless = harmless || c == name;
        }
        if (!known.count(name) && !harmless)
            fail(path, where(f) + "unknown field '" + f.name +
                           "'; it may change how the data is read, so it is not ignored");
    }

    // Axis kinds: a colour, vector or list axis is not a spatial axis of a scalar volume.
    if (const HeaderField* kinds = get("kinds")) {
        const auto words = splitWords(kinds->value);
        for (std::size_t i = 0; i < words.size(); ++i) {
            const std::string k = toLower(words[i]);
            if (k == "domain" || k == "space" || k == "time" || k == "???" || k == "none")
                continue;
            fail(path, where(*kinds) + "axis " + std::to_string(i) + " has kind '" + words[i] +
                           "': keylight renders scalar volumes, whose 3 axes are all spatial "
                           "(kind domain, space or time); a " +
                           words[i] + " axis holds components, not positions");
        }
        if (words.size() != 3)
            fail(path, where(*kinds) + "kinds has " + std::to_string(words.size()) +
                           " values; dimension 3 needs 3");
    }

    const HeaderField* typeField = get("type");
    if (!typeField)
        fail(path, "missing field 'type'");
    const auto type = nrrdType(typeField->value);
    if (!type)
        fail(path, where(*typeField) + "type '" + typeField->value +
                       "' is not supported; supported types: signed char/int8, uchar/uint8, "
                       "short/int16, ushort/uint16, int/int32, uint/uint32, float, double");
    const HeaderField* sizesField = get("sizes");
    if (!sizesField)
        fail(path, "missing field 'sizes'");
    const auto sizes = parseInts(path, "sizes", sizesField->value, sizesField->line);
    if (sizes.size() != 3)
        fail(path, "sizes has " + std::to_string(sizes.size()) + " values; dimension 3 needs 3");
    const HeaderField* encField = get("encoding");
    if (!encField)
        fail(path, "missing field 'encoding'");
    NrrdEncoding enc;
    {
        const std::string e = toLower(encField->value);
        if (e == "raw")
            enc = NrrdEncoding::Raw;
        else if (e == "gzip" || e == "gz")
            enc = NrrdEncoding::Gzip;
        else if (e == "bzip2" || e == "bz2")
            enc = NrrdEncoding::Bzip2;
        else if (e == "ascii" || e == "text" || e == "txt")
            enc = NrrdEncoding::Ascii;
        else if (e == "hex")
            enc = NrrdEncoding::Hex;
        else
            fail(path, where(*encField) + "encoding '" + encField->value +
                           "' is not supported; supported encodings: raw, gzip (gz), bzip2 "
                           "(bz2), ascii (text, txt), hex");
    }
    std::optional<bool> bigEndian;
    if (const HeaderField* f = get("endian")) {
        const std::string e = toLower(f->value);
        if (e != "little" && e != "big")
            fail(path, where(*f) + "endian '" + f->value + "'; expected little or big");
        bigEndian = (e == "big");
    }
    long long byteSkip = 0, lineSkip = 0;
    if (const HeaderField* f = get("byteskip"))
        if (!parseInt(f->value, byteSkip) || byteSkip < -1)
            fail(path, where(*f) + "byte skip '" + f->value + "'; expected an integer >= -1");
    if (const HeaderField* f = get("lineskip"))
        if (!parseInt(f->value, lineSkip) || lineSkip < 0)
            fail(path, where(*f) + "line skip '" + f->value + "'; expected an integer >= 0");

    // Placement: space directions (with a space) or spacings; space origin.
    glm::dvec3 signs(1.0);
    std::string spaceName;
    if (const HeaderField* f = get("space"))
        std::tie(signs, spaceName) = nrrdSpace(path, f->value, f->line);
    if (const HeaderField* f = get("spacedimension")) {
        long long sd;
        if (!parseInt(f->value, sd) || sd != 3)
            fail(path, where(*f) + "space dimension '" + f->value + "': only 3 is supported");
        if (spaceName.empty())
            spaceName = "space dimension 3";
    }
    std::optional<std::vector<glm::dvec3>> directions;
    if (const HeaderField* f = get("spacedirections")) {
        directions = parseVectors(path, "space directions", f->value, f->line);
        if (directions->size() != 3)
            fail(path, "space directions has " + std::to_string(directions->size()) +
                           " vectors; dimension 3 needs 3");
    }
    glm::dvec3 spacing(1.0);
    if (directions) {
        spacing = glm::dvec3(glm::length((*directions)[0]), glm::length((*directions)[1]),
                             glm::length((*directions)[2]));
    } else if (const HeaderField* f = get("spacings")) {
        const auto sp = parseNumbers(path, "spacings", f->value, f->line);
        if (sp.size() != 3)
            fail(path,
                 "spacings has " + std::to_string(sp.size()) + " values; dimension 3 needs 3");
        spacing = glm::dvec3(sp[0], sp[1], sp[2]);
    }
    glm::dvec3 origin(0.0);
    if (const HeaderField* f = get("spaceorigin")) {
        const auto o = parseVectors(path, "space origin", f->value, f->line);
        if (o.size() != 1)
            fail(path,
                 where(*f) + "space origin needs one vector, found " + std::to_string(o.size()));
        origin = o[0];
    }
    const std::uint64_t expected = checkLayout(path, sizes.data(), spacing, *type);

    // The data files: one, a %d pattern or a LIST (teem's "data file" forms), or the data after
    // an attached header. Line and byte skip apply to each file.
    std::vector<fs::path> files;
    long long subdim = 3;
    if (const HeaderField* f = get("datafile")) {
        const auto words = splitWords(f->value);
        if (words.empty())
            fail(path, where(*f) + "data file is empty");
        if (list) {
            if (words.size() > 2)
                fail(path, where(*f) + "data file '" + f->value + "': expected LIST [SUBDIM]");
            subdim = words.size() == 2 ? *parseSubdim(path, "data file", words[1]) : 2;
            if (listedFiles.empty())
                fail(path, where(*f) + "data file: LIST, but no file names follow it");
            for (const auto& n : listedFiles)
                files.push_back(besideHeader(path, n));
        } else if (f->value.find('%') != std::string::npos && words.size() >= 4) {
            long long lo, hi, step;
            if (words.size() > 5 || !parseInt(words[1], lo) || !parseInt(words[2], hi) ||
                !parseInt(words[3], step))
                fail(path, where(*f) + "data file '" + f->value +
                               "': expected FORMAT MIN MAX STEP [SUBDIM]");
            subdim = words.size() == 5 ? *parseSubdim(path, "data file", words[4]) : 2;
            for (const auto& n : expandPattern(path, "data file", words[0], lo, hi, step))
                files.push_back(besideHeader(path, n));
        } else {
            files.push_back(besideHeader(path, f->value));
        }
    }
    // The placement first: a part of the reordered volume is a slab of the file.
    Placement placed = unplaced(spacing, origin * signs);
    if (directions) {
        glm::dvec3 dirs[3];
        for (int i = 0; i < 3; ++i)
            dirs[i] = (*directions)[i] * signs;
        const glm::ivec3 n{int(sizes[0]), int(sizes[1]), int(sizes[2])};
        placed = placement(dirs, n, origin * signs, path, "space directions", want.axis < 0);
    }
    const std::string space =
        directions && spaceName.empty() ? std::string("space directions") : spaceName;
    std::optional<FilePart> part;
    if (want.axis >= 0)
        part = filePart(path, want, sizes.data(), placed, *type);
    const Runs* runs = part ? &part->runs : nullptr;
    const long long* box = part ? part->box : sizes.data();

    const bool big = bigEndian.value_or(false);
    std::vector<std::uint8_t> bytes;
    if (want.headerOnly) {
    } else if (files.empty()) {
        if (dataOffset >= size && expected > 0 && enc != NrrdEncoding::Ascii &&
            enc != NrrdEncoding::Hex)
            fail(path, "no data after the header and no 'data file' field");
        readNrrdPiece(path, path, dataOffset, lineSkip, byteSkip, enc, *type, expected, runs, 0,
                      bytes);
    } else {
        const std::uint64_t each =
            files.size() == 1 && subdim == 3
                ? expected
                : bytesPerFile(path, sizes.data(), *type, subdim, files.size());
        for (std::size_t k = 0; k < files.size(); ++k)
            readNrrdPiece(path, files[k], 0, lineSkip, byteSkip, enc, *type, each, runs,
                          std::uint64_t(k) * each, bytes);
    }
    // Hand-written headers often leave out "endian"; the data then is almost always from a
    // little-endian machine, so that is the default (the spec requires the field for >8-bit data).
    // Text was parsed into the host's order already.
    const bool text = enc == NrrdEncoding::Ascii;
    RawVolume v =
        finish(path, box, spacing, *type, std::move(bytes), text ? hostIsBigEndian() : big);
    v.space = space;
    if (want.headerOnly) {
        placeHeader(v, placed, sizes);
        return v;
    }
    place(v, placed);
    return v;
}

} // namespace

RawVolume readNrrd(const fs::path& path) {
    return readNrrdImpl(path, {});
}

// ---------------------------------------------------------------------------------------------
// MetaImage (https://itk.org/Wiki/ITK/MetaIO/Documentation).

namespace {

std::optional<VoxelType> metaType(const std::string& name) {
    // MET_LONG and MET_ULONG are MetaIO's 32-bit integers (ITK writes 64-bit ones as
    // MET_LONG_LONG).
    static const std::map<std::string, VoxelType> types = {
        {"MET_CHAR", VoxelType::Int8},     {"MET_UCHAR", VoxelType::UInt8},
        {"MET_SHORT", VoxelType::Int16},   {"MET_USHORT", VoxelType::UInt16},
        {"MET_INT", VoxelType::Int32},     {"MET_UINT", VoxelType::UInt32},
        {"MET_LONG", VoxelType::Int32},    {"MET_ULONG", VoxelType::UInt32},
        {"MET_FLOAT", VoxelType::Float32}, {"MET_DOUBLE", VoxelType::Float64}};
    const auto it = types.find(name);
    return it == types.end() ? std::nullopt : std::optional<VoxelType>(it->second);
}

const char* metaTypeName(VoxelType t) {
    switch (t) {
    case VoxelType::Int8:
        return "MET_CHAR";
    case VoxelType::UInt8:
        return "MET_UCHAR";
    case VoxelType::Int16:
        return "MET_SHORT";
    case VoxelType::UInt16:
        return "MET_USHORT";
    case VoxelType::Int32:
        return "MET_INT";
    case VoxelType::UInt32:
        return "MET_UINT";
    case VoxelType::Float32:
        return "MET_FLOAT";
    case VoxelType::Float64:
        return "MET_DOUBLE";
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

// AnatomicalOrientation (used only without a TransformMatrix) as ITK writes it: each letter names
// where its axis comes from, so "RAI" is the identity in LPS (x from right to left, y from
// anterior to posterior, z from inferior to superior).
std::optional<glm::dvec3> anatomicalAxis(char c) {
    switch (std::toupper(static_cast<unsigned char>(c))) {
    case 'R':
        return glm::dvec3(1, 0, 0);
    case 'L':
        return glm::dvec3(-1, 0, 0);
    case 'A':
        return glm::dvec3(0, 1, 0);
    case 'P':
        return glm::dvec3(0, -1, 0);
    case 'I':
        return glm::dvec3(0, 0, 1);
    case 'S':
        return glm::dvec3(0, 0, -1);
    }
    return std::nullopt;
}

struct MetaField {
    std::string key; // as written, for messages
    std::string value;
    int line = 0;
};

RawVolume readMetaImageImpl(const fs::path& path, const Want& want) {
    const std::uint64_t size = fileSize(path, path);
    std::ifstream in(path, std::ios::binary);
    if (!in)
        fail(path, "cannot open");

    // All keys first, then their meaning, NDims first (see readNrrd).
    std::map<std::string, MetaField> keys;
    std::vector<std::string> listedFiles;
    std::uint64_t localOffset = size;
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
        const std::string value = trim(text.substr(eq + 1));
        keys[toLower(key)] = {key, value, lineNo};
        if (toLower(key) == "elementdatafile") {
            // The last key by definition: for LOCAL the data starts on the next byte; for LIST
            // the file names follow, one a line, to the end of the header.
            localOffset = in.tellg() < 0 ? size : std::uint64_t(in.tellg());
            const auto words = splitWords(value);
            if (!words.empty() && toLower(words[0]) == "list")
                for (std::string name; std::getline(in, name);)
                    if (!trim(name).empty())
                        listedFiles.push_back(trim(name));
            break;
        }
        // Other keys (CenterOfRotation, ElementMin/Max, Modality, user fields, ...) describe
        // metadata, not the voxels; MetaIO itself keeps unknown keys as user fields.
    }
    const auto get = [&](const char* name) -> const MetaField* {
        const auto it = keys.find(name);
        return it == keys.end() ? nullptr : &it->second;
    };
    const auto where = [](const MetaField& f) { return "line " + std::to_string(f.line) + ": "; };

    const MetaField* ndimsField = get("ndims");
    if (!ndimsField)
        fail(path, "missing NDims");
    long long ndims;
    if (!parseInt(ndimsField->value, ndims))
        fail(path, where(*ndimsField) + "NDims = " + ndimsField->value + " is not an integer");
    if (ndims != 3)
        fail(path, "NDims = " + std::to_string(ndims) +
                       ": only 3D volumes are supported (expected NDims = 3)");

    if (const MetaField* f = get("objecttype"))
        if (toLower(f->value) != "image")
            fail(path, where(*f) + "ObjectType = " + f->value + "; expected Image");
    if (const MetaField* f = get("elementnumberofchannels")) {
        long long n;
        if (!parseInt(f->value, n) || n != 1)
            fail(path, where(*f) + "ElementNumberOfChannels = " + f->value +
                           "; only scalar volumes (1 channel) are supported");
    }
    const MetaField* dataField = get("elementdatafile");
    if (!dataField)
        fail(path, "missing ElementDataFile (it must be the last key of the header)");
    const MetaField* dimField = get("dimsize");
    const auto dims = dimField ? parseInts(path, dimField->key, dimField->value, dimField->line)
                               : std::vector<long long>{};
    if (dims.size() != 3)
        fail(path, dims.empty()
                       ? std::string("missing DimSize")
                       : "DimSize has " + std::to_string(dims.size()) + " values; NDims 3 needs 3");
    const MetaField* typeField = get("elementtype");
    if (!typeField)
        fail(path, "missing ElementType");
    const auto type = metaType(typeField->value);
    if (!type)
        fail(path, where(*typeField) + "ElementType = " + typeField->value +
                       " is not supported; supported: MET_CHAR, MET_UCHAR, MET_SHORT, MET_USHORT, "
                       "MET_INT, MET_UINT, MET_LONG, MET_ULONG (32-bit), MET_FLOAT, MET_DOUBLE");
    if (const MetaField* f = get("binarydata"))
        if (!parseBool(path, f->key, f->value))
            fail(path, where(*f) + "BinaryData = False (ASCII data) is not supported; expected "
                                   "BinaryData = True");
    bool bigEndian = false, compressed = false;
    for (const char* k : {"binarydatabyteordermsb", "elementbyteordermsb"})
        if (const MetaField* f = get(k))
            bigEndian = parseBool(path, f->key, f->value);
    if (const MetaField* f = get("compresseddata"))
        compressed = parseBool(path, f->key, f->value);
    std::optional<long long> compressedSize;
    if (const MetaField* f = get("compresseddatasize")) {
        long long n;
        if (!parseInt(f->value, n) || n <= 0)
            fail(path,
                 where(*f) + "CompressedDataSize = " + f->value + "; expected a positive integer");
        compressedSize = n;
    }
    long long headerSize = 0;
    if (const MetaField* f = get("headersize"))
        if (!parseInt(f->value, headerSize) || headerSize < -1)
            fail(path, where(*f) + "HeaderSize = " + f->value + "; expected an integer >= -1");

    glm::dvec3 spacing(1.0);
    const MetaField* sp = get("elementspacing") ? get("elementspacing") : get("elementsize");
    if (sp) {
        const auto s = parseNumbers(path, sp->key, sp->value, sp->line);
        if (s.size() != 3)
            fail(path, sp->key + " has " + std::to_string(s.size()) + " values; NDims 3 needs 3");
        spacing = glm::dvec3(s[0], s[1], s[2]);
    }
    // Placement, as ITK reads it: the i-th triple of TransformMatrix (alias Rotation,
    // Orientation) is the world (LPS) direction of index axis i; Offset (alias Position, Origin)
    // is the centre of voxel 0.
    std::optional<glm::dvec3> axes[3];
    const MetaField* matrix = get("transformmatrix");
    for (const char* alias : {"rotation", "orientation"})
        if (!matrix)
            matrix = get(alias);
    if (matrix) {
        const auto m = parseNumbers(path, matrix->key, matrix->value, matrix->line);
        if (m.size() != 9)
            fail(path, where(*matrix) + matrix->key + " has " + std::to_string(m.size()) +
                           " values; NDims 3 needs 9");
        for (int i = 0; i < 3; ++i)
            axes[i] = glm::dvec3(m[3 * i], m[3 * i + 1], m[3 * i + 2]);
    } else if (const MetaField* f = get("anatomicalorientation")) {
        const std::string o = f->value;
        bool ok = o.size() == 3;
        for (int i = 0; ok && i < 3; ++i)
            ok = (axes[i] = anatomicalAxis(o[std::size_t(i)])).has_value();
        if (!ok && toLower(o) != "???")
            fail(path, where(*f) + "AnatomicalOrientation = " + o +
                           "; expected three letters from R/L, A/P, I/S (such as RAI)");
        if (!ok)
            axes[0] = axes[1] = axes[2] = std::nullopt;
    }
    glm::dvec3 origin(0.0);
    const MetaField* off = get("offset");
    for (const char* alias : {"position", "origin"})
        if (!off)
            off = get(alias);
    if (off) {
        const auto o = parseNumbers(path, off->key, off->value, off->line);
        if (o.size() != 3)
            fail(path, where(*off) + off->key + " has " + std::to_string(o.size()) +
                           " values; NDims 3 needs 3");
        origin = glm::dvec3(o[0], o[1], o[2]);
    }
    const std::uint64_t expected = checkLayout(path, dims.data(), spacing, *type);

    // Data files: LOCAL, one file, LIST [SUBDIM] or FORMAT MIN MAX STEP [SUBDIM].
    const std::string dataFile = dataField->value;
    const auto words = splitWords(dataFile);
    std::vector<fs::path> files;
    long long subdim = 3;
    if (words.empty())
        fail(path, where(*dataField) + "ElementDataFile is empty");
    if (toLower(words[0]) == "list") {
        if (words.size() > 2)
            fail(path,
                 where(*dataField) + "ElementDataFile = " + dataFile + ": expected LIST [SUBDIM]");
        subdim = words.size() == 2 ? *parseSubdim(path, "ElementDataFile", words[1]) : 2;
        if (listedFiles.empty())
            fail(path, where(*dataField) + "ElementDataFile = LIST, but no file names follow it");
        for (const auto& n : listedFiles)
            files.push_back(besideHeader(path, n));
    } else if (dataFile.find('%') != std::string::npos && words.size() >= 3) {
        long long lo, hi, step = 1;
        if (words.size() > 5 || !parseInt(words[1], lo) || !parseInt(words[2], hi) ||
            (words.size() >= 4 && !parseInt(words[3], step)))
            fail(path, where(*dataField) + "ElementDataFile = " + dataFile +
                           ": expected FORMAT MIN MAX [STEP [SUBDIM]]");
        subdim = words.size() == 5 ? *parseSubdim(path, "ElementDataFile", words[4]) : 2;
        for (const auto& n : expandPattern(path, "ElementDataFile", words[0], lo, hi, step))
            files.push_back(besideHeader(path, n));
    } else if (toLower(dataFile) != "local") {
        files.push_back(besideHeader(path, dataFile));
    }
    if (compressed && files.size() > 1)
        fail(path, "CompressedData = True with " + std::to_string(files.size()) +
                       " data files is not supported; expected one compressed file or LOCAL");

    // The placement first: a part of the reordered volume is a slab of the file.
    Placement placed = unplaced(spacing, origin);
    if (axes[0]) {
        glm::dvec3 dirs[3];
        for (int i = 0; i < 3; ++i)
            dirs[i] = *axes[i] * spacing[i];
        const glm::ivec3 n{int(dims[0]), int(dims[1]), int(dims[2])};
        placed = placement(dirs, n, origin, path, matrix ? matrix->key : "AnatomicalOrientation",
                           want.axis < 0);
    }
    std::optional<FilePart> part;
    if (want.axis >= 0)
        part = filePart(path, want, dims.data(), placed, *type);
    const Runs* runs = part ? &part->runs : nullptr;
    const long long* box = part ? part->box : dims.data();

    std::vector<std::uint8_t> bytes;
    if (want.headerOnly) {
    } else if (files.size() <= 1) {
        const fs::path data = files.empty() ? path : files[0];
        const std::uint64_t dsize = fileSize(data, path);
        std::uint64_t offset = localOffset;
        if (!files.empty()) {
            if (headerSize == -1) {
                if (compressed)
                    fail(path, "HeaderSize = -1 is not allowed with CompressedData = True");
                offset = dsize >= expected ? dsize - expected : 0;
            } else {
                offset = std::uint64_t(headerSize);
            }
        }
        if (!compressed) {
            readRawPiece(data, offset, expected, path, runs, 0, bytes);
        } else {
            // CompressedDataSize is often missing or wrong (writers that patch it in later): the
            // zlib stream itself says where it ends, so it is read to its end and the size is
            // only checked against it.
            if (offset >= dsize)
                fail(path, "data is truncated: no compressed data in " + data.string());
            ByteWindow window(0, expected, path, "the zlib stream in " + data.string(), runs, 0);
            const std::uint64_t used = decodeStream(data, offset, Codec::Zlib, window, path);
            bytes = window.take();
            if (compressedSize && std::uint64_t(*compressedSize) != used)
                std::cerr << "keylight: warning: " << path.string()
                          << ": CompressedDataSize = " << *compressedSize
                          << " but the zlib stream in " << data.string() << " is " << used
                          << " bytes long; the stream was read to its end\n";
        }
    } else {
        const std::uint64_t each = bytesPerFile(path, dims.data(), *type, subdim, files.size());
        for (std::size_t k = 0; k < files.size(); ++k) {
            const std::uint64_t dsize = fileSize(files[k], path);
            const std::uint64_t offset =
                headerSize == -1 ? (dsize >= each ? dsize - each : 0) : std::uint64_t(headerSize);
            readRawPiece(files[k], offset, each, path, runs, std::uint64_t(k) * each, bytes);
        }
    }
    RawVolume v = finish(path, box, spacing, *type, std::move(bytes), bigEndian);
    v.space = "LPS"; // MetaImage placement is always in LPS (ITK)
    if (want.headerOnly) {
        placeHeader(v, placed, dims);
        return v;
    }
    place(v, placed);
    return v;
}

} // namespace

RawVolume readMetaImage(const fs::path& path) {
    return readMetaImageImpl(path, {});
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

namespace {

RawVolume readWith(const fs::path& path, const Want& want) {
    const std::string ext = toLower(path.extension().string());
    if (ext == ".nrrd" || ext == ".nhdr")
        return readNrrdImpl(path, want);
    if (ext == ".mha" || ext == ".mhd")
        return readMetaImageImpl(path, want);
    fail(path, "not a .nrrd, .nhdr, .mha or .mhd file; a part of a headerless raw file is read "
               "with its layout (host/distributed.cpp)");
}

} // namespace

RawVolume readVolumeHeader(const fs::path& path) {
    Want want;
    want.headerOnly = true;
    return readWith(path, want);
}

RawVolume readVolumePart(const fs::path& path, int axis, int lo, int hi) {
    KEYLIGHT_CHECK(axis >= 0 && axis < 3, "readVolumePart: axis must be 0, 1 or 2");
    Want want;
    want.axis = axis;
    want.lo = lo;
    want.hi = hi;
    return readWith(path, want);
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
      << "sizes: " << joinDims(volume.dims) << "\n";
    if (volume.space.empty()) {
        h << "spacings: " << joinSpacing(volume.spacing) << "\n";
    } else {
        // Voxels are held with index axis k along orientation column k (+world axis k unless
        // the file was oblique).
        const std::string sp = volume.space == "LPS"           ? "space: left-posterior-superior"
                               : volume.space == "scanner-xyz" ? "space: scanner-xyz"
                               : volume.space == "3d-right-handed" ? "space: 3D-right-handed"
                               : volume.space == "3d-left-handed"  ? "space: 3D-left-handed"
                                                                   : "space dimension: 3";
        const auto& o = volume.origin;
        h << sp << "\nspace directions:";
        for (int k = 0; k < 3; ++k) {
            const glm::dvec3 d = volume.orientation[k] * volume.spacing[k];
            h << " (" << formatDouble(d.x) << "," << formatDouble(d.y) << "," << formatDouble(d.z)
              << ")";
        }
        h << "\nspace origin: (" << formatDouble(o.x) << "," << formatDouble(o.y) << ","
          << formatDouble(o.z) << ")\n";
    }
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
    h << "TransformMatrix =";
    for (int k = 0; k < 3; ++k) // the i-th triple: the world direction of index axis i (ITK)
        for (int r = 0; r < 3; ++r)
            h << " " << formatDouble(volume.orientation[k][r]);
    h << "\nOffset = " << joinSpacing(volume.origin) << "\n"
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
