#include "host/renderer.h"

#include "common/error.h"
#include "common/progress.h"
#include "host/cl_error.h"
#include "host/preintegration.h"
#include "host/raycast.h"
#include "host/shape_volume.h"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace keylight {

namespace {
constexpr std::uint64_t kLaneIndexLimit = std::uint64_t(1) << 31;
}

bool Renderer::needsIndex64(std::uint64_t dataVoxels, std::uint64_t lightFloats) {
    return dataVoxels >= kLaneIndexLimit || lightFloats >= kLaneIndexLimit;
}

bool Renderer::LightKey::operator==(const LightKey& o) const {
    return direction == o.direction && intensity == o.intensity && scale == o.scale &&
           softness == o.softness && chroma == o.chroma && beta == o.beta && rdrs10 == o.rdrs10 &&
           axisBlend == o.axisBlend && transferVersion == o.transferVersion;
}

Renderer::Renderer(std::shared_ptr<ClContext> ctx, const Volume& volume, const TransferFunction& tf)
    : ctx_(std::move(ctx)), dims_(volume.dims), spacing_(volume.spacing),
      orientation_(volume.orientation), window_(volume.windowLo, volume.windowHi) {
    if (volume.voxelCount() == 0 || volume.f.size() != volume.voxelCount())
        throw InputError("volume '" + volume.name +
                         "' has no voxels or a size that disagrees "
                         "with its dimensions");
    upload(volume.f.data(), volume.f.size(), buildMinMaxGrid(volume), volume.name, tf);
}

Renderer::Renderer(std::shared_ptr<ClContext> ctx, const Volume& window, const RawVolume& raw,
                   const TransferFunction& tf)
    : ctx_(std::move(ctx)), dims_(raw.dims), spacing_(raw.spacing),
      orientation_(window.orientation), window_(window.windowLo, window.windowHi) {
    if (raw.voxelCount() == 0 || raw.bytes.size() != raw.voxelCount() * voxelSize(raw.type) ||
        window.dims != raw.dims)
        throw InputError("volume '" + window.name +
                         "' has no voxels or a size that disagrees with its dimensions");
    if (const auto typed = typedDataFormat(raw.type, window_.x, window_.y, ctx_->usesImages())) {
        dataFormat_ = *typed;
        upload(raw.bytes.data(), raw.voxelCount(), buildMinMaxGrid(raw, dataFormat_), window.name,
               tf);
    } else if (window.f.size() == window.voxelCount()) {
        upload(window.f.data(), window.f.size(), buildMinMaxGrid(window), window.name, tf);
    } else {
        const Volume f = normalize(raw, window_);
        upload(f.f.data(), f.f.size(), buildMinMaxGrid(f), window.name, tf);
    }
}

void Renderer::upload(const void* data, std::size_t voxels, MinMaxGrid grid,
                      const std::string& name, const TransferFunction& tf) {
    const std::size_t bytes = voxels * dataFormat_.bytesPerVoxel();
    volumeBuffer_ = allocate(bytes, "the data volume ('" + name + "')");
    withClErrors("uploading the volume",
                 [&] { ctx_->queue().enqueueWriteBuffer(volumeBuffer_, CL_TRUE, 0, bytes, data); });
    ctx_->countUpload(bytes);
    // The lane kernels (CPU devices) index the data with 32-bit lanes.
    lanesFit_ = !ctx_->usesImages() && std::uint64_t(voxels) < kLaneIndexLimit;
    dummyBuffer_ = allocate(sizeof(cl_float4), "a placeholder buffer");
    if (ctx_->usesImages()) {
        volumeImage_ = imageFromBuffer(
            volumeBuffer_, dims_, storageImageFormat(Storage::Float, false), "the data volume");
        dummyImage_ = withClErrors("creating a placeholder image", [&] {
            return cl::Image3D(ctx_->context(), CL_MEM_READ_ONLY,
                               cl::ImageFormat(CL_RGBA, CL_FLOAT), 1, 1, 1);
        });
    }
    transferBuffer_ = allocate(sizeof(cl_float4) * kTransferTableSize, "the transfer function");
    minMax_ = std::move(grid);
    occupancyBuffer_ =
        allocate(kOccupancyBytesPerBrick * minMax_.minMax.size(), "the occupancy grid");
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

cl::Image3D Renderer::imageFromBuffer(const cl::Buffer& buffer, glm::ivec3 dims,
                                      const cl::ImageFormat& format, const std::string& what) {
    // The float format is the data volume's since before storage choices: no probe for it.
    if (format.image_channel_data_type != CL_FLOAT) {
        const auto key = std::make_pair(format.image_channel_order, format.image_channel_data_type);
        auto it = imageFormatWorks_.find(key);
        if (it == imageFormatWorks_.end())
            it = imageFormatWorks_.emplace(key, imageFormatWorks(*ctx_, format)).first;
        if (!it->second)
            throw Error("device " + ctx_->info().deviceName + " cannot sample " + what +
                        " as a 3D image of its format (" +
                        (format.image_channel_order == CL_RGBA ? "CL_RGBA" : "CL_R") + ", " +
                        (format.image_channel_data_type == CL_HALF_FLOAT ? "CL_HALF_FLOAT"
                                                                         : "CL_UNORM_INT8") +
                        "): not supported, or its samples are wrong (PoCL 3.1 single-channel "
                        "half images); use --sampling buffer or another storage");
    }
    return withClErrors("copying " + what + " into a 3D image", [&] {
        cl::Image3D image(ctx_->context(), CL_MEM_READ_ONLY, format, dims.x, dims.y, dims.z);
        cl::array<cl::size_type, 3> origin{0, 0, 0};
        cl::array<cl::size_type, 3> region{cl::size_type(dims.x), cl::size_type(dims.y),
                                           cl::size_type(dims.z)};
        ctx_->queue().enqueueCopyBufferToImage(buffer, image, 0, origin, region);
        return image;
    });
}

void Renderer::setTransferFunction(const TransferFunction& tf) {
    tf_ = tf;
    table_ = tf.table(kTransferTableSize, window_);
    withClErrors("uploading the transfer function", [&] {
        ctx_->queue().enqueueWriteBuffer(transferBuffer_, CL_TRUE, 0,
                                         table_.size() * sizeof(glm::vec4), table_.data());
    });
    ctx_->countUpload(table_.size() * sizeof(glm::vec4));
    occupancy_ = classify(minMax_, table_, dims_);
    const std::vector<std::uint8_t> occupancyBytes = deviceOccupancy(occupancy_);
    withClErrors("uploading the occupancy grid", [&] {
        ctx_->queue().enqueueWriteBuffer(occupancyBuffer_, CL_TRUE, 0, occupancyBytes.size(),
                                         occupancyBytes.data());
    });
    ctx_->countUpload(occupancyBytes.size());
    ++transferVersion_;
}

const cl::Buffer& Renderer::ensureSegments(double lengthRatio) {
    for (std::size_t i = 0; i < segmentTables_.size(); ++i)
        if (segmentTables_[i].version == transferVersion_ &&
            segmentTables_[i].step == lengthRatio) {
            std::rotate(segmentTables_.begin(), segmentTables_.begin() + long(i),
                        segmentTables_.begin() + long(i) + 1);
            return segmentTables_.front().buffer;
        }
    const std::vector<float> segments = segmentTable(table_, kSegmentTableSize, lengthRatio);
    const std::size_t bytes = segments.size() * sizeof(float);
    constexpr std::size_t kKept = 2;
    if (segmentTables_.size() < kKept)
        segmentTables_.insert(segmentTables_.begin(),
                              SegmentTable{allocate(bytes, "the pre-integration table")});
    else // reuse the least recently used table's buffer
        std::rotate(segmentTables_.begin(), segmentTables_.end() - 1, segmentTables_.end());
    SegmentTable& table = segmentTables_.front();
    withClErrors("uploading the pre-integration table", [&] {
        ctx_->queue().enqueueWriteBuffer(table.buffer, CL_TRUE, 0, bytes, segments.data());
    });
    ctx_->countStep("preintegration");
    ctx_->countUpload(bytes);
    table.version = transferVersion_;
    table.step = lengthRatio;
    return table.buffer;
}

void Renderer::computeShape() {
    if (shapeBuffer_)
        return;
    shapeBuffer_ =
        allocate(std::size_t(dims_.x) * dims_.y * dims_.z * sizeof(float), "the shape volume");
    ShapeFilterKernel filter(*ctx_, shapeLanes(), dataFormat_.options());
    const ProgressStage stage("shape pre-pass");
    filter(volumeBuffer_, *shapeBuffer_, dims_);
    if (stage.reporting()) // the stage's time is the kernel's
        ctx_->finish();
}

void Renderer::ensureShape(Storage storage) {
    const std::size_t count = std::size_t(dims_.x) * dims_.y * dims_.z;
    // A storage change repacks the float g; the filter never runs again (docs/model.md) unless
    // its float copy was released (setKeepFloatCopies).
    if (shapeStored_ == storage)
        return;
    const bool images = ctx_->usesImages();
    if (!keepFloat_ && !shapeBuffer_ && !images && storage != Storage::Float && shapeLanes()) {
        // The float copy would be released at once: the lane filter writes the stored g itself
        // (for 8 bits after a pass that only finds g's range), the same bytes, a quarter or half
        // of the memory.
        ShapeFilterKernel filter(*ctx_, true, dataFormat_.options());
        const ProgressStage stage("shape pre-pass");
        if (storage == Storage::Byte && !shapeWindow_)
            shapeWindow_ = filter.range(volumeBuffer_, dims_);
        cl::Buffer packed =
            allocate(count * shapeStorageBytes(storage),
                     std::string("the shape volume (") + storageName(storage) + ")");
        filter.stored(volumeBuffer_, packed, dims_, storage, shapeWindow_.value_or(ByteWindow{}));
        if (stage.reporting())
            ctx_->finish();
        shapePacked_ = packed;
        shapeImage_ = cl::Image3D();
        shapeStored_ = storage;
        return;
    }
    computeShape();
    // Build the new copy first, so that a failure (say an image format the device cannot
    // sample) leaves the previous one intact and consistent with shapeStored_.
    const cl::ImageFormat format = storageImageFormat(storage, false);
    cl::Buffer packed;
    cl::Image3D image;
    if (storage == Storage::Float) {
        if (images)
            image = imageFromBuffer(*shapeBuffer_, dims_, format, "the shape volume");
    } else {
        const ByteWindow window = storage == Storage::Byte ? shapeWindow() : ByteWindow{};
        packed = allocate(count * shapeStorageBytes(storage),
                          std::string("the shape volume (") + storageName(storage) + ")");
        auto& pack = shapePack_[storage];
        if (!pack)
            pack = std::make_unique<ShapePackKernel>(*ctx_, storage);
        (*pack)(*shapeBuffer_, packed, count, window);
        if (images) { // the packed buffer is only the image's source
            image = imageFromBuffer(packed, dims_, format, "the shape volume");
            packed = cl::Buffer();
        }
    }
    if (storage == Storage::Byte)
        shapeWindow(); // the decode needs it after the float copy is gone
    shapePacked_ = packed;
    shapeImage_ = image;
    shapeStored_ = storage;
    if (!keepFloat_ && (images || storage != Storage::Float))
        shapeBuffer_.reset();
}

ByteWindow Renderer::shapeWindow() {
    if (shapeWindow_)
        return *shapeWindow_;
    computeShape();
    if (!shapeWindow_)
        shapeWindow_ =
            ShapeRangeKernel(*ctx_)(*shapeBuffer_, std::size_t(dims_.x) * dims_.y * dims_.z);
    return *shapeWindow_;
}

glm::ivec3 Renderer::lightDims(const RenderParams& params) const {
    return lightGridDims(dims_, params.light.scale);
}

Renderer::LightKey Renderer::lightKeyOf(const RenderParams& params, bool rdrs10) const {
    return LightKey{unitDirection(params.keyLight.direction).value_or(glm::dvec3(0.0)),
                    params.keyLight.intensity,
                    params.light.scale,
                    params.light.softness,
                    params.light.chroma,
                    rdrs10 ? params.light.rdrsBeta : 0.0,
                    rdrs10,
                    params.light.axisBlend,
                    transferVersion_};
}

void Renderer::ensureLight(const RenderParams& params, bool rdrs10) {
    const LightKey key = lightKeyOf(params, rdrs10);
    if (lightKey_ && *lightKey_ == key && lightBuffer_())
        return;
    // The sweep runs along index axes: the world light direction in the box's frame.
    KeyLight boxLight = params.keyLight;
    if (const auto unit = unitDirection(params.keyLight.direction))
        boxLight.direction = glm::transpose(orientation_) * *unit;
    std::vector<SweepPlan> plans =
        planSweeps(dims_, spacing_, boxLight, params.light, kTransferTableSize);
    // On buffers the light volume's layout follows the sweeps, so that they write whole slices
    // (kernels/light_sweep.cl): at light scale 1 always; at other scales (whose lane sweep reads
    // data planes with rows along x, or along y in the chunk of a sweep along x:
    // kl_scaled_sample) for a single sweep, whose own order keeps u along those rows. Blends at
    // other scales, and images, are x fastest.
    const bool follow = sweepLayout_ && !ctx_->usesImages() &&
                        (plans.front().lightDims == dims_ || plans.size() == 1);
    const glm::ivec3 strides =
        follow ? sweepStrides(plans) : xFastestStrides(plans.front().lightDims);
    setLightStrides(plans, strides);
    if (plans.front().lightDims != lightDims_ || !lightBuffer_() || !ringBuffer_()) {
        const glm::ivec3 m = plans.front().lightDims;
        lightBuffer_ =
            allocate(std::size_t(m.x) * m.y * m.z * sizeof(cl_float4), "the light volume");
        const std::size_t slot = LightPropagationKernels::slotBytes(m);
        ringBuffer_ = allocate(LightPropagationKernels::kRingSlots * slot, "the light slice ring");
        productBuffer_ = allocate(slot, "the light product slice");
        lightDims_ = m;
    }
    // At a light scale other than 1 the lane sweep reads the data through 64-bit plane and row
    // bases (kl_scaled_sample), so it runs for volumes of 2^31 voxels or more too.
    const bool laneSweepFits =
        lanesFit_ || (!ctx_->usesImages() && plans.front().lightDims != dims_);
    const int lanes = lightLanes_ && laneSweepFits ? LightPropagationKernels::kCpuLanes : 1;
    auto& kernels = lightKernels_[{rdrs10, skipEmpty_, lanes}];
    if (!kernels)
        kernels = std::make_unique<LightPropagationKernels>(*ctx_, rdrs10, skipEmpty_, lanes,
                                                            dataFormat_.options());
    const cl::Memory& volume = ctx_->usesImages() ? static_cast<const cl::Memory&>(volumeImage_)
                                                  : static_cast<const cl::Memory&>(volumeBuffer_);
    ctx_->countStep("light_volume");
    // Light scale 1 on buffers: the taps read the data slice by slice, rows along u: the data
    // itself for u = x, else a copy with u fastest (kernels/light_sweep.cl), one at a time, made
    // when a sweep first needs it and kept until another u needs the other one.
    const bool sliced = !ctx_->usesImages() && lightDims_ == dims_;
    // Axis blending: the first sweep writes its share of L, the others add theirs.
    const ProgressStage stage("light sweep");
    for (std::size_t i = 0; i < plans.size(); ++i) {
        const cl::Buffer* slices = nullptr;
        const int u = plans[i].axisU;
        if (sliced && u == 0) {
            slices = &volumeBuffer_;
        } else if (sliced) {
            if (!transposedBuffer_ || transposedAxis_ != u) {
                transposedBuffer_.reset();
                transposedBuffer_ = allocate(
                    std::size_t(dims_.x) * dims_.y * dims_.z * dataFormat_.bytesPerVoxel(),
                    std::string("the data volume's ") + "xyz"[u] + "-fastest copy (light scale 1)");
                kernels->transpose(volumeBuffer_, dims_, *transposedBuffer_, u);
                transposedAxis_ = u;
            }
            slices = &*transposedBuffer_;
        }
        kernels->sweep(plans[i], i > 0, volume, slices, transferBuffer_, clearEnds(table_),
                       occupancyBuffer_, occupancy_.dims, ringBuffer_, productBuffer_,
                       lightBuffer_);
        if (stage.reporting()) { // per swept axis: the sweep's slices are host/light_volume.cpp's
            ctx_->finish();
            stage.update(double(i + 1) / double(plans.size()));
        }
    }
    lightKey_ = key;
    lightStrides_ = strides;
    ++lightVersion_;
    if (!keepFloat_) // the scratch goes; storeLight releases the float light once packed
        ringBuffer_ = productBuffer_ = cl::Buffer(), transposedBuffer_.reset();
}

void Renderer::storeLight(Storage storage) {
    // A storage change repacks the float light volume; the sweep does not run again.
    const StoredKey key{storage, lightVersion_};
    if (lightStored_ && *lightStored_ == key)
        return;
    KEYLIGHT_CHECK(lightBuffer_(), "packing a light volume whose float copy was released");
    const std::size_t count = std::size_t(lightDims_.x) * lightDims_.y * lightDims_.z;
    const bool images = ctx_->usesImages();
    const cl::ImageFormat format = storageImageFormat(storage, true);
    cl::Buffer packed;
    cl::Image3D image;
    if (storage == Storage::Float) {
        if (images)
            image = imageFromBuffer(lightBuffer_, lightDims_, format, "the light volume");
    } else {
        packed = allocate(count * lightStorageBytes(storage),
                          std::string("the light volume (") + storageName(storage) + ")");
        auto& pack = lightPack_[storage];
        if (!pack)
            pack = std::make_unique<LightPackKernel>(*ctx_, storage);
        (*pack)(lightBuffer_, packed, count, lightKey_->intensity);
        if (images) {
            image = imageFromBuffer(packed, lightDims_, format, "the light volume");
            packed = cl::Buffer();
        }
    }
    lightPacked_ = packed;
    lightImage_ = image;
    lightStored_ = key;
    if (!keepFloat_ && (images || storage != Storage::Float))
        lightBuffer_ = cl::Buffer();
}

const cl::Memory& Renderer::sampledShape() const {
    if (ctx_->usesImages())
        return shapeImage_;
    return shapeStored_ == Storage::Float ? static_cast<const cl::Memory&>(*shapeBuffer_)
                                          : shapePacked_;
}

const cl::Memory& Renderer::sampledLight() const {
    if (ctx_->usesImages())
        return lightImage_;
    return lightStored_->storage == Storage::Float ? lightBuffer_ : lightPacked_;
}

Image Renderer::render(const RenderParams& params) {
    const Cues cues = cuesOf(params.mode);
    if (!(params.stepScale > 0.0) || !std::isfinite(params.stepScale))
        throw InputError("ray step must be a positive multiple of the reference step");
    if (cues.lightVolume && params.lightStorage == Storage::Half) {
        const glm::dvec3 i = params.keyLight.intensity;
        if (std::max({i.x, i.y, i.z}) > kHalfMax)
            throw InputError("half light storage holds light up to 65504, but the key light "
                             "intensity is " +
                             std::to_string(std::max({i.x, i.y, i.z})) +
                             "; use float or 8bit light storage");
    }
    if (cues.lightVolume) {
        // The stored copy may be current with its float copy released (setKeepFloatCopies).
        const bool current = lightKey_ && *lightKey_ == lightKeyOf(params, cues.rdrs10) &&
                             lightStored_ &&
                             *lightStored_ == StoredKey{params.lightStorage, lightVersion_};
        if (!current) {
            ensureLight(params, cues.rdrs10);
            storeLight(params.lightStorage);
        }
    }
    if (cues.object)
        ensureShape(params.shapeStorage);
    RaycastParams rp = makeRaycastParams(dims_, spacing_, lightDims(params), kTransferTableSize,
                                         params, orientation_);
    if (cues.lightVolume)
        rp.lightStride = {{lightStrides_.x, lightStrides_.y, lightStrides_.z, 0}};
    setStorageDecode(rp, lightKey_ ? lightKey_->intensity : glm::dvec3(0.0),
                     shapeWindow_.value_or(ByteWindow{}), ctx_->usesImages());
    setVisibleBounds(rp, occupancy_.dims, occupancy_.voxelLo, occupancy_.voxelHi, occupancy_.any,
                     spacing_, dims_);
    const bool preintegrated = params.integration != Integration::Riemann;
    const cl::Buffer* segments = &dummyBuffer_;
    if (preintegrated) {
        segments = &ensureSegments(segmentLengthRatio(params.integration, params.stepScale));
        rp.segments = {{kSegmentTableSize, 0, 0, 0}};
    }
    const std::size_t bytes = std::size_t(params.width) * params.height * sizeof(cl_float4);
    if (bytes != imageBytes_) {
        imageBuffer_ = allocate(bytes, "the image");
        imageBytes_ = bytes;
    }
    // One kernel object per option set, kept across frames (the program cache builds each once).
    const StorageOptions storage{params.lightStorage, params.shapeStorage};
    // The lane ray cast indexes the data's voxels and the light volume's floats with 32-bit
    // lanes, or with 64-bit ones (KL_INDEX64) where either has 2^31 values or more.
    const std::uint64_t lightValues =
        cues.lightVolume ? std::uint64_t(4) * lightDims_.x * lightDims_.y * lightDims_.z : 0;
    const bool buffers = !ctx_->usesImages();
    const int lanes = rayLanes_ && buffers ? RaycastKernel::kCpuLanes : 1;
    const bool index64 =
        lanes > 1 &&
        (index64_ || needsIndex64(std::uint64_t(dims_.x) * dims_.y * dims_.z, lightValues));
    const std::string dataOptions = dataFormat_.options() + (index64 ? " -DKL_INDEX64" : "");
    auto& raycast = raycastKernels_[raycastOptions(params.mode, params.camera.orthographic,
                                                   ctx_->usesImages(), skipEmpty_, storage, lanes,
                                                   params.integration, dataOptions)];
    if (!raycast)
        raycast = std::make_unique<RaycastKernel>(*ctx_, params.mode, params.camera.orthographic,
                                                  skipEmpty_, storage, lanes, params.integration,
                                                  dataOptions);
    const bool images = ctx_->usesImages();
    const cl::Memory& volume = images ? static_cast<const cl::Memory&>(volumeImage_)
                                      : static_cast<const cl::Memory&>(volumeBuffer_);
    const cl::Memory& dummy = images ? static_cast<const cl::Memory&>(dummyImage_)
                                     : static_cast<const cl::Memory&>(dummyBuffer_);
    const cl::Memory& shape = cues.object ? sampledShape() : dummy;
    const cl::Memory& light = cues.lightVolume ? sampledLight() : dummy;
    (*raycast)(volume, shape, light, transferBuffer_, occupancyBuffer_, imageBuffer_, rp,
               *segments);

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
    computeShape();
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
    forEachLightCell([&](std::size_t i, std::size_t at) {
        out[i] = {raw[at].s[0], raw[at].s[1], raw[at].s[2]};
    });
    return out;
}

void Renderer::forEachLightCell(const std::function<void(std::size_t, std::size_t)>& f) const {
    const glm::ivec3 m = lightDims_;
    const glm::ivec3 s = ctx_->usesImages() ? xFastestStrides(m) : lightStrides_;
    std::size_t i = 0;
    for (int z = 0; z < m.z; ++z)
        for (int y = 0; y < m.y; ++y)
            for (int x = 0; x < m.x; ++x, ++i)
                f(i, std::size_t(x) * s.x + std::size_t(y) * s.y + std::size_t(z) * s.z);
}

std::vector<std::uint8_t> Renderer::readSampled(const cl::Memory& memory, glm::ivec3 dims,
                                                std::size_t bytesPerItem, const std::string& what) {
    std::vector<std::uint8_t> raw(std::size_t(dims.x) * dims.y * dims.z * bytesPerItem);
    withClErrors("reading " + what, [&] {
        if (ctx_->usesImages()) {
            cl::array<cl::size_type, 3> origin{0, 0, 0};
            cl::array<cl::size_type, 3> region{cl::size_type(dims.x), cl::size_type(dims.y),
                                               cl::size_type(dims.z)};
            ctx_->queue().enqueueReadImage(static_cast<const cl::Image3D&>(memory), CL_TRUE, origin,
                                           region, 0, 0, raw.data());
        } else {
            ctx_->queue().enqueueReadBuffer(static_cast<const cl::Buffer&>(memory), CL_TRUE, 0,
                                            raw.size(), raw.data());
        }
    });
    ctx_->finish();
    return raw;
}

std::vector<float> Renderer::storedShapeVolume(Storage storage) {
    ensureShape(storage);
    const std::vector<std::uint8_t> raw =
        readSampled(sampledShape(), dims_, shapeStorageBytes(storage), "the stored g volume");
    std::vector<float> g(std::size_t(dims_.x) * dims_.y * dims_.z);
    for (std::size_t i = 0; i < g.size(); ++i) {
        if (storage == Storage::Float) {
            std::memcpy(&g[i], raw.data() + 4 * i, 4);
        } else if (storage == Storage::Half) {
            std::uint16_t h = 0;
            std::memcpy(&h, raw.data() + 2 * i, 2);
            g[i] = halfToFloat(h);
        } else {
            g[i] = shapeWindow_->decode(raw[i]);
        }
    }
    return g;
}

std::vector<glm::vec3> Renderer::storedLightVolume(const RenderParams& params) {
    ensureLight(params, cuesOf(params.mode).rdrs10);
    storeLight(params.lightStorage);
    const Storage storage = params.lightStorage;
    const std::size_t item = lightStorageBytes(storage);
    const std::vector<std::uint8_t> raw =
        readSampled(sampledLight(), lightDims_, item, "the stored light volume");
    std::vector<glm::vec3> L(raw.size() / item);
    forEachLightCell([&](std::size_t i, std::size_t cell) {
        for (int c = 0; c < 3; ++c) {
            const std::uint8_t* at = raw.data() + cell * item;
            if (storage == Storage::Float) {
                std::memcpy(&L[i][c], at + 4 * c, 4);
            } else if (storage == Storage::Half) {
                std::uint16_t h = 0;
                std::memcpy(&h, at + 2 * c, 2);
                L[i][c] = halfToFloat(h);
            } else {
                L[i][c] = decodeLightByte(at[c], float(lightKey_->intensity[c]));
            }
        }
    });
    return L;
}

Renderer::VolumeBytes Renderer::volumeBytes() const {
    VolumeBytes b;
    const bool images = ctx_->usesImages();
    if (shapeStored_) {
        const std::size_t n = std::size_t(dims_.x) * dims_.y * dims_.z;
        b.shapeSampled = n * shapeStorageBytes(*shapeStored_);
        b.shapeFloat =
            shapeBuffer_ && (images || *shapeStored_ != Storage::Float) ? n * sizeof(float) : 0;
    }
    if (lightStored_) {
        const std::size_t n = std::size_t(lightDims_.x) * lightDims_.y * lightDims_.z;
        b.lightSampled = n * lightStorageBytes(lightStored_->storage);
        b.lightFloat = lightBuffer_() && (images || lightStored_->storage != Storage::Float)
                           ? n * sizeof(cl_float4)
                           : 0;
    }
    return b;
}

} // namespace keylight
