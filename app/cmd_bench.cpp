#include "app/cli_common.h"
#include "app/commands.h"
#include "bench/bench.h"
#include "common/error.h"

#include <cstdlib>
#include <memory>
#include <sstream>

namespace keylight::cli {

namespace {

struct BenchFlags {
    std::string datasets;
    std::string out = "results/bench";
    bool quick = false;
    bool smoke = false;
    std::string only;
    std::string integration = "riemann";
    DeviceFlags deviceFlags;
};

void runBench(const BenchFlags& f) {
    if (f.quick && f.smoke)
        throw InputError("--quick and --smoke: give at most one");
    bench::Options o;
    o.datasets = !f.datasets.empty()                ? f.datasets
                 : std::getenv("KEYLIGHT_DATASETS") ? std::getenv("KEYLIGHT_DATASETS")
                                                    : "../shared/datasets";
    o.out = f.out;
    o.level = f.smoke ? bench::Level::Smoke : f.quick ? bench::Level::Quick : bench::Level::Full;
    if (!f.only.empty()) {
        o.parts.clear();
        std::stringstream in(f.only);
        std::string item;
        while (std::getline(in, item, ',')) {
            const auto part = bench::parsePart(item);
            if (!part)
                throw InputError("--only '" + f.only + "': unknown part '" + item +
                                 "'; expected a comma-separated list of table1, latency, error, "
                                 "scaling, ceiling, storage, popping, peers");
            o.parts.push_back(*part);
        }
    }
    o.device = f.deviceFlags.device;
    o.sampling = f.deviceFlags.samplingPath();
    if (auto integration = parseIntegration(f.integration))
        o.integration = *integration;
    else
        throw InputError("--integration '" + f.integration + "': expected " + integrationChoices());
    bench::run(o);
}

} // namespace

void addBenchCommand(CLI::App& app) {
    auto f = std::make_shared<BenchFlags>();
    auto* cmd = app.add_subcommand(
        "bench", "Benchmarks: Table 1 fps, light-change latency, run time against error, "
                 "scaling, machine ceiling, storage precision, light popping, peers (VTK's ray "
                 "casters; docs/benchmarks.md)");
    cmd->add_option("--datasets", f->datasets,
                    "Folder of the shared datasets (default $KEYLIGHT_DATASETS, else "
                    "../shared/datasets)");
    cmd->add_option("--out", f->out, "Results folder: JSON, CSV, PNG plots, reference cache")
        ->capture_default_str();
    cmd->add_flag("--quick", f->quick, "Fewer sizes and repetitions: a couple of minutes");
    cmd->add_flag("--smoke", f->smoke,
                  "Tiny synthetic volumes, one repetition, every part: seconds (the ctest)");
    cmd->add_option(
        "--only", f->only,
        "Comma-separated parts: table1,latency,error,scaling,ceiling,storage,popping,peers "
        "(default all)");
    cmd->add_option(
           "--integration", f->integration,
           "Ray integration of Table 1's frames: riemann, preintegrated or split (the error "
           "part measures all three). split-box: the same as split (its former name)")
        ->capture_default_str();
    f->deviceFlags.add(*cmd);
    cmd->callback([f] { runBench(*f); });
}

} // namespace keylight::cli
