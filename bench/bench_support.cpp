#include "bench/bench_support.h"

#include "common/error.h"
#include "common/volume_io.h"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <fstream>
#include <thread>

namespace keylight::bench {

std::string format(const char* fmt, ...) {
    va_list args;
    va_start(args, fmt);
    va_list copy;
    va_copy(copy, args);
    const int n = std::vsnprintf(nullptr, 0, fmt, copy);
    va_end(copy);
    std::string out(std::size_t(std::max(n, 0)) + 1, '\0');
    std::vsnprintf(out.data(), out.size(), fmt, args);
    va_end(args);
    out.resize(std::size_t(std::max(n, 0)));
    return out;
}

static bool startsWith(const std::string& s, const char* prefix) {
    return s.rfind(prefix, 0) == 0;
}

StageMs stageTimes(const ClContext& ctx) {
    StageMs s;
    for (const auto& [name, stat] : ctx.kernelStats()) {
        if (stat.step) // a host step (countStep), not a kernel
            continue;
        if (name == "raycast") {
            s.raycast += stat.totalMs;
            s.raycastEnqueues += stat.enqueues;
        } else if (startsWith(name, "light")) {
            s.light += stat.totalMs;
            s.lightEnqueues += stat.enqueues;
        } else if (startsWith(name, "shape")) {
            s.shape += stat.totalMs;
            s.shapeEnqueues += stat.enqueues;
        } else {
            s.other += stat.totalMs;
            s.otherEnqueues += stat.enqueues;
        }
    }
    return s;
}

FrameTime timeFrame(Renderer& renderer, const RenderParams& params, Image* image) {
    ClContext& ctx = renderer.context();
    ctx.finish();
    ctx.resetStats();
    const auto t0 = std::chrono::steady_clock::now();
    Image frame = renderer.render(params); // returns once the image is on the host
    const auto t1 = std::chrono::steady_clock::now();
    ctx.finish();
    FrameTime ft;
    ft.wallMs = std::chrono::duration<double, std::milli>(t1 - t0).count();
    ft.stages = stageTimes(ctx);
    if (image)
        *image = std::move(frame);
    return ft;
}

double median(std::vector<double> v) {
    if (v.empty())
        return std::nan("");
    std::sort(v.begin(), v.end());
    const std::size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double logLogSlope(const std::vector<double>& x, const std::vector<double>& y) {
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    int n = 0;
    for (std::size_t i = 0; i < x.size() && i < y.size(); ++i) {
        if (!(x[i] > 0) || !(y[i] > 0))
            continue;
        const double lx = std::log(x[i]), ly = std::log(y[i]);
        sx += lx;
        sy += ly;
        sxx += lx * lx;
        sxy += lx * ly;
        ++n;
    }
    const double d = n * sxx - sx * sx;
    return n >= 2 && d > 0 ? (n * sxy - sx * sy) / d : std::nan("");
}

namespace {

// One axis of the trilinear rule (docs/model.md): corners and weight for each output index.
struct AxisTaps {
    std::vector<int> i0, i1;
    std::vector<float> w;
};

AxisTaps axisTaps(int from, int to) {
    AxisTaps a;
    for (int j = 0; j < to; ++j) {
        const double u = (j + 0.5) * double(from) / double(to);
        const double x = std::clamp(u - 0.5, 0.0, double(from - 1));
        const int i0 = std::min(int(std::floor(x)), std::max(from - 2, 0));
        a.i0.push_back(i0);
        a.i1.push_back(std::min(i0 + 1, from - 1));
        a.w.push_back(float(x - i0));
    }
    return a;
}

} // namespace

Volume resampleTrilinear(const Volume& v, glm::ivec3 dims, const std::string& name) {
    const AxisTaps ax = axisTaps(v.dims.x, dims.x), ay = axisTaps(v.dims.y, dims.y),
                   az = axisTaps(v.dims.z, dims.z);
    std::vector<float> f(std::size_t(dims.x) * dims.y * dims.z);
    auto slab = [&](int zBegin, int zEnd) {
        for (int z = zBegin; z < zEnd; ++z)
            for (int y = 0; y < dims.y; ++y) {
                float* row = &f[(std::size_t(z) * dims.y + y) * dims.x];
                const float wy = ay.w[y], wz = az.w[z];
                for (int x = 0; x < dims.x; ++x) {
                    auto at = [&](int i, int j, int k) { return v.at(i, j, k); };
                    const int x0 = ax.i0[x], x1 = ax.i1[x], y0 = ay.i0[y], y1 = ay.i1[y],
                              z0 = az.i0[z], z1 = az.i1[z];
                    const float wx = ax.w[x];
                    auto lx = [&](int j, int k) {
                        return at(x0, j, k) + wx * (at(x1, j, k) - at(x0, j, k));
                    };
                    const float c0 = lx(y0, z0) + wy * (lx(y1, z0) - lx(y0, z0));
                    const float c1 = lx(y0, z1) + wy * (lx(y1, z1) - lx(y0, z1));
                    row[x] = c0 + wz * (c1 - c0);
                }
            }
    };
    const int threads = std::max(1u, std::thread::hardware_concurrency());
    std::vector<std::thread> pool;
    for (int t = 0; t < threads; ++t)
        pool.emplace_back(slab, dims.z * t / threads, dims.z * (t + 1) / threads);
    for (auto& t : pool)
        t.join();
    Volume out = makeVolume(dims, v.extent() / glm::dvec3(dims), std::move(f), name);
    out.windowLo = v.windowLo;
    out.windowHi = v.windowHi;
    return out;
}

Volume downsample2(const Volume& v, const std::string& name) {
    const glm::ivec3 dims = (v.dims + 1) / 2;
    std::vector<float> f(std::size_t(dims.x) * dims.y * dims.z);
    for (int z = 0; z < dims.z; ++z)
        for (int y = 0; y < dims.y; ++y)
            for (int x = 0; x < dims.x; ++x) {
                double sum = 0;
                for (int dz = 0; dz < 2; ++dz)
                    for (int dy = 0; dy < 2; ++dy)
                        for (int dx = 0; dx < 2; ++dx)
                            sum += v.at(std::min(2 * x + dx, v.dims.x - 1),
                                        std::min(2 * y + dy, v.dims.y - 1),
                                        std::min(2 * z + dz, v.dims.z - 1));
                f[(std::size_t(z) * dims.y + y) * dims.x + x] = float(sum / 8.0);
            }
    Volume out = makeVolume(dims, v.extent() / glm::dvec3(dims), std::move(f), name);
    out.windowLo = v.windowLo;
    out.windowHi = v.windowHi;
    return out;
}

BenchVolume syntheticBlobs(int n) {
    struct Blob {
        glm::dvec3 c;
        double r, value;
    };
    // Values at the "scene" preset's soft, medium and hard plateaus.
    const Blob blobs[] = {{{0.35, 0.4, 0.45}, 0.22, 0.35},
                          {{0.65, 0.6, 0.5}, 0.18, 0.6},
                          {{0.5, 0.3, 0.7}, 0.12, 0.85},
                          {{0.3, 0.7, 0.3}, 0.1, 0.85}};
    std::vector<float> f(std::size_t(n) * n * n);
    for (int z = 0; z < n; ++z)
        for (int y = 0; y < n; ++y)
            for (int x = 0; x < n; ++x) {
                const glm::dvec3 p = (glm::dvec3(x, y, z) + 0.5) / double(n);
                double v = 0;
                for (const Blob& b : blobs) {
                    const double d = glm::length(p - b.c) / b.r;
                    v = std::max(v, b.value * std::exp(-d * d * d * d));
                }
                const double shell = std::abs(glm::length(p - 0.5) - 0.42);
                v = std::max(v, 0.6 * std::exp(-std::pow(shell / 0.015, 2)) *
                                    (0.5 + 0.5 * std::sin(12.0 * p.x)));
                f[(std::size_t(z) * n + y) * n + x] = float(std::clamp(v, 0.0, 1.0));
            }
    BenchVolume b;
    b.key = format("blobs%d", n);
    b.label = format("Blobs %d^3", n);
    b.note = "synthetic Gaussian blobs and a shell";
    b.volume = makeVolume({n, n, n}, glm::dvec3(1.0), std::move(f), b.key);
    b.tf = builtinTransferFunction("scene");
    return b;
}

RenderParams benchParams(Mode mode, int size) {
    RenderParams p; // defaults: step 0.5, light scale 1, early termination 1e-3
    p.mode = mode;
    p.width = p.height = size;
    p.camera.azimuthDeg = 30.0;
    p.camera.elevationDeg = 20.0;
    p.camera.distance = 3.5;
    p.keyLight.direction = {-1.0, -1.0, -1.0};
    return p;
}

Bench::Bench(const Options& options) : options_(options), start_(std::chrono::steady_clock::now()) {
    std::filesystem::create_directories(options_.out);
    ctx_ = openContext(options_.device, options_.sampling);
}

double Bench::elapsedS() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

void Bench::progress(const std::string& what) const {
    std::fprintf(stderr, "[%7.1f s] %s\n", elapsedS(), what.c_str());
    std::fflush(stderr);
}

std::optional<BenchVolume> Bench::dataset(const std::string& name, const std::string& label,
                                          const std::string& preset) {
    const auto file = options_.datasets / name / (name + ".nhdr");
    if (!std::filesystem::exists(file)) {
        progress("skipping " + name + ": " + file.string() + " not found (--datasets)");
        return std::nullopt;
    }
    progress("loading " + file.string());
    BenchVolume b;
    b.key = name;
    b.label = label;
    b.volume = normalize(readVolume(file));
    b.volume.name = name;
    b.tf = builtinTransferFunction(preset);
    return b;
}

void Bench::writeJson(const std::string& name, const nlohmann::json& value) const {
    std::ofstream out(path(name));
    out << value.dump(2) << "\n";
    if (!out)
        throw Error("could not write " + path(name).string());
}

void Bench::writeCsv(const std::string& name, const std::vector<std::string>& header,
                     const std::vector<std::vector<std::string>>& rows) const {
    std::ofstream out(path(name));
    auto line = [&](const std::vector<std::string>& cells) {
        for (std::size_t i = 0; i < cells.size(); ++i)
            out << (i ? "," : "") << cells[i];
        out << "\n";
    };
    line(header);
    for (const auto& r : rows)
        line(r);
    if (!out)
        throw Error("could not write " + path(name).string());
}

static std::string cpuModel() {
    std::ifstream in("/proc/cpuinfo");
    std::string line;
    while (std::getline(in, line))
        if (line.rfind("model name", 0) == 0) {
            const auto colon = line.find(':');
            return colon == std::string::npos ? line : line.substr(colon + 2);
        }
    return "unknown";
}

nlohmann::json Bench::machine() const {
    const DeviceInfo& d = ctx_->info();
    const DeviceVersions versions = deviceVersions(d);
    return {{"cpu", cpuModel()},
            {"hardware_threads", std::thread::hardware_concurrency()},
            {"device", d.deviceName},
            {"device_type", d.isGpu ? "GPU" : "CPU"},
            {"platform", d.platformName},
            {"device_version", versions.device},
            {"driver_version", versions.driver},
            {"sampling", ctx_->usesImages() ? "image" : "buffer"}};
}

std::string Bench::machineLine() const {
    const auto m = machine();
    return format("%s, %u hardware threads; OpenCL %s [%s, %s], %s sampling",
                  m["cpu"].get<std::string>().c_str(), m["hardware_threads"].get<unsigned>(),
                  m["device"].get<std::string>().c_str(), m["platform"].get<std::string>().c_str(),
                  m["driver_version"].get<std::string>().c_str(),
                  m["sampling"].get<std::string>().c_str());
}

std::vector<BenchVolume> table1Volumes(Bench& bench, bool withUpsampled) {
    std::vector<BenchVolume> out;
    if (bench.smoke()) {
        out.push_back(syntheticBlobs(24));
        if (withUpsampled) {
            BenchVolume up = out.back();
            up.key = "blobs24_up48";
            up.label = "Blobs 24->48^3";
            up.note = "trilinear upsampling of blobs24 (exercises the upsampler)";
            up.volume = resampleTrilinear(out.front().volume, {48, 48, 48}, up.key);
            out.push_back(std::move(up));
        }
        return out;
    }
    if (auto b = bench.dataset("bonsai_zfp8", "Bonsai", "bonsai"))
        out.push_back(std::move(*b));
    if (auto b = bench.dataset("backpack_half_zfp8", "Backpack (half)", "backpack")) {
        b->note = "the half-size copy; the paper's Backpack is 512x512x373";
        if (withUpsampled) {
            bench.progress("upsampling backpack_half_zfp8 to 512x512x373 (trilinear)");
            BenchVolume up;
            up.key = "backpack_up_512x512x373";
            up.label = "Backpack (upsampled)";
            up.note = "512x512x373 made by trilinear upsampling of backpack_half_zfp8 "
                      "(256x256x187), same extent";
            up.volume = resampleTrilinear(b->volume, {512, 512, 373}, up.key);
            up.tf = b->tf;
            out.push_back(std::move(*b));
            out.push_back(std::move(up));
        } else {
            out.push_back(std::move(*b));
        }
    }
    if (auto b = bench.dataset("boston_teapot", "Teapot", "teapot"))
        out.push_back(std::move(*b));
    if (auto b = bench.dataset("vis_male_head_zfp8", "Male head", "head"))
        out.push_back(std::move(*b));
    return out;
}

} // namespace keylight::bench
