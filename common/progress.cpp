#include "common/progress.h"

#include <algorithm>
#include <cmath>
#include <exception>
#include <unistd.h>

namespace keylight {

namespace {

thread_local ProgressSink* currentSink = nullptr;

constexpr int kBarWidth = 30;
constexpr auto kRedrawEvery = std::chrono::milliseconds(100);

} // namespace

ProgressStyle progressStyleFor(std::FILE* out, bool quiet) {
    if (quiet)
        return ProgressStyle::Quiet;
    return isatty(fileno(out)) ? ProgressStyle::Bar : ProgressStyle::Lines;
}

ConsoleProgress::ConsoleProgress(ProgressStyle style, std::FILE* out) : style_(style), out_(out) {}

ConsoleProgress::~ConsoleProgress() {
    clearLine();
}

void ConsoleProgress::begin(const std::string& stage) {
    stages_.push_back({stage, std::chrono::steady_clock::now(), 0.0});
    lastPercent_ = -1;
    draw(true);
}

void ConsoleProgress::update(double fraction) {
    if (stages_.empty())
        return;
    stages_.back().fraction = std::clamp(fraction, 0.0, 1.0);
    draw(false);
}

void ConsoleProgress::end(bool completed) {
    if (stages_.empty())
        return;
    const Stage s = stages_.back();
    stages_.pop_back();
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - s.start).count();
    if (style_ == ProgressStyle::Quiet)
        return;
    clearLine();
    if (!completed) // the error message says what happened
        return;
    std::fprintf(out_, "keylight: %s: %.2f s\n", s.name.c_str(), seconds);
    std::fflush(out_);
    lastPercent_ = -1;
    draw(true);
}

void ConsoleProgress::clearLine() {
    if (style_ == ProgressStyle::Bar && lineDirty_) {
        std::fprintf(out_, "\r\033[K");
        std::fflush(out_);
        lineDirty_ = false;
    }
}

void ConsoleProgress::draw(bool force) {
    if (style_ != ProgressStyle::Bar || stages_.empty())
        return;
    const auto now = std::chrono::steady_clock::now();
    const Stage& s = stages_.back();
    const int percent = int(std::floor(s.fraction * 100.0));
    if (!force && (percent == lastPercent_ || now - lastDraw_ < kRedrawEvery))
        return;
    lastPercent_ = percent;
    lastDraw_ = now;
    const int filled = int(s.fraction * kBarWidth);
    std::string bar(std::size_t(filled), '#');
    bar.append(std::size_t(kBarWidth - filled), '.');
    std::fprintf(out_, "\r\033[Kkeylight: %s [%s] %3d%%", s.name.c_str(), bar.c_str(), percent);
    std::fflush(out_);
    lineDirty_ = true;
}

ProgressScope::ProgressScope(ProgressSink* sink) : previous_(currentSink) {
    currentSink = sink;
}

ProgressScope::~ProgressScope() {
    currentSink = previous_;
}

ProgressStage::ProgressStage(const std::string& name)
    : sink_(currentSink), exceptions_(std::uncaught_exceptions()) {
    if (sink_)
        sink_->begin(name);
}

ProgressStage::~ProgressStage() {
    if (sink_)
        sink_->end(std::uncaught_exceptions() == exceptions_);
}

void ProgressStage::update(double fraction) const {
    if (sink_)
        sink_->update(fraction);
}

void reportProgress(double fraction) {
    if (currentSink)
        currentSink->update(fraction);
}

} // namespace keylight
