#include "host/storage.h"

#include "common/error.h"
#include "host/cl_error.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace keylight {

namespace {

constexpr std::size_t kPackLocal = 64;
constexpr std::size_t kRangeItems = 4096; // partial (min, max) pairs the host folds

const char* packSuffix(Storage storage) {
    KEYLIGHT_CHECK(storage != Storage::Float, "float storage needs no pack kernel");
    return storage == Storage::Half ? "half" : "byte";
}

} // namespace

std::size_t shapeStorageBytes(Storage storage) {
    return storage == Storage::Float ? 4 : storage == Storage::Half ? 2 : 1;
}

std::size_t lightStorageBytes(Storage storage) {
    return 4 * shapeStorageBytes(storage);
}

cl::ImageFormat storageImageFormat(Storage storage, bool rgba) {
    const cl_channel_type type = storage == Storage::Float  ? CL_FLOAT
                                 : storage == Storage::Half ? CL_HALF_FLOAT
                                                            : CL_UNORM_INT8;
    return cl::ImageFormat(rgba ? CL_RGBA : CL_R, type);
}

bool imageFormatWorks(ClContext& ctx, const cl::ImageFormat& format) {
    std::vector<cl::ImageFormat> supported;
    withClErrors("listing the device's 3D image formats", [&] {
        ctx.context().getSupportedImageFormats(CL_MEM_READ_ONLY, CL_MEM_OBJECT_IMAGE3D, &supported);
    });
    if (std::none_of(supported.begin(), supported.end(), [&](const cl::ImageFormat& f) {
            return f.image_channel_order == format.image_channel_order &&
                   f.image_channel_data_type == format.image_channel_data_type;
        }))
        return false;
    // Two texels per channel, 0.25 and 0.75 (exact in every format up to unorm8's 64/255 and
    // 191/255); the sample halfway between them is their mean.
    const int channels = format.image_channel_order == CL_RGBA ? 4 : 1;
    const double texel[2] = {0.25, 0.75};
    std::vector<std::uint8_t> bytes;
    double expected[2] = {0, 0};
    for (int t = 0; t < 2; ++t)
        for (int c = 0; c < channels; ++c) {
            const float v = float(texel[t]);
            if (format.image_channel_data_type == CL_FLOAT) {
                const auto* p = reinterpret_cast<const std::uint8_t*>(&v);
                bytes.insert(bytes.end(), p, p + 4);
                expected[t] = v;
            } else if (format.image_channel_data_type == CL_HALF_FLOAT) {
                const std::uint16_t h = floatToHalf(v);
                bytes.push_back(std::uint8_t(h & 0xff));
                bytes.push_back(std::uint8_t(h >> 8));
                expected[t] = halfToFloat(h);
            } else {
                const auto code = std::uint8_t(std::lround(v * 255.0f));
                bytes.push_back(code);
                expected[t] = code / 255.0;
            }
        }
    return withClErrors("probing a 3D image format", [&] {
        cl::Image3D image(ctx.context(), CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, format, 2, 1, 1,
                          0, 0, bytes.data());
        cl::Buffer out(ctx.context(), CL_MEM_READ_WRITE, sizeof(cl_float4));
        cl::Kernel probe = ctx.programs().kernel("storage.cl", "image_probe", "-DKL_USE_IMAGES");
        probe.setArg(0, image);
        probe.setArg(1, out);
        probe.setArg(2, cl_float4{{1.0f, 0.5f, 0.5f, 0.0f}});
        ctx.enqueue("image_probe", probe, cl::NDRange(1), cl::NDRange(1));
        cl_float4 got{};
        ctx.queue().enqueueReadBuffer(out, CL_TRUE, 0, sizeof got, &got);
        const double want = 0.5 * (expected[0] + expected[1]);
        for (int c = 0; c < channels; ++c)
            if (!(std::abs(got.s[c] - want) <= 1e-3))
                return false;
        return true;
    });
}

ShapePackKernel::ShapePackKernel(ClContext& ctx, Storage storage)
    : ctx_(ctx), storage_(storage),
      kernel_(ctx.programs().kernel("storage.cl", std::string("shape_pack_") + packSuffix(storage),
                                    "")) {}

void ShapePackKernel::operator()(const cl::Buffer& g, const cl::Buffer& out, std::size_t count,
                                 const ByteWindow& window) {
    const std::string name = std::string("shape_pack_") + packSuffix(storage_);
    withClErrors(name + " arguments", [&] {
        kernel_.setArg(0, g);
        kernel_.setArg(1, out);
        kernel_.setArg(2, cl_ulong(count));
        if (storage_ == Storage::Byte) {
            const double width = double(window.hi) - double(window.lo);
            kernel_.setArg(3, cl_float2{{window.lo, width > 0 ? float(255.0 / width) : 0.0f}});
        }
    });
    ctx_.enqueue(name, kernel_, cl::NDRange(count), cl::NDRange(kPackLocal));
}

// Cells per work-item of light_pack_byte (KL_PACK_CELLS): 16 on CPU devices (whole vectors),
// else 1.
static int lightPackCells(const ClContext& ctx, Storage storage) {
    return storage == Storage::Byte && !ctx.info().isGpu ? 16 : 1;
}

cl_float4 lightByteInverse(glm::dvec3 intensity) {
    cl_float4 inverse{{0.0f, 0.0f, 0.0f, 0.0f}};
    for (int c = 0; c < 3; ++c)
        inverse.s[c] = intensity[c] > 0 ? float(255.0 / intensity[c]) : 0.0f;
    return inverse;
}

LightPackKernel::LightPackKernel(ClContext& ctx, Storage storage)
    : ctx_(ctx), storage_(storage),
      kernel_(
          ctx.programs().kernel("storage.cl", std::string("light_pack_") + packSuffix(storage),
                                lightPackCells(ctx, storage) == 1 ? "" : "-DKL_PACK_CELLS=16")) {}

void LightPackKernel::operator()(const cl::Buffer& light, const cl::Buffer& out, std::size_t count,
                                 glm::dvec3 intensity) {
    const std::string name = std::string("light_pack_") + packSuffix(storage_);
    withClErrors(name + " arguments", [&] {
        kernel_.setArg(0, light);
        kernel_.setArg(1, out);
        kernel_.setArg(2, cl_ulong(count));
        if (storage_ == Storage::Byte)
            kernel_.setArg(3, lightByteInverse(intensity));
    });
    const std::size_t cells = std::size_t(lightPackCells(ctx_, storage_));
    const std::size_t items = (count + cells - 1) / cells;
    ctx_.enqueue(name, kernel_, cl::NDRange((items + kPackLocal - 1) / kPackLocal * kPackLocal),
                 cl::NDRange(kPackLocal));
}

ShapeRangeKernel::ShapeRangeKernel(ClContext& ctx)
    : ctx_(ctx), kernel_(ctx.programs().kernel("storage.cl", "shape_range", "")) {}

ByteWindow ShapeRangeKernel::operator()(const cl::Buffer& g, std::size_t count) {
    KEYLIGHT_CHECK(count > 0, "the range of an empty g volume");
    // Contiguous chunks: sequential reads per work-item (a strided walk is cache-hostile on CPUs).
    const std::size_t chunk = (count + kRangeItems - 1) / kRangeItems;
    const std::size_t items = kRangeItems;
    if (!partial_())
        partial_ = withClErrors("allocating the g range partials", [&] {
            return cl::Buffer(ctx_.context(), CL_MEM_READ_WRITE, kRangeItems * sizeof(cl_float2));
        });
    withClErrors("shape_range arguments", [&] {
        kernel_.setArg(0, g);
        kernel_.setArg(1, partial_);
        kernel_.setArg(2, cl_ulong(count));
        kernel_.setArg(3, cl_ulong(chunk));
    });
    ctx_.enqueue("shape_range", kernel_, cl::NDRange(items), cl::NDRange(kPackLocal));
    std::vector<cl_float2> partial(items);
    withClErrors("reading the g range", [&] {
        ctx_.queue().enqueueReadBuffer(partial_, CL_TRUE, 0, items * sizeof(cl_float2),
                                       partial.data());
    });
    ctx_.countDownload(items * sizeof(cl_float2));
    ByteWindow window{INFINITY, -INFINITY};
    for (const auto& p : partial) {
        window.lo = std::min(window.lo, p.s[0]);
        window.hi = std::max(window.hi, p.s[1]);
    }
    KEYLIGHT_CHECK(std::isfinite(window.lo) && std::isfinite(window.hi),
                   "the g volume has a non-finite value");
    return window;
}

} // namespace keylight
