#include "compare/image_diff.h"

#include "common/error.h"

#include <cmath>
#include <cstdint>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace keylight {
namespace {

std::string sizeText(const Image& image) {
    return std::to_string(image.width) + "x" + std::to_string(image.height);
}

void checkWellFormed(const Image& image, const char* which) {
    if (image.width <= 0 || image.height <= 0)
        throw InputError(std::string("cannot compare images: image ") + which + " is empty (" +
                         sizeText(image) + ")");
    if (image.rgb.size() != std::size_t(image.width) * std::size_t(image.height) * 3)
        throw InputError(std::string("cannot compare images: image ") + which + " (" +
                         sizeText(image) + ") holds " + std::to_string(image.rgb.size()) +
                         " floats, expected width*height*3 RGB floats");
}

void checkComparable(const Image& a, const Image& b) {
    checkWellFormed(a, "a");
    checkWellFormed(b, "b");
    if (a.width != b.width || a.height != b.height)
        throw InputError("cannot compare images of different sizes: a is " + sizeText(a) +
                         ", b is " + sizeText(b));
}

/// A CV_32FC3 header over the image's floats (RGB order; only per-channel maths is done on it).
cv::Mat view(const Image& image) {
    return cv::Mat(image.height, image.width, CV_32FC3, const_cast<float*>(image.rgb.data()));
}

/// Per-pixel max over channels of |a - b|, CV_32FC1; NaN if any channel is NaN (cv::reduce would
/// drop it, and a NaN pixel must count as bad).
cv::Mat maxChannelAbsDiff(const Image& a, const Image& b) {
    cv::Mat out(a.height, a.width, CV_32FC1);
    for (int y = 0; y < a.height; ++y) {
        const float* pa = a.pixel(0, y);
        const float* pb = b.pixel(0, y);
        auto* dst = out.ptr<float>(y);
        for (int x = 0; x < a.width; ++x, pa += 3, pb += 3) {
            float m = 0.0f;
            for (int c = 0; c < 3; ++c) {
                const float d = std::abs(pa[c] - pb[c]);
                m = (d > m || std::isnan(d)) && !std::isnan(m) ? d : m;
            }
            dst[x] = m;
        }
    }
    return out;
}

/// Rec. 709 luminance of the image clamped to [0, 1], CV_64FC1: SSIM and the signed map are about
/// what a viewer sees, and double keeps the SSIM variances (E[x^2] - E[x]^2) from cancelling.
cv::Mat luminance(const Image& image) {
    cv::Mat y(image.height, image.width, CV_64FC1);
    for (int row = 0; row < image.height; ++row) {
        const float* src = image.pixel(0, row);
        auto* dst = y.ptr<double>(row);
        for (int x = 0; x < image.width; ++x, src += 3) {
            auto c = [](float v) { return v > 0.0f ? (v < 1.0f ? double(v) : 1.0) : 0.0; };
            dst[x] = 0.2126 * c(src[0]) + 0.7152 * c(src[1]) + 0.0722 * c(src[2]);
        }
    }
    return y;
}

cv::Mat gaussian(const cv::Mat& m) {
    cv::Mat out;
    cv::GaussianBlur(m, out, cv::Size(11, 11), 1.5, 1.5, cv::BORDER_REFLECT_101);
    return out;
}

double ssim(const Image& a, const Image& b) {
    constexpr double c1 = 0.01 * 0.01;
    constexpr double c2 = 0.03 * 0.03;
    const cv::Mat ya = luminance(a);
    const cv::Mat yb = luminance(b);
    const cv::Mat muA = gaussian(ya);
    const cv::Mat muB = gaussian(yb);
    const cv::Mat muAA = muA.mul(muA);
    const cv::Mat muBB = muB.mul(muB);
    const cv::Mat muAB = muA.mul(muB);
    const cv::Mat varA = gaussian(ya.mul(ya)) - muAA;
    const cv::Mat varB = gaussian(yb.mul(yb)) - muBB;
    const cv::Mat covAB = gaussian(ya.mul(yb)) - muAB;
    cv::Mat numerator = (2 * muAB + c1).mul(2 * covAB + c2);
    cv::Mat denominator = (muAA + muBB + c1).mul(varA + varB + c2);
    cv::Mat map;
    cv::divide(numerator, denominator, map);
    return cv::mean(map)[0];
}

void writePng(const std::filesystem::path& path, const cv::Mat& bgr) {
    std::vector<std::uint8_t> encoded;
    bool ok = false;
    try {
        ok = cv::imencode(".png", bgr, encoded);
    } catch (const cv::Exception& e) {
        throw InputError("cannot encode difference map " + path.string() + ": " + e.what());
    }
    if (!ok)
        throw InputError("cannot encode difference map " + path.string());
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    if (!out)
        throw InputError("cannot open " + path.string() + " for writing the difference map");
    out.write(reinterpret_cast<const char*>(encoded.data()), std::streamsize(encoded.size()));
    out.close();
    if (!out)
        throw InputError("failed writing difference map " + path.string());
}

} // namespace

DiffMetrics compareImages(const Image& a, const Image& b, double threshold) {
    checkComparable(a, b);
    DiffMetrics m;
    m.width = a.width;
    m.height = a.height;
    m.threshold = threshold;

    cv::Mat diff;
    cv::absdiff(view(a), view(b), diff);
    const double samples = double(a.rgb.size());
    // cv::sum and cv::norm accumulate float data in double.
    const cv::Scalar sums = cv::sum(diff);
    m.meanAbs = (sums[0] + sums[1] + sums[2]) / samples;
    const double mse = cv::norm(diff, cv::NORM_L2SQR) / samples;
    m.rmse = std::sqrt(mse);
    // NORM_INF skips NaN silently; a NaN or inf in either image must fail any tolerance instead.
    m.maxAbs = cv::checkRange(diff) ? cv::norm(diff, cv::NORM_INF)
                                    : std::numeric_limits<double>::quiet_NaN();
    if (std::isnan(m.maxAbs))
        m.meanAbs = m.rmse = std::numeric_limits<double>::quiet_NaN();
    m.psnr = mse == 0 ? std::numeric_limits<double>::infinity() : -10.0 * std::log10(mse);
    if (std::isnan(m.maxAbs))
        m.psnr = std::numeric_limits<double>::quiet_NaN();
    m.ssim = ssim(a, b);

    // Counted as "not within threshold" so that NaN pixels count as bad.
    const cv::Mat perPixel = maxChannelAbsDiff(a, b);
    const int within = cv::countNonZero(perPixel <= threshold);
    m.overThreshold = double(perPixel.total() - std::size_t(within)) / double(perPixel.total());
    return m;
}

std::string metricsToJson(const DiffMetrics& metrics) {
    const bool psnrIsInf = std::isinf(metrics.psnr) && metrics.psnr > 0;
    nlohmann::ordered_json j;
    j["width"] = metrics.width;
    j["height"] = metrics.height;
    j["max_abs"] = metrics.maxAbs;
    j["mean_abs"] = metrics.meanAbs;
    j["rmse"] = metrics.rmse;
    // JSON has no infinity; 999 dB sorts above any real PSNR, and the flag says it is not one.
    j["psnr"] = psnrIsInf ? 999.0 : metrics.psnr;
    j["psnr_is_inf"] = psnrIsInf;
    j["ssim"] = metrics.ssim;
    j["threshold"] = metrics.threshold;
    j["over_threshold"] = metrics.overThreshold;
    return j.dump(2);
}

void writeAbsDiffMap(const std::filesystem::path& path, const Image& a, const Image& b,
                     double amplify) {
    checkComparable(a, b);
    cv::Mat grey;
    // convertTo saturates, which does the clamp to [0, 1] (NaN becomes 0).
    maxChannelAbsDiff(a, b).convertTo(grey, CV_8U, 255.0 * amplify);
    cv::Mat bgr;
    cv::applyColorMap(grey, bgr, cv::COLORMAP_INFERNO);
    writePng(path, bgr);
}

void writeSignedDiffMap(const std::filesystem::path& path, const Image& a, const Image& b,
                        double amplify) {
    checkComparable(a, b);
    const cv::Mat ya = luminance(a);
    const cv::Mat yb = luminance(b);
    cv::Mat bgr(a.height, a.width, CV_8UC3);
    for (int y = 0; y < a.height; ++y) {
        const auto* la = ya.ptr<double>(y);
        const auto* lb = yb.ptr<double>(y);
        auto* dst = bgr.ptr<cv::Vec3b>(y);
        for (int x = 0; x < a.width; ++x) {
            const double d = (lb[x] - la[x]) * amplify;
            const double t = std::min(std::abs(d), 1.0);
            const double grey = 0.5 * la[x];
            // Green where b is darker, magenta where b is lighter (BGR order).
            const cv::Vec3d target = d < 0 ? cv::Vec3d(0, 1, 0) : cv::Vec3d(1, 0, 1);
            for (int c = 0; c < 3; ++c)
                dst[x][c] =
                    cv::saturate_cast<std::uint8_t>(255.0 * ((1.0 - t) * grey + t * target[c]));
        }
    }
    writePng(path, bgr);
}

} // namespace keylight
