// Progress of long work (common/progress.h): the readers and normalize report their stages to the
// thread's sink, fractions rise to 1, a failed stage is not reported as done; the console shows a
// bar on a terminal, one line per stage otherwise, nothing when quiet.
#include "common/progress.h"
#include "common/volume_io.h"
#include "tests/io/io_test_util.h"
#include "tests/support/test_support.h"

#include <cstdio>
#include <string>
#include <vector>

using namespace keylight;
namespace fs = std::filesystem;

namespace {

struct Event {
    char kind; // b(egin), u(pdate), e(nd), f(ailed end)
    std::string stage;
    double fraction;
};

class Recorder : public ProgressSink {
public:
    std::vector<Event> events;
    void begin(const std::string& stage) override {
        stack_.push_back(stage);
        events.push_back({'b', stage, 0.0});
    }
    void update(double f) override { events.push_back({'u', stack_.back(), f}); }
    void end(bool completed) override {
        events.push_back({completed ? 'e' : 'f', stack_.back(), 1.0});
        stack_.pop_back();
    }

private:
    std::vector<std::string> stack_;
};

RawVolume ramp(glm::ivec3 dims) {
    RawVolume v;
    v.dims = dims;
    v.type = VoxelType::UInt16;
    v.bytes.resize(v.voxelCount() * 2);
    for (std::size_t i = 0; i < v.voxelCount(); ++i)
        test::store<std::uint16_t>(v.bytes, i, std::uint16_t(i * 7));
    return v;
}

std::string consoleOutput(ProgressStyle style) {
    std::FILE* f = std::tmpfile();
    REQUIRE(f);
    {
        ConsoleProgress p(style, f);
        const ProgressScope scope(&p);
        const ProgressStage a("loading");
        reportProgress(0.5);
        reportProgress(1.0);
        {
            const ProgressStage b("sweeping");
            b.update(1.0);
        }
    }
    std::rewind(f);
    std::string text;
    for (int c; (c = std::fgetc(f)) != EOF;)
        text += char(c);
    std::fclose(f);
    return text;
}

int count(const std::string& text, const std::string& word) {
    int n = 0;
    for (std::size_t p = text.find(word); p != std::string::npos; p = text.find(word, p + 1))
        ++n;
    return n;
}

} // namespace

TEST_CASE("reading, decompressing and normalizing report their progress", "[progress]") {
    const fs::path dir = test::scratchDir("io_progress");
    writeNrrd(dir / "ramp.nhdr", ramp({40, 30, 20}), Compression::Gzip);
    Recorder rec;
    {
        const ProgressScope scope(&rec);
        normalize(readVolume(dir / "ramp.nhdr"));
    }
    std::vector<std::string> stages;
    for (const auto& e : rec.events)
        if (e.kind == 'b')
            stages.push_back(e.stage);
    // A compressed file is read as it is decoded (in pieces, so that a part never holds it
    // whole): one stage, its progress the compressed bytes read.
    CHECK(stages == std::vector<std::string>{"decompressing ramp.raw.gz", "normalizing"});
    for (const auto& stage : stages) {
        INFO(stage);
        double last = 0.0;
        bool ended = false;
        for (const auto& e : rec.events) {
            if (e.stage != stage)
                continue;
            if (e.kind == 'u') {
                CHECK(e.fraction >= last);
                last = e.fraction;
            }
            ended = ended || e.kind == 'e';
        }
        CHECK(last == 1.0);
        CHECK(ended);
    }

    // Without a sink nothing is reported and nothing breaks.
    reportProgress(0.5);
    CHECK(normalize(readVolume(dir / "ramp.nhdr")).voxelCount() == 40u * 30u * 20u);
}

TEST_CASE("a stage that an error ends is not reported as done", "[progress]") {
    const fs::path dir = test::scratchDir("io_progress_fail");
    writeNrrd(dir / "cut.nhdr", ramp({16, 16, 16}), Compression::Gzip);
    const auto gz = test::readAll(dir / "cut.raw.gz");
    test::writeBytes(
        dir / "cut.raw.gz",
        std::vector<std::uint8_t>(gz.begin(), gz.begin() + std::ptrdiff_t(gz.size() / 2)));
    Recorder rec;
    {
        const ProgressScope scope(&rec);
        CHECK_THROWS_AS(readVolume(dir / "cut.nhdr"), InputError);
    }
    REQUIRE_FALSE(rec.events.empty());
    CHECK(rec.events.back().kind == 'f');
    CHECK(rec.events.back().stage == "decompressing cut.raw.gz");
}

TEST_CASE("the console: a bar on a terminal, a line per stage otherwise, nothing when quiet",
          "[progress]") {
    const std::string lines = consoleOutput(ProgressStyle::Lines);
    CHECK(count(lines, "\n") == 2);
    CHECK(count(lines, "keylight: sweeping: ") == 1);
    CHECK(count(lines, "keylight: loading: ") == 1);
    CHECK(lines.find('\r') == std::string::npos);

    const std::string bar = consoleOutput(ProgressStyle::Bar);
    CHECK(bar.find("keylight: loading [") != std::string::npos);
    CHECK(bar.find("] 100%") != std::string::npos);
    CHECK(bar.find('\r') != std::string::npos);
    CHECK(count(bar, "\n") == 2); // the finished stages, as in Lines

    CHECK(consoleOutput(ProgressStyle::Quiet).empty());

    // A stage an exception ends gets no "done" line: the error message speaks for it.
    std::FILE* out = std::tmpfile();
    REQUIRE(out);
    {
        ConsoleProgress p(ProgressStyle::Lines, out);
        const ProgressScope scope(&p);
        try {
            const ProgressStage s("doomed");
            throw InputError("bad");
        } catch (const InputError&) {
        }
    }
    CHECK(std::ftell(out) == 0);
    std::fclose(out);
    std::FILE* f = std::tmpfile();
    CHECK(progressStyleFor(f, false) == ProgressStyle::Lines); // a file is no terminal
    CHECK(progressStyleFor(f, true) == ProgressStyle::Quiet);
    std::fclose(f);
}
