#pragma once
// The OpenCL renderer: keeps the data, g and light volumes on the device (host/device_volume.h)
// and recomputes exactly what METHOD.md's "what is recomputed when" table says a change needs.
#include "common/image.h"
#include "common/params.h"
#include "common/transfer_function.h"
#include "common/volume.h"
#include "host/device.h"
#include "host/device_data.h"
#include "host/device_volume.h"
#include "host/empty_space.h"
#include "host/light_volume.h"
#include "host/raycast.h"
#include "host/storage.h"

#include <glm/glm.hpp>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

namespace keylight {

class Renderer {
public:
    /// Uploads the volume (once) and the transfer function's table.
    Renderer(std::shared_ptr<ClContext> ctx, const Volume& volume, const TransferFunction& tf);
    /// The same for data as read from disk: uint8, uint16 and int16 go to buffer devices in their
    /// own type and are normalized by the kernels through `window`'s M2 window (host/device_data.h;
    /// window.f may be empty, only its window is used); other types and image devices get
    /// normalize(raw) as float (window.f where it is filled).
    Renderer(std::shared_ptr<ClContext> ctx, const Volume& window, const RawVolume& raw,
             const TransferFunction& tf);
    Renderer(const Renderer&) = delete; ///< its volumes refer to its allocator
    Renderer& operator=(const Renderer&) = delete;
    /// How the data is stored on the device (Float32: float f).
    const DeviceDataFormat& dataFormat() const { return data_->format(); }

    /// New transfer function: the light volume is rebuilt on the next frame that needs it.
    void setTransferFunction(const TransferFunction& tf);
    /// Renders a frame; only stale state is recomputed (METHOD.md table).
    Image render(const RenderParams& params);
    /// Empty-space skipping (on by default): leaps over bricks that are transparent under the
    /// transfer function in the ray cast and the light sweep; the image does not change.
    void setEmptySpaceSkipping(bool enabled) { skipEmpty_ = enabled; }
    bool emptySpaceSkipping() const { return skipEmpty_; }
    /// The lane-packed light sweep on buffer devices (on by default; kernels/light_sweep.cl with
    /// KL_LANES 16). Off: one cell per work-item (KL_LANES 1, the GPU form), for comparisons.
    void setLaneSweep(bool enabled) {
        if (enabled != lightLanes_)
            lightKey_.reset();
        lightLanes_ = enabled;
    }
    /// On buffer devices the light volume's layout follows the sweeps (on by default;
    /// host/light_volume.h sweepStrides). Off: x fastest, as on images, for comparisons.
    void setSweepLayout(bool enabled) {
        if (enabled != sweepLayout_)
            lightKey_.reset();
        sweepLayout_ = enabled;
    }
    /// The lane-packed ray cast on buffer devices (on by default; kernels/raycast.cl with
    /// KL_LANES 8). Off: one ray per work-item (KL_LANES 1, the GPU form), for comparisons.
    void setLaneRaycast(bool enabled) { rayLanes_ = enabled; }
    /// The lane ray cast's corner gathers with 64-bit indices (KL_INDEX64, kernels/lanes.clh),
    /// which the Renderer picks itself where the data or the light has 2^31 values or more;
    /// forcing them on smaller volumes is for comparisons (the images are the same).
    void setIndex64(bool forced) { index64_ = forced; }
    /// Whether the lane ray cast needs KL_INDEX64 by itself: the data has 2^31 voxels or more, or
    /// the light volume (when sampled) 2^31 floats or more.
    static bool needsIndex64(std::uint64_t dataVoxels, std::uint64_t lightFloats);
    /// Keep the float working copies of the light and g volumes beside their packed copies, and
    /// the light sweep's scratch, so that a storage change only repacks (the default); off: they
    /// are released once packed (host/memory_plan.h plans both), and a later storage change
    /// sweeps or filters again.
    void setKeepFloatCopies(bool keep) { keepFloat_ = keep; }
    /// The current brick classification (for tests and the benchmark).
    const Occupancy& occupancy() const { return occupancy_; }

    /// Kernel counts and times, transfers (tests check the recompute table with these).
    ClContext& context() { return *ctx_; }
    /// g volume as computed on the device (computes it if needed).
    std::vector<float> shapeVolume();
    /// g volume as the ray cast samples it when stored as `storage`, decoded on the host (read
    /// back from the image on the image path); computes and packs what is stale.
    std::vector<float> storedShapeVolume(Storage storage);
    /// The 8-bit g encoding's window: the g volume's own [min, max] (computes g if needed).
    ByteWindow shapeWindow();
    /// Light volume for params as computed on the device (rgb per cell, x fastest, whatever the
    /// layout on the device).
    std::vector<glm::vec3> lightVolume(const RenderParams& params);
    /// Light volume as the ray cast samples it in params.lightStorage, decoded (rgb per cell).
    std::vector<glm::vec3> storedLightVolume(const RenderParams& params);
    glm::ivec3 lightDims(const RenderParams& params) const;
    const std::vector<glm::vec4>& transferTable() const { return table_; }
    /// The transfer function the table was made from (the reference evaluates it itself).
    const TransferFunction& transferFunction() const { return tf_; }

    /// Device bytes of the computed volumes: what the ray cast samples (in its stored format) and
    /// the float working copy kept beside it so that a storage change only repacks (0 where the
    /// sampled volume is the float buffer itself); 0 for a volume not computed yet.
    struct VolumeBytes {
        std::size_t shapeSampled = 0, shapeFloat = 0, lightSampled = 0, lightFloat = 0;
    };
    VolumeBytes volumeBytes() const;

private:
    struct LightKey {
        glm::dvec3 direction, intensity;
        double scale, softness, chroma, beta;
        bool rdrs10, axisBlend;
        std::uint64_t transferVersion;
        bool operator==(const LightKey& o) const;
    };
    void upload(const void* data, std::size_t voxels, MinMaxGrid grid, const std::string& name,
                const TransferFunction& tf, const DeviceDataFormat& format = {});
    LightKey lightKeyOf(const RenderParams& params, bool rdrs10) const;
    void computeShape();
    void ensureShape(Storage storage);
    /// The float light for params, or with storedByte (and the float copy not kept, on buffers)
    /// the 8-bit stored light written by the last sweep itself, the float copy released.
    void ensureLight(const RenderParams& params, bool rdrs10, bool storedByte = false);

    std::shared_ptr<ClContext> ctx_;
    DeviceAllocator memory_;
    glm::ivec3 dims_;
    glm::dvec3 spacing_;
    glm::dmat3 orientation_; ///< index-to-world rotation (Volume::orientation)
    glm::dvec2 window_;
    TransferFunction tf_;
    std::vector<glm::vec4> table_;
    std::uint64_t transferVersion_ = 0;

    std::optional<DeviceData> data_;
    DeviceVolume shape_; ///< g (shape_filter.cl)
    DeviceVolume light_; ///< L (the sweep)
    cl::Buffer transferBuffer_, dummyBuffer_;
    cl::Image3D dummyImage_;
    cl::Buffer ringBuffer_, productBuffer_;      ///< the light sweep's scratch
    std::optional<cl::Buffer> transposedBuffer_; ///< data, y or z fastest (scale-1 slices)
    int transposedAxis_ = 0;                     ///< its fastest axis (1 y, 2 z)
    std::optional<LightKey> lightKey_;
    cl::Buffer imageBuffer_;
    std::size_t imageBytes_ = 0;
    std::map<std::tuple<bool, bool, int>, std::unique_ptr<LightPropagationKernels>>
        lightKernels_; ///< by (rdrs10, skipEmpty, lanes)
    std::map<std::string, std::unique_ptr<RaycastKernel>> raycastKernels_; ///< by build options
    MinMaxGrid minMax_;
    Occupancy occupancy_;
    cl::Buffer occupancyBuffer_;
    /// The segment tables (host/preintegration.h), each for one step, built on the first
    /// pre-integrated frame after a change of the transfer function or of the step. Two are
    /// kept, the last used first, so that the viewer's drag preview (twice the step) and the
    /// full frame do not rebuild each other's.
    struct SegmentTable {
        cl::Buffer buffer;
        std::uint64_t version = 0; ///< transferVersion_ the table was built from
        double step = 0.0;         ///< and the step Delta / Delta0
    };
    std::vector<SegmentTable> segmentTables_;
    /// The table for this step and the current transfer function (front of segmentTables_).
    const cl::Buffer& ensureSegments(double lengthRatio);
    bool skipEmpty_ = true;
    bool keepFloat_ = true;
    bool lightLanes_ = true, rayLanes_ = true, sweepLayout_ = true, index64_ = false;
    bool lanesFit_ = false; ///< buffer sampling and < 2^31 voxels: the lane kernels apply
    /// The lane shape filter (64-bit plane and row offsets: any volume size) on buffers.
    bool shapeLanes() const { return lightLanes_ && !ctx_->usesImages(); }
};

} // namespace keylight
