#include "common/error.h"
#include "common/image.h"
#include "tests/support/test_support.h"

#include <catch2/catch.hpp>
#include <csignal>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <sys/resource.h>

using keylight::Image;
using keylight::InputError;

namespace {

/// Non-square, every row distinct, so a flipped or transposed file cannot pass.
Image testPattern(int w, int h) {
    Image image(w, h);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            float* p = image.pixel(x, y);
            p[0] = float(x) / float(w - 1);
            p[1] = float(y) / float(h - 1);
            p[2] = float((x * 7 + y * 13) % 11) / 10.0f;
        }
    return image;
}

std::string fileBytes(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

void writeBytes(const std::filesystem::path& path, const std::string& bytes) {
    std::ofstream out(path, std::ios::binary);
    out.write(bytes.data(), std::streamsize(bytes.size()));
}

std::string floatBytes(float v, bool bigEndian) {
    char b[4];
    std::memcpy(b, &v, 4);
    std::uint32_t probe = 1;
    const bool hostLittle = *reinterpret_cast<unsigned char*>(&probe) == 1;
    if (bigEndian == hostLittle) {
        std::swap(b[0], b[3]);
        std::swap(b[1], b[2]);
    }
    return std::string(b, 4);
}

bool messageHas(const InputError& e, const std::string& part) {
    return std::string(e.what()).find(part) != std::string::npos;
}

} // namespace

TEST_CASE("PFM round trip is bit-exact and keeps the top row on top", "[image_io]") {
    const auto dir = keylight::test::scratchDir("compare_image_io_pfm");
    Image image = testPattern(5, 3);
    // Values 8 bits would lose, and ones outside [0, 1].
    image.pixel(1, 0)[0] = 1.0f / 3.0f;
    image.pixel(2, 1)[1] = -2.5e-7f;
    image.pixel(4, 2)[2] = 1234.5678f;
    image.pixel(0, 2)[0] = std::numeric_limits<float>::denorm_min();
    const auto path = dir / "pattern.pfm";
    keylight::writeImage(path, image);

    const Image back = keylight::readImage(path);
    REQUIRE(back.width == 5);
    REQUIRE(back.height == 3);
    REQUIRE(back.rgb.size() == image.rgb.size());
    CHECK(std::memcmp(back.rgb.data(), image.rgb.data(), image.rgb.size() * 4) == 0);

    // The file itself: little-endian (negative scale), bottom row first as the format says.
    const std::string bytes = fileBytes(path);
    const std::string header = "PF\n5 3\n-1.0\n";
    REQUIRE(bytes.size() == header.size() + 5 * 3 * 3 * 4);
    CHECK(bytes.substr(0, header.size()) == header);
    CHECK(bytes.substr(header.size(), 4) == floatBytes(image.pixel(0, 2)[0], false));
    CHECK(bytes.substr(header.size() + 2 * 5 * 12, 4) == floatBytes(image.pixel(0, 0)[0], false));
}

TEST_CASE("PFM reads big-endian colour and grey files", "[image_io]") {
    const auto dir = keylight::test::scratchDir("compare_image_io_pfm_variants");
    SECTION("big-endian PF") {
        // 2x2, bottom row first: bottom = (0.25,...), top = (0.75,...).
        std::string data = "PF\n2 2\n1.0\n";
        const float rows[2][2][3] = {{{0.25f, 0.5f, 1.5f}, {2, 3, 4}}, {{0.75f, 5, 6}, {7, 8, 9}}};
        for (const auto& row : rows)
            for (const auto& px : row)
                for (float v : px)
                    data += floatBytes(v, true);
        writeBytes(dir / "be.pfm", data);
        const Image image = keylight::readImage(dir / "be.pfm");
        REQUIRE(image.width == 2);
        REQUIRE(image.height == 2);
        CHECK(image.pixel(0, 0)[0] == 0.75f);
        CHECK(image.pixel(0, 1)[0] == 0.25f);
        CHECK(image.pixel(0, 1)[2] == 1.5f);
        CHECK(image.pixel(1, 0)[2] == 9.0f);
    }
    SECTION("little-endian grey Pf") {
        std::string data = "Pf\n3 1\n-1.0\n";
        for (float v : {0.1f, 0.2f, 0.3f})
            data += floatBytes(v, false);
        writeBytes(dir / "grey.pfm", data);
        const Image image = keylight::readImage(dir / "grey.pfm");
        REQUIRE(image.width == 3);
        REQUIRE(image.height == 1);
        for (int c = 0; c < 3; ++c) {
            CHECK(image.pixel(0, 0)[c] == 0.1f);
            CHECK(image.pixel(2, 0)[c] == 0.3f);
        }
    }
}

TEST_CASE("PNG round trip is within half a step and stores RGB top row first", "[image_io]") {
    const auto dir = keylight::test::scratchDir("compare_image_io_png");
    Image image = testPattern(7, 4);
    image.pixel(3, 2)[0] = 2.0f;  // clamps to 1
    image.pixel(3, 2)[1] = -1.0f; // clamps to 0
    image.pixel(0, 0)[0] = 1.0f;  // top-left pure red, to see the channel order in the file
    image.pixel(0, 0)[1] = 0.0f;
    image.pixel(0, 0)[2] = 0.0f;
    const auto path = dir / "pattern.png";
    keylight::writeImage(path, image);

    const Image back = keylight::readImage(path);
    REQUIRE(back.width == 7);
    REQUIRE(back.height == 4);
    for (int y = 0; y < 4; ++y)
        for (int x = 0; x < 7; ++x)
            for (int c = 0; c < 3; ++c) {
                const float expected = std::min(std::max(image.pixel(x, y)[c], 0.0f), 1.0f);
                INFO("x " << x << " y " << y << " c " << c);
                CHECK(std::abs(back.pixel(x, y)[c] - expected) <= 0.5f / 255.0f + 1e-7f);
            }

    const cv::Mat raw = cv::imread(path.string(), cv::IMREAD_UNCHANGED);
    REQUIRE(raw.type() == CV_8UC3);
    CHECK(raw.cols == 7);
    CHECK(raw.rows == 4);
    CHECK(raw.at<cv::Vec3b>(0, 0) == cv::Vec3b(0, 0, 255)); // BGR in OpenCV's view
}

TEST_CASE("PNG reads 16-bit and grey files to [0, 1] RGB", "[image_io]") {
    const auto dir = keylight::test::scratchDir("compare_image_io_png_variants");
    SECTION("16-bit grey") {
        cv::Mat grey(2, 3, CV_16UC1, cv::Scalar(0));
        grey.at<std::uint16_t>(0, 2) = 65535;
        grey.at<std::uint16_t>(1, 0) = 1000;
        REQUIRE(cv::imwrite((dir / "g16.png").string(), grey));
        const Image image = keylight::readImage(dir / "g16.png");
        REQUIRE(image.width == 3);
        REQUIRE(image.height == 2);
        for (int c = 0; c < 3; ++c) {
            CHECK(image.pixel(2, 0)[c] == 1.0f);
            CHECK(image.pixel(0, 1)[c] == Approx(1000.0 / 65535.0).epsilon(1e-6));
            CHECK(image.pixel(0, 0)[c] == 0.0f);
        }
    }
    SECTION("16-bit colour") {
        cv::Mat bgr(1, 1, CV_16UC3, cv::Scalar(65535, 0, 32768));
        REQUIRE(cv::imwrite((dir / "c16.png").string(), bgr));
        const Image image = keylight::readImage(dir / "c16.png");
        CHECK(image.pixel(0, 0)[0] == Approx(32768.0 / 65535.0).epsilon(1e-6));
        CHECK(image.pixel(0, 0)[1] == 0.0f);
        CHECK(image.pixel(0, 0)[2] == 1.0f);
    }
    SECTION("8-bit grey") {
        cv::Mat grey(1, 2, CV_8UC1, cv::Scalar(51));
        REQUIRE(cv::imwrite((dir / "g8.png").string(), grey));
        const Image image = keylight::readImage(dir / "g8.png");
        CHECK(image.pixel(1, 0)[2] == Approx(0.2).epsilon(1e-6));
    }
}

TEST_CASE("image files: bad paths and formats are input errors naming the path", "[image_io]") {
    const auto dir = keylight::test::scratchDir("compare_image_io_errors");
    const Image image = testPattern(3, 2);

    SECTION("unknown extension") {
        try {
            keylight::writeImage(dir / "out.jpg", image);
            FAIL("expected InputError");
        } catch (const InputError& e) {
            CHECK(messageHas(e, "out.jpg"));
            CHECK(messageHas(e, ".png or .pfm"));
        }
        CHECK_THROWS_AS(keylight::readImage(dir / "in.exr"), InputError);
    }
    SECTION("missing file") {
        for (const char* name : {"missing.png", "missing.pfm"}) {
            try {
                keylight::readImage(dir / name);
                FAIL("expected InputError");
            } catch (const InputError& e) {
                CHECK(messageHas(e, name));
            }
        }
    }
    SECTION("unwritable path") {
        CHECK_THROWS_AS(keylight::writeImage(dir / "no_such_dir" / "a.png", image), InputError);
        CHECK_THROWS_AS(keylight::writeImage(dir / "no_such_dir" / "a.pfm", image), InputError);
    }
    SECTION("truncated PFM") {
        keylight::writeImage(dir / "full.pfm", image);
        std::string bytes = fileBytes(dir / "full.pfm");
        writeBytes(dir / "cut.pfm", bytes.substr(0, bytes.size() - 5));
        try {
            keylight::readImage(dir / "cut.pfm");
            FAIL("expected InputError");
        } catch (const InputError& e) {
            CHECK(messageHas(e, "cut.pfm"));
            CHECK(messageHas(e, "truncated"));
        }
        // Every shorter prefix, header included, is an error and never a read past the end.
        for (std::size_t n = 0; n < bytes.size(); ++n) {
            writeBytes(dir / "prefix.pfm", bytes.substr(0, n));
            INFO("prefix of " << n << " bytes");
            CHECK_THROWS_AS(keylight::readImage(dir / "prefix.pfm"), InputError);
        }
        // A header promising far more than the file holds fails before allocating it.
        writeBytes(dir / "huge.pfm", "PF\n1048576 1048576\n-1.0\n0000");
        CHECK_THROWS_AS(keylight::readImage(dir / "huge.pfm"), InputError);
    }
    SECTION("not the format the name says") {
        writeBytes(dir / "text.png", "hello");
        CHECK_THROWS_AS(keylight::readImage(dir / "text.png"), InputError);
        writeBytes(dir / "text.pfm", "P6\n1 1\n255\nabc");
        CHECK_THROWS_AS(keylight::readImage(dir / "text.pfm"), InputError);
    }
    SECTION("writing overwrites") {
        keylight::writeImage(dir / "twice.pfm", testPattern(4, 4));
        keylight::writeImage(dir / "twice.pfm", image);
        CHECK(keylight::readImage(dir / "twice.pfm").width == 3);
    }
}

// A write that fails part way (here: the file size limit, RLIMIT_FSIZE, below the image's size)
// leaves the file it would replace byte for byte as it was and no temporary file beside it.
TEST_CASE("image files: a failed write leaves the old file intact", "[image_io]") {
    const auto dir = keylight::test::scratchDir("compare_image_io_atomic");
    for (const char* name : {"old.pfm", "old.png"}) {
        INFO(name);
        const auto path = dir / name;
        keylight::writeImage(path, testPattern(3, 2));
        const std::string before = fileBytes(path);
        REQUIRE(before.size() < 4096);
        // A 256x256 pattern is far over the limit in either format.
        const Image big = testPattern(256, 256);
        struct rlimit saved {};
        REQUIRE(::getrlimit(RLIMIT_FSIZE, &saved) == 0);
        const auto previousHandler = std::signal(SIGXFSZ, SIG_IGN); // EFBIG instead of a signal
        struct rlimit limited = saved;
        limited.rlim_cur = 4096;
        REQUIRE(::setrlimit(RLIMIT_FSIZE, &limited) == 0);
        bool threw = false;
        std::string message;
        try {
            keylight::writeImage(path, big);
        } catch (const InputError& e) {
            threw = true;
            message = e.what();
        }
        ::setrlimit(RLIMIT_FSIZE, &saved);
        std::signal(SIGXFSZ, previousHandler);
        CHECK(threw);
        CHECK(message.find(name) != std::string::npos);
        CHECK(fileBytes(path) == before);
        std::size_t entries = 0;
        for (const auto& entry : std::filesystem::directory_iterator(dir)) {
            INFO("left in the directory: " << entry.path());
            CHECK((entry.path().filename() == "old.pfm" || entry.path().filename() == "old.png"));
            ++entries;
        }
        CHECK(entries <= 2);
        // Without the limit the same write replaces the file.
        keylight::writeImage(path, big);
        CHECK(keylight::readImage(path).width == 256);
    }
}
