// Part 4: how each stage's time grows with the volume (voxels) and the image (pixels), with the
// fitted log-log exponent.
#include "bench/bench_support.h"
#include "bench/plot.h"

#include <cmath>
#include <cstdio>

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
    writePlot(bench.path("scaling_volume.png"), plot);
    bench.writeCsv("scaling.csv",
                   {"sweep", "family", "dims", "voxels", "pixels", "raycast_ms", "light_ms",
                    "shape_ms", "wall_ms"},
                   rows);
    bench.writeJson("scaling.json", out);
    return out;
}

} // namespace keylight::bench
