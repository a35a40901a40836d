#pragma once
// Host side of the stored formats of the light and g volumes (docs/model.md "Storage
// precision"): binary16 conversion, the 8-bit encodings and their quantization bounds. The
// kernels (kernels/storage.cl, storage.clh) encode and decode the same way; the host uses this
// to decode what the device stored, and tests and the benchmark use the bounds.
#include <cstdint>

namespace keylight {

/// The largest finite binary16 value: half storage of a light volume needs I <= this.
constexpr double kHalfMax = 65504.0;

/// IEEE binary16 bits of v, rounded to nearest even (as vstore_half_rte); beyond kHalfMax: inf.
std::uint16_t floatToHalf(float v);
/// The value of binary16 bits (exact).
float halfToFloat(std::uint16_t bits);
/// Largest |half(v) - v| for |v| <= kHalfMax: 2^-11 |v| (relative), plus 2^-25 for subnormals.
double halfBound(double v);

/// The 8-bit g encoding: v = round((g - lo) * 255 / (hi - lo)), g = lo + v * (hi - lo) / 255,
/// over the volume's own range [lo, hi] = [g_min, g_max] (no value saturates).
struct ByteWindow {
    float lo = 0.0f;
    float hi = 0.0f;
    /// Value of one code step; 0 for a constant volume (every code decodes to lo).
    double step() const { return hi > lo ? (double(hi) - double(lo)) / 255.0 : 0.0; }
    /// Quantization bound: half a step (plus the float rounding of the encode and decode).
    double bound() const;
    /// As the kernels decode it: fma(v, step, lo) in float.
    float decode(std::uint8_t v) const;
};

/// Decoded 8-bit light channel: v * I_c / 255 (I_c = 0 decodes to 0), as the kernels do it.
float decodeLightByte(std::uint8_t v, float intensity);
/// Quantization bound of 8-bit light: half a step, I_c / 510 (plus float rounding).
double lightByteBound(double intensity);

} // namespace keylight
