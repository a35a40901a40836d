#pragma once
// Host wrappers of kernels/storage.cl: packing the float g and light volumes into the stored
// formats the ray cast samples (docs/model.md "Storage precision"), and the range of g that the
// 8-bit g encoding spans.
#include "common/params.h"
#include "common/storage.h"
#include "host/device.h"

#include <glm/glm.hpp>

namespace keylight {

/// Bytes per voxel of a stored g volume: 4, 2, 1.
std::size_t shapeStorageBytes(Storage storage);
/// Bytes per cell of a stored light volume (four channels, rgb used): 16, 8, 4.
std::size_t lightStorageBytes(Storage storage);
/// Image format of a stored volume on the image path (CL_R or CL_RGBA; FLOAT, HALF_FLOAT,
/// UNORM_INT8).
cl::ImageFormat storageImageFormat(Storage storage, bool rgba);

/// Whether the device samples 3D images of `format` correctly: a 2x1x1 image sampled between its
/// two texels must give their mean. Some drivers get a format wrong (PoCL 3.1 returns garbage from
/// single-channel CL_HALF_FLOAT images), and a wrong g or light volume must not render silently.
bool imageFormatWorks(ClContext& ctx, const cl::ImageFormat& format);

/// shape_pack_half / shape_pack_byte: count floats of g into count halfs or bytes.
class ShapePackKernel {
public:
    ShapePackKernel(ClContext& ctx, Storage storage); ///< Half or Byte
    /// window: the 8-bit encoding's range (Byte only).
    void operator()(const cl::Buffer& g, const cl::Buffer& out, std::size_t count,
                    const ByteWindow& window);

private:
    ClContext& ctx_;
    Storage storage_;
    cl::Kernel kernel_;
};

/// light_pack_byte's factor per channel: rgb 255 / I_c (0 where I_c = 0), w 0 (8-bit light stores
/// L_c / I_c).
cl_float4 lightByteInverse(glm::dvec3 intensity);

/// light_pack_half / light_pack_byte: count float4 cells into count half4 or uchar4.
class LightPackKernel {
public:
    LightPackKernel(ClContext& ctx, Storage storage); ///< Half or Byte
    /// intensity: the key light I that the sweep started from (Byte stores L_c / I_c).
    void operator()(const cl::Buffer& light, const cl::Buffer& out, std::size_t count,
                    glm::dvec3 intensity);

private:
    ClContext& ctx_;
    Storage storage_;
    cl::Kernel kernel_;
};

/// shape_range: min and max of count floats of g, folded on the host.
class ShapeRangeKernel {
public:
    explicit ShapeRangeKernel(ClContext& ctx);
    ByteWindow operator()(const cl::Buffer& g, std::size_t count);

private:
    ClContext& ctx_;
    cl::Kernel kernel_;
    cl::Buffer partial_;
};

} // namespace keylight
