// Part 2: light-change latency, from a key-light change to the finished frame on the host.
#include "bench/bench_support.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace keylight::bench {

nlohmann::json runLatency(Bench& bench) {
    const int size = bench.smoke() ? 48 : bench.quick() ? 256 : 512;
    // The light scales, and the viewer's preview while the key light is dragged (half the image,
    // twice the step, half the light scale: viewer/view_controls.cpp previewParams).
    struct Setting {
        const char* name;
        double scale;
        int sizeDivisor;
        double stepFactor;
    };
    const Setting settings[] = {
        {"1", 1.0, 1, 1.0}, {"1/2", 0.5, 1, 1.0}, {"1/4", 0.25, 1, 1.0}, {"drag", 0.5, 2, 2.0}};
    const auto volumes = table1Volumes(bench, false);
    nlohmann::json out = nlohmann::json::array();
    std::vector<std::vector<std::string>> rows;
    std::printf("\n== Light-change latency: key light moved, GI+L+O frame %dx%d finished on the "
                "host (wall), median of %d after %d warm-up\n",
                size, size, bench.reps(), bench.warmups());
    std::printf("   light: the light scale; 'drag': the viewer's preview while the key light is "
                "dragged (%d^2, twice the step, light scale 1/2)\n",
                std::max(1, size / 2));
    std::printf("%-22s %-12s %6s %-12s %12s %14s %11s %9s\n", "Volume", "Data size", "light",
                "light grid", "latency ms", "light sweep ms", "ray cast ms", "host ms");
    for (const BenchVolume& bv : volumes) {
        Renderer renderer(bench.sharedCtx(), bv.volume, bv.tf);
        for (const Setting& setting : settings) {
            const double scale = setting.scale;
            RenderParams p = benchParams(Mode::GI_L_O, std::max(1, size / setting.sizeDivisor));
            p.light.scale = scale;
            p.stepScale *= setting.stepFactor;
            std::vector<double> wall, light, ray, host;
            const int frames = bench.warmups() + bench.reps();
            for (int i = 0; i < frames; ++i) {
                bench.progress(format("%s light %s: light change %d/%d%s", bv.key.c_str(),
                                      setting.name, i + 1, frames,
                                      i < bench.warmups() ? " (warm-up)" : ""));
                // A new key-light direction every frame: rotated 7 degrees about z.
                const double a = glm::radians(7.0 * (i + 1));
                p.keyLight.direction = {-std::cos(a) + std::sin(a), -std::sin(a) - std::cos(a),
                                        -1.0};
                const FrameTime ft = timeFrame(renderer, p);
                if (i < bench.warmups())
                    continue;
                wall.push_back(ft.wallMs);
                light.push_back(ft.stages.light);
                ray.push_back(ft.stages.raycast);
                host.push_back(ft.hostMs());
            }
            const glm::ivec3 m = lightGridDims(bv.volume.dims, scale);
            const std::string dims =
                format("%dx%dx%d", bv.volume.dims.x, bv.volume.dims.y, bv.volume.dims.z);
            const std::string grid = format("%dx%dx%d", m.x, m.y, m.z);
            out.push_back({{"volume", bv.key},
                           {"dims", dims},
                           {"setting", setting.name},
                           {"light_scale", scale},
                           {"light_dims", grid},
                           {"image", format("%dx%d", p.width, p.height)},
                           {"step", p.stepScale},
                           {"latency_ms", median(wall)},
                           {"light_sweep_ms", median(light)},
                           {"raycast_ms", median(ray)},
                           {"host_ms", median(host)},
                           {"latency_ms_all", wall}});
            rows.push_back({bv.key, dims, setting.name, format("%g", scale), grid,
                            format("%.4g", median(wall)), format("%.4g", median(light)),
                            format("%.4g", median(ray)), format("%.4g", median(host)),
                            format("%dx%d", p.width, p.height), format("%d", bench.reps())});
            std::printf("%-22s %-12s %6s %-12s %12.1f %14.1f %11.1f %9.1f\n", bv.label.c_str(),
                        dims.c_str(), setting.name, grid.c_str(), median(wall), median(light),
                        median(ray), median(host));
            std::fflush(stdout);
        }
    }
    bench.writeCsv("latency.csv",
                   {"volume", "dims", "setting", "light_scale", "light_dims", "latency_ms",
                    "light_sweep_ms", "raycast_ms", "host_ms", "image", "reps"},
                   rows);
    bench.writeJson("latency.json", out);
    return out;
}

} // namespace keylight::bench
