#pragma once
// The viewer's render thread: owns the OpenCL context and the Renderer, loads volumes and renders
// frames off the UI thread. Render requests coalesce: only the newest pending one is rendered.
#include "common/image.h"
#include "common/params.h"
#include "common/transfer_function.h"
#include "common/volume.h"
#include "host/device.h"

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

namespace keylight {
class Renderer;
}

namespace keylight::viewer {

/// One rendered frame and what it cost.
struct Frame {
    std::uint64_t id = 0;
    Image image;
    RenderParams params;
    bool preview = false;
    double wallMs = 0;                         ///< Renderer::render, host wall clock
    std::map<std::string, KernelStat> kernels; ///< this frame's enqueues and kernel times
};

/// What the UI shows while nothing is drawn yet, or after a failure.
struct WorkerStatus {
    bool loading = false;        ///< a volume load (or the device opening) is in progress
    bool ready = false;          ///< a volume is loaded and frames can be rendered
    std::string what;            ///< what is being loaded, or the loaded volume's description
    double loadingSeconds = 0;   ///< since the load started
    std::string loadingStage;    ///< the load's current stage ("reading x.nrrd", ...); "" if none
    double loadingFraction = 0;  ///< how much of that stage is done, in [0, 1]
    std::string error;           ///< the last failure (load or render); empty if none
    std::uint64_t lastDone = 0;  ///< id of the newest finished (or failed) render request
    bool idle = true;            ///< nothing pending and nothing running
    std::string device;          ///< device name once opened
    std::uint64_t loads = 0;     ///< volumes loaded so far (the TF editor starts over on each)
    glm::dvec2 window{0.0, 1.0}; ///< the loaded volume's raw values at f = 0 and f = 1
    std::shared_ptr<const std::vector<double>> histogram; ///< its f, in kHistogramBins bins
};

/// Bins of the histogram under the transfer-function editor's curve.
constexpr int kHistogramBins = 256;

class RenderWorker {
public:
    RenderWorker(std::string deviceSpec, SamplingPath sampling);
    ~RenderWorker();
    RenderWorker(const RenderWorker&) = delete;
    RenderWorker& operator=(const RenderWorker&) = delete;

    /// Loads a volume on the render thread (the loader runs there) and uses tf for it.
    void load(std::function<Volume()> loader, TransferFunction tf, std::string label);
    void setTransferFunction(TransferFunction tf);
    /// Queues a frame, replacing a pending one that has not started; returns its id.
    std::uint64_t render(const RenderParams& params, bool preview);
    /// The newest finished frame not taken yet.
    std::optional<Frame> takeFrame();
    WorkerStatus status() const;
    /// Totals since the device was opened (for --stats).
    std::map<std::string, KernelStat> kernelTotals() const;

private:
    struct LoadJob {
        std::function<Volume()> loader;
        TransferFunction tf;
        std::string label;
    };
    struct RenderJob {
        std::uint64_t id;
        RenderParams params;
        bool preview;
    };
    void run();
    void doLoad(LoadJob job);
    class LoadProgress;
    void doRender(const RenderJob& job);

    std::string deviceSpec_;
    SamplingPath sampling_;

    mutable std::mutex mutex_;
    std::condition_variable wake_;
    bool stop_ = false;
    bool busy_ = false;
    std::optional<LoadJob> pendingLoad_;
    std::optional<TransferFunction> pendingTf_;
    std::optional<RenderJob> pendingRender_;
    std::optional<Frame> done_;
    std::uint64_t nextId_ = 1;
    WorkerStatus status_;
    std::chrono::steady_clock::time_point loadStart_;
    std::map<std::string, KernelStat> totals_;

    // Touched only by the render thread.
    std::shared_ptr<ClContext> ctx_;
    std::unique_ptr<Renderer> renderer_;

    std::thread thread_;
};

} // namespace keylight::viewer
