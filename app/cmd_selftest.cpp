// `keylight selftest`: the OpenCL renderer on one device against the reference renderer run on
// the same machine (METHOD.md E1), for the goldens' cases and small dataset cases, with the image
// tests' bounds. Made for a machine that has only the binary (scripts/device-check, docs/gpu.md).
#include "app/cli_common.h"
#include "app/commands.h"
#include "common/error.h"
#include "common/image.h"
#include "common/params.h"
#include "common/transfer_function.h"
#include "common/volume_io.h"
#include "compare/golden.h"
#include "compare/image_diff.h"
#include "host/renderer.h"
#include "reference/reference_renderer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <sys/wait.h>
#include <thread>
#include <vector>

namespace keylight::cli {

namespace {

using Clock = std::chrono::steady_clock;
namespace fs = std::filesystem;

// tests/image/image_agreement_test.cpp's bounds for the dataset cases.
constexpr double kDatasetMinPsnr = 60.0;
constexpr double kDatasetMaxAbs = 5e-4;

struct SelftestFlags {
    bool quick = false;
    std::string out = "results/selftest";
    std::string goldens = "reference_images";
    std::string datasets;
    std::string peer;
    int threads = 0;
    bool force = false;
    DeviceFlags deviceFlags;
};

double msSince(Clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

std::string shellQuote(const std::string& s) {
    std::string out = "'";
    for (char c : s)
        out += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return out + "'";
}

std::string fmt(const char* format, double v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, format, v);
    return buf;
}

/// Passes when psnr, max abs and the share over threshold are within the tolerance (NaN fails).
bool within(const DiffMetrics& m, const GoldenTolerance& t) {
    return m.psnr >= t.minPsnr && m.maxAbs <= t.maxAbs && m.overThreshold <= t.maxOverThreshold;
}

nlohmann::json metricsJson(const DiffMetrics& m) {
    return nlohmann::json::parse(metricsToJson(m));
}

struct CaseResult {
    std::string name;
    std::string kind; ///< "golden" or "dataset"
    std::string mode;
    std::string what; ///< the arguments or the dataset and its decimation
    GoldenTolerance tolerance;
    std::string error; ///< a render that did not finish
    std::optional<DiffMetrics> vsReference;
    std::optional<DiffMetrics> referenceVsGolden;
    std::optional<DiffMetrics> peerVsReference;
    std::optional<DiffMetrics> vsPeer;
    double openclMs = 0, referenceMs = 0;
    bool passed = false;
    std::string failures;
};

class Selftest {
public:
    explicit Selftest(const SelftestFlags& f) : f_(f), start_(Clock::now()) {
        out_ = f.out;
        log_ = out_ / "selftest.log";
        self_ = fs::read_symlink("/proc/self/exe");
        threads_ =
            f.threads > 0 ? f.threads : int(std::max(1u, std::thread::hardware_concurrency()));
    }

    void prepareOutput() {
        std::error_code ec;
        if (fs::exists(out_, ec) && !fs::is_directory(out_, ec))
            throw InputError("--out '" + out_.string() + "' is a file, expected a folder");
        if (fs::is_directory(out_, ec) && !fs::is_empty(out_, ec) && !f_.force)
            throw InputError("--out '" + out_.string() +
                             "' is not empty; pass --force to write the selftest into it");
        if (fs::is_directory(f_.goldens, ec) &&
            (fs::weakly_canonical(out_, ec) / "")
                    .string()
                    .rfind((fs::weakly_canonical(f_.goldens, ec) / "").string(), 0) == 0)
            throw InputError("--out '" + out_.string() + "' is inside the goldens folder '" +
                             f_.goldens + "'; goldens change only through scripts/approve_images");
        fs::create_directories(out_, ec);
        if (ec)
            throw InputError("--out '" + out_.string() + "': cannot create it: " + ec.message());
        std::ofstream(log_, std::ios::trunc) << "keylight selftest log\n";
    }

    void openDevice() {
        ctx_ = openContext(f_.deviceFlags.device, f_.deviceFlags.samplingPath());
        const DeviceInfo& d = ctx_->info();
        const DeviceVersions versions = deviceVersions(d);
        device_ = {{"index", d.globalIndex},
                   {"name", d.deviceName},
                   {"platform", d.platformName},
                   {"type", d.isGpu ? "GPU" : "CPU"},
                   {"device_version", versions.device},
                   {"driver_version", versions.driver},
                   {"sampling", ctx_->usesImages() ? "image" : "buffer"}};
        std::printf("selftest on %s [%s], %s sampling; reference renderer on %d threads\n",
                    d.deviceName.c_str(), d.platformName.c_str(),
                    ctx_->usesImages() ? "image" : "buffer", threads_);
        std::fflush(stdout);
    }

    /// Every golden sidecar: the render command's arguments, run with both backends.
    void runGoldens() {
        std::error_code ec;
        if (!fs::is_directory(f_.goldens, ec))
            throw InputError("--goldens '" + f_.goldens +
                             "': folder not found (expected reference_images/ with NAME.json and "
                             "NAME.pfm)");
        std::vector<fs::path> sidecars;
        for (const auto& entry : fs::directory_iterator(f_.goldens))
            if (entry.path().extension() == ".json")
                sidecars.push_back(entry.path());
        std::sort(sidecars.begin(), sidecars.end());
        if (sidecars.empty())
            throw InputError("--goldens '" + f_.goldens + "': no NAME.json sidecars in it");
        for (const auto& sidecar : sidecars)
            runGolden(sidecar);
    }

    void runDatasets() {
        std::vector<std::string> names = {"bucky"};
        if (!f_.quick)
            names = {"bucky", "nucleon", "bonsai_zfp8", "boston_teapot"};
        for (const auto& name : names)
            runDataset(name);
    }

    /// Prints the table and writes selftest.json and selftest.md; returns the failures.
    int report() {
        int failed = 0;
        for (const auto& c : cases_)
            failed += c.passed ? 0 : 1;
        printTable();
        writeJson(failed);
        writeMarkdown(failed);
        return failed;
    }

    std::size_t caseCount() const { return cases_.size(); }
    const fs::path& out() const { return out_; }

private:
    void log(const std::string& line) { std::ofstream(log_, std::ios::app) << line << "\n"; }

    void progress(const std::string& line) {
        std::fprintf(stderr, "[%6.1f s] %s\n", msSince(start_) / 1000.0, line.c_str());
        std::fflush(stderr);
    }

    /// Runs this binary with args, output appended to the log; returns the exit status.
    int runSelf(const std::string& args) {
        log("$ keylight " + args);
        const std::string command =
            shellQuote(self_.string()) + " " + args + " >> " + shellQuote(log_.string()) + " 2>&1";
        const int status = std::system(command.c_str());
        if (status == -1)
            return -1;
        if (WIFEXITED(status))
            return WEXITSTATUS(status);
        return 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
    }

    std::string deviceArgs() const {
        std::string s;
        if (!f_.deviceFlags.device.empty())
            s += " --device " + shellQuote(f_.deviceFlags.device);
        s += " --sampling " + f_.deviceFlags.sampling;
        return s;
    }

    void runGolden(const fs::path& sidecar) {
        CaseResult c;
        c.name = sidecar.stem().string();
        c.kind = "golden";
        c.tolerance = readTolerance(sidecar);
        nlohmann::json j;
        try {
            std::ifstream in(sidecar);
            j = nlohmann::json::parse(in);
        } catch (const nlohmann::json::exception& e) {
            throw InputError("golden sidecar " + sidecar.string() +
                             " is not valid JSON: " + e.what());
        }
        if (!j.contains("args") || !j["args"].is_array())
            throw InputError("golden sidecar " + sidecar.string() +
                             ": expected an \"args\" array of keylight render arguments");
        std::string args;
        c.mode = "GI+L+O";
        for (std::size_t i = 0; i < j["args"].size(); ++i) {
            if (!j["args"][i].is_string())
                throw InputError("golden sidecar " + sidecar.string() + ": args[" +
                                 std::to_string(i) + "] is " + j["args"][i].dump() +
                                 ", expected a string");
            const std::string a = j["args"][i].get<std::string>();
            args += " " + shellQuote(a);
            c.what += (c.what.empty() ? "" : " ") + a;
            if (a == "--mode" && i + 1 < j["args"].size())
                c.mode = j["args"][i + 1].get<std::string>();
        }
        progress("golden " + c.name + ": " + c.what);
        const fs::path opencl = out_ / (c.name + ".opencl.pfm");
        const fs::path reference = out_ / (c.name + ".reference.pfm");
        auto t0 = Clock::now();
        const int a = runSelf("render --backend opencl" + args + deviceArgs() + " --float " +
                              shellQuote(opencl.string()) + " --force");
        c.openclMs = msSince(t0);
        t0 = Clock::now();
        const int b =
            runSelf("render --backend reference" + args + " --threads " + std::to_string(threads_) +
                    " --float " + shellQuote(reference.string()) + " --force");
        c.referenceMs = msSince(t0);
        if (a != 0 || b != 0) {
            c.error = (a != 0 ? "OpenCL render exited with status " + std::to_string(a) : "") +
                      (a != 0 && b != 0 ? "; " : "") +
                      (b != 0 ? "reference render exited with status " + std::to_string(b) : "") +
                      " (see " + log_.string() + ")";
            finish(c, nullptr, nullptr);
            return;
        }
        const Image gpu = readImage(opencl), ref = readImage(reference);
        const Image golden = readImage(fs::path(f_.goldens) / (c.name + ".pfm"));
        c.referenceVsGolden = compareImages(golden, ref, c.tolerance.threshold);
        if (!within(*c.referenceVsGolden, c.tolerance))
            c.failures += "the reference rendered here differs from the golden " +
                          (fs::path(f_.goldens) / (c.name + ".pfm")).string() + "; ";
        finish(c, &gpu, &ref);
    }

    void runDataset(const std::string& name) {
        const fs::path dir = !f_.datasets.empty() ? fs::path(f_.datasets)
                             : std::getenv("KEYLIGHT_DATASETS")
                                 ? fs::path(std::getenv("KEYLIGHT_DATASETS"))
                                 : fs::path("../shared/datasets");
        const fs::path file = dir / name / (name + ".nhdr");
        std::error_code ec;
        if (!fs::exists(file, ec)) {
            progress("dataset " + name + ": skipped, " + file.string() + " not found (--datasets)");
            skipped_.push_back({{"dataset", name}, {"reason", file.string() + " not found"}});
            return;
        }
        Volume v = normalize(readVolume(file));
        const int largest = std::max({v.dims.x, v.dims.y, v.dims.z});
        const int stride = largest > 128 ? 4 : 1; // as the image tests: the reference stays quick
        std::string what = name + " " + std::to_string(v.dims.x) + "x" + std::to_string(v.dims.y) +
                           "x" + std::to_string(v.dims.z);
        if (stride > 1) {
            v = decimated(v, stride);
            what += " every " + std::to_string(stride) + "th voxel -> " + std::to_string(v.dims.x) +
                    "x" + std::to_string(v.dims.y) + "x" + std::to_string(v.dims.z);
        }
        const std::string preset = name.find("bonsai") != std::string::npos   ? "bonsai"
                                   : name.find("teapot") != std::string::npos ? "teapot"
                                                                              : "grey";
        what += ", 96x96, tf " + preset;
        RenderParams p;
        p.width = 96;
        p.height = 96;
        p.keyLight.direction = {-0.5, -0.4, -0.77};
        p.earlyTermination = 0.0; // the reference never terminates early (M21)
        if (name.find("bonsai") != std::string::npos)
            p.camera.up = UpAxis::PosY;
        std::unique_ptr<Renderer> renderer;
        for (Mode mode : allModes()) {
            CaseResult c;
            c.name = name + "_" + modeFileName(mode);
            c.kind = "dataset";
            c.mode = modeName(mode);
            c.what = what;
            c.tolerance.minPsnr = kDatasetMinPsnr;
            c.tolerance.maxAbs = kDatasetMaxAbs;
            c.tolerance.maxOverThreshold = 1.0; // not bounded by the image tests
            progress("dataset " + c.name + ": " + what);
            p.mode = mode;
            try {
                if (!renderer)
                    renderer = std::make_unique<Renderer>(ctx_, v, builtinTransferFunction(preset));
                auto t0 = Clock::now();
                const Image gpu = renderer->render(p);
                c.openclMs = msSince(t0);
                t0 = Clock::now();
                const Image ref = reference::render(v, renderer->transferFunction(), p, threads_);
                c.referenceMs = msSince(t0);
                writeImage(out_ / (c.name + ".opencl.pfm"), gpu);
                writeImage(out_ / (c.name + ".reference.pfm"), ref);
                finish(c, &gpu, &ref);
            } catch (const std::exception& e) {
                c.error = e.what();
                log(c.name + ": " + e.what());
                finish(c, nullptr, nullptr);
            }
        }
    }

    static std::string modeFileName(Mode mode) {
        std::string s = modeName(mode);
        std::replace(s.begin(), s.end(), '+', '_');
        std::transform(s.begin(), s.end(), s.begin(),
                       [](unsigned char ch) { return char(std::tolower(ch)); });
        return s;
    }

    /// Compares, writes the difference images and records the case.
    void finish(CaseResult& c, const Image* gpu, const Image* ref) {
        if (gpu && ref) {
            for (float value : gpu->rgb)
                if (!std::isfinite(value)) {
                    c.error = "the OpenCL image has a non-finite pixel";
                    break;
                }
        }
        if (gpu && ref && c.error.empty()) {
            c.vsReference = compareImages(*ref, *gpu, c.tolerance.threshold);
            if (!within(*c.vsReference, c.tolerance))
                c.failures += "OpenCL against the reference: psnr " +
                              fmt("%.2f", c.vsReference->psnr) + " dB (min " +
                              fmt("%.0f", c.tolerance.minPsnr) + "), max abs " +
                              fmt("%.3g", c.vsReference->maxAbs) + " (max " +
                              fmt("%.3g", c.tolerance.maxAbs) + "), over threshold " +
                              fmt("%.3g", c.vsReference->overThreshold) + " (max " +
                              fmt("%.3g", c.tolerance.maxOverThreshold) + "); ";
            // Full colour scale at the max-abs bound, so a pass reads dark.
            writeAbsDiffMap(out_ / (c.name + ".diff.png"), *ref, *gpu, 1.0 / c.tolerance.maxAbs);
            if (!f_.peer.empty()) {
                const fs::path peer = fs::path(f_.peer) / (c.name + ".opencl.pfm");
                std::error_code ec;
                if (fs::exists(peer, ec)) {
                    const Image other = readImage(peer);
                    if (other.width == gpu->width && other.height == gpu->height) {
                        c.peerVsReference = compareImages(*ref, other, c.tolerance.threshold);
                        c.vsPeer = compareImages(other, *gpu, c.tolerance.threshold);
                        writeAbsDiffMap(out_ / (c.name + ".peer.diff.png"), other, *gpu,
                                        1.0 / c.tolerance.maxAbs);
                    }
                }
            }
            if (!c.failures.empty()) {
                writeImage(out_ / (c.name + ".opencl.png"), *gpu);
                writeImage(out_ / (c.name + ".reference.png"), *ref);
            }
        }
        if (!c.error.empty())
            c.failures = c.error + "; " + c.failures;
        c.passed = c.failures.empty();
        if (!c.passed)
            log(c.name + " FAILED: " + c.failures);
        cases_.push_back(c);
        // Rewritten after every case, so a crash of the driver later still leaves a report.
        writeJson(-1);
    }

    static std::string psnrText(const std::optional<DiffMetrics>& m) {
        if (!m)
            return "-";
        return m->psnr >= 999.0 ? "inf" : fmt("%.1f", m->psnr);
    }

    void printTable() const {
        std::printf("\n%-28s %-7s %9s %9s %9s %9s %9s %9s %9s  %s\n", "case", "mode", "psnr dB",
                    "max abs", "bound", "ref/gold", "vs peer", "cl ms", "ref ms", "result");
        for (const auto& c : cases_)
            std::printf("%-28s %-7s %9s %9s %9s %9s %9s %9.0f %9.0f  %s\n", c.name.c_str(),
                        c.mode.c_str(), psnrText(c.vsReference).c_str(),
                        c.vsReference ? fmt("%.2e", c.vsReference->maxAbs).c_str() : "-",
                        fmt("%.0e", c.tolerance.maxAbs).c_str(),
                        psnrText(c.referenceVsGolden).c_str(), psnrText(c.vsPeer).c_str(),
                        c.openclMs, c.referenceMs, c.passed ? "pass" : "FAIL");
        for (const auto& s : skipped_)
            std::printf("%-28s skipped: %s\n", s["dataset"].get<std::string>().c_str(),
                        s["reason"].get<std::string>().c_str());
        for (const auto& c : cases_)
            if (!c.passed)
                std::printf("FAIL %s: %s\n", c.name.c_str(), c.failures.c_str());
        std::fflush(stdout);
    }

    /// Per mode: the worst case of each comparison.
    nlohmann::json byMode() const {
        nlohmann::json modes = nlohmann::json::object();
        for (const auto& c : cases_) {
            auto& m = modes[c.mode];
            if (m.is_null())
                m = nlohmann::json::object();
            m["cases"] = m.value("cases", 0) + 1;
            m["failed"] = m.value("failed", 0) + (c.passed ? 0 : 1);
            auto worst = [&](const char* key, const std::optional<DiffMetrics>& d) {
                if (!d)
                    return;
                const std::string psnrKey = std::string(key) + "_min_psnr";
                const std::string absKey = std::string(key) + "_max_abs";
                m[psnrKey] = std::min(m.value(psnrKey, 999.0), d->psnr);
                m[absKey] = std::max(m.value(absKey, 0.0), d->maxAbs);
            };
            worst("opencl_vs_reference", c.vsReference);
            worst("peer_vs_reference", c.peerVsReference);
            worst("opencl_vs_peer", c.vsPeer);
        }
        return modes;
    }

    void writeJson(int failed) const {
        nlohmann::json cases = nlohmann::json::array();
        int count = 0;
        for (const auto& c : cases_) {
            nlohmann::json j = {{"name", c.name},
                                {"kind", c.kind},
                                {"mode", c.mode},
                                {"what", c.what},
                                {"passed", c.passed},
                                {"failures", c.failures},
                                {"opencl_ms", c.openclMs},
                                {"reference_ms", c.referenceMs},
                                {"bounds",
                                 {{"min_psnr", c.tolerance.minPsnr},
                                  {"max_abs", c.tolerance.maxAbs},
                                  {"threshold", c.tolerance.threshold},
                                  {"max_over_threshold", c.tolerance.maxOverThreshold}}}};
            if (c.vsReference)
                j["opencl_vs_reference"] = metricsJson(*c.vsReference);
            if (c.referenceVsGolden)
                j["reference_vs_golden"] = metricsJson(*c.referenceVsGolden);
            if (c.peerVsReference)
                j["peer_vs_reference"] = metricsJson(*c.peerVsReference);
            if (c.vsPeer)
                j["opencl_vs_peer"] = metricsJson(*c.vsPeer);
            cases.push_back(j);
            count += c.passed ? 0 : 1;
        }
        const nlohmann::json report = {
            {"keylight_selftest", 1},
            {"complete", failed >= 0},
            {"ok", failed == 0 && !cases_.empty()},
            {"quick", f_.quick},
            {"device", device_},
            {"reference_threads", threads_},
            {"goldens", f_.goldens},
            {"peer", f_.peer.empty() ? nlohmann::json(nullptr) : nlohmann::json(f_.peer)},
            {"cases_run", cases_.size()},
            {"failed", count},
            {"skipped", skipped_},
            {"elapsed_s", msSince(start_) / 1000.0},
            {"by_mode", byMode()},
            {"cases", cases}};
        std::ofstream out(out_ / "selftest.json", std::ios::trunc);
        out << report.dump(2) << "\n";
        if (!out)
            throw Error("could not write " + (out_ / "selftest.json").string());
    }

    void writeMarkdown(int failed) const {
        std::ostringstream md;
        md << "# keylight selftest: " << (failed == 0 ? "passed" : "FAILED") << "\n\n";
        md << "Device: " << device_["name"].get<std::string>() << " ["
           << device_["platform"].get<std::string>() << "], " << device_["type"].get<std::string>()
           << ", driver " << device_["driver_version"].get<std::string>() << ", "
           << device_["sampling"].get<std::string>()
           << " sampling. Reference renderer: " << threads_ << " threads on this machine. "
           << cases_.size() << " cases, " << failed << " failed" << (f_.quick ? " (quick)" : "")
           << ".\n\n";
        md << "PSNR and max abs of the OpenCL float image against the reference image rendered "
              "here; bound: the max abs allowed (goldens: their sidecar's tolerance, datasets: the "
              "image tests' 60 dB and 5e-4). ref/golden: the reference rendered here against the "
              "stored golden. "
           << (f_.peer.empty() ? "" : "peer: the other device's OpenCL image (" + f_.peer + "). ")
           << "NAME.diff.png shows |OpenCL - reference| with full colour at the bound.\n\n";
        md << "| case | mode | PSNR dB | max abs | bound | ref/golden dB |"
           << (f_.peer.empty() ? "" : " peer vs ref dB | vs peer dB |")
           << " OpenCL ms | reference ms | result |\n";
        md << "|---|---|---|---|---|---|" << (f_.peer.empty() ? "" : "---|---|")
           << "---|---|---|\n";
        for (const auto& c : cases_) {
            md << "| " << c.name << " | " << c.mode << " | " << psnrText(c.vsReference) << " | "
               << (c.vsReference ? fmt("%.2e", c.vsReference->maxAbs) : "-") << " | "
               << fmt("%.0e", c.tolerance.maxAbs) << " | " << psnrText(c.referenceVsGolden)
               << " | ";
            if (!f_.peer.empty())
                md << psnrText(c.peerVsReference) << " | " << psnrText(c.vsPeer) << " | ";
            md << fmt("%.0f", c.openclMs) << " | " << fmt("%.0f", c.referenceMs) << " | "
               << (c.passed ? "pass" : "**FAIL**") << " |\n";
        }
        for (const auto& s : skipped_)
            md << "\nSkipped " << s["dataset"].get<std::string>() << ": "
               << s["reason"].get<std::string>() << ".\n";
        for (const auto& c : cases_)
            if (!c.passed)
                md << "\n**" << c.name << "**: " << c.failures << "\n";
        md << "\nOpenCL ms of the golden cases is a whole `keylight render` process (device "
              "start, kernel builds, one frame); of the dataset cases one Renderer::render call "
              "(the first per dataset includes the shape and light volumes).\n";
        std::ofstream out(out_ / "selftest.md", std::ios::trunc);
        out << md.str();
        if (!out)
            throw Error("could not write " + (out_ / "selftest.md").string());
    }

    SelftestFlags f_;
    Clock::time_point start_;
    fs::path out_, log_, self_;
    int threads_ = 1;
    std::shared_ptr<ClContext> ctx_;
    nlohmann::json device_ = nlohmann::json::object();
    std::vector<CaseResult> cases_;
    nlohmann::json skipped_ = nlohmann::json::array();
};

void runSelftest(const SelftestFlags& f) {
    if (f.threads < 0 || f.threads > 4096)
        throw InputError("--threads " + std::to_string(f.threads) + ": expected 0..4096");
    if (!f.peer.empty() && !fs::is_directory(f.peer))
        throw InputError("--peer '" + f.peer +
                         "': folder not found (expected another selftest's "
                         "--out folder)");
    Selftest test(f);
    test.prepareOutput();
    test.openDevice();
    test.runGoldens();
    test.runDatasets();
    const int failed = test.report();
    std::printf("selftest: %zu cases, %d failed; report in %s/selftest.md and selftest.json\n",
                test.caseCount(), failed, test.out().c_str());
    if (failed > 0)
        throw Error("selftest: " + std::to_string(failed) + " of " +
                    std::to_string(test.caseCount()) + " cases failed (see " +
                    (test.out() / "selftest.md").string() + ")");
}

} // namespace

void addSelftestCommand(CLI::App& app) {
    auto f = std::make_shared<SelftestFlags>();
    auto* cmd = app.add_subcommand(
        "selftest", "Render the goldens' cases and small dataset cases on the OpenCL device and "
                    "compare them with the reference renderer run here (docs/gpu.md)");
    cmd->add_flag("--quick", f->quick, "The goldens and one small dataset (bucky) only");
    cmd->add_option("--out", f->out, "Report folder: selftest.json, selftest.md, images")
        ->capture_default_str();
    cmd->add_option("--goldens", f->goldens, "The golden images and their sidecars")
        ->capture_default_str();
    cmd->add_option("--datasets", f->datasets,
                    "Folder of the shared datasets (default $KEYLIGHT_DATASETS, else "
                    "../shared/datasets); missing ones are skipped, said so");
    cmd->add_option("--peer", f->peer,
                    "Another device's selftest --out folder: compare its OpenCL images too");
    cmd->add_option("--threads", f->threads, "Threads of the reference renderer (0: all)")
        ->capture_default_str();
    cmd->add_flag("-f,--force", f->force, "Write into a non-empty --out folder");
    f->deviceFlags.add(*cmd);
    cmd->callback([f] { runSelftest(*f); });
}

} // namespace keylight::cli
