// CLI batches (--turntable, --lights) share one Renderer: across frames nothing is re-uploaded or
// recomputed that METHOD.md's table says is unchanged. Counts come from --profile.
#include "tests/support/test_support.h"

#include <catch2/catch.hpp>
#include <cstdio>
#include <map>
#include <sstream>
#include <string>

namespace {

struct Profile {
    std::map<std::string, long> enqueues;
    long uploads = -1;
};

Profile runProfiled(const std::string& args, const std::string& output) {
    const std::string command = std::string("'") + KEYLIGHT_BINARY + "' render " + args + " -o '" +
                                output + "' --force --profile 2>/dev/null";
    FILE* pipe = popen(command.c_str(), "r");
    REQUIRE(pipe != nullptr);
    std::string text;
    char buffer[512];
    while (std::fgets(buffer, sizeof buffer, pipe))
        text += buffer;
    REQUIRE(pclose(pipe) == 0);
    Profile p;
    std::istringstream in(text);
    std::string line;
    while (std::getline(in, line)) {
        std::istringstream words(line);
        std::string name;
        long count = 0;
        if (line.rfind("uploads: ", 0) == 0)
            p.uploads = std::stol(line.substr(9));
        else if (words >> name >> count)
            p.enqueues[name] = count;
    }
    INFO(text);
    REQUIRE(p.uploads >= 0);
    return p;
}

} // namespace

TEST_CASE("a turntable runs the light sweep and the shape pre-pass once", "[batch]") {
    const auto dir = keylight::test::scratchDir("batch_turntable");
    const Profile p = runProfiled("--scene-size 32 --size 24x24 --turntable 5 --mode GI+L+O",
                                  (dir / "t.png").string());
    CHECK(p.enqueues.at("raycast") == 5);
    CHECK(p.enqueues.at("light_volume") == 1);
    // The default light (-1,-1,-1) is a corner diagonal: axis blending sweeps all three axes.
    CHECK(p.enqueues.at("light_entry") == 3);
    CHECK(p.enqueues.at("shape_filter") == 1);
    CHECK(p.uploads == 3); // volume, transfer table, brick occupancy: once each
    for (int i = 0; i < 5; ++i) {
        char name[32];
        std::snprintf(name, sizeof name, "t_%03d.png", i);
        CHECK(std::filesystem::exists(dir / name));
    }
}

TEST_CASE("a list of key lights builds one light volume per light and nothing else again",
          "[batch]") {
    const auto dir = keylight::test::scratchDir("batch_lights");
    const Profile p =
        runProfiled("--scene-size 32 --size 24x24 --lights '1,0,0;0,1,0;-1,-1,-1' --mode GI+O",
                    (dir / "l.png").string());
    CHECK(p.enqueues.at("raycast") == 3);
    CHECK(p.enqueues.at("light_volume") == 3);
    CHECK(p.enqueues.at("light_entry") == 1 + 1 + 3); // axis-aligned lights sweep once

    CHECK(p.enqueues.at("shape_filter") == 1);
    CHECK(p.uploads == 3);
}
