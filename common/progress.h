#pragma once
// Progress of long work (reading, decompression, normalizing, the shape pre-pass, the light
// sweep): a bar on stderr when it is a terminal, one line per stage otherwise, nothing when
// quiet. Code deep in a call chain reports to the calling thread's current sink (ProgressScope),
// so the readers and the renderer need no extra parameter, and report nothing without one.
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

namespace keylight {

/// Receives stage starts, fractions done and stage ends; stages nest.
class ProgressSink {
public:
    virtual ~ProgressSink() = default;
    virtual void begin(const std::string& stage) = 0;
    virtual void update(double fraction) = 0; ///< of the innermost stage, in [0, 1]
    virtual void end(bool completed) = 0;     ///< completed: false when an exception ends it
};

/// How ConsoleProgress draws: in place on a terminal, a line per finished stage otherwise.
enum class ProgressStyle { Quiet, Bar, Lines };

/// out is a terminal: Bar; otherwise Lines; quiet: Quiet.
ProgressStyle progressStyleFor(std::FILE* out, bool quiet);

class ConsoleProgress : public ProgressSink {
public:
    explicit ConsoleProgress(ProgressStyle style, std::FILE* out = stderr);
    ~ConsoleProgress() override;
    void begin(const std::string& stage) override;
    void update(double fraction) override;
    void end(bool completed) override;

private:
    void draw(bool force);
    void clearLine();

    struct Stage {
        std::string name;
        std::chrono::steady_clock::time_point start;
        double fraction = 0;
    };
    ProgressStyle style_;
    std::FILE* out_;
    std::vector<Stage> stages_;
    std::chrono::steady_clock::time_point lastDraw_{};
    int lastPercent_ = -1;
    bool lineDirty_ = false;
};

/// Makes sink the calling thread's current one for the scope's lifetime.
class ProgressScope {
public:
    explicit ProgressScope(ProgressSink* sink);
    ~ProgressScope();
    ProgressScope(const ProgressScope&) = delete;
    ProgressScope& operator=(const ProgressScope&) = delete;

private:
    ProgressSink* previous_;
};

/// One stage of the current thread's sink, from construction to destruction (nothing without
/// a sink).
class ProgressStage {
public:
    explicit ProgressStage(const std::string& name);
    ~ProgressStage();
    ProgressStage(const ProgressStage&) = delete;
    ProgressStage& operator=(const ProgressStage&) = delete;
    void update(double fraction) const;
    /// Whether anyone listens (a device stage then waits for its kernels, so its time is theirs).
    bool reporting() const { return sink_ != nullptr; }

private:
    ProgressSink* sink_;
    int exceptions_; ///< std::uncaught_exceptions() at the start
};

/// The fraction done of the current thread's innermost stage; a no-op without a sink.
void reportProgress(double fraction);

} // namespace keylight
