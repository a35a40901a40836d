// `keylight render` under a memory cap (KEYLIGHT_MEMORY_LIMIT, --memory-limit): the plan that
// --profile prints, --storage auto's one-line change where the request does not fit, and the
// errors (exit 1, output untouched) with fixed storage or when nothing fits.
#include "tests/support/test_support.h"

#include <catch2/catch.hpp>
#include <cstdlib>
#include <fstream>
#include <regex>
#include <string>
#include <sys/wait.h>

namespace fs = std::filesystem;

namespace {

std::string readText(const fs::path& path) {
    std::ifstream in(path);
    return std::string(std::istreambuf_iterator<char>(in), {});
}

struct Run {
    int status = -1;
    std::string out, err;
};

Run render(const fs::path& dir, const std::string& env, const std::string& extra) {
    const fs::path out = dir / "run.out", err = dir / "run.err";
    const std::string cmd = env + " " + std::string(KEYLIGHT_BINARY) +
                            " render --scene-size 32 --size 40x32 --force --profile -o '" +
                            (dir / "image.png").string() + "'" + extra + " > '" + out.string() +
                            "' 2> '" + err.string() + "'";
    const int status = std::system(cmd.c_str());
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, readText(out), readText(err)};
}

/// The peak of the plan that --profile printed, in bytes.
double planPeak(const std::string& out) {
    std::smatch m;
    REQUIRE(std::regex_search(out, m, std::regex("peak ([0-9.]+) MiB")));
    return std::stod(m[1]) * 1024 * 1024;
}

bool has(const std::string& text, const std::string& part) {
    return text.find(part) != std::string::npos;
}

} // namespace

TEST_CASE("render plans its memory and fits it under a cap", "[cli][memory]") {
    const fs::path dir = keylight::test::scratchDir("cli_memory_plan");
    const Run full = render(dir, "", "");
    INFO(full.out << full.err);
    REQUIRE(full.status == 0);
    CHECK(
        has(full.out, "memory plan (--shape-storage float --light-storage float --light-scale 1"));
    CHECK(has(full.out, "light volume (float, the sweep's)"));
    CHECK(has(full.out, "g volume (float, the filter's)"));
    const double need = planPeak(full.out);
    // A 32^3 scene: data, g and the y-fastest copy 128 KiB each, the float light 512 KiB.
    CHECK(need > 0.75 * 1024 * 1024);

    // Just below: releasing the float working copies fits, which changes no image and no flag.
    const Run release =
        render(dir, "KEYLIGHT_MEMORY_LIMIT=" + std::to_string(std::uint64_t(need) - 4096),
               " --storage fixed");
    INFO(release.out << release.err);
    CHECK(release.status == 0);
    CHECK(has(release.out, "light-scale 1, float working copies released"));
    CHECK(!has(release.err, "--storage auto"));

    // Well below (the float light alone is over half of it): auto changes the storage, says so
    // in one line, and the new plan fits the cap.
    const std::string cap = std::to_string(std::uint64_t(0.6 * need));
    const Run autoRun = render(dir, "KEYLIGHT_MEMORY_LIMIT=" + cap, "");
    INFO(autoRun.out << autoRun.err);
    REQUIRE(autoRun.status == 0);
    CHECK(has(autoRun.err, "keylight: --storage auto: "));
    CHECK(has(autoRun.err, "rendering with --shape-storage"));
    CHECK(planPeak(autoRun.out) <= std::stod(cap));
    CHECK(fs::exists(dir / "image.png"));

    // The flag does the same, and overrides the variable.
    const Run flagRun = render(dir, "KEYLIGHT_MEMORY_LIMIT=1K", " --memory-limit " + cap);
    INFO(flagRun.err);
    CHECK(flagRun.status == 0);
    CHECK(has(flagRun.err, "keylight: --storage auto: "));

    // Fixed storage that does not fit: exit 1, the GiB needed and usable, flags that fit, and
    // the output it would replace untouched.
    { std::ofstream(dir / "image.png", std::ios::trunc) << "previous"; }
    for (const std::string extra : {" --storage fixed", " --light-storage float"}) {
        const Run fixed = render(dir, "KEYLIGHT_MEMORY_LIMIT=" + cap, extra);
        INFO(extra << ": " << fixed.err);
        CHECK(fixed.status == 1);
        CHECK(has(fixed.err, "not enough memory for --shape-storage float"));
        CHECK(std::regex_search(fixed.err, std::regex("need [0-9.]+ MiB .* but [0-9.]+ MiB is "
                                                      "usable \\(bound by the memory limit")));
        CHECK(has(fixed.err, "these flags would fit: --shape-storage"));
        CHECK(readText(dir / "image.png") == "previous");
    }
    // Nothing fits.
    const Run tiny = render(dir, "KEYLIGHT_MEMORY_LIMIT=64K", "");
    INFO(tiny.err);
    CHECK(tiny.status == 1);
    CHECK(has(tiny.err, "not enough memory"));
    CHECK(has(tiny.err, "even --shape-storage 8bit"));
    CHECK(readText(dir / "image.png") == "previous");
    // A bad cap names its source.
    for (const auto& [env, extra, name] :
         {std::tuple<std::string, std::string, std::string>{"KEYLIGHT_MEMORY_LIMIT=lots", "",
                                                            "KEYLIGHT_MEMORY_LIMIT 'lots'"},
          {"", " --memory-limit 2X", "--memory-limit '2X'"},
          {"", " --memory-limit -5M", "--memory-limit '-5M'"}}) {
        const Run bad = render(dir, env, extra);
        INFO(bad.err);
        CHECK(bad.status == 1);
        CHECK(has(bad.err, name));
    }
}

TEST_CASE("a volume whose float copy exceeds the cap stops before normalizing", "[cli][memory]") {
    const fs::path dir = keylight::test::scratchDir("cli_memory_plan_host");
    {
        std::ofstream raw(dir / "cube.raw", std::ios::binary);
        const std::string bytes(32 * 32 * 32 * 4, '\x40'); // float32 3.0039...
        raw.write(bytes.data(), std::streamsize(bytes.size()));
    }
    const std::string volume =
        " '" + (dir / "cube.raw").string() + "' --dims 32,32,32 --type float32";
    // 32^3 voxels as float are 128 KiB. (uint8, uint16 and int16 go to the device as stored, with
    // no host float copy: host/device_data.h.)
    const Run capped = render(dir, "KEYLIGHT_MEMORY_LIMIT=100K", volume);
    INFO(capped.err);
    CHECK(capped.status == 1);
    CHECK(has(capped.err, "cube.raw: its 32x32x32 voxels normalized to float need 0.12 MiB"));
    CHECK(has(capped.err, "is the memory limit"));
    CHECK(!fs::exists(dir / "image.png"));
    const Run fits = render(dir, "", volume);
    INFO(fits.err);
    CHECK(fits.status == 0);
    CHECK(fs::exists(dir / "image.png"));
}

TEST_CASE("uint8 data is planned and held in its stored type", "[cli][memory]") {
    const fs::path dir = keylight::test::scratchDir("cli_memory_plan_uint8");
    {
        std::ofstream raw(dir / "cube8.raw", std::ios::binary);
        std::string bytes(32 * 32 * 32, '\0');
        for (std::size_t i = 0; i < bytes.size(); ++i)
            bytes[i] = char(i % 200);
        raw.write(bytes.data(), std::streamsize(bytes.size()));
    }
    // No host float copy is made, so none is checked; the device plan counts the data as stored.
    const Run run = render(
        dir, "", " '" + (dir / "cube8.raw").string() + "' --dims 32,32,32 --type uint8 --mode gi");
    INFO(run.out << run.err);
    CHECK(run.status == 0);
    CHECK(has(run.out, "data volume (1 byte per voxel, as stored)"));
    CHECK(!has(run.err, "normalized to float"));
}
