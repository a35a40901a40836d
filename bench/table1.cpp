// Part 1: the paper's Table 1 (fps per mode and volume) with the time of each stage.
#include "bench/bench_support.h"

#include <array>
#include <cstdio>
#include <map>
#include <memory>

namespace keylight::bench {

namespace {

const Mode kModes[] = {Mode::GI, Mode::GI_L, Mode::GI_O, Mode::GI_L_O};

// Zheng, Zhang, Qin 2016, Table 1 (fps on a Quadro K4200), in kModes order.
const std::map<std::string, std::array<double, 4>> kPaperFps = {
    {"bonsai_zfp8", {33.6, 28.4, 29.9, 28.2}},
    {"backpack_half_zfp8", {20.3, 18.5, 19.4, 18.4}},
    {"backpack_up_512x512x373", {20.3, 18.5, 19.4, 18.4}},
    {"boston_teapot", {41.6, 40.3, 41.5, 39.6}},
    {"vis_male_head_zfp8", {43.4, 41.5, 42.6, 41.1}},
};

struct ModeResult {
    std::vector<FrameTime> frames;
    double wallMs = 0, raycastMs = 0, hostMs = 0;
    bool onlyRaycast = true;
};

// GI+L+O orbit frames of one volume under three light settings, each in its own Renderer so that
// every frame runs only the ray cast; the frames go round the settings in turn, so a change of the
// machine's load falls on all three alike (issue 11 (d): the default's frame rate against the old
// default's, light scale 1/2).
struct LightSettingFps {
    double oldMs = 0, floatMs = 0, halfMs = 0;
};

LightSettingFps lightSettingFrames(Bench& bench, const BenchVolume& bv, int size) {
    struct Setting {
        double scale;
        Storage storage;
        std::vector<double> wall;
    };
    std::array<Setting, 3> settings = {Setting{0.5, Storage::Float, {}},
                                       Setting{1.0, Storage::Float, {}},
                                       Setting{1.0, Storage::Half, {}}};
    std::vector<std::unique_ptr<Renderer>> renderers;
    for (std::size_t s = 0; s < settings.size(); ++s)
        renderers.push_back(std::make_unique<Renderer>(bench.sharedCtx(), bv.volume, bv.tf));
    const int frames = bench.warmups() + bench.reps();
    for (int i = 0; i < frames; ++i)
        for (std::size_t s = 0; s < settings.size(); ++s) {
            bench.progress(format("%s GI+L+O, light scale %g %s: frame %d/%d", bv.key.c_str(),
                                  settings[s].scale, storageName(settings[s].storage), i + 1,
                                  frames));
            RenderParams p = benchParams(Mode::GI_L_O, size);
            p.integration = bench.options().integration;
            p.light.scale = settings[s].scale;
            p.lightStorage = settings[s].storage;
            p.camera.azimuthDeg = 30.0 + 15.0 * i;
            const FrameTime ft = timeFrame(*renderers[s], p);
            if (i >= bench.warmups())
                settings[s].wall.push_back(ft.wallMs);
        }
    return {median(settings[0].wall), median(settings[1].wall), median(settings[2].wall)};
}

std::string dimsText(glm::ivec3 d) {
    return format("%dx%dx%d", d.x, d.y, d.z);
}

} // namespace

nlohmann::json runTable1(Bench& bench) {
    const int size = bench.smoke() ? 48 : bench.quick() ? 256 : 512;
    const double orbitDeg = 15.0;
    const auto volumes = table1Volumes(bench, !bench.quick());
    nlohmann::json out = nlohmann::json::array();
    std::vector<std::vector<std::string>> rows;
    struct Row {
        std::string label, dims, key;
        std::array<ModeResult, 4> modes;
        double lightMs, shapeMs;
        LightSettingFps settings;
    };
    std::vector<Row> table;

    for (const BenchVolume& bv : volumes) {
        Renderer renderer(bench.sharedCtx(), bv.volume, bv.tf);
        Row row{bv.label, dimsText(bv.volume.dims), bv.key, {}, 0, 0, {}};
        // The first frame builds the shape volume (once per volume) and the light volume.
        bench.progress(bv.key + ": first frame (shape pre-pass, light volume)");
        const FrameTime first = timeFrame(renderer, benchParams(Mode::GI_L_O, size));
        row.shapeMs = first.stages.shape;
        // Light-volume builds: the same transfer function set again makes the light stale.
        std::vector<double> light;
        for (int i = 0; i < bench.reps(); ++i) {
            bench.progress(
                format("%s: light-volume build %d/%d", bv.key.c_str(), i + 1, bench.reps()));
            renderer.setTransferFunction(bv.tf);
            light.push_back(timeFrame(renderer, benchParams(Mode::GI, size)).stages.light);
        }
        row.lightMs = median(light);

        nlohmann::json modes;
        for (int m = 0; m < 4; ++m) {
            ModeResult& r = row.modes[m];
            RenderParams p = benchParams(kModes[m], size);
            p.integration = bench.options().integration;
            const int frames = bench.warmups() + bench.reps();
            std::vector<double> wall, ray, host;
            for (int i = 0; i < frames; ++i) {
                bench.progress(format("%s %s: frame %d/%d%s", bv.key.c_str(), modeName(kModes[m]),
                                      i + 1, frames, i < bench.warmups() ? " (warm-up)" : ""));
                p.camera.azimuthDeg = 30.0 + orbitDeg * i; // the orbit: only the ray cast runs
                const FrameTime ft = timeFrame(renderer, p);
                if (i < bench.warmups())
                    continue;
                r.frames.push_back(ft);
                r.onlyRaycast = r.onlyRaycast && ft.stages.lightEnqueues == 0 &&
                                ft.stages.shapeEnqueues == 0 && ft.stages.raycastEnqueues == 1;
                wall.push_back(ft.wallMs);
                ray.push_back(ft.stages.raycast);
                host.push_back(ft.hostMs());
            }
            r.wallMs = median(wall);
            r.raycastMs = median(ray);
            r.hostMs = median(host);
            const auto paper = kPaperFps.find(bv.key);
            nlohmann::json frameList = nlohmann::json::array();
            for (const auto& f : r.frames)
                frameList.push_back({{"wall_ms", f.wallMs},
                                     {"raycast_ms", f.stages.raycast},
                                     {"other_kernel_ms", f.stages.kernels() - f.stages.raycast}});
            modes[modeName(kModes[m])] = {{"fps_wall", 1000.0 / r.wallMs},
                                          {"fps_raycast_only", 1000.0 / r.raycastMs},
                                          {"wall_ms", r.wallMs},
                                          {"raycast_ms", r.raycastMs},
                                          {"host_ms", r.hostMs},
                                          {"only_raycast_ran", r.onlyRaycast},
                                          {"paper_fps", paper == kPaperFps.end()
                                                            ? nlohmann::json(nullptr)
                                                            : nlohmann::json(paper->second[m])},
                                          {"frames", frameList}};
            rows.push_back({bv.key, row.dims, modeName(kModes[m]),
                            format("%.4g", 1000.0 / r.wallMs), format("%.4g", 1000.0 / r.raycastMs),
                            format("%.4g", r.wallMs), format("%.4g", r.raycastMs),
                            format("%.4g", r.hostMs), format("%.4g", row.lightMs),
                            format("%.4g", row.shapeMs),
                            paper == kPaperFps.end() ? "" : format("%.1f", paper->second[m]),
                            format("%dx%d", size, size), format("%d", bench.reps())});
        }
        row.settings = lightSettingFrames(bench, bv, size);
        out.push_back({{"volume", bv.key},
                       {"label", bv.label},
                       {"dims", row.dims},
                       {"note", bv.note},
                       {"image", format("%dx%d", size, size)},
                       {"light_build_ms", row.lightMs},
                       {"light_dims", dimsText(lightGridDims(bv.volume.dims, 0.5))},
                       {"shape_prepass_ms", row.shapeMs},
                       {"first_frame_wall_ms", first.wallMs},
                       {"modes", modes},
                       {"gi_l_o_light_settings",
                        {{"scale_half_float_wall_ms", row.settings.oldMs},
                         {"scale_1_float_wall_ms", row.settings.floatMs},
                         {"scale_1_half_wall_ms", row.settings.halfMs},
                         {"fps_ratio_scale_1_float", row.settings.oldMs / row.settings.floatMs},
                         {"fps_ratio_scale_1_half", row.settings.oldMs / row.settings.halfMs}}}});
        table.push_back(std::move(row));
    }
    bench.writeCsv("table1.csv",
                   {"volume", "dims", "mode", "fps_wall", "fps_raycast_only", "wall_ms",
                    "raycast_ms", "host_ms", "light_build_ms", "shape_prepass_ms", "paper_fps",
                    "image", "reps"},
                   rows);
    bench.writeJson("table1.json", out);

    std::printf("\n== Table 1: frames per second, %dx%d, camera orbiting %.0f deg per frame, key "
                "light fixed (only the ray cast runs)\n",
                size, size, orbitDeg);
    std::printf("   ours: 1000 / median wall time of %d frames after %d warm-up, whole "
                "Renderer::render call incl. read-back; paper: Quadro K4200\n",
                bench.reps(), bench.warmups());
    std::printf("%-22s %-12s", "Volume", "Data size");
    for (Mode m : kModes)
        std::printf(" %13s", modeName(m));
    std::printf("\n%-35s", "");
    for (int m = 0; m < 4; ++m)
        std::printf(" %6s %6s", "ours", "paper");
    std::printf("\n");
    for (const Row& row : table) {
        std::printf("%-22s %-12s", row.label.c_str(), row.dims.c_str());
        const auto paper = kPaperFps.find(row.key);
        for (int m = 0; m < 4; ++m) {
            std::printf(" %6.3g", 1000.0 / row.modes[m].wallMs);
            if (paper == kPaperFps.end())
                std::printf(" %6s", "-");
            else
                std::printf(" %6.1f", paper->second[m]);
        }
        std::printf("\n");
    }
    for (const BenchVolume& bv : volumes)
        if (!bv.note.empty())
            std::printf("   %s: %s\n", bv.label.c_str(), bv.note.c_str());

    std::printf("\n   Stage times, ms (medians; ray cast from profiling events; host = frame "
                "wall time minus kernel time)\n");
    std::printf("%-22s %9s %9s %9s %9s %12s %10s %12s\n", "Volume", "ray GI", "ray GI+L",
                "ray GI+O", "ray GI+LO", "light build", "shape (1x)", "host GI+L+O");
    for (const Row& row : table) {
        std::printf("%-22s", row.label.c_str());
        for (int m = 0; m < 4; ++m)
            std::printf(" %9.1f", row.modes[m].raycastMs);
        std::printf(" %12.1f %10.1f %12.1f\n", row.lightMs, row.shapeMs, row.modes[3].hostMs);
        for (int m = 0; m < 4; ++m)
            if (!row.modes[m].onlyRaycast)
                std::printf("   warning: %s %s: an orbit frame ran more than the ray cast\n",
                            row.label.c_str(), modeName(kModes[m]));
    }

    std::printf("\n   GI+L+O: the default light (scale 1) against the old default (scale 1/2), "
                "fps = 1000 / median wall time, %d orbit frames each after %d warm-up, the three "
                "settings in turn\n",
                bench.reps(), bench.warmups());
    std::printf("%-22s %12s %14s %8s %14s %8s\n", "Volume", "scale 1/2", "scale 1 float", "ratio",
                "scale 1 half", "ratio");
    for (const Row& row : table) {
        const LightSettingFps& s = row.settings;
        std::printf("%-22s %12.3g %14.3g %7.0f%% %14.3g %7.0f%%\n", row.label.c_str(),
                    1000.0 / s.oldMs, 1000.0 / s.floatMs, 100.0 * s.oldMs / s.floatMs,
                    1000.0 / s.halfMs, 100.0 * s.oldMs / s.halfMs);
    }
    std::printf("   ratio = fps at scale 1 / fps at scale 1/2 (issue 11's target (d): >= 85 %%)\n");
    return out;
}

} // namespace keylight::bench
