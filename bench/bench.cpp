#include "bench/bench.h"

#include "bench/bench_support.h"
#include "common/error.h"

#include <ctime>

namespace keylight::bench {

const char* partName(Part part) {
    switch (part) {
    case Part::Table1:
        return "table1";
    case Part::Latency:
        return "latency";
    case Part::Error:
        return "error";
    case Part::Scaling:
        return "scaling";
    case Part::Ceiling:
        return "ceiling";
    case Part::Storage:
        return "storage";
    case Part::Popping:
        return "popping";
    case Part::Peers:
        return "peers";
    }
    return "?";
}

std::optional<Part> parsePart(const std::string& name) {
    for (Part p : allParts())
        if (name == partName(p))
            return p;
    return std::nullopt;
}

const std::vector<Part>& allParts() {
    static const std::vector<Part> parts = {Part::Table1,  Part::Latency, Part::Error,
                                            Part::Scaling, Part::Ceiling, Part::Storage,
                                            Part::Popping, Part::Peers};
    return parts;
}

const char* levelName(Level level) {
    return level == Level::Smoke ? "smoke" : level == Level::Quick ? "quick" : "full";
}

// Builds every kernel variant the parts use on a tiny volume, so no timed frame pays for a
// program build or PoCL's first-launch work-group compilation.
static void warmKernels(Bench& bench) {
    const BenchVolume tiny = syntheticBlobs(12);
    Renderer renderer(bench.sharedCtx(), tiny.volume, tiny.tf);
    for (Mode mode : {Mode::GI, Mode::GI_L, Mode::GI_O, Mode::GI_L_O}) {
        RenderParams p = benchParams(mode, 16);
        renderer.render(p);
        p.keyLight.direction = {1.0, -0.5, 0.3};
        renderer.render(p);
        for (Storage storage : {Storage::Half, Storage::Byte}) { // the storage variants, packs
            for (auto [light, shape] : {std::pair{storage, storage},
                                        {storage, Storage::Float},
                                        {Storage::Float, storage}}) {
                p.lightStorage = light;
                p.shapeStorage = shape;
                try {
                    renderer.render(p);
                } catch (const Error& e) { // the parts say so where they would use it
                    bench.progress(std::string("  not warmed: ") + e.what());
                }
            }
        }
        p.lightStorage = p.shapeStorage = Storage::Float;
    }
}

void run(const Options& options) {
    Bench bench(options);
    bench.progress(std::string("keylight bench (") + levelName(options.level) +
                   "): " + bench.machineLine());
    bench.progress("warming up every kernel variant");
    warmKernels(bench);

    nlohmann::json all;
    all["machine"] = bench.machine();
    all["level"] = levelName(options.level);
    const std::time_t now = std::time(nullptr);
    char stamp[32];
    std::strftime(stamp, sizeof stamp, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
    all["date"] = stamp;
    all["warmups"] = bench.warmups();
    all["reps"] = bench.reps();
    std::printf("keylight bench (%s), %s\nmachine: %s\n", levelName(options.level), stamp,
                bench.machineLine().c_str());
    for (Part part : options.parts) {
        bench.progress(std::string("part ") + partName(part));
        switch (part) {
        case Part::Table1:
            all["table1"] = runTable1(bench);
            break;
        case Part::Latency:
            all["latency"] = runLatency(bench);
            break;
        case Part::Error:
            all["error"] = runErrorSweep(bench);
            break;
        case Part::Scaling:
            all["scaling"] = runScaling(bench);
            break;
        case Part::Ceiling:
            all["ceiling"] = runCeiling(bench);
            break;
        case Part::Storage:
            all["storage"] = runStorage(bench);
            break;
        case Part::Popping:
            all["popping"] = runPopping(bench);
            break;
        case Part::Peers:
            all["peers"] = runPeers(bench);
            break;
        }
        std::fflush(stdout);
    }
    all["elapsed_s"] = bench.elapsedS();
    bench.writeJson("bench.json", all);
    bench.progress("done; results in " + options.out.string() + "/");
}

} // namespace keylight::bench
