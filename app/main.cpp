// keylight: volume rendering with a key light, a fill light and an object-space cue (PG 2016).
#include "app/commands.h"
#include "common/error.h"

#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>

int main(int argc, char** argv) {
    CLI::App app{"keylight: volume rendering with a key light (global illumination), a fill light "
                 "and an object-space cue"};
    app.require_subcommand(1);
    app.get_formatter()->column_width(34);
    keylight::cli::addRenderCommand(app);
    keylight::cli::addDevicesCommand(app);
    keylight::cli::addDiffCommand(app);
    keylight::cli::addBenchCommand(app);
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        return app.exit(e);
    } catch (const keylight::Error& e) {
        std::fprintf(stderr, "keylight: error: %s\n", e.what());
        return 1;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "keylight: unexpected error: %s\n", e.what());
        return 2;
    }
    return 0;
}
