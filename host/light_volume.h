#pragma once
// Host side of the light sweep (kernels/light_sweep.cl; M10-M15, docs/model.md).
#include "common/params.h"
#include "host/device.h"
#include "kernels/shared_types.clh"

#include <algorithm>
#include <cstddef>
#include <functional>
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

/// The light volume's layout as cell strides along x, y, z: x fastest, (1, m.x, m.x * m.y), which
/// planSweep and planSweeps put in params.lightStride, images and the distributed ranks use.
glm::ivec3 xFastestStrides(glm::ivec3 m);

/// The layout that follows the sweeps (buffer devices; kernels/light_sweep.cl): for a single
/// sweep the sweep's own order, k slowest, then v, then u, so that every slice is one contiguous
/// block of the volume; for a blend of two sweeps the third axis fastest (both sweeps' u), the
/// first sweep's axis slowest; for three sweeps x fastest (xFastestStrides), the sweep along x
/// storing through the ring as runs of x.
glm::ivec3 sweepStrides(const std::vector<SweepPlan>& plans);

/// Voxel strides along x, y, z of the data slices a sweep with u = fast reads at light scale 1:
/// the data itself (x fastest) for fast 0, else its transpose() with y (1: y, z, x) or z (2: z,
/// x, y) fastest.
glm::ivec3 dataSliceStrides(int fast, glm::ivec3 n);

/// Exchanges a plan's lateral axes u and v (with the slice sizes, offsets and tap weights): the
/// same sweep, its slices walked with v fastest.
void swapLateralAxes(SweepPlan& plan);

/// Puts strides (a permutation layout of plans' light grid) into every plan's params and makes
/// u the layout's fastest axis where that is one of a plan's lateral axes.
void setLightStrides(std::vector<SweepPlan>& plans, glm::ivec3 strides);

/// Axis-blending weights W_i for an index-space light direction (zero where an axis is not swept).
glm::dvec3 axisBlendWeights(glm::dvec3 indexDirection);

/// The transfer table's clear ends (LightParams::clear): x, the largest table coordinate with
/// alpha <= 0 on all of [0, x] (-1 if alpha(0) > 0); y, the smallest with alpha <= 0 on all of
/// [y, N - 1] (N if alpha(N - 1) > 0). A tap whose scalar lies there has tau = 1 exactly.
glm::vec2 clearEnds(const std::vector<glm::vec4>& table);

/// What a distributed sweep (host/distributed.*) changes in LightPropagationKernels::sweep: the
/// light entering the first slice instead of I, and a call after each slice. A ring slot is four
/// planes (r, g, b, d) of m_u * m_v floats, each plane followed by kSlicePadding floats.
struct SweepBoundary {
    /// The entry slice's (S, d) in that planar layout, 4 * m_u * m_v floats without the padding,
    /// written into the ring only: the light volume's entry slice is left as it is (a distributed
    /// rank's entry slice is a ghost layer its ray cast never samples). Null: I and d = 1 in the
    /// ring and the volume (light_entry).
    const std::vector<float>* entry = nullptr;
    /// Called after slice `step` (0: the entry slice) has been enqueued, with the ring slot that
    /// holds it; it may read the slot and overwrite rows of it before the next slice reads them.
    std::function<void(int step, const cl::Buffer& ring, int slot)> afterSlice;
};

/// The 8-bit light written by the sweep itself (LightPropagationKernels::sweep): the uchar4
/// per cell that storage.cl's light_pack_byte would make from the float light, in its layout.
struct SweepPack {
    const cl::Buffer* cells = nullptr; ///< m.x * m.y * m.z uchar4
    cl_float4 inverse{};               ///< lightByteInverse() of the intensity
};

class LightPropagationKernels {
public:
    /// lanes: cells per work-item (KL_LANES of kernels/light_sweep.cl): 1 on GPUs and with
    /// images; kCpuLanes on CPU devices, which needs buffer sampling and fewer than 2^31 voxels.
    /// Same numbers within rounding.
    /// dataOptions: the data's stored type (host/device_data.h; empty: float f).
    LightPropagationKernels(ClContext& ctx, bool rdrs10, bool skipEmpty, int lanes,
                            const std::string& dataOptions = "");
    /// The lane width on CPU devices (AVX-512: one register of floats).
    static constexpr int kCpuLanes = 16;
    /// Rows of a slice per work-item of light_step, the one-enqueue-per-slice form used with
    /// lanes (kernels/light_sweep.cl): each strip also computes the product rows just above and
    /// below it, (R + 2) / R products per cell.
    static constexpr int kStepRows = 16;
    /// Padding of a ring or product slice in float4: its four planes of floats are each padded
    /// by KL_PAD = 32 floats (kernels/light_sweep.cl).
    static constexpr int kSlicePadding = 32;
    /// Slots of the slice ring: a sweep along x keeps this many slices before light_flush writes
    /// them into the volume as runs of consecutive x (kernels/light_sweep.cl).
    static constexpr int kRingSlots = 16;
    /// Bytes of one ring slot or of the product slice for a light grid m: the largest of the
    /// three extended slice planes plus the padding, in float4. The ring holds kRingSlots slots.
    static std::size_t slotBytes(glm::ivec3 m) {
        const std::size_t maxSlice = std::max({std::size_t(m.x + 2) * std::size_t(m.y + 2),
                                               std::size_t(m.x + 2) * std::size_t(m.z + 2),
                                               std::size_t(m.y + 2) * std::size_t(m.z + 2)});
        return (maxSlice + kSlicePadding) * 4 * sizeof(float);
    }
    /// Runs the whole sweep into `light` (m.x*m.y*m.z float4 in the layout
    /// plan.params.lightStride: where u is not its fastest axis, k must be). ring:
    /// kRingSlots*(m_u*m_v + kSlicePadding) float4; product: at least (m_u+2)*(m_v+2) +
    /// kSlicePadding float4. occupancy: one byte per brick (empty-space skipping), bricks its size.
    /// accumulate: add plan.weight times this sweep's light to `light` instead of overwriting it.
    /// pack.cells: store the light (with accumulate, the sum) in 8 bits there instead of in
    /// `light`; u must be the layout's fastest axis.
    /// slices: where the light grid is the data grid (scale 1) on buffers, the data the taps read
    /// slice by slice: the data buffer along y or z, its transpose() along x; null: the general
    /// sampling of `volume` (with lanes at another light scale: `volume`'s planes, along x through
    /// a chunk of them with y fastest, the same numbers). clear: clearEnds() of the transfer table.
    void sweep(const SweepPlan& plan, bool accumulate, const cl::Memory& volume,
               const cl::Buffer* slices, const cl::Buffer& transfer, glm::vec2 clear,
               const cl::Buffer& occupancy, glm::ivec3 bricks, const cl::Buffer& ring,
               const cl::Buffer& product, const cl::Buffer& light,
               const SweepBoundary& boundary = {}, const SweepPack& pack = {});
    /// The data buffer in the layout dataSliceStrides(fast) (`out`: the same number of values),
    /// fast 1 (y) or 2 (z): the taps of sweeps whose u is that axis read it at light scale 1.
    void transpose(const cl::Buffer& data, glm::ivec3 dims, const cl::Buffer& out, int fast);

    /// A sweep along x at a light scale other than 1 with lanes reads its taps from a chunk of
    /// this many data planes along x, y fastest (kernels/light_sweep.cl's
    /// light_transpose_planes): kChunkRowBytes per (y, z) row, at least 8 planes, at most n.x.
    static int chunkPlanes(int nx, std::size_t dataBytesPerVoxel);
    static constexpr std::size_t kChunkRowBytes = 64;

private:
    ClContext& ctx_;
    int lanes_;
    std::size_t dataBytes_ = 4; ///< the data's bytes per voxel on the device
    cl::Kernel entry_, transmit_, gather_, step_, flush_, transpose_, transposePlanes_;
    cl::Buffer chunk_;   ///< data planes along x, y fastest (scaled sweeps along x; one sweep)
    cl::Buffer scratch_; ///< light_step's product rows, one block per strip
    std::size_t scratchBytes_ = 0;
};

} // namespace keylight
