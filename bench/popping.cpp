// Part 6: light popping where the sweep axis switches (issue 6), with and without axis blending
// (docs/model.md "Axis blending"), and what blending costs.
//   Path: omega(theta) = (cos theta, -0.3, sin theta), theta in 0.5 degree steps across the x/z
//   switch at 45 degrees. For each step, the change of the light volume |L(theta + 0.5) - L(theta)|
//   over all cells and channels (RMS and max) and the sweep's kernel time.
//   "Away" is more than 10 degrees from the switch.
//   Sphere: the share of directions (uniform on the sphere) that need 1, 2 or 3 sweeps.
#include "bench/bench_support.h"
#include "host/light_volume.h"

#include <cmath>
#include <cstdio>
#include <random>

namespace keylight::bench {

namespace {

struct StepChange {
    double theta, rms, max, sweepMs;
};

glm::dvec3 onPath(double degrees) {
    const double t = glm::radians(degrees);
    return {std::cos(t), -0.3, std::sin(t)};
}

std::vector<StepChange> walkPath(Bench& bench, Renderer& renderer, const std::string& key,
                                 bool blend, double from, double to, double step) {
    RenderParams p = benchParams(Mode::GI, 16);
    p.light.axisBlend = blend;
    std::vector<StepChange> steps;
    std::vector<glm::vec3> previous;
    const int count = int(std::lround((to - from) / step));
    for (int i = 0; i <= count; ++i) {
        const double theta = from + i * step;
        bench.progress(format("%s axis blend %s: theta %.2f (%d/%d)", key.c_str(),
                              blend ? "on" : "off", theta, i + 1, count + 1));
        p.keyLight.direction = onPath(theta);
        ClContext& ctx = renderer.context();
        ctx.finish();
        ctx.resetStats();
        std::vector<glm::vec3> L = renderer.lightVolume(p);
        ctx.finish();
        const double ms = stageTimes(ctx).light;
        if (!previous.empty()) {
            double sum = 0.0, worst = 0.0;
            for (std::size_t c = 0; c < L.size(); ++c)
                for (int ch = 0; ch < 3; ++ch) {
                    const double d = std::abs(double(L[c][ch]) - double(previous[c][ch]));
                    sum += d * d;
                    worst = std::max(worst, d);
                }
            steps.push_back(
                {theta - 0.5 * step, std::sqrt(sum / (3.0 * double(L.size()))), worst, ms});
        }
        previous = std::move(L);
    }
    return steps;
}

// Share of uniformly random directions that blending sweeps 1, 2 and 3 times (cubic cells).
glm::dvec3 sweepShares(int samples) {
    std::mt19937_64 rng(6);
    std::normal_distribution<double> normal;
    glm::dvec3 counts(0.0);
    for (int i = 0; i < samples; ++i) {
        const glm::dvec3 w(normal(rng), normal(rng), normal(rng));
        const glm::dvec3 W = axisBlendWeights(w);
        const int n = (W.x > 0) + (W.y > 0) + (W.z > 0);
        counts[n - 1] += 1.0;
    }
    return counts / double(samples);
}

} // namespace

nlohmann::json runPopping(Bench& bench) {
    const double step = bench.smoke() ? 5.0 : 0.5;
    const double from = bench.smoke() ? 30.0 : 25.0, to = bench.smoke() ? 60.0 : 65.0;
    std::vector<BenchVolume> volumes;
    if (bench.smoke()) {
        volumes.push_back(syntheticBlobs(32));
    } else if (auto b = bench.dataset("bonsai_zfp8", "Bonsai", "bonsai")) {
        volumes.push_back(std::move(*b));
    } else {
        volumes.push_back(syntheticBlobs(128));
    }
    nlohmann::json out;
    const glm::dvec3 shares = sweepShares(200000);
    out["sweeps_share"] = {{"one", shares.x}, {"two", shares.y}, {"three", shares.z}};
    out["expected_sweeps"] = shares.x + 2 * shares.y + 3 * shares.z;
    std::printf("\n== Light popping at an axis switch: omega = (cos t, -0.3, sin t), t from %g to "
                "%g in %g degree steps, light scale %g; |dL| per step over all cells\n",
                from, to, step, RenderParams{}.light.scale);
    std::vector<std::vector<std::string>> rows;
    nlohmann::json results = nlohmann::json::array();
    for (const BenchVolume& bv : volumes) {
        Renderer renderer(bench.sharedCtx(), bv.volume, bv.tf);
        std::printf("%-10s %-6s %12s %12s %12s %10s %12s %12s\n", "Volume", "blend", "RMS away",
                    "RMS switch", "max RMS", "pop", "max |dL|", "sweep ms");
        for (bool blend : {false, true}) {
            const auto steps = walkPath(bench, renderer, bv.key, blend, from, to, step);
            std::vector<double> away, ms;
            double worstRms = 0.0, worstMax = 0.0, atSwitch = 0.0;
            for (const StepChange& s : steps) {
                if (std::abs(s.theta - 45.0) > 10.0)
                    away.push_back(s.rms);
                if (std::abs(s.theta - 45.0) < 0.5 * step + 1e-9)
                    atSwitch = std::max(atSwitch, s.rms);
                worstRms = std::max(worstRms, s.rms);
                worstMax = std::max(worstMax, s.max);
                ms.push_back(s.sweepMs);
                rows.push_back({bv.key, blend ? "on" : "off", format("%.3f", s.theta),
                                format("%.6g", s.rms), format("%.6g", s.max),
                                format("%.4g", s.sweepMs)});
            }
            const double awayRms = away.empty() ? std::nan("") : median(away);
            const double pop = worstRms / awayRms;
            results.push_back({{"volume", bv.key},
                               {"axis_blend", blend},
                               {"rms_away_median", awayRms},
                               {"rms_at_switch", atSwitch},
                               {"rms_worst", worstRms},
                               {"pop_factor", pop},
                               {"max_abs_worst", worstMax},
                               {"sweep_ms_median", median(ms)}});
            std::printf("%-10s %-6s %12.3g %12.3g %12.3g %9.1fx %12.3g %12.1f\n", bv.label.c_str(),
                        blend ? "on" : "off", awayRms, atSwitch, worstRms, pop, worstMax,
                        median(ms));
            std::fflush(stdout);
        }
    }
    std::printf("sweeps per light volume with blending, over the sphere: one %.1f %%, two %.1f %%, "
                "three %.1f %% (mean %.3f sweeps)\n",
                100 * shares.x, 100 * shares.y, 100 * shares.z,
                shares.x + 2 * shares.y + 3 * shares.z);
    out["results"] = results;
    bench.writeCsv("popping.csv",
                   {"volume", "axis_blend", "theta_deg", "rms", "max_abs", "sweep_ms"}, rows);
    bench.writeJson("popping.json", out);
    return out;
}

} // namespace keylight::bench
