#include "common/error.h"
#include "compare/golden.h"
#include "tests/support/test_support.h"

#include <catch2/catch.hpp>
#include <fstream>
#include <iterator>
#include <map>
#include <string>

using keylight::Image;

namespace {

Image pattern(int w, int h) {
    Image image(w, h);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < 3; ++c)
                image.pixel(x, y)[c] = float((x + 2 * y + c) % 9) / 8.0f;
    return image;
}

void writeText(const std::filesystem::path& path, const std::string& text) {
    std::ofstream(path) << text;
}

const char* kSidecar = R"({"name": "pattern", "params": {"mode": "GI"},
  "tolerance": {"min_psnr": 60, "max_abs": 0.05, "threshold": 0.0039, "max_over_threshold": 0.001}})";

/// Every file under dir with its bytes, to show a check left the directory alone.
std::map<std::string, std::string> snapshot(const std::filesystem::path& dir) {
    std::map<std::string, std::string> files;
    for (const auto& entry : std::filesystem::recursive_directory_iterator(dir)) {
        std::ifstream in(entry.path(), std::ios::binary);
        files[entry.path().string()] =
            std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    }
    return files;
}

bool has(const std::string& text, const std::string& part) {
    return text.find(part) != std::string::npos;
}

struct GoldenFixture {
    std::filesystem::path root = keylight::test::scratchDir("compare_golden");
    std::filesystem::path goldenDir = root / "golden";
    std::filesystem::path failureDir = root / "failures";
    Image golden = pattern(16, 9);

    GoldenFixture() {
        std::filesystem::create_directories(goldenDir);
        keylight::writeImage(goldenDir / "pattern.pfm", golden);
        writeText(goldenDir / "pattern.json", kSidecar);
    }
};

} // namespace

TEST_CASE_METHOD(GoldenFixture, "golden check passes on an equal image and writes nothing",
                 "[golden]") {
    const auto before = snapshot(goldenDir);
    const auto check = keylight::checkGolden("pattern", golden, goldenDir, failureDir);
    INFO(check.message);
    CHECK(check.passed);
    CHECK(std::isinf(check.metrics.psnr));
    CHECK(check.tolerance.threshold == 0.0039);
    CHECK(!std::filesystem::exists(failureDir));
    CHECK(snapshot(goldenDir) == before);

    // Small float noise well inside the tolerances still passes.
    Image close = golden;
    close.pixel(3, 3)[0] += 1e-4f;
    CHECK(keylight::checkGolden("pattern", close, goldenDir, failureDir).passed);
}

TEST_CASE_METHOD(GoldenFixture, "golden check fails on a perturbed image and writes the evidence",
                 "[golden]") {
    const auto before = snapshot(goldenDir);
    Image actual = golden;
    for (int x = 0; x < 8; ++x)
        actual.pixel(x, 4)[1] += 0.2f;
    const auto check = keylight::checkGolden("pattern", actual, goldenDir, failureDir);
    INFO(check.message);
    CHECK_FALSE(check.passed);
    CHECK(check.metrics.maxAbs == Approx(0.2).epsilon(1e-6));
    CHECK(check.metrics.overThreshold == Approx(8.0 / (16 * 9)));
    for (const char* file :
         {"pattern.expected.png", "pattern.actual.png", "pattern.actual.pfm", "pattern.diff.png"}) {
        CHECK(std::filesystem::is_regular_file(failureDir / file));
        CHECK(has(check.message, (failureDir / file).string()));
    }
    CHECK(has(check.message, "max_abs"));
    CHECK(has(check.message, "psnr"));
    CHECK(has(check.message, "over_threshold"));
    // The written actual is the image itself, bit for bit, ready for the approve script.
    CHECK(keylight::readImage(failureDir / "pattern.actual.pfm").rgb == actual.rgb);
    CHECK(snapshot(goldenDir) == before);
}

TEST_CASE_METHOD(GoldenFixture, "golden check reports a size mismatch as a failure", "[golden]") {
    const auto before = snapshot(goldenDir);
    const auto check = keylight::checkGolden("pattern", pattern(9, 16), goldenDir, failureDir);
    CHECK_FALSE(check.passed);
    CHECK(has(check.message, "16x9"));
    CHECK(has(check.message, "9x16"));
    CHECK(std::filesystem::is_regular_file(failureDir / "pattern.actual.pfm"));
    CHECK(snapshot(goldenDir) == before);
}

TEST_CASE_METHOD(GoldenFixture, "a missing golden says how to create it", "[golden]") {
    const auto before = snapshot(goldenDir);
    const auto check = keylight::checkGolden("absent", golden, goldenDir, failureDir);
    CHECK_FALSE(check.passed);
    CHECK(has(check.message, "scripts/approve_images"));
    CHECK(has(check.message, "absent.pfm"));
    CHECK(std::filesystem::is_regular_file(failureDir / "absent.actual.pfm"));
    CHECK(snapshot(goldenDir) == before);

    // A golden without its sidecar is missing too: the approve script writes both.
    std::filesystem::remove(goldenDir / "pattern.json");
    const auto noSidecar = keylight::checkGolden("pattern", golden, goldenDir, failureDir);
    CHECK_FALSE(noSidecar.passed);
    CHECK(has(noSidecar.message, "pattern.json"));
    CHECK(has(noSidecar.message, "scripts/approve_images"));
}

TEST_CASE_METHOD(GoldenFixture, "failures are never written into the golden directory",
                 "[golden]") {
    CHECK_THROWS_AS(keylight::checkGolden("pattern", pattern(4, 4), goldenDir, goldenDir),
                    keylight::InputError);
    CHECK_THROWS_AS(keylight::checkGolden("pattern", pattern(4, 4), goldenDir, goldenDir / "."),
                    keylight::InputError);
    CHECK_THROWS_AS(
        keylight::checkGolden("pattern", pattern(4, 4), goldenDir, goldenDir / "failures"),
        keylight::InputError);
    CHECK_THROWS_AS(
        keylight::checkGolden("pattern", pattern(4, 4), goldenDir / "", goldenDir / "sub" / ".."),
        keylight::InputError);
    // A sibling whose name merely starts like the golden directory is fine.
    const auto sibling = root / "golden_failures";
    CHECK_FALSE(keylight::checkGolden("pattern", pattern(4, 4), goldenDir, sibling).passed);
    CHECK(std::filesystem::is_regular_file(sibling / "pattern.actual.pfm"));
    CHECK(std::distance(std::filesystem::directory_iterator(goldenDir),
                        std::filesystem::directory_iterator()) == 2);
}

TEST_CASE_METHOD(GoldenFixture, "sidecar tolerances: defaults, per-image values, bad JSON",
                 "[golden]") {
    const auto t = keylight::readTolerance(goldenDir / "pattern.json");
    CHECK(t.minPsnr == 60);
    CHECK(t.maxAbs == 0.05);
    CHECK(t.threshold == 0.0039);
    CHECK(t.maxOverThreshold == 0.001);

    writeText(root / "partial.json", R"({"name": "p", "tolerance": {"max_abs": 0.5}})");
    const auto partial = keylight::readTolerance(root / "partial.json");
    CHECK(partial.maxAbs == 0.5);
    CHECK(partial.minPsnr == keylight::GoldenTolerance{}.minPsnr);

    writeText(root / "bad.json", "{\"tolerance\": ");
    CHECK_THROWS_AS(keylight::readTolerance(root / "bad.json"), keylight::InputError);
    writeText(root / "wrongtype.json", R"({"tolerance": {"min_psnr": "high"}})");
    CHECK_THROWS_AS(keylight::readTolerance(root / "wrongtype.json"), keylight::InputError);
    CHECK_THROWS_AS(keylight::readTolerance(root / "none.json"), keylight::InputError);

    // A looser sidecar lets the same perturbation pass.
    writeText(goldenDir / "pattern.json",
              R"({"tolerance": {"min_psnr": 20, "max_abs": 0.3, "max_over_threshold": 0.1}})");
    Image actual = golden;
    actual.pixel(0, 0)[0] += 0.2f;
    CHECK(keylight::checkGolden("pattern", actual, goldenDir, failureDir).passed);
}
