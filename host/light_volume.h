#pragma once
// Host side of the light sweep (kernels/light_propagation.cl; M10-M15, docs/model.md).
#include "common/params.h"
#include "host/device.h"
#include "kernels/shared_types.clh"

#include <glm/glm.hpp>
#include <vector>

namespace keylight {

/// The sweep's geometry for a data grid and key light: which axis, in which order, which offsets.
struct SweepPlan {
    glm::ivec3 lightDims{0};
    int axisK = 0, axisU = 1, axisV = 2;
    int firstSlice = 0;     ///< k-index of the entry slice
    int direction = 1;      ///< +1 increasing k-index, -1 decreasing
    glm::dvec2 offset{0.0}; ///< (o_u, o_v) in cells per slice
    double pathRatio = 1.0; ///< Delta_l / Delta0
    double weight = 1.0;    ///< share W_k of this sweep in the light volume (axis blending)
    LightParams params{};   ///< everything but the slice indices and the blending flag
};

/// Plans the single sweep along the dominant axis (M11, M14), ignoring params.axisBlend; throws
/// InputError if the light direction is zero or not finite.
SweepPlan planSweep(glm::ivec3 dataDims, glm::dvec3 spacing, const KeyLight& light,
                    const LightVolumeParams& params, int transferSize);

/// The sweeps whose weighted sum is the light volume: planSweep's alone, or with
/// params.axisBlend one per axis of non-zero weight (docs/model.md "Axis blending"), weights
/// summing to 1, in increasing axis order.
std::vector<SweepPlan> planSweeps(glm::ivec3 dataDims, glm::dvec3 spacing, const KeyLight& light,
                                  const LightVolumeParams& params, int transferSize);

/// Axis-blending weights W_i for an index-space light direction (zero where an axis is not swept).
glm::dvec3 axisBlendWeights(glm::dvec3 indexDirection);

class LightPropagationKernels {
public:
    /// lanes: the CPU variant (kernels/light_sweep_lanes.cl, eight cells per work-item, planar
    /// slices); needs buffer sampling and fewer than 2^31 voxels. Same numbers within rounding.
    LightPropagationKernels(ClContext& ctx, bool rdrs10, bool skipEmpty, bool lanes);
    /// Slots of the slice ring: a sweep along x keeps this many slices before light_flush writes
    /// them into the volume as runs of consecutive x (kernels/light_propagation.cl).
    static constexpr int kRingSlots = 16;
    /// Runs the whole sweep into `light` (m.x*m.y*m.z float4). ring: kRingSlots*(m_u*m_v + 16)
    /// float4; product: at least (m_u+2)*(m_v+2) + 16 float4.
    /// occupancy: one byte per brick (empty-space skipping), bricks its size. accumulate: add
    /// plan.weight times this sweep's light to `light` instead of overwriting it.
    void sweep(const SweepPlan& plan, bool accumulate, const cl::Memory& volume,
               const cl::Buffer& transfer, const cl::Buffer& occupancy, glm::ivec3 bricks,
               const cl::Buffer& ring, const cl::Buffer& product, const cl::Buffer& light);

private:
    ClContext& ctx_;
    bool lanes_;
    cl::Kernel entry_, transmit_, gather_, flush_;
};

} // namespace keylight
