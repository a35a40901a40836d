// Part 4: how each stage's time grows with the volume (voxels) and the image (pixels), with the
// fitted log-log exponent.
#include "bench/bench_support.h"
#include "bench/plot.h"
#include "common/error.h"

#include <cmath>
#include <cstdio>
#include <fcntl.h>
#include <fstream>
#include <regex>
#include <spawn.h>
#include <sstream>
#include <sys/resource.h>
#include <sys/wait.h>

extern char** environ;

namespace keylight::bench {

namespace {

struct SizePoint {
    std::string family, dims;
    double voxels = 0, pixels = 0;
    double raycastMs = 0, lightMs = 0, shapeMs = 0, wallMs = 0;
};

// Times one volume at one image size: the shape pre-pass once, then light sweeps and orbit
// ray casts (a fresh light every frame through setTransferFunction).
SizePoint measure(Bench& bench, const BenchVolume& bv, const std::string& family, int size) {
    Renderer renderer(bench.sharedCtx(), bv.volume, bv.tf);
    SizePoint sp;
    sp.family = family;
    sp.dims = format("%dx%dx%d", bv.volume.dims.x, bv.volume.dims.y, bv.volume.dims.z);
    sp.voxels = double(bv.volume.voxelCount());
    sp.pixels = double(size) * size;
    RenderParams p = benchParams(Mode::GI_L_O, size);
    const FrameTime first = timeFrame(renderer, p);
    sp.shapeMs = first.stages.shape;
    std::vector<double> ray, light, wall;
    for (int i = 0; i < bench.warmups() + bench.reps(); ++i) {
        bench.progress(format("scaling %s %s at %dx%d: frame %d/%d", family.c_str(),
                              sp.dims.c_str(), size, size, i + 1, bench.warmups() + bench.reps()));
        renderer.setTransferFunction(bv.tf);
        p.camera.azimuthDeg = 30.0 + 15.0 * (i + 1);
        const FrameTime ft = timeFrame(renderer, p);
        if (i < bench.warmups())
            continue;
        ray.push_back(ft.stages.raycast);
        light.push_back(ft.stages.light);
        wall.push_back(ft.wallMs);
    }
    sp.raycastMs = median(ray);
    sp.lightMs = median(light);
    sp.wallMs = median(wall);
    return sp;
}

// A large volume as `keylight render` sees it (issue 13): bonsai's uint8 voxels tiled r times per
// axis into a raw file in the output folder (removed afterwards), rendered by a child
// `keylight render` so that its peak resident memory (wait4's ru_maxrss) is the render's alone:
// the automatic storage choice, first-frame kernel time from --profile and the orbit frame rate
// over a --turntable.
struct LargePoint {
    std::string dims, autoLine;
    double voxelBytes = 0, peakRssBytes = 0, firstKernelsMs = 0, orbitFps = 0, firstWallMs = 0;
    int status = -1;
};

LargePoint measureLarge(Bench& bench, int tiles, int frames) {
    LargePoint lp;
    const int n = 256 * tiles;
    lp.dims = format("%dx%dx%d", n, n, n);
    lp.voxelBytes = double(n) * n * n;
    const std::filesystem::path src = bench.options().datasets / "bonsai_zfp8" / "bonsai_zfp8.raw";
    std::vector<char> bonsai(std::size_t(256) * 256 * 256);
    {
        std::ifstream in(src, std::ios::binary);
        if (!in.read(bonsai.data(), std::streamsize(bonsai.size())))
            throw Error("scaling: cannot read " + src.string());
    }
    const std::filesystem::path dir = bench.path(format("scaling_large_%d", n));
    std::filesystem::create_directories(dir);
    const std::filesystem::path raw = dir / "tiled.raw", header = dir / "tiled.nhdr";
    {
        std::ofstream out(raw, std::ios::binary);
        std::vector<char> row(static_cast<std::size_t>(n), '\0');
        for (int z = 0; z < n; ++z)
            for (int y = 0; y < n; ++y) {
                const char* from = bonsai.data() + (std::size_t(z % 256) * 256 + y % 256) * 256;
                for (int t = 0; t < tiles; ++t)
                    std::copy(from, from + 256, row.begin() + std::ptrdiff_t(t) * 256);
                out.write(row.data(), std::streamsize(n));
            }
        std::ofstream(header) << "NRRD0004\ntype: uchar\ndimension: 3\nsizes: " << n << " " << n
                              << " " << n
                              << "\nspacings: 1 1 1\nencoding: raw\ndata file: tiled.raw\n";
    }
    const std::filesystem::path log = dir / "render.log";
    std::vector<std::string> args = {"keylight",
                                     "render",
                                     header.string(),
                                     "--tf",
                                     "bonsai",
                                     "--mode",
                                     "GI+L+O",
                                     "--size",
                                     "512x512",
                                     "--turntable",
                                     std::to_string(frames),
                                     "--profile",
                                     "--force",
                                     "-o",
                                     (dir / "frame.png").string()};
    if (!bench.options().device.empty()) {
        args.push_back("--device");
        args.push_back(bench.options().device);
    }
    std::vector<char*> argv;
    for (auto& a : args)
        argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&actions, 1, 2);
    pid_t pid = 0;
    bench.progress(format("scaling: rendering bonsai tiled to %s in a child keylight render",
                          lp.dims.c_str()));
    const int spawned =
        posix_spawn(&pid, "/proc/self/exe", &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    if (spawned != 0)
        throw Error("scaling: cannot start a child keylight render");
    int wstatus = 0;
    rusage usage{};
    wait4(pid, &wstatus, 0, &usage);
    lp.status = WIFEXITED(wstatus) ? WEXITSTATUS(wstatus) : 128 + WTERMSIG(wstatus);
    lp.peakRssBytes = double(usage.ru_maxrss) * 1024.0; // kB on Linux
    std::ifstream in(log);
    std::stringstream text;
    text << in.rdbuf();
    const std::string out = text.str();
    std::smatch m;
    if (std::regex_search(out, m, std::regex("keylight: --storage auto: [^\n]*")))
        lp.autoLine = m.str();
    // Per-frame wall times ("wrote ... ms)"), and the kernels: everything but the ray casts,
    // plus one ray cast (their mean), is the first frame's.
    std::vector<double> wall;
    const std::regex wrote("keylight: wrote [^\\n]*, ([0-9.]+) ms\\)");
    for (auto it = std::sregex_iterator(out.begin(), out.end(), wrote);
         it != std::sregex_iterator(); ++it)
        wall.push_back(std::stod((*it)[1]));
    double all = 0, ray = 0, rays = 0;
    if (std::regex_search(out, m, std::regex("all kernels +([0-9.]+)")))
        all = std::stod(m[1]);
    if (std::regex_search(out, m, std::regex("\nraycast +([0-9]+) +([0-9.]+)"))) {
        rays = std::stod(m[1]);
        ray = std::stod(m[2]);
    }
    if (rays > 0)
        lp.firstKernelsMs = all - ray + ray / rays;
    if (!wall.empty())
        lp.firstWallMs = wall.front();
    if (wall.size() > 1) {
        double rest = 0;
        for (std::size_t i = 1; i < wall.size(); ++i)
            rest += wall[i];
        lp.orbitFps = 1000.0 * double(wall.size() - 1) / rest;
    }
    std::filesystem::remove(raw);
    for (int i = 0; i < frames; ++i)
        std::filesystem::remove(dir / format("frame_%03d.png", i));
    return lp;
}

} // namespace

nlohmann::json runScaling(Bench& bench) {
    const std::vector<int> volumeSizes = bench.smoke()   ? std::vector<int>{12, 16, 24}
                                         : bench.quick() ? std::vector<int>{64, 128, 256}
                                                         : std::vector<int>{64, 128, 256, 512};
    const std::vector<int> imageSizes = bench.smoke()   ? std::vector<int>{32, 64}
                                        : bench.quick() ? std::vector<int>{128, 256, 512}
                                                        : std::vector<int>{256, 512, 1024};
    const int volumeImage = bench.smoke() ? 32 : bench.quick() ? 128 : 256;

    std::optional<BenchVolume> bonsai;
    if (!bench.smoke())
        bonsai = bench.dataset("bonsai_zfp8", "Bonsai", "bonsai");
    std::vector<SizePoint> volumePoints, imagePoints;
    for (int n : volumeSizes) {
        const BenchVolume blobs = syntheticBlobs(n);
        volumePoints.push_back(measure(bench, blobs, "blobs", volumeImage));
        if (bonsai) {
            BenchVolume r = *bonsai;
            r.key = format("bonsai_%d", n);
            r.volume = n == bonsai->volume.dims.x
                           ? bonsai->volume
                           : resampleTrilinear(bonsai->volume, {n, n, n}, r.key);
            volumePoints.push_back(measure(bench, r, "bonsai resampled", volumeImage));
        }
    }
    // Image sizes on one volume: bonsai (quick: at 128^3), or blobs under --smoke.
    BenchVolume imageVolume = bonsai ? *bonsai : syntheticBlobs(24);
    if (bonsai && bench.quick())
        imageVolume.volume = downsample2(bonsai->volume, "bonsai_128");
    for (int s : imageSizes)
        imagePoints.push_back(measure(bench, imageVolume, imageVolume.key, s));

    nlohmann::json out;
    std::vector<std::vector<std::string>> rows;
    auto addRows = [&](const std::vector<SizePoint>& pts, const char* sweep) {
        nlohmann::json arr = nlohmann::json::array();
        for (const auto& p : pts) {
            arr.push_back({{"family", p.family},
                           {"dims", p.dims},
                           {"voxels", p.voxels},
                           {"pixels", p.pixels},
                           {"raycast_ms", p.raycastMs},
                           {"light_ms", p.lightMs},
                           {"shape_ms", p.shapeMs},
                           {"wall_ms", p.wallMs}});
            rows.push_back({sweep, p.family, p.dims, format("%.0f", p.voxels),
                            format("%.0f", p.pixels), format("%.4g", p.raycastMs),
                            format("%.4g", p.lightMs), format("%.4g", p.shapeMs),
                            format("%.4g", p.wallMs)});
        }
        return arr;
    };
    out["volume_sweep"] = addRows(volumePoints, "volume");
    out["image_sweep"] = addRows(imagePoints, "image");
    out["volume_sweep_image"] = format("%dx%d", volumeImage, volumeImage);
    out["mode"] = format("GI+L+O, light scale %g, step 0.5, early termination 1e-3",
                         RenderParams{}.light.scale);

    std::printf("\n== Scaling: GI+L+O; time per stage (ms, median of %d) against voxels (image "
                "%dx%d) and pixels\n",
                bench.reps(), volumeImage, volumeImage);
    std::printf("%-18s %-14s %12s %10s %10s %10s %10s\n", "family", "volume", "voxels", "pixels",
                "ray cast", "light", "shape(1x)");
    for (const auto* pts : {&volumePoints, &imagePoints})
        for (const auto& p : *pts)
            std::printf("%-18s %-14s %12.0f %10.0f %10.1f %10.1f %10.1f\n", p.family.c_str(),
                        p.dims.c_str(), p.voxels, p.pixels, p.raycastMs, p.lightMs, p.shapeMs);

    // Exponents: time ~ voxels^a (per family) and ray cast ~ pixels^b.
    nlohmann::json fits = nlohmann::json::array();
    PlotSpec plot;
    plot.title =
        format("Stage time against voxels (GI+L+O, image %dx%d)", volumeImage, volumeImage);
    plot.xLabel = "voxels (log)";
    plot.yLabel = "kernel time (ms, log)";
    plot.logX = plot.logY = true;
    const glm::ivec3 colours[] = {{200, 30, 30}, {30, 110, 200}, {30, 160, 60}};
    std::printf("   fitted exponents (log-log least squares):\n");
    for (const std::string family : {"blobs", "bonsai resampled"}) {
        std::vector<double> v, ray, light, shape;
        for (const auto& p : volumePoints)
            if (p.family == family) {
                v.push_back(p.voxels);
                ray.push_back(p.raycastMs);
                light.push_back(p.lightMs);
                shape.push_back(p.shapeMs);
            }
        if (v.size() < 2)
            continue;
        const double a = logLogSlope(v, ray), b = logLogSlope(v, light), c = logLogSlope(v, shape);
        fits.push_back({{"family", family},
                        {"against", "voxels"},
                        {"raycast", a},
                        {"light", b},
                        {"shape", c}});
        std::printf("   %-18s ray cast ~ voxels^%.2f, light sweep ~ voxels^%.2f, shape ~ "
                    "voxels^%.2f\n",
                    family.c_str(), a, b, c);
        const char* stages[] = {"ray cast", "light", "shape"};
        const std::vector<double>* ys[] = {&ray, &light, &shape};
        for (int s = 0; s < 3; ++s) {
            PlotSeries series;
            series.name = format("%s %s (exp %.2f)", family == "blobs" ? "blobs" : "bonsai",
                                 stages[s], logLogSlope(v, *ys[s]));
            series.rgb = colours[s];
            series.line = true;
            series.marker = family == "blobs" ? Marker::Dot : Marker::Square;
            for (std::size_t i = 0; i < v.size(); ++i)
                series.points.push_back({v[i], (*ys[s])[i]});
            plot.series.push_back(series);
        }
    }
    {
        std::vector<double> px, ray, wall;
        for (const auto& p : imagePoints) {
            px.push_back(p.pixels);
            ray.push_back(p.raycastMs);
        }
        const double a = logLogSlope(px, ray);
        fits.push_back({{"family", imageVolume.key}, {"against", "pixels"}, {"raycast", a}});
        std::printf("   %-18s ray cast ~ pixels^%.2f\n", imageVolume.key.c_str(), a);
    }
    out["fits"] = fits;

    // 512^3 and 1024^3 uint8 from bonsai through `keylight render` (full runs only).
    if (!bench.smoke() && !bench.quick() &&
        std::filesystem::exists(bench.options().datasets / "bonsai_zfp8" / "bonsai_zfp8.raw")) {
        nlohmann::json large = nlohmann::json::array();
        std::printf("\n== Scaling, large volumes: bonsai uint8 tiled, `keylight render --mode "
                    "GI+L+O --size 512x512 --turntable 4` in a child process\n");
        std::printf("%-16s %10s %12s %8s %14s %12s %10s\n", "volume", "voxel MiB", "peak RSS MiB",
                    "x voxel", "first kernels", "first wall", "orbit fps");
        for (int tiles : {2, 4}) {
            const LargePoint lp = measureLarge(bench, tiles, 4);
            std::printf("%-16s %10.0f %12.0f %8.2f %12.0f ms %9.0f ms %10.2f%s\n", lp.dims.c_str(),
                        lp.voxelBytes / 1048576.0, lp.peakRssBytes / 1048576.0,
                        lp.peakRssBytes / lp.voxelBytes, lp.firstKernelsMs, lp.firstWallMs,
                        lp.orbitFps,
                        lp.status == 0 ? "" : format("  (exit %d)", lp.status).c_str());
            if (!lp.autoLine.empty())
                std::printf("   %s\n", lp.autoLine.c_str());
            large.push_back({{"dims", lp.dims},
                             {"voxel_bytes", lp.voxelBytes},
                             {"peak_rss_bytes", lp.peakRssBytes},
                             {"peak_rss_per_voxel_byte", lp.peakRssBytes / lp.voxelBytes},
                             {"first_frame_kernels_ms", lp.firstKernelsMs},
                             {"first_frame_wall_ms", lp.firstWallMs},
                             {"orbit_fps", lp.orbitFps},
                             {"storage_auto", lp.autoLine},
                             {"exit_status", lp.status}});
        }
        out["large"] = large;
    }
    writePlot(bench.path("scaling_volume.png"), plot);
    bench.writeCsv("scaling.csv",
                   {"sweep", "family", "dims", "voxels", "pixels", "raycast_ms", "light_ms",
                    "shape_ms", "wall_ms"},
                   rows);
    bench.writeJson("scaling.json", out);
    return out;
}

} // namespace keylight::bench
