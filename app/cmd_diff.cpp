#include "app/cli_common.h"
#include "app/commands.h"
#include "common/error.h"
#include "compare/image_diff.h"

#include <cstdio>
#include <memory>

namespace keylight::cli {

void addDiffCommand(CLI::App& app) {
    struct Options {
        std::string a, b, absMap, signedMap;
        double amplify = 10.0, threshold = 1.0 / 255.0;
        bool force = false;
    };
    auto o = std::make_shared<Options>();
    auto* cmd = app.add_subcommand("diff", "Compare two images (PNG or PFM): metrics as JSON, "
                                           "optional difference maps");
    cmd->add_option("a", o->a, "First image")->required();
    cmd->add_option("b", o->b, "Second image")->required();
    cmd->add_option("--abs-map", o->absMap,
                    "Write |a - b|, amplified and colour-mapped, to this PNG");
    cmd->add_option("--signed-map", o->signedMap,
                    "Write the signed map (green: b darker, magenta: b lighter) to this PNG");
    cmd->add_option("--amplify", o->amplify, "Amplification of the maps")->capture_default_str();
    cmd->add_option("--threshold", o->threshold, "Error threshold for the share of bad pixels")
        ->capture_default_str();
    cmd->add_flag("-f,--force", o->force, "Overwrite existing map files");
    cmd->callback([o] {
        checkRange("--amplify", o->amplify, 0.0, 1e9);
        checkRange("--threshold", o->threshold, 0.0, 1e9);
        if (!o->absMap.empty())
            checkOutputPath("--abs-map", o->absMap, o->force);
        if (!o->signedMap.empty())
            checkOutputPath("--signed-map", o->signedMap, o->force);
        const Image a = readImage(o->a), b = readImage(o->b);
        DiffMetrics m;
        try {
            m = compareImages(a, b, o->threshold);
        } catch (const InputError& e) {
            throw InputError("'" + o->a + "' and '" + o->b + "': " + e.what());
        }
        std::printf("%s\n", metricsToJson(m).c_str());
        if (!o->absMap.empty())
            writeAbsDiffMap(o->absMap, a, b, o->amplify);
        if (!o->signedMap.empty())
            writeSignedDiffMap(o->signedMap, a, b, o->amplify);
    });
}

} // namespace keylight::cli
