#pragma once
// Golden images: reference_images/NAME.pfm from the reference renderer, with NAME.json beside it
// giving the parameters it was made with and the tolerances. Tests only read them; only
// scripts/approve_images writes them.
#include "compare/image_diff.h"

#include <filesystem>
#include <string>

namespace keylight {

struct GoldenTolerance {
    double minPsnr = 60.0;
    double maxAbs = 0.05;
    double threshold = 1.0 / 255.0;
    double maxOverThreshold = 0.001; ///< share of pixels allowed over threshold
};

struct GoldenCheck {
    bool passed = false;
    DiffMetrics metrics;
    GoldenTolerance tolerance;
    std::string message; ///< what failed, with the numbers, and where the images were written
};

/// Compares actual with goldenDir/NAME.pfm using the tolerances in goldenDir/NAME.json; on
/// failure writes NAME.expected.png, NAME.actual.png/.pfm and NAME.diff.png to failureDir.
GoldenCheck checkGolden(const std::string& name, const Image& actual,
                        const std::filesystem::path& goldenDir,
                        const std::filesystem::path& failureDir);

/// Reads the "tolerance" object of a sidecar (defaults for missing keys); InputError on bad JSON.
GoldenTolerance readTolerance(const std::filesystem::path& sidecar);

} // namespace keylight
