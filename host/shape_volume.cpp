#include "host/shape_volume.h"

#include "host/cl_error.h"

namespace keylight {

ShapeFilterKernel::ShapeFilterKernel(ClContext& ctx)
    : ctx_(ctx), kernel_(ctx.programs().kernel("shape_filter.cl", "shape_filter", "")) {}

void ShapeFilterKernel::operator()(const cl::Buffer& f, const cl::Buffer& g, glm::ivec3 n) {
    withClErrors("shape_filter arguments", [&] {
        kernel_.setArg(0, f);
        kernel_.setArg(1, g);
        kernel_.setArg(2, cl_int4{{n.x, n.y, n.z, 0}});
    });
    ctx_.enqueue("shape_filter", kernel_, cl::NDRange(n.x, n.y, n.z), cl::NDRange(8, 8, 1));
}

} // namespace keylight
