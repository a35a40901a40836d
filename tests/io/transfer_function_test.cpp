// Transfer functions (M4): the table's interpolation (linear, ParaView midpoint/sharpness, data
// window, end values), ParaView preset files in and out, and the built-in presets.
#include "common/transfer_function.h"
#include "tests/io/io_test_util.h"
#include "tests/support/test_support.h"

#include <cmath>
#include <glm/gtc/epsilon.hpp>

using namespace keylight;
using namespace keylight::test;
namespace fs = std::filesystem;

namespace {

TransferFunction ramp(std::vector<OpacityPoint> opacity, std::vector<ColorPoint> colors = {}) {
    TransferFunction tf;
    tf.name = "test";
    tf.colors = std::move(colors);
    tf.opacity = std::move(opacity);
    return tf;
}

} // namespace

TEST_CASE("linear opacity and colour are exact at the table entries", "[tf][M4]") {
    const auto tf = ramp({{0.0, 0.0}, {1.0, 1.0}},
                         {{0.0, {0.0, 0.0, 1.0}}, {0.5, {1.0, 0.0, 0.0}}, {1.0, {1.0, 1.0, 1.0}}});
    const auto t = tf.table(5);
    REQUIRE(t.size() == 5);
    for (int i = 0; i < 5; ++i)
        CHECK(t[std::size_t(i)].a == float(i) / 4.0f);
    CHECK(t[0] == glm::vec4(0.0f, 0.0f, 1.0f, 0.0f));
    CHECK(t[1] == glm::vec4(0.5f, 0.0f, 0.5f, 0.25f));
    CHECK(t[2] == glm::vec4(1.0f, 0.0f, 0.0f, 0.5f));
    CHECK(t[3] == glm::vec4(1.0f, 0.5f, 0.5f, 0.75f));
    CHECK(t[4] == glm::vec4(1.0f, 1.0f, 1.0f, 1.0f));
    CHECK(tf.table(kTransferTableSize).size() == std::size_t(kTransferTableSize));
}

TEST_CASE("ParaView midpoint and sharpness follow vtkPiecewiseFunction", "[tf][M4]") {
    SECTION("midpoint moves the half-way point, sharpness 0 stays piecewise linear") {
        // Midpoint 0.25: f = 0.125 is a quarter of the way (0.25), f = 0.25 half, f = 0.625 is
        // 0.5 + 0.5 * 0.375 / 0.75 = 0.75.
        const auto t = ramp({{0.0, 0.0, 0.25, 0.0}, {1.0, 1.0}}).table(9);
        CHECK(t[1].a == Approx(0.25));
        CHECK(t[2].a == Approx(0.5));
        CHECK(t[5].a == Approx(0.75));
    }
    SECTION("sharpness 0.5 bends the Hermite curve") {
        // s = 0.25 -> 0.5 * (0.5)^6 = 0.0078125; h2 + 0.5 * (h3 + h4) = 0.0039973258972168.
        const auto t = ramp({{0.0, 0.0, 0.5, 0.5}, {1.0, 1.0}}).table(5);
        CHECK(t[1].a == Approx(0.0039973258972168).margin(1e-7));
        CHECK(t[2].a == Approx(0.5).margin(1e-7));
        CHECK(t[3].a == Approx(1.0 - 0.0039973258972168).margin(1e-7)); // the curve is symmetric
    }
    SECTION("midpoint and sharpness together, between non-zero values") {
        // x = 0.5, mid 0.25: s = 2/3 -> 1 - 0.5 * (2/3)^4 = 0.901234..., Hermite with
        // y1 = 0.2, y2 = 0.8, tangent 0.7 * 0.6: 0.753597859404901.
        const auto t = ramp({{0.0, 0.2, 0.25, 0.3}, {1.0, 0.8}}).table(3);
        CHECK(t[0].a == Approx(0.2));
        CHECK(t[1].a == Approx(0.753597859404901).margin(1e-6));
        CHECK(t[2].a == Approx(0.8));
    }
    SECTION("sharpness 1 is a step at the midpoint") {
        const auto t = ramp({{0.0, 0.1, 0.5, 1.0}, {1.0, 0.9}}).table(11);
        CHECK(t[4].a == Approx(0.1));
        CHECK(t[5].a == Approx(0.9));
        CHECK(t[6].a == Approx(0.9));
    }
    SECTION("the right node's midpoint and sharpness do not affect the segment") {
        const auto a = ramp({{0.0, 0.0}, {1.0, 1.0, 0.1, 0.9}}).table(9);
        for (int i = 0; i < 9; ++i)
            CHECK(a[std::size_t(i)].a == Approx(i / 8.0));
    }
}

TEST_CASE("data-value points map through the window", "[tf][M4]") {
    auto tf = ramp({{100.0, 0.0}, {300.0, 1.0}}, {{100.0, {0, 0, 0}}, {500.0, {1, 1, 1}}});
    tf.domain = TfDomain::DataValue;
    const auto t = tf.table(5, {100.0, 500.0}); // f = 0.25 <-> 200, f = 0.5 <-> 300
    CHECK(t[0].a == 0.0f);
    CHECK(t[1].a == Approx(0.5));
    CHECK(t[2].a == 1.0f);
    CHECK(t[4].a == 1.0f);
    CHECK(t[1].r == Approx(0.25));
    CHECK(t[2].g == Approx(0.5));
    // The same points read as normalized would be far outside [0, 1]: the window matters.
    tf.domain = TfDomain::Normalized;
    CHECK(tf.table(5)[4].a == 0.0f);
    tf.domain = TfDomain::DataValue;
    requireInputError([&] { tf.table(5, {3.0, 3.0}); }, {"test", "window"});
}

TEST_CASE("outside the points' range the end values hold", "[tf][M4]") {
    const auto t =
        ramp({{0.25, 0.2}, {0.75, 0.6}}, {{0.4, {0.1, 0.2, 0.3}}, {0.6, {0.7, 0.8, 0.9}}}).table(5);
    CHECK(t[0].a == Approx(0.2));
    CHECK(t[1].a == Approx(0.2));
    CHECK(t[3].a == Approx(0.6));
    CHECK(t[4].a == Approx(0.6));
    CHECK(t[0].r == Approx(0.1));
    CHECK(t[4].b == Approx(0.9));
}

TEST_CASE("no colours means white; no opacity points is an error", "[tf][M4][bad-input]") {
    const auto t = ramp({{0.0, 0.5}}).table(3);
    CHECK(t[1] == glm::vec4(1.0f, 1.0f, 1.0f, 0.5f));
    requireInputError([] { ramp({}).table(4); }, {"test", "no opacity Points"});
}

TEST_CASE("repeated x makes a step", "[tf][M4]") {
    // VTK 9.1's rule: a sample on the step takes the first of the two points, above it the second.
    const auto t = ramp({{0.0, 0.0}, {0.5, 0.0}, {0.5, 1.0}, {1.0, 1.0}}).table(5);
    CHECK(t[1].a == 0.0f);
    CHECK(t[2].a == 0.0f);
    CHECK(t[3].a == 1.0f);
    const auto c =
        ramp({{0.0, 1.0}}, {{0.0, {1, 0, 0}}, {0.5, {1, 0, 0}}, {0.5, {0, 0, 1}}}).table(201);
    CHECK(c[100] == glm::vec4(1, 0, 0, 1));
    CHECK(c[101] == glm::vec4(0, 0, 1, 1));
}

// ---------------------------------------------------------------------------------------------
// Colour spaces (tests/io/vtk_reference_test.py compares them all with VTK itself; these are
// the hand-checkable cases that run without VTK).

TEST_CASE("colour spaces interpolate as vtkColorTransferFunction does", "[tf][colorspace]") {
    auto tf = ramp({{0.0, 1.0}}, {{0.0, {1, 0, 0}}, {1.0, {0, 0, 1}}});
    SECTION("RGB is linear") {
        CHECK(glm::all(glm::epsilonEqual(tf.color(0.5), glm::dvec3(0.5, 0, 0.5), 1e-12)));
    }
    SECTION("HSV without wrap goes through green (hue 0 -> 2/3), with wrap through magenta") {
        tf.colorSpace = ColorSpace::HSV;
        CHECK(glm::all(glm::epsilonEqual(tf.color(0.5), glm::dvec3(0, 1, 0), 1e-12)));
        tf.hsvWrap = true; // 0 -> -1/3 the short way: hue 5/6 half way
        CHECK(glm::all(glm::epsilonEqual(tf.color(0.5), glm::dvec3(1, 0, 1), 1e-12)));
    }
    SECTION("Lab goes through CIELAB: half way between red and blue is darker than RGB's") {
        tf.colorSpace = ColorSpace::Lab;
        const glm::dvec3 c = tf.color(0.5);
        CHECK(c.g == Approx(0.0).margin(1e-9));
        CHECK(c.r > 0.5); // gamma: the sRGB value of a Lab mid-point is above the linear mean
        CHECK(c.b > 0.5);
        CHECK(glm::all(glm::epsilonEqual(tf.color(0.0), glm::dvec3(1, 0, 0), 1e-9)));
    }
    SECTION("Diverging passes through a near-white half way between two saturated hues") {
        tf.colorSpace = ColorSpace::Diverging;
        const glm::dvec3 c = tf.color(0.5);
        CHECK(std::min({c.r, c.g, c.b}) > 0.8);
    }
    SECTION("Step: an interval takes its right point's colour; a point its own") {
        tf.colors = {{0.0, {1, 0, 0}}, {0.5, {0, 1, 0}}, {1.0, {0, 0, 1}}};
        tf.colorSpace = ColorSpace::Step;
        CHECK(tf.color(0.0) == glm::dvec3(1, 0, 0));
        CHECK(tf.color(0.25) == glm::dvec3(0, 1, 0));
        CHECK(tf.color(0.5) == glm::dvec3(0, 1, 0));
        CHECK(tf.color(0.5000001) == glm::dvec3(0, 0, 1));
        CHECK(tf.color(2.0) == glm::dvec3(0, 0, 1));
    }
}

TEST_CASE("ParaView's embedded colour maps: all 128 continuous presets, normalized",
          "[tf][colorspace][paraview]") {
    const auto& all = paraViewPresets();
    CHECK(all.size() == 128);
    int lab = 0, step = 0, diverging = 0, hsv = 0;
    for (const auto& tf : all) {
        INFO(tf.name);
        CHECK(tf.domain == TfDomain::Normalized);
        CHECK(tf.colors.front().x == 0.0);
        CHECK(tf.colors.back().x == 1.0);
        lab += tf.colorSpace == ColorSpace::Lab;
        step += tf.colorSpace == ColorSpace::Step;
        diverging += tf.colorSpace == ColorSpace::Diverging;
        hsv += tf.colorSpace == ColorSpace::HSV;
    }
    CHECK(lab == 94); // 93 "Lab" and one "CIELAB"
    CHECK(step == 10);
    CHECK(diverging == 6);
    CHECK(hsv == 2);
    const auto viridis = loadTransferFunction("Viridis (matplotlib)");
    CHECK(viridis.colorSpace == ColorSpace::Diverging);
    CHECK(viridis.nanColor == glm::dvec3(1, 0, 0));
    CHECK(viridis.table(kTransferTableSize).back().a == 1.0f);
}

TEST_CASE("categorical presets are refused once; a shared name picks the continuous one",
          "[tf][paraview][bad-input]") {
    const fs::path dir = scratchDir("io_tf_categorical");
    writeText(dir / "mixed.json", R"([
  {"Name": "Blues", "IndexedColors": [1, 1, 1, 0, 0, 1], "Annotations": ["0", "a", "1", "b"]},
  {"Name": "Set1", "IndexedColors": [1, 0, 0]},
  {"Name": "Blues", "ColorSpace": "Lab", "RGBPoints": [0, 1, 1, 1, 1, 0, 0, 1]},
  {"Name": "twice", "RGBPoints": [0, 0, 0, 0, 1, 1, 1, 1]},
  {"Name": "twice", "ColorSpace": "Step", "RGBPoints": [0, 0, 0, 0, 1, 1, 1, 1]}
])");
    const auto blues = readParaViewTransferFunction(dir / "mixed.json", "Blues");
    CHECK(blues.colorSpace == ColorSpace::Lab);
    CHECK(readParaViewTransferFunction(dir / "mixed.json").name == "Blues"); // first continuous
    CHECK(readParaViewTransferFunction(dir / "mixed.json", "twice").colorSpace == ColorSpace::RGB);
    requireInputError([&] { readParaViewTransferFunction(dir / "mixed.json", "Set1"); },
                      {"mixed.json", "'Set1'", "categorical", "IndexedColors", "RGBPoints"});
    const auto list = listParaViewPresets(dir / "mixed.json");
    REQUIRE(list.size() == 5);
    CHECK(list[0].categorical);
    CHECK(list[0].colorPoints == 2);
    CHECK(list[2].colorSpace == "Lab");
    CHECK(list[2].colorPoints == 2);
    CHECK_FALSE(list[2].categorical);
}

// ---------------------------------------------------------------------------------------------
// ParaView files.

TEST_CASE("ParaView presets: arrays, single objects, names, missing Points", "[tf][paraview]") {
    const fs::path dir = scratchDir("io_tf_paraview");
    writeText(dir / "two.json", R"([
  {"Name": "first", "ColorSpace": "RGB", "RGBPoints": [0, 0, 0, 0, 10, 1, 1, 1],
   "Points": [0, 0, 0.5, 0, 10, 1, 0.5, 0]},
  {"Name": "second", "ColorSpace": "Lab", "NanColor": [1, 1, 0],
   "RGBPoints": [-5, 1, 0, 0, 5, 0, 0, 1]}
])");
    const auto first = readParaViewTransferFunction(dir / "two.json");
    CHECK(first.name == "first");
    CHECK(first.domain == TfDomain::DataValue);
    REQUIRE(first.opacity.size() == 2);
    CHECK(first.opacity[1].x == 10.0);

    const auto second = readParaViewTransferFunction(dir / "two.json", "second");
    CHECK(second.name == "second");
    REQUIRE(second.colors.size() == 2);
    CHECK(second.colors[0].rgb == glm::dvec3(1, 0, 0));
    // No "Points": a linear ramp over the colour range.
    REQUIRE(second.opacity.size() == 2);
    CHECK(second.opacity[0].x == -5.0);
    CHECK(second.opacity[0].alpha == 0.0);
    CHECK(second.opacity[1].x == 5.0);
    CHECK(second.opacity[1].alpha == 1.0);
    CHECK(second.table(3, {-5.0, 5.0})[1].a == Approx(0.5));

    writeText(dir / "one.json", R"({"Name": "solo", "RGBPoints": [0.5, 0.2, 0.4, 0.6],
                                    "Points": [0, 0.3, 0.5, 0]})");
    const auto solo = readParaViewTransferFunction(dir / "one.json");
    CHECK(solo.name == "solo");
    CHECK(solo.colors.size() == 1);
    CHECK(loadTransferFunction((dir / "one.json").string()).name == "solo");
}

TEST_CASE("ParaView JSON round trip", "[tf][paraview][roundtrip]") {
    const fs::path dir = scratchDir("io_tf_roundtrip");
    TransferFunction tf;
    tf.name = "custom";
    tf.domain = TfDomain::DataValue;
    tf.colors = {{-100.5, {0.1, 0.2, 0.3}}, {0.0, {1.0 / 3.0, 0.5, 0.75}}, {2500.25, {1, 1, 1}}};
    tf.opacity = {{-100.5, 0.0, 0.3, 0.2}, {40.0, 0.123456789, 0.5, 0.0}, {2500.25, 0.9, 0.7, 1.0}};
    tf.colorSpace = ColorSpace::HSV;
    tf.hsvWrap = true;
    tf.nanColor = glm::dvec3(0.25, 0.5, 1.0);
    writeParaViewTransferFunction(dir / "custom.json", tf);
    const auto back = readParaViewTransferFunction(dir / "custom.json");
    CHECK(back.name == tf.name);
    CHECK(back.domain == TfDomain::DataValue);
    CHECK(back.colorSpace == ColorSpace::HSV);
    CHECK(back.hsvWrap);
    CHECK(back.nanColor == tf.nanColor);
    REQUIRE(back.colors.size() == tf.colors.size());
    REQUIRE(back.opacity.size() == tf.opacity.size());
    for (std::size_t i = 0; i < tf.colors.size(); ++i) {
        CHECK(back.colors[i].x == tf.colors[i].x);
        CHECK(back.colors[i].rgb == tf.colors[i].rgb);
    }
    for (std::size_t i = 0; i < tf.opacity.size(); ++i) {
        CHECK(back.opacity[i].x == tf.opacity[i].x);
        CHECK(back.opacity[i].alpha == tf.opacity[i].alpha);
        CHECK(back.opacity[i].midpoint == tf.opacity[i].midpoint);
        CHECK(back.opacity[i].sharpness == tf.opacity[i].sharpness);
    }
    CHECK(back.table(256, {-100.5, 2500.25}) == tf.table(256, {-100.5, 2500.25}));

    // A built-in written out keeps its normalized domain, so it reads back as the same table.
    const auto bonsai = builtinTransferFunction("bonsai");
    writeParaViewTransferFunction(dir / "bonsai.json", bonsai);
    const auto bonsaiBack = loadTransferFunction((dir / "bonsai.json").string());
    CHECK(bonsaiBack.domain == TfDomain::Normalized);
    CHECK(bonsaiBack.table(kTransferTableSize) == bonsai.table(kTransferTableSize));

    requireInputError([&] { writeParaViewTransferFunction(dir / "custom.json", tf); },
                      {"custom.json", "overwrite"});
}

TEST_CASE("bad ParaView files are input errors naming the file and the problem",
          "[tf][paraview][bad-input]") {
    const fs::path dir = scratchDir("io_tf_bad");
    const auto bad = [&](const std::string& name, const std::string& text,
                         std::initializer_list<std::string> words, const std::string& preset = "") {
        writeText(dir / name, text);
        std::vector<std::string> all(words);
        all.push_back(name);
        std::string message;
        try {
            readParaViewTransferFunction(dir / name, preset);
        } catch (const InputError& e) {
            message = e.what();
        }
        INFO("message: " << message);
        REQUIRE_FALSE(message.empty());
        for (const auto& w : all) {
            INFO("expected word: " << w);
            CHECK(message.find(w) != std::string::npos);
        }
    };
    bad("malformed.json", "[{\"Name\": \"x\",\n \"RGBPoints\": [0, 1, 1 1]}]",
        {"malformed JSON", "line 2"});
    bad("order.json",
        R"([{"RGBPoints": [0, 0, 0, 0, 1, 1, 1, 1], "Points": [0, 0, 0.5, 0, 0.8, 1, 0.5, 0, 0.4, 1, 0.5, 0]}])",
        {"\"Points\"", "point 2", "index 8", "non-decreasing"});
    bad("rgborder.json", R"({"RGBPoints": [1, 0, 0, 0, 0, 1, 1, 1]})",
        {"\"RGBPoints\"", "point 1", "non-decreasing"});
    bad("odd.json", R"([{"RGBPoints": [0, 0, 0, 0, 1, 1, 1]}])",
        {"\"RGBPoints\"", "multiple of 4"});
    bad("oddpoints.json", R"([{"RGBPoints": [0, 0, 0, 0], "Points": [0, 1, 0.5]}])",
        {"\"Points\"", "multiple of 4"});
    bad("alpha.json", R"([{"RGBPoints": [0, 0, 0, 0], "Points": [0, 1.5, 0.5, 0]}])",
        {"\"Points\"", "alpha = 1.5", "[0, 1]"});
    bad("colour.json", R"([{"RGBPoints": [0, 0, 2, 0]}])", {"\"RGBPoints\"", "green = 2"});
    bad("norgb.json", R"([{"Name": "n", "Points": [0, 1, 0.5, 0]}])", {"RGBPoints"});
    bad("empty.json", "[]", {"empty"});
    bad("string.json", R"([{"RGBPoints": [0, "a", 0, 0]}])", {"RGBPoints", "not a number"});
    bad("space.json", R"([{"ColorSpace": "Lab/CIEDE2000", "RGBPoints": [0, 0, 0, 0]}])",
        {"ColorSpace", "Lab/CIEDE2000", "Step"});
    bad("log.json", R"([{"UseLogScale": true, "RGBPoints": [1, 0, 0, 0, 10, 1, 1, 1]}])",
        {"UseLogScale"});
    bad("nan.json", R"([{"NanColor": [1, 2, 0], "RGBPoints": [0, 0, 0, 0]}])",
        {"NanColor", "[0, 1]"});
    bad("names.json",
        R"([{"Name": "alpha", "RGBPoints": [0, 0, 0, 0]}, {"Name": "beta", "RGBPoints": [0, 0, 0, 0]}])",
        {"no preset named 'gamma'", "'alpha', 'beta'"}, "gamma");
    requireInputError([&] { readParaViewTransferFunction(dir / "absent.json"); },
                      {"absent.json", "cannot open"});
    requireInputError([&] { loadTransferFunction((dir / "absent.json").string()); },
                      {"absent.json"});
}

// ---------------------------------------------------------------------------------------------
// Built-ins.

TEST_CASE("built-in presets", "[tf][builtin]") {
    const auto names = builtinTransferFunctionNames();
    for (const char* required :
         {"grey", "ct-bone", "ct-skin", "bonsai", "backpack", "teapot", "head", "scene"})
        CHECK(std::find(names.begin(), names.end(), required) != names.end());

    for (const auto& name : names) {
        INFO(name);
        const auto tf = loadTransferFunction(name);
        CHECK(tf.name == name);
        CHECK(tf.domain == TfDomain::Normalized);
        const auto t = tf.table(kTransferTableSize);
        CHECK(t[0].a == 0.0f); // air is empty in every preset
        for (const auto& e : t) {
            CHECK(e.a >= 0.0f);
            CHECK(e.a <= 1.0f);
            CHECK(e.r >= 0.0f);
            CHECK(e.r <= 1.0f);
        }
        float maxAlpha = 0.0f;
        for (const auto& e : t)
            maxAlpha = std::max(maxAlpha, e.a);
        CHECK(maxAlpha >= 0.3f);
    }

    SECTION("the scene's three materials are distinct and f < 0.15 is empty") {
        const auto tf = builtinTransferFunction("scene");
        const auto t = tf.table(kTransferTableSize);
        const auto at = [&](double f) {
            return t[std::size_t(std::lround(f * (kTransferTableSize - 1)))];
        };
        for (int i = 0; i * 1.0 / (kTransferTableSize - 1) < 0.15; ++i)
            CHECK(t[std::size_t(i)].a == 0.0f);
        const glm::vec4 soft = at(0.35), medium = at(0.6), hard = at(0.85);
        for (const auto& m : {soft, medium, hard}) {
            CHECK(m.a >= 0.3f);
            CHECK(m.a <= 0.9f);
        }
        CHECK(soft.a < medium.a);
        CHECK(medium.a < hard.a);
        CHECK(glm::length(glm::vec3(soft) - glm::vec3(medium)) > 0.2f);
        CHECK(glm::length(glm::vec3(medium) - glm::vec3(hard)) > 0.2f);
        CHECK(glm::length(glm::vec3(soft) - glm::vec3(hard)) > 0.2f);
    }

    requireInputError([] { builtinTransferFunction("rainbow"); },
                      {"rainbow", "grey", "ct-bone", "scene"});
    requireInputError([] { loadTransferFunction("no-such-preset"); }, {"no-such-preset", "bonsai"});
}

TEST_CASE("a number too large for a double is an input error and no crash", "[tf]") {
    // Found by fuzz_tf_json: nlohmann throws out_of_range (406), not parse_error.
    const auto dir = keylight::test::scratchDir("tf_number_overflow");
    const auto path = dir / "overflow.json";
    std::ofstream(path) << R"({"RGBPoints":[0,0,0,0,1e99999,1,1,1]})";
    try {
        keylight::readParaViewTransferFunction(path);
        FAIL("no error for an overflowing number");
    } catch (const keylight::InputError& e) {
        CHECK(std::string(e.what()).find("overflow.json") != std::string::npos);
    }
}
