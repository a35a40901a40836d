#include "compare/golden.h"

#include "common/error.h"

#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <sstream>
#include <system_error>
#include <vector>

namespace keylight {
namespace {

constexpr double kDiffAmplify = 10.0;

std::string fmt(double v) {
    std::ostringstream out;
    out.precision(6);
    out << v;
    return out.str();
}

std::string sizeText(const Image& image) {
    return std::to_string(image.width) + "x" + std::to_string(image.height);
}

/// True if dir is root or lies inside it, so that a failure never lands among the goldens.
bool isWithin(const std::filesystem::path& dir, const std::filesystem::path& root) {
    std::error_code ec;
    if (std::filesystem::exists(dir, ec) && std::filesystem::exists(root, ec) &&
        std::filesystem::equivalent(dir, root, ec))
        return true;
    const auto d = std::filesystem::weakly_canonical(dir, ec);
    const auto r = std::filesystem::weakly_canonical(root, ec);
    auto di = d.begin();
    for (auto ri = r.begin(); ri != r.end(); ++ri, ++di) {
        if (ri->empty() && std::next(ri) == r.end())
            break; // trailing separator
        if (di == d.end() || *di != *ri)
            return false;
    }
    return true;
}

/// Writes what a reader needs to see the failure; returns the paths written.
std::vector<std::filesystem::path> writeFailureImages(const std::string& name, const Image& actual,
                                                      const Image* expected,
                                                      const std::filesystem::path& failureDir) {
    std::vector<std::filesystem::path> written;
    auto file = [&](const std::string& suffix) { return failureDir / (name + suffix); };
    std::error_code ec;
    std::filesystem::create_directories(file(".actual.pfm").parent_path(), ec);
    if (ec)
        throw InputError("cannot create failure directory " + failureDir.string() + ": " +
                         ec.message());
    if (expected) {
        writeImage(file(".expected.png"), *expected);
        written.push_back(file(".expected.png"));
    }
    writeImage(file(".actual.png"), actual);
    written.push_back(file(".actual.png"));
    writeImage(file(".actual.pfm"), actual);
    written.push_back(file(".actual.pfm"));
    if (expected && expected->width == actual.width && expected->height == actual.height) {
        writeAbsDiffMap(file(".diff.png"), *expected, actual, kDiffAmplify);
        written.push_back(file(".diff.png"));
    }
    return written;
}

std::string listPaths(const std::vector<std::filesystem::path>& paths) {
    std::string out;
    for (const auto& p : paths)
        out += "\n  " + p.string();
    return out;
}

double readNumber(const nlohmann::json& tolerance, const char* key, double fallback,
                  const std::filesystem::path& sidecar) {
    auto it = tolerance.find(key);
    if (it == tolerance.end())
        return fallback;
    if (!it->is_number())
        throw InputError("golden sidecar " + sidecar.string() + ": tolerance." + key + " is " +
                         it->dump() + ", expected a number");
    return it->get<double>();
}

} // namespace

GoldenTolerance readTolerance(const std::filesystem::path& sidecar) {
    std::ifstream in(sidecar);
    if (!in)
        throw InputError("cannot open golden sidecar " + sidecar.string());
    nlohmann::json j;
    try {
        j = nlohmann::json::parse(in);
    } catch (const nlohmann::json::exception& e) {
        throw InputError("golden sidecar " + sidecar.string() + " is not valid JSON: " + e.what());
    }
    if (!j.is_object())
        throw InputError("golden sidecar " + sidecar.string() + ": expected a JSON object");
    GoldenTolerance t;
    auto it = j.find("tolerance");
    if (it == j.end())
        return t;
    if (!it->is_object())
        throw InputError("golden sidecar " + sidecar.string() +
                         ": \"tolerance\" must be an object");
    t.minPsnr = readNumber(*it, "min_psnr", t.minPsnr, sidecar);
    t.maxAbs = readNumber(*it, "max_abs", t.maxAbs, sidecar);
    t.threshold = readNumber(*it, "threshold", t.threshold, sidecar);
    t.maxOverThreshold = readNumber(*it, "max_over_threshold", t.maxOverThreshold, sidecar);
    return t;
}

GoldenCheck checkGolden(const std::string& name, const Image& actual,
                        const std::filesystem::path& goldenDir,
                        const std::filesystem::path& failureDir) {
    if (name.empty())
        throw InputError("checkGolden: the golden image needs a name");
    if (isWithin(failureDir, goldenDir))
        throw InputError("checkGolden: failure directory " + failureDir.string() +
                         " is inside the golden directory " + goldenDir.string() +
                         "; goldens change only through scripts/approve_images");

    GoldenCheck check;
    const auto goldenPath = goldenDir / (name + ".pfm");
    const auto sidecarPath = goldenDir / (name + ".json");
    std::error_code ec;
    const bool haveImage = std::filesystem::is_regular_file(goldenPath, ec);
    const bool haveSidecar = std::filesystem::is_regular_file(sidecarPath, ec);
    if (!haveImage || !haveSidecar) {
        const auto written = writeFailureImages(name, actual, nullptr, failureDir);
        check.message = "golden '" + name + "': missing " +
                        (haveImage ? sidecarPath : goldenPath).string() +
                        ". Look at the actual image, then create the golden with "
                        "scripts/approve_images " +
                        name + ". Wrote:" + listPaths(written);
        return check;
    }

    check.tolerance = readTolerance(sidecarPath);
    const Image expected = readImage(goldenPath);
    if (expected.width != actual.width || expected.height != actual.height) {
        const auto written = writeFailureImages(name, actual, &expected, failureDir);
        check.message = "golden '" + name + "': size differs: expected " + sizeText(expected) +
                        " (" + goldenPath.string() + "), actual " + sizeText(actual) +
                        ". Wrote:" + listPaths(written);
        return check;
    }

    check.metrics = compareImages(expected, actual, check.tolerance.threshold);
    const DiffMetrics& m = check.metrics;
    const GoldenTolerance& t = check.tolerance;
    std::string failures;
    // Written so that NaN metrics fail.
    if (!(m.psnr >= t.minPsnr))
        failures += "\n  psnr " + fmt(m.psnr) + " < min_psnr " + fmt(t.minPsnr);
    if (!(m.maxAbs <= t.maxAbs))
        failures += "\n  max_abs " + fmt(m.maxAbs) + " > max_abs " + fmt(t.maxAbs);
    if (!(m.overThreshold <= t.maxOverThreshold))
        failures += "\n  over_threshold " + fmt(m.overThreshold) + " > max_over_threshold " +
                    fmt(t.maxOverThreshold) + " (threshold " + fmt(t.threshold) + ")";

    check.passed = failures.empty();
    const std::string summary = "psnr " + fmt(m.psnr) + " dB, max_abs " + fmt(m.maxAbs) +
                                ", mean_abs " + fmt(m.meanAbs) + ", over_threshold " +
                                fmt(m.overThreshold) + ", ssim " + fmt(m.ssim);
    if (check.passed) {
        check.message = "golden '" + name + "' passed: " + summary;
        return check;
    }
    const auto written = writeFailureImages(name, actual, &expected, failureDir);
    check.message = "golden '" + name + "' failed against " + goldenPath.string() + ":" + failures +
                    "\nmetrics: " + metricsToJson(m) + "\nWrote:" + listPaths(written);
    return check;
}

} // namespace keylight
