#pragma once
// The memory plan (issue 13): the bytes of every device volume a render allocates (data, g,
// light, their stored copies, the sweep's scratch, the image) for a storage choice, made before
// anything is allocated and checked against what the device and, on CPU devices, the host can
// give. `keylight render --profile` prints it; `--storage auto` uses it to pick the smallest
// change that fits.
#include "common/params.h"
#include "host/device.h"

#include <glm/glm.hpp>
#include <optional>
#include <string>
#include <vector>

namespace keylight {

/// What the plan may use: the device's CL_DEVICE_GLOBAL_MEM_SIZE and CL_DEVICE_MAX_MEM_ALLOC_SIZE,
/// on CPU devices the host's MemAvailable (their buffers are host memory), and a user's cap.
struct MemoryBudget {
    std::uint64_t globalBytes = 0;
    std::uint64_t maxAllocBytes = 0;
    std::optional<std::uint64_t> hostAvailable; ///< CPU devices: /proc/meminfo MemAvailable
    std::optional<std::uint64_t> limit;         ///< --memory-limit / KEYLIGHT_MEMORY_LIMIT
    /// The smallest of the totals above.
    std::uint64_t usable() const;
    /// "the memory limit (--memory-limit / KEYLIGHT_MEMORY_LIMIT)", "the host's available
    /// memory", "the device's global memory": the bound that usable() is.
    std::string tightest() const;
};

/// MemAvailable of /proc/meminfo in bytes; nullopt where it cannot be read.
std::optional<std::uint64_t> hostMemAvailable();
/// "1073741824", "512M", "1.5G", "2GiB", "64k": bytes (K, M, G, T binary); nullopt otherwise.
std::optional<std::uint64_t> parseByteSize(const std::string& text);
/// The cap: limitText is the --memory-limit flag ("" then $KEYLIGHT_MEMORY_LIMIT, nullopt when
/// neither is set); InputError naming the flag or variable for a bad size.
std::optional<std::uint64_t> memoryLimit(const std::string& limitText);
/// The budget of a device: limitText is the --memory-limit flag ("" then $KEYLIGHT_MEMORY_LIMIT);
/// InputError naming the flag or variable for a bad size.
MemoryBudget memoryBudget(const DeviceInfo& device, const std::string& limitText);

/// The file's bytes as read (rawBytes, uploaded as stored) are released right after their upload,
/// before anything else is allocated (keylight render): on CPU devices, whose buffers are host
/// memory, the upload needs its own copy's room in the available memory now, and the volumes
/// after it may use the file's bytes' room too, so hostAvailable grows by rawBytes. InputError
/// naming `name` where the upload itself does not fit; no change on other devices.
void creditUploadedFile(MemoryBudget& budget, std::uint64_t rawBytes, const std::string& name);

/// The storage a render uses, and whether the float working copies of the light and g volumes
/// are kept beside their packed copies (so that a storage change only repacks) or released once
/// packed (Renderer::setKeepFloatCopies).
struct StorageChoice {
    Storage light = Storage::Float;
    Storage shape = Storage::Float;
    double lightScale = 1.0;
    bool keepFloat = true;
    bool operator==(const StorageChoice& o) const {
        return light == o.light && shape == o.shape && lightScale == o.lightScale &&
               keepFloat == o.keepFloat;
    }
};

/// What a render needs: the volume's grid, the sampling path, the cues of its frames and the
/// largest image.
struct MemoryDemand {
    glm::ivec3 dims{0};
    bool images = false;
    bool lightVolume = false; ///< some frame samples the light volume
    bool shape = false;       ///< some frame samples g
    glm::ivec2 imageSize{0};
    /// The data's bytes per voxel on the device: 4 (float f), or its file's type where it is
    /// uploaded as stored (host/device_data.h: 1 for uint8, 2 for uint16 / int16).
    std::uint64_t dataBytesPerVoxel = 4;
    /// The lane kernels run (buffer sampling, not --no-lanes): with float copies released, the
    /// lane shape filter writes half or 8-bit g itself, with no float g; light scales other than
    /// 1 read chunks of data planes along x.
    bool lanes = true;
    /// The copies of the data with y (bit 1) or z (bit 2) fastest that the light sweeps at light
    /// scale 1 on buffers read (sliceCopyAxes); 0: none (the sweeps read the data itself), -1:
    /// not known. Either copy is the data's size, one at a time, and the plan keeps its room in
    /// every case (a later light may need it): only the entry's name depends on this.
    int sliceCopies = -1;
};
MemoryDemand memoryDemand(glm::ivec3 dims, bool images, const std::vector<RenderParams>& frames);

/// MemoryDemand::sliceCopies for a volume (its grid, spacing and index-to-world orientation) and
/// the frames: Renderer::ensureLight's rule, the sweeps of each light frame's key light
/// (planSweeps) in the layout that follows them (sweepStrides, setLightStrides); a sweep whose
/// rows u run along y or z reads the copy with u fastest.
int sliceCopyAxes(glm::ivec3 dims, glm::dvec3 spacing, const glm::dmat3& orientation,
                  const std::vector<RenderParams>& frames);

struct MemoryPlan {
    struct Entry {
        std::string what;
        std::uint64_t bytes = 0;
        bool resident = true; ///< held after the frame (false: scratch or a released working copy)
    };
    StorageChoice choice;
    std::vector<Entry> entries;
    std::uint64_t peak = 0;     ///< the most held at once, in the order the Renderer allocates
    std::uint64_t resident = 0; ///< held after the frame
    std::uint64_t largest = 0;  ///< the largest single allocation
    bool fits(const MemoryBudget& budget) const {
        return peak <= budget.usable() && largest <= budget.maxAllocBytes;
    }
};
MemoryPlan planMemory(const MemoryDemand& demand, const StorageChoice& choice);

/// The choices `--storage auto` tries, in order (kAutoRule): the requested storage with its
/// float copies kept, then released; then at the requested light scale 8-bit g, smaller light
/// (half; 8-bit where the key light is too bright for half), both; then at each coarser light
/// scale (halved, down to 1/64) only the smallest storage, 8-bit g and 8-bit light.
std::vector<StorageChoice> storageLadder(const StorageChoice& requested, bool halfLightAllowed);
/// storageLadder() in one line, as the auto message and the docs give it.
extern const char* const kAutoRule;

/// "1.25 GiB" (from 0.1 GiB up) or "12.50 MiB": bytes as text, two decimals.
std::string gib(std::uint64_t bytes);
/// The plan as a table (`--profile`).
std::string describePlan(const MemoryPlan& plan, const MemoryBudget& budget);
/// The flags that give a choice: "--shape-storage 8bit --light-storage half --light-scale 0.5".
std::string choiceFlags(const StorageChoice& choice);

} // namespace keylight
