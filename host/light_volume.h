#pragma once
// Host side of the light sweep (kernels/light_propagation.cl; M10-M15, docs/model.md).
#include "common/params.h"
#include "host/device.h"
#include "kernels/shared_types.clh"

#include <glm/glm.hpp>

namespace keylight {

/// The sweep's geometry for a data grid and key light: which axis, in which order, which offsets.
struct SweepPlan {
    glm::ivec3 lightDims{0};
    int axisK = 0, axisU = 1, axisV = 2;
    int firstSlice = 0;     ///< k-index of the entry slice
    int direction = 1;      ///< +1 increasing k-index, -1 decreasing
    glm::dvec2 offset{0.0}; ///< (o_u, o_v) in cells per slice
    double pathRatio = 1.0; ///< Delta_l / Delta0
    LightParams params{};   ///< everything but the slice indices
};

/// Plans the sweep (M11, M14); throws InputError if the light direction is zero or not finite.
SweepPlan planSweep(glm::ivec3 dataDims, glm::dvec3 spacing, const KeyLight& light,
                    const LightVolumeParams& params, int transferSize);

class LightPropagationKernels {
public:
    LightPropagationKernels(ClContext& ctx, bool rdrs10, bool skipEmpty);
    /// Runs the whole sweep into `light` (m.x*m.y*m.z float4). slices: two buffers of at least
    /// m_u*m_v float4; product: at least (m_u+2)*(m_v+2) float4.
    /// occupancy: one byte per brick (empty-space skipping), bricks its size.
    void sweep(const SweepPlan& plan, const cl::Memory& volume, const cl::Buffer& transfer,
               const cl::Buffer& occupancy, glm::ivec3 bricks, cl::Buffer slices[2],
               const cl::Buffer& product, const cl::Buffer& light);

private:
    ClContext& ctx_;
    cl::Kernel entry_, transmit_, gather_;
};

} // namespace keylight
