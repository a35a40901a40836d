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

#ifndef KEYLIGHT_PEERS_SCRIPT
#define KEYLIGHT_PEERS_SCRIPT "scripts/bench_peers.py"
#endif

namespace keylight::bench {

namespace fs = std::filesystem;

namespace {

const char* const kPeers[] = {"cpu", "gpu_shadows"};
const char* peerLabel(const std::string& peer) {
    return peer == "cpu" ? "VTK CPU ray cast (Phong, no shadows)"
                         : "VTK GPU ray cast, volumetric shadows";
}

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

/// How the peers run: the interpreter and the display, or why they cannot.
struct Runner {
    std::string interpreter; ///< absolute path
    std::string kind;        ///< "pvbatch" or "python3" (or the forced interpreter's file name)
    std::string display;     ///< command prefix: "xvfb-run -a " or "" (DISPLAY set)
    std::string script;
    nlohmann::json probe;              ///< the script's --probe answer
    std::vector<std::string> rejected; ///< interpreters tried first, and why not
    std::string skipped;               ///< non-empty: why the peers are not run
};

/// The script's --probe under one interpreter: its JSON, or why not (in why).
std::optional<nlohmann::json> probe(const std::string& interpreter, const std::string& script,
                                    std::string* why) {
    int rc = 0;
    const std::string text =
        capture(quote(interpreter) + " " + quote(script) + " --probe 2>/dev/null", &rc);
    const auto brace = text.rfind('{');
    if (rc != 0 || brace == std::string::npos) {
        *why = format("%s: `bench_peers.py --probe` failed (exit %d)", interpreter.c_str(), rc);
        return std::nullopt;
    }
    try {
        return nlohmann::json::parse(text.substr(brace));
    } catch (const nlohmann::json::exception&) {
        *why = interpreter + ": `bench_peers.py --probe` printed no JSON";
        return std::nullopt;
    }
}

// pvbatch (ParaView's VTK, with volumetric shadows) first, else Debian's python3 if it has VTK.
// pvbatch can be there without its Python modules (python3-paraview conflicts with python3-vtk9,
// which setup.sh installs); it then loads Debian's VTK modules and crashes, so each candidate
// must pass the script's --probe.
Runner findRunner() {
    Runner r;
    const char* scriptEnv = std::getenv("KEYLIGHT_PEERS_SCRIPT");
    r.script = scriptEnv && *scriptEnv ? scriptEnv : KEYLIGHT_PEERS_SCRIPT;
    if (!fs::exists(r.script)) {
        r.skipped = "the peer script " + r.script + " is not there (KEYLIGHT_PEERS_SCRIPT)";
        return r;
    }
    std::vector<std::pair<std::string, std::string>> candidates; // path, kind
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
        if (auto answer = probe(path, r.script, &why)) {
            r.interpreter = path;
            r.kind = kind;
            r.probe = *answer;
            break;
        }
        r.rejected.push_back(why);
    }
    if (r.interpreter.empty()) {
        r.skipped = "no interpreter with VTK: neither pvbatch (Debian paraview + python3-paraview) "
                    "nor a python3 with VTK (Debian python3-vtk9) ran the peer script";
        for (const auto& why : r.rejected)
            r.skipped += "; " + why;
        return r;
    }
    if (!capture("command -v xvfb-run 2>/dev/null").empty())
        r.display = "xvfb-run -a ";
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

} // namespace

nlohmann::json runPeers(Bench& bench) {
    nlohmann::json out;
    const Runner runner = findRunner();
    std::printf("\n== Peers: keylight GI+L+O against VTK on the same volume, transfer function, "
                "camera and image size\n");
    if (!runner.skipped.empty()) {
        std::printf("   skipped: %s\n", runner.skipped.c_str());
        bench.progress("peers skipped: " + runner.skipped);
        out["status"] = "skipped";
        out["reason"] = runner.skipped;
        out["interpreters_rejected"] = runner.rejected;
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
    // Smoke runs both peers in one interpreter start; otherwise one start per peer, so a peer
    // that runs past its timeout costs only its own result.
    std::vector<std::string> groups;
    if (bench.smoke())
        groups = {"cpu,gpu_shadows"};
    else
        groups = {kPeers[0], kPeers[1]};

    out["status"] = "measured";
    out["interpreter"] = runner.interpreter;
    out["interpreters_rejected"] = runner.rejected;
    out["probe"] = runner.probe;
    out["interpreter_kind"] = runner.kind;
    out["display"] = runner.display.empty() ? "DISPLAY" : "xvfb-run -a";
    out["image"] = format("%dx%d", size, size);
    out["timeout_s"] = timeoutS;
    nlohmann::json volumeResults = nlohmann::json::array();
    std::vector<std::vector<std::string>> rows;
    struct Line {
        std::string label;
        double keylightFps;
        nlohmann::json peers;
    };
    std::vector<Line> lines;
    std::string vtkVersion, glRenderer;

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
        std::vector<double> wall;
        Image keylightImage;
        for (std::size_t i = 0; i < azimuths.size(); ++i) {
            const bool warm = int(i) < bench.warmups();
            bench.progress(format("%s keylight GI+L+O: frame %zu/%zu%s", bv.key.c_str(), i + 1,
                                  azimuths.size(), warm ? " (warm-up)" : ""));
            p.camera.azimuthDeg = azimuths[i];
            Image image;
            const FrameTime ft = timeFrame(renderer, p, &image);
            if (warm)
                continue;
            if (int(i) == bench.warmups())
                keylightImage = std::move(image);
            wall.push_back(ft.wallMs);
        }
        const double keylightMs = median(wall);
        const fs::path keylightPng = bench.path("peers_" + bv.key + "_keylight.png");
        writeImage(keylightPng, keylightImage);

        // The inputs of the peer script: the normalized volume as float32 and the preset.
        const fs::path raw = bench.path("peers_" + bv.key + ".f32");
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
            " --background %.17g %.17g %.17g --anisotropy %.17g --image-prefix %s --azimuths",
            quote(raw.string()).c_str(), d.x, d.y, d.z, s.x, s.y, s.z,
            quote(tfFile.string()).c_str(), p.width, p.height, bench.warmups(),
            p.camera.elevationDeg, p.camera.distance, p.camera.fovDeg, upAxisName(p.camera.up),
            p.stepScale * bv.volume.referenceStep(), bv.volume.referenceStep(),
            p.keyLight.direction.x, p.keyLight.direction.y, p.keyLight.direction.z, p.fill.ka,
            p.fill.kd, p.fill.ks, p.fill.shininess, p.background.x, p.background.y, p.background.z,
            p.phaseG, quote(bench.path("peers_" + bv.key + "_vtk_").string()).c_str());
        for (double az : azimuths)
            args += format(" %g", az);

        nlohmann::json peers;
        for (const std::string& group : groups) {
            std::stringstream names(group);
            std::vector<std::string> members;
            for (std::string n; std::getline(names, n, ',');) {
                members.push_back(n);
                removeIfThere(bench.path("peers_" + bv.key + "_vtk_" + n + ".png"));
            }
            const fs::path stdoutFile = bench.path("peers_" + bv.key + "_" + members[0] + ".out");
            const fs::path log = bench.path("peers_" + bv.key + "_" +
                                            (members.size() > 1 ? "all" : members[0]) + ".log");
            const std::string command = "LIBGL_ALWAYS_SOFTWARE=1 " + runner.display +
                                        "timeout --kill-after=10 " + std::to_string(timeoutS) +
                                        " " + quote(runner.interpreter) + " " +
                                        quote(runner.script) + args + " --peers " + group + " >" +
                                        quote(stdoutFile.string()) + " 2>" + quote(log.string());
            bench.progress(format("%s: %s peer %s (log %s)", bv.key.c_str(), runner.kind.c_str(),
                                  group.c_str(), log.string().c_str()));
            const int rc = std::system(command.c_str());
            const int status = WIFEXITED(rc) ? WEXITSTATUS(rc) : 128;
            const std::string text = readText(stdoutFile);
            removeIfThere(stdoutFile);
            if (status == 124 || status == 137) {
                for (const auto& m : members)
                    peers[m] = {{"status", "timed out"},
                                {"reason", format("no result within %d s", timeoutS)}};
                continue;
            }
            if (status != 0)
                throw Error(format("peers: %s %s failed (exit %d) on %s; its log %s ends:\n",
                                   runner.kind.c_str(), runner.script.c_str(), status,
                                   bv.key.c_str(), log.string().c_str()) +
                            lastLines(readText(log), 12));
            const auto brace = text.rfind("\n{");
            const std::string json = brace == std::string::npos ? text : text.substr(brace + 1);
            nlohmann::json result;
            try {
                result = nlohmann::json::parse(json);
            } catch (const nlohmann::json::exception& e) {
                throw Error("peers: " + runner.script + " printed no JSON object on " + bv.key +
                            " (" + e.what() + "); log " + log.string());
            }
            vtkVersion = result.value("vtk_version", "");
            for (const auto& m : members) {
                if (!result["peers"].contains(m))
                    throw Error("peers: " + runner.script + " reported nothing for peer " + m);
                nlohmann::json e = result["peers"][m];
                if (!e.value("supported", false)) {
                    e["status"] = "unsupported";
                    peers[m] = e;
                    continue;
                }
                e["status"] = "measured";
                e["keylight_fps_ratio"] = (1000.0 / keylightMs) / e["fps"].get<double>();
                if (e.contains("gl_renderer"))
                    glRenderer = e["gl_renderer"].get<std::string>();
                const Image peerImage = readImage(e["image"].get<std::string>());
                const double iou = silhouetteIoU(keylightImage, peerImage, p.background);
                e["silhouette_iou_vs_keylight"] = iou;
                if (!(iou >= 0.5))
                    throw Error(format("peers: %s's image %s and keylight's %s do not show the "
                                       "same view (silhouette overlap %.2f < 0.5)",
                                       m.c_str(), e["image"].get<std::string>().c_str(),
                                       keylightPng.string().c_str(), iou));
                peers[m] = e;
            }
        }
        removeIfThere(raw);

        nlohmann::json v = {{"volume", bv.key},
                            {"label", bv.label},
                            {"dims", format("%dx%dx%d", d.x, d.y, d.z)},
                            {"note", bv.note},
                            {"azimuths_deg", azimuths},
                            {"warmups", bench.warmups()},
                            {"transfer_function", tfFile.string()},
                            {"keylight",
                             {{"mode", "GI+L+O"},
                              {"frames_ms", wall},
                              {"median_ms", keylightMs},
                              {"fps", 1000.0 / keylightMs},
                              {"image", keylightPng.string()}}},
                            {"peers", peers}};
        volumeResults.push_back(v);
        rows.push_back({bv.key, "keylight GI+L+O", format("%.4g", 1000.0 / keylightMs),
                        format("%.4g", keylightMs), "", "", keylightPng.string()});
        for (const char* m : kPeers) {
            if (!peers.contains(m))
                continue;
            const auto& e = peers[m];
            const bool ok = e["status"] == "measured";
            rows.push_back(
                {bv.key, std::string("vtk ") + m,
                 ok ? format("%.4g", e["fps"].get<double>()) : e["status"].get<std::string>(),
                 ok ? format("%.4g", e["median_ms"].get<double>()) : "",
                 ok ? format("%.4g", e["keylight_fps_ratio"].get<double>()) : "",
                 ok ? format("%.3f", e["silhouette_iou_vs_keylight"].get<double>()) : "",
                 ok ? e["image"].get<std::string>() : ""});
        }
        lines.push_back({bv.label, 1000.0 / keylightMs, peers});
    }
    out["vtk_version"] = vtkVersion;
    out["gl_renderer"] = glRenderer;
    out["volumes"] = volumeResults;
    bench.writeJson("peers.json", out);
    bench.writeCsv("peers.csv",
                   {"volume", "renderer", "fps", "median_ms", "keylight_fps_ratio",
                    "silhouette_iou_vs_keylight", "image"},
                   rows);

    std::printf("   %dx%d, perspective, distance 3.5 radii, elevation 20 deg, azimuth orbit 15 deg "
                "per frame; fps = 1000 / median wall time of %d frames after %d warm-up "
                "(render + read-back)\n",
                size, size, bench.reps(), bench.warmups());
    std::printf("   peers: %s %s, VTK %s, OpenGL %s (LIBGL_ALWAYS_SOFTWARE=1%s)\n",
                runner.kind.c_str(), runner.interpreter.c_str(), vtkVersion.c_str(),
                glRenderer.empty() ? "?" : glRenderer.c_str(),
                runner.display.empty() ? "" : ", xvfb-run -a");
    for (const auto& why : runner.rejected)
        std::printf("   not used: %s\n", why.c_str());
    for (const char* m : kPeers) {
        std::string support = "not run";
        for (const Line& l : lines)
            if (l.peers.contains(m)) {
                const auto& e = l.peers[m];
                support = e["status"] == "unsupported" ? "no: " + e.value("reason", "")
                          : e["status"] == "measured"  ? "yes: " + e.value("settings", "")
                                                       : e["status"].get<std::string>();
                break;
            }
        std::printf("   %s: %s\n", peerLabel(m), support.c_str());
    }
    std::printf("%-12s %13s %14s %9s %6s %14s %9s %6s\n", "Volume", "keylight fps", "VTK CPU fps",
                "ratio", "IoU", "VTK shadow fps", "ratio", "IoU");
    for (const Line& l : lines) {
        std::printf("%-12s %13.3g", l.label.c_str(), l.keylightFps);
        for (const char* m : kPeers) {
            if (l.peers.contains(m) && l.peers[m]["status"] == "measured") {
                const auto& e = l.peers[m];
                std::printf(" %14.3g %8.3gx %6.3f", e["fps"].get<double>(),
                            e["keylight_fps_ratio"].get<double>(),
                            e["silhouette_iou_vs_keylight"].get<double>());
            } else {
                std::printf(" %14s %9s %6s",
                            l.peers.contains(m) ? l.peers[m]["status"].get<std::string>().c_str()
                                                : "-",
                            "", "");
            }
        }
        std::printf("\n");
    }
    std::printf("   ratio = keylight fps / peer fps, same run; IoU = overlap of the non-background "
                "pixels of the peer's image and keylight's (images peers_<volume>_*.png)\n");
    return out;
}

} // namespace keylight::bench
