#pragma once
// Host wrapper of kernels/shape_filter.cl (M6, M7).
#include "host/device.h"

#include <glm/glm.hpp>
#include <string>

namespace keylight {

class ShapeFilterKernel {
public:
    /// lanes: shape_filter_lanes with KL_LANES kLanes (CPU devices), else shape_filter.
    /// dataOptions: the data's stored type (host/device_data.h; empty: float f).
    explicit ShapeFilterKernel(ClContext& ctx, bool lanes = false,
                               const std::string& dataOptions = "");
    static constexpr int kLanes = 16;
    /// g = 27 f - sum of 26 neighbours over the n-voxel grid; both buffers n.x*n.y*n.z floats.
    void operator()(const cl::Buffer& f, const cl::Buffer& g, glm::ivec3 n);

private:
    ClContext& ctx_;
    bool lanes_;
    cl::Kernel kernel_;
};

} // namespace keylight
