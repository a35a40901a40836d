// The viewer's interaction model (viewer/view_controls.h) and script parsing, without a window.
#include "common/error.h"
#include "host/raycast.h"
#include "viewer/event_script.h"
#include "viewer/view_controls.h"

#include <catch2/catch.hpp>

using namespace keylight;
using namespace keylight::viewer;
using Catch::Matchers::WithinAbs;

TEST_CASE("orbit turns the azimuth with x and the elevation with y, clamped", "[controls]") {
    Camera cam;
    orbit(cam, {256, 0}, {512, 512});
    CHECK_THAT(cam.azimuthDeg, WithinAbs(30.0 - 90.0, 1e-12));
    CHECK(cam.elevationDeg == 20.0);
    orbit(cam, {0, 10000}, {512, 512});
    CHECK(cam.elevationDeg == kMaxElevationDeg);
    zoom(cam, 1);
    CHECK_THAT(cam.distance, WithinAbs(3.5 / kZoomPerNotch, 1e-12));
}

TEST_CASE("a light drag follows the mouse and keeps the direction's length", "[controls]") {
    Camera cam;
    const CameraFrame f = cameraFrame(cam, glm::dvec3(1));
    // Light from the viewer (travelling along forward): its dot sits at the gizmo's centre.
    const glm::dvec3 w0 = f.forward * 2.0;
    GizmoPoint g = lightOnGizmo(cam, w0);
    CHECK(g.front);
    CHECK_THAT(glm::length(g.xy), WithinAbs(0.0, 1e-12));
    // Dragging right by a quarter image turns it 45 degrees: the dot moves right.
    const glm::dvec3 w1 = rotateLightOnImage(cam, w0, {128, 0}, {512, 512});
    CHECK_THAT(glm::length(w1), WithinAbs(2.0, 1e-12));
    g = lightOnGizmo(cam, w1);
    CHECK_THAT(g.xy.x, WithinAbs(std::sqrt(0.5), 1e-12));
    CHECK_THAT(g.xy.y, WithinAbs(0.0, 1e-12));
    // Dragging down moves it down.
    g = lightOnGizmo(cam, rotateLightOnImage(cam, w0, {0, 128}, {512, 512}));
    CHECK(g.xy.y < -0.5);
    // The arc-ball takes the point under the cursor along.
    const glm::dvec3 w2 = rotateLightOnGizmo(cam, w0, {0, 0}, {0.6, 0.0});
    g = lightOnGizmo(cam, w2);
    CHECK_THAT(g.xy.x, WithinAbs(0.6, 1e-12));
    CHECK_THAT(glm::length(w2), WithinAbs(2.0, 1e-12));
    // Dragging past the rim turns the light behind the volume.
    g = lightOnGizmo(cam, rotateLightOnGizmo(cam, w0, {0, 0}, {3, 0}));
    CHECK_THAT(g.xy.x, WithinAbs(1.0, 1e-9));
}

TEST_CASE("keys 1/2/3 toggle the cues through the modes", "[controls]") {
    CHECK(toggleCue(Mode::GI_L_O, 2) == Mode::GI_O);
    CHECK(toggleCue(Mode::GI_L_O, 3) == Mode::GI_L);
    CHECK(toggleCue(Mode::GI, 2) == Mode::GI_L);
    CHECK(toggleCue(Mode::GI_L, 1) == Mode::Local);
    CHECK(toggleCue(Mode::Local, 1) == Mode::GI_L);
    CHECK(toggleCue(Mode::RDRS10, 3) == Mode::GI_O);
    std::string why;
    CHECK_FALSE(toggleCue(Mode::GI_L_O, 1, &why));
    CHECK_THAT(why, Catch::Contains("needs GI"));
    CHECK_FALSE(toggleCue(Mode::Local, 2, &why));
    CHECK_FALSE(toggleCue(Mode::Local, 3));
}

TEST_CASE("the preview has half the size and twice the step", "[controls]") {
    RenderParams p;
    p.width = 513;
    p.height = 1;
    const RenderParams q = previewParams(p);
    CHECK(q.width == 256);
    CHECK(q.height == 1);
    CHECK(q.stepScale == 2 * p.stepScale);
    Image a(3, 2);
    for (std::size_t i = 0; i < a.rgb.size(); ++i)
        a.rgb[i] = float(i);
    CHECK(upscale(a, 3, 2).rgb == a.rgb);
    const Image b = upscale(a, 6, 4);
    CHECK(b.pixel(0, 0)[0] == a.pixel(0, 0)[0]);
    CHECK(b.pixel(5, 3)[2] == a.pixel(2, 1)[2]);
}

TEST_CASE("scripts expand drags into press, N moves, release", "[script]") {
    const auto actions =
        parseScript(nlohmann::json::parse(R"([{"type":"drag","from":[0,0],"to":[10,20],"steps":4},
                                  {"type":"key","key":"r"},
                                  {"type":"set","param":"c","value":0.1}])"),
                    "ev.json");
    REQUIRE(actions.size() == 6 + 2);
    CHECK(actions[0].kind == Action::Kind::Press);
    CHECK(actions[4].kind == Action::Kind::Move);
    CHECK(actions[4].pos == glm::dvec2(10, 20));
    CHECK(actions[5].kind == Action::Kind::Release);
    CHECK(actions[6].key == "R");
    auto bad = [](const char* text) {
        try {
            parseScript(nlohmann::json::parse(text), "ev.json");
        } catch (const InputError& e) {
            return std::string(e.what());
        }
        return std::string("(no error)");
    };
    CHECK_THAT(bad(R"([{"type":"drag","from":[0,0]}])"),
               Catch::Contains("ev.json event 0 (drag)") && Catch::Contains("'to'"));
    CHECK_THAT(bad(R"([{},{"type":"jump"}])"), Catch::Contains("event 0"));
    CHECK_THAT(bad(R"([{"type":"jump"}])"), Catch::Contains("unknown type"));
    CHECK_THAT(bad(R"([{"type":"key","key":"Q"}])"), Catch::Contains("'key'"));
    CHECK_THAT(bad(R"([{"type":"set","param":"zoom","value":1}])"),
               Catch::Contains("'param'") && Catch::Contains("softness"));
    CHECK_THAT(bad(R"([{"type":"drag","from":[0,0],"to":[1,1],"steps":0}])"),
               Catch::Contains("'steps'"));
    CHECK_THAT(bad(R"({"type":"drag"})"), Catch::Contains("array"));
}
