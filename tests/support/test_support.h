#pragma once
// Shared helpers for the test suite: where the datasets are, skipping with a reason.
#include "common/volume.h"

#include <filesystem>
#include <optional>
#include <string>

namespace keylight::test {

/// ../shared/datasets (or $KEYLIGHT_DATASETS), if it exists.
std::optional<std::filesystem::path> datasetsDir();
/// Path of a shared dataset's header (e.g. "bonsai_zfp8" -> .../bonsai_zfp8/bonsai_zfp8.nhdr), or
/// nullopt if the datasets are absent.
std::optional<std::filesystem::path> datasetPath(const std::string& name);
/// Prints the reason and exits with 77, which ctest reports as skipped.
[[noreturn]] void skipTest(const std::string& reason);
/// A fresh, empty scratch directory under the build tree for this test.
std::filesystem::path scratchDir(const std::string& testName);

} // namespace keylight::test
