// Part 6: storage precision of the light and g volumes (docs/model.md "Storage precision").
// (1) Candidate windows of the 8-bit g encoding against float g, on the CPU: the error of
//     S = clamp(G + c, 0, 1) at random points where the transfer function is not transparent
//     (where the ray cast uses S), with G the trilinear sample of the decoded corners.
// (2) Ray-cast time, pack times and device bytes of every (light, g) storage pair, GI+L+O at
//     512x512 on bonsai, the pairs interleaved frame by frame so that a load change on a shared
//     machine falls on all of them alike.
#include "common/storage.h"

#include "bench/bench_support.h"
#include "common/error.h"
#include "reference/reference_renderer.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

namespace keylight::bench {

namespace {

const double kCs[] = {0.1, 0.3, 0.6, -1.0, 2.0}; // the paper's three, and the ends of [-1, 2]

// Trilinear sample (docs/model.md rule) of a grid at a continuous cell coordinate u, in double.
double trilinear(const std::vector<float>& g, glm::ivec3 n, glm::dvec3 u) {
    const glm::dvec3 x = glm::clamp(u - 0.5, glm::dvec3(0.0), glm::dvec3(n - 1));
    const glm::ivec3 i0 = glm::min(glm::ivec3(glm::floor(x)), glm::max(n - 2, glm::ivec3(0)));
    const glm::ivec3 i1 = glm::min(i0 + 1, n - 1);
    const glm::dvec3 w = x - glm::dvec3(i0);
    auto at = [&](int a, int b, int c) {
        return double(g[(std::size_t(c) * n.y + b) * std::size_t(n.x) + a]);
    };
    auto lerp = [](double a, double b, double t) { return a + (b - a) * t; };
    const double c00 = lerp(at(i0.x, i0.y, i0.z), at(i1.x, i0.y, i0.z), w.x);
    const double c10 = lerp(at(i0.x, i1.y, i0.z), at(i1.x, i1.y, i0.z), w.x);
    const double c01 = lerp(at(i0.x, i0.y, i1.z), at(i1.x, i0.y, i1.z), w.x);
    const double c11 = lerp(at(i0.x, i1.y, i1.z), at(i1.x, i1.y, i1.z), w.x);
    return lerp(lerp(c00, c10, w.y), lerp(c01, c11, w.y), w.z);
}

struct Candidate {
    std::string name;
    bool half = false;
    double lo = 0, hi = 0; ///< 8-bit window; values outside saturate
};

struct CandidateError {
    double rms = 0, p999 = 0, max = 0;
};

nlohmann::json windowCandidates(Bench& bench, const BenchVolume& bv,
                                std::vector<std::vector<std::string>>& rows) {
    bench.progress(bv.key + ": g volume and the 8-bit window candidates (CPU)");
    const std::vector<double> gd = reference::shapeVolume(bv.volume);
    const std::vector<float> g(gd.begin(), gd.end()); // the float g the device computes
    const auto [minIt, maxIt] = std::minmax_element(g.begin(), g.end());
    const double gMin = *minIt, gMax = *maxIt;
    std::size_t outside = 0;
    for (float v : g)
        outside += v < -2.0f || v > 2.0f;
    const std::vector<Candidate> candidates = {{"half", true},
                                               {"8bit own range (chosen)", false, gMin, gMax},
                                               {"8bit [-2, 2]", false, -2, 2},
                                               {"8bit [-4, 4]", false, -4, 4},
                                               {"8bit [-8, 8]", false, -8, 8}};
    // Sample points where the transfer function is not transparent.
    const auto table = bv.tf.table(kTransferTableSize, {bv.volume.windowLo, bv.volume.windowHi});
    const std::size_t count = bench.smoke() ? 20000 : bench.quick() ? 500000 : 2000000;
    std::mt19937 rng(1);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    std::vector<glm::dvec3> points;
    const glm::dvec3 n(bv.volume.dims);
    for (std::size_t tries = 0; points.size() < count && tries < 100 * count; ++tries) {
        const glm::dvec3 u(unit(rng) * n.x, unit(rng) * n.y, unit(rng) * n.z);
        const double x = std::clamp(trilinear(bv.volume.f, bv.volume.dims, u), 0.0, 1.0) *
                         double(table.size() - 1);
        const std::size_t i0 = std::min(std::size_t(x), table.size() - 2);
        const double w = x - double(i0);
        if (table[i0].a * (1 - w) + table[i0 + 1].a * w > 0.0)
            points.push_back(u);
    }
    std::vector<double> reference(points.size());
    for (std::size_t i = 0; i < points.size(); ++i)
        reference[i] = trilinear(g, bv.volume.dims, points[i]);

    nlohmann::json out = {{"volume", bv.key},
                          {"g_min", gMin},
                          {"g_max", gMax},
                          {"voxels_outside_pm2", double(outside) / double(g.size())},
                          {"samples", points.size()},
                          {"candidates", nlohmann::json::array()}};
    std::printf("\n%s %dx%dx%d: g in [%.3f, %.3f], %.2f%% of voxels outside [-2, 2]; |S_stored - "
                "S_float| at %zu samples with alpha > 0\n",
                bv.label.c_str(), bv.volume.dims.x, bv.volume.dims.y, bv.volume.dims.z, gMin, gMax,
                100.0 * double(outside) / double(g.size()), points.size());
    std::printf("  %-24s %6s %10s %10s %10s %11s\n", "g storage", "c", "RMS", "99.9%", "max",
                "half step");
    for (const Candidate& cand : candidates) {
        std::vector<float> stored(g.size());
        for (std::size_t i = 0; i < g.size(); ++i) {
            if (cand.half) {
                stored[i] = halfToFloat(floatToHalf(g[i]));
            } else {
                const double t =
                    std::clamp((double(g[i]) - cand.lo) / (cand.hi - cand.lo), 0.0, 1.0);
                stored[i] =
                    float(cand.lo + (cand.hi - cand.lo) * std::nearbyint(t * 255.0) / 255.0);
            }
        }
        std::vector<double> G(points.size());
        for (std::size_t i = 0; i < points.size(); ++i)
            G[i] = trilinear(stored, bv.volume.dims, points[i]);
        const double halfStep = cand.half ? 0.0 : 0.5 * (cand.hi - cand.lo) / 255.0;
        nlohmann::json perC = nlohmann::json::array();
        for (double c : kCs) {
            std::vector<double> e(points.size());
            double sum2 = 0;
            for (std::size_t i = 0; i < points.size(); ++i) {
                e[i] = std::abs(std::clamp(G[i] + c, 0.0, 1.0) -
                                std::clamp(reference[i] + c, 0.0, 1.0));
                sum2 += e[i] * e[i];
            }
            std::sort(e.begin(), e.end());
            CandidateError ce;
            if (!e.empty()) {
                ce.rms = std::sqrt(sum2 / double(e.size()));
                ce.p999 = e[std::min(e.size() - 1, std::size_t(double(e.size()) * 0.999))];
                ce.max = e.back();
            }
            perC.push_back({{"c", c}, {"rms", ce.rms}, {"p999", ce.p999}, {"max", ce.max}});
            std::printf("  %-24s %6.1f %10.3g %10.3g %10.3g %11s\n", cand.name.c_str(), c, ce.rms,
                        ce.p999, ce.max, cand.half ? "-" : format("%.3g", halfStep).c_str());
            rows.push_back({bv.key, cand.name, format("%g", c), format("%.6g", ce.rms),
                            format("%.6g", ce.p999), format("%.6g", ce.max),
                            cand.half ? "" : format("%.6g", halfStep)});
        }
        out["candidates"].push_back(
            {{"storage", cand.name},
             {"window", cand.half ? nlohmann::json(nullptr) : nlohmann::json({cand.lo, cand.hi})},
             {"errors", perC}});
    }
    return out;
}

struct Pair {
    Storage light, shape;
    std::vector<double> raycast;
    Renderer::VolumeBytes bytes;
    std::string skipped;
};

nlohmann::json raycastTimes(Bench& bench, const BenchVolume& bv, int size,
                            std::vector<std::vector<std::string>>& rows) {
    Renderer renderer(bench.sharedCtx(), bv.volume, bv.tf);
    std::vector<Pair> pairs;
    for (Storage light : allStorages())
        for (Storage shape : allStorages())
            pairs.push_back({light, shape, {}, {}, ""});
    const RenderParams base = benchParams(Mode::GI_L_O, size);
    const int frames = bench.warmups() + bench.reps();
    for (int i = 0; i < frames; ++i)
        for (Pair& pair : pairs) {
            if (!pair.skipped.empty())
                continue;
            bench.progress(format("%s GI+L+O %dx%d light %s g %s: frame %d/%d%s", bv.key.c_str(),
                                  size, size, storageName(pair.light), storageName(pair.shape),
                                  i + 1, frames, i < bench.warmups() ? " (warm-up)" : ""));
            RenderParams p = base;
            p.lightStorage = pair.light;
            p.shapeStorage = pair.shape;
            // An orbit frame: the ray cast, plus a repack where the storage differs from the
            // previous pair's (timed apart below).
            p.camera.azimuthDeg = 30.0 + 15.0 * i;
            FrameTime ft;
            try {
                ft = timeFrame(renderer, p);
            } catch (const Error& e) { // a storage the device's image path cannot sample
                pair.skipped = e.what();
                bench.progress("  skipped: " + pair.skipped);
                continue;
            }
            if (i < bench.warmups())
                continue;
            pair.raycast.push_back(ft.stages.raycast);
            pair.bytes = renderer.volumeBytes();
        }
    nlohmann::json out = {{"volume", bv.key},
                          {"image", format("%dx%d", size, size)},
                          {"mode", "GI+L+O"},
                          {"pairs", nlohmann::json::array()}};
    std::printf("\n%s %dx%d GI+L+O: ray cast per storage (median of %d orbit frames after %d "
                "warm-up, interleaved)\n",
                bv.label.c_str(), size, size, bench.reps(), bench.warmups());
    std::printf("  %-6s %-6s %10s %10s %12s %12s %12s %12s\n", "light", "g", "ray ms", "vs float",
                "light MiB", "+float MiB", "g MiB", "+float MiB");
    double floatMs = 0;
    for (const Pair& pair : pairs)
        if (pair.light == Storage::Float && pair.shape == Storage::Float)
            floatMs = median(pair.raycast);
    const auto mib = [](std::size_t b) { return double(b) / double(1 << 20); };
    for (const Pair& pair : pairs) {
        if (!pair.skipped.empty()) {
            std::printf("  %-6s %-6s skipped: %s\n", storageName(pair.light),
                        storageName(pair.shape), pair.skipped.c_str());
            out["pairs"].push_back({{"light_storage", storageName(pair.light)},
                                    {"shape_storage", storageName(pair.shape)},
                                    {"skipped", pair.skipped}});
            continue;
        }
        const double ms = median(pair.raycast);
        std::printf("  %-6s %-6s %10.1f %9.3fx %12.2f %12.2f %12.2f %12.2f\n",
                    storageName(pair.light), storageName(pair.shape), ms, ms / floatMs,
                    mib(pair.bytes.lightSampled), mib(pair.bytes.lightFloat),
                    mib(pair.bytes.shapeSampled), mib(pair.bytes.shapeFloat));
        out["pairs"].push_back({{"light_storage", storageName(pair.light)},
                                {"shape_storage", storageName(pair.shape)},
                                {"raycast_ms", ms},
                                {"raycast_ms_all", pair.raycast},
                                {"relative_to_float", ms / floatMs},
                                {"light_sampled_bytes", pair.bytes.lightSampled},
                                {"light_float_bytes", pair.bytes.lightFloat},
                                {"shape_sampled_bytes", pair.bytes.shapeSampled},
                                {"shape_float_bytes", pair.bytes.shapeFloat}});
        rows.push_back(
            {bv.key, format("%dx%d", size, size), storageName(pair.light), storageName(pair.shape),
             format("%.4g", ms), format("%.4f", ms / floatMs),
             std::to_string(pair.bytes.lightSampled), std::to_string(pair.bytes.lightFloat),
             std::to_string(pair.bytes.shapeSampled), std::to_string(pair.bytes.shapeFloat)});
    }
    // The packs on their own: each storage from the valid float volumes, once.
    nlohmann::json packs = nlohmann::json::array();
    std::printf("  packs from the float volumes (one run each):");
    for (Storage storage : {Storage::Half, Storage::Byte}) {
        for (bool light : {true, false}) {
            RenderParams p = base;
            p.lightStorage = light ? storage : Storage::Float;
            p.shapeStorage = light ? Storage::Float : storage;
            renderer.render(base); // float storage: the next frame must pack
            FrameTime ft;
            try {
                ft = timeFrame(renderer, p);
            } catch (const Error&) {
                continue;
            }
            const double ms = light ? ft.stages.light : ft.stages.shape;
            std::printf(" %s %s %.1f ms;", light ? "light" : "g", storageName(storage), ms);
            packs.push_back(
                {{"volume", light ? "light" : "g"}, {"storage", storageName(storage)}, {"ms", ms}});
        }
    }
    std::printf("\n");
    out["packs"] = packs;
    return out;
}

} // namespace

nlohmann::json runStorage(Bench& bench) {
    nlohmann::json out;
    std::vector<std::vector<std::string>> windowRows, timeRows;
    std::printf("\n== Storage precision of the light and g volumes (docs/model.md)\n");
    std::vector<BenchVolume> volumes;
    if (bench.smoke()) {
        volumes.push_back(syntheticBlobs(24));
    } else {
        if (auto b = bench.dataset("bonsai_zfp8", "Bonsai", "bonsai"))
            volumes.push_back(std::move(*b));
        if (auto h = bench.dataset("vis_male_head_zfp8", "Male head", "head"))
            volumes.push_back(std::move(*h));
    }
    out["g_window"] = nlohmann::json::array();
    for (const BenchVolume& bv : volumes)
        out["g_window"].push_back(windowCandidates(bench, bv, windowRows));
    if (!volumes.empty())
        out["raycast"] = raycastTimes(bench, volumes.front(), bench.smoke() ? 32 : 512, timeRows);
    bench.writeCsv("storage_g_window.csv",
                   {"volume", "g_storage", "c", "rms", "p999", "max", "half_step"}, windowRows);
    bench.writeCsv("storage_raycast.csv",
                   {"volume", "image", "light_storage", "shape_storage", "raycast_ms",
                    "relative_to_float", "light_sampled_bytes", "light_float_bytes",
                    "shape_sampled_bytes", "shape_float_bytes"},
                   timeRows);
    bench.writeJson("storage.json", out);
    return out;
}

} // namespace keylight::bench
