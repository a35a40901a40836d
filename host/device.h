#pragma once
// OpenCL device choice (--device, KEYLIGHT_DEVICE), the context and profiling queue, and the
// per-kernel statistics that --profile prints.
#include "host/program_cache.h"

#include <CL/opencl.hpp>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace keylight {

struct DeviceInfo {
    int platformIndex = 0;
    int deviceIndex = 0; ///< within its platform
    int globalIndex = 0; ///< across all platforms, the number `keylight devices` shows
    std::string platformName;
    std::string deviceName;
    bool isGpu = false;
    bool imageSupport = false;
    std::uint64_t globalMemBytes = 0;
    std::uint64_t maxAllocBytes = 0;
    cl::Device device;
};

/// CL_DRIVER_VERSION and CL_DEVICE_VERSION without trailing NULs and spaces ("" where the driver
/// does not answer), for reports.
struct DeviceVersions {
    std::string driver, device;
};
DeviceVersions deviceVersions(const DeviceInfo& info);

/// Every OpenCL device of every platform; empty if there is no platform.
std::vector<DeviceInfo> listDevices();

/// The device a spec names: "" (then $KEYLIGHT_DEVICE, then the first GPU, else the first
/// device), an index ("1"), "platform:device" ("0:1"), or a case-insensitive substring of the
/// device or platform name. Throws Error listing the devices when nothing matches or none exist.
DeviceInfo chooseDevice(const std::string& spec);

/// How kernels read the data, g and light volumes (docs/model.md; issue 5).
enum class SamplingPath {
    Auto,   ///< images on GPUs, buffers on CPUs
    Buffer, ///< global buffers, trilinear interpolation in the kernel
    Image   ///< 3D images with hardware linear filtering
};

/// Per-kernel counts and times, from the profiling events of every named enqueue; or, for a
/// host step counted with countStep (e.g. "light_volume": one per light volume built, however
/// many sweeps it takes), just how often it ran.
struct KernelStat {
    std::uint64_t enqueues = 0;
    double totalMs = 0.0; ///< sum of (end - start) of the resolved events
    bool step = false;    ///< a countStep entry, not a kernel
};

/// Context, profiling queue, program cache and the statistics of one device.
class ClContext {
public:
    /// Opens the device; sampling Auto resolves by device type (or $KEYLIGHT_SAMPLING).
    explicit ClContext(const DeviceInfo& device, SamplingPath sampling = SamplingPath::Auto);

    const DeviceInfo& info() const { return info_; }
    cl::Context& context() { return context_; }
    cl::CommandQueue& queue() { return queue_; }
    ProgramCache& programs() { return programs_; }
    bool usesImages() const { return useImages_; }

    /// Enqueues kernel `name` over global (rounded up to local), keeping the profiling event.
    void enqueue(const std::string& name, cl::Kernel& kernel, cl::NDRange global,
                 cl::NDRange local);
    /// Counts a host<->device transfer of `bytes` (uploads and downloads are counted apart).
    void countUpload(std::uint64_t bytes);
    void countDownload(std::uint64_t bytes);
    /// Counts one run of a host step that is not a kernel, kept with the kernels' statistics.
    void countStep(const std::string& name);

    /// Waits for the queue and folds the pending events' times into the statistics.
    void finish();
    const std::map<std::string, KernelStat>& kernelStats() const { return stats_; }
    std::uint64_t enqueues(const std::string& name) const;
    std::uint64_t uploads() const { return uploads_; }
    std::uint64_t uploadBytes() const { return uploadBytes_; }
    std::uint64_t downloads() const { return downloads_; }
    void resetStats();

    /// Debug switch ($KEYLIGHT_SYNC=1): finish after every enqueue so errors name their kernel.
    bool syncEachEnqueue = false;

private:
    DeviceInfo info_;
    cl::Context context_;
    cl::CommandQueue queue_;
    ProgramCache programs_;
    bool useImages_ = false;
    std::map<std::string, KernelStat> stats_;
    std::vector<std::pair<std::string, cl::Event>> pending_;
    std::uint64_t uploads_ = 0, uploadBytes_ = 0, downloads_ = 0;
};

/// Opens chooseDevice(spec) with the sampling path; the usual way in.
std::shared_ptr<ClContext> openContext(const std::string& spec,
                                       SamplingPath sampling = SamplingPath::Auto);

} // namespace keylight
