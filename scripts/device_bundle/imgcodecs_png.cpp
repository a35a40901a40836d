// A PNG-only stand-in for OpenCV's libopencv_imgcodecs.so.406, built by scripts/device-bundle for
// the GPU bundle only. Debian's imgcodecs pulls in GDAL, GDCM, OpenEXR, HEIF and ~120 further
// libraries (about 150 MiB); keylight uses three of its functions and only for PNG. This library
// has the same soname and defines exactly those three on top of libpng, so the bundle's keylight
// runs unchanged. PNG is lossless: the pixels written and read are the ones OpenCV's codec gives
// (tests/bundle decodes the bundle's PNGs with the real OpenCV and compares them).
#include <algorithm>
#include <cctype>
#include <csetjmp>
#include <cstdio>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <png.h>
#include <string>
#include <vector>

namespace {

bool isPngExtension(std::string ext) {
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return char(std::tolower(c)); });
    return ext == ".png" || ext == "png";
}

void appendBytes(png_structp png, png_bytep data, png_size_t size) {
    auto* out = static_cast<std::vector<uchar>*>(png_get_io_ptr(png));
    out->insert(out->end(), data, data + size);
}

void noFlush(png_structp) {}

struct ReadCursor {
    const uchar* data;
    size_t size;
    size_t at;
};

void readBytes(png_structp png, png_bytep out, png_size_t size) {
    auto* c = static_cast<ReadCursor*>(png_get_io_ptr(png));
    if (c->size - c->at < size)
        png_error(png, "truncated PNG");
    std::copy(c->data + c->at, c->data + c->at + size, out);
    c->at += size;
}

void quietWarning(png_structp, png_const_charp) {}

// Grey, grey+alpha, BGR or BGRA, 8 or 16 bits, as OpenCV's PNG encoder takes them.
bool encodePng(const cv::Mat& image, std::vector<uchar>& out, int compression) {
    const int depth = image.depth(), channels = image.channels();
    CV_Assert(!image.empty());
    if (depth != CV_8U && depth != CV_16U)
        CV_Error(cv::Error::StsBadArg, "PNG stand-in (keylight device bundle): 8 or 16-bit "
                                       "images only");
    static const int colourType[] = {0, PNG_COLOR_TYPE_GRAY, PNG_COLOR_TYPE_GRAY_ALPHA,
                                     PNG_COLOR_TYPE_RGB, PNG_COLOR_TYPE_RGB_ALPHA};
    if (channels < 1 || channels > 4)
        CV_Error(cv::Error::StsBadArg, "PNG stand-in (keylight device bundle): 1 to 4 channels");
    std::vector<png_bytep> rows(size_t(image.rows));
    for (int y = 0; y < image.rows; ++y)
        rows[size_t(y)] = const_cast<png_bytep>(image.ptr<uchar>(y));
    out.clear();
    png_structp png =
        png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, quietWarning);
    png_infop info = png ? png_create_info_struct(png) : nullptr;
    if (!info) {
        png_destroy_write_struct(&png, nullptr);
        return false;
    }
    if (setjmp(png_jmpbuf(png))) {
        png_destroy_write_struct(&png, &info);
        out.clear();
        return false;
    }
    png_set_write_fn(png, &out, appendBytes, noFlush);
    png_set_compression_level(png, compression);
    png_set_IHDR(png, info, png_uint_32(image.cols), png_uint_32(image.rows),
                 depth == CV_16U ? 16 : 8, colourType[channels], PNG_INTERLACE_NONE,
                 PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_write_info(png, info);
    if (channels >= 3)
        png_set_bgr(png);
    if (depth == CV_16U)
        png_set_swap(png); // host little-endian, PNG big-endian
    png_write_image(png, rows.data());
    png_write_end(png, info);
    png_destroy_write_struct(&png, &info);
    return true;
}

int compressionOf(const std::vector<int>& params) {
    for (size_t i = 0; i + 1 < params.size(); i += 2)
        if (params[i] == cv::IMWRITE_PNG_COMPRESSION)
            return std::clamp(params[i + 1], 0, 9);
    return 1; // OpenCV's default for PNG
}

// IMREAD_UNCHANGED: grey, grey+alpha, BGR or BGRA at the file's 8 or 16 bits (palettes and
// low-bit grey expanded to 8 bits, tRNS to alpha).
cv::Mat decodePng(const uchar* data, size_t size) {
    if (size < 8 || png_sig_cmp(data, 0, 8) != 0)
        return cv::Mat();
    png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, quietWarning);
    png_infop info = png ? png_create_info_struct(png) : nullptr;
    if (!info) {
        png_destroy_read_struct(&png, nullptr, nullptr);
        return cv::Mat();
    }
    ReadCursor cursor{data, size, 0};
    cv::Mat* result = new cv::Mat(); // outlives a longjmp
    std::vector<png_bytep>* rows = new std::vector<png_bytep>();
    if (setjmp(png_jmpbuf(png))) {
        png_destroy_read_struct(&png, &info, nullptr);
        delete rows;
        delete result;
        return cv::Mat();
    }
    png_set_read_fn(png, &cursor, readBytes);
    png_read_info(png, info);
    const int colour = png_get_color_type(png, info);
    const int bits = png_get_bit_depth(png, info);
    if (colour == PNG_COLOR_TYPE_PALETTE)
        png_set_palette_to_rgb(png);
    if (colour == PNG_COLOR_TYPE_GRAY && bits < 8)
        png_set_expand_gray_1_2_4_to_8(png);
    if (png_get_valid(png, info, PNG_INFO_tRNS))
        png_set_tRNS_to_alpha(png);
    if (bits == 16)
        png_set_swap(png);
    png_set_bgr(png);
    png_set_interlace_handling(png);
    png_read_update_info(png, info);
    const int channels = png_get_channels(png, info);
    const int outBits = png_get_bit_depth(png, info);
    const int width = int(png_get_image_width(png, info)),
              height = int(png_get_image_height(png, info));
    result->create(height, width, CV_MAKETYPE(outBits == 16 ? CV_16U : CV_8U, channels));
    rows->resize(size_t(height));
    for (int y = 0; y < height; ++y)
        (*rows)[size_t(y)] = result->ptr<uchar>(y);
    png_read_image(png, rows->data());
    png_read_end(png, nullptr);
    png_destroy_read_struct(&png, &info, nullptr);
    cv::Mat out = *result;
    delete rows;
    delete result;
    return out;
}

} // namespace

namespace cv {

bool imencode(const String& ext, InputArray img, std::vector<uchar>& buf,
              const std::vector<int>& params) {
    if (!isPngExtension(ext))
        CV_Error(Error::StsError,
                 "PNG stand-in (keylight device bundle): no encoder for '" + ext + "', only .png");
    return encodePng(img.getMat(), buf, compressionOf(params));
}

bool imwrite(const String& filename, InputArray img, const std::vector<int>& params) {
    const auto dot = filename.rfind('.');
    if (dot == String::npos || !isPngExtension(filename.substr(dot)))
        CV_Error(Error::StsError, "PNG stand-in (keylight device bundle): cannot write '" +
                                      filename + "', only .png");
    std::vector<uchar> bytes;
    if (!encodePng(img.getMat(), bytes, compressionOf(params)))
        return false;
    std::FILE* f = std::fopen(filename.c_str(), "wb");
    if (!f)
        return false;
    const bool ok = std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size();
    return std::fclose(f) == 0 && ok;
}

Mat imdecode(InputArray buf, int flags) {
    if (flags != IMREAD_UNCHANGED)
        CV_Error(Error::StsError, "PNG stand-in (keylight device bundle): imdecode supports "
                                  "IMREAD_UNCHANGED only");
    const Mat bytes = buf.getMat();
    if (bytes.empty() || !bytes.isContinuous() || bytes.depth() != CV_8U)
        return Mat();
    return decodePng(bytes.ptr<uchar>(), bytes.total() * bytes.elemSize());
}

} // namespace cv
