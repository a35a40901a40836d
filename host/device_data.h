#pragma once
// The data volume on the device in its file's type (issue 13): uint8, uint16 and int16 voxels are
// uploaded as stored and normalized to f by the kernels at every load (kernels/data.clh), through
// the M2 window [lo, hi]: f = clamp(fma(v, scale, offset), 0, 1) in float, scale = 1 / (hi - lo),
// offset = -lo / (hi - lo). Every other type (float32, float64, int8, int32, uint32), and every
// type on image devices, is normalized to float f on the host (common/volume.h normalize()) as
// before. The typed f agrees with the host's (double arithmetic, rounded once) within a few float
// ulps.
#include "common/volume.h"
#include "host/empty_space.h"

#include <cstddef>
#include <optional>
#include <string>

namespace keylight {

struct DeviceDataFormat {
    VoxelType type = VoxelType::Float32; ///< UInt8, UInt16 or Int16; Float32: float f
    float scale = 1.0f, offset = 0.0f;

    bool typed() const { return type != VoxelType::Float32; }
    std::size_t bytesPerVoxel() const { return typed() ? voxelSize(type) : sizeof(float); }
    /// The kernels' build options (-DKL_DATA_UINT8 -DKL_DATA_SCALE=... -DKL_DATA_OFFSET=...);
    /// empty for float f.
    std::string options() const;
    /// f of one stored value, exactly as the kernels compute it.
    float decode(float v) const;
};

/// The typed format for data of `type` under the window [lo, hi] (Volume::windowLo/Hi of
/// normalizedWindow()); nullopt where the data goes to the device as float f (other types, or
/// image sampling).
std::optional<DeviceDataFormat> typedDataFormat(VoxelType type, double lo, double hi, bool images);

/// The brick min/max grid (host/empty_space.h) of the data decoded as the kernels decode it.
MinMaxGrid buildMinMaxGrid(const RawVolume& raw, const DeviceDataFormat& format);

} // namespace keylight
