#pragma once
// Shared pieces of the OpenCL-against-reference tests (METHOD.md E1).
#include "common/params.h"
#include "common/transfer_function.h"
#include "common/volume.h"
#include "common/volume_io.h"
#include "tests/support/test_support.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace keylight::test {

/// A shared dataset, decimated by `stride` per axis so the double-precision reference stays
/// quick; spacing scales with the stride so the geometry is the same.
inline Volume loadDataset(const std::string& name, int stride = 1) {
    auto path = datasetPath(name);
    if (!path)
        skipTest("dataset " + name + " not found under ../shared/datasets (set KEYLIGHT_DATASETS)");
    const Volume full = normalize(readVolume(*path));
    return stride == 1 ? full : decimated(full, stride);
}

/// Largest absolute difference between two equally long sequences.
template <typename A, typename B> double maxAbsDiff(const A& a, const B& b) {
    double m = 0.0;
    for (std::size_t i = 0; i < a.size(); ++i)
        m = std::max(m, std::abs(double(a[i]) - double(b[i])));
    return m;
}

} // namespace keylight::test
