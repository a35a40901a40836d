#pragma once
// Device-resident volumes as objects (issue 13): each owns its buffers (float working copy,
// stored copy in a buffer or an image), knows its bytes, and hands the ray cast what to sample and
// how to decode it (STYLE.md "Host"; VTK's vtkVolumeTexture). The Renderer computes them and
// enqueues the kernels.
#include "common/storage.h"
#include "host/device.h"
#include "host/device_data.h"
#include "host/storage.h"

#include <glm/glm.hpp>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace keylight {

/// Allocations on one device with the project's errors, and 3D images copied from buffers in
/// formats checked to sample right on the device (imageFormatWorks, probed once per format).
class DeviceAllocator {
public:
    explicit DeviceAllocator(ClContext& ctx) : ctx_(ctx) {}
    ClContext& context() { return ctx_; }
    /// A read-write buffer; beyond CL_DEVICE_MAX_MEM_ALLOC_SIZE an Error naming `what`.
    cl::Buffer allocate(std::size_t bytes, const std::string& what) const;
    /// A read-only image of `dims` holding the buffer's bytes; an Error naming `what` where the
    /// device cannot sample `format` (CL_FLOAT is taken as working, unprobed).
    cl::Image3D imageFromBuffer(const cl::Buffer& buffer, glm::ivec3 dims,
                                const cl::ImageFormat& format, const std::string& what);

private:
    ClContext& ctx_;
    std::map<std::pair<cl_channel_order, cl_channel_type>, bool> formatWorks_;
};

/// Reads a buffer, or on image devices an image of dims, of bytesPerItem per cell.
std::vector<std::uint8_t> readDeviceMemory(ClContext& ctx, const cl::Memory& memory,
                                           glm::ivec3 dims, std::size_t bytesPerItem,
                                           const std::string& what);

/// A computed volume on the device, g or the light: its float working copy (filled by the
/// Renderer's kernels), the stored copy the ray cast samples (float, half or 8-bit; a buffer, or
/// an image on image devices), the decode parameters of the 8-bit format and what the stored copy
/// was made from.
class DeviceVolume {
public:
    enum class Kind {
        Shape, ///< g: one float per voxel (CL_R images; shape_pack_*, ByteWindow decode)
        Light, ///< L: a float4 per cell, rgb used (CL_RGBA images; light_pack_*, L_c / I_c)
    };
    /// name: "the shape volume", for allocations and errors; dims: until allocateFloat's.
    DeviceVolume(DeviceAllocator& memory, Kind kind, std::string name, glm::ivec3 dims = {});

    glm::ivec3 dims() const { return dims_; }
    /// Cell strides along x, y, z of the float and stored buffers (images are x fastest).
    glm::ivec3 strides() const { return strides_; }
    /// Number of float working copies made so far (a new one makes the stored copy stale).
    std::uint64_t version() const { return version_; }

    /// Allocates the float working copy of dims (x fastest until computed() says otherwise); the
    /// previous one, and the stored copy, stay until replaced.
    const cl::Buffer& allocateFloat(glm::ivec3 dims);
    /// The float copy now holds new values in layout `strides`; the stored copy is stale.
    void computed(glm::ivec3 strides);
    bool hasFloat() const { return float_() != nullptr; }
    /// Releases the float copy (once a stored copy written without it is there: storeWritten).
    void releaseFloat() { float_ = cl::Buffer(); }
    const cl::Buffer& floatBuffer() const;

    /// The 8-bit g encoding's window (Shape); set before storing 8-bit g.
    const std::optional<ByteWindow>& window() const { return window_; }
    void setWindow(ByteWindow window) { window_ = window; }
    /// The intensity I the light was swept with (Light; 8-bit light stores L_c / I_c).
    glm::dvec3 intensity() const { return intensity_; }
    void setIntensity(glm::dvec3 intensity) { intensity_ = intensity; }

    /// Whether the stored copy is in `storage` and made from the current float copy.
    bool isStored(Storage storage) const {
        return stored_ && stored_->storage == storage && stored_->version == version_;
    }
    /// Makes the stored copy in `storage` from the float copy unless it is current (isStored);
    /// the new copy is built before the old one goes, so a failure leaves the old one intact.
    /// keepFloat false: the float copy is released once it is not what the ray cast samples.
    void store(Storage storage, bool keepFloat);
    /// A stored copy in `storage` (buffer devices, not Float) written by `write` itself, with no
    /// float copy (the lane shape filter).
    template <class Write> void storeWritten(Storage storage, Write write) {
        cl::Buffer packed = allocateStored(storage);
        write(packed);
        adoptStored(storage, std::move(packed));
    }
    /// What the ray cast samples: the stored copy (or the float buffer for Float on buffers).
    const cl::Memory& sampled() const;

    /// The float copy read back, x fastest: g per voxel, or r, g, b per cell.
    std::vector<float> readFloat();
    /// The stored copy as the ray cast samples it (from the image on image devices), read back and
    /// decoded, in readFloat()'s order.
    std::vector<float> readStored();

    /// Device bytes: the stored copy (0 before one is made) and the float copy kept beside it (0
    /// where the float buffer is itself what is sampled, or is released).
    struct Bytes {
        std::size_t sampled = 0, working = 0;
    };
    Bytes bytes() const;

private:
    struct StoredKey {
        Storage storage;
        std::uint64_t version;
    };
    std::size_t cells() const { return std::size_t(dims_.x) * dims_.y * dims_.z; }
    std::size_t storedBytesPerCell(Storage storage) const;
    int channels() const { return kind_ == Kind::Shape ? 1 : 3; }
    cl::Buffer allocateStored(Storage storage);
    void adoptStored(Storage storage, cl::Buffer packed);
    void pack(Storage storage, const cl::Buffer& out);
    /// values[i * channels() + c] = at(cell, c) for every cell, i its x-fastest index.
    template <class At> std::vector<float> gather(glm::ivec3 strides, At at) const;

    DeviceAllocator& memory_;
    Kind kind_;
    std::string name_;
    glm::ivec3 dims_{0};
    glm::ivec3 strides_{0};
    std::uint64_t version_ = 0;
    cl::Buffer float_;
    std::optional<StoredKey> stored_;
    cl::Buffer packed_; ///< half or 8-bit copy (buffer devices)
    cl::Image3D image_; ///< the stored copy on image devices
    std::optional<ByteWindow> window_;
    glm::dvec3 intensity_{0.0};
    std::map<Storage, std::unique_ptr<ShapePackKernel>> shapePack_;
    std::map<Storage, std::unique_ptr<LightPackKernel>> lightPack_;
};

/// The data volume on the device in its format (host/device_data.h): the buffer the kernels read,
/// and on image devices its float image, which the ray cast and the light sweep sample.
class DeviceData {
public:
    /// Uploads voxels values of format (typed, or float f) as `name` ('bonsai').
    DeviceData(DeviceAllocator& memory, glm::ivec3 dims, const DeviceDataFormat& format,
               const void* data, std::size_t voxels, const std::string& name);
    const DeviceDataFormat& format() const { return format_; }
    glm::ivec3 dims() const { return dims_; }
    const cl::Buffer& buffer() const { return buffer_; }
    /// What the kernels sample: the image on image devices, else the buffer.
    const cl::Memory& sampled() const;

private:
    glm::ivec3 dims_;
    DeviceDataFormat format_;
    bool images_;
    cl::Buffer buffer_;
    cl::Image3D image_;
};

} // namespace keylight
