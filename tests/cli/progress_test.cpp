// `keylight render` reports its long stages on stderr (a line each when stderr is no terminal),
// and nothing with --quiet.
#include "tests/support/test_support.h"

#include <catch2/catch.hpp>
#include <cstdlib>
#include <fstream>
#include <string>
#include <sys/wait.h>

namespace fs = std::filesystem;

namespace {

std::string readText(const fs::path& path) {
    std::ifstream in(path);
    return std::string(std::istreambuf_iterator<char>(in), {});
}

int render(const fs::path& dir, const std::string& name, const std::string& extra) {
    const std::string cmd = std::string(KEYLIGHT_BINARY) +
                            " render --scene-size 32 --size 48x40 --force -o '" +
                            (dir / (name + ".png")).string() + "'" + extra + " 2> '" +
                            (dir / (name + ".err")).string() + "'";
    const int status = std::system(cmd.c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

} // namespace

TEST_CASE("render reports the shape pre-pass and the light sweep, and nothing with --quiet",
          "[cli][progress]") {
    const fs::path dir = keylight::test::scratchDir("cli_progress");
    REQUIRE(render(dir, "lines", "") == 0);
    const std::string lines = readText(dir / "lines.err");
    INFO(lines);
    CHECK(lines.find("keylight: shape pre-pass: ") != std::string::npos);
    CHECK(lines.find("keylight: light sweep: ") != std::string::npos);
    CHECK(lines.find('\r') == std::string::npos); // a file gets lines, not a bar

    REQUIRE(render(dir, "quiet", " --quiet") == 0);
    const std::string quiet = readText(dir / "quiet.err");
    INFO(quiet);
    CHECK(quiet.find("pre-pass") == std::string::npos);
    CHECK(quiet.find("light sweep") == std::string::npos);
    CHECK(quiet.find("wrote") != std::string::npos); // the result is still reported
}
