#include "app/cli_common.h"
#include "app/commands.h"
#include "common/error.h"

#include <cstdio>
#include <memory>

namespace keylight::cli {

void addDevicesCommand(CLI::App& app) {
    auto* cmd = app.add_subcommand("devices", "List OpenCL platforms and devices, marking the one "
                                              "that would be chosen");
    auto device = std::make_shared<std::string>();
    cmd->add_option("--device", *device, "Device spec to resolve (as for render)");
    cmd->callback([device] {
        const auto devices = listDevices();
        if (devices.empty())
            throw Error("no OpenCL platform or device found: install an OpenCL driver (on Debian: "
                        "apt-get install pocl-opencl-icd) and check with `clinfo -l`");
        const DeviceInfo chosen = chooseDevice(*device);
        std::printf("  %-5s %-9s %-5s %-6s %10s %10s  %s\n", "index", "plat:dev", "type", "images",
                    "memory", "max alloc", "device [platform]");
        for (const auto& d : devices) {
            const bool isChosen = d.globalIndex == chosen.globalIndex;
            std::printf("%c %-5d %4d:%-4d %-5s %-6s %7llu MiB %6llu MiB  %s [%s]\n",
                        isChosen ? '*' : ' ', d.globalIndex, d.platformIndex, d.deviceIndex,
                        d.isGpu ? "GPU" : "CPU", d.imageSupport ? "yes" : "no",
                        (unsigned long long)(d.globalMemBytes >> 20),
                        (unsigned long long)(d.maxAllocBytes >> 20), d.deviceName.c_str(),
                        d.platformName.c_str());
        }
        std::printf("* chosen (pick another with --device or KEYLIGHT_DEVICE)\n");
    });
}

} // namespace keylight::cli
