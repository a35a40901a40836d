// The keylight command (OpenCL backend) against the goldens in reference_images/, which the
// reference renderer made through scripts/approve_images with the arguments in each sidecar.
#include "common/image.h"
#include "compare/golden.h"
#include "tests/support/cl_fixture.h"
#include "tests/support/test_support.h"

#include <catch2/catch.hpp>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>

using namespace keylight;

namespace {

std::string shellQuote(const std::string& s) {
    std::string out = "'";
    for (char c : s)
        out += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return out + "'";
}

} // namespace

TEST_CASE("keylight render matches every golden image", "[golden]") {
    const std::filesystem::path goldenDir = KEYLIGHT_GOLDEN_DIR;
    const std::filesystem::path failureDir = KEYLIGHT_FAILURE_DIR;
    const auto scratch = test::scratchDir("golden");
    int checked = 0;
    for (const auto& entry : std::filesystem::directory_iterator(goldenDir)) {
        if (entry.path().extension() != ".json")
            continue;
        const std::string name = entry.path().stem().string();
        std::ifstream in(entry.path());
        const auto sidecar = nlohmann::json::parse(in);
        std::string command = shellQuote(KEYLIGHT_BINARY) + " render --backend opencl";
        for (const auto& arg : sidecar.at("args"))
            command += " " + shellQuote(arg.get<std::string>());
        // The kernel variant of this ctest entry (lanes, skipping; sampling via the environment).
        for (const auto& flag : test::testVariantFlags())
            command += " " + flag;
        const auto actualPath = scratch / (name + ".pfm");
        command += " --float " + shellQuote(actualPath.string()) + " --force 2>&1";
        INFO(name << ": " << command);
        REQUIRE(std::system(command.c_str()) == 0);
        const GoldenCheck check = checkGolden(name, readImage(actualPath), goldenDir, failureDir);
        std::printf("golden %-22s [%s] psnr %7.2f dB  max abs %.3g\n", name.c_str(),
                    test::testVariant().name().c_str(), check.metrics.psnr, check.metrics.maxAbs);
        INFO(check.message);
        CHECK(check.passed);
        ++checked;
    }
    CHECK(checked >= 6);
}
