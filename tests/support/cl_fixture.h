#pragma once
// One fixture for the OpenCL context and queue in tests (STYLE.md; Boost.Compute context_setup).
#include "host/device.h"

#include <memory>

namespace keylight::test {

/// The device the tests run on ($KEYLIGHT_DEVICE or the default choice), opened once per
/// process with the sampling path from $KEYLIGHT_SAMPLING. Skips (exit 77) with the reason if
/// there is no OpenCL device.
std::shared_ptr<ClContext> testContext();

} // namespace keylight::test
