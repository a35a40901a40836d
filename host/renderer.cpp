#include "host/renderer.h"

#include "common/error.h"
#include "host/cl_error.h"
#include "host/raycast.h"
#include "host/shape_volume.h"

#include <cmath>

namespace keylight {

bool Renderer::LightKey::operator==(const LightKey& o) const {
    return direction == o.direction && intensity == o.intensity && scale == o.scale &&
           softness == o.softness && chroma == o.chroma && beta == o.beta && rdrs10 == o.rdrs10 &&
           axisBlend == o.axisBlend && transferVersion == o.transferVersion;
}

Renderer::Renderer(std::shared_ptr<ClContext> ctx, const Volume& volume, const TransferFunction& tf)
    : ctx_(std::move(ctx)), dims_(volume.dims), spacing_(volume.spacing),
      window_(volume.windowLo, volume.windowHi) {
    if (volume.voxelCount() == 0 || volume.f.size() != volume.voxelCount())
        throw InputError("volume '" + volume.name +
                         "' has no voxels or a size that disagrees "
                         "with its dimensions");
    const std::size_t bytes = volume.f.size() * sizeof(float);
    volumeBuffer_ = allocate(bytes, "the data volume");
    withClErrors("uploading the volume", [&] {
        ctx_->queue().enqueueWriteBuffer(volumeBuffer_, CL_TRUE, 0, bytes, volume.f.data());
    });
    ctx_->countUpload(bytes);
    dummyBuffer_ = allocate(sizeof(cl_float4), "a placeholder buffer");
    if (ctx_->usesImages()) {
        volumeImage_ = imageFromBuffer(volumeBuffer_, dims_, false, "the data volume");
        dummyImage_ = withClErrors("creating a placeholder image", [&] {
            return cl::Image3D(ctx_->context(), CL_MEM_READ_ONLY,
                               cl::ImageFormat(CL_RGBA, CL_FLOAT), 1, 1, 1);
        });
    }
    transferBuffer_ = allocate(sizeof(cl_float4) * kTransferTableSize, "the transfer function");
    minMax_ = buildMinMaxGrid(volume);
    occupancyBuffer_ = allocate(minMax_.minMax.size(), "the occupancy grid");
    setTransferFunction(tf);
}

cl::Buffer Renderer::allocate(std::size_t bytes, const std::string& what) {
    const auto& info = ctx_->info();
    if (bytes > info.maxAllocBytes)
        throw Error(what + " needs " + std::to_string(bytes >> 20) +
                    " MiB in one allocation, "
                    "but device " +
                    info.deviceName + " allows at most " +
                    std::to_string(info.maxAllocBytes >> 20) +
                    " MiB (CL_DEVICE_MAX_MEM_ALLOC_SIZE); use a smaller --light-scale or volume");
    return withClErrors("allocating " + what,
                        [&] { return cl::Buffer(ctx_->context(), CL_MEM_READ_WRITE, bytes); });
}

cl::Image3D Renderer::imageFromBuffer(const cl::Buffer& buffer, glm::ivec3 dims, bool rgba,
                                      const std::string& what) {
    return withClErrors("copying " + what + " into a 3D image", [&] {
        cl::Image3D image(ctx_->context(), CL_MEM_READ_ONLY,
                          cl::ImageFormat(rgba ? CL_RGBA : CL_R, CL_FLOAT), dims.x, dims.y, dims.z);
        cl::array<cl::size_type, 3> origin{0, 0, 0};
        cl::array<cl::size_type, 3> region{cl::size_type(dims.x), cl::size_type(dims.y),
                                           cl::size_type(dims.z)};
        ctx_->queue().enqueueCopyBufferToImage(buffer, image, 0, origin, region);
        return image;
    });
}

void Renderer::setTransferFunction(const TransferFunction& tf) {
    table_ = tf.table(kTransferTableSize, window_);
    withClErrors("uploading the transfer function", [&] {
        ctx_->queue().enqueueWriteBuffer(transferBuffer_, CL_TRUE, 0,
                                         table_.size() * sizeof(glm::vec4), table_.data());
    });
    ctx_->countUpload(table_.size() * sizeof(glm::vec4));
    occupancy_ = classify(minMax_, table_, dims_);
    withClErrors("uploading the occupancy grid", [&] {
        ctx_->queue().enqueueWriteBuffer(occupancyBuffer_, CL_TRUE, 0, occupancy_.visible.size(),
                                         occupancy_.visible.data());
    });
    ctx_->countUpload(occupancy_.visible.size());
    ++transferVersion_;
}

void Renderer::ensureShape() {
    if (shapeBuffer_)
        return;
    const std::size_t bytes = std::size_t(dims_.x) * dims_.y * dims_.z * sizeof(float);
    shapeBuffer_ = allocate(bytes, "the shape volume");
    ShapeFilterKernel filter(*ctx_);
    filter(volumeBuffer_, *shapeBuffer_, dims_);
    if (ctx_->usesImages())
        shapeImage_ = imageFromBuffer(*shapeBuffer_, dims_, false, "the shape volume");
}

glm::ivec3 Renderer::lightDims(const RenderParams& params) const {
    return lightGridDims(dims_, params.light.scale);
}

void Renderer::ensureLight(const RenderParams& params, bool rdrs10) {
    const LightKey key{unitDirection(params.keyLight.direction).value_or(glm::dvec3(0.0)),
                       params.keyLight.intensity,
                       params.light.scale,
                       params.light.softness,
                       params.light.chroma,
                       rdrs10 ? params.light.rdrsBeta : 0.0,
                       rdrs10,
                       params.light.axisBlend,
                       transferVersion_};
    if (lightKey_ && *lightKey_ == key)
        return;
    const std::vector<SweepPlan> plans =
        planSweeps(dims_, spacing_, params.keyLight, params.light, kTransferTableSize);
    if (plans.front().lightDims != lightDims_) {
        const glm::ivec3 m = plans.front().lightDims;
        lightBuffer_ =
            allocate(std::size_t(m.x) * m.y * m.z * sizeof(cl_float4), "the light volume");
        const std::size_t maxSlice =
            std::max({std::size_t(m.x + 2) * (m.y + 2), std::size_t(m.x + 2) * (m.z + 2),
                      std::size_t(m.y + 2) * (m.z + 2)});
        ringBuffer_ = allocate(LightPropagationKernels::kRingSlots * maxSlice * sizeof(cl_float4),
                               "the light slice ring");
        productBuffer_ = allocate(maxSlice * sizeof(cl_float4), "the light product slice");
        lightDims_ = m;
    }
    auto& kernels = lightKernels_[{rdrs10, skipEmpty_}];
    if (!kernels)
        kernels = std::make_unique<LightPropagationKernels>(*ctx_, rdrs10, skipEmpty_);
    const cl::Memory& volume = ctx_->usesImages() ? static_cast<const cl::Memory&>(volumeImage_)
                                                  : static_cast<const cl::Memory&>(volumeBuffer_);
    ctx_->countStep("light_volume");
    // Axis blending: the first sweep writes its share of L, the others add theirs.
    for (std::size_t i = 0; i < plans.size(); ++i)
        kernels->sweep(plans[i], i > 0, volume, transferBuffer_, occupancyBuffer_, occupancy_.dims,
                       ringBuffer_, productBuffer_, lightBuffer_);
    if (ctx_->usesImages())
        lightImage_ = imageFromBuffer(lightBuffer_, lightDims_, true, "the light volume");
    lightKey_ = key;
}

Image Renderer::render(const RenderParams& params) {
    const Cues cues = cuesOf(params.mode);
    if (!(params.stepScale > 0.0) || !std::isfinite(params.stepScale))
        throw InputError("ray step must be a positive multiple of the reference step");
    if (cues.lightVolume)
        ensureLight(params, cues.rdrs10);
    if (cues.object)
        ensureShape();
    RaycastParams rp =
        makeRaycastParams(dims_, spacing_, lightDims(params), kTransferTableSize, params);
    setVisibleBounds(rp, occupancy_.dims, occupancy_.voxelLo, occupancy_.voxelHi, occupancy_.any,
                     spacing_, dims_);
    const std::size_t bytes = std::size_t(params.width) * params.height * sizeof(cl_float4);
    if (bytes != imageBytes_) {
        imageBuffer_ = allocate(bytes, "the image");
        imageBytes_ = bytes;
    }
    // One kernel object per option set, kept across frames (the program cache builds each once).
    auto& raycast = raycastKernels_[raycastOptions(params.mode, params.camera.orthographic,
                                                   ctx_->usesImages(), skipEmpty_)];
    if (!raycast)
        raycast = std::make_unique<RaycastKernel>(*ctx_, params.mode, params.camera.orthographic,
                                                  skipEmpty_);
    const bool images = ctx_->usesImages();
    const cl::Memory& volume = images ? static_cast<const cl::Memory&>(volumeImage_)
                                      : static_cast<const cl::Memory&>(volumeBuffer_);
    const cl::Memory& dummy = images ? static_cast<const cl::Memory&>(dummyImage_)
                                     : static_cast<const cl::Memory&>(dummyBuffer_);
    const cl::Memory& shape = !cues.object ? dummy
                              : images     ? static_cast<const cl::Memory&>(shapeImage_)
                                           : static_cast<const cl::Memory&>(*shapeBuffer_);
    const cl::Memory& light = !cues.lightVolume ? dummy
                              : images          ? static_cast<const cl::Memory&>(lightImage_)
                                                : static_cast<const cl::Memory&>(lightBuffer_);
    (*raycast)(volume, shape, light, transferBuffer_, occupancyBuffer_, imageBuffer_, rp);

    std::vector<cl_float4> pixels(std::size_t(params.width) * params.height);
    withClErrors("reading the image", [&] {
        ctx_->queue().enqueueReadBuffer(imageBuffer_, CL_TRUE, 0, bytes, pixels.data());
    });
    ctx_->countDownload(bytes);
    ctx_->finish();
    Image image(params.width, params.height);
    for (std::size_t i = 0; i < pixels.size(); ++i)
        for (int ch = 0; ch < 3; ++ch)
            image.rgb[i * 3 + ch] = pixels[i].s[ch];
    return image;
}

std::vector<float> Renderer::shapeVolume() {
    ensureShape();
    std::vector<float> g(std::size_t(dims_.x) * dims_.y * dims_.z);
    withClErrors("reading the shape volume", [&] {
        ctx_->queue().enqueueReadBuffer(*shapeBuffer_, CL_TRUE, 0, g.size() * sizeof(float),
                                        g.data());
    });
    ctx_->finish();
    return g;
}

std::vector<glm::vec3> Renderer::lightVolume(const RenderParams& params) {
    const Cues cues = cuesOf(params.mode);
    ensureLight(params, cues.rdrs10);
    const glm::ivec3 m = lightDims_;
    std::vector<cl_float4> raw(std::size_t(m.x) * m.y * m.z);
    withClErrors("reading the light volume", [&] {
        ctx_->queue().enqueueReadBuffer(lightBuffer_, CL_TRUE, 0, raw.size() * sizeof(cl_float4),
                                        raw.data());
    });
    ctx_->finish();
    std::vector<glm::vec3> out(raw.size());
    for (std::size_t i = 0; i < raw.size(); ++i)
        out[i] = {raw[i].s[0], raw[i].s[1], raw[i].s[2]};
    return out;
}

} // namespace keylight
