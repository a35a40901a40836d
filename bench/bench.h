#pragma once
// `keylight bench`: the benchmarks as a program (issue 4). Medians of repeated frames after
// warm-up, from OpenCL profiling events and the wall clock; results as JSON, CSV, PNG plots and
// printed tables. docs/benchmarks.md explains each part.
#include "common/params.h"
#include "host/device.h"

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace keylight::bench {

/// How much work: the full set, a couple of minutes, or a few seconds that still runs every part.
enum class Level { Full, Quick, Smoke };

/// The benchmark parts, in the order they run.
enum class Part { Table1, Latency, Error, Scaling, Ceiling, Storage, Popping, Peers };

/// "table1", "latency", "error", "scaling", "ceiling", "storage", "popping", "peers"
const char* partName(Part part);
std::optional<Part> parsePart(const std::string& name);
const std::vector<Part>& allParts();
const char* levelName(Level level); ///< "full", "quick", "smoke"

struct Options {
    std::filesystem::path datasets; ///< ../shared/datasets; a missing dataset is skipped, said so
    std::filesystem::path out = "results/bench";
    Level level = Level::Full;
    std::vector<Part> parts = allParts();
    std::string device; ///< as for `keylight render --device`
    SamplingPath sampling = SamplingPath::Auto;
    Integration integration = Integration::Riemann; ///< Table 1's frames (--integration)
};

/// Runs the chosen parts; tables go to stdout, progress to stderr, files under options.out.
void run(const Options& options);

} // namespace keylight::bench
