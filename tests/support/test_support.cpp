#include "tests/support/test_support.h"

#include <cstdio>
#include <cstdlib>

namespace keylight::test {

std::optional<std::filesystem::path> datasetsDir() {
    std::filesystem::path dir = KEYLIGHT_DATASETS_DIR;
    if (const char* env = std::getenv("KEYLIGHT_DATASETS"))
        dir = env;
    std::error_code ec;
    if (std::filesystem::is_directory(dir, ec))
        return dir;
    return std::nullopt;
}

std::optional<std::filesystem::path> datasetPath(const std::string& name) {
    auto dir = datasetsDir();
    if (!dir)
        return std::nullopt;
    auto path = *dir / name / (name + ".nhdr");
    std::error_code ec;
    if (!std::filesystem::exists(path, ec))
        return std::nullopt;
    return path;
}

void skipTest(const std::string& reason) {
    std::printf("SKIPPED: %s\n", reason.c_str());
    std::fflush(stdout);
    std::_Exit(77);
}

std::filesystem::path scratchDir(const std::string& testName) {
    // One ctest entry per variant runs the same test case, possibly at the same time: each
    // variant gets its own directory, or one would delete the other's files.
    std::string name = testName;
    for (const char* variable :
         {"POCL_WORK_GROUP_METHOD", "KEYLIGHT_SAMPLING", "KEYLIGHT_TEST_DATASET",
          "KEYLIGHT_TEST_LANES", "KEYLIGHT_TEST_SKIP"})
        if (const char* value = std::getenv(variable); value && *value)
            name += std::string("_") + value;
    auto dir = std::filesystem::path(KEYLIGHT_BINARY_DIR) / "test_scratch" / name;
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    return dir;
}

} // namespace keylight::test
