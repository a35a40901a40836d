#include "host/memory_plan.h"

#include "common/error.h"
#include "common/transfer_function.h"
#include "host/empty_space.h"
#include "host/light_volume.h"
#include "host/storage.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace keylight {

std::uint64_t MemoryBudget::usable() const {
    std::uint64_t u = globalBytes;
    if (hostAvailable)
        u = std::min(u, *hostAvailable);
    if (limit)
        u = std::min(u, *limit);
    return u;
}

std::string MemoryBudget::tightest() const {
    const std::uint64_t u = usable();
    if (limit && *limit == u)
        return "the memory limit (--memory-limit / KEYLIGHT_MEMORY_LIMIT)";
    if (hostAvailable && *hostAvailable == u)
        return "the host's available memory (MemAvailable)";
    return "the device's global memory (CL_DEVICE_GLOBAL_MEM_SIZE)";
}

std::optional<std::uint64_t> hostMemAvailable() {
    std::ifstream in("/proc/meminfo");
    std::string key;
    std::uint64_t value = 0;
    std::string unit;
    while (in >> key >> value) {
        std::getline(in, unit);
        if (key == "MemAvailable:")
            return value * 1024; // the kernel reports kB
    }
    return std::nullopt;
}

std::optional<std::uint64_t> parseByteSize(const std::string& text) {
    std::size_t used = 0;
    double number = 0;
    try {
        number = std::stod(text, &used);
    } catch (const std::exception&) {
        return std::nullopt;
    }
    std::string unit = text.substr(used);
    std::transform(unit.begin(), unit.end(), unit.begin(),
                   [](unsigned char c) { return char(std::toupper(c)); });
    double scale = 1;
    if (unit == "" || unit == "B")
        scale = 1;
    else if (unit == "K" || unit == "KB" || unit == "KIB")
        scale = 1024.0;
    else if (unit == "M" || unit == "MB" || unit == "MIB")
        scale = 1024.0 * 1024.0;
    else if (unit == "G" || unit == "GB" || unit == "GIB")
        scale = 1024.0 * 1024.0 * 1024.0;
    else if (unit == "T" || unit == "TB" || unit == "TIB")
        scale = 1024.0 * 1024.0 * 1024.0 * 1024.0;
    else
        return std::nullopt;
    const double bytes = number * scale;
    if (!(bytes >= 1) || !std::isfinite(bytes) || bytes > 1.8e19)
        return std::nullopt;
    return std::uint64_t(bytes);
}

std::optional<std::uint64_t> memoryLimit(const std::string& limitText) {
    std::string text = limitText, source = "--memory-limit";
    if (text.empty())
        if (const char* env = std::getenv("KEYLIGHT_MEMORY_LIMIT"); env && *env) {
            text = env;
            source = "KEYLIGHT_MEMORY_LIMIT";
        }
    if (text.empty())
        return std::nullopt;
    const auto limit = parseByteSize(text);
    if (!limit)
        throw InputError(source + " '" + text +
                         "': expected a positive size in bytes, or with K, M, G or T (binary "
                         "units), e.g. 512M or 1.5G");
    return limit;
}

void creditUploadedFile(MemoryBudget& budget, std::uint64_t rawBytes, const std::string& name) {
    if (!budget.hostAvailable)
        return;
    if (*budget.hostAvailable < rawBytes)
        throw InputError("not enough memory to upload '" + name + "': its " + gib(rawBytes) +
                         " as stored need a device copy, but " + gib(*budget.hostAvailable) +
                         " of host memory is available (MemAvailable)");
    *budget.hostAvailable += rawBytes;
}

MemoryBudget memoryBudget(const DeviceInfo& device, const std::string& limitText) {
    MemoryBudget b;
    b.globalBytes = device.globalMemBytes;
    b.maxAllocBytes = device.maxAllocBytes;
    if (!device.isGpu)
        b.hostAvailable = hostMemAvailable();
    b.limit = memoryLimit(limitText);
    return b;
}

MemoryDemand memoryDemand(glm::ivec3 dims, bool images, const std::vector<RenderParams>& frames) {
    MemoryDemand d;
    d.dims = dims;
    d.images = images;
    for (const RenderParams& p : frames) {
        const Cues cues = cuesOf(p.mode);
        d.lightVolume = d.lightVolume || cues.lightVolume;
        d.shape = d.shape || cues.object;
        d.imageSize = glm::max(d.imageSize, glm::ivec2(p.width, p.height));
    }
    return d;
}

int sliceCopyAxes(glm::ivec3 dims, glm::dvec3 spacing, const glm::dmat3& orientation,
                  const std::vector<RenderParams>& frames) {
    int axes = 0;
    for (const RenderParams& p : frames) {
        if (!cuesOf(p.mode).lightVolume)
            continue;
        KeyLight boxLight = p.keyLight;
        const auto unit = unitDirection(p.keyLight.direction);
        if (!unit)
            continue; // the render itself says why
        boxLight.direction = glm::transpose(orientation) * *unit;
        std::vector<SweepPlan> plans =
            planSweeps(dims, spacing, boxLight, p.light, kTransferTableSize);
        setLightStrides(plans, sweepStrides(plans));
        for (const SweepPlan& plan : plans)
            if (plan.axisU != 0)
                axes |= 1 << plan.axisU;
    }
    return axes;
}

// The data copy the scale-1 sweeps read, named by MemoryDemand::sliceCopies.
static std::string sliceCopyName(int copies) {
    switch (copies) {
    case 2:
        return "data volume, y-fastest copy (light sweeps with rows along y)";
    case 4:
        return "data volume, z-fastest copy (light sweeps with rows along z)";
    case 6:
        return "data volume, y- then z-fastest copy (one at a time; sweeps with rows along y, z)";
    case 0:
        return "data volume, y- or z-fastest copy (room only: these sweeps read the data itself)";
    default:
        return "data volume, y- or z-fastest copy (light sweeps with rows along y or z)";
    }
}

MemoryPlan planMemory(const MemoryDemand& d, const StorageChoice& choice) {
    MemoryPlan plan;
    plan.choice = choice;
    const std::uint64_t n = std::uint64_t(d.dims.x) * d.dims.y * d.dims.z;
    auto add = [&](const std::string& what, std::uint64_t bytes, bool resident) {
        plan.entries.push_back({what, bytes, resident});
        plan.largest = std::max(plan.largest, bytes);
        return bytes;
    };
    // Held throughout: the data (and its image), the tables, the occupancy grid, the image.
    const std::uint64_t db = d.dataBytesPerVoxel;
    std::uint64_t base = add(db == 4 ? std::string("data volume (float)")
                                     : "data volume (" + std::to_string(db) + " byte" +
                                           (db == 1 ? "" : "s") + " per voxel, as stored)",
                             n * db, true);
    if (d.images)
        base += add("data volume image (float)", n * 4, true);
    const glm::ivec3 bricks = (d.dims + kBrickEdge - 1) / kBrickEdge;
    base += add("transfer table, occupancy grid",
                std::uint64_t(kTransferTableSize) * 16 +
                    std::uint64_t(kOccupancyBytesPerBrick) * bricks.x * bricks.y * bricks.z,
                true);
    base += add("image", std::uint64_t(d.imageSize.x) * d.imageSize.y * 16, true);

    // The light volume, in the Renderer's order: the sweep's float volume and scratch, then the
    // stored copy; the float copy and the scratch go once packed unless they are kept.
    std::uint64_t sweep = 0, ringWriting = 0, lightFloat = 0, lightStored = 0;
    if (d.lightVolume) {
        const glm::ivec3 m = lightGridDims(d.dims, choice.lightScale);
        const std::uint64_t cells = std::uint64_t(m.x) * m.y * m.z;
        const bool floatSampled = choice.light == Storage::Float && !d.images;
        lightFloat =
            add("light volume (float, the sweep's)", cells * 16, floatSampled || choice.keepFloat);
        sweep += add("light slice ring and product slice (scratch)",
                     (LightPropagationKernels::kRingSlots + 1) *
                         std::uint64_t(LightPropagationKernels::slotBytes(m)),
                     choice.keepFloat);
        // The sweep that writes an 8-bit light itself keeps two ring slots and the product slice.
        ringWriting = 3 * std::uint64_t(LightPropagationKernels::slotBytes(m));
        if (!d.images && m == d.dims) // scale 1 on buffers: sweeps with u = y or z read a copy
            sweep += add(sliceCopyName(d.sliceCopies), n * db, choice.keepFloat);
        else if (!d.images && d.lanes) // other scales: a chunk of planes along x, per sweep
            sweep += add("data planes along x, y fastest (light sweeps along x; scratch)",
                         std::uint64_t(LightPropagationKernels::chunkPlanes(d.dims.x, db)) *
                             d.dims.y * d.dims.z * db,
                         false);
        if (!floatSampled)
            lightStored = add(std::string("light volume (") + storageName(choice.light) +
                                  (d.images ? ", image)" : ")"),
                              cells * lightStorageBytes(choice.light), true);
    }
    std::uint64_t shapeFloat = 0, shapeStored = 0;
    if (d.shape) {
        const bool floatSampled = choice.shape == Storage::Float && !d.images;
        // Float copies released on buffers with lanes: the filter writes the stored g itself.
        const bool direct = !floatSampled && !d.images && d.lanes && !choice.keepFloat;
        if (direct)
            shapeStored = add(std::string("g volume (") + storageName(choice.shape) +
                                  ", straight from the filter)",
                              n * shapeStorageBytes(choice.shape), true);
        else
            shapeFloat =
                add("g volume (float, the filter's)", n * 4, floatSampled || choice.keepFloat);
        if (!floatSampled && !direct)
            shapeStored = add(std::string("g volume (") + storageName(choice.shape) +
                                  (d.images ? ", image)" : ")"),
                              n * shapeStorageBytes(choice.shape), true);
    }
    for (const auto& e : plan.entries)
        if (e.resident)
            plan.resident += e.bytes;
    if (choice.keepFloat) {
        plan.peak = base + sweep + lightFloat + lightStored + shapeFloat + shapeStored;
    } else {
        // Sweep, then pack the light (scratch gone; an 8-bit light on buffers is written by the
        // last sweep itself, beside two ring slots: Renderer::ensureLight), then filter and pack g
        // (float light gone where a packed copy is sampled).
        const bool sweptStored = choice.light == Storage::Byte && !d.images;
        const std::uint64_t lightHeld = lightStored ? lightStored : lightFloat;
        plan.peak = std::max({base + sweep + lightFloat,
                              base + (sweptStored ? ringWriting : 0) + lightFloat + lightStored,
                              base + lightHeld + shapeFloat + shapeStored});
    }
    return plan;
}

const char* const kAutoRule =
    "auto keeps the requested storage where it fits, else tries 8-bit g and/or half light at the "
    "requested light scale, else the finest coarser light scale with 8-bit g and 8-bit light";

std::vector<StorageChoice> storageLadder(const StorageChoice& requested, bool halfLightAllowed) {
    std::vector<StorageChoice> ladder;
    StorageChoice c = requested;
    c.keepFloat = true;
    ladder.push_back(c);
    const Storage smallLight = halfLightAllowed ? Storage::Half : Storage::Byte;
    // At the requested light scale: the storage as requested, 8-bit g, smaller light, both; the
    // float copies released from the second choice on.
    for (int change = 0; change < 4; ++change) {
        c = requested;
        c.keepFloat = false;
        if (change & 1)
            c.shape = Storage::Byte;
        if ((change & 2) && c.light == Storage::Float)
            c.light = smallLight;
        if (std::find(ladder.begin(), ladder.end(), c) == ladder.end())
            ladder.push_back(c);
    }
    // Coarser light scales (halved, down to 1/64) with the smallest storage: a coarser light
    // already changes the image, and 8-bit g and light keep the frame within about 4 bytes per
    // voxel of 8-bit data (docs/benchmarks.md, issue 13).
    for (double scale = requested.lightScale; scale > 1.0 / 64.0 + 1e-12;) {
        scale = std::max(scale / 2.0, 1.0 / 64.0);
        c = requested;
        c.keepFloat = false;
        c.lightScale = scale;
        c.shape = Storage::Byte;
        c.light = Storage::Byte;
        ladder.push_back(c);
    }
    return ladder;
}

std::string gib(std::uint64_t bytes) {
    char text[32];
    if (bytes >= (1ull << 30) / 10)
        std::snprintf(text, sizeof text, "%.2f GiB", double(bytes) / double(1ull << 30));
    else
        std::snprintf(text, sizeof text, "%.2f MiB", double(bytes) / double(1ull << 20));
    return text;
}

std::string choiceFlags(const StorageChoice& c) {
    std::ostringstream out;
    out << "--shape-storage " << storageName(c.shape) << " --light-storage " << storageName(c.light)
        << " --light-scale " << c.lightScale;
    return out.str();
}

std::string describePlan(const MemoryPlan& plan, const MemoryBudget& budget) {
    std::ostringstream out;
    char line[160];
    out << "memory plan (" << choiceFlags(plan.choice)
        << (plan.choice.keepFloat ? ", float working copies kept"
                                  : ", float working copies released")
        << "):\n";
    for (const auto& e : plan.entries) {
        std::snprintf(line, sizeof line, "  %-52s %10.2f MiB%s\n", e.what.c_str(),
                      double(e.bytes) / (1 << 20), e.resident ? "" : "  (released)");
        out << line;
    }
    std::snprintf(line, sizeof line,
                  "  peak %.2f MiB, held after the frame %.2f MiB, largest allocation %.2f MiB\n",
                  double(plan.peak) / (1 << 20), double(plan.resident) / (1 << 20),
                  double(plan.largest) / (1 << 20));
    out << line;
    out << "  usable " << gib(budget.usable()) << " (" << budget.tightest() << "); device global "
        << gib(budget.globalBytes) << ", max allocation " << gib(budget.maxAllocBytes);
    if (budget.hostAvailable)
        out << ", host available " << gib(*budget.hostAvailable);
    if (budget.limit)
        out << ", limit " << gib(*budget.limit);
    out << "\n";
    return out.str();
}

} // namespace keylight
