#include "common/volume.h"

#include "common/error.h"
#include "common/progress.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <sstream>
#include <type_traits>

namespace keylight {

std::size_t voxelSize(VoxelType type) {
    switch (type) {
    case VoxelType::Int8:
    case VoxelType::UInt8:
        return 1;
    case VoxelType::Int16:
    case VoxelType::UInt16:
        return 2;
    case VoxelType::Int32:
    case VoxelType::UInt32:
    case VoxelType::Float32:
        return 4;
    case VoxelType::Float64:
        return 8;
    }
    return 1;
}

const char* voxelTypeName(VoxelType type) {
    switch (type) {
    case VoxelType::Int8:
        return "int8";
    case VoxelType::UInt8:
        return "uint8";
    case VoxelType::Int16:
        return "int16";
    case VoxelType::UInt16:
        return "uint16";
    case VoxelType::Int32:
        return "int32";
    case VoxelType::UInt32:
        return "uint32";
    case VoxelType::Float32:
        return "float32";
    case VoxelType::Float64:
        return "float64";
    }
    return "?";
}

std::string voxelTypeList() {
    std::string list;
    for (VoxelType t : kVoxelTypes)
        list += (list.empty() ? "" : ", ") + std::string(voxelTypeName(t));
    return list;
}

std::optional<VoxelType> parseVoxelType(const std::string& name) {
    for (VoxelType t : kVoxelTypes)
        if (name == voxelTypeName(t))
            return t;
    return std::nullopt;
}

namespace {

// memcpy instead of a cast: the byte vector has no alignment guarantee for wider types.
template <typename T> T load(const std::uint8_t* p) {
    T v;
    std::memcpy(&v, p, sizeof(T));
    return v;
}

// Calls f with a null pointer of the C++ type that holds `type`, so one template serves all eight.
template <typename F> decltype(auto) withType(VoxelType type, F&& f) {
    switch (type) {
    case VoxelType::Int8:
        return f(static_cast<std::int8_t*>(nullptr));
    case VoxelType::UInt8:
        return f(static_cast<std::uint8_t*>(nullptr));
    case VoxelType::Int16:
        return f(static_cast<std::int16_t*>(nullptr));
    case VoxelType::UInt16:
        return f(static_cast<std::uint16_t*>(nullptr));
    case VoxelType::Int32:
        return f(static_cast<std::int32_t*>(nullptr));
    case VoxelType::UInt32:
        return f(static_cast<std::uint32_t*>(nullptr));
    case VoxelType::Float32:
        return f(static_cast<float*>(nullptr));
    case VoxelType::Float64:
        return f(static_cast<double*>(nullptr));
    }
    return f(static_cast<std::uint8_t*>(nullptr));
}

template <typename T> void minMax(const std::uint8_t* p, std::size_t n, double& lo, double& hi) {
    T mn = load<T>(p), mx = mn;
    for (std::size_t i = 1; i < n; ++i) {
        const T v = load<T>(p + i * sizeof(T));
        mn = std::min(mn, v);
        mx = std::max(mx, v);
    }
    lo = double(mn);
    hi = double(mx);
}

// A mask or label map: between 2 and kFewValues distinct values. (One value is a constant volume,
// which /255 renders as faithfully as anything.)
bool fewValuesUInt8(const std::vector<std::uint8_t>& bytes) {
    bool seen[256] = {};
    int distinct = 0;
    for (std::uint8_t b : bytes)
        if (!seen[b]) {
            seen[b] = true;
            if (++distinct > kFewValues)
                return false;
        }
    return distinct >= 2;
}

std::string describe(const RawVolume& raw) {
    return raw.source.empty() ? std::string("<volume in memory>") : raw.source;
}

} // namespace

double RawVolume::value(std::size_t i) const {
    const std::uint8_t* p = bytes.data() + i * voxelSize(type);
    return withType(type,
                    [p](auto* t) { return double(load<std::remove_pointer_t<decltype(t)>>(p)); });
}

namespace {
Volume normalizeImpl(const RawVolume& raw, std::optional<glm::dvec2> window, bool fill) {
    const std::size_t n = raw.voxelCount();
    KEYLIGHT_CHECK(n > 0, describe(raw) + " has no voxels");
    KEYLIGHT_CHECK(raw.bytes.size() == n * voxelSize(raw.type),
                   describe(raw) + ": " + std::to_string(raw.bytes.size()) + " bytes for " +
                       std::to_string(n) + " voxels of " + voxelTypeName(raw.type));

    const ProgressStage stage(fill ? "normalizing" : "checking the data");
    // M2: a NaN would poison every ray that touches it; name the voxel so the user can find it.
    if (raw.type == VoxelType::Float32 || raw.type == VoxelType::Float64) {
        for (std::size_t i = 0; i < n; ++i) {
            const double v = raw.value(i);
            if (!std::isfinite(v)) {
                const std::size_t nx = std::size_t(raw.dims.x), ny = std::size_t(raw.dims.y);
                std::ostringstream msg;
                msg << describe(raw) << ": voxel (x " << i % nx << ", y " << (i / nx) % ny << ", z "
                    << i / (nx * ny) << ") is " << (std::isnan(v) ? "NaN" : "infinite")
                    << "; float volumes must hold finite values only";
                throw InputError(msg.str());
            }
        }
    }

    double lo = 0.0, hi = 255.0;
    bool fromData = false;
    if (window) {
        lo = window->x;
        hi = window->y;
        if (!std::isfinite(lo) || !std::isfinite(hi) || !(lo < hi)) {
            std::ostringstream msg;
            msg << describe(raw) << ": window [" << lo << ", " << hi
                << "] is invalid; expected finite lo < hi";
            throw InputError(msg.str());
        }
    } else if (raw.type != VoxelType::UInt8 || fewValuesUInt8(raw.bytes)) {
        withType(raw.type, [&](auto* t) {
            minMax<std::remove_pointer_t<decltype(t)>>(raw.bytes.data(), n, lo, hi);
        });
        fromData = true;
        // A constant volume has no range to stretch: every voxel equals lo and maps to f = 0.
        // Widening hi keeps the window valid for the transfer-function mapping (x - lo)/(hi - lo).
        if (!(lo < hi))
            hi = lo + 1.0;
    }

    Volume vol;
    vol.dims = raw.dims;
    vol.spacing = raw.spacing;
    vol.orientation = raw.orientation;
    vol.origin = raw.origin;
    vol.space = raw.space;
    vol.windowLo = lo;
    vol.windowHi = hi;
    vol.windowFromData = fromData;
    vol.name = raw.source.empty() ? std::string("volume")
                                  : std::filesystem::path(raw.source).filename().string();
    if (!fill)
        return vol;
    vol.f.resize(n);
    // Divide rather than multiply by a reciprocal, so uint8 gives exactly v/255 (M2).
    // A float64 window as wide as [-DBL_MAX, DBL_MAX] overflows hi - lo; halving every term keeps
    // the quotient exact (a power of two) and finite.
    const double scale = std::isfinite(hi - lo) ? 1.0 : 0.5;
    const double lo2 = lo * scale, range = hi * scale - lo * scale;
    withType(raw.type, [&](auto* t) {
        using T = std::remove_pointer_t<decltype(t)>;
        const std::uint8_t* p = raw.bytes.data();
        // In pieces of 2^24 voxels, so that a long pass reports its progress (common/progress.h).
        for (std::size_t start = 0, piece = std::size_t(1) << 24; start < n; start += piece) {
            const std::size_t end = std::min(n, start + piece);
            for (std::size_t i = start; i < end; ++i) {
                const double v = double(load<T>(p + i * sizeof(T))) * scale;
                vol.f[i] = float(std::clamp((v - lo2) / range, 0.0, 1.0));
            }
            stage.update(double(end) / double(n));
        }
    });
    return vol;
}
} // namespace

Volume normalize(const RawVolume& raw, std::optional<glm::dvec2> window) {
    return normalizeImpl(raw, window, true);
}

Volume normalizedWindow(const RawVolume& raw, std::optional<glm::dvec2> window) {
    return normalizeImpl(raw, window, false);
}

WorldBox worldBox(const Volume& volume) {
    WorldBox box{glm::dvec3(std::numeric_limits<double>::infinity()),
                 glm::dvec3(-std::numeric_limits<double>::infinity())};
    for (int corner = 0; corner < 8; ++corner) {
        glm::dvec3 index; // in voxels from voxel 0's centre: a face of the first or last voxel
        for (int a = 0; a < 3; ++a)
            index[a] = (corner >> a) & 1 ? double(volume.dims[a]) - 0.5 : -0.5;
        const glm::dvec3 p = volume.origin + volume.orientation * (index * volume.spacing);
        box.lo = glm::min(box.lo, p);
        box.hi = glm::max(box.hi, p);
    }
    return box;
}

double obliqueDegrees(const Volume& volume) {
    double worst = 0.0;
    for (int k = 0; k < 3; ++k)
        worst = std::max(worst, std::acos(std::clamp(volume.orientation[k][k], -1.0, 1.0)));
    return worst * 180.0 / 3.14159265358979323846;
}

Volume makeVolume(glm::ivec3 dims, glm::dvec3 spacing, std::vector<float> f, std::string name) {
    KEYLIGHT_CHECK(dims.x > 0 && dims.y > 0 && dims.z > 0, name + ": dims must be positive");
    KEYLIGHT_CHECK(spacing.x > 0 && spacing.y > 0 && spacing.z > 0,
                   name + ": spacing must be positive");
    Volume vol;
    vol.dims = dims;
    vol.spacing = spacing;
    KEYLIGHT_CHECK(f.size() == vol.voxelCount(), name + ": " + std::to_string(f.size()) +
                                                     " values for " +
                                                     std::to_string(vol.voxelCount()) + " voxels");
    vol.f = std::move(f);
    vol.windowLo = 0.0;
    vol.windowHi = 1.0;
    vol.name = std::move(name);
    return vol;
}

Volume decimated(const Volume& full, int stride) {
    if (stride < 1)
        throw Error("decimated: stride " + std::to_string(stride) + " is not >= 1");
    Volume v = full;
    v.dims = (full.dims + stride - 1) / stride;
    v.spacing = full.spacing * double(stride);
    v.name = full.name + " /" + std::to_string(stride);
    v.f.assign(v.voxelCount(), 0.0f);
    for (int z = 0; z < v.dims.z; ++z)
        for (int y = 0; y < v.dims.y; ++y)
            for (int x = 0; x < v.dims.x; ++x)
                v.f[v.index(x, y, z)] = full.at(x * stride, y * stride, z * stride);
    return v;
}

} // namespace keylight
