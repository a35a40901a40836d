// Part 3: run time against error. Each point of a (ray step, light scale, early termination)
// grid is timed on the device and compared with the converged reference E2 (METHOD.md); then the
// storage precision of the light and g volumes (float, half, 8-bit) at two of those points.
#include "bench/bench_support.h"
#include "bench/plot.h"
#include "common/error.h"
#include "compare/image_diff.h"
#include "reference/reference_renderer.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>

namespace keylight::bench {

namespace {

const double kSteps[] = {2.0, 1.0, 0.5, 0.25, 0.125};
const double kScales[] = {1.0, 0.5, 0.25};
const double kTerminations[] = {0.0, 1e-3, 1e-2, 5e-2};
constexpr double kReferenceStep = 0.125; // E2: step <= Delta0 / 8, light scale 1, no termination
constexpr double kGoodPsnr = 40.0;       // the error a suggested default must stay within
// The pre-integration axis (M24): every step and light scale at the default early termination.
constexpr double kPreintegratedTermination = 1e-3;

struct Point {
    double step = 0, scale = 0, termination = 0;
    Mode mode = Mode::GI_L_O;
    Storage lightStorage = Storage::Float, shapeStorage = Storage::Float;
    Integration integration = Integration::Riemann;
    double raycastMs = 0, lightMs = 0;
    DiffMetrics metrics;
    bool front = false;
    double frameMs() const { return raycastMs + lightMs; }
};

// One point as JSON and as a CSV row. storage: a GI point has no g volume ("-", null).
nlohmann::json pointJson(const Point& p, bool storage) {
    const bool noShape = storage && p.mode == Mode::GI;
    return {{"mode", modeName(p.mode)},
            {"light_storage", storageName(p.lightStorage)},
            {"shape_storage",
             noShape ? nlohmann::json(nullptr) : nlohmann::json(storageName(p.shapeStorage))},
            {"integration", integrationName(p.integration)},
            {"step", p.step},
            {"light_scale", p.scale},
            {"early_termination", p.termination},
            {"raycast_ms", p.raycastMs},
            {"light_ms", p.lightMs},
            {"frame_ms", p.frameMs()},
            {"rmse", p.metrics.rmse},
            {"psnr", std::min(p.metrics.psnr, 999.0)},
            {"ssim", p.metrics.ssim},
            {"max_abs", p.metrics.maxAbs}};
}

std::vector<std::string> pointRow(const std::string& volume, const Point& p, bool storage,
                                  const std::string& pareto) {
    const bool noShape = storage && p.mode == Mode::GI;
    return {volume,
            modeName(p.mode),
            storageName(p.lightStorage),
            noShape ? "-" : storageName(p.shapeStorage),
            integrationName(p.integration),
            format("%g", p.step),
            format("%g", p.scale),
            format("%g", p.termination),
            format("%.4g", p.raycastMs),
            format("%.4g", p.lightMs),
            format("%.4g", p.frameMs()),
            format("%.6g", p.metrics.rmse),
            format("%.4g", std::min(p.metrics.psnr, 999.0)),
            format("%.6g", p.metrics.ssim),
            pareto};
}

// The storage axis (issue 4): at the current default and at E2's own discretization (where only
// float rounding and the storage remain), light storage in GI (the light volume alone) and g
// storage, alone and with the same light storage, in GI+L+O.
struct StorageCase {
    Mode mode;
    Storage light, shape;
};
const StorageCase kStorageCases[] = {
    {Mode::GI, Storage::Float, Storage::Float},    {Mode::GI, Storage::Half, Storage::Float},
    {Mode::GI, Storage::Byte, Storage::Float},     {Mode::GI_L_O, Storage::Float, Storage::Float},
    {Mode::GI_L_O, Storage::Float, Storage::Half}, {Mode::GI_L_O, Storage::Float, Storage::Byte},
    {Mode::GI_L_O, Storage::Half, Storage::Half},  {Mode::GI_L_O, Storage::Byte, Storage::Byte}};
struct SweepSetting {
    const char* name;
    double step, scale, termination;
};
const SweepSetting kStorageSettings[] = {{"default", 0.5, 0.5, 1e-3},
                                         {"E2 discretization", kReferenceStep, 1.0, 0.0}};

std::string storageLabel(const Point& p) {
    return format("%s light %s g %s", modeName(p.mode), storageName(p.lightStorage),
                  p.mode == Mode::GI ? "-" : storageName(p.shapeStorage));
}

std::uint64_t fnv1a(const std::string& text, std::uint64_t h = 1469598103934665603ull) {
    for (unsigned char c : text) {
        h ^= c;
        h *= 1099511628211ull;
    }
    return h;
}

// Everything the reference image depends on, as text: the cache key.
std::string referenceKey(const BenchVolume& bv, const std::vector<glm::vec4>& table,
                         const RenderParams& p) {
    std::ostringstream s;
    s.precision(17);
    double sum = 0, sum2 = 0;
    for (std::size_t i = 0; i < bv.volume.f.size(); ++i) {
        sum += bv.volume.f[i];
        sum2 += bv.volume.f[i] * double(i % 977);
    }
    double tsum = 0;
    for (const auto& e : table)
        tsum += e.r + 2 * e.g + 3 * e.b + 4 * e.a;
    const auto& c = p.camera;
    s << bv.key << ' ' << bv.volume.dims.x << 'x' << bv.volume.dims.y << 'x' << bv.volume.dims.z
      << ' ' << bv.volume.spacing.x << ',' << bv.volume.spacing.y << ',' << bv.volume.spacing.z
      << " f " << sum << ' ' << sum2 << " tf " << bv.tf.name << ' ' << tsum << " mode "
      << modeName(p.mode) << " cam " << c.azimuthDeg << ',' << c.elevationDeg << ',' << c.distance
      << ',' << c.fovDeg << ',' << c.orthographic << ',' << upAxisName(c.up) << " size " << p.width
      << 'x' << p.height << " step " << p.stepScale << " c " << p.c << " g " << p.phaseG << " bg "
      << p.background.x << ',' << p.background.y << ',' << p.background.z << " et "
      << p.earlyTermination << " light " << p.keyLight.direction.x << ',' << p.keyLight.direction.y
      << ',' << p.keyLight.direction.z << " I " << p.keyLight.intensity.x << " lv " << p.light.scale
      << ',' << p.light.softness << ',' << p.light.chroma << " fill " << p.fill.ka << ','
      << p.fill.kd << ',' << p.fill.ks << ',' << p.fill.shininess;
    return s.str();
}

// The converged reference, from the cache under out/reference_cache when its key matches.
Image referenceImage(Bench& bench, const BenchVolume& bv, const RenderParams& p, double* ms,
                     bool* cached) {
    const auto table = bv.tf.table(kTransferTableSize, {bv.volume.windowLo, bv.volume.windowHi});
    const std::string key = referenceKey(bv, table, p);
    const auto dir = bench.path("reference_cache");
    std::filesystem::create_directories(dir);
    const std::string stem = bv.key + "_" + format("%016llx", (unsigned long long)fnv1a(key));
    const auto pfm = dir / (stem + ".pfm"), txt = dir / (stem + ".key.txt");
    if (std::filesystem::exists(pfm) && std::filesystem::exists(txt)) {
        std::ifstream in(txt);
        std::string stored((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
        if (stored == key) {
            *cached = true;
            *ms = 0;
            return readImage(pfm);
        }
    }
    bench.progress(format("%s: converged reference E2 (%dx%d, step %g x Delta0, light scale 1, "
                          "no early termination) on the CPU; cached as %s",
                          bv.key.c_str(), p.width, p.height, p.stepScale, pfm.string().c_str()));
    const auto t0 = std::chrono::steady_clock::now();
    Image image = reference::render(bv.volume, bv.tf, p);
    *ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    *cached = false;
    writeImage(pfm, image);
    std::ofstream(txt) << key;
    return image;
}

// Pareto front of (frame time, RMSE): no other point is both faster and more accurate.
void markFront(std::vector<Point>& points) {
    std::vector<std::size_t> order(points.size());
    for (std::size_t i = 0; i < order.size(); ++i)
        order[i] = i;
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
        return points[a].frameMs() != points[b].frameMs()
                   ? points[a].frameMs() < points[b].frameMs()
                   : points[a].metrics.rmse < points[b].metrics.rmse;
    });
    double best = INFINITY;
    for (std::size_t i : order)
        if (points[i].metrics.rmse < best) {
            points[i].front = true;
            best = points[i].metrics.rmse;
        }
}

bool isDefault(const Point& p) {
    const RenderParams d;
    return p.step == d.stepScale && p.scale == d.light.scale &&
           p.termination == d.earlyTermination && p.integration == d.integration;
}

std::string pointName(const Point& p) {
    return format("step %g, light scale %g, early termination %g, %s", p.step, p.scale,
                  p.termination, integrationName(p.integration));
}

// The key of a grid point across volumes: "step/scale/ET/integration".
std::string pointKey(const Point& p) {
    return format("%g/%g/%g/%s", p.step, p.scale, p.termination, integrationName(p.integration));
}

// The cheapest front point within kGoodPsnr; else the most accurate point.
const Point* suggestion(const std::vector<Point>& points) {
    const Point* best = nullptr;
    for (const auto& p : points)
        if (p.front && p.metrics.psnr >= kGoodPsnr && (!best || p.frameMs() < best->frameMs()))
            best = &p;
    if (!best)
        for (const auto& p : points)
            if (!best || p.metrics.rmse < best->metrics.rmse)
                best = &p;
    return best;
}

// PSNR against time of the storage points: each mode against its own E2.
void plotStorage(Bench& bench, const BenchVolume& bv, const std::vector<Point>& points, int size) {
    PlotSpec spec;
    spec.title = format("%s %dx%dx%d, %dx%d: storage of the light and g volumes", bv.key.c_str(),
                        bv.volume.dims.x, bv.volume.dims.y, bv.volume.dims.z, size, size);
    spec.xLabel = "ray cast + light sweep (and pack) kernel time per frame (ms, log)";
    spec.yLabel = "PSNR against E2 of the same mode (dB)";
    spec.logX = true;
    const glm::ivec3 colours[] = {{200, 30, 30}, {30, 110, 200}, {30, 160, 60}};
    for (const StorageCase& sc : kStorageCases) {
        PlotSeries series;
        Point probe;
        probe.mode = sc.mode;
        probe.lightStorage = sc.light;
        probe.shapeStorage = sc.shape;
        series.name = storageLabel(probe);
        const bool both = sc.mode == Mode::GI_L_O && sc.light != Storage::Float;
        series.rgb = colours[int(sc.mode == Mode::GI ? sc.light : sc.shape)];
        series.marker = sc.mode == Mode::GI ? Marker::Dot
                        : both              ? Marker::Triangle
                                            : Marker::Square;
        for (const auto& p : points)
            if (p.mode == sc.mode && p.lightStorage == sc.light && p.shapeStorage == sc.shape)
                series.points.push_back({p.frameMs(), std::min(p.metrics.psnr, 200.0)});
        spec.series.push_back(series);
    }
    spec.notes.push_back("colour: float, half, 8bit");
    spec.notes.push_back("dot: GI, light storage");
    spec.notes.push_back("square: GI+L+O, g storage");
    spec.notes.push_back("triangle: GI+L+O, both");
    spec.notes.push_back("left group: the default;");
    spec.notes.push_back("right: step 1/8, light 1, ET 0");
    writePlot(bench.path("error_" + bv.key + "_storage.png"), spec);
}

void plotSweep(Bench& bench, const BenchVolume& bv, const std::vector<Point>& points,
               const Point* suggested, int size) {
    PlotSpec spec;
    spec.title =
        format("%s %dx%dx%d, %dx%d GI+L+O: error against frame kernel time", bv.key.c_str(),
               bv.volume.dims.x, bv.volume.dims.y, bv.volume.dims.z, size, size);
    spec.xLabel = "ray cast + light sweep kernel time per frame (ms, log)";
    spec.yLabel = "PSNR against E2 (dB)";
    spec.logX = true;
    const glm::ivec3 colours[] = {{200, 30, 30}, {30, 110, 200}, {30, 160, 60}};
    const Marker markers[] = {Marker::Dot, Marker::Square, Marker::Triangle, Marker::Ring};
    for (int s = 0; s < 3; ++s)
        for (int e = 0; e < 4; ++e) {
            PlotSeries series;
            series.name = format("light %g, ET %g", kScales[s], kTerminations[e]);
            series.rgb = colours[s];
            series.marker = markers[e];
            for (const auto& p : points)
                if (p.scale == kScales[s] && p.termination == kTerminations[e] &&
                    p.integration == Integration::Riemann)
                    series.points.push_back({p.frameMs(), std::min(p.metrics.psnr, 200.0)});
            spec.series.push_back(series);
        }
    // The pre-integration axis: a line through the steps per light scale and integration
    // (triangles: pre-integrated, squares: split).
    for (Integration integration : {Integration::Preintegrated, Integration::Split})
        for (int s = 0; s < 3; ++s) {
            PlotSeries series;
            series.name = format("%s, light %g, ET %g", integrationName(integration), kScales[s],
                                 kPreintegratedTermination);
            series.rgb = colours[s];
            series.line = true;
            series.marker = integration == Integration::Split ? Marker::Square : Marker::Triangle;
            std::vector<const Point*> pre;
            for (const auto& p : points)
                if (p.scale == kScales[s] && p.integration == integration)
                    pre.push_back(&p);
            std::sort(pre.begin(), pre.end(), // step by step, coarse to fine
                      [](const Point* a, const Point* b) { return a->step > b->step; });
            for (const Point* p : pre)
                series.points.push_back({p->frameMs(), std::min(p->metrics.psnr, 200.0)});
            if (!series.points.empty())
                spec.series.push_back(series);
        }
    PlotSeries front;
    front.name = "Pareto front";
    front.line = true;
    front.marker = Marker::None;
    std::vector<const Point*> fp;
    for (const auto& p : points)
        if (p.front)
            fp.push_back(&p);
    std::sort(fp.begin(), fp.end(),
              [](const Point* a, const Point* b) { return a->frameMs() < b->frameMs(); });
    for (const Point* p : fp)
        front.points.push_back({p->frameMs(), std::min(p->metrics.psnr, 200.0)});
    spec.series.push_back(front);
    for (const auto& p : points)
        if (isDefault(p)) {
            PlotSeries d{"current default", {0, 0, 0}, {{p.frameMs(), p.metrics.psnr}}, false,
                         Marker::Ring,      10};
            spec.series.push_back(d);
        }
    if (suggested) {
        PlotSeries s{"suggested", {230, 140, 0}, {{suggested->frameMs(), suggested->metrics.psnr}},
                     false,       Marker::Ring,  14};
        spec.series.push_back(s);
        spec.notes.push_back(format("suggested: step %g,", suggested->step));
        spec.notes.push_back(format("  light %g, ET %g", suggested->scale, suggested->termination));
        spec.notes.push_back(format("  (cheapest front point >= %g dB)", kGoodPsnr));
    }
    spec.notes.push_back("colour: light scale; marker: ET");
    spec.notes.push_back("lines: pre-integrated (M24, triangles), split (squares)");
    spec.notes.push_back("step 2..1/8 x Delta0 along each");
    writePlot(bench.path("error_" + bv.key + ".png"), spec);
}

std::vector<BenchVolume> sweepVolumes(Bench& bench) {
    std::vector<BenchVolume> out;
    if (bench.smoke()) {
        out.push_back(syntheticBlobs(20));
        return out;
    }
    // The reference is slow: the Table 1 volumes at half resolution (quick: bonsai only).
    for (auto v : table1Volumes(bench, false)) {
        if (bench.quick() && v.key != "bonsai_zfp8")
            continue;
        BenchVolume d = v;
        d.key = v.key + "_half";
        d.label = v.label + " (half)";
        d.note = "2x2x2 box average of " + v.key;
        d.volume = downsample2(v.volume, d.key);
        out.push_back(std::move(d));
    }
    return out;
}

} // namespace

nlohmann::json runErrorSweep(Bench& bench) {
    const int size = bench.smoke() ? 32 : bench.quick() ? 96 : 128;
    const auto volumes = sweepVolumes(bench);
    nlohmann::json out;
    out["image"] = format("%dx%d", size, size);
    out["mode"] = "GI+L+O";
    out["reference"] =
        format("E2: step %g x Delta0, light scale 1, early termination 0, double", kReferenceStep);
    out["time"] = "ray cast + light sweep kernel time of one frame (profiling events), median";
    out["storage"] = "light storage in GI, g storage (alone and with the same light storage) in "
                     "GI+L+O, each against E2 of its mode, at the current default and at E2's "
                     "discretization (step 1/8, light scale 1, no early termination)";
    out["volumes"] = nlohmann::json::array();
    std::vector<std::vector<std::string>> rows;
    std::printf("\n== Run time against error: GI+L+O at %dx%d against the converged reference "
                "E2 (step %g x Delta0, light scale 1, no early termination)\n",
                size, size, kReferenceStep);
    std::printf("   time = ray cast + light sweep kernel ms of one frame, median of %d; Pareto "
                "front on (time, RMSE); suggestion = cheapest front point with PSNR >= %g dB\n",
                bench.reps(), kGoodPsnr);
    std::printf("   then the storage of the light and g volumes (float, half, 8bit), each mode "
                "against its own E2\n");
    std::map<std::string, std::vector<double>> worstPsnr, relTime; // over volumes, per point
    for (const BenchVolume& bv : volumes) {
        RenderParams base = benchParams(Mode::GI_L_O, size);
        RenderParams refParams = base;
        refParams.stepScale = kReferenceStep;
        refParams.light.scale = 1.0;
        refParams.earlyTermination = 0.0;
        double refMs = 0;
        bool cached = false;
        const Image reference = referenceImage(bench, bv, refParams, &refMs, &cached);

        writeImage(bench.path("error_" + bv.key + "_reference.png"), reference);
        Renderer renderer(bench.sharedCtx(), bv.volume, bv.tf);
        std::vector<Point> points;
        int n = 0;
        const int total = 3 * 5 * 4 + 2 * 3 * 5;
        for (Integration integration :
             {Integration::Riemann, Integration::Preintegrated, Integration::Split})
            for (double scale : kScales)
                for (double step : kSteps)
                    for (double et : kTerminations) {
                        if (integration != Integration::Riemann && et != kPreintegratedTermination)
                            continue;
                        ++n;
                        bench.progress(format(
                            "%s: point %d/%d (step %g, light scale %g, ET %g, %s)", bv.key.c_str(),
                            n, total, step, scale, et, integrationName(integration)));
                        Point pt;
                        pt.step = step;
                        pt.scale = scale;
                        pt.termination = et;
                        pt.integration = integration;
                        RenderParams p = base;
                        p.stepScale = step;
                        p.light.scale = scale;
                        p.earlyTermination = et;
                        p.integration = integration;
                        std::vector<double> ray, light;
                        Image image;
                        for (int i = 0; i < bench.warmups() + bench.reps(); ++i) {
                            renderer.setTransferFunction(bv.tf); // a fresh light sweep each frame
                            const FrameTime ft = timeFrame(renderer, p, &image);
                            if (i < bench.warmups())
                                continue;
                            ray.push_back(ft.stages.raycast);
                            light.push_back(ft.stages.light);
                        }
                        pt.raycastMs = median(ray);
                        pt.lightMs = median(light);
                        pt.metrics = compareImages(reference, image);
                        if (isDefault(pt)) // what the default looks like beside the truth
                            writeImage(bench.path("error_" + bv.key + "_default.png"), image);
                        points.push_back(pt);
                    }
        markFront(points);
        const Point* suggested = suggestion(points);
        plotSweep(bench, bv, points, suggested, size);

        // Storage: the frame after a key-light change as above (sweep, pack and ray cast); the g
        // pack runs once per volume and storage, so the warm-up frame takes it.
        std::map<Mode, Image> references = {{Mode::GI_L_O, reference}};
        RenderParams giRef = refParams;
        giRef.mode = Mode::GI;
        double giRefMs = 0;
        bool giCached = false;
        references[Mode::GI] = referenceImage(bench, bv, giRef, &giRefMs, &giCached);
        std::vector<Point> storagePoints;
        for (const SweepSetting& setting : kStorageSettings)
            for (const StorageCase& sc : kStorageCases) {
                Point pt;
                pt.step = setting.step;
                pt.scale = setting.scale;
                pt.termination = setting.termination;
                pt.mode = sc.mode;
                pt.lightStorage = sc.light;
                pt.shapeStorage = sc.shape;
                bench.progress(format("%s: storage %s at the %s setting", bv.key.c_str(),
                                      storageLabel(pt).c_str(), setting.name));
                RenderParams p = benchParams(sc.mode, size);
                p.stepScale = setting.step;
                p.light.scale = setting.scale;
                p.earlyTermination = setting.termination;
                p.lightStorage = sc.light;
                p.shapeStorage = sc.shape;
                std::vector<double> ray, light;
                Image image;
                try {
                    for (int i = 0; i < bench.warmups() + bench.reps(); ++i) {
                        renderer.setTransferFunction(bv.tf);
                        const FrameTime ft = timeFrame(renderer, p, &image);
                        if (i < bench.warmups())
                            continue;
                        ray.push_back(ft.stages.raycast);
                        light.push_back(ft.stages.light);
                    }
                } catch (const Error& e) { // a format the device's image path cannot sample
                    bench.progress("  skipped: " + std::string(e.what()));
                    continue;
                }
                pt.raycastMs = median(ray);
                pt.lightMs = median(light);
                pt.metrics = compareImages(references[sc.mode], image);
                storagePoints.push_back(pt);
            }
        plotStorage(bench, bv, storagePoints, size);

        nlohmann::json pts = nlohmann::json::array();
        const Point* def = nullptr;
        for (const auto& p : points) {
            if (isDefault(p))
                def = &p;
            nlohmann::json j = pointJson(p, false);
            j["pareto"] = p.front;
            pts.push_back(j);
            rows.push_back(pointRow(bv.key, p, false, p.front ? "1" : "0"));
            const std::string k = pointKey(p);
            worstPsnr[k].push_back(p.metrics.psnr);
            relTime[k].push_back(0.0); // set below, once the default point is known
        }
        // Time relative to the current default's, so volumes weigh alike in the overall pick.
        for (const auto& p : points)
            relTime[pointKey(p)].back() =
                def && def->frameMs() > 0 ? p.frameMs() / def->frameMs() : p.frameMs();
        nlohmann::json storageJson = nlohmann::json::array();
        for (const auto& p : storagePoints) {
            storageJson.push_back(pointJson(p, true));
            rows.push_back(pointRow(bv.key, p, true, "-"));
        }
        out["volumes"].push_back(
            {{"volume", bv.key},
             {"dims", format("%dx%dx%d", bv.volume.dims.x, bv.volume.dims.y, bv.volume.dims.z)},
             {"note", bv.note},
             {"reference_ms", refMs},
             {"reference_cached", cached},
             {"points", pts},
             {"storage_points", storageJson},
             {"gi_reference_ms", giRefMs},
             {"storage_plot", "error_" + bv.key + "_storage.png"},
             {"suggested",
              suggested ? nlohmann::json({{"integration", integrationName(suggested->integration)},
                                          {"step", suggested->step},
                                          {"light_scale", suggested->scale},
                                          {"early_termination", suggested->termination},
                                          {"frame_ms", suggested->frameMs()},
                                          {"psnr", suggested->metrics.psnr}})
                        : nlohmann::json(nullptr)},
             {"plot", "error_" + bv.key + ".png"}});

        std::printf("\n%s %dx%dx%d (%s); reference %s\n", bv.label.c_str(), bv.volume.dims.x,
                    bv.volume.dims.y, bv.volume.dims.z, bv.note.c_str(),
                    cached ? "from the cache" : format("computed in %.1f s", refMs / 1000).c_str());
        std::printf("  %-6s %-6s %-7s %9s %9s %9s %10s %8s %8s %s\n", "step", "light", "ET",
                    "ray ms", "light ms", "frame ms", "RMSE", "PSNR", "SSIM", "front");
        std::vector<const Point*> shown;
        for (const auto& p : points)
            if (p.front || isDefault(p))
                shown.push_back(&p);
        std::sort(shown.begin(), shown.end(),
                  [](const Point* a, const Point* b) { return a->frameMs() < b->frameMs(); });
        for (const Point* p : shown)
            std::printf("  %-6g %-6g %-7g %9.2f %9.2f %9.2f %10.3g %8.2f %8.5f %s%s%s\n", p->step,
                        p->scale, p->termination, p->raycastMs, p->lightMs, p->frameMs(),
                        p->metrics.rmse, std::min(p->metrics.psnr, 999.0), p->metrics.ssim,
                        p->front ? "*" : "", isDefault(*p) ? " (current default)" : "",
                        p->integration == Integration::Riemann
                            ? ""
                            : (std::string(" ") + integrationName(p->integration)).c_str());
        if (suggested)
            std::printf("  front suggests: %s (%.2f ms, %.1f dB)\n", pointName(*suggested).c_str(),
                        suggested->frameMs(), suggested->metrics.psnr);
        std::printf("  storage (each mode against its own E2; GI reference %s):\n",
                    giCached ? "from the cache"
                             : format("computed in %.1f s", giRefMs / 1000).c_str());
        std::printf("  %-30s %-6s %-6s %-7s %9s %9s %9s %10s %8s %8s %9s\n", "mode, storage",
                    "step", "light", "ET", "ray ms", "light ms", "frame ms", "RMSE", "PSNR", "SSIM",
                    "max abs");
        for (const Point& p : storagePoints)
            std::printf("  %-30s %-6g %-6g %-7g %9.2f %9.2f %9.2f %10.3g %8.2f %8.5f %9.3g\n",
                        storageLabel(p).c_str(), p.step, p.scale, p.termination, p.raycastMs,
                        p.lightMs, p.frameMs(), p.metrics.rmse, std::min(p.metrics.psnr, 999.0),
                        p.metrics.ssim, p.metrics.maxAbs);
        std::fflush(stdout);
    }
    // Overall: the point with the least mean relative time whose worst PSNR passes.
    std::string bestKey;
    double bestTime = INFINITY;
    for (const auto& [k, psnrs] : worstPsnr) {
        const double worst = *std::min_element(psnrs.begin(), psnrs.end());
        double mean = 0;
        for (double t : relTime[k])
            mean += t / double(relTime[k].size());
        if (worst >= kGoodPsnr && mean < bestTime) {
            bestTime = mean;
            bestKey = k;
        }
    }
    if (!bestKey.empty()) {
        double step = 0, scale = 0, et = 0;
        std::sscanf(bestKey.c_str(), "%lf/%lf/%lf", &step, &scale, &et);
        const std::string integration = bestKey.substr(bestKey.rfind('/') + 1);
        out["suggested_default"] = {{"integration", integration},
                                    {"step", step},
                                    {"light_scale", scale},
                                    {"early_termination", et},
                                    {"mean_time_relative_to_current_default", bestTime},
                                    {"rule", format("least mean time (relative to the current "
                                                    "default) with PSNR >= %g dB on every volume",
                                                    kGoodPsnr)}};
        std::printf("\n  over all %zu volumes the front suggests: step %g, light scale %g, early "
                    "termination %g, %s (%.2fx the current default's time, PSNR >= %g dB on "
                    "each)\n",
                    volumes.size(), step, scale, et, integration.c_str(), bestTime, kGoodPsnr);
    } else {
        std::printf("\n  no grid point reaches %g dB on every volume\n", kGoodPsnr);
    }
    bench.writeCsv("error.csv",
                   {"volume", "mode", "light_storage", "shape_storage", "integration", "step",
                    "light_scale", "early_termination", "raycast_ms", "light_ms", "frame_ms",
                    "rmse", "psnr", "ssim", "pareto"},
                   rows);
    bench.writeJson("error.json", out);
    return out;
}

} // namespace keylight::bench
