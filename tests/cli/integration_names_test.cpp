// The integration names a user types or saves (issue 12): riemann, preintegrated, split, and
// split-box, split's name from before it took the box's ends, accepted as split everywhere: the
// name parser all of --integration (render, view, bench, the Python module) goes through, saved
// views, and the real binary.
#include "common/params.h"
#include "common/view_state.h"
#include "tests/support/test_support.h"

#include <catch2/catch.hpp>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <sys/wait.h>

namespace fs = std::filesystem;
using namespace keylight;

namespace {

std::string readBytes(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
}

// `keylight render` of the small built-in scene with the reference renderer; the float image.
int render(const fs::path& dir, const std::string& name, const std::string& extra) {
    const std::string cmd =
        std::string(KEYLIGHT_BINARY) +
        " render --backend reference --scene-size 16 --size 12x10 --mode GI+L+O --step 1 --quiet "
        "--force -o '" +
        (dir / (name + ".png")).string() + "' --float '" + (dir / (name + ".pfm")).string() + "'" +
        extra + " 2> '" + (dir / (name + ".err")).string() + "'";
    const int status = std::system(cmd.c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

} // namespace

TEST_CASE("the integration names, and split-box for split", "[cli][integration]") {
    CHECK(allIntegrations().size() == 3);
    for (Integration i : allIntegrations()) {
        CHECK(parseIntegration(integrationName(i)) == i);
        CHECK(std::string(integrationChoices()).find(integrationName(i)) != std::string::npos);
    }
    CHECK(std::string(integrationName(Integration::Split)) == "split");
    CHECK(parseIntegration("split-box") == Integration::Split);
    CHECK(parseIntegration("Split-Box") == Integration::Split);
    CHECK(parseIntegration("SPLIT") == Integration::Split);
    CHECK_FALSE(parseIntegration("splitbox").has_value());
    CHECK_FALSE(parseIntegration("split-").has_value());
    CHECK_FALSE(parseIntegration("").has_value());
}

TEST_CASE("a saved view with split-box loads as split and is saved as split",
          "[cli][integration]") {
    const ViewState v = viewFromJson(nlohmann::json::parse(R"({"integration": "split-box"})"), "v");
    CHECK(v.params.integration == Integration::Split);
    CHECK(viewToJson(v)["integration"] == "split");
    // An unknown name is refused with the field and every choice in the message.
    try {
        viewFromJson(nlohmann::json::parse(R"({"integration": "simpson"})"), "v.json");
        FAIL("an unknown integration was accepted");
    } catch (const std::exception& e) {
        const std::string what = e.what();
        INFO(what);
        CHECK(what.find("integration") != std::string::npos);
        CHECK(what.find("simpson") != std::string::npos);
        for (Integration i : allIntegrations())
            CHECK(what.find(integrationName(i)) != std::string::npos);
    }
}

TEST_CASE("render --integration split-box renders split's image", "[cli][integration]") {
    const fs::path dir = keylight::test::scratchDir("cli_integration_names");
    REQUIRE(render(dir, "split", " --integration split") == 0);
    REQUIRE(render(dir, "split-box", " --integration split-box") == 0);
    REQUIRE(render(dir, "riemann", " --integration riemann") == 0);
    const std::string split = readBytes(dir / "split.pfm");
    REQUIRE(split.size() > 12 * 10 * 12);
    CHECK(readBytes(dir / "split-box.pfm") == split);
    CHECK(readBytes(dir / "riemann.pfm") != split); // the flag reaches the renderer
    // A saved view naming split-box, through --view.
    {
        std::ofstream view(dir / "v.json");
        view << R"({"integration": "split-box", "step": 1})";
    }
    REQUIRE(render(dir, "view", " --view '" + (dir / "v.json").string() + "'") == 0);
    CHECK(readBytes(dir / "view.pfm") == split);
}
