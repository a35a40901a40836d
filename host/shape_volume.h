#pragma once
// Host wrapper of kernels/shape_filter.cl (M6, M7).
#include "host/device.h"
#include "host/storage.h"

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

    /// g stored as `storage` (half or 8-bit) straight from the filter, without its float copy
    /// (the lane kernel only; issue 13): the same bytes as the filter then ShapePackKernel.
    /// Byte needs the window, which range() gives without storing g (the same as
    /// ShapeRangeKernel over the float g).
    void stored(const cl::Buffer& f, const cl::Buffer& out, glm::ivec3 n, Storage storage,
                const ByteWindow& window = {});
    ByteWindow range(const cl::Buffer& f, glm::ivec3 n);

private:
    ClContext& ctx_;
    bool lanes_;
    std::string dataOptions_;
    cl::Kernel kernel_;
    void enqueue(cl::Kernel& kernel, const char* name, const cl::Buffer& f, const cl::Buffer& out,
                 glm::ivec3 n, cl_float2 window);
    cl::Kernel variant(const std::string& define);
};

} // namespace keylight
