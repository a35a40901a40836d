#include "tests/support/cl_fixture.h"

#include "common/error.h"
#include "host/renderer.h"
#include "tests/support/test_support.h"

#include <cstdlib>

namespace keylight::test {

std::shared_ptr<ClContext> testContext() {
    static std::shared_ptr<ClContext> ctx = [] {
        if (listDevices().empty())
            skipTest("no OpenCL device (install pocl-opencl-icd)");
        return openContext("");
    }();
    return ctx;
}

static bool onOff(const char* variable) {
    const char* v = std::getenv(variable);
    if (v == nullptr || *v == '\0' || std::string(v) == "on")
        return true;
    if (std::string(v) == "off")
        return false;
    throw Error(std::string(variable) + "='" + v + "': expected 'on' or 'off'");
}

std::string TestVariant::name() const {
    return std::string(lanes ? "lanes" : "no lanes") + (skip ? ", skipping" : ", no skipping");
}

TestVariant testVariant() {
    return {onOff("KEYLIGHT_TEST_LANES"), onOff("KEYLIGHT_TEST_SKIP")};
}

void applyTestVariant(Renderer& renderer) {
    const TestVariant v = testVariant();
    renderer.setLaneRaycast(v.lanes);
    renderer.setLaneSweep(v.lanes);
    renderer.setEmptySpaceSkipping(v.skip);
}

std::vector<std::string> testVariantFlags() {
    const TestVariant v = testVariant();
    std::vector<std::string> flags;
    if (!v.lanes)
        flags.push_back("--no-lanes");
    if (!v.skip)
        flags.push_back("--no-skip");
    return flags;
}

} // namespace keylight::test
