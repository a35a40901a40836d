#pragma once
// Programs built from the embedded kernels/ sources, cached by (file, options) so a variant is
// built once per process (STYLE.md; Inviwo kernelmanager). $KEYLIGHT_KERNEL_DIR, when set, names a
// folder the sources are read from at run time instead (scripts/mutate).
#include <CL/opencl.hpp>
#include <map>
#include <string>
#include <utility>

namespace keylight {

class ProgramCache {
public:
    ProgramCache() = default;
    ProgramCache(cl::Context context, cl::Device device)
        : context_(std::move(context)), device_(std::move(device)) {}

    /// The program for kernels/<file> built with options (-D ...); throws Error with the file,
    /// the options and the full build log on failure.
    cl::Program& get(const std::string& file, const std::string& options);
    /// A new kernel object from the cached program.
    cl::Kernel kernel(const std::string& file, const std::string& name, const std::string& options);
    std::size_t builds() const { return builds_; }

    /// kernels/<file> with its #include "x.clh" lines replaced by the headers (each once).
    static std::string expandedSource(const std::string& file);

private:
    cl::Context context_;
    cl::Device device_;
    std::map<std::pair<std::string, std::string>, cl::Program> programs_;
    std::size_t builds_ = 0;
};

} // namespace keylight
