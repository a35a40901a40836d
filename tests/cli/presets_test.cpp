// `keylight presets [--json FILE]`: the names --tf accepts, and the presets of a ParaView file.
#include "tests/support/test_support.h"

#include <array>
#include <catch2/catch.hpp>
#include <cstdio>
#include <fstream>
#include <string>
#include <sys/wait.h>

namespace fs = std::filesystem;

namespace {

fs::path scratch() {
    static const fs::path dir = keylight::test::scratchDir("cli_presets");
    return dir;
}

struct Run {
    int code;
    std::string out, err;
};

Run runKeylight(const std::string& args) {
    const fs::path errFile = scratch() / "stderr.txt";
    const std::string cmd = std::string(KEYLIGHT_BINARY) + " " + args + " 2>" + errFile.string();
    Run r{};
    std::FILE* p = popen(cmd.c_str(), "r");
    REQUIRE(p);
    std::array<char, 4096> buf;
    while (std::size_t n = std::fread(buf.data(), 1, buf.size(), p))
        r.out.append(buf.data(), n);
    const int status = pclose(p);
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    std::ifstream e(errFile);
    r.err.assign(std::istreambuf_iterator<char>(e), {});
    return r;
}

int countLines(const std::string& text, const std::string& word) {
    int n = 0;
    std::size_t pos = 0;
    while ((pos = text.find(word, pos)) != std::string::npos) {
        ++n;
        pos += word.size();
    }
    return n;
}

} // namespace

TEST_CASE("keylight presets lists the built-ins and ParaView's continuous maps", "[cli][presets]") {
    const Run r = runKeylight("presets");
    INFO(r.err);
    REQUIRE(r.code == 0);
    CHECK(countLines(r.out, " built-in ") == 8);
    CHECK(countLines(r.out, " ParaView ") == 128);
    CHECK(r.out.find("'Viridis (matplotlib)'") != std::string::npos);
    CHECK(r.out.find("'KAAMS Step'") != std::string::npos);
    CHECK(r.out.find("Step               13") != std::string::npos);
}

TEST_CASE("keylight presets --json lists a file's presets and marks categorical ones",
          "[cli][presets]") {
    const fs::path dir = scratch();
    std::ofstream(dir / "mine.json") << R"([
  {"Name": "Set1", "IndexedColors": [1, 0, 0, 0, 1, 0]},
  {"Name": "ramp", "ColorSpace": "Lab", "RGBPoints": [0, 0, 0, 0, 5, 1, 1, 1],
   "Points": [0, 0, 0.5, 0, 2, 0.5, 0.5, 0, 5, 1, 0.5, 0]}
])";
    const Run r = runKeylight("presets --json " + (dir / "mine.json").string());
    INFO(r.err);
    REQUIRE(r.code == 0);
    CHECK(r.out.find("'Set1'") != std::string::npos);
    CHECK(r.out.find("categorical: not usable") != std::string::npos);
    CHECK(r.out.find(
              "'ramp'                                       file      Lab                 2  3") !=
          std::string::npos);
    CHECK(r.out.find("1 continuous presets") != std::string::npos);

    const Run bad = runKeylight("presets --json " + (dir / "absent.json").string());
    CHECK(bad.code == 1);
    CHECK(bad.out.empty());
    CHECK(bad.err.find("absent.json") != std::string::npos);
}
