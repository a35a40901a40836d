#include "common/storage.h"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace keylight {

std::uint16_t floatToHalf(float value) {
    std::uint32_t x = 0;
    std::memcpy(&x, &value, sizeof x);
    const auto sign = std::uint16_t((x >> 16) & 0x8000u);
    const std::uint32_t bits = x & 0x7fffffffu;
    if (bits >= 0x7f800000u) // inf, or NaN (kept quiet)
        return std::uint16_t(sign | 0x7c00u | (bits > 0x7f800000u ? 0x200u : 0u));
    if (bits >= 0x477ff000u) // 65520 and above round to infinity
        return std::uint16_t(sign | 0x7c00u);
    if (bits < 0x38800000u) // below 2^-14: a subnormal half in units of 2^-24 (exact scaling)
        return std::uint16_t(sign | std::uint16_t(std::nearbyint(std::fabs(value) * 16777216.0f)));
    // Normal: rebias the exponent (127 -> 15), keep 10 mantissa bits, round to nearest even. A
    // carry out of the mantissa correctly bumps the exponent.
    std::uint32_t h = (bits - 0x38000000u) >> 13;
    const std::uint32_t rest = bits & 0x1fffu;
    if (rest > 0x1000u || (rest == 0x1000u && (h & 1u)))
        ++h;
    return std::uint16_t(sign | h);
}

float halfToFloat(std::uint16_t h) {
    const std::uint32_t sign = std::uint32_t(h & 0x8000u) << 16;
    const std::uint32_t exponent = (h >> 10) & 0x1fu, mantissa = h & 0x3ffu;
    if (exponent == 0) { // zero or subnormal: mantissa * 2^-24
        const float v = std::ldexp(float(mantissa), -24);
        return sign ? -v : v;
    }
    std::uint32_t bits = 0;
    if (exponent == 31)
        bits = sign | 0x7f800000u | (mantissa << 13);
    else
        bits = sign | ((exponent + 112u) << 23) | (mantissa << 13);
    float v = 0.0f;
    std::memcpy(&v, &bits, sizeof v);
    return v;
}

double halfBound(double v) {
    return std::ldexp(std::abs(v), -11) + std::ldexp(1.0, -25);
}

double ByteWindow::bound() const {
    // The encode computes (g - lo) * (255 / (hi - lo)) in float and the decode fma(v, step, lo):
    // a few float ulps of the window's magnitude on top of the half step.
    const double magnitude = std::max(std::abs(double(lo)), std::abs(double(hi)));
    return 0.5 * step() * (1.0 + 2e-4) + 2.0 * magnitude * std::ldexp(1.0, -24);
}

float ByteWindow::decode(std::uint8_t v) const {
    return std::fma(float(v), float(step()), lo);
}

float decodeLightByte(std::uint8_t v, float intensity) {
    return float(v) * float(double(intensity) / 255.0);
}

double lightByteBound(double intensity) {
    return intensity / 510.0 * (1.0 + 2e-4) + 2.0 * intensity * std::ldexp(1.0, -24);
}

} // namespace keylight
