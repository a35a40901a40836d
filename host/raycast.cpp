#include "host/raycast.h"

#include "common/error.h"
#include "host/cl_error.h"
#include "host/empty_space.h"

#include <cmath>

namespace keylight {

static cl_float4 f4(glm::dvec3 v, double w = 0.0) {
    return cl_float4{{float(v.x), float(v.y), float(v.z), float(w)}};
}

CameraFrame cameraFrame(const Camera& camera, glm::dvec3 extent) {
    glm::dvec3 up, a, b;
    switch (camera.up) {
    case UpAxis::PosX:
    case UpAxis::NegX:
        up = {1, 0, 0};
        a = {0, 1, 0};
        b = {0, 0, 1};
        break;
    case UpAxis::PosY:
    case UpAxis::NegY:
        up = {0, 1, 0};
        a = {0, 0, 1};
        b = {1, 0, 0};
        break;
    default:
        up = {0, 0, 1};
        a = {1, 0, 0};
        b = {0, 1, 0};
        break;
    }
    if (camera.up == UpAxis::NegX || camera.up == UpAxis::NegY || camera.up == UpAxis::NegZ) {
        up = -up;
        b = -b;
    }
    const double az = glm::radians(camera.azimuthDeg), el = glm::radians(camera.elevationDeg);
    CameraFrame f;
    f.distance = camera.distance * 0.5 * glm::length(extent);
    f.eye = f.distance *
            (std::cos(el) * std::cos(az) * a + std::cos(el) * std::sin(az) * b + std::sin(el) * up);
    f.forward = -f.eye / glm::length(f.eye);
    const glm::dvec3 r = glm::cross(f.forward, up);
    f.right = glm::length(r) < 1e-9 ? a : glm::normalize(r);
    f.up = glm::cross(f.right, f.forward);
    return f;
}

RaycastParams makeRaycastParams(glm::ivec3 dims, glm::dvec3 spacing, glm::ivec3 lightDims,
                                int transferSize, const RenderParams& rp,
                                const glm::dmat3& orientation) {
    if (rp.width <= 0 || rp.height <= 0)
        throw InputError("image size must be positive, got " + std::to_string(rp.width) + "x" +
                         std::to_string(rp.height));
    const glm::dvec3 extent = glm::dvec3(dims) * spacing;
    // The camera and the lights are world space; the kernel works in the box's own frame, in
    // which index axis k is +k: world vectors are turned into it with the orientation's inverse
    // (its transpose), the only place an oblique volume enters (docs/model.md "World space").
    const glm::dmat3 toBox = glm::transpose(orientation);
    CameraFrame frame = cameraFrame(rp.camera, extent);
    const glm::dvec3 fillPos = toBox * rp.fill.position.value_or(frame.eye);
    frame.eye = toBox * frame.eye;
    frame.forward = toBox * frame.forward;
    frame.right = toBox * frame.right;
    frame.up = toBox * frame.up;
    const double delta0 = std::min(spacing.x, std::min(spacing.y, spacing.z));
    const double tanHalf = std::tan(glm::radians(rp.camera.fovDeg) * 0.5);
    const glm::dvec3 lightCell = extent / glm::dvec3(lightDims);
    const glm::dvec3 omega =
        toBox * unitDirection(rp.keyLight.direction).value_or(glm::dvec3(0, 0, -1));

    RaycastParams p{};
    p.eye = f4(frame.eye);
    p.forward = f4(frame.forward);
    p.right = f4(frame.right);
    p.up = f4(frame.up);
    p.screen = {{float(tanHalf * rp.width / rp.height), float(tanHalf), float(frame.distance), 0}};
    p.halfExtent = f4(extent * 0.5);
    p.spacing = f4(spacing);
    p.invSpacing = f4(1.0 / spacing);
    p.lightCellScale = f4(spacing / lightCell);
    p.keyDir = f4(omega);
    p.fillPos = f4(fillPos);
    p.fill = {{float(rp.fill.ka), float(rp.fill.kd), float(rp.fill.ks), float(rp.fill.shininess)}};
    p.background = f4(rp.background);
    p.march = {{float(rp.stepScale * delta0), float(rp.stepScale), float(rp.earlyTermination),
                float(1e-4 / delta0)}};
    p.shading = {{float(rp.c), float(rp.phaseG), 0, 0}};
    p.dims = {{dims.x, dims.y, dims.z, transferSize}};
    p.lightDims = {{lightDims.x, lightDims.y, lightDims.z, 0}};
    p.lightStride = {{1, lightDims.x, lightDims.x * lightDims.y, 0}}; // x fastest
    p.image = {{rp.width, rp.height, 0, 0}};
    return p;
}

void setVisibleBounds(RaycastParams& p, glm::ivec3 bricks, glm::ivec3 voxelLo, glm::ivec3 voxelHi,
                      bool any, glm::dvec3 spacing, glm::ivec3 dims) {
    const glm::dvec3 half = glm::dvec3(dims) * spacing * 0.5;
    p.bricks = {{bricks.x, bricks.y, bricks.z, kBrickEdge}};
    p.visibleLo = f4(glm::dvec3(voxelLo) * spacing - half, any ? 1.0 : 0.0);
    p.visibleHi = f4(glm::dvec3(voxelHi) * spacing - half);
}

void setStorageDecode(RaycastParams& p, glm::dvec3 intensity, const ByteWindow& shapeWindow,
                      bool useImages) {
    // Buffers hand the kernel an 8-bit code v, images v / 255 (CL_UNORM_INT8).
    p.lightDecode = f4(useImages ? intensity : intensity / 255.0);
    const double width = std::max(0.0, double(shapeWindow.hi) - double(shapeWindow.lo));
    p.shapeDecode = {
        {shapeWindow.lo, useImages ? float(width) : float(shapeWindow.step()), 0.0f, 0.0f}};
}

std::string raycastOptions(Mode mode, bool orthographic, bool useImages, bool skipEmpty,
                           StorageOptions storage, int lanes, Integration integration,
                           const std::string& dataOptions) {
    const Cues cues = cuesOf(mode);
    std::string options = "-DKL_LANES=" + std::to_string(lanes);
    if (cues.lightVolume && storage.light == Storage::Half)
        options += " -DKL_LIGHT_HALF";
    if (cues.lightVolume && storage.light == Storage::Byte)
        options += " -DKL_LIGHT_BYTE";
    if (cues.object && storage.shape == Storage::Half)
        options += " -DKL_SHAPE_HALF";
    if (cues.object && storage.shape == Storage::Byte)
        options += " -DKL_SHAPE_BYTE";
    if (cues.lightVolume)
        options += " -DKL_CUE_GI";
    if (cues.local)
        options += " -DKL_CUE_L";
    if (cues.object)
        options += " -DKL_CUE_O";
    if (orthographic)
        options += " -DKL_ORTHO";
    if (useImages)
        options += " -DKL_USE_IMAGES";
    if (skipEmpty)
        options += " -DKL_SKIP_EMPTY";
    if (integration != Integration::Riemann)
        options += " -DKL_PREINTEGRATED";
    if (isSplit(integration))
        options += " -DKL_SPLIT";
    if (!dataOptions.empty())
        options += " " + dataOptions;
    return options;
}

RaycastKernel::RaycastKernel(ClContext& ctx, Mode mode, bool orthographic, bool skipEmpty,
                             StorageOptions storage, int lanes, Integration integration,
                             const std::string& dataOptions)
    : ctx_(ctx), lanes_(lanes) {
    if (lanes != 1 && lanes != 4 && lanes != 8 && lanes != 16)
        throw Error("the ray cast's lane width must be 1, 4, 8 or 16, got " +
                    std::to_string(lanes));
    if (lanes != 1 && ctx.usesImages())
        throw Error("the lane-packed ray cast needs buffer sampling");
    kernel_ = ctx.programs().kernel("raycast.cl", "raycast",
                                    raycastOptions(mode, orthographic, ctx.usesImages(), skipEmpty,
                                                   storage, lanes, integration, dataOptions));
}

void RaycastKernel::operator()(const cl::Memory& volume, const cl::Memory& shape,
                               const cl::Memory& light, const cl::Buffer& transfer,
                               const cl::Buffer& occupancy, const cl::Buffer& image,
                               const RaycastParams& p, const cl::Buffer& segments) {
    withClErrors("raycast arguments", [&] {
        kernel_.setArg(0, volume);
        kernel_.setArg(1, shape);
        kernel_.setArg(2, light);
        kernel_.setArg(3, transfer);
        kernel_.setArg(4, occupancy);
        kernel_.setArg(5, image);
        kernel_.setArg(6, p);
        kernel_.setArg(7, segments);
    });
    if (lanes_ > 1) // lanes_ pixels of a row per work-item
        ctx_.enqueue("raycast", kernel_,
                     cl::NDRange((p.image.s[0] + lanes_ - 1) / lanes_, p.image.s[1]),
                     cl::NDRange(2, 4));
    else
        ctx_.enqueue("raycast", kernel_, cl::NDRange(p.image.s[0], p.image.s[1]),
                     cl::NDRange(8, 8));
}

} // namespace keylight
