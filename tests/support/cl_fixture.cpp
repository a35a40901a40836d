#include "tests/support/cl_fixture.h"

#include "tests/support/test_support.h"

namespace keylight::test {

std::shared_ptr<ClContext> testContext() {
    static std::shared_ptr<ClContext> ctx = [] {
        if (listDevices().empty())
            skipTest("no OpenCL device (install pocl-opencl-icd)");
        return openContext("");
    }();
    return ctx;
}

} // namespace keylight::test
