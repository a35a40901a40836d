// Part 8: peers. keylight's GI+L+O frame rate against VTK rendering the same volume, transfer
// function, camera and size: (a) the fixed-point CPU ray caster (ParaView's "Ray Cast Only",
// Phong, no shadows) and (b) the GPU ray caster with volumetric shadows on whatever OpenGL there
// is (Mesa llvmpipe here). The peers run in scripts/bench_peers.py under pvbatch or a Python with
// VTK; this part exports the volume and the transfer function, runs the script and reads its JSON.
#include "bench/bench_support.h"
#include "common/error.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <sys/wait.h>
#include <unistd.h>

#ifndef KEYLIGHT_PEERS_SCRIPT
#define KEYLIGHT_PEERS_SCRIPT "scripts/bench_peers.py"
#endif

namespace keylight::bench {

namespace fs = std::filesystem;

namespace {

std::string quote(const std::string& s) {
    std::string out = "'";
    for (char c : s)
        out += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return out + "'";
}

/// Runs a shell command; its stdout, trimmed of trailing newlines. status gets the exit code.
std::string capture(const std::string& command, int* status = nullptr) {
    std::string out;
    FILE* pipe = popen(command.c_str(), "r");
    if (!pipe)
        throw Error("peers: could not run: " + command);
    char buf[4096];
    while (std::fgets(buf, sizeof buf, pipe))
        out += buf;
    const int rc = pclose(pipe);
    if (status)
        *status = WIFEXITED(rc) ? WEXITSTATUS(rc) : 128;
    while (!out.empty() && (out.back() == '\n' || out.back() == '\r'))
        out.pop_back();
    return out;
}

std::string readText(const fs::path& path) {
    std::ifstream in(path);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

std::string lastLines(const std::string& text, std::size_t n) {
    std::vector<std::string> lines;
    std::stringstream in(text);
    for (std::string line; std::getline(in, line);)
        lines.push_back(line);
    std::string out;
    for (std::size_t i = lines.size() > n ? lines.size() - n : 0; i < lines.size(); ++i)
        out += lines[i] + "\n";
    return out;
}

/// The last line of text that starts with '{' (the script's JSON; VTK may print before it).
std::string lastJsonLine(const std::string& text) {
    std::string found;
    std::stringstream in(text);
    for (std::string line; std::getline(in, line);)
        if (!line.empty() && line[0] == '{')
            found = line;
    return found;
}

/// One interpreter that runs the peer script.
struct Interpreter {
    std::string path;     ///< absolute
    std::string kind;     ///< "pvbatch" or "python3" (or the forced interpreter's file name)
    std::string env;      ///< environment prefix of its commands ("PYTHONPATH=... " or "")
    nlohmann::json probe; ///< the script's --probe answer
    std::string vtk() const { return probe.value("vtk_version", "?"); }
    bool shadows() const { return probe.value("volumetric_shadows", false); }
};

/// How the peers run: the interpreters and the display, or why they cannot.
struct Runners {
    std::vector<Interpreter> interpreters;
    std::string display; ///< command prefix: "xvfb-run -a " or "" (DISPLAY set)
    std::string script;
    std::vector<std::string> rejected; ///< interpreters that did not pass --probe, and why
    std::string skipped;               ///< non-empty: why the peers are not run
};

/// The script's --probe under one interpreter: its JSON, or why not (in why).
std::optional<nlohmann::json> probe(const std::string& env, const std::string& interpreter,
                                    const std::string& script, std::string* why) {
    int rc = 0;
    const std::string text =
        capture(env + quote(interpreter) + " " + quote(script) + " --probe 2>/dev/null", &rc);
    const std::string json = lastJsonLine(text);
    if (rc != 0 || json.empty()) {
        *why = format("%s: `bench_peers.py --probe` failed (exit %d)", interpreter.c_str(), rc);
        return std::nullopt;
    }
    try {
        return nlohmann::json::parse(json);
    } catch (const nlohmann::json::exception&) {
        *why = interpreter + ": `bench_peers.py --probe` printed no JSON";
        return std::nullopt;
    }
}

// pvbatch (ParaView's VTK, with volumetric shadows) and Debian's python3 if it has VTK: every
// one that works, since their VTKs differ (the CPU ray caster of each is timed). pvbatch can be
// there without its Python modules (python3-paraview conflicts with python3-vtk9, which setup.sh
// installs); it then loads Debian's VTK modules and crashes, so each must pass --probe.
Runners findRunners() {
    Runners r;
    const char* scriptEnv = std::getenv("KEYLIGHT_PEERS_SCRIPT");
    r.script = scriptEnv && *scriptEnv ? scriptEnv : KEYLIGHT_PEERS_SCRIPT;
    if (!fs::exists(r.script)) {
        r.skipped = "the peer script " + r.script + " is not there (KEYLIGHT_PEERS_SCRIPT)";
        return r;
    }
    std::vector<std::pair<std::string, std::string>> candidates; // path, kind
    // ParaView's Python modules unpacked beside Debian's VTK (docs/benchmarks.md "peers"): on
    // PYTHONPATH for pvbatch only, so python3 keeps Debian's VTK.
    const char* pvPath = std::getenv("KEYLIGHT_PEERS_PARAVIEW_PYTHONPATH");
    const std::string pvEnv =
        pvPath && *pvPath ? "env PYTHONPATH=" + quote(pvPath) + "${PYTHONPATH:+:$PYTHONPATH} " : "";
    const char* forced = std::getenv("KEYLIGHT_PEERS_INTERPRETER");
    if (forced && std::string(forced) == "none") {
        r.skipped = "KEYLIGHT_PEERS_INTERPRETER=none";
        return r;
    }
    if (forced && *forced) {
        candidates.push_back({forced, fs::path(forced).filename().string()});
    } else {
        if (std::string pv = capture("command -v pvbatch 2>/dev/null"); !pv.empty())
            candidates.push_back({pv, "pvbatch"});
        // Debian's python3 (the first python3 on PATH may be another one).
        if (std::string py = capture("PATH=$(getconf PATH) command -v python3 2>/dev/null");
            !py.empty())
            candidates.push_back({py, "python3"});
    }
    for (const auto& [path, kind] : candidates) {
        std::string why;
        const std::string env = kind == "pvbatch" ? pvEnv : "";
        auto answer = probe(env, path, r.script, &why);
        if (!answer) {
            r.rejected.push_back(why);
            continue;
        }
        Interpreter in{path, kind, env, *answer};
        // python3 finds ParaView's VTK too when PYTHONPATH points at it: one run per VTK.
        bool same = false;
        for (const Interpreter& other : r.interpreters)
            same = same || other.vtk() == in.vtk();
        if (same)
            r.rejected.push_back(path + ": the same VTK " + in.vtk() + " as an interpreter before");
        else
            r.interpreters.push_back(in);
    }
    if (r.interpreters.empty()) {
        r.skipped = "no interpreter with VTK: neither pvbatch (Debian paraview + python3-paraview) "
                    "nor a python3 with VTK (Debian python3-vtk9) ran the peer script";
        for (const auto& why : r.rejected)
            r.skipped += "; " + why;
        return r;
    }
    if (!capture("command -v xvfb-run 2>/dev/null").empty())
        // -a searches up from -n; starting at a number of this process's own makes a clash with
        // another xvfb-run at the same moment (which can take our X server away) unlikely.
        // -noreset: the script opens one render window per peer, and Xvfb by default resets
        // when its last client leaves; the likely cause of a second window's "bad X server
        // connection" in bench_smoke under ctest with no other X user running (not reproduced
        // in 90 open-close cycles alone). The screen is xvfb-run's default.
        r.display = format("xvfb-run -a -n %d -s '-screen 0 1280x1024x24 -noreset' ",
                           100 + int(getpid() % 800));
    else if (!std::getenv("DISPLAY"))
        r.skipped = "no X display for VTK's render window: xvfb-run not found and DISPLAY unset";
    return r;
}

/// Foreground (any channel more than 3/255 from the background) overlap of two images: how well
/// the views match. -1 when the sizes differ.
double silhouetteIoU(const Image& a, const Image& b, glm::dvec3 background) {
    if (a.width != b.width || a.height != b.height)
        return -1;
    auto fg = [&](const Image& im, int x, int y) {
        const float* p = im.pixel(x, y);
        for (int c = 0; c < 3; ++c)
            if (std::abs(std::clamp(double(p[c]), 0.0, 1.0) - background[c]) > 3.0 / 255.0)
                return true;
        return false;
    };
    long both = 0, either = 0;
    for (int y = 0; y < a.height; ++y)
        for (int x = 0; x < a.width; ++x) {
            const bool fa = fg(a, x, y), fb = fg(b, x, y);
            both += fa && fb;
            either += fa || fb;
        }
    return either ? double(both) / double(either) : 1.0;
}

void removeIfThere(const fs::path& p) {
    std::error_code ec;
    fs::remove(p, ec);
}

std::string runLabel(const nlohmann::json& run) {
    const std::string peer = run["peer"].get<std::string>();
    return format("VTK %s %s (%s)", run.value("vtk_version", "?").c_str(),
                  peer == "cpu"           ? "CPU ray cast, all cores"
                  : peer == "cpu_1thread" ? "CPU ray cast, 1 thread"
                                          : "GPU + volumetric shadows",
                  run.value("interpreter_kind", "?").c_str());
}

} // namespace

nlohmann::json runPeers(Bench& bench) {
    nlohmann::json out;
    const Runners runners = findRunners();
    std::printf("\n== Peers: keylight GI+L+O against VTK on the same volume, transfer function, "
                "camera and image size\n");
    out["interpreters_rejected"] = runners.rejected;
    if (!runners.skipped.empty()) {
        std::printf("   skipped: %s\n", runners.skipped.c_str());
        bench.progress("peers skipped: " + runners.skipped);
        out["status"] = "skipped";
        out["reason"] = runners.skipped;
        bench.writeJson("peers.json", out);
        return out;
    }

    const int size = bench.smoke() ? 32 : bench.quick() ? 256 : 512;
    std::vector<BenchVolume> volumes;
    if (bench.smoke()) {
        volumes.push_back(syntheticBlobs(32));
    } else {
        if (auto b = bench.dataset("bonsai_zfp8", "Bonsai", "bonsai"))
            volumes.push_back(std::move(*b));
        if (!bench.quick())
            if (auto b = bench.dataset("boston_teapot", "Teapot", "teapot"))
                volumes.push_back(std::move(*b));
    }
    const int timeoutS = bench.smoke() ? 120 : bench.quick() ? 600 : 1200;

    // The runs: every interpreter's CPU ray caster, and the shadows on each interpreter whose
    // VTK has them (said unsupported once when none has). Smoke runs both peers in one start per
    // interpreter; otherwise one start per peer, so a peer that runs past its timeout costs only
    // its own result.
    struct Job {
        const Interpreter* interp;
        std::vector<std::string> peers;
    };
    std::vector<Job> jobs;
    bool anyShadows = false;
    for (const Interpreter& in : runners.interpreters) {
        anyShadows = anyShadows || in.shadows();
        if (bench.smoke()) {
            jobs.push_back({&in, {"cpu", "cpu_1thread", "gpu_shadows"}});
        } else {
            jobs.push_back({&in, {"cpu"}});
            jobs.push_back({&in, {"cpu_1thread"}}); // pvbatch's setting, reported beside
            if (in.shadows())
                jobs.push_back({&in, {"gpu_shadows"}});
        }
    }
    if (!anyShadows && !bench.smoke()) // the script says why in its own words
        jobs.push_back({&runners.interpreters.front(), {"gpu_shadows"}});

    out["status"] = "measured";
    nlohmann::json interps = nlohmann::json::array();
    for (const Interpreter& in : runners.interpreters)
        interps.push_back({{"path", in.path}, {"kind", in.kind}, {"probe", in.probe}});
    out["interpreters"] = interps;
    out["display"] = runners.display.empty() ? "DISPLAY" : "xvfb-run -a";
    out["image"] = format("%dx%d", size, size);
    out["timeout_s"] = timeoutS;
    nlohmann::json volumeResults = nlohmann::json::array();
    std::vector<std::vector<std::string>> rows;
    std::string glRenderer;

    for (const BenchVolume& bv : volumes) {
        // keylight: the Table 1 orbit (azimuth 30 + 15 deg per frame), GI+L+O, after a first
        // frame that builds the shape and light volumes; the peers get the same azimuths.
        std::vector<double> azimuths;
        for (int i = 0; i < bench.warmups() + bench.reps(); ++i)
            azimuths.push_back(30.0 + 15.0 * i);
        Renderer renderer(bench.sharedCtx(), bv.volume, bv.tf);
        RenderParams p = benchParams(Mode::GI_L_O, size);
        bench.progress(bv.key + " keylight GI+L+O: first frame (shape, light volume)");
        timeFrame(renderer, p);
        // The orbit runs before and again after the peers: on a loaded machine the load moves
        // while the peers run, and the ratio uses the median of both.
        auto orbit = [&](const char* when, Image* keep) {
            std::vector<double> wall;
            for (std::size_t i = 0; i < azimuths.size(); ++i) {
                const bool warm = int(i) < bench.warmups();
                bench.progress(format("%s keylight GI+L+O %s: frame %zu/%zu%s", bv.key.c_str(),
                                      when, i + 1, azimuths.size(), warm ? " (warm-up)" : ""));
                p.camera.azimuthDeg = azimuths[i];
                Image image;
                const FrameTime ft = timeFrame(renderer, p, &image);
                if (warm)
                    continue;
                if (keep && int(i) == bench.warmups())
                    *keep = std::move(image);
                wall.push_back(ft.wallMs);
            }
            return wall;
        };
        Image keylightImage;
        const std::vector<double> before = orbit("before the peers", &keylightImage);
        const fs::path keylightPng = bench.path("peers_" + bv.key + "_keylight.png");
        writeImage(keylightPng, keylightImage);

        // The inputs of the peer script: the normalized volume as float32 and the preset.
        const fs::path raw = bench.path("peers_" + bv.key + ".f32");
        struct RemoveOnExit {
            fs::path path;
            ~RemoveOnExit() { removeIfThere(path); }
        } removeRaw{raw}; // a copy of the volume, also when a peer fails
        const fs::path tfFile = bench.path("peers_" + bv.key + "_tf.json");
        {
            std::ofstream f(raw, std::ios::binary);
            f.write(reinterpret_cast<const char*>(bv.volume.f.data()),
                    std::streamsize(bv.volume.f.size() * sizeof(float)));
            if (!f)
                throw Error("could not write " + raw.string());
        }
        removeIfThere(tfFile); // the bench's own file from an earlier run
        writeParaViewTransferFunction(tfFile, bv.tf);

        const glm::dvec3 s = bv.volume.spacing;
        const glm::ivec3 d = bv.volume.dims;
        std::string args = format(
            " --volume %s --dims %d %d %d --spacing %.17g %.17g %.17g --tf %s --size %d %d"
            " --warmups %d --elevation %.17g --distance %.17g --fov %.17g --up %s --step %.17g"
            " --unit-distance %.17g --key-light %.17g %.17g %.17g --fill %.17g %.17g %.17g %.17g"
            " --background %.17g %.17g %.17g --anisotropy %.17g --azimuths",
            quote(raw.string()).c_str(), d.x, d.y, d.z, s.x, s.y, s.z,
            quote(tfFile.string()).c_str(), p.width, p.height, bench.warmups(),
            p.camera.elevationDeg, p.camera.distance, p.camera.fovDeg, upAxisName(p.camera.up),
            p.stepScale * bv.volume.referenceStep(), bv.volume.referenceStep(),
            p.keyLight.direction.x, p.keyLight.direction.y, p.keyLight.direction.z, p.fill.ka,
            p.fill.kd, p.fill.ks, p.fill.shininess, p.background.x, p.background.y, p.background.z,
            p.phaseG);
        for (double az : azimuths)
            args += format(" %g", az);

        nlohmann::json runs = nlohmann::json::array();
        for (const Job& job : jobs) {
            const Interpreter& in = *job.interp;
            std::string group;
            for (const auto& m : job.peers) {
                group += (group.empty() ? "" : ",") + m;
                removeIfThere(bench.path("peers_" + bv.key + "_" + in.kind + "_" + m + ".png"));
            }
            const std::string stem = "peers_" + bv.key + "_" + in.kind + "_" +
                                     (job.peers.size() > 1 ? "all" : job.peers[0]);
            const fs::path stdoutFile = bench.path(stem + ".out"), log = bench.path(stem + ".log");
            const std::string command =
                "LIBGL_ALWAYS_SOFTWARE=1 " + runners.display + "timeout --kill-after=10 " +
                std::to_string(timeoutS) + " " + in.env + quote(in.path) + " " +
                quote(runners.script) + args + " --image-prefix " +
                quote(bench.path("peers_" + bv.key + "_" + in.kind + "_").string()) + " --peers " +
                group + " >" + quote(stdoutFile.string()) + " 2>" + quote(log.string());
            bench.progress(format("%s: %s (VTK %s) peer %s (log %s)", bv.key.c_str(),
                                  in.kind.c_str(), in.vtk().c_str(), group.c_str(),
                                  log.string().c_str()));
            int rc = std::system(command.c_str());
            if (rc != 0 && readText(log).find("bad X server connection") != std::string::npos) {
                // The X server went away under VTK (see the xvfb-run flags above): once more,
                // with a fresh server; a second failure is reported as any other.
                bench.progress(format("%s: the X server went away under VTK; running %s again",
                                      bv.key.c_str(), group.c_str()));
                rc = std::system(command.c_str());
            }
            const int status = WIFEXITED(rc) ? WEXITSTATUS(rc) : 128;
            const std::string text = readText(stdoutFile);
            removeIfThere(stdoutFile);
            auto base = [&](const std::string& m) {
                return nlohmann::json{{"peer", m},
                                      {"interpreter", in.path},
                                      {"interpreter_kind", in.kind},
                                      {"vtk_version", in.vtk()},
                                      {"log", log.string()}};
            };
            if (status == 124 || status == 137) {
                for (const auto& m : job.peers) {
                    nlohmann::json e = base(m);
                    e["status"] = "timed out";
                    e["reason"] = format("no result within %d s", timeoutS);
                    runs.push_back(e);
                }
                continue;
            }
            if (status != 0)
                throw Error(format("peers: %s %s failed (exit %d) on %s; its log %s ends:\n",
                                   in.path.c_str(), runners.script.c_str(), status, bv.key.c_str(),
                                   log.string().c_str()) +
                            lastLines(readText(log), 12));
            nlohmann::json result;
            try {
                result = nlohmann::json::parse(lastJsonLine(text));
            } catch (const nlohmann::json::exception& e) {
                throw Error("peers: " + runners.script + " printed no JSON object on " + bv.key +
                            " (" + e.what() + "); log " + log.string());
            }
            for (const auto& m : job.peers) {
                if (!result["peers"].contains(m))
                    throw Error("peers: " + runners.script + " reported nothing for peer " + m);
                nlohmann::json e = base(m);
                e.update(result["peers"][m]);
                if (!e.value("supported", false)) {
                    e["status"] = "unsupported";
                    runs.push_back(e);
                    continue;
                }
                e["status"] = "measured";
                if (e.contains("gl_renderer"))
                    glRenderer = e["gl_renderer"].get<std::string>();
                const Image peerImage = readImage(e["image"].get<std::string>());
                const double iou = silhouetteIoU(keylightImage, peerImage, p.background);
                e["silhouette_iou_vs_keylight"] = iou;
                if (!(iou >= 0.5))
                    throw Error(format("peers: %s's image %s and keylight's %s do not show the "
                                       "same view (silhouette overlap %.2f < 0.5)",
                                       runLabel(e).c_str(), e["image"].get<std::string>().c_str(),
                                       keylightPng.string().c_str(), iou));
                runs.push_back(e);
            }
        }

        const std::vector<double> after = orbit("after the peers", nullptr);
        std::vector<double> wall = before;
        wall.insert(wall.end(), after.begin(), after.end());
        const double keylightMs = median(wall), keylightFps = 1000.0 / keylightMs;
        for (auto& r : runs)
            if (r["status"] == "measured")
                r["keylight_fps_ratio"] = keylightFps / r["fps"].get<double>();

        // The ratios the issue asks for: against the fastest VTK CPU ray caster measured, and
        // against the shadows.
        auto best = [&](const char* peer) -> const nlohmann::json* {
            const nlohmann::json* b = nullptr;
            for (const auto& r : runs)
                if (r["peer"] == peer && r["status"] == "measured" &&
                    (!b || r["fps"].get<double>() > (*b)["fps"].get<double>()))
                    b = &r;
            return b;
        };
        nlohmann::json summary;
        for (const char* peer : {"cpu", "cpu_1thread", "gpu_shadows"})
            if (const auto* b = best(peer))
                summary[std::string("keylight_over_") + peer] = {
                    {"ratio", (*b)["keylight_fps_ratio"]}, {"against", runLabel(*b)}};
        volumeResults.push_back({{"volume", bv.key},
                                 {"label", bv.label},
                                 {"dims", format("%dx%dx%d", d.x, d.y, d.z)},
                                 {"note", bv.note},
                                 {"azimuths_deg", azimuths},
                                 {"warmups", bench.warmups()},
                                 {"transfer_function", tfFile.string()},
                                 {"keylight",
                                  {{"mode", "GI+L+O"},
                                   {"frames_ms_before_peers", before},
                                   {"frames_ms_after_peers", after},
                                   {"median_ms", keylightMs},
                                   {"fps", keylightFps},
                                   {"fps_before_peers", 1000.0 / median(before)},
                                   {"fps_after_peers", 1000.0 / median(after)},
                                   {"image", keylightPng.string()}}},
                                 {"runs", runs},
                                 {"summary", summary}});
        rows.push_back({bv.key, "keylight GI+L+O", "", "", "measured", format("%.4g", keylightFps),
                        format("%.4g", keylightMs), "", "", keylightPng.string()});
        for (const auto& r : runs) {
            const bool ok = r["status"] == "measured";
            rows.push_back({bv.key, std::string("vtk ") + r["peer"].get<std::string>(),
                            r["interpreter_kind"].get<std::string>(),
                            r["vtk_version"].get<std::string>(), r["status"].get<std::string>(),
                            ok ? format("%.4g", r["fps"].get<double>()) : "",
                            ok ? format("%.4g", r["median_ms"].get<double>()) : "",
                            ok ? format("%.4g", r["keylight_fps_ratio"].get<double>()) : "",
                            ok ? format("%.3f", r["silhouette_iou_vs_keylight"].get<double>()) : "",
                            ok ? r["image"].get<std::string>() : ""});
        }
    }
    out["gl_renderer"] = glRenderer;
    out["volumes"] = volumeResults;
    bench.writeJson("peers.json", out);
    bench.writeCsv("peers.csv",
                   {"volume", "renderer", "interpreter", "vtk_version", "status", "fps",
                    "median_ms", "keylight_fps_ratio", "silhouette_iou_vs_keylight", "image"},
                   rows);

    std::printf("   %dx%d, perspective, distance 3.5 radii, elevation 20 deg, azimuth orbit 15 deg "
                "per frame; fps = 1000 / median wall time of %d frames after %d warm-up "
                "(render + read-back); keylight: of its frames before and after the peers\n",
                size, size, bench.reps(), bench.warmups());
    std::printf("   OpenGL: %s (LIBGL_ALWAYS_SOFTWARE=1%s)\n",
                glRenderer.empty() ? "?" : glRenderer.c_str(),
                runners.display.empty() ? "" : ", xvfb-run -a");
    for (const Interpreter& in : runners.interpreters)
        std::printf("   %s %s: VTK %s; CPU ray cast (Phong, no shadows): yes; GPU ray cast with "
                    "volumetric shadows: %s\n",
                    in.kind.c_str(), in.path.c_str(), in.vtk().c_str(),
                    in.shadows() ? "yes" : "no (needs VTK >= 9.2, e.g. ParaView 5.11's pvbatch)");
    for (const auto& why : runners.rejected)
        std::printf("   not used: %s\n", why.c_str());
    std::printf("%-12s %-52s %9s %14s %6s\n", "Volume", "Renderer", "fps", "keylight/peer", "IoU");
    for (const auto& v : volumeResults) {
        const std::string label = v["label"].get<std::string>();
        std::printf("%-12s %-52s %9.3g  (before the peers %.3g, after %.3g)\n", label.c_str(),
                    "keylight GI+L+O", v["keylight"]["fps"].get<double>(),
                    v["keylight"]["fps_before_peers"].get<double>(),
                    v["keylight"]["fps_after_peers"].get<double>());
        for (const auto& r : v["runs"]) {
            if (r["status"] == "measured")
                std::printf("%-12s %-52s %9.3g %13.3gx %6.3f\n", label.c_str(), runLabel(r).c_str(),
                            r["fps"].get<double>(), r["keylight_fps_ratio"].get<double>(),
                            r["silhouette_iou_vs_keylight"].get<double>());
            else
                std::printf("%-12s %-52s %9s  %s\n", label.c_str(), runLabel(r).c_str(),
                            r["status"].get<std::string>().c_str(), r.value("reason", "").c_str());
        }
    }
    for (const auto& v : volumeResults) {
        const auto& sm = v["summary"];
        std::printf(
            "   %s: keylight GI+L+O = %s the fastest VTK CPU ray cast%s (the target's figure)%s, "
            "%s VTK with volumetric shadows%s\n",
            v["label"].get<std::string>().c_str(),
            sm.contains("keylight_over_cpu")
                ? format("%.3gx", sm["keylight_over_cpu"]["ratio"].get<double>()).c_str()
                : "-",
            sm.contains("keylight_over_cpu")
                ? (" (" + sm["keylight_over_cpu"]["against"].get<std::string>() + ")").c_str()
                : "",
            sm.contains("keylight_over_cpu_1thread")
                ? format("; %.3gx VTK's CPU ray cast on 1 thread (pvbatch's setting)",
                         sm["keylight_over_cpu_1thread"]["ratio"].get<double>())
                      .c_str()
                : "",
            sm.contains("keylight_over_gpu_shadows")
                ? format("%.3gx", sm["keylight_over_gpu_shadows"]["ratio"].get<double>()).c_str()
                : "-",
            sm.contains("keylight_over_gpu_shadows") ? "" : " (not measured)");
    }
    std::printf("   keylight/peer = keylight fps / peer fps, same run; IoU = overlap of the "
                "non-background pixels of the peer's image and keylight's (peers_<volume>_*.png); "
                "settings of each peer in peers.json\n");
    return out;
}

} // namespace keylight::bench
