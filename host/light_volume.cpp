#include "host/light_volume.h"

#include "common/error.h"
#include "host/cl_error.h"
#include "host/empty_space.h"

#include <algorithm>
#include <cmath>

namespace keylight {

constexpr int kTransposeRows = 64; // KL_TRANSPOSE_ROWS of light_transpose_planes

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
    const glm::ivec3 s = xFastestStrides(plan.lightDims);
    p.lightStride = {{s.x, s.y, s.z, 0}};
    return plan;
}

} // namespace

glm::ivec3 xFastestStrides(glm::ivec3 m) {
    return {1, m.x, m.x * m.y};
}

glm::ivec3 sweepStrides(const std::vector<SweepPlan>& plans) {
    KEYLIGHT_CHECK(!plans.empty(), "a light layout for no sweep");
    const glm::ivec3 m = plans.front().lightDims;
    int order[3]; // slowest, middle, fastest
    if (plans.size() == 1) {
        order[0] = plans[0].axisK;
        order[1] = plans[0].axisV;
        order[2] = plans[0].axisU;
    } else if (plans.size() == 2) {
        // The axis neither sweeps along fastest (u of both), the first sweep's axis slowest.
        order[0] = plans[0].axisK;
        order[1] = plans[1].axisK;
        order[2] = 3 - order[0] - order[1];
    } else {
        // One sweep runs along the fastest axis whatever the layout: x (through the ring, whose
        // flush walks u = y fastest, so y is the middle axis); the sweeps along y and z have
        // u = x. That is x fastest.
        return xFastestStrides(m);
    }
    glm::ivec3 s(0);
    s[order[2]] = 1;
    s[order[1]] = m[order[2]];
    s[order[0]] = m[order[2]] * m[order[1]];
    return s;
}

void swapLateralAxes(SweepPlan& plan) {
    LightParams& p = plan.params;
    std::swap(plan.axisU, plan.axisV);
    std::swap(p.axisU, p.axisV);
    std::swap(p.slice.s[0], p.slice.s[1]);
    std::swap(plan.offset.x, plan.offset.y);
    std::swap(p.offset.s[0], p.offset.s[1]);
    for (int tv = 0; tv < 3; ++tv) // weights[t_v + 1].s[t_u + 1]: transposed
        for (int tu = tv + 1; tu < 3; ++tu)
            std::swap(p.weights[tv].s[tu], p.weights[tu].s[tv]);
}

void setLightStrides(std::vector<SweepPlan>& plans, glm::ivec3 s) {
    for (SweepPlan& plan : plans) {
        plan.params.lightStride = {{s.x, s.y, s.z, 0}};
        // u along the layout's fastest axis where that is a lateral axis: the gather then writes
        // rows of consecutive cells.
        if (s[plan.axisU] != 1 && s[plan.axisV] == 1)
            swapLateralAxes(plan);
    }
}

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

glm::vec2 clearEnds(const std::vector<glm::vec4>& table) {
    const int n = int(table.size());
    int lo = -1;
    while (lo + 1 < n && table[lo + 1].w <= 0.0f)
        ++lo;
    int hi = n;
    while (hi - 1 >= 0 && table[hi - 1].w <= 0.0f)
        --hi;
    return {float(lo), float(hi)};
}

LightPropagationKernels::LightPropagationKernels(ClContext& ctx, bool rdrs10, bool skipEmpty,
                                                 int lanes, const std::string& dataOptions)
    : ctx_(ctx), lanes_(lanes) {
    if (lanes != 1 && ctx.usesImages())
        throw Error("the lane-packed light sweep needs buffer sampling");
    std::string options = "-DKL_LANES=" + std::to_string(lanes);
    if (!dataOptions.empty())
        options += " " + dataOptions;
    if (ctx.usesImages())
        options += " -DKL_USE_IMAGES";
    if (rdrs10)
        options += " -DKL_RDRS10";
    if (skipEmpty)
        options += " -DKL_SKIP_EMPTY";
    const std::string file = "light_sweep.cl";
    entry_ = ctx.programs().kernel(file, "light_entry", options);
    transmit_ = ctx.programs().kernel(file, "light_transmit", options);
    gather_ = ctx.programs().kernel(file, "light_gather", options);
    step_ = ctx.programs().kernel(file, "light_step", options);
    flush_ = ctx.programs().kernel(file, "light_flush", options);
    transpose_ = ctx.programs().kernel(file, "light_transpose", options);
    transposePlanes_ = ctx.programs().kernel(file, "light_transpose_planes", options);
    // The data's bytes per voxel on the device (host/device_data.h's options; float without).
    dataBytes_ = dataOptions.find("KL_DATA_UINT8") != std::string::npos ? 1
                 : dataOptions.find("KL_DATA_UINT16") != std::string::npos ||
                         dataOptions.find("KL_DATA_INT16") != std::string::npos
                     ? 2
                     : 4;
}

int LightPropagationKernels::chunkPlanes(int nx, std::size_t dataBytes) {
    return std::min(nx, std::max(8, int(kChunkRowBytes / dataBytes)));
}

glm::ivec3 dataSliceStrides(int fast, glm::ivec3 n) {
    if (fast == 1)
        return {n.y * n.z, 1, n.y}; // y fastest, then z, then x
    if (fast == 2)
        return {n.z, n.x * n.z, 1}; // z fastest, then x, then y
    return {1, n.x, n.x * n.y};
}

void LightPropagationKernels::transpose(const cl::Buffer& data, glm::ivec3 dims,
                                        const cl::Buffer& out, int fast) {
    KEYLIGHT_CHECK(fast == 1 || fast == 2, "light_transpose: y or z fastest");
    const glm::ivec3 st = dataSliceStrides(fast, dims);
    const int a = fast == 1 ? 2 : 0, b = fast == 1 ? 0 : 1; // the other axes, slower first
    const cl_int4 d{{dims.x, dims.y, dims.z, 0}};
    const cl_int4 s{{st.x, st.y, st.z, 0}};
    const cl_int4 axes{{fast, a, b, 0}};
    withClErrors("light_transpose arguments", [&] {
        transpose_.setArg(0, data);
        transpose_.setArg(1, out);
        transpose_.setArg(2, d);
        transpose_.setArg(3, s);
        transpose_.setArg(4, axes);
    });
    ctx_.enqueue("light_transpose", transpose_,
                 cl::NDRange((dims[fast] + lanes_ - 1) / lanes_, dims[a], dims[b]), cl::NullRange);
}

void LightPropagationKernels::sweep(const SweepPlan& plan, bool accumulate,
                                    const cl::Memory& volume, const cl::Buffer* slices,
                                    const cl::Buffer& transfer, glm::vec2 clear,
                                    const cl::Buffer& occupancy, glm::ivec3 bricks,
                                    const cl::Buffer& ring, const cl::Buffer& product,
                                    const cl::Buffer& light, const SweepBoundary& boundary,
                                    const SweepPack& pack) {
    LightParams p = plan.params;
    p.mix.s[2] = accumulate ? 1.0f : 0.0f;
    p.mix.s[3] = pack.cells ? 1.0f : 0.0f;
    const cl::Buffer& packed = pack.cells ? *pack.cells : light; // unwritten without packing
    p.bricks = {{bricks.x, bricks.y, bricks.z, kBrickEdge}};
    p.clear = {{clear.x, clear.y, 0.0f, 0.0f}};
    const glm::ivec3 n{p.dims.s[0], p.dims.s[1], p.dims.s[2]};
    if (slices) {
        if (plan.lightDims != n)
            throw Error("light_sweep: data slices need the light grid to be the data grid");
        // Floats per data slice along k and per row along v, in the layout the taps read: the
        // data itself (u = x) or its copy with u fastest (transpose()).
        const glm::ivec3 st = dataSliceStrides(plan.axisU, n);
        p.view = {{st[plan.axisK], st[plan.axisV], 0, 1}};
    }
    // Another light scale on buffers with lanes (CPU devices): every tap of a slice lies between
    // the same two data planes along k, read as planes (kl_scaled_sample, p.view.w = 2): the data
    // itself along y or z; along x, where a plane's voxels are n.x apart, a chunk of
    // chunkPlanes() planes with y fastest (light_transpose_planes), made again when the slices
    // move past it.
    const bool scaled = !slices && lanes_ > 1 && !ctx_.usesImages() && plan.lightDims != n;
    const cl_int nx = n.x, ny = n.y, nz = n.z;
    int chunkFirst = -1; // first data plane along x in chunk_ (-1: none yet)
    const int planes = chunkPlanes(nx, dataBytes_);
    if (scaled) {
        // The planes' rows run along x (along y in the chunk): the light layout is x fastest here
        // (Renderer::ensureLight follows the sweep only at light scale 1), so u is that axis.
        KEYLIGHT_CHECK(plan.axisU == (plan.axisK == 0 ? 1 : 0),
                       "light_sweep: the scaled lane sweep needs u along the planes' rows");
        if (plan.axisK == 2)
            p.view = {{nx * ny, nx, 0, 2}};
        else if (plan.axisK == 1)
            p.view = {{nx, nx * ny, 0, 2}};
        else
            p.view = {{ny * nz, ny, 0, 2}};
        p.lightDims.s[3] = 0;
        if (plan.axisK == 0)
            withClErrors("allocating the light sweep's data chunk", [&] {
                chunk_ = cl::Buffer(ctx_.context(), CL_MEM_READ_WRITE,
                                    std::size_t(planes) * ny * nz * dataBytes_);
            });
    }
    // The data planes along x that slice K' = tapSlice reads, with one plane of margin (the
    // kernel's float rounding), into the chunk.
    auto ensureChunk = [&](int tapSlice) {
        const float dk = (float(tapSlice) + 0.5f) * p.cellToData.s[0];
        const float k = std::clamp(dk - 0.5f, 0.0f, float(nx - 1));
        const int k0 = std::min(int(std::floor(k)), std::max(nx - 2, 0));
        const int lo = std::max(k0 - 1, 0), hi = std::min(k0 + 2, nx - 1);
        if (chunkFirst >= 0 && lo >= chunkFirst && hi < chunkFirst + planes)
            return;
        chunkFirst = std::clamp(plan.direction > 0 ? lo : hi - planes + 1, 0, nx - planes);
        const cl_int4 d{{nx, ny, nz, planes}};
        withClErrors("light_transpose_planes arguments", [&] {
            transposePlanes_.setArg(0, static_cast<const cl::Buffer&>(volume));
            transposePlanes_.setArg(1, chunk_);
            transposePlanes_.setArg(2, d);
            transposePlanes_.setArg(3, cl_int(chunkFirst));
        });
        ctx_.enqueue("light_transpose_planes", transposePlanes_,
                     cl::NDRange((ny + kTransposeRows - 1) / kTransposeRows, nz), cl::NullRange);
        p.lightDims.s[3] = chunkFirst;
    };
    const cl::Memory& sliceData = slices    ? static_cast<const cl::Memory&>(*slices)
                                  : !scaled ? static_cast<const cl::Memory&>(transfer) // unread
                                  : plan.axisK == 0 ? static_cast<const cl::Memory&>(chunk_)
                                                    : volume;
    // Where u is the layout's fastest axis a slice's rows are contiguous runs: the gather writes
    // the volume itself and two slots suffice. Else the slices go through all kRingSlots and
    // light_flush writes runs along k, which must then be the fastest axis.
    const cl_int4 stride = p.lightStride;
    const bool direct = stride.s[plan.axisU] == 1;
    if (!direct && stride.s[plan.axisK] != 1)
        throw Error("light_sweep: the light layout has neither u nor k fastest");
    if (pack.cells && (!direct || boundary.entry))
        throw Error("light_sweep: packing to 8 bits needs u fastest and the light_entry slice");
    const int slots = direct ? 2 : kRingSlots;
    p.ring = {{0, 0, direct ? 1 : 0, plan.direction}};
    const int mu = p.slice.s[0], mv = p.slice.s[1];
    // KL_LANES cells along u per work-item.
    const int per = lanes_;
    const cl::NDRange local = lanes_ > 1 ? cl::NDRange(2, 8) : cl::NDRange(8, 8);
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
    if (boundary.entry) { // the entry slice handed over by a distributed sweep's upstream rank
        const std::size_t plane = std::size_t(mu) * mv, stride = plane + kSlicePadding;
        if (boundary.entry->size() != 4 * plane)
            throw Error("light_sweep: the entry slice has the wrong size");
        withClErrors("writing the light entry slice", [&] {
            for (int c = 0; c < 4; ++c)
                ctx_.queue().enqueueWriteBuffer(ring, CL_TRUE, c * stride * sizeof(float),
                                                plane * sizeof(float),
                                                boundary.entry->data() + c * plane);
        });
        ctx_.countUpload(4 * plane * sizeof(float));
    } else {
        withClErrors("light_entry arguments", [&] {
            entry_.setArg(0, ring);
            entry_.setArg(1, light);
            entry_.setArg(2, packed);
            entry_.setArg(3, pack.inverse);
            entry_.setArg(4, p);
        });
        ctx_.enqueue("light_entry", entry_, cells, local);
    }
    if (boundary.afterSlice)
        boundary.afterSlice(0, ring, 0);
    // With lanes (CPU devices) one light_step per slice; else light_transmit and light_gather.
    const bool fused = lanes_ > 1;
    const int strips = (mv + kStepRows - 1) / kStepRows;
    if (fused) {
        p.view.s[2] = kStepRows;
        const std::size_t bytes =
            std::size_t(strips) * 3 * 4 * (std::size_t(mu) + 2 + 32) * sizeof(float);
        if (bytes > scratchBytes_) {
            withClErrors("allocating the light step scratch",
                         [&] { scratch_ = cl::Buffer(ctx_.context(), CL_MEM_READ_WRITE, bytes); });
            scratchBytes_ = bytes;
        }
    }
    for (int s = 1; s < count; ++s) {
        if (!direct && s % slots == 0)
            flush(s - 1);
        p.slice.s[3] = plan.firstSlice + (s - 1) * plan.direction;
        p.slice.s[2] = plan.firstSlice + s * plan.direction;
        p.ring.s[0] = (s - 1) % slots;
        p.ring.s[1] = s % slots;
        if (scaled && plan.axisK == 0)
            ensureChunk(p.slice.s[3]);
        // light_step and light_transmit read the same five first arguments.
        auto setTapArgs = [&](cl::Kernel& k) {
            k.setArg(0, volume);
            k.setArg(1, sliceData);
            k.setArg(2, transfer);
            k.setArg(3, occupancy);
            k.setArg(4, ring);
        };
        if (fused) {
            withClErrors("light_step arguments", [&] {
                setTapArgs(step_);
                step_.setArg(5, scratch_);
                step_.setArg(6, light);
                step_.setArg(7, packed);
                step_.setArg(8, pack.inverse);
                step_.setArg(9, p);
            });
            ctx_.enqueue("light_step", step_, cl::NDRange(strips), cl::NDRange(1));
            if (boundary.afterSlice)
                boundary.afterSlice(s, ring, s % slots);
            continue;
        }
        withClErrors("light_transmit arguments", [&] {
            setTapArgs(transmit_);
            transmit_.setArg(5, product);
            transmit_.setArg(6, p);
        });
        ctx_.enqueue("light_transmit", transmit_, extended, local);
        withClErrors("light_gather arguments", [&] {
            gather_.setArg(0, product);
            gather_.setArg(1, ring);
            gather_.setArg(2, light);
            gather_.setArg(3, packed);
            gather_.setArg(4, pack.inverse);
            gather_.setArg(5, p);
        });
        ctx_.enqueue("light_gather", gather_, cells, local);
        if (boundary.afterSlice)
            boundary.afterSlice(s, ring, s % slots);
    }
    if (!direct)
        flush(count - 1);
    chunk_ = cl::Buffer();
}

} // namespace keylight
