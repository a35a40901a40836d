#pragma once
// Host side of kernels/raycast.cl (M17-M23): the camera of docs/model.md and the kernel wrapper.
#include "common/params.h"
#include "common/storage.h"
#include "host/device.h"
#include "kernels/shared_types.clh"

#include <glm/glm.hpp>

namespace keylight {

/// Camera basis of docs/model.md "Camera".
struct CameraFrame {
    glm::dvec3 eye, forward, right, up;
    double distance; ///< D in world units
};
CameraFrame cameraFrame(const Camera& camera, glm::dvec3 extent);

/// The kernel's parameter block for a frame; orientation: the volume's index-to-world rotation
/// (Volume::orientation), which turns the world-space camera and lights into the box's frame.
RaycastParams makeRaycastParams(glm::ivec3 dims, glm::dvec3 spacing, glm::ivec3 lightDims,
                                int transferSize, const RenderParams& params,
                                const glm::dmat3& orientation = glm::dmat3(1.0));
/// Adds the occupancy grid's size and the tight box of its visible bricks (KL_SKIP_EMPTY).
void setVisibleBounds(RaycastParams& p, glm::ivec3 bricks, glm::ivec3 voxelLo, glm::ivec3 voxelHi,
                      bool any, glm::dvec3 spacing, glm::ivec3 dims);

/// Adds the decode factors of the 8-bit stored volumes (storage.clh): light per code step from
/// the intensity I the light volume was swept with, g per code step from the g window.
void setStorageDecode(RaycastParams& p, glm::dvec3 intensity, const ByteWindow& shapeWindow,
                      bool useImages);

/// How the ray cast samples the two computed volumes.
struct StorageOptions {
    Storage light = Storage::Float;
    Storage shape = Storage::Float;
};

/// Kernel build options for a mode and camera: the lane width -DKL_LANES, the cues it uses,
/// -DKL_ORTHO, -DKL_USE_IMAGES, the stored formats of the volumes the cues sample
/// (-DKL_LIGHT_HALF, -DKL_SHAPE_BYTE, ...) and -DKL_PREINTEGRATED (M24).
std::string raycastOptions(Mode mode, bool orthographic, bool useImages, bool skipEmpty,
                           StorageOptions storage = {}, int lanes = 1,
                           Integration integration = Integration::Riemann,
                           const std::string& dataOptions = "");

class RaycastKernel {
public:
    /// Rays per work-item on CPU devices (KL_LANES; 1 is the GPU form).
    static constexpr int kCpuLanes = 8;
    /// lanes: rays per work-item, 1 (any sampling) or 4, 8, 16 (buffer sampling; at 2^31
    /// voxels or light values and more, the Renderer compiles them with KL_INDEX64).
    /// dataOptions: the data's stored type (host/device_data.h; empty: float f).
    RaycastKernel(ClContext& ctx, Mode mode, bool orthographic, bool skipEmpty,
                  StorageOptions storage = {}, int lanes = 1,
                  Integration integration = Integration::Riemann,
                  const std::string& dataOptions = "");
    /// Unused grids (a cue the mode lacks) may be any valid memory object of the right kind;
    /// segments (host/preintegration.h, p.segments.x entries per axis) any buffer for Riemann.
    /// dataOptions: the data's stored type (DeviceDataFormat::options(), host/device_data.h).
    void operator()(const cl::Memory& volume, const cl::Memory& shape, const cl::Memory& light,
                    const cl::Buffer& transfer, const cl::Buffer& occupancy,
                    const cl::Buffer& image, const RaycastParams& p, const cl::Buffer& segments);

private:
    ClContext& ctx_;
    int lanes_;
    cl::Kernel kernel_;
};

} // namespace keylight
