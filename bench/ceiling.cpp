// Part 5: the machine's ceiling. kernels/ceiling_march.cl marches the ray cast's exact sample
// positions with nothing but a trilinear fetch; each stage's rate is reported against it.
#include "bench/bench_support.h"
#include "host/cl_error.h"
#include "host/light_volume.h"
#include "host/raycast.h"

#include <cmath>
#include <cstdio>

namespace keylight::bench {

namespace {

cl_float4 f4(glm::dvec3 v, double w = 0.0) {
    return cl_float4{{float(v.x), float(v.y), float(v.z), float(w)}};
}

// Host wrapper of ceiling_march; the argument order lives here only.
class CeilingMarchKernel {
public:
    /// lanes: ceiling_march_lanes, eight rays per work-item (as raycast.cl at KL_LANES 8).
    CeilingMarchKernel(ClContext& ctx, bool lanes)
        : ctx_(ctx), lanes_(lanes),
          kernel_(ctx.programs().kernel("ceiling_march.cl",
                                        lanes ? "ceiling_march_lanes" : "ceiling_march", "")) {}

    void operator()(const cl::Buffer& volume, const cl::Buffer& image, const cl::Buffer& counts,
                    glm::ivec3 dims, glm::dvec3 spacing, const RenderParams& rp) {
        const glm::dvec3 extent = glm::dvec3(dims) * spacing;
        const CameraFrame frame = cameraFrame(rp.camera, extent);
        const double tanHalf = std::tan(glm::radians(rp.camera.fovDeg) * 0.5);
        const double delta0 = std::min(spacing.x, std::min(spacing.y, spacing.z));
        withClErrors("ceiling_march arguments", [&] {
            kernel_.setArg(0, volume);
            kernel_.setArg(1, image);
            kernel_.setArg(2, counts);
            kernel_.setArg(3, f4(frame.eye));
            kernel_.setArg(4, f4(frame.forward));
            kernel_.setArg(5, f4(frame.right));
            kernel_.setArg(6, f4(frame.up));
            kernel_.setArg(7, cl_float4{{float(tanHalf * rp.width / rp.height), float(tanHalf),
                                         float(frame.distance), 0.0f}});
            kernel_.setArg(8, f4(extent * 0.5));
            kernel_.setArg(9, f4(1.0 / spacing));
            kernel_.setArg(10, cl_float4{{float(rp.stepScale * delta0), 0.05f, 0.0f, 0.0f}});
            kernel_.setArg(11, cl_int4{{dims.x, dims.y, dims.z, 0}});
            kernel_.setArg(12, cl_int4{{rp.width, rp.height, 0, 0}});
        });
        if (lanes_)
            ctx_.enqueue("ceiling_march", kernel_, cl::NDRange((rp.width + 7) / 8, rp.height),
                         cl::NDRange(2, 4));
        else
            ctx_.enqueue("ceiling_march", kernel_, cl::NDRange(rp.width, rp.height),
                         cl::NDRange(8, 8));
    }

private:
    ClContext& ctx_;
    bool lanes_;
    cl::Kernel kernel_;
};

// Samples the ray cast marches without early termination, from docs/model.md's geometry in
// double precision: t_k = t0 + (k + 0.5) step while t_k < t1.
double geometricSamples(glm::ivec3 dims, glm::dvec3 spacing, const RenderParams& rp) {
    const glm::dvec3 extent = glm::dvec3(dims) * spacing, h = extent * 0.5;
    const CameraFrame f = cameraFrame(rp.camera, extent);
    const double tanHalf = std::tan(glm::radians(rp.camera.fovDeg) * 0.5);
    const double step = rp.stepScale * std::min(spacing.x, std::min(spacing.y, spacing.z));
    double total = 0;
    for (int j = 0; j < rp.height; ++j)
        for (int i = 0; i < rp.width; ++i) {
            const double sx = (2.0 * (i + 0.5) / rp.width - 1.0) * tanHalf * rp.width / rp.height;
            const double sy = (1.0 - 2.0 * (j + 0.5) / rp.height) * tanHalf;
            const glm::dvec3 d = glm::normalize(f.forward + sx * f.right + sy * f.up);
            double t0 = 0.0, t1 = INFINITY;
            for (int a = 0; a < 3; ++a) {
                const double ta = (-h[a] - f.eye[a]) / d[a], tb = (h[a] - f.eye[a]) / d[a];
                t0 = std::max(t0, std::min(ta, tb));
                t1 = std::min(t1, std::max(ta, tb));
            }
            if (t1 > t0)
                total += std::max(0.0, std::ceil((t1 - t0) / step - 0.5));
        }
    return total;
}

// The light sweep by direction and scale: one row per (scale, direction), the kernel time of a
// light rebuild (median; forced by setting the same transfer function again), the sweeps it
// takes (axis blending) and the rate in swept cells per second against the ceiling. Also the
// single scale-1 sweeps against one Table 1 GI+L+O ray cast (issue 11's target b).
nlohmann::json sweepRates(Bench& bench, Renderer& renderer, const BenchVolume& bv,
                          const RenderParams& base, double ceilRate, double rayTable1Ms) {
    struct Direction {
        const char* name;
        glm::dvec3 w;
    };
    const Direction directions[] = {{"x", {1, 0.08, -0.05}},       {"y", {0.05, -1, 0.08}},
                                    {"z", {-0.08, 0.05, -1}},      {"oblique", {0.35, -0.2, -1}},
                                    {"blend 2", {1, -0.92, 0.15}}, {"blend 3", {-1, -1, -1}}};
    nlohmann::json rows = nlohmann::json::array();
    for (double scale : {1.0, 0.5}) {
        for (const Direction& d : directions) {
            RenderParams q = base;
            q.light.scale = scale;
            q.keyLight.direction = d.w;
            const auto plans = planSweeps(bv.volume.dims, bv.volume.spacing, q.keyLight, q.light,
                                          kTransferTableSize);
            std::string axes;
            for (const SweepPlan& plan : plans)
                axes += "xyz"[plan.axisK];
            std::vector<double> ms;
            for (int i = 0; i < bench.warmups() + bench.reps(); ++i) {
                bench.progress(format("%s: light sweep %s, scale %g %d/%d", bv.key.c_str(), d.name,
                                      scale, i + 1, bench.warmups() + bench.reps()));
                renderer.setTransferFunction(bv.tf);
                const double t = timeFrame(renderer, q).stages.light;
                if (i >= bench.warmups())
                    ms.push_back(t);
            }
            const glm::ivec3 m = lightGridDims(bv.volume.dims, scale);
            const double cells = double(m.x) * m.y * m.z;
            const double lightMs = median(ms);
            const double rate = cells * double(plans.size()) / lightMs * 1e-3;
            rows.push_back(
                {{"volume", bv.key},
                 {"scale", scale},
                 {"direction", d.name},
                 {"sweep_axes", axes},
                 {"sweeps", plans.size()},
                 {"light_cells", cells},
                 {"light_ms", lightMs},
                 {"ms_per_sweep", lightMs / double(plans.size())},
                 {"swept_mcells_per_s", rate},
                 {"fraction_of_ceiling", rate / ceilRate},
                 {"sweep_over_table1_raycast", lightMs / double(plans.size()) / rayTable1Ms}});
        }
    }
    return {{"volume", bv.key},
            {"ceiling_msamples_per_s", ceilRate},
            {"table1_raycast_gi_l_o_ms", rayTable1Ms},
            {"rows", rows}};
}

void printSweepRates(const nlohmann::json& sweeps) {
    std::printf("\n== Light sweep by direction (kernel time of one light rebuild; rate = light "
                "cells x sweeps / time, against the ceiling of the same volume; 'vs ray' = "
                "time per sweep / one Table 1 GI+L+O ray cast)\n");
    std::printf("%-22s %6s %-8s %5s %10s %10s %14s %9s %8s\n", "Volume", "scale", "light", "axes",
                "ms", "ms/sweep", "Mcells/s", "ceiling", "vs ray");
    for (const auto& v : sweeps)
        for (const auto& r : v["rows"])
            std::printf("%-22s %6g %-8s %5s %10.1f %10.1f %14.1f %8.0f%% %8.2f\n",
                        r["volume"].get<std::string>().c_str(), r["scale"].get<double>(),
                        r["direction"].get<std::string>().c_str(),
                        r["sweep_axes"].get<std::string>().c_str(), r["light_ms"].get<double>(),
                        r["ms_per_sweep"].get<double>(), r["swept_mcells_per_s"].get<double>(),
                        100.0 * r["fraction_of_ceiling"].get<double>(),
                        r["sweep_over_table1_raycast"].get<double>());
    std::fflush(stdout);
}

} // namespace

nlohmann::json runCeiling(Bench& bench) {
    const int size = bench.smoke() ? 48 : bench.quick() ? 256 : 512;
    ClContext& ctx = bench.ctx();
    // Both marches; the faster is the ceiling (on CPU devices the lanes, as for the ray cast).
    CeilingMarchKernel scalarMarch(ctx, false), laneMarch(ctx, !ctx.usesImages());
    nlohmann::json out = nlohmann::json::array();
    std::vector<std::vector<std::string>> rows;
    std::printf("\n== Machine ceiling: ceiling_march (trilinear fetch + bare composite per "
                "sample, same rays and sample positions; the faster of one ray and eight lanes "
                "per work-item), %dx%d, no early termination\n",
                size, size);
    std::printf("   rates in million samples (cells, voxels) per second and as a share of the "
                "ceiling's; ray casts here run with early termination 0 so their sample count "
                "is the geometric one\n");
    std::printf("%-22s %12s %12s %10s %16s %16s %16s %16s\n", "Volume", "samples", "kernel count",
                "ceiling", "ray GI", "ray GI+L+O", "light sweep", "shape");
    nlohmann::json sweeps = nlohmann::json::array();
    for (const BenchVolume& bv : table1Volumes(bench, false)) {
        const glm::ivec3 dims = bv.volume.dims;
        RenderParams p = benchParams(Mode::GI, size);
        p.earlyTermination = 0.0;
        const double samples = geometricSamples(dims, bv.volume.spacing, p);

        const std::size_t pixels = std::size_t(size) * size;
        cl::Buffer volume(ctx.context(), CL_MEM_READ_ONLY, bv.volume.f.size() * sizeof(float));
        cl::Buffer image(ctx.context(), CL_MEM_WRITE_ONLY, pixels * sizeof(cl_float4));
        cl::Buffer counts(ctx.context(), CL_MEM_WRITE_ONLY, pixels * sizeof(cl_uint));
        withClErrors("uploading the ceiling volume", [&] {
            ctx.queue().enqueueWriteBuffer(volume, CL_TRUE, 0, bv.volume.f.size() * sizeof(float),
                                           bv.volume.f.data());
        });
        std::vector<cl_uint> count(pixels);
        auto march = [&](CeilingMarchKernel& kernel, const char* name, double& kernelSamples) {
            std::vector<double> ms;
            for (int i = 0; i < bench.warmups() + bench.reps(); ++i) {
                bench.progress(format("%s: %s %d/%d", bv.key.c_str(), name, i + 1,
                                      bench.warmups() + bench.reps()));
                ctx.resetStats();
                kernel(volume, image, counts, dims, bv.volume.spacing, p);
                ctx.finish();
                if (i >= bench.warmups())
                    ms.push_back(ctx.kernelStats().at("ceiling_march").totalMs);
            }
            withClErrors("reading the sample counts", [&] {
                ctx.queue().enqueueReadBuffer(counts, CL_TRUE, 0, pixels * sizeof(cl_uint),
                                              count.data());
            });
            kernelSamples = 0;
            for (cl_uint c : count)
                kernelSamples += c;
            return median(ms);
        };
        double kernelSamples = 0, laneSamples = 0;
        const double scalarMs = march(scalarMarch, "ceiling_march", kernelSamples);
        const double laneMs = march(laneMarch, "ceiling_march_lanes", laneSamples);
        const double ceilingMs = std::min(scalarMs, laneMs);
        if (std::abs(laneSamples - kernelSamples) > 1e-5 * kernelSamples)
            std::printf("   %s: ceiling_march_lanes counted %.0f samples, ceiling_march %.0f\n",
                        bv.key.c_str(), laneSamples, kernelSamples);

        Renderer renderer(bench.sharedCtx(), bv.volume, bv.tf);
        const FrameTime first = timeFrame(renderer, benchParams(Mode::GI_L_O, size));
        const double shapeMs = first.stages.shape;
        auto rayMs = [&](Mode mode) {
            RenderParams q = p;
            q.mode = mode;
            std::vector<double> ms;
            for (int i = 0; i < bench.warmups() + bench.reps(); ++i) {
                bench.progress(format("%s: ray cast %s without early termination %d/%d",
                                      bv.key.c_str(), modeName(mode), i + 1,
                                      bench.warmups() + bench.reps()));
                const FrameTime ft = timeFrame(renderer, q);
                if (i >= bench.warmups())
                    ms.push_back(ft.stages.raycast);
            }
            return median(ms);
        };
        const double rayGi = rayMs(Mode::GI), rayFull = rayMs(Mode::GI_L_O);
        std::vector<double> lightMs;
        for (int i = 0; i < bench.reps(); ++i) {
            renderer.setTransferFunction(bv.tf);
            lightMs.push_back(timeFrame(renderer, p).stages.light);
        }
        const glm::ivec3 m = lightGridDims(dims, p.light.scale);
        const double cells = double(m.x) * m.y * m.z, voxels = double(bv.volume.voxelCount());
        const double ceilRateHere = samples / ceilingMs * 1e-3;
        const double rayTable1 = median([&] {
            std::vector<double> ms;
            for (int i = 0; i < bench.reps(); ++i)
                ms.push_back(timeFrame(renderer, benchParams(Mode::GI_L_O, size)).stages.raycast);
            return ms;
        }());
        sweeps.push_back(sweepRates(bench, renderer, bv, p, ceilRateHere, rayTable1));

        const double ceilRate = samples / ceilingMs * 1e-3; // million per second
        auto rate = [](double n, double ms) { return n / ms * 1e-3; };
        const double rGi = rate(samples, rayGi), rFull = rate(samples, rayFull),
                     rLight = rate(cells, median(lightMs)), rShape = rate(voxels, shapeMs);
        out.push_back({{"volume", bv.key},
                       {"image", format("%dx%d", size, size)},
                       {"samples_host", samples},
                       {"samples_kernel", kernelSamples},
                       {"ceiling_ms", ceilingMs},
                       {"ceiling_scalar_ms", scalarMs},
                       {"ceiling_lanes_ms", laneMs},
                       {"samples_kernel_lanes", laneSamples},
                       {"ceiling_msamples_per_s", ceilRate},
                       {"raycast_gi_ms", rayGi},
                       {"raycast_gi_l_o_ms", rayFull},
                       {"raycast_gi_msamples_per_s", rGi},
                       {"raycast_gi_l_o_msamples_per_s", rFull},
                       {"light_cells", cells},
                       {"light_ms", median(lightMs)},
                       {"light_mcells_per_s", rLight},
                       {"shape_voxels", voxels},
                       {"shape_ms", shapeMs},
                       {"shape_mvoxels_per_s", rShape},
                       {"fraction_raycast_gi", rGi / ceilRate},
                       {"fraction_raycast_gi_l_o", rFull / ceilRate},
                       {"fraction_light", rLight / ceilRate},
                       {"fraction_shape", rShape / ceilRate}});
        rows.push_back({bv.key, format("%dx%d", size, size), format("%.0f", samples),
                        format("%.0f", kernelSamples), format("%.4g", ceilingMs),
                        format("%.4g", ceilRate), format("%.4g", rGi), format("%.4g", rFull),
                        format("%.4g", rLight), format("%.4g", rShape),
                        format("%.4g", rGi / ceilRate), format("%.4g", rFull / ceilRate),
                        format("%.4g", rLight / ceilRate), format("%.4g", rShape / ceilRate)});
        auto cell = [](double r, double f) { return format("%7.1f (%4.0f%%)", r, 100.0 * f); };
        std::printf("%-22s %12.0f %12.0f %10.1f %16s %16s %16s %16s\n", bv.label.c_str(), samples,
                    kernelSamples, ceilRate, cell(rGi, rGi / ceilRate).c_str(),
                    cell(rFull, rFull / ceilRate).c_str(), cell(rLight, rLight / ceilRate).c_str(),
                    cell(rShape, rShape / ceilRate).c_str());
        std::fflush(stdout);
    }
    std::printf("   light sweep: light cells per second of the Table 1 light (scale %g, %s); "
                "shape: voxels per second (the 27-tap pre-pass, once per volume)\n",
                RenderParams{}.light.scale, "axis blending: three sweeps");
    printSweepRates(sweeps);
    bench.writeCsv("ceiling.csv",
                   {"volume", "image", "samples_host", "samples_kernel", "ceiling_ms",
                    "ceiling_msamples_per_s", "raycast_gi_msamples_per_s",
                    "raycast_gi_l_o_msamples_per_s", "light_mcells_per_s", "shape_mvoxels_per_s",
                    "fraction_raycast_gi", "fraction_raycast_gi_l_o", "fraction_light",
                    "fraction_shape"},
                   rows);
    const nlohmann::json result = {{"ceiling", out}, {"sweeps", sweeps}};
    bench.writeJson("ceiling.json", result);
    return result;
}

} // namespace keylight::bench
