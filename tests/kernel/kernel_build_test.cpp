// Every kernel file builds on the device with every option set the host uses; a failure prints
// the full build log (ProgramCache puts it in the error).
#include "host/kernel_sources.h"
#include "host/program_cache.h"
#include "tests/support/cl_fixture.h"

#include <catch2/catch.hpp>

using namespace keylight;

TEST_CASE("every kernel variant builds on the device", "[build]") {
    auto ctx = test::testContext();
    const std::vector<std::string> variants = {"",
                                               "-DKL_CUE_GI",
                                               "-DKL_CUE_L",
                                               "-DKL_CUE_O",
                                               "-DKL_CUE_GI -DKL_CUE_L -DKL_CUE_O",
                                               "-DKL_CUE_GI -DKL_CUE_L -DKL_CUE_O -DKL_ORTHO",
                                               "-DKL_RDRS10",
                                               "-DKL_CUE_GI -DKL_CUE_O -DKL_LIGHT_HALF "
                                               "-DKL_SHAPE_HALF",
                                               "-DKL_CUE_GI -DKL_CUE_L -DKL_CUE_O -DKL_LIGHT_BYTE "
                                               "-DKL_SHAPE_BYTE",
                                               "-DKL_CUE_GI -DKL_CUE_L -DKL_CUE_O "
                                               "-DKL_PREINTEGRATED -DKL_SKIP_EMPTY"};
    int built = 0, files = 0;
    for (const auto& [name, source] : embeddedKernelSources()) {
        if (name.size() < 3 || name.substr(name.size() - 3) != ".cl")
            continue;
        ++files;
        for (const auto& variant : variants) {
            const std::string options = variant + (ctx->usesImages() ? " -DKL_USE_IMAGES" : "");
            INFO("kernels/" << name << " with '" << options << "'");
            try {
                ctx->programs().get(name, options);
                ++built;
            } catch (const std::exception& e) {
                FAIL(e.what());
            }
        }
    }
    CHECK(files >= 4);
    CHECK(built == files * int(variants.size()));
}

TEST_CASE("a build error reports the file and the log", "[build]") {
    auto ctx = test::testContext();
    try {
        ctx->programs().get("raycast.cl", "-DKL_CUE_GI -Dkl_log_transmittance=)");
        FAIL("a broken build did not throw");
    } catch (const std::exception& e) {
        const std::string message = e.what();
        CHECK(message.find("raycast.cl") != std::string::npos);
        CHECK(message.find("CL_BUILD_PROGRAM_FAILURE") != std::string::npos);
    }
}
