// keylight: volume rendering with a key light, a fill light and an object-space cue (PG 2016).
#include "app/commands.h"
#include "common/error.h"

#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <string>

int main(int argc, char** argv) {
    CLI::App app{"keylight: volume rendering with a key light (global illumination), a fill light "
                 "and an object-space cue"};
    app.require_subcommand(1);
    app.get_formatter()->column_width(34);
    keylight::cli::addRenderCommand(app);
    keylight::cli::addDevicesCommand(app);
    keylight::cli::addDiffCommand(app);
    keylight::cli::addBenchCommand(app);
    keylight::cli::addViewCommand(app);
    keylight::cli::addSelftestCommand(app);
    keylight::cli::addPresetsCommand(app);
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        if (e.get_exit_code() == 0) // --help and friends
            return app.exit(e);
        // One exit code and one prefix for every user mistake, CLI11's included.
        std::string what = e.what();
        if (dynamic_cast<const CLI::RequiredError*>(&e) && app.get_subcommands().empty())
            what = (argc > 1 && argv[1][0] != '-'
                        ? "unknown subcommand '" + std::string(argv[1]) + "'; "
                        : std::string()) +
                   "expected a subcommand: render, devices, diff, bench, view, selftest or presets";
        std::fprintf(stderr,
                     "keylight: error: %s\nrun 'keylight --help' or 'keylight SUBCOMMAND --help' "
                     "for usage\n",
                     what.c_str());
        return 1;
    } catch (const keylight::Error& e) {
        std::fprintf(stderr, "keylight: error: %s\n", e.what());
        return 1;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "keylight: unexpected error: %s\n", e.what());
        return 2;
    }
    return 0;
}
