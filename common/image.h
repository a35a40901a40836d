#pragma once
// Float RGB images (M23) and their files: PNG (8-bit, clamped) and PFM (float).
#include <filesystem>
#include <vector>

namespace keylight {

/// Linear RGB, 3 floats per pixel, row 0 at the top, x fastest.
struct Image {
    int width = 0;
    int height = 0;
    std::vector<float> rgb;

    Image() = default;
    Image(int w, int h) : width(w), height(h), rgb(std::size_t(w) * std::size_t(h) * 3, 0.0f) {}
    float* pixel(int x, int y) { return &rgb[(std::size_t(y) * std::size_t(width) + x) * 3]; }
    const float* pixel(int x, int y) const {
        return &rgb[(std::size_t(y) * std::size_t(width) + x) * 3];
    }
};

/// Writes by extension: .png (clamped to [0,1], 8 bits, no gamma) or .pfm (float). Throws
/// InputError naming the path if it cannot be written.
void writeImage(const std::filesystem::path& path, const Image& image);
/// Reads .png (to [0,1]) or .pfm. Throws InputError naming the path.
Image readImage(const std::filesystem::path& path);

} // namespace keylight
