#include "host/shape_volume.h"

#include "common/error.h"
#include "host/cl_error.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace keylight {

namespace {
constexpr int kRowsPerItem = 8;    // KL_SHAPE_ROWS of shape_filter_lanes
constexpr int kPlanesPerItem = 16; // KL_SHAPE_PLANES: the planes a work-item marches through
constexpr int kItemsPerGroup = 4;  // along y: one group covers 32 rows of a block of planes

// shape_filter_lanes' global size: blocks of rows along y (rounded up to whole groups, whose
// spare work-items write (inf, -inf) in the range pass), blocks of planes along z.
cl::NDRange laneItems(glm::ivec3 n) {
    const int blocks = (n.y + kRowsPerItem - 1) / kRowsPerItem;
    return cl::NDRange((blocks + kItemsPerGroup - 1) / kItemsPerGroup * kItemsPerGroup,
                       (n.z + kPlanesPerItem - 1) / kPlanesPerItem);
}
} // namespace

namespace {
std::string laneOptions(const std::string& dataOptions) {
    return "-DKL_LANES=" + std::to_string(ShapeFilterKernel::kLanes) +
           " -DKL_SHAPE_ROWS=" + std::to_string(kRowsPerItem) +
           " -DKL_SHAPE_PLANES=" + std::to_string(kPlanesPerItem) +
           (dataOptions.empty() ? "" : " " + dataOptions);
}
} // namespace

ShapeFilterKernel::ShapeFilterKernel(ClContext& ctx, bool lanes, const std::string& dataOptions)
    : ctx_(ctx), lanes_(lanes), dataOptions_(dataOptions),
      kernel_(lanes ? ctx.programs().kernel("shape_filter.cl", "shape_filter_lanes",
                                            laneOptions(dataOptions))
                    : ctx.programs().kernel("shape_filter.cl", "shape_filter", dataOptions)) {}

cl::Kernel ShapeFilterKernel::variant(const std::string& define) {
    KEYLIGHT_CHECK(lanes_, "the stored g straight from the filter needs the lane kernel");
    return ctx_.programs().kernel("shape_filter.cl", "shape_filter_lanes",
                                  laneOptions(dataOptions_) + " " + define);
}

void ShapeFilterKernel::enqueue(cl::Kernel& kernel, const char* name, const cl::Buffer& f,
                                const cl::Buffer& out, glm::ivec3 n, cl_float2 window) {
    withClErrors(std::string(lanes_ ? "shape_filter_lanes" : name) + " arguments", [&] {
        kernel.setArg(0, f);
        kernel.setArg(1, out);
        kernel.setArg(2, cl_int4{{n.x, n.y, n.z, 0}});
        if (lanes_)
            kernel.setArg(3, window);
    });
    if (lanes_) {
        ctx_.enqueue(name, kernel, laneItems(n), cl::NDRange(kItemsPerGroup, 1));
    } else {
        ctx_.enqueue(name, kernel, cl::NDRange(n.x, n.y, n.z), cl::NDRange(8, 8, 1));
    }
}

void ShapeFilterKernel::operator()(const cl::Buffer& f, const cl::Buffer& g, glm::ivec3 n) {
    // One name in the kernel statistics for both forms (the recompute tests count it).
    enqueue(kernel_, "shape_filter", f, g, n, cl_float2{{0.0f, 0.0f}});
}

ByteWindow ShapeFilterKernel::range(const cl::Buffer& f, glm::ivec3 n) {
    cl::Kernel kernel = variant("-DKL_SHAPE_RANGE");
    // One (min, max) per work-item, indexed by the global size.
    const cl::NDRange global = laneItems(n);
    const std::size_t items = global[0] * global[1];
    // (inf, -inf) where no work-item writes.
    std::vector<cl_float2> values(items, cl_float2{{INFINITY, -INFINITY}});
    const cl::Buffer partial = withClErrors("allocating the g range partials", [&] {
        return cl::Buffer(ctx_.context(), CL_MEM_READ_WRITE | CL_MEM_COPY_HOST_PTR,
                          items * sizeof(cl_float2), values.data());
    });
    enqueue(kernel, "shape_filter_range", f, partial, n, cl_float2{{0.0f, 0.0f}});
    withClErrors("reading the g range", [&] {
        ctx_.queue().enqueueReadBuffer(partial, CL_TRUE, 0, items * sizeof(cl_float2),
                                       values.data());
    });
    ctx_.countDownload(items * sizeof(cl_float2));
    ByteWindow window{INFINITY, -INFINITY}; // folded as ShapeRangeKernel folds its partials
    for (const auto& p : values) {
        window.lo = std::min(window.lo, p.s[0]);
        window.hi = std::max(window.hi, p.s[1]);
    }
    KEYLIGHT_CHECK(std::isfinite(window.lo) && std::isfinite(window.hi),
                   "the g volume has a non-finite value");
    return window;
}

void ShapeFilterKernel::stored(const cl::Buffer& f, const cl::Buffer& out, glm::ivec3 n,
                               Storage storage, const ByteWindow& window) {
    KEYLIGHT_CHECK(storage != Storage::Float, "the float g is operator()'s");
    cl::Kernel kernel = variant(storage == Storage::Byte ? "-DKL_SHAPE_BYTE" : "-DKL_SHAPE_HALF");
    // ShapePackKernel's window argument.
    const double width = double(window.hi) - double(window.lo);
    const cl_float2 w{{window.lo, width > 0 ? float(255.0 / width) : 0.0f}};
    enqueue(kernel, storage == Storage::Byte ? "shape_filter_byte" : "shape_filter_half", f, out, n,
            w);
}

} // namespace keylight
