#pragma once
// Shared pieces of the OpenCL-against-reference tests (METHOD.md E1).
#include "common/params.h"
#include "common/transfer_function.h"
#include "common/volume.h"
#include "common/volume_io.h"
#include "tests/support/test_support.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

namespace keylight::test {

/// A shared dataset, decimated by `stride` per axis so the double-precision reference stays
/// quick; spacing scales with the stride so the geometry is the same.
inline Volume loadDataset(const std::string& name, int stride = 1) {
    auto path = datasetPath(name);
    if (!path)
        skipTest("dataset " + name + " not found under ../shared/datasets (set KEYLIGHT_DATASETS)");
    const Volume full = normalize(readVolume(*path));
    return stride == 1 ? full : decimated(full, stride);
}

/// The dataset as stored, every stride-th voxel per axis (loadDataset's voxels before
/// normalization; keylight render uploads uint8 / uint16 / int16 so, host/device_data.h).
inline RawVolume loadRawDataset(const std::string& name, int stride = 1) {
    auto path = datasetPath(name);
    if (!path)
        skipTest("dataset " + name + " not found under ../shared/datasets (set KEYLIGHT_DATASETS)");
    RawVolume full = readVolume(*path);
    if (stride == 1)
        return full;
    RawVolume r = full;
    r.dims = (full.dims + stride - 1) / stride;
    r.spacing = full.spacing * double(stride);
    const std::size_t vs = voxelSize(full.type);
    r.bytes.assign(r.voxelCount() * vs, 0);
    std::size_t o = 0;
    for (int z = 0; z < r.dims.z; ++z)
        for (int y = 0; y < r.dims.y; ++y)
            for (int x = 0; x < r.dims.x; ++x, o += vs)
                std::memcpy(&r.bytes[o],
                            &full.bytes[((std::size_t(z) * stride * full.dims.y + y * stride) *
                                             full.dims.x +
                                         std::size_t(x) * stride) *
                                        vs],
                            vs);
    return r;
}

/// Largest absolute difference between two equally long sequences.
template <typename A, typename B> double maxAbsDiff(const A& a, const B& b) {
    double m = 0.0;
    for (std::size_t i = 0; i < a.size(); ++i)
        m = std::max(m, std::abs(double(a[i]) - double(b[i])));
    return m;
}

} // namespace keylight::test
