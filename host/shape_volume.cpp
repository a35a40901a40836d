#include "host/shape_volume.h"

#include "host/cl_error.h"

namespace keylight {

namespace {
constexpr int kRowsPerItem = 8;   // KL_SHAPE_ROWS of shape_filter_lanes
constexpr int kItemsPerGroup = 4; // along y: one group covers 16 rows of a plane
} // namespace

ShapeFilterKernel::ShapeFilterKernel(ClContext& ctx, bool lanes, const std::string& dataOptions)
    : ctx_(ctx), lanes_(lanes),
      kernel_(lanes ? ctx.programs().kernel("shape_filter.cl", "shape_filter_lanes",
                                            "-DKL_LANES=" + std::to_string(kLanes) +
                                                " -DKL_SHAPE_ROWS=" + std::to_string(kRowsPerItem) +
                                                (dataOptions.empty() ? "" : " " + dataOptions))
                    : ctx.programs().kernel("shape_filter.cl", "shape_filter", dataOptions)) {}

void ShapeFilterKernel::operator()(const cl::Buffer& f, const cl::Buffer& g, glm::ivec3 n) {
    // One name in the kernel statistics for both forms (the recompute tests count it).
    const char* name = "shape_filter";
    withClErrors(std::string(lanes_ ? "shape_filter_lanes" : name) + " arguments", [&] {
        kernel_.setArg(0, f);
        kernel_.setArg(1, g);
        kernel_.setArg(2, cl_int4{{n.x, n.y, n.z, 0}});
    });
    if (lanes_) {
        const int blocks = (n.y + kRowsPerItem - 1) / kRowsPerItem;
        ctx_.enqueue(name, kernel_, cl::NDRange(blocks, n.z), cl::NDRange(kItemsPerGroup, 1));
    } else {
        ctx_.enqueue(name, kernel_, cl::NDRange(n.x, n.y, n.z), cl::NDRange(8, 8, 1));
    }
}

} // namespace keylight
