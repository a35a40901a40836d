#include "host/light_volume.h"

#include "common/error.h"
#include "host/cl_error.h"
#include "host/empty_space.h"

#include <algorithm>
#include <cmath>

namespace keylight {

static cl_int4 unitAxis(int axis) {
    cl_int4 v{{0, 0, 0, 0}};
    v.s[axis] = 1;
    return v;
}

namespace {

// Unit light direction and the light grid's index-space direction (M11). Both renderers share
// unitDirection(), so they pick the same axis even one ulp from a tie.
struct SweepFrame {
    glm::dvec3 omega, cell, w;
    glm::ivec3 lightDims;
};

SweepFrame sweepFrame(glm::ivec3 dataDims, glm::dvec3 spacing, const KeyLight& light,
                      const LightVolumeParams& lp) {
    const auto unit = unitDirection(light.direction);
    if (!unit)
        throw InputError("key light direction must be a finite non-zero vector");
    SweepFrame f;
    f.omega = *unit;
    f.lightDims = lightGridDims(dataDims, lp.scale);
    f.cell = glm::dvec3(dataDims) * spacing / glm::dvec3(f.lightDims);
    f.w = f.omega / f.cell;
    return f;
}

int dominantAxis(glm::dvec3 w) {
    int k = 0;
    for (int i = 1; i < 3; ++i)
        if (std::abs(w[i]) > std::abs(w[k]))
            k = i; // strict: ties go to the lowest axis index
    return k;
}

SweepPlan planAlong(const SweepFrame& f, int k, glm::ivec3 dataDims, glm::dvec3 spacing,
                    const KeyLight& light, const LightVolumeParams& lp, int transferSize) {
    const glm::dvec3 omega = f.omega, cell = f.cell, w = f.w;
    SweepPlan plan;
    plan.lightDims = f.lightDims;
    plan.axisK = k;
    plan.axisU = k == 0 ? 1 : 0;
    plan.axisV = k == 2 ? 1 : 2;
    plan.direction = w[k] >= 0.0 ? 1 : -1;
    plan.firstSlice = plan.direction > 0 ? 0 : plan.lightDims[k] - 1;
    plan.offset = {w[plan.axisU] / std::abs(w[k]), w[plan.axisV] / std::abs(w[k])};
    const double delta0 = std::min(spacing.x, std::min(spacing.y, spacing.z));
    plan.pathRatio = (cell[k] / std::abs(omega[k])) / delta0;

    LightParams& p = plan.params;
    p.dims = {{dataDims.x, dataDims.y, dataDims.z, transferSize}};
    p.lightDims = {{plan.lightDims.x, plan.lightDims.y, plan.lightDims.z, 0}};
    p.axisK = unitAxis(plan.axisK);
    p.axisU = unitAxis(plan.axisU);
    p.axisV = unitAxis(plan.axisV);
    p.slice = {{plan.lightDims[plan.axisU], plan.lightDims[plan.axisV], 0, 0}};
    p.cellToData = {
        {float(cell.x / spacing.x), float(cell.y / spacing.y), float(cell.z / spacing.z), 0.0f}};
    // M13 weights: softness blends the binomial 3x3 with a single centre tap.
    const double b[3] = {1.0, 2.0, 1.0};
    for (int tv = 0; tv < 3; ++tv) {
        for (int tu = 0; tu < 3; ++tu) {
            double weight = lp.softness * b[tu] * b[tv] / 16.0;
            if (tu == 1 && tv == 1)
                weight += 1.0 - lp.softness;
            p.weights[tv].s[tu] = float(weight);
        }
        p.weights[tv].s[3] = 0.0f;
    }
    p.intensity = {
        {float(light.intensity.x), float(light.intensity.y), float(light.intensity.z), 1.0f}};
    p.offset = {
        {float(plan.offset.x), float(plan.offset.y), float(plan.pathRatio), float(lp.chroma)}};
    p.mix = {{float(lp.rdrsBeta), 1.0f, 0.0f, 0.0f}};
    return plan;
}

} // namespace

glm::dvec3 axisBlendWeights(glm::dvec3 w) {
    constexpr double rho0 = 0.75; // docs/model.md "Axis blending"
    const glm::dvec3 a = glm::abs(w);
    const double largest = std::max(a.x, std::max(a.y, a.z));
    glm::dvec3 s(0.0);
    for (int i = 0; i < 3; ++i) {
        const double x = std::clamp((a[i] / largest - rho0) / (1.0 - rho0), 0.0, 1.0);
        s[i] = x * x * (3.0 - 2.0 * x);
    }
    return s / (s.x + s.y + s.z);
}

SweepPlan planSweep(glm::ivec3 dataDims, glm::dvec3 spacing, const KeyLight& light,
                    const LightVolumeParams& lp, int transferSize) {
    const SweepFrame f = sweepFrame(dataDims, spacing, light, lp);
    return planAlong(f, dominantAxis(f.w), dataDims, spacing, light, lp, transferSize);
}

std::vector<SweepPlan> planSweeps(glm::ivec3 dataDims, glm::dvec3 spacing, const KeyLight& light,
                                  const LightVolumeParams& lp, int transferSize) {
    const SweepFrame f = sweepFrame(dataDims, spacing, light, lp);
    if (!lp.axisBlend)
        return {planAlong(f, dominantAxis(f.w), dataDims, spacing, light, lp, transferSize)};
    const glm::dvec3 weights = axisBlendWeights(f.w);
    std::vector<SweepPlan> plans;
    for (int k = 0; k < 3; ++k) {
        if (weights[k] <= 0.0)
            continue;
        SweepPlan plan = planAlong(f, k, dataDims, spacing, light, lp, transferSize);
        plan.weight = weights[k];
        plan.params.mix.s[1] = float(weights[k]);
        plans.push_back(plan);
    }
    return plans;
}

LightPropagationKernels::LightPropagationKernels(ClContext& ctx, bool rdrs10, bool skipEmpty,
                                                 bool lanes)
    : ctx_(ctx), lanes_(lanes) {
    if (lanes && ctx.usesImages())
        throw Error("the lane-packed light sweep needs buffer sampling");
    std::string options = ctx.usesImages() ? "-DKL_USE_IMAGES" : "";
    if (rdrs10)
        options += " -DKL_RDRS10";
    if (skipEmpty)
        options += " -DKL_SKIP_EMPTY";
    const std::string file = lanes ? "light_sweep_lanes.cl" : "light_propagation.cl";
    const std::string suffix = lanes ? "_lanes" : "";
    entry_ = ctx.programs().kernel(file, "light_entry" + suffix, options);
    transmit_ = ctx.programs().kernel(file, "light_transmit" + suffix, options);
    gather_ = ctx.programs().kernel(file, "light_gather" + suffix, options);
    flush_ = ctx.programs().kernel(file, "light_flush" + suffix, options);
}

void LightPropagationKernels::sweep(const SweepPlan& plan, bool accumulate,
                                    const cl::Memory& volume, const cl::Buffer& transfer,
                                    const cl::Buffer& occupancy, glm::ivec3 bricks,
                                    const cl::Buffer& ring, const cl::Buffer& product,
                                    const cl::Buffer& light) {
    LightParams p = plan.params;
    p.mix.s[2] = accumulate ? 1.0f : 0.0f;
    p.bricks = {{bricks.x, bricks.y, bricks.z, kBrickEdge}};
    // Along y or z a slice's cells are contiguous runs of x: the gather writes the volume itself
    // and two slots suffice. Along x the slices go through all kRingSlots and light_flush.
    const bool direct = plan.axisK != 0;
    const int slots = direct ? 2 : kRingSlots;
    p.ring = {{0, 0, direct ? 1 : 0, plan.direction}};
    const int mu = p.slice.s[0], mv = p.slice.s[1];
    // The lane kernels take eight cells along u per work-item.
    const int per = lanes_ ? 8 : 1;
    const cl::NDRange local = lanes_ ? cl::NDRange(4, 8) : cl::NDRange(8, 8);
    const cl::NDRange cells((mu + per - 1) / per, mv);
    const cl::NDRange extended((mu + 2 + per - 1) / per, mv + 2);
    const int count = plan.lightDims[plan.axisK];
    auto flush = [&](int last) { // slots 0 .. last % slots hold the slices up to step `last`
        LightParams f = p;
        f.ring.s[1] = last % slots + 1;
        f.slice.s[2] = plan.firstSlice + (last - last % slots) * plan.direction;
        withClErrors("light_flush arguments", [&] {
            flush_.setArg(0, ring);
            flush_.setArg(1, light);
            flush_.setArg(2, f);
        });
        ctx_.enqueue("light_flush", flush_, cells, local);
    };
    p.slice.s[2] = plan.firstSlice;
    withClErrors("light_entry arguments", [&] {
        entry_.setArg(0, ring);
        entry_.setArg(1, light);
        entry_.setArg(2, p);
    });
    ctx_.enqueue("light_entry", entry_, cells, local);
    for (int s = 1; s < count; ++s) {
        if (!direct && s % slots == 0)
            flush(s - 1);
        p.slice.s[3] = plan.firstSlice + (s - 1) * plan.direction;
        p.slice.s[2] = plan.firstSlice + s * plan.direction;
        p.ring.s[0] = (s - 1) % slots;
        p.ring.s[1] = s % slots;
        withClErrors("light_transmit arguments", [&] {
            transmit_.setArg(0, volume);
            transmit_.setArg(1, transfer);
            transmit_.setArg(2, occupancy);
            transmit_.setArg(3, ring);
            transmit_.setArg(4, product);
            transmit_.setArg(5, p);
        });
        ctx_.enqueue("light_transmit", transmit_, extended, local);
        withClErrors("light_gather arguments", [&] {
            gather_.setArg(0, product);
            gather_.setArg(1, ring);
            gather_.setArg(2, light);
            gather_.setArg(3, p);
        });
        ctx_.enqueue("light_gather", gather_, cells, local);
    }
    if (!direct)
        flush(count - 1);
}

} // namespace keylight
