#include "host/device_volume.h"

#include "common/error.h"
#include "host/cl_error.h"
#include "host/light_volume.h"

#include <cstring>

namespace keylight {

cl::Buffer DeviceAllocator::allocate(std::size_t bytes, const std::string& what) const {
    const auto& info = ctx_.info();
    if (bytes > info.maxAllocBytes)
        throw Error(what + " needs " + std::to_string(bytes >> 20) +
                    " MiB in one allocation, "
                    "but device " +
                    info.deviceName + " allows at most " +
                    std::to_string(info.maxAllocBytes >> 20) +
                    " MiB (CL_DEVICE_MAX_MEM_ALLOC_SIZE); use a smaller --light-scale or volume");
    return withClErrors("allocating " + what,
                        [&] { return cl::Buffer(ctx_.context(), CL_MEM_READ_WRITE, bytes); });
}

cl::Image3D DeviceAllocator::imageFromBuffer(const cl::Buffer& buffer, glm::ivec3 dims,
                                             const cl::ImageFormat& format,
                                             const std::string& what) {
    // The float format is the data volume's since before storage choices: no probe for it.
    if (format.image_channel_data_type != CL_FLOAT) {
        const auto key = std::make_pair(format.image_channel_order, format.image_channel_data_type);
        auto it = formatWorks_.find(key);
        if (it == formatWorks_.end())
            it = formatWorks_.emplace(key, imageFormatWorks(ctx_, format)).first;
        if (!it->second)
            throw Error("device " + ctx_.info().deviceName + " cannot sample " + what +
                        " as a 3D image of its format (" +
                        (format.image_channel_order == CL_RGBA ? "CL_RGBA" : "CL_R") + ", " +
                        (format.image_channel_data_type == CL_HALF_FLOAT ? "CL_HALF_FLOAT"
                                                                         : "CL_UNORM_INT8") +
                        "): not supported, or its samples are wrong (PoCL 3.1 single-channel "
                        "half images); use --sampling buffer or another storage");
    }
    return withClErrors("copying " + what + " into a 3D image", [&] {
        cl::Image3D image(ctx_.context(), CL_MEM_READ_ONLY, format, dims.x, dims.y, dims.z);
        cl::array<cl::size_type, 3> origin{0, 0, 0};
        cl::array<cl::size_type, 3> region{cl::size_type(dims.x), cl::size_type(dims.y),
                                           cl::size_type(dims.z)};
        ctx_.queue().enqueueCopyBufferToImage(buffer, image, 0, origin, region);
        return image;
    });
}

std::vector<std::uint8_t> readDeviceMemory(ClContext& ctx, const cl::Memory& memory,
                                           glm::ivec3 dims, std::size_t bytesPerItem,
                                           const std::string& what) {
    std::vector<std::uint8_t> raw(std::size_t(dims.x) * dims.y * dims.z * bytesPerItem);
    withClErrors("reading " + what, [&] {
        if (ctx.usesImages()) {
            cl::array<cl::size_type, 3> origin{0, 0, 0};
            cl::array<cl::size_type, 3> region{cl::size_type(dims.x), cl::size_type(dims.y),
                                               cl::size_type(dims.z)};
            ctx.queue().enqueueReadImage(static_cast<const cl::Image3D&>(memory), CL_TRUE, origin,
                                         region, 0, 0, raw.data());
        } else {
            ctx.queue().enqueueReadBuffer(static_cast<const cl::Buffer&>(memory), CL_TRUE, 0,
                                          raw.size(), raw.data());
        }
    });
    ctx.finish();
    return raw;
}

DeviceVolume::DeviceVolume(DeviceAllocator& memory, Kind kind, std::string name, glm::ivec3 dims)
    : memory_(memory), kind_(kind), name_(std::move(name)), dims_(dims),
      strides_(xFastestStrides(dims)) {}

const cl::Buffer& DeviceVolume::allocateFloat(glm::ivec3 dims) {
    const std::size_t bytes = std::size_t(dims.x) * dims.y * dims.z *
                              (kind_ == Kind::Shape ? sizeof(float) : sizeof(cl_float4));
    float_ = memory_.allocate(bytes, name_);
    dims_ = dims;
    strides_ = xFastestStrides(dims);
    return float_;
}

void DeviceVolume::computed(glm::ivec3 strides) {
    strides_ = strides;
    ++version_;
}

const cl::Buffer& DeviceVolume::floatBuffer() const {
    KEYLIGHT_CHECK(hasFloat(), name_ + ": its float copy is not there (released or never made)");
    return float_;
}

std::size_t DeviceVolume::storedBytesPerCell(Storage storage) const {
    return kind_ == Kind::Shape ? shapeStorageBytes(storage) : lightStorageBytes(storage);
}

cl::Buffer DeviceVolume::allocateStored(Storage storage) {
    return memory_.allocate(cells() * storedBytesPerCell(storage),
                            name_ + " (" + storageName(storage) + ")");
}

void DeviceVolume::adoptStored(Storage storage, cl::Buffer packed) {
    packed_ = std::move(packed);
    image_ = cl::Image3D();
    stored_ = StoredKey{storage, version_};
}

void DeviceVolume::pack(Storage storage, const cl::Buffer& out) {
    ClContext& ctx = memory_.context();
    if (kind_ == Kind::Shape) {
        auto& kernel = shapePack_[storage];
        if (!kernel)
            kernel = std::make_unique<ShapePackKernel>(ctx, storage);
        KEYLIGHT_CHECK(storage != Storage::Byte || window_, "8-bit g without its window");
        (*kernel)(float_, out, cells(), window_.value_or(ByteWindow{}));
    } else {
        auto& kernel = lightPack_[storage];
        if (!kernel)
            kernel = std::make_unique<LightPackKernel>(ctx, storage);
        (*kernel)(float_, out, cells(), intensity_);
    }
}

void DeviceVolume::store(Storage storage, bool keepFloat) {
    if (isStored(storage))
        return;
    KEYLIGHT_CHECK(hasFloat(), "packing " + name_ + " whose float copy was released");
    const bool images = memory_.context().usesImages();
    const cl::ImageFormat format = storageImageFormat(storage, kind_ == Kind::Light);
    cl::Buffer packed;
    cl::Image3D image;
    if (storage == Storage::Float) {
        if (images)
            image = memory_.imageFromBuffer(float_, dims_, format, name_);
    } else {
        packed = allocateStored(storage);
        pack(storage, packed);
        if (images) { // the packed buffer is only the image's source
            image = memory_.imageFromBuffer(packed, dims_, format, name_);
            packed = cl::Buffer();
        }
    }
    packed_ = packed;
    image_ = image;
    stored_ = StoredKey{storage, version_};
    if (!keepFloat && (images || storage != Storage::Float))
        float_ = cl::Buffer();
}

const cl::Memory& DeviceVolume::sampled() const {
    KEYLIGHT_CHECK(stored_, name_ + " is sampled before it is stored");
    if (memory_.context().usesImages())
        return image_;
    return stored_->storage == Storage::Float ? float_ : packed_;
}

template <class At> std::vector<float> DeviceVolume::gather(glm::ivec3 strides, At at) const {
    std::vector<float> values(cells() * std::size_t(channels()));
    const glm::ivec3 m = dims_;
    const glm::ivec3 s = strides;
    std::size_t i = 0;
    for (int z = 0; z < m.z; ++z)
        for (int y = 0; y < m.y; ++y)
            for (int x = 0; x < m.x; ++x, ++i) {
                const std::size_t cell =
                    std::size_t(x) * s.x + std::size_t(y) * s.y + std::size_t(z) * s.z;
                for (int c = 0; c < channels(); ++c)
                    values[i * std::size_t(channels()) + std::size_t(c)] = at(cell, c);
            }
    return values;
}

std::vector<float> DeviceVolume::readFloat() {
    ClContext& ctx = memory_.context();
    const std::size_t perCell = kind_ == Kind::Shape ? 1 : 4;
    std::vector<float> raw(cells() * perCell);
    withClErrors("reading " + name_, [&] {
        ctx.queue().enqueueReadBuffer(floatBuffer(), CL_TRUE, 0, raw.size() * sizeof(float),
                                      raw.data());
    });
    ctx.finish();
    if (kind_ == Kind::Shape)
        return raw;
    return gather(strides_, [&](std::size_t cell, int c) { return raw[cell * perCell + c]; });
}

std::vector<float> DeviceVolume::readStored() {
    KEYLIGHT_CHECK(stored_, "reading " + name_ + " before it is stored");
    const Storage storage = stored_->storage;
    const std::size_t item = storedBytesPerCell(storage);
    const std::size_t perCell = kind_ == Kind::Shape ? 1 : 4;
    const std::size_t scalar = item / perCell;
    ClContext& ctx = memory_.context();
    const std::vector<std::uint8_t> raw =
        readDeviceMemory(ctx, sampled(), dims_, item, "the stored copy of " + name_);
    const glm::ivec3 strides = ctx.usesImages() ? xFastestStrides(dims_) : strides_;
    return gather(strides, [&](std::size_t cell, int c) {
        const std::uint8_t* at = raw.data() + cell * item + std::size_t(c) * scalar;
        if (storage == Storage::Float) {
            float v = 0.0f;
            std::memcpy(&v, at, 4);
            return v;
        }
        if (storage == Storage::Half) {
            std::uint16_t h = 0;
            std::memcpy(&h, at, 2);
            return halfToFloat(h);
        }
        return kind_ == Kind::Shape ? window_->decode(*at)
                                    : decodeLightByte(*at, float(intensity_[c]));
    });
}

DeviceVolume::Bytes DeviceVolume::bytes() const {
    Bytes b;
    if (!stored_)
        return b;
    const bool images = memory_.context().usesImages();
    b.sampled = cells() * storedBytesPerCell(stored_->storage);
    const std::size_t floatBytes = kind_ == Kind::Shape ? sizeof(float) : sizeof(cl_float4);
    b.working =
        hasFloat() && (images || stored_->storage != Storage::Float) ? cells() * floatBytes : 0;
    return b;
}

DeviceData::DeviceData(DeviceAllocator& memory, glm::ivec3 dims, const DeviceDataFormat& format,
                       const void* data, std::size_t voxels, const std::string& name)
    : dims_(dims), format_(format), images_(memory.context().usesImages()) {
    ClContext& ctx = memory.context();
    const std::size_t bytes = voxels * format_.bytesPerVoxel();
    buffer_ = memory.allocate(bytes, "the data volume ('" + name + "')");
    withClErrors("uploading the volume",
                 [&] { ctx.queue().enqueueWriteBuffer(buffer_, CL_TRUE, 0, bytes, data); });
    ctx.countUpload(bytes);
    if (images_)
        image_ = memory.imageFromBuffer(buffer_, dims_, storageImageFormat(Storage::Float, false),
                                        "the data volume");
}

const cl::Memory& DeviceData::sampled() const {
    return images_ ? static_cast<const cl::Memory&>(image_)
                   : static_cast<const cl::Memory&>(buffer_);
}

} // namespace keylight
