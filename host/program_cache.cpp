#include "host/program_cache.h"

#include "common/error.h"
#include "host/cl_error.h"
#include "host/kernel_sources.h"

#include <set>
#include <sstream>

namespace keylight {

static const std::string& embeddedSource(const std::string& file) {
    const auto& sources = embeddedKernelSources();
    auto it = sources.find(file);
    if (it == sources.end())
        throw Error("kernel source '" + file + "' is not embedded in this build");
    return it->second;
}

static void expandInto(const std::string& file, std::set<std::string>& seen, std::string& out) {
    if (!seen.insert(file).second)
        return;
    std::istringstream in(embeddedSource(file));
    std::string line;
    int lineNo = 0;
    while (std::getline(in, line)) {
        ++lineNo;
        const auto first = line.find_first_not_of(" \t");
        if (first != std::string::npos && line.compare(first, 8, "#include") == 0) {
            const auto open = line.find('"'), close = line.rfind('"');
            if (open != std::string::npos && close > open) {
                expandInto(line.substr(open + 1, close - open - 1), seen, out);
                // Keep the compiler's line numbers pointing into the original file.
                out += "#line " + std::to_string(lineNo + 1) + "\n";
                continue;
            }
        }
        out += line;
        out += '\n';
    }
}

std::string ProgramCache::expandedSource(const std::string& file) {
    std::set<std::string> seen;
    std::string out;
    expandInto(file, seen, out);
    return out;
}

cl::Program& ProgramCache::get(const std::string& file, const std::string& options) {
    const auto key = std::make_pair(file, options);
    auto it = programs_.find(key);
    if (it != programs_.end())
        return it->second;
    cl::Program program(context_, expandedSource(file));
    try {
        program.build(std::vector<cl::Device>{device_}, options.c_str());
    } catch (const cl::Error& e) {
        std::string log;
        try {
            log = program.getBuildInfo<CL_PROGRAM_BUILD_LOG>(device_);
        } catch (const cl::Error&) {
            log = "(no build log available)";
        }
        throw Error("building kernels/" + file + " with options '" + options +
                    "' failed: " + clErrorName(e.err()) + "\n" + log);
    }
    ++builds_;
    return programs_.emplace(key, std::move(program)).first->second;
}

cl::Kernel ProgramCache::kernel(const std::string& file, const std::string& name,
                                const std::string& options) {
    return withClErrors("creating kernel " + name,
                        [&] { return cl::Kernel(get(file, options), name.c_str()); });
}

} // namespace keylight
