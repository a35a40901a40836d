// One libFuzzer harness per parser: the input is written to a file with the parser's extension
// and read the way `keylight render` reads it. A user mistake must be an InputError; anything
// else (a crash, a sanitizer report, another exception, a NaN voxel) is a finding.
#include "common/error.h"
#include "common/transfer_function.h"
#include "common/volume.h"
#include "common/volume_io.h"

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>

namespace {

const std::filesystem::path& inputPath() {
    static const std::filesystem::path path = [] {
        auto dir = std::filesystem::temp_directory_path() /
                   ("keylight-fuzz-" + std::to_string(::getpid()));
        std::filesystem::create_directories(dir);
        return dir / (std::string("input") + KEYLIGHT_FUZZ_EXTENSION);
    }();
    return path;
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    {
        std::ofstream out(inputPath(), std::ios::binary | std::ios::trunc);
        out.write(reinterpret_cast<const char*>(data), std::streamsize(size));
    }
    try {
        if (std::string(KEYLIGHT_FUZZ_EXTENSION) == ".json") {
            const auto tf = keylight::readParaViewTransferFunction(inputPath());
            for (const auto& e : tf.table(256, {0.0, 1.0}))
                if (!(std::isfinite(e.x) && std::isfinite(e.y) && std::isfinite(e.z) &&
                      std::isfinite(e.w)))
                    std::abort();
        } else {
            const keylight::Volume v = keylight::normalize(keylight::readVolume(inputPath()));
            for (float f : v.f)
                if (!(f >= 0.0f && f <= 1.0f)) // normalize promises [0, 1], never NaN
                    std::abort();
        }
    } catch (const keylight::InputError&) {
        // the expected outcome for malformed input
    }
    return 0;
}
