#pragma once
// The one boundary where OpenCL exceptions become keylight::Error with the symbolic code.
#include "common/error.h"

#include <CL/opencl.hpp>
#include <string>
#include <utility>

namespace keylight {

/// "CL_INVALID_WORK_GROUP_SIZE" for -54, or "CL error N".
std::string clErrorName(int code);

/// keylight::Error for a failed OpenCL call: symbolic code, the call, and what was being done.
Error clError(const cl::Error& error, const std::string& context);

/// Runs f, turning cl::Error into keylight::Error that names `context` (e.g. the kernel).
template <typename F> decltype(auto) withClErrors(const std::string& context, F&& f) {
    try {
        return std::forward<F>(f)();
    } catch (const cl::Error& e) {
        throw clError(e, context);
    }
}

} // namespace keylight
