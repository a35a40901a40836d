#pragma once
// Image comparison on float images (METHOD.md E3) and difference maps like the paper's Figs. 5d,
// 6c, 7c. The same code serves the tests and `keylight diff`.
#include "common/image.h"

#include <filesystem>
#include <string>

namespace keylight {

struct DiffMetrics {
    int width = 0;
    int height = 0;
    double maxAbs = 0;        ///< over all channels
    double meanAbs = 0;       ///< over all channels
    double rmse = 0;          ///< over all channels
    double psnr = 0;          ///< peak 1; +inf for identical images
    double ssim = 1;          ///< 11x11 Gaussian window, sigma 1.5, on luminance
    double threshold = 0;     ///< for overThreshold
    double overThreshold = 0; ///< share of pixels whose max-channel abs error exceeds threshold
};

/// Size first (InputError naming both sizes if they differ), then the metrics.
DiffMetrics compareImages(const Image& a, const Image& b, double threshold = 1.0 / 255.0);
/// The metrics as a JSON object (psnr "inf" as a large number 999).
std::string metricsToJson(const DiffMetrics& metrics);

/// |a - b| per pixel (max over channels), times amplify, colour-mapped (OpenCV colormap), to PNG.
void writeAbsDiffMap(const std::filesystem::path& path, const Image& a, const Image& b,
                     double amplify);
/// Signed luminance difference: green where b is darker than a (Fig. 7c's "covered by hard
/// shadow"), magenta where lighter, over a grey copy of a; amplified.
void writeSignedDiffMap(const std::filesystem::path& path, const Image& a, const Image& b,
                        double amplify);

} // namespace keylight
