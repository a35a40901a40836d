// The viewer's transfer-function editor model (no window): points added, dragged (kept in
// order) and deleted, colour maps stretched over the window, the window rescaled, the export
// read back by --tf as the same table, the histogram, and the tf-* script events.
#include "common/error.h"
#include "tests/support/test_support.h"
#include "viewer/event_script.h"
#include "viewer/tf_editor.h"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

using namespace keylight;
using namespace keylight::viewer;

namespace {

const glm::dvec2 kWindow{100.0, 500.0}; // raw values at f = 0 and f = 1

TfEditor editorFor(const std::string& preset) {
    TfEditor e;
    e.reset(builtinTransferFunction(preset), kWindow);
    return e;
}

} // namespace

TEST_CASE("the editor moves a normalized function to data values without changing its table",
          "[tf-editor]") {
    const TransferFunction bonsai = builtinTransferFunction("bonsai");
    const TfEditor e = editorFor("bonsai");
    REQUIRE(e.active());
    CHECK(e.function().domain == TfDomain::DataValue);
    CHECK(e.window() == kWindow);
    CHECK(e.function().opacity.back().x == 500.0);
    const auto before = bonsai.table(kTransferTableSize);
    const auto after = e.function().table(kTransferTableSize, kWindow);
    float worst = 0.0f;
    for (std::size_t i = 0; i < before.size(); ++i)
        for (int k = 0; k < 4; ++k)
            worst = std::max(worst, std::abs(before[i][k] - after[i][k]));
    CHECK(worst <= 1e-6f);
}

TEST_CASE("opacity points: add, drag within the neighbours, delete down to two", "[tf-editor]") {
    TfEditor e = editorFor("grey"); // points at f = 0, 0.1, 1
    REQUIRE(e.function().opacity.size() == 3);
    const std::size_t i = e.addPoint(0.5, 0.25);
    CHECK(i == 2);
    CHECK(e.function().opacity[2].x == 300.0);
    CHECK(e.function().opacity[2].alpha == 0.25);
    CHECK(e.function().alpha(300.0) == Approx(0.25));

    e.movePoint(2, 0.05, 0.9); // left of its neighbour at u = 0.1: stops there
    CHECK(e.function().opacity[2].x == e.function().opacity[1].x);
    CHECK(e.function().opacity[2].alpha == 0.9);
    e.movePoint(2, 2.0, -1.0); // clamped to the axis and to [0, 1], then to the right neighbour
    CHECK(e.function().opacity[2].x == 500.0);
    CHECK(e.function().opacity[2].alpha == 0.0);
    CHECK(e.pointNear(1.0, 0.0, 0.01, 0.01) == 2);
    CHECK(e.pointNear(1.0, 0.8, 0.01, 0.01) == 3);
    CHECK(e.pointNear(0.7, 0.5, 0.01, 0.01) == -1);

    e.deletePoint(2);
    e.deletePoint(0);
    CHECK(e.function().opacity.size() == 2);
    CHECK_THROWS_AS(e.deletePoint(0), InputError);
    CHECK_THROWS_AS(e.movePoint(5, 0.5, 0.5), InputError);
}

TEST_CASE("a colour map is stretched over the window; the window rescales every point",
          "[tf-editor]") {
    TfEditor e = editorFor("scene");
    const auto opacityBefore = e.function().opacity;
    const TransferFunction& viridis = paraViewPresets().at(7);
    e.setColorMap(loadTransferFunction(viridis.name));
    CHECK(e.colorMapName() == viridis.name);
    CHECK(e.function().colorSpace == viridis.colorSpace);
    CHECK(e.function().colors.front().x == 100.0);
    CHECK(e.function().colors.back().x == 500.0);
    CHECK(e.function().color(300.0) == viridis.color(0.5));
    REQUIRE(e.function().opacity.size() == opacityBefore.size()); // opacity is kept

    e.setWindow(200.0, 300.0);
    CHECK(e.window() == glm::dvec2(200.0, 300.0));
    CHECK(e.function().colors.front().x == 200.0);
    CHECK(e.function().colors.back().x == 300.0);
    CHECK(e.function().opacity.back().x == 300.0);
    CHECK(e.toData(0.5) == 250.0);
    CHECK_THROWS_AS(e.setWindow(3.0, 3.0), InputError);
}

TEST_CASE("an export reads back through --tf as the same table", "[tf-editor]") {
    const auto dir = test::scratchDir("viewer_tf_editor");
    TfEditor e = editorFor("teapot");
    e.setColorMap(loadTransferFunction("Cool to Warm"));
    e.addPoint(0.42, 0.33);
    e.setWindow(120.0, 480.0);
    e.exportTo(dir / "tf.json", false);
    CHECK_THROWS_AS(e.exportTo(dir / "tf.json", false), InputError); // never replaced silently
    e.exportTo(dir / "tf.json", true);
    const TransferFunction back = loadTransferFunction((dir / "tf.json").string());
    CHECK(back.colorSpace == ColorSpace::Diverging);
    CHECK(back.table(kTransferTableSize, kWindow) ==
          e.function().table(kTransferTableSize, kWindow));
}

TEST_CASE("the histogram counts f in equal bins", "[tf-editor]") {
    const Volume v =
        makeVolume({4, 1, 1}, glm::dvec3(1.0), {0.0f, 0.3f, 0.3f, 1.0f}, "four voxels");
    const auto h = histogram(v, 4);
    REQUIRE(h.size() == 4);
    CHECK(h == std::vector<double>{1, 2, 0, 1});
}

TEST_CASE("tf-* script events parse and bad ones name the event and key", "[tf-editor]") {
    const auto actions = parseScript(nlohmann::json::parse(R"([
        {"type":"tf-add","at":[0.5,0.25]},
        {"type":"tf-move","index":2,"to":[0.6,0.5],"steps":2},
        {"type":"tf-delete","index":1},
        {"type":"tf-preset","name":"Jet"},
        {"type":"tf-window","range":[10,20]},
        {"type":"tf-export","path":"x.json"}])"),
                                     "ev.json");
    REQUIRE(actions.size() == 1 + 4 + 4);
    CHECK(actions[0].kind == Action::Kind::TfAdd);
    CHECK(actions[0].pos == glm::dvec2(0.5, 0.25));
    CHECK(actions[1].kind == Action::Kind::TfPress);
    CHECK(actions[1].index == 2);
    CHECK(actions[2].kind == Action::Kind::TfMove);
    CHECK(actions[2].fraction == 0.5);
    CHECK(actions[3].fraction == 1.0);
    CHECK(actions[4].kind == Action::Kind::TfRelease);
    CHECK(actions[5].kind == Action::Kind::TfDelete);
    CHECK(actions[6].name == "Jet");
    CHECK(actions[7].pos == glm::dvec2(10, 20));
    CHECK(actions[8].path == "x.json");
    auto bad = [](const char* text) {
        try {
            parseScript(nlohmann::json::parse(text), "ev.json");
        } catch (const InputError& e) {
            return std::string(e.what());
        }
        return std::string("(no error)");
    };
    CHECK_THAT(bad(R"([{"type":"tf-add","at":[1.5,0]}])"),
               Catch::Contains("event 0 (tf-add)") && Catch::Contains("'at'"));
    CHECK_THAT(bad(R"([{"type":"tf-move","to":[0.5,0.5]}])"), Catch::Contains("'index'"));
    CHECK_THAT(bad(R"([{"type":"tf-delete","index":-1}])"), Catch::Contains("'index'"));
    CHECK_THAT(bad(R"([{"type":"tf-window","range":[5,5]}])"), Catch::Contains("lo < hi"));
    CHECK_THAT(bad(R"([{"type":"tf-preset"}])"), Catch::Contains("'name'"));
}
