// Saved views (common/view_state.h): a bit-exact round trip of every RenderParams field, and
// messages that name the file and the key on bad values.
#include "common/error.h"
#include "common/view_state.h"
#include "tests/support/test_support.h"

#include <catch2/catch.hpp>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>

using namespace keylight;
using nlohmann::json;

namespace {

bool sameBits(double a, double b) {
    return std::memcmp(&a, &b, sizeof a) == 0;
}

void requireSame(const RenderParams& a, const RenderParams& b) {
    const auto v3 = [](glm::dvec3 x, glm::dvec3 y) {
        return sameBits(x.x, y.x) && sameBits(x.y, y.y) && sameBits(x.z, y.z);
    };
    CHECK(a.mode == b.mode);
    CHECK(sameBits(a.camera.azimuthDeg, b.camera.azimuthDeg));
    CHECK(sameBits(a.camera.elevationDeg, b.camera.elevationDeg));
    CHECK(sameBits(a.camera.distance, b.camera.distance));
    CHECK(sameBits(a.camera.fovDeg, b.camera.fovDeg));
    CHECK(a.camera.orthographic == b.camera.orthographic);
    CHECK(a.camera.up == b.camera.up);
    CHECK(a.width == b.width);
    CHECK(a.height == b.height);
    CHECK(sameBits(a.stepScale, b.stepScale));
    CHECK(sameBits(a.c, b.c));
    CHECK(sameBits(a.phaseG, b.phaseG));
    CHECK(v3(a.background, b.background));
    CHECK(sameBits(a.earlyTermination, b.earlyTermination));
    CHECK(v3(a.keyLight.direction, b.keyLight.direction));
    CHECK(v3(a.keyLight.intensity, b.keyLight.intensity));
    CHECK(sameBits(a.light.scale, b.light.scale));
    CHECK(sameBits(a.light.softness, b.light.softness));
    CHECK(sameBits(a.light.chroma, b.light.chroma));
    CHECK(sameBits(a.light.rdrsBeta, b.light.rdrsBeta));
    CHECK(sameBits(a.fill.ka, b.fill.ka));
    CHECK(sameBits(a.fill.kd, b.fill.kd));
    CHECK(sameBits(a.fill.ks, b.fill.ks));
    CHECK(sameBits(a.fill.shininess, b.fill.shininess));
    CHECK(a.lightStorage == b.lightStorage);
    CHECK(a.shapeStorage == b.shapeStorage);
    REQUIRE(a.fill.position.has_value() == b.fill.position.has_value());
    if (a.fill.position)
        CHECK(v3(*a.fill.position, *b.fill.position));
}

ViewState randomView(std::mt19937_64& rng) {
    std::uniform_real_distribution<double> u(0.0, 1.0);
    ViewState v;
    RenderParams& p = v.params;
    p.mode = allModes()[rng() % allModes().size()];
    p.camera.azimuthDeg = u(rng) * 720 - 360;
    p.camera.elevationDeg = u(rng) * 180 - 90;
    p.camera.distance = 0.5 + u(rng) * 10;
    p.camera.fovDeg = 1 + u(rng) * 170;
    p.camera.orthographic = rng() % 2;
    p.camera.up = UpAxis(rng() % 6);
    p.width = 1 + int(rng() % 2048);
    p.height = 1 + int(rng() % 2048);
    p.stepScale = 0.01 + u(rng);
    p.c = u(rng) * 2 - 1;
    p.phaseG = u(rng) * 1.9 - 0.95;
    p.background = {u(rng), u(rng), u(rng) * 1e-300};
    p.earlyTermination = u(rng) * 1e-2;
    p.keyLight.direction = {u(rng) - 0.5, u(rng) - 0.5, -0.1 - u(rng)};
    p.keyLight.intensity = {u(rng) * 3, u(rng), 1.0 / 3.0};
    p.light.scale = 0.02 + u(rng) * 0.98;
    p.light.softness = u(rng);
    p.light.chroma = u(rng);
    p.light.rdrsBeta = u(rng);
    p.fill.ka = u(rng);
    p.fill.kd = u(rng);
    p.fill.ks = u(rng);
    p.fill.shininess = u(rng) * 200;
    if (rng() % 2)
        p.fill.position = glm::dvec3(u(rng) * 1e5, -u(rng), u(rng) * 1e-7);
    p.lightStorage = allStorages()[rng() % allStorages().size()];
    p.shapeStorage = allStorages()[rng() % allStorages().size()];
    v.transferFunction = rng() % 2 ? "bonsai" : "/data/presets/my preset.json";
    v.volume = rng() % 2 ? "" : "../shared/datasets/bonsai_zfp8/bonsai_zfp8.nhdr";
    return v;
}

std::string errorOf(const json& j) {
    try {
        viewFromJson(j, "v.json");
    } catch (const InputError& e) {
        return e.what();
    }
    return "(no error)";
}

} // namespace

TEST_CASE("a view round-trips through JSON text bit for bit", "[view_state]") {
    std::mt19937_64 rng(7);
    for (int i = 0; i < 200; ++i) {
        const ViewState v = randomView(rng);
        const ViewState back = viewFromJson(json::parse(viewToJson(v).dump()), "mem");
        requireSame(v.params, back.params);
        CHECK(back.transferFunction == v.transferFunction);
        CHECK(back.volume == v.volume);
    }
}

TEST_CASE("saveView and loadView round-trip through a file", "[view_state]") {
    const auto dir = test::scratchDir("viewer_view_state");
    std::mt19937_64 rng(11);
    const ViewState v = randomView(rng);
    saveView(dir / "v.json", v);
    const ViewState back = loadView(dir / "v.json");
    requireSame(v.params, back.params);
    CHECK(back.transferFunction == v.transferFunction);
}

TEST_CASE("missing keys keep the defaults", "[view_state]") {
    const ViewState v = viewFromJson(json::parse(R"({"c": 0.1, "camera": {"distance": 2}})"), "v");
    RenderParams expected;
    expected.c = 0.1;
    expected.camera.distance = 2;
    requireSame(v.params, expected);
}

TEST_CASE("bad values name the file and the key", "[view_state]") {
    const json good = viewToJson(ViewState{});
    auto with = [&](const json::json_pointer& ptr, const json& value) {
        json j = good;
        j[ptr] = value;
        return errorOf(j);
    };
    using P = json::json_pointer;
    CHECK_THAT(with(P("/camera/elevation_deg"), 95), Catch::Contains("v.json") &&
                                                         Catch::Contains("camera.elevation_deg") &&
                                                         Catch::Contains("[-90, 90]"));
    CHECK_THAT(with(P("/c"), "0.3"), Catch::Contains("'c'") && Catch::Contains("number"));
    CHECK_THAT(with(P("/mode"), "GI+X"), Catch::Contains("'mode'") && Catch::Contains("LOCAL"));
    CHECK_THAT(with(P("/key_light/direction"), json::array({0, 0, 0})),
               Catch::Contains("key_light.direction") && Catch::Contains("zero"));
    CHECK_THAT(with(P("/key_light/direction"), json::array({1, 2})),
               Catch::Contains("key_light.direction") && Catch::Contains("three numbers"));
    CHECK_THAT(with(P("/size"), json::array({0, 10})), Catch::Contains("'size'"));
    CHECK_THAT(with(P("/light_volume/softness"), 2), Catch::Contains("light_volume.softness"));
    CHECK_THAT(with(P("/camera/up"), "sideways"), Catch::Contains("camera.up"));
    CHECK_THAT(with(P("/fill_light/position"), "here"), Catch::Contains("fill_light.position"));
    CHECK_THAT(with(P("/step"), nullptr), Catch::Contains("'step'")); // NaN is written as null
    CHECK_THAT(with(P("/storage/light"), "double"),
               Catch::Contains("storage.light") && Catch::Contains("8bit"));
    CHECK_THAT(with(P("/storage/shape"), 8), Catch::Contains("storage.shape"));
    CHECK_THAT(with(P("/format"), "paraview"), Catch::Contains("not a keylight view"));
    CHECK_THAT(with(P("/version"), 2), Catch::Contains("'version'"));
    CHECK_THAT(with(P("/camera/zoom"), 2),
               Catch::Contains("camera.zoom") && Catch::Contains("unknown key"));
    CHECK_THAT(with(P("/colour"), 1), Catch::Contains("'colour'") && Catch::Contains("unknown"));
    CHECK_THAT(errorOf(json::array()), Catch::Contains("v.json") && Catch::Contains("object"));
}

TEST_CASE("loadView names the file on I/O and syntax errors", "[view_state]") {
    const auto dir = test::scratchDir("viewer_view_state_io");
    CHECK_THROWS_WITH(loadView(dir / "missing.json"), Catch::Contains("missing.json"));
    std::ofstream(dir / "broken.json") << "{\"c\": ";
    CHECK_THROWS_WITH(loadView(dir / "broken.json"),
                      Catch::Contains("broken.json") && Catch::Contains("JSON"));
    CHECK_THROWS_WITH(saveView(dir / "no-such-dir" / "v.json", ViewState{}),
                      Catch::Contains("no-such-dir"));
}

TEST_CASE("a view records the volume's orientation and tells a different placement",
          "[view_state]") {
    ViewState v;
    v.volume = "oblique.nrrd";
    const double a = 0.3;
    ViewOrientation o;
    o.space = "LPS";
    o.indexToWorld = glm::dmat3(glm::dvec3(std::cos(a), std::sin(a), 0.0),
                                glm::dvec3(-std::sin(a), std::cos(a), 0.0), glm::dvec3(0, 0, 1));
    o.origin = {1.5, -2.25, 3.0};
    v.orientation = o;
    const ViewState back = viewFromJson(json::parse(viewToJson(v).dump()), "mem");
    REQUIRE(back.orientation.has_value());
    CHECK(back.orientation->space == "LPS");
    CHECK(back.orientation->indexToWorld == o.indexToWorld); // bit for bit
    CHECK(back.orientation->origin == o.origin);
    CHECK(orientationMismatch(back, o).empty());
    // Only the origin moved: the renderers centre the box, so the view is still the same view.
    ViewOrientation shifted = o;
    shifted.origin += glm::dvec3(10.0);
    CHECK(orientationMismatch(back, shifted).empty());
    // The same file now read axis-aligned (or in another space): a warning naming both.
    ViewOrientation aligned = o;
    aligned.indexToWorld = glm::dmat3(1.0);
    const std::string why = orientationMismatch(back, aligned);
    INFO(why);
    CHECK(why.find("(0.955336,0.29552,0)") != std::string::npos);
    CHECK(why.find("(1,0,0) (0,1,0) (0,0,1)") != std::string::npos);
    ViewOrientation ras = o;
    ras.space = "scanner-xyz";
    CHECK(!orientationMismatch(back, ras).empty());
    // A view saved without one (older files) warns about nothing.
    CHECK(orientationMismatch(ViewState{}, aligned).empty());
    // Axes that are not orthonormal are refused, naming the key.
    json j = viewToJson(v);
    j["orientation"]["index_to_world"][0] = json::array({1.0, 0.5, 0.0});
    CHECK(errorOf(j).find("orientation.index_to_world") != std::string::npos);
    CHECK(errorOf(j).find("orthonormal") != std::string::npos);
}
