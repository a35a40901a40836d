#pragma once
// One fixture for the OpenCL context and queue in tests (STYLE.md; Boost.Compute context_setup).
#include "host/device.h"

#include <memory>
#include <string>
#include <vector>

namespace keylight {
class Renderer;
}

namespace keylight::test {

/// The device the tests run on ($KEYLIGHT_DEVICE or the default choice), opened once per
/// process with the sampling path from $KEYLIGHT_SAMPLING. Skips (exit 77) with the reason if
/// there is no OpenCL device.
std::shared_ptr<ClContext> testContext();

/// The kernel variant an image or stress test entry runs, set per ctest entry (tests/image,
/// tests/stress CMakeLists.txt) besides $KEYLIGHT_SAMPLING: $KEYLIGHT_TEST_LANES=off runs the
/// one-ray and one-cell kernels (raycast.cl, light_sweep.cl at KL_LANES 1: what GPUs run) on the
/// CPU too, $KEYLIGHT_TEST_SKIP=off turns empty-space skipping off. Unset or "on": the product's
/// default. Any other value throws an error naming the variable.
struct TestVariant {
    bool lanes = true, skip = true;
    std::string name() const; ///< e.g. "lanes, skipping" for the printed results
};
TestVariant testVariant();
/// Applies testVariant() to a renderer (call right after constructing it).
void applyTestVariant(Renderer& renderer);
/// The same variant as `keylight render` flags (--no-lanes, --no-skip).
std::vector<std::string> testVariantFlags();

} // namespace keylight::test
