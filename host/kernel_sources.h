#pragma once
// The kernels/ sources, embedded at build time by cmake/embed_kernels.cmake.
#include <map>
#include <string>

namespace keylight {

/// File name (e.g. "raycast.cl", "sampling.clh") -> source text.
const std::map<std::string, std::string>& embeddedKernelSources();

} // namespace keylight
