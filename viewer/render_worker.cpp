#include "viewer/render_worker.h"

#include "common/error.h"
#include "common/progress.h"
#include "host/renderer.h"
#include "viewer/tf_editor.h"

#include <chrono>
#include <cmath>
#include <cstdio>

namespace keylight::viewer {

namespace {

std::map<std::string, KernelStat> difference(const std::map<std::string, KernelStat>& after,
                                             const std::map<std::string, KernelStat>& before) {
    std::map<std::string, KernelStat> d;
    for (const auto& [name, stat] : after) {
        KernelStat s = stat;
        if (auto it = before.find(name); it != before.end()) {
            s.enqueues -= it->second.enqueues;
            s.totalMs -= it->second.totalMs;
        }
        if (s.enqueues > 0)
            d[name] = s;
    }
    return d;
}

} // namespace

RenderWorker::RenderWorker(std::string deviceSpec, SamplingPath sampling)
    : deviceSpec_(std::move(deviceSpec)), sampling_(sampling) {
    thread_ = std::thread([this] { run(); });
}

RenderWorker::~RenderWorker() {
    {
        std::lock_guard<std::mutex> lock(mutex_);
        stop_ = true;
    }
    wake_.notify_all();
    thread_.join();
}

void RenderWorker::load(std::function<Volume()> loader, TransferFunction tf, std::string label) {
    {
        std::lock_guard<std::mutex> lock(mutex_);
        pendingLoad_ = LoadJob{std::move(loader), std::move(tf), label};
        pendingTf_.reset();
        status_.loading = true;
        status_.what = std::move(label);
        status_.error.clear();
        status_.idle = false;
        loadStart_ = std::chrono::steady_clock::now();
    }
    wake_.notify_all();
}

void RenderWorker::setTransferFunction(TransferFunction tf) {
    {
        std::lock_guard<std::mutex> lock(mutex_);
        if (pendingLoad_)
            pendingLoad_->tf = std::move(tf);
        else
            pendingTf_ = std::move(tf);
        status_.idle = false;
    }
    wake_.notify_all();
}

std::uint64_t RenderWorker::render(const RenderParams& params, bool preview) {
    std::uint64_t id;
    {
        std::lock_guard<std::mutex> lock(mutex_);
        id = nextId_++;
        if (pendingRender_) // superseded before it started: counts as done for waiters
            status_.lastDone = std::max(status_.lastDone, pendingRender_->id);
        pendingRender_ = RenderJob{id, params, preview};
        status_.idle = false;
    }
    wake_.notify_all();
    return id;
}

std::optional<Frame> RenderWorker::takeFrame() {
    std::lock_guard<std::mutex> lock(mutex_);
    std::optional<Frame> f = std::move(done_);
    done_.reset();
    return f;
}

WorkerStatus RenderWorker::status() const {
    std::lock_guard<std::mutex> lock(mutex_);
    WorkerStatus s = status_;
    if (s.loading)
        s.loadingSeconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - loadStart_).count();
    return s;
}

std::map<std::string, KernelStat> RenderWorker::kernelTotals() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return totals_;
}

void RenderWorker::run() {
    for (;;) {
        std::optional<LoadJob> load;
        std::optional<TransferFunction> tf;
        std::optional<RenderJob> job;
        {
            std::unique_lock<std::mutex> lock(mutex_);
            wake_.wait(lock, [&] {
                return stop_ || pendingLoad_ || pendingTf_ || (pendingRender_ && renderer_);
            });
            if (stop_)
                return;
            if (pendingLoad_) {
                load = std::move(pendingLoad_);
                pendingLoad_.reset();
            } else if (pendingTf_) {
                tf = std::move(pendingTf_);
                pendingTf_.reset();
            } else {
                job = std::move(pendingRender_);
                pendingRender_.reset();
            }
            busy_ = true;
        }
        if (load)
            doLoad(std::move(*load));
        if (tf) {
            try {
                renderer_->setTransferFunction(*tf);
            } catch (const std::exception& e) {
                std::lock_guard<std::mutex> lock(mutex_);
                status_.error = std::string("transfer function: ") + e.what();
            }
        }
        if (job)
            doRender(*job);
        std::lock_guard<std::mutex> lock(mutex_);
        busy_ = false;
        status_.idle = !pendingLoad_ && !pendingTf_ && !(pendingRender_ && renderer_);
    }
}

/// The loader's stages (common/progress.h), published in the status for the viewer's bar.
class RenderWorker::LoadProgress : public ProgressSink {
public:
    explicit LoadProgress(RenderWorker& w) : w_(w) {}
    void begin(const std::string& stage) override {
        stages_.push_back(stage);
        publish(0.0);
    }
    void update(double fraction) override { publish(fraction); }
    void end(bool) override {
        stages_.pop_back();
        publish(stages_.empty() ? 0.0 : 1.0);
    }

private:
    void publish(double fraction) {
        std::lock_guard<std::mutex> lock(w_.mutex_);
        w_.status_.loadingStage = stages_.empty() ? "" : stages_.back();
        w_.status_.loadingFraction = fraction;
    }
    RenderWorker& w_;
    std::vector<std::string> stages_;
};

void RenderWorker::doLoad(LoadJob job) {
    std::string error, what = job.label;
    LoadProgress progress(*this);
    const ProgressScope progressScope(&progress);
    try {
        if (!ctx_) {
            ctx_ = openContext(deviceSpec_, sampling_);
            std::lock_guard<std::mutex> lock(mutex_);
            status_.device = ctx_->info().deviceName;
        }
        const Volume volume = job.loader();
        renderer_.reset(); // free the old volume's buffers before allocating the new ones
        renderer_ = std::make_unique<Renderer>(ctx_, volume, job.tf);
        auto counts =
            std::make_shared<const std::vector<double>>(histogram(volume, kHistogramBins));
        {
            std::lock_guard<std::mutex> lock(mutex_);
            status_.histogram = std::move(counts);
            status_.window = {volume.windowLo, volume.windowHi};
            ++status_.loads;
        }
        char text[256];
        std::snprintf(text, sizeof text, "%s: %dx%dx%d, spacing %g,%g,%g", job.label.c_str(),
                      volume.dims.x, volume.dims.y, volume.dims.z, volume.spacing.x,
                      volume.spacing.y, volume.spacing.z);
        what = text;
    } catch (const std::exception& e) {
        error = e.what();
    }
    std::lock_guard<std::mutex> lock(mutex_);
    status_.loading = false;
    status_.loadingStage.clear();
    status_.ready = renderer_ != nullptr;
    status_.what = what;
    status_.error = error;
}

void RenderWorker::doRender(const RenderJob& job) {
    Frame frame;
    frame.id = job.id;
    frame.params = job.params;
    frame.preview = job.preview;
    std::string error;
    try {
        const auto before = ctx_->kernelStats();
        const auto t0 = std::chrono::steady_clock::now();
        frame.image = renderer_->render(job.params);
        ctx_->finish();
        frame.wallMs =
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                .count();
        frame.kernels = difference(ctx_->kernelStats(), before);
        for (float v : frame.image.rgb)
            KEYLIGHT_CHECK(std::isfinite(v), "the rendered image has a non-finite pixel");
    } catch (const std::exception& e) {
        error = e.what();
    }
    std::lock_guard<std::mutex> lock(mutex_);
    status_.lastDone = std::max(status_.lastDone, job.id);
    if (!error.empty()) {
        status_.error = "render: " + error;
        return;
    }
    totals_ = ctx_->kernelStats();
    done_ = std::move(frame);
}

} // namespace keylight::viewer
