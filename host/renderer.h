#pragma once
// The OpenCL renderer: keeps the data, g and light volumes on the device and recomputes exactly
// what METHOD.md's "what is recomputed when" table says a change needs.
#include "common/image.h"
#include "common/params.h"
#include "common/transfer_function.h"
#include "common/volume.h"
#include "host/device.h"
#include "host/empty_space.h"
#include "host/light_volume.h"
#include "host/raycast.h"

#include <glm/glm.hpp>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace keylight {

class Renderer {
public:
    /// Uploads the volume (once) and the transfer function's table.
    Renderer(std::shared_ptr<ClContext> ctx, const Volume& volume, const TransferFunction& tf);

    /// New transfer function: the light volume is rebuilt on the next frame that needs it.
    void setTransferFunction(const TransferFunction& tf);
    /// Renders a frame; only stale state is recomputed (METHOD.md table).
    Image render(const RenderParams& params);
    /// Empty-space skipping (on by default): leaps over bricks that are transparent under the
    /// transfer function in the ray cast and the light sweep; the image does not change.
    void setEmptySpaceSkipping(bool enabled) { skipEmpty_ = enabled; }
    bool emptySpaceSkipping() const { return skipEmpty_; }
    /// The current brick classification (for tests and the benchmark).
    const Occupancy& occupancy() const { return occupancy_; }

    /// Kernel counts and times, transfers (tests check the recompute table with these).
    ClContext& context() { return *ctx_; }
    /// g volume as computed on the device (computes it if needed).
    std::vector<float> shapeVolume();
    /// Light volume for params as computed on the device (rgb per cell, x fastest).
    std::vector<glm::vec3> lightVolume(const RenderParams& params);
    glm::ivec3 lightDims(const RenderParams& params) const;
    const std::vector<glm::vec4>& transferTable() const { return table_; }

private:
    struct LightKey {
        glm::dvec3 direction, intensity;
        double scale, softness, chroma, beta;
        bool rdrs10, axisBlend;
        std::uint64_t transferVersion;
        bool operator==(const LightKey& o) const;
    };
    void ensureShape();
    void ensureLight(const RenderParams& params, bool rdrs10);
    cl::Buffer allocate(std::size_t bytes, const std::string& what);
    cl::Image3D imageFromBuffer(const cl::Buffer& buffer, glm::ivec3 dims, bool rgba,
                                const std::string& what);

    std::shared_ptr<ClContext> ctx_;
    glm::ivec3 dims_;
    glm::dvec3 spacing_;
    glm::dvec2 window_;
    std::vector<glm::vec4> table_;
    std::uint64_t transferVersion_ = 0;

    cl::Buffer volumeBuffer_, transferBuffer_, dummyBuffer_;
    cl::Image3D volumeImage_, dummyImage_;
    std::optional<cl::Buffer> shapeBuffer_;
    cl::Image3D shapeImage_;
    cl::Buffer lightBuffer_, ringBuffer_, productBuffer_;
    cl::Image3D lightImage_;
    glm::ivec3 lightDims_{0};
    std::optional<LightKey> lightKey_;
    cl::Buffer imageBuffer_;
    std::size_t imageBytes_ = 0;
    std::map<std::pair<bool, bool>, std::unique_ptr<LightPropagationKernels>> lightKernels_;
    std::map<std::string, std::unique_ptr<RaycastKernel>> raycastKernels_; ///< by build options
    MinMaxGrid minMax_;
    Occupancy occupancy_;
    cl::Buffer occupancyBuffer_;
    bool skipEmpty_ = true;
};

} // namespace keylight
