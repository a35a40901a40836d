// `keylight view --script` end to end (issue 7): the real binary under xvfb-run replays input
// events and writes its final full-quality frame and its kernel counts; the frame must equal what
// `keylight render` makes of the view the viewer saved, and a light drag of N steps must cost
// exactly N light sweeps. Without a display the viewer must fail cleanly.
#include "common/image.h"
#include "common/view_state.h"
#include "compare/image_diff.h"
#include "host/device.h"
#include "tests/support/test_support.h"

#include <catch2/catch.hpp>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <sys/wait.h>

namespace fs = std::filesystem;
using namespace keylight;
using nlohmann::json;

namespace {

const std::string kBinary = KEYLIGHT_BINARY;
const char* kSmall = " --size 192x160 --scene-size 96";

std::string shellQuote(const fs::path& p) {
    return "'" + p.string() + "'";
}

std::string readText(const fs::path& path) {
    std::ifstream in(path);
    return std::string(std::istreambuf_iterator<char>(in), {});
}

/// Runs a shell command with stdout and stderr in files beside `log`; returns the exit code.
int run(const std::string& command, const fs::path& log) {
    const std::string full = "timeout 600 " + command + " > " + shellQuote(log.string() + ".out") +
                             " 2> " + shellQuote(log.string() + ".err");
    const int status = std::system(full.c_str());
    const int code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    std::printf("$ %s\n  -> exit %d\n%s", command.c_str(), code,
                readText(log.string() + ".err").c_str());
    return code;
}

/// Runs `command` under xvfb-run and returns the command's own exit code: xvfb-run replaces it
/// with 5 when cleaning up its temporary directory fails (seen in CI), which says nothing about
/// keylight.
int runUnderXvfb(const std::string& command, const fs::path& log) {
    const fs::path script = log.string() + ".sh", rc = log.string() + ".rc";
    fs::remove(rc);
    std::ofstream(script) << "#!/bin/sh\n" << command << "\necho $? > " << shellQuote(rc) << "\n";
    const int code = run("xvfb-run -a sh " + shellQuote(script), log);
    if (!fs::exists(rc))
        return code; // the command never finished: xvfb-run's own failure
    return std::stoi(readText(rc));
}

void requireViewerEnvironment() {
    if (std::system("command -v xvfb-run > /dev/null 2>&1") != 0)
        test::skipTest("xvfb-run not found (install xvfb xauth libgl1-mesa-dri)");
    if (listDevices().empty())
        test::skipTest("no OpenCL device (install pocl-opencl-icd)");
}

void writeScript(const fs::path& path, const json& events) {
    std::ofstream(path) << events.dump(2);
}

json runScript(const fs::path& dir, const json& events, const std::string& extra = "") {
    writeScript(dir / "events.json", events);
    const int code =
        runUnderXvfb(kBinary + " view" + kSmall + " --script " + shellQuote(dir / "events.json") +
                         " --screenshot " + shellQuote(dir / "viewer.pfm") + " --stats " +
                         shellQuote(dir / "stats.json") + extra,
                     dir / "viewer");
    REQUIRE(code == 0);
    REQUIRE(fs::exists(dir / "viewer.pfm"));
    const json stats = json::parse(readText(dir / "stats.json"));
    std::printf("stats: %s\n", stats.dump().c_str());
    return stats;
}

std::uint64_t enqueues(const json& stats, const char* kernel) {
    const json& k = stats.at("script_kernels");
    return k.contains(kernel) ? k.at(kernel).at("enqueues").get<std::uint64_t>() : 0;
}

} // namespace

TEST_CASE("a scripted camera drag gives the frame `keylight render` makes of the saved view",
          "[camera]") {
    requireViewerEnvironment();
    const fs::path dir = test::scratchDir("viewer_script_camera");
    const json stats = runScript(dir, json::parse(R"([
            {"type":"drag","button":"left","from":[40,40],"to":[120,90],"steps":3},
            {"type":"wheel","notches":1},
            {"type":"key","key":"2"},
            {"type":"save-view","path":")" + (dir / "saved.json").string() +
                                                  R"("}])"));
    // A camera drag and a mode change run only the ray cast (METHOD.md's table).
    CHECK(enqueues(stats, "light_entry") == 0);
    CHECK(stats["script_frames"]["preview"] == 3);

    const ViewState saved = loadView(dir / "saved.json");
    CHECK(saved.params.mode == Mode::GI_O);
    CHECK(saved.params.camera.azimuthDeg != 30.0);
    REQUIRE(run(kBinary + " render --scene-size 96 --float " + shellQuote(dir / "render.pfm") +
                    " --view " + shellQuote(dir / "saved.json"),
                dir / "render") == 0);

    const DiffMetrics m =
        compareImages(readImage(dir / "viewer.pfm"), readImage(dir / "render.pfm"), 1e-6);
    std::printf("viewer vs render --view: max abs %.3g, PSNR %.1f dB, SSIM %.6f\n", m.maxAbs,
                m.psnr, m.ssim);
    // Same device, same parameters, same kernels: identical up to float rounding.
    CHECK(m.maxAbs <= 1e-5);
}

TEST_CASE("a scripted light drag of N steps builds N coarse light volumes and one full one",
          "[light]") {
    requireViewerEnvironment();
    const fs::path dir = test::scratchDir("viewer_script_light");
    const int n = 5;
    const json events = {
        {{"type", "light-drag"}, {"from", {90, 80}}, {"to", {150, 40}}, {"steps", n}},
    };
    const json stats = runScript(dir, events);
    // While dragging each move sweeps at half the light scale (viewer/view_controls.cpp
    // previewParams); the release sweeps once more at the full scale.
    CHECK(enqueues(stats, "light_volume") == std::uint64_t(n + 1));
    // Each build sweeps one to three axes (axis blending), each sweep one light_entry.
    CHECK(enqueues(stats, "light_entry") >= std::uint64_t(n + 1));
    CHECK(enqueues(stats, "light_entry") <= std::uint64_t(3 * (n + 1)));
    CHECK(enqueues(stats, "shape_filter") == 0);
    // n previews while dragging, one refine at full quality after the release.
    CHECK(stats["script_frames"]["preview"] == n);
    CHECK(stats["script_frames"]["full"] == 1);
    CHECK(enqueues(stats, "raycast") == std::uint64_t(n + 1));

    // The gizmo (3 coarse moves and the full light at its release) and a softness change sweep
    // too; c and a camera drag (whose previews keep the full light) do not.
    const json more = runScript(dir, json::parse(R"([
        {"type":"gizmo-drag","from":[0,0],"to":[0.4,0.3],"steps":3},
        {"type":"set","param":"c","value":0.1},
        {"type":"set","param":"softness","value":0.5},
        {"type":"drag","from":[10,10],"to":[30,10],"steps":2}])"),
                                " --force");
    CHECK(enqueues(more, "light_volume") == 3 + 1 + 1);
}

TEST_CASE("transfer-function edits rebuild the light only, and the export renders the same frame",
          "[tf-editor]") {
    requireViewerEnvironment();
    const fs::path dir = test::scratchDir("viewer_script_tf_editor");
    const fs::path exported = dir / "edited.json";
    const int moveSteps = 3;
    const json events = {
        {{"type", "tf-preset"}, {"name", "Viridis (matplotlib)"}},
        {{"type", "tf-add"}, {"at", {0.55, 0.7}}},
        {{"type", "tf-move"}, {"index", 3}, {"to", {0.4, 0.35}}, {"steps", moveSteps}},
        {{"type", "tf-delete"}, {"index", 1}},
        {{"type", "tf-window"}, {"range", {0.05, 0.95}}},
        {{"type", "tf-export"}, {"path", exported.string()}},
        {{"type", "save-view"}, {"path", (dir / "saved.json").string()}},
    };
    const json stats = runScript(dir, events);
    // Every edit builds one light volume; none runs the shape filter (METHOD.md's table).
    const int edits = 1 + 1 + moveSteps + 1 + 1;
    CHECK(enqueues(stats, "light_volume") == std::uint64_t(edits));
    CHECK(enqueues(stats, "shape_filter") == 0);
    // The drag is interactive: one preview per step, then the refine.
    CHECK(stats["script_frames"]["preview"] == moveSteps);

    REQUIRE(fs::exists(exported));
    const json tf = json::parse(readText(exported));
    REQUIRE(tf.is_array());
    CHECK(tf[0]["ColorSpace"] == "Diverging");
    CHECK(tf[0]["RGBPoints"].size() == 256 * 4);
    CHECK(tf[0]["Points"].size() == 8 * 4); // the scene's 8 points, one added, one deleted
    CHECK(loadView(dir / "saved.json").transferFunction == exported.string());

    // `keylight render --tf exported.json` of the viewer's view: the same frame.
    REQUIRE(run(kBinary + " render --scene-size 96 --float " + shellQuote(dir / "render.pfm") +
                    " --view " + shellQuote(dir / "saved.json") + " --tf " + shellQuote(exported),
                dir / "render") == 0);
    const DiffMetrics m =
        compareImages(readImage(dir / "viewer.pfm"), readImage(dir / "render.pfm"), 1e-6);
    std::printf("viewer vs render --tf exported.json: max abs %.3g, PSNR %.1f dB\n", m.maxAbs,
                m.psnr);
    CHECK(m.maxAbs <= 1e-5);
    // And the edits changed the picture: the scene's own preset renders differently.
    REQUIRE(run(kBinary + " render --scene-size 96 --float " + shellQuote(dir / "scene.pfm") +
                    " --view " + shellQuote(dir / "saved.json") + " --tf scene",
                dir / "scene") == 0);
    CHECK(compareImages(readImage(dir / "viewer.pfm"), readImage(dir / "scene.pfm"), 1e-6).maxAbs >
          0.05);

    // A point that does not exist is a scripted input error naming the event.
    writeScript(dir / "bad.json", json::parse(R"([{"type":"tf-delete","index":40}])"));
    CHECK(runUnderXvfb(kBinary + " view" + kSmall + " --script " + shellQuote(dir / "bad.json"),
                       dir / "bad") == 1);
    CHECK_THAT(readText(dir / "bad.err"),
               Catch::Contains("event 0 (tf-delete)") && Catch::Contains("no opacity point 40"));
}

TEST_CASE("without a display the viewer fails with a message and exit code 1", "[no-display]") {
    const fs::path dir = test::scratchDir("viewer_script_no_display");
    writeScript(dir / "events.json", json::array());
    const int code =
        run("env -u DISPLAY -u WAYLAND_DISPLAY " + kBinary + " view --script " +
                shellQuote(dir / "events.json") + " --screenshot " + shellQuote(dir / "shot.png"),
            dir / "view");
    CHECK(code == 1);
    CHECK_THAT(readText(dir / "view.err"),
               Catch::Contains("needs a display") && Catch::Contains("xvfb-run"));
    CHECK_FALSE(fs::exists(dir / "shot.png"));
}
