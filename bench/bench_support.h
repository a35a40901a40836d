#pragma once
// What the benchmark parts share: the run (options, device, progress, result files), one frame
// timed by pipeline stage, medians and fits, and the volumes benchmarked.
#include "bench/bench.h"
#include "common/image.h"
#include "common/params.h"
#include "common/transfer_function.h"
#include "common/volume.h"
#include "host/renderer.h"

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace keylight::bench {

/// Kernel time of the frames since the last resetStats, by pipeline stage (ms, profiling events).
/// Stages go by kernel-name prefix (raycast, light_*, shape_*), so new kernels land in `other`.
struct StageMs {
    double raycast = 0, light = 0, shape = 0, other = 0;
    std::uint64_t raycastEnqueues = 0, lightEnqueues = 0, shapeEnqueues = 0, otherEnqueues = 0;
    double kernels() const { return raycast + light + shape + other; }
};
StageMs stageTimes(const ClContext& ctx);

/// One Renderer::render call: wall clock (call to finished image on the host) and kernel times.
struct FrameTime {
    double wallMs = 0;
    StageMs stages;
    double hostMs() const { return wallMs - stages.kernels(); }
};
FrameTime timeFrame(Renderer& renderer, const RenderParams& params, Image* image = nullptr);

double median(std::vector<double> values);
/// Least-squares slope of log(y) against log(x): the scaling exponent.
double logLogSlope(const std::vector<double>& x, const std::vector<double>& y);

/// A volume to benchmark, its transfer function and how it was made.
struct BenchVolume {
    std::string key;   ///< file-name safe, e.g. "bonsai_zfp8", "backpack_up_512x512x373"
    std::string label; ///< for tables, e.g. "Bonsai"
    std::string note;  ///< provenance when it is not the file as stored
    Volume volume;
    TransferFunction tf;
};

/// Trilinear resampling (docs/model.md rule) to dims over the same extent.
Volume resampleTrilinear(const Volume& volume, glm::ivec3 dims, const std::string& name);
/// 2x2x2 box average (odd sizes round up) over the same extent.
Volume downsample2(const Volume& volume, const std::string& name);
/// Deterministic synthetic volume: a few Gaussian blobs and a shell, n^3, spacing 1.
BenchVolume syntheticBlobs(int n);

/// Renders in the Table 1 setting: camera orbiting the centre, key light fixed.
RenderParams benchParams(Mode mode, int size);

/// The run: options, device, elapsed time, progress on stderr, result files under out.
class Bench {
public:
    explicit Bench(const Options& options);

    const Options& options() const { return options_; }
    Level level() const { return options_.level; }
    bool smoke() const { return options_.level == Level::Smoke; }
    bool quick() const { return options_.level == Level::Quick; }
    ClContext& ctx() { return *ctx_; }
    std::shared_ptr<ClContext> sharedCtx() { return ctx_; }

    /// Frames discarded before timing, and timed frames whose median is reported.
    int warmups() const { return 1; }
    int reps() const { return smoke() ? 1 : quick() ? 2 : 3; }

    /// A shared dataset by folder name, normalized, with its preset; nullopt (said on stderr)
    /// when the file is absent.
    std::optional<BenchVolume> dataset(const std::string& name, const std::string& label,
                                       const std::string& preset);

    /// "[  12.3 s] what" on stderr.
    void progress(const std::string& what) const;
    double elapsedS() const;
    std::filesystem::path path(const std::string& name) const { return options_.out / name; }
    void writeJson(const std::string& name, const nlohmann::json& value) const;
    /// rows of already formatted cells; the header is the first line.
    void writeCsv(const std::string& name, const std::vector<std::string>& header,
                  const std::vector<std::vector<std::string>>& rows) const;
    /// CPU model, cores, OpenCL device and platform, driver, sampling path.
    nlohmann::json machine() const;
    std::string machineLine() const;

private:
    Options options_;
    std::shared_ptr<ClContext> ctx_;
    std::chrono::steady_clock::time_point start_;
};

/// printf-style formatting into a std::string.
std::string format(const char* fmt, ...) __attribute__((format(printf, 1, 2)));

// The parts (one file each); each prints its table, writes its files and returns its summary.
nlohmann::json runTable1(Bench& bench);
nlohmann::json runLatency(Bench& bench);
nlohmann::json runErrorSweep(Bench& bench);
nlohmann::json runScaling(Bench& bench);
nlohmann::json runCeiling(Bench& bench);
nlohmann::json runStorage(Bench& bench);
nlohmann::json runPopping(Bench& bench);
nlohmann::json runPeers(Bench& bench); ///< VTK's ray casters on the same frames (peers.cpp)

/// The four Table 1 volumes from the shared datasets (those present), or a synthetic stand-in
/// under --smoke; the upsampled 512x512x373 backpack too when withUpsampled.
std::vector<BenchVolume> table1Volumes(Bench& bench, bool withUpsampled);

} // namespace keylight::bench
