#include "host/program_cache.h"

#include "common/error.h"
#include "host/cl_error.h"
#include "host/kernel_sources.h"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

namespace keylight {

// $KEYLIGHT_KERNEL_DIR, when set, names a folder the kernels/ sources are read from at run time
// instead of the embedded copies (scripts/mutate loads mutated kernels this way, without a C++
// rebuild). Every file is then read from that folder; a missing one is an error, not a fallback.
static std::string kernelSource(const std::string& file) {
    if (const char* dir = std::getenv("KEYLIGHT_KERNEL_DIR"); dir != nullptr && *dir != '\0') {
        const std::filesystem::path path = std::filesystem::path(dir) / file;
        std::ifstream in(path, std::ios::binary);
        if (!in)
            throw Error("KEYLIGHT_KERNEL_DIR: cannot read kernel source '" + path.string() +
                        "' (the folder must hold every kernels/*.cl and *.clh file)");
        std::ostringstream text;
        text << in.rdbuf();
        return text.str();
    }
    const auto& sources = embeddedKernelSources();
    auto it = sources.find(file);
    if (it == sources.end())
        throw Error("kernel source '" + file + "' is not embedded in this build");
    return it->second;
}

static void expandInto(const std::string& file, std::set<std::string>& seen, std::string& out) {
    if (!seen.insert(file).second)
        return;
    std::istringstream in(kernelSource(file));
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
