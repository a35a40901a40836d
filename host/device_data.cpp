#include "host/device_data.h"

#include "common/error.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>

namespace keylight {

namespace {
// A float as an exact OpenCL C literal (hexadecimal), in parentheses for a sign.
std::string floatLiteral(float v) {
    char text[64];
    std::snprintf(text, sizeof text, "(%af)", double(v));
    return text;
}

template <class T> MinMaxGrid minMaxOf(const RawVolume& raw, const DeviceDataFormat& format) {
    // host/empty_space.cpp's brick walk, in the stored type; decode is monotonic (scale > 0), so
    // the decoded min and max are the decoded values' min and max.
    const glm::ivec3 d = raw.dims;
    MinMaxGrid grid;
    grid.dims = (d + kBrickEdge - 1) / kBrickEdge;
    const std::size_t bricks = std::size_t(grid.dims.x) * grid.dims.y * grid.dims.z;
    std::vector<T> lo(bricks, std::numeric_limits<T>::max()),
        hi(bricks, std::numeric_limits<T>::lowest());
    std::vector<T> row(std::size_t(d.x));
    for (int z = 0; z < d.z; ++z) {
        const int bz0 = std::max(0, (z - 1) / kBrickEdge),
                  bz1 = std::min(grid.dims.z - 1, (z + 1) / kBrickEdge);
        for (int y = 0; y < d.y; ++y) {
            const int by0 = std::max(0, (y - 1) / kBrickEdge),
                      by1 = std::min(grid.dims.y - 1, (y + 1) / kBrickEdge);
            std::memcpy(row.data(),
                        raw.bytes.data() + ((std::size_t(z) * d.y + y) * d.x) * sizeof(T),
                        row.size() * sizeof(T));
            for (int bx = 0; bx < grid.dims.x; ++bx) {
                const int x0 = std::max(0, bx * kBrickEdge - 1);
                const int x1 = std::min(d.x, (bx + 1) * kBrickEdge + 1);
                T l = row[x0], h = row[x0];
                for (int x = x0 + 1; x < x1; ++x) {
                    l = std::min(l, row[x]);
                    h = std::max(h, row[x]);
                }
                for (int bz = bz0; bz <= bz1; ++bz)
                    for (int by = by0; by <= by1; ++by) {
                        const std::size_t b =
                            (std::size_t(bz) * grid.dims.y + by) * grid.dims.x + bx;
                        lo[b] = std::min(lo[b], l);
                        hi[b] = std::max(hi[b], h);
                    }
            }
        }
    }
    grid.minMax.resize(bricks);
    for (std::size_t b = 0; b < bricks; ++b)
        grid.minMax[b] = {format.decode(float(lo[b])), format.decode(float(hi[b]))};
    return grid;
}
} // namespace

std::string DeviceDataFormat::options() const {
    const char* name = type == VoxelType::UInt8    ? "-DKL_DATA_UINT8"
                       : type == VoxelType::UInt16 ? "-DKL_DATA_UINT16"
                       : type == VoxelType::Int16  ? "-DKL_DATA_INT16"
                                                   : nullptr;
    if (!name)
        return "";
    return std::string(name) + " -DKL_DATA_SCALE=" + floatLiteral(scale) +
           " -DKL_DATA_OFFSET=" + floatLiteral(offset);
}

float DeviceDataFormat::decode(float v) const {
    return typed() ? std::clamp(std::fma(v, scale, offset), 0.0f, 1.0f) : v;
}

std::optional<DeviceDataFormat> typedDataFormat(VoxelType type, double lo, double hi, bool images) {
    if (images ||
        !(type == VoxelType::UInt8 || type == VoxelType::UInt16 || type == VoxelType::Int16))
        return std::nullopt;
    KEYLIGHT_CHECK(std::isfinite(lo) && std::isfinite(hi) && lo < hi,
                   "the data window must be finite with lo < hi");
    DeviceDataFormat f;
    f.type = type;
    f.scale = float(1.0 / (hi - lo));
    f.offset = float(-lo / (hi - lo));
    return f;
}

MinMaxGrid buildMinMaxGrid(const RawVolume& raw, const DeviceDataFormat& format) {
    KEYLIGHT_CHECK(raw.type == format.type && format.typed(),
                   "buildMinMaxGrid: the data's type is not the device format's");
    KEYLIGHT_CHECK(raw.bytes.size() == raw.voxelCount() * voxelSize(raw.type),
                   "buildMinMaxGrid: the data's size disagrees with its dimensions");
    switch (raw.type) {
    case VoxelType::UInt8:
        return minMaxOf<std::uint8_t>(raw, format);
    case VoxelType::UInt16:
        return minMaxOf<std::uint16_t>(raw, format);
    default:
        return minMaxOf<std::int16_t>(raw, format);
    }
}

} // namespace keylight
