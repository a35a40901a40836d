#include "host/renderer.h"

#include "common/error.h"
#include "common/progress.h"
#include "host/cl_error.h"
#include "host/preintegration.h"
#include "host/raycast.h"
#include "host/shape_volume.h"

#include <algorithm>
#include <cmath>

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
    : ctx_(std::move(ctx)), memory_(*ctx_), dims_(volume.dims), spacing_(volume.spacing),
      orientation_(volume.orientation), window_(volume.windowLo, volume.windowHi),
      shape_(memory_, DeviceVolume::Kind::Shape, "the shape volume", dims_),
      light_(memory_, DeviceVolume::Kind::Light, "the light volume") {
    if (volume.voxelCount() == 0 || volume.f.size() != volume.voxelCount())
        throw InputError("volume '" + volume.name +
                         "' has no voxels or a size that disagrees "
                         "with its dimensions");
    upload(volume.f.data(), volume.f.size(), buildMinMaxGrid(volume), volume.name, tf);
}

Renderer::Renderer(std::shared_ptr<ClContext> ctx, const Volume& window, const RawVolume& raw,
                   const TransferFunction& tf)
    : ctx_(std::move(ctx)), memory_(*ctx_), dims_(raw.dims), spacing_(raw.spacing),
      orientation_(window.orientation), window_(window.windowLo, window.windowHi),
      shape_(memory_, DeviceVolume::Kind::Shape, "the shape volume", dims_),
      light_(memory_, DeviceVolume::Kind::Light, "the light volume") {
    if (raw.voxelCount() == 0 || raw.bytes.size() != raw.voxelCount() * voxelSize(raw.type) ||
        window.dims != raw.dims)
        throw InputError("volume '" + window.name +
                         "' has no voxels or a size that disagrees with its dimensions");
    if (const auto typed = typedDataFormat(raw.type, window_.x, window_.y, ctx_->usesImages())) {
        upload(raw.bytes.data(), raw.voxelCount(), buildMinMaxGrid(raw, *typed), window.name, tf,
               *typed);
    } else if (window.f.size() == window.voxelCount()) {
        upload(window.f.data(), window.f.size(), buildMinMaxGrid(window), window.name, tf);
    } else {
        const Volume f = normalize(raw, window_);
        upload(f.f.data(), f.f.size(), buildMinMaxGrid(f), window.name, tf);
    }
}

void Renderer::upload(const void* data, std::size_t voxels, MinMaxGrid grid,
                      const std::string& name, const TransferFunction& tf,
                      const DeviceDataFormat& format) {
    data_.emplace(memory_, dims_, format, data, voxels, name);
    // The lane kernels (CPU devices) index the data with 32-bit lanes.
    lanesFit_ = !ctx_->usesImages() && std::uint64_t(voxels) < kLaneIndexLimit;
    dummyBuffer_ = memory_.allocate(sizeof(cl_float4), "a placeholder buffer");
    if (ctx_->usesImages())
        dummyImage_ = withClErrors("creating a placeholder image", [&] {
            return cl::Image3D(ctx_->context(), CL_MEM_READ_ONLY,
                               cl::ImageFormat(CL_RGBA, CL_FLOAT), 1, 1, 1);
        });
    transferBuffer_ =
        memory_.allocate(sizeof(cl_float4) * kTransferTableSize, "the transfer function");
    minMax_ = std::move(grid);
    occupancyBuffer_ =
        memory_.allocate(kOccupancyBytesPerBrick * minMax_.minMax.size(), "the occupancy grid");
    setTransferFunction(tf);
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
                              SegmentTable{memory_.allocate(bytes, "the pre-integration table")});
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
    if (shape_.hasFloat())
        return;
    const cl::Buffer& g = shape_.allocateFloat(dims_);
    ShapeFilterKernel filter(*ctx_, shapeLanes(), data_->format().options());
    const ProgressStage stage("shape pre-pass");
    filter(data_->buffer(), g, dims_);
    if (stage.reporting()) // the stage's time is the kernel's
        ctx_->finish();
}

void Renderer::ensureShape(Storage storage) {
    // A storage change repacks the float g; the filter never runs again (docs/model.md) unless
    // its float copy was released (setKeepFloatCopies).
    if (shape_.isStored(storage))
        return;
    if (!keepFloat_ && !shape_.hasFloat() && storage != Storage::Float && shapeLanes()) {
        // The float copy would be released at once: the lane filter writes the stored g itself
        // (for 8 bits after a pass that only finds g's range), the same bytes, a quarter or half
        // of the memory.
        ShapeFilterKernel filter(*ctx_, true, data_->format().options());
        const ProgressStage stage("shape pre-pass");
        if (storage == Storage::Byte && !shape_.window())
            shape_.setWindow(filter.range(data_->buffer(), dims_));
        shape_.storeWritten(storage, [&](const cl::Buffer& out) {
            filter.stored(data_->buffer(), out, dims_, storage,
                          shape_.window().value_or(ByteWindow{}));
        });
        if (stage.reporting())
            ctx_->finish();
        return;
    }
    computeShape();
    if (storage == Storage::Byte)
        shapeWindow(); // the pack encodes with it, the decode needs it after the float copy goes
    shape_.store(storage, keepFloat_);
}

ByteWindow Renderer::shapeWindow() {
    if (!shape_.window()) {
        computeShape();
        shape_.setWindow(ShapeRangeKernel(*ctx_)(shape_.floatBuffer(),
                                                 std::size_t(dims_.x) * dims_.y * dims_.z));
    }
    return *shape_.window();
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

void Renderer::ensureLight(const RenderParams& params, bool rdrs10, bool storedByte) {
    const LightKey key = lightKeyOf(params, rdrs10);
    if (lightKey_ && *lightKey_ == key && light_.hasFloat())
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
    if (plans.front().lightDims != light_.dims() || !light_.hasFloat() || !ringBuffer_()) {
        const glm::ivec3 m = plans.front().lightDims;
        light_.allocateFloat(m);
        const std::size_t slot = LightPropagationKernels::slotBytes(m);
        ringBuffer_ =
            memory_.allocate(LightPropagationKernels::kRingSlots * slot, "the light slice ring");
        productBuffer_ = memory_.allocate(slot, "the light product slice");
    }
    // At a light scale other than 1 the lane sweep reads the data through 64-bit plane and row
    // bases (kl_scaled_sample), so it runs for volumes of 2^31 voxels or more too.
    const bool laneSweepFits =
        lanesFit_ || (!ctx_->usesImages() && plans.front().lightDims != dims_);
    const int lanes = lightLanes_ && laneSweepFits ? LightPropagationKernels::kCpuLanes : 1;
    auto& kernels = lightKernels_[{rdrs10, skipEmpty_, lanes}];
    if (!kernels)
        kernels = std::make_unique<LightPropagationKernels>(*ctx_, rdrs10, skipEmpty_, lanes,
                                                            data_->format().options());
    const cl::Memory& volume = data_->sampled();
    ctx_->countStep("light_volume");
    // Light scale 1 on buffers: the taps read the data slice by slice, rows along u: the data
    // itself for u = x, else a copy with u fastest (kernels/light_sweep.cl), one at a time, made
    // when a sweep first needs it and kept until another u needs the other one.
    const bool sliced = !ctx_->usesImages() && light_.dims() == dims_;
    // Axis blending: the first sweep writes its share of L, the others add theirs. For an 8-bit
    // light whose float copy would go at once, the last sweep stores its sum in 8 bits itself (the
    // bytes light_pack_byte would make) where it writes rows of the volume along x and reads the
    // data itself (not along x: no data copy or chunk of planes beside the two lights).
    const bool packs = storedByte && !keepFloat_ && !ctx_->usesImages() &&
                       plans.back().axisU == 0 && plans.back().axisK != 0 && strides.x == 1;
    const ProgressStage stage("light sweep");
    auto sweepAll = [&](const cl::Buffer* packed) {
        for (std::size_t i = 0; i < plans.size(); ++i) {
            const cl::Buffer* slices = nullptr;
            const int u = plans[i].axisU;
            if (sliced && u == 0) {
                slices = &data_->buffer();
            } else if (sliced) {
                if (!transposedBuffer_ || transposedAxis_ != u) {
                    transposedBuffer_.reset();
                    transposedBuffer_ = memory_.allocate(
                        std::size_t(dims_.x) * dims_.y * dims_.z * data_->format().bytesPerVoxel(),
                        std::string("the data volume's ") + "xyz"[u] +
                            "-fastest copy (light scale 1)");
                    kernels->transpose(data_->buffer(), dims_, *transposedBuffer_, u);
                    transposedAxis_ = u;
                }
                slices = &*transposedBuffer_;
            }
            SweepPack pack;
            if (packed && i + 1 == plans.size()) {
                pack = {packed, lightByteInverse(key.intensity)};
                // Beside the float and the 8-bit light, a ring of the two slots that a sweep
                // writing rows uses (the 16-slot ring of a sweep along x goes, and the data copy).
                ringBuffer_ = cl::Buffer();
                transposedBuffer_.reset();
                ringBuffer_ = memory_.allocate(
                    2 * LightPropagationKernels::slotBytes(light_.dims()), "the light slice ring");
            }
            kernels->sweep(plans[i], i > 0, volume, slices, transferBuffer_, clearEnds(table_),
                           occupancyBuffer_, occupancy_.dims, ringBuffer_, productBuffer_,
                           light_.floatBuffer(), {}, pack);
            // Progress per swept axis: the sweep's slices are host/light_volume.cpp's.
            if (stage.reporting()) {
                ctx_->finish();
                stage.update(double(i + 1) / double(plans.size()));
            }
        }
    };
    light_.setIntensity(key.intensity);
    light_.computed(strides);
    if (packs) {
        light_.storeWritten(Storage::Byte, [&](const cl::Buffer& out) { sweepAll(&out); });
        light_.releaseFloat();
    } else {
        sweepAll(nullptr);
    }
    lightKey_ = key;
    if (!keepFloat_) // the scratch goes; storing releases the float light once packed
        ringBuffer_ = productBuffer_ = cl::Buffer(), transposedBuffer_.reset();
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
                             light_.isStored(params.lightStorage);
        if (!current) {
            ensureLight(params, cues.rdrs10, params.lightStorage == Storage::Byte);
            light_.store(params.lightStorage, keepFloat_);
        }
    }
    if (cues.object)
        ensureShape(params.shapeStorage);
    RaycastParams rp = makeRaycastParams(dims_, spacing_, lightDims(params), kTransferTableSize,
                                         params, orientation_);
    if (cues.lightVolume) {
        const glm::ivec3 s = light_.strides();
        rp.lightStride = {{s.x, s.y, s.z, 0}};
    }
    setStorageDecode(rp, lightKey_ ? light_.intensity() : glm::dvec3(0.0),
                     shape_.window().value_or(ByteWindow{}), ctx_->usesImages());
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
        imageBuffer_ = memory_.allocate(bytes, "the image");
        imageBytes_ = bytes;
    }
    // One kernel object per option set, kept across frames (the program cache builds each once).
    const StorageOptions storage{params.lightStorage, params.shapeStorage};
    // The lane ray cast indexes the data's voxels and the light volume's floats with 32-bit
    // lanes, or with 64-bit ones (KL_INDEX64) where either has 2^31 values or more.
    const glm::ivec3 m = light_.dims();
    const std::uint64_t lightValues = cues.lightVolume ? std::uint64_t(4) * m.x * m.y * m.z : 0;
    const bool buffers = !ctx_->usesImages();
    const int lanes = rayLanes_ && buffers ? RaycastKernel::kCpuLanes : 1;
    const bool index64 =
        lanes > 1 &&
        (index64_ || needsIndex64(std::uint64_t(dims_.x) * dims_.y * dims_.z, lightValues));
    const std::string dataOptions = data_->format().options() + (index64 ? " -DKL_INDEX64" : "");
    auto& raycast = raycastKernels_[raycastOptions(params.mode, params.camera.orthographic,
                                                   ctx_->usesImages(), skipEmpty_, storage, lanes,
                                                   params.integration, dataOptions)];
    if (!raycast)
        raycast = std::make_unique<RaycastKernel>(*ctx_, params.mode, params.camera.orthographic,
                                                  skipEmpty_, storage, lanes, params.integration,
                                                  dataOptions);
    const cl::Memory& dummy = ctx_->usesImages() ? static_cast<const cl::Memory&>(dummyImage_)
                                                 : static_cast<const cl::Memory&>(dummyBuffer_);
    const cl::Memory& shape = cues.object ? shape_.sampled() : dummy;
    const cl::Memory& light = cues.lightVolume ? light_.sampled() : dummy;
    (*raycast)(data_->sampled(), shape, light, transferBuffer_, occupancyBuffer_, imageBuffer_, rp,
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
    return shape_.readFloat();
}

std::vector<float> Renderer::storedShapeVolume(Storage storage) {
    ensureShape(storage);
    return shape_.readStored();
}

namespace {
std::vector<glm::vec3> rgbCells(const std::vector<float>& values) {
    std::vector<glm::vec3> rgb(values.size() / 3);
    for (std::size_t i = 0; i < rgb.size(); ++i)
        rgb[i] = {values[3 * i], values[3 * i + 1], values[3 * i + 2]};
    return rgb;
}
} // namespace

std::vector<glm::vec3> Renderer::lightVolume(const RenderParams& params) {
    ensureLight(params, cuesOf(params.mode).rdrs10);
    return rgbCells(light_.readFloat());
}

std::vector<glm::vec3> Renderer::storedLightVolume(const RenderParams& params) {
    ensureLight(params, cuesOf(params.mode).rdrs10, params.lightStorage == Storage::Byte);
    light_.store(params.lightStorage, keepFloat_);
    return rgbCells(light_.readStored());
}

Renderer::VolumeBytes Renderer::volumeBytes() const {
    const DeviceVolume::Bytes shape = shape_.bytes(), light = light_.bytes();
    return {shape.sampled, shape.working, light.sampled, light.working};
}

} // namespace keylight
