#include "common/error.h"
#include "compare/image_diff.h"
#include "tests/support/test_support.h"

#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <random>
#include <string>
#include <vector>

using keylight::compareImages;
using keylight::Image;

namespace {

Image constant(int w, int h, float v) {
    Image image(w, h);
    std::fill(image.rgb.begin(), image.rgb.end(), v);
    return image;
}

/// Smooth ramps with a few edges: structure at several scales for SSIM.
Image scene(int w, int h) {
    Image image(w, h);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            float* p = image.pixel(x, y);
            const bool box = x > w / 4 && x < w / 2 && y > h / 3;
            p[0] = 0.2f + 0.6f * float(x) / float(w) + (box ? 0.15f : 0.0f);
            p[1] = 0.5f + 0.4f * std::sin(0.7f * float(x) + 0.3f * float(y));
            p[2] = box ? 0.9f : 0.1f + 0.01f * float(y);
        }
    return image;
}

Image noisy(const Image& image, float amplitude, unsigned seed) {
    Image out = image;
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> noise(-amplitude, amplitude);
    for (float& v : out.rgb)
        v += noise(rng);
    return out;
}

// --- An independent SSIM: naive loops in double, the textbook form of Wang et al. 2004 with the
// --- same window, constants, luminance and border (reflect-101, OpenCV's default).

int reflect101(int i, int n) {
    if (n == 1)
        return 0;
    while (i < 0 || i >= n)
        i = i < 0 ? -i : 2 * (n - 1) - i;
    return i;
}

std::vector<double> naiveLuminance(const Image& image) {
    std::vector<double> y(std::size_t(image.width) * std::size_t(image.height));
    for (std::size_t i = 0; i < y.size(); ++i) {
        auto c = [&](int ch) {
            return std::min(1.0, std::max(0.0, double(image.rgb[i * 3 + ch])));
        };
        y[i] = 0.2126 * c(0) + 0.7152 * c(1) + 0.0722 * c(2);
    }
    return y;
}

double naiveSsim(const Image& a, const Image& b) {
    const int w = a.width, h = a.height, r = 5;
    double window[11][11];
    double total = 0;
    for (int j = -r; j <= r; ++j)
        for (int i = -r; i <= r; ++i)
            total += window[j + r][i + r] = std::exp(-(i * i + j * j) / (2.0 * 1.5 * 1.5));
    for (auto& row : window)
        for (double& v : row)
            v /= total;
    const std::vector<double> ya = naiveLuminance(a), yb = naiveLuminance(b);
    const double c1 = 0.01 * 0.01, c2 = 0.03 * 0.03;
    double sum = 0;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            auto at = [&](const std::vector<double>& img, int i, int j) {
                return img[std::size_t(reflect101(y + j, h)) * std::size_t(w) +
                           std::size_t(reflect101(x + i, w))];
            };
            double muA = 0, muB = 0;
            for (int j = -r; j <= r; ++j)
                for (int i = -r; i <= r; ++i) {
                    muA += window[j + r][i + r] * at(ya, i, j);
                    muB += window[j + r][i + r] * at(yb, i, j);
                }
            double varA = 0, varB = 0, cov = 0;
            for (int j = -r; j <= r; ++j)
                for (int i = -r; i <= r; ++i) {
                    const double da = at(ya, i, j) - muA, db = at(yb, i, j) - muB;
                    varA += window[j + r][i + r] * da * da;
                    varB += window[j + r][i + r] * db * db;
                    cov += window[j + r][i + r] * da * db;
                }
            sum += ((2 * muA * muB + c1) * (2 * cov + c2)) /
                   ((muA * muA + muB * muB + c1) * (varA + varB + c2));
        }
    return sum / (double(w) * double(h));
}

} // namespace

TEST_CASE("identical images: zero error, infinite PSNR, SSIM 1", "[image_diff]") {
    const Image a = scene(23, 17);
    const auto m = compareImages(a, a);
    CHECK(m.width == 23);
    CHECK(m.height == 17);
    CHECK(m.maxAbs == 0.0);
    CHECK(m.meanAbs == 0.0);
    CHECK(m.rmse == 0.0);
    CHECK(std::isinf(m.psnr));
    CHECK(m.psnr > 0);
    CHECK(m.ssim == Approx(1.0).margin(1e-12));
    CHECK(m.overThreshold == 0.0);

    const auto j = nlohmann::json::parse(keylight::metricsToJson(m));
    CHECK(j.at("psnr").get<double>() == 999.0);
    CHECK(j.at("psnr_is_inf").get<bool>());
    CHECK(j.at("max_abs").get<double>() == 0.0);
    CHECK(j.at("width").get<int>() == 23);
}

TEST_CASE("a constant offset gives exact metrics", "[image_diff]") {
    // 0.375 - 0.25 = 0.125 is exact in float, so every metric is known in closed form.
    const Image a = constant(9, 5, 0.25f);
    const Image b = constant(9, 5, 0.375f);
    const auto m = compareImages(a, b);
    CHECK(m.maxAbs == 0.125);
    CHECK(m.meanAbs == 0.125);
    CHECK(m.rmse == 0.125);
    CHECK(m.psnr == Approx(20.0 * std::log10(8.0)).epsilon(1e-12));
    CHECK(m.overThreshold == 1.0);
    const auto j = nlohmann::json::parse(keylight::metricsToJson(m));
    CHECK_FALSE(j.at("psnr_is_inf").get<bool>());
    CHECK(j.at("psnr").get<double>() == Approx(m.psnr));

    SECTION("offset in one channel only") {
        Image c = a;
        for (std::size_t i = 0; i < c.rgb.size(); i += 3)
            c.rgb[i + 1] = 0.75f;
        const auto mc = compareImages(a, c);
        CHECK(mc.maxAbs == 0.5);
        CHECK(mc.meanAbs == Approx(0.5 / 3.0).epsilon(1e-12));
        CHECK(mc.rmse == Approx(std::sqrt(0.25 / 3.0)).epsilon(1e-12));
        CHECK(mc.psnr == Approx(-10.0 * std::log10(0.25 / 3.0)).epsilon(1e-12));
    }
}

TEST_CASE("SSIM: below 1 for noise, 1 for itself, symmetric", "[image_diff]") {
    const Image a = scene(31, 20);
    const Image b = noisy(a, 0.1f, 1);
    const double ab = compareImages(a, b).ssim;
    const double ba = compareImages(b, a).ssim;
    CHECK(ab < 0.99);
    CHECK(ab > 0.0);
    CHECK(ab == Approx(ba).epsilon(1e-12));
    CHECK(compareImages(b, b).ssim == Approx(1.0).margin(1e-12));
    // More noise, less similar.
    CHECK(compareImages(a, noisy(a, 0.3f, 2)).ssim < ab);
}

TEST_CASE("SSIM matches a naive double-precision implementation", "[image_diff]") {
    const Image a = scene(29, 19);
    SECTION("noisy copy") {
        const Image b = noisy(a, 0.05f, 7);
        CHECK(compareImages(a, b).ssim == Approx(naiveSsim(a, b)).margin(1e-4));
    }
    SECTION("shifted, darkened copy with values outside [0, 1]") {
        Image b(a.width, a.height);
        for (int y = 0; y < a.height; ++y)
            for (int x = 0; x < a.width; ++x)
                for (int c = 0; c < 3; ++c)
                    b.pixel(x, y)[c] =
                        0.8f * a.pixel((x + 2) % a.width, y)[c] + (c == 0 ? 0.5f : -0.05f);
        const double expected = naiveSsim(a, b);
        CHECK(expected < 0.9);
        CHECK(compareImages(a, b).ssim == Approx(expected).margin(1e-4));
    }
    SECTION("an image smaller than the window") {
        const Image s = scene(6, 4);
        const Image t = noisy(s, 0.1f, 3);
        CHECK(compareImages(s, t).ssim == Approx(naiveSsim(s, t)).margin(1e-4));
    }
}

TEST_CASE("size mismatch is an input error naming both sizes", "[image_diff]") {
    try {
        compareImages(Image(4, 3), Image(3, 4));
        FAIL("expected InputError");
    } catch (const keylight::InputError& e) {
        const std::string what = e.what();
        CHECK(what.find("4x3") != std::string::npos);
        CHECK(what.find("3x4") != std::string::npos);
    }
    const auto dir = keylight::test::scratchDir("compare_image_diff_mismatch");
    CHECK_THROWS_AS(keylight::writeAbsDiffMap(dir / "d.png", Image(2, 2), Image(3, 2), 1),
                    keylight::InputError);
    CHECK_THROWS_AS(keylight::writeSignedDiffMap(dir / "d.png", Image(2, 2), Image(2, 3), 1),
                    keylight::InputError);
    CHECK_THROWS_AS(compareImages(Image(), Image()), keylight::InputError);
}

TEST_CASE("overThreshold counts pixels by their largest channel error", "[image_diff]") {
    const Image a = constant(10, 10, 0.5f);
    Image b = a;
    // 7 pixels clearly over in one channel; 3 pixels under the threshold in all channels.
    for (int i = 0; i < 7; ++i)
        b.pixel(i, i)[i % 3] += 0.1f;
    for (int i = 0; i < 3; ++i)
        b.pixel(9 - i, i)[0] += 0.001f;
    auto m = compareImages(a, b, 0.01);
    CHECK(m.threshold == 0.01);
    CHECK(m.overThreshold == Approx(0.07).epsilon(1e-12));
    m = compareImages(a, b, 0.0005);
    CHECK(m.overThreshold == Approx(0.10).epsilon(1e-12));
    // Strictly greater: a threshold equal to the largest error counts nothing.
    m = compareImages(a, b, m.maxAbs);
    CHECK(m.overThreshold == 0.0);
}

TEST_CASE("non-finite pixels fail every tolerance", "[image_diff]") {
    const Image a = constant(4, 4, 0.5f);
    Image b = a;
    b.pixel(1, 2)[1] = std::numeric_limits<float>::quiet_NaN();
    const auto m = compareImages(a, b);
    CHECK_FALSE(m.maxAbs <= 1.0);
    CHECK_FALSE(m.psnr >= 0.0);
    CHECK(m.overThreshold == Approx(1.0 / 16.0));
}

TEST_CASE("difference maps are PNGs of the image size with the documented colours",
          "[image_diff]") {
    const auto dir = keylight::test::scratchDir("compare_image_diff_maps");
    const Image a = constant(12, 7, 0.5f);
    Image b = a;
    for (int c = 0; c < 3; ++c) {
        b.pixel(2, 3)[c] = 0.1f; // darker
        b.pixel(9, 1)[c] = 0.9f; // lighter
    }

    keylight::writeAbsDiffMap(dir / "abs.png", a, b, 10.0);
    const cv::Mat abs = cv::imread((dir / "abs.png").string(), cv::IMREAD_UNCHANGED);
    REQUIRE(abs.type() == CV_8UC3);
    CHECK(abs.cols == 12);
    CHECK(abs.rows == 7);
    // Inferno runs from black (no error) to pale yellow (clamped error).
    CHECK(cv::norm(abs.at<cv::Vec3b>(0, 0)) < 20);
    CHECK(cv::norm(abs.at<cv::Vec3b>(3, 2)) > 300);

    keylight::writeSignedDiffMap(dir / "signed.png", a, b, 10.0);
    const cv::Mat sig = cv::imread((dir / "signed.png").string(), cv::IMREAD_UNCHANGED);
    REQUIRE(sig.type() == CV_8UC3);
    CHECK(sig.cols == 12);
    CHECK(sig.rows == 7);
    const cv::Vec3b same = sig.at<cv::Vec3b>(0, 0), darker = sig.at<cv::Vec3b>(3, 2),
                    lighter = sig.at<cv::Vec3b>(1, 9);
    // Unchanged: grey at half of a's luminance (0.5 -> 0.25 -> 64).
    CHECK(same == cv::Vec3b(64, 64, 64));
    CHECK(darker == cv::Vec3b(0, 255, 0));    // BGR green
    CHECK(lighter == cv::Vec3b(255, 0, 255)); // magenta
}
