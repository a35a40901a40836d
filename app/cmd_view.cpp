// `keylight view`: the interactive viewer (viewer/), or a clear error when it was not built.
#include "app/cli_common.h"
#include "app/commands.h"
#include "common/error.h"
#include "common/params.h"
#include "common/scene.h"
#include "common/view_state.h"
#include "common/volume_io.h"

#include <algorithm>
#include <cstdio>
#include <memory>

#ifdef KEYLIGHT_HAVE_VIEWER
#include "viewer/viewer.h"
#endif

namespace keylight::cli {

namespace {

struct ViewOptions {
    std::string volume;
    std::string view;
    std::string tf;
    std::string size = "512x512";
    std::string mode;
    std::string camera;
    std::string light;
    std::string up;
    std::string window;
    std::string integration;
    int sceneSize = 160;
    std::string script;
    std::string screenshot;
    std::string stats;
    std::string windowScreenshot;
    std::string viewFile;
    bool force = false;
    DeviceFlags deviceFlags;
    CLI::App* cmd = nullptr;
    bool given(const char* flag) const { return cmd->count(flag) > 0; }
};

/// The preset `keylight render` guesses from a file name.
/// Defaults, then the --view file, then the flags given on the command line.
ViewState initialView(const ViewOptions& o) {
    ViewState v;
    if (!o.view.empty())
        v = loadView(o.view);
    if (!o.volume.empty())
        v.volume = o.volume;
    if (o.given("--tf"))
        v.transferFunction = o.tf;
    if (v.transferFunction.empty()) // saved views name it, so `render --view` needs no guess
        v.transferFunction = presetForVolume(v.volume);
    RenderParams& p = v.params;
    if (o.given("--size") || o.view.empty()) {
        const glm::ivec2 size = parseSize("--size", o.size);
        p.width = size.x;
        p.height = size.y;
    }
    if (o.given("--mode"))
        p.mode = parseModeFlag("--mode", o.mode);
    if (o.given("--camera")) {
        const glm::dvec3 cam = parseVec3("--camera", o.camera);
        p.camera.azimuthDeg = cam.x;
        p.camera.elevationDeg = checkRange("--camera elevation", cam.y, -90.0, 90.0);
        p.camera.distance = checkRange("--camera distance", cam.z, 1e-3, 1e6);
    }
    if (o.given("--light")) {
        p.keyLight.direction = parseVec3("--light", o.light);
        if (!unitDirection(p.keyLight.direction))
            throw InputError("--light '" + o.light + "': the direction must not be zero");
    }
    if (o.given("--up")) {
        auto up = parseUpAxis(o.up);
        if (!up)
            throw InputError("--up '" + o.up + "': expected +x, -x, +y, -y, +z or -z");
        p.camera.up = *up;
    }
    if (o.given("--integration")) {
        auto integration = parseIntegration(o.integration);
        if (!integration)
            throw InputError("--integration '" + o.integration +
                             "': expected preintegrated or riemann");
        p.integration = *integration;
    }
    return v;
}

void runView(const ViewOptions& o) {
#ifndef KEYLIGHT_HAVE_VIEWER
    (void)o;
    throw Error("keylight view: this keylight was built without the viewer (install libglfw3-dev "
                "libimgui-dev libgl-dev, then configure and build again)");
#else
    viewer::ViewerOptions vo;
    vo.initial = initialView(o);
    std::optional<glm::dvec2> window;
    if (!o.window.empty()) {
        window = parseVec2("--window", o.window);
        if (!(window->y > window->x))
            throw InputError("--window '" + o.window + "': expected LO,HI with LO < HI");
    }
    if (o.sceneSize < 2 || o.sceneSize > 1024)
        throw InputError("--scene-size " + std::to_string(o.sceneSize) + ": expected 2..1024");
    const int sceneSize = o.sceneSize;
    vo.loadVolume = [window, sceneSize](const std::string& path) {
        if (path.empty())
            return makeBuiltinScene(sceneSize);
        return normalize(readVolume(path), window);
    };
    vo.defaultTransferFunction = presetForVolume;
    vo.viewFile = !o.viewFile.empty() ? o.viewFile
                  : !o.view.empty()   ? o.view
                                      : std::string("keylight-view.json");
    vo.script = o.script;
    if (!o.script.empty() && !std::filesystem::is_regular_file(o.script))
        throw InputError("--script '" + o.script + "': no such file");
    vo.screenshot = o.screenshot;
    if (!o.screenshot.empty()) {
        if (std::filesystem::path(o.screenshot).extension() != ".png" &&
            std::filesystem::path(o.screenshot).extension() != ".pfm")
            throw InputError("--screenshot '" + o.screenshot + "': expected a .png or .pfm file");
        checkOutputPath("--screenshot", o.screenshot, o.force);
    }
    vo.stats = o.stats;
    vo.windowScreenshot = o.windowScreenshot;
    for (const auto& [flag, path] : {std::pair<const char*, std::string>{"--stats", o.stats},
                                     {"--window-screenshot", o.windowScreenshot}})
        if (!path.empty())
            checkOutputPath(flag, path, o.force);
    if ((!o.stats.empty() || !o.windowScreenshot.empty()) && o.script.empty() &&
        o.screenshot.empty())
        throw InputError("--stats and --window-screenshot need --script or --screenshot (a "
                         "scripted run that ends)");
    vo.force = o.force;
    vo.device = o.deviceFlags.device;
    vo.sampling = o.deviceFlags.samplingPath();
    viewer::runViewer(vo);
#endif
}

} // namespace

void addViewCommand(CLI::App& app) {
    auto o = std::make_shared<ViewOptions>();
    auto* cmd = app.add_subcommand(
        "view",
        "Interactive viewer (drag: orbit, Shift+drag or the gizmo: key light, wheel: zoom)");
    o->cmd = cmd;
    cmd->add_option("volume", o->volume,
                    "Volume file: .nrrd, .nhdr, .mhd, .mha (none: the --view file's, else the "
                    "built-in scene)");
    cmd->add_option("--view", o->view, "Start from a saved view (JSON from Ctrl+S)");
    cmd->add_option("--view-file", o->viewFile,
                    "File for Ctrl+S / Ctrl+O (default: the --view file, else keylight-view.json)");
    cmd->add_option("--tf", o->tf, "Transfer function: built-in name or ParaView preset JSON");
    cmd->add_option("--size", o->size, "Full-quality image size WxH")->capture_default_str();
    cmd->add_option("--mode", o->mode, "GI, GI+L, GI+O, GI+L+O, LOCAL or RDRS10");
    cmd->add_option("--camera", o->camera, "Orbit camera AZ,EL,DIST");
    cmd->add_option("--light", o->light, "Key light direction X,Y,Z");
    cmd->add_option("--up", o->up, "World axis that points up: +x, -x, +y, -y, +z, -z");
    cmd->add_option("--window", o->window, "Data window LO,HI mapped to [0, 1]");
    cmd->add_option("--integration", o->integration,
                    "Ray integration: riemann, preintegrated or split (METHOD M24, "
                    "docs/model.md). split-box: the same as split (its former name)");
    cmd->add_option("--scene-size", o->sceneSize, "Built-in scene resolution per axis")
        ->capture_default_str();
    cmd->add_option(
        "--script", o->script,
        "Replay input events from this JSON file, then exit (see viewer/event_script.h)");
    cmd->add_option("--screenshot", o->screenshot,
                    "Write the final full-quality frame (.png or .pfm), then exit");
    cmd->add_option("--stats", o->stats,
                    "Write frame and kernel-enqueue counts as JSON (scripted runs)");
    cmd->add_option("--window-screenshot", o->windowScreenshot,
                    "Also write the whole window, controls included, at the end (.png)");
    cmd->add_flag("-f,--force", o->force, "Overwrite existing --screenshot/--stats files");
    o->deviceFlags.add(*cmd);
    cmd->callback([o] { runView(*o); });
}

} // namespace keylight::cli
