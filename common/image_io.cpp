// PNG through OpenCV's codecs; PFM by hand, because OpenCV's PFM support differs between versions
// (and 4.6 does not read the grey "Pf" form reliably) and the format is a dozen lines.
#include "common/error.h"
#include "common/image.h"

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fcntl.h>
#include <fstream>
#include <iterator>
#include <limits>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <string>
#include <unistd.h>

namespace keylight {
namespace {

enum class ImageFormat { Png, Pfm };

ImageFormat formatOf(const std::filesystem::path& path) {
    std::string ext = path.extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return char(std::tolower(c)); });
    if (ext == ".png")
        return ImageFormat::Png;
    if (ext == ".pfm")
        return ImageFormat::Pfm;
    throw InputError("image file " + path.string() + ": unknown extension '" + ext +
                     "', expected .png or .pfm");
}

std::string sizeText(int w, int h) {
    return std::to_string(w) + "x" + std::to_string(h);
}

void checkShape(const std::filesystem::path& path, const Image& image) {
    if (image.width < 0 || image.height < 0 ||
        image.rgb.size() != std::size_t(image.width) * std::size_t(image.height) * 3)
        throw InputError("cannot write image " + path.string() + ": " +
                         sizeText(image.width, image.height) + " image holds " +
                         std::to_string(image.rgb.size()) + " floats, expected width*height*3");
}

// Writes to a new temporary file beside the target and renames it into place, so that a failed or
// interrupted write never leaves a truncated image nor destroys the file it replaces (rename is
// atomic within a directory). The temporary file is created with mode 0666 less the umask, as the
// target would have been.
void writeBytes(const std::filesystem::path& path, const char* data, std::size_t size) {
    static std::atomic<unsigned> counter{0};
    const std::filesystem::path dir = path.has_parent_path() ? path.parent_path() : ".";
    std::filesystem::path temp;
    int fd = -1;
    for (int attempt = 0; attempt < 100 && fd < 0; ++attempt) {
        temp = dir / ("." + path.filename().string() + ".tmp-" + std::to_string(::getpid()) + "-" +
                      std::to_string(counter++));
        fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
        if (fd < 0 && errno != EEXIST)
            break;
    }
    if (fd < 0)
        throw InputError("cannot write image file " + path.string() +
                         ": cannot create a temporary file in " + dir.string() + " (" +
                         std::strerror(errno) + ")");
    auto fail = [&](const std::string& what) {
        const int error = errno;
        if (fd >= 0)
            ::close(fd);
        ::unlink(temp.c_str());
        throw InputError("failed writing image file " + path.string() + ": " + what + " (" +
                         std::strerror(error) + "); the previous file, if any, is unchanged");
    };
    for (std::size_t done = 0; done < size;) {
        const ssize_t n = ::write(fd, data + done, size - done);
        if (n < 0 && errno == EINTR)
            continue;
        if (n <= 0)
            fail("writing " + temp.string());
        done += std::size_t(n);
    }
    if (::close(fd) != 0) {
        fd = -1;
        fail("closing " + temp.string());
    }
    fd = -1;
    if (::rename(temp.c_str(), path.c_str()) != 0)
        fail("renaming " + temp.string() + " into place");
}

std::vector<char> readBytes(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in)
        throw InputError("cannot open image file " + path.string() + " for reading");
    std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (in.bad())
        throw InputError("failed reading image file " + path.string());
    return bytes;
}

std::uint8_t toByte(float v) {
    // NaN would otherwise reach lround; a PNG is a preview, so it shows as black.
    if (!(v > 0.0f))
        return 0;
    if (v >= 1.0f)
        return 255;
    return std::uint8_t(std::lround(double(v) * 255.0));
}

void writePng(const std::filesystem::path& path, const Image& image) {
    if (image.width == 0 || image.height == 0)
        throw InputError("cannot write image " + path.string() + ": PNG cannot hold an empty " +
                         sizeText(image.width, image.height) + " image");
    cv::Mat bgr(image.height, image.width, CV_8UC3);
    for (int y = 0; y < image.height; ++y) {
        const float* src = image.pixel(0, y);
        auto* dst = bgr.ptr<std::uint8_t>(y);
        for (int x = 0; x < image.width; ++x, src += 3, dst += 3) {
            dst[0] = toByte(src[2]);
            dst[1] = toByte(src[1]);
            dst[2] = toByte(src[0]);
        }
    }
    std::vector<std::uint8_t> encoded;
    bool ok = false;
    try {
        ok = cv::imencode(".png", bgr, encoded);
    } catch (const cv::Exception& e) {
        throw InputError("cannot encode PNG for " + path.string() + ": " + e.what());
    }
    if (!ok)
        throw InputError("cannot encode PNG for " + path.string());
    writeBytes(path, reinterpret_cast<const char*>(encoded.data()), encoded.size());
}

Image readPng(const std::filesystem::path& path) {
    std::vector<char> bytes = readBytes(path);
    if (bytes.empty())
        throw InputError("PNG " + path.string() + " is an empty file");
    cv::Mat decoded;
    try {
        // IMREAD_UNCHANGED keeps 16 bits and tells grey from colour; imdecode (not imread) so
        // "missing" and "not a PNG" give different messages.
        decoded = cv::imdecode(cv::Mat(1, int(bytes.size()), CV_8UC1, bytes.data()),
                               cv::IMREAD_UNCHANGED);
    } catch (const cv::Exception& e) {
        throw InputError("cannot decode " + path.string() + " as PNG: " + e.what());
    }
    if (decoded.empty())
        throw InputError("cannot decode " + path.string() + " as PNG (expected an 8 or 16-bit " +
                         "grey or colour PNG)");
    double scale = 0;
    if (decoded.depth() == CV_8U)
        scale = 1.0 / 255.0;
    else if (decoded.depth() == CV_16U)
        scale = 1.0 / 65535.0;
    else
        throw InputError("PNG " + path.string() + " has an unsupported sample depth, expected 8 " +
                         "or 16 bits");

    const int channels = decoded.channels();
    if (channels < 1 || channels > 4)
        throw InputError("PNG " + path.string() + " has " + std::to_string(channels) +
                         " channels, expected 1 to 4");
    Image image(decoded.cols, decoded.rows);
    // OpenCV decodes to grey, grey+alpha, BGR or BGRA; alpha is dropped.
    const bool colour = channels >= 3;
    for (int y = 0; y < image.height; ++y) {
        float* dst = image.pixel(0, y);
        for (int x = 0; x < image.width; ++x, dst += 3) {
            auto sample = [&](int c) {
                return decoded.depth() == CV_8U
                           ? double(decoded.ptr<std::uint8_t>(y)[x * channels + c])
                           : double(decoded.ptr<std::uint16_t>(y)[x * channels + c]);
            };
            if (colour) {
                dst[0] = float(sample(2) * scale);
                dst[1] = float(sample(1) * scale);
                dst[2] = float(sample(0) * scale);
            } else {
                dst[0] = dst[1] = dst[2] = float(sample(0) * scale);
            }
        }
    }
    return image;
}

bool hostIsLittleEndian() {
    const std::uint32_t probe = 1;
    unsigned char first = 0;
    std::memcpy(&first, &probe, 1);
    return first == 1;
}

void writePfm(const std::filesystem::path& path, const Image& image) {
    const std::string header =
        "PF\n" + std::to_string(image.width) + " " + std::to_string(image.height) + "\n-1.0\n";
    const bool swap = !hostIsLittleEndian();
    std::vector<char> out(header.begin(), header.end());
    out.reserve(header.size() + image.rgb.size() * 4);
    // PFM stores the bottom row first.
    for (int y = image.height - 1; y >= 0; --y) {
        const char* row = reinterpret_cast<const char*>(image.pixel(0, y));
        for (std::size_t i = 0; i < std::size_t(image.width) * 3; ++i) {
            char b[4];
            std::memcpy(b, row + i * 4, 4);
            if (swap) {
                std::swap(b[0], b[3]);
                std::swap(b[1], b[2]);
            }
            out.insert(out.end(), b, b + 4);
        }
    }
    writeBytes(path, out.data(), out.size());
}

Image readPfm(const std::filesystem::path& path) {
    const std::vector<char> bytes = readBytes(path);
    const std::string where = "PFM " + path.string() + ": ";
    std::size_t pos = 0;
    auto skipSpace = [&] {
        while (pos < bytes.size() && std::isspace(static_cast<unsigned char>(bytes[pos])))
            ++pos;
    };
    auto token = [&](const char* what) {
        skipSpace();
        std::size_t start = pos;
        while (pos < bytes.size() && !std::isspace(static_cast<unsigned char>(bytes[pos])))
            ++pos;
        if (start == pos)
            throw InputError(where + "header ends before the " + std::string(what));
        return std::string(bytes.data() + start, pos - start);
    };

    const std::string magic = token("magic");
    int channels = 0;
    if (magic == "PF")
        channels = 3;
    else if (magic == "Pf")
        channels = 1;
    else
        throw InputError(where + "starts with '" + magic.substr(0, 8) +
                         "', expected 'PF' (colour) or 'Pf' (grey)");

    auto parseSize = [&](const char* what) {
        const std::string text = token(what);
        std::size_t used = 0;
        long value = 0;
        try {
            value = std::stol(text, &used);
        } catch (const std::exception&) {
            used = 0;
        }
        if (used != text.size() || value <= 0 || value > (1L << 20))
            throw InputError(where + std::string(what) + " '" + text +
                             "' is not a positive image size");
        return int(value);
    };
    const int width = parseSize("width");
    const int height = parseSize("height");

    const std::string scaleText = token("scale");
    double scale = 0;
    {
        std::istringstream in(scaleText);
        in.imbue(std::locale::classic());
        in >> scale;
        if (!in || !in.eof() || scale == 0 || !std::isfinite(scale))
            throw InputError(where + "scale '" + scaleText +
                             "' is not a non-zero number (its sign gives the byte order)");
    }
    // Exactly one whitespace byte separates the header from the data; the data may start with
    // bytes that look like whitespace, so nothing more may be skipped.
    if (pos >= bytes.size())
        throw InputError(where + "truncated after the header, expected pixel data");
    ++pos;

    const std::size_t count = std::size_t(width) * std::size_t(height) * std::size_t(channels);
    if (bytes.size() - pos < count * 4)
        throw InputError(where + "truncated: " + sizeText(width, height) + " " +
                         (channels == 3 ? "colour" : "grey") + " needs " +
                         std::to_string(count * 4) + " data bytes, found " +
                         std::to_string(bytes.size() - pos));

    const bool fileLittle = scale < 0;
    const bool swap = fileLittle != hostIsLittleEndian();
    Image image(width, height);
    const char* data = bytes.data() + pos;
    for (int row = 0; row < height; ++row) {
        float* dst = image.pixel(0, height - 1 - row);
        for (int x = 0; x < width; ++x) {
            for (int c = 0; c < channels; ++c) {
                char b[4];
                std::memcpy(b, data, 4);
                data += 4;
                if (swap) {
                    std::swap(b[0], b[3]);
                    std::swap(b[1], b[2]);
                }
                float v = 0;
                std::memcpy(&v, b, 4);
                dst[x * 3 + c] = v;
            }
            if (channels == 1)
                dst[x * 3 + 1] = dst[x * 3 + 2] = dst[x * 3];
        }
    }
    return image;
}

} // namespace

void writeImage(const std::filesystem::path& path, const Image& image) {
    const ImageFormat format = formatOf(path);
    checkShape(path, image);
    if (format == ImageFormat::Png)
        writePng(path, image);
    else
        writePfm(path, image);
}

Image readImage(const std::filesystem::path& path) {
    return formatOf(path) == ImageFormat::Png ? readPng(path) : readPfm(path);
}

} // namespace keylight
