#include "host/device.h"

#include "common/error.h"
#include "common/text.h"
#include "host/cl_error.h"

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <sstream>

namespace keylight {

DeviceVersions deviceVersions(const DeviceInfo& info) {
    DeviceVersions v;
    try {
        v.driver = info.device.getInfo<CL_DRIVER_VERSION>();
        v.device = info.device.getInfo<CL_DEVICE_VERSION>();
    } catch (const std::exception&) {
    }
    for (std::string* s : {&v.driver, &v.device})
        while (!s->empty() && (s->back() == '\0' || s->back() == ' '))
            s->pop_back();
    return v;
}

std::vector<DeviceInfo> listDevices() {
    std::vector<DeviceInfo> out;
    std::vector<cl::Platform> platforms;
    try {
        cl::Platform::get(&platforms);
    } catch (const cl::Error&) {
        return out; // no ICD or no platform: the caller says so
    }
    int global = 0;
    for (int p = 0; p < int(platforms.size()); ++p) {
        std::vector<cl::Device> devices;
        try {
            platforms[p].getDevices(CL_DEVICE_TYPE_ALL, &devices);
        } catch (const cl::Error&) {
            continue;
        }
        for (int d = 0; d < int(devices.size()); ++d) {
            DeviceInfo info;
            info.platformIndex = p;
            info.deviceIndex = d;
            info.globalIndex = global++;
            info.platformName = platforms[p].getInfo<CL_PLATFORM_NAME>();
            info.deviceName = devices[d].getInfo<CL_DEVICE_NAME>();
            info.isGpu = (devices[d].getInfo<CL_DEVICE_TYPE>() & CL_DEVICE_TYPE_GPU) != 0;
            info.imageSupport = devices[d].getInfo<CL_DEVICE_IMAGE_SUPPORT>() != 0;
            info.globalMemBytes = devices[d].getInfo<CL_DEVICE_GLOBAL_MEM_SIZE>();
            info.maxAllocBytes = devices[d].getInfo<CL_DEVICE_MAX_MEM_ALLOC_SIZE>();
            info.device = devices[d];
            out.push_back(std::move(info));
        }
    }
    return out;
}

static std::string describe(const std::vector<DeviceInfo>& devices) {
    std::ostringstream s;
    for (const auto& d : devices)
        s << "\n  " << d.globalIndex << " (" << d.platformIndex << ":" << d.deviceIndex << ") "
          << d.deviceName << " [" << d.platformName << "]";
    return s.str();
}

DeviceInfo chooseDevice(const std::string& specIn) {
    const auto devices = listDevices();
    if (devices.empty())
        throw Error("no OpenCL platform or device found: install an OpenCL driver (on Debian: "
                    "apt-get install pocl-opencl-icd) and check with `clinfo -l`");
    std::string spec = specIn;
    std::string from = "--device";
    if (spec.empty()) {
        if (const char* env = std::getenv("KEYLIGHT_DEVICE")) {
            spec = env;
            from = "KEYLIGHT_DEVICE";
        }
    }
    if (spec.empty()) {
        for (const auto& d : devices)
            if (d.isGpu)
                return d;
        return devices.front();
    }
    const bool digits =
        std::all_of(spec.begin(), spec.end(), [](unsigned char c) { return std::isdigit(c); });
    if (digits) {
        const long index = std::strtol(spec.c_str(), nullptr, 10);
        for (const auto& d : devices)
            if (d.globalIndex == index)
                return d;
    }
    const auto colon = spec.find(':');
    if (colon != std::string::npos && colon > 0 && colon + 1 < spec.size()) {
        const std::string a = spec.substr(0, colon), b = spec.substr(colon + 1);
        auto isNum = [](const std::string& s) {
            return std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c); });
        };
        if (isNum(a) && isNum(b))
            for (const auto& d : devices)
                if (d.platformIndex == std::stoi(a) && d.deviceIndex == std::stoi(b))
                    return d;
    }
    if (!digits) {
        const std::string key = toLower(spec);
        for (const auto& d : devices)
            if (toLower(d.deviceName).find(key) != std::string::npos ||
                toLower(d.platformName).find(key) != std::string::npos)
                return d;
    }
    throw InputError(from + " '" + spec +
                     "' matches no OpenCL device; expected an index, platform:device or part of "
                     "a name, one of:" +
                     describe(devices));
}

ClContext::ClContext(const DeviceInfo& device, SamplingPath sampling) : info_(device) {
    withClErrors("opening device " + device.deviceName, [&] {
        context_ = cl::Context(device.device);
        queue_ = cl::CommandQueue(context_, device.device, CL_QUEUE_PROFILING_ENABLE);
    });
    programs_ = ProgramCache(context_, device.device);
    if (sampling == SamplingPath::Auto) {
        if (const char* env = std::getenv("KEYLIGHT_SAMPLING")) {
            const std::string v = toLower(env);
            if (v == "image")
                sampling = SamplingPath::Image;
            else if (v == "buffer")
                sampling = SamplingPath::Buffer;
            else if (!v.empty() && v != "auto")
                throw InputError("KEYLIGHT_SAMPLING '" + std::string(env) +
                                 "': expected image, buffer or auto");
        }
    }
    if (sampling == SamplingPath::Image && !device.imageSupport)
        throw Error("device " + device.deviceName + " has no image support; use buffer sampling");
    useImages_ = sampling == SamplingPath::Image ||
                 (sampling == SamplingPath::Auto && device.isGpu && device.imageSupport);
    if (const char* sync = std::getenv("KEYLIGHT_SYNC"))
        syncEachEnqueue = std::string(sync) == "1";
}

void ClContext::enqueue(const std::string& name, cl::Kernel& kernel, cl::NDRange global,
                        cl::NDRange local) {
    // Round each global dimension up to a multiple of the local size; kernels bound-check.
    std::size_t g[3] = {1, 1, 1};
    for (std::size_t i = 0; i < global.dimensions(); ++i) {
        const std::size_t l = local.dimensions() > i ? local.get()[i] : 1;
        g[i] = (global.get()[i] + l - 1) / l * l;
    }
    const cl::NDRange rounded = global.dimensions() == 1   ? cl::NDRange(g[0])
                                : global.dimensions() == 2 ? cl::NDRange(g[0], g[1])
                                                           : cl::NDRange(g[0], g[1], g[2]);
    cl::Event event;
    withClErrors("enqueueing kernel " + name, [&] {
        queue_.enqueueNDRangeKernel(kernel, cl::NullRange, rounded, local, nullptr, &event);
        if (syncEachEnqueue)
            queue_.finish();
    });
    stats_[name].enqueues++;
    pending_.emplace_back(name, event);
}

void ClContext::countStep(const std::string& name) {
    KernelStat& s = stats_[name];
    s.step = true;
    ++s.enqueues;
}

void ClContext::countUpload(std::uint64_t bytes) {
    ++uploads_;
    uploadBytes_ += bytes;
}
void ClContext::countDownload(std::uint64_t) {
    ++downloads_;
}

void ClContext::finish() {
    withClErrors("waiting for the queue", [&] { queue_.finish(); });
    for (auto& [name, event] : pending_) {
        try {
            const auto start = event.getProfilingInfo<CL_PROFILING_COMMAND_START>();
            const auto end = event.getProfilingInfo<CL_PROFILING_COMMAND_END>();
            stats_[name].totalMs += double(end - start) * 1e-6;
        } catch (const cl::Error&) {
            // A device without profiling info still renders; its times stay 0.
        }
    }
    pending_.clear();
}

std::uint64_t ClContext::enqueues(const std::string& name) const {
    auto it = stats_.find(name);
    return it == stats_.end() ? 0 : it->second.enqueues;
}

void ClContext::resetStats() {
    finish();
    stats_.clear();
    uploads_ = uploadBytes_ = downloads_ = 0;
}

std::shared_ptr<ClContext> openContext(const std::string& spec, SamplingPath sampling) {
    return std::make_shared<ClContext>(chooseDevice(spec), sampling);
}

} // namespace keylight
