// Uses the installed package as another project would: writes the built-in scene to a NRRD file,
// loads it, renders it on the OpenCL device and checks the frame against the reference renderer.
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <keylight/keylight.h>

int main(int argc, char** argv) {
    if (argc != 2) {
        std::fprintf(stderr, "usage: keylight_consumer SCRATCH_DIR\n");
        return 2;
    }
    try {
        const std::filesystem::path dir = argv[1];
        const keylight::Volume scene = keylight::makeBuiltinScene(32);
        keylight::RawVolume raw;
        raw.dims = scene.dims;
        raw.spacing = scene.spacing;
        raw.type = keylight::VoxelType::Float32;
        raw.bytes.resize(scene.f.size() * sizeof(float));
        std::memcpy(raw.bytes.data(), scene.f.data(), raw.bytes.size());
        keylight::writeNrrd(dir / "scene.nrrd", raw, keylight::Compression::Gzip);

        const keylight::Volume volume =
            keylight::normalize(keylight::readVolume(dir / "scene.nrrd"), glm::dvec2(0.0, 1.0));
        const keylight::TransferFunction tf = keylight::builtinTransferFunction("scene");
        keylight::Renderer renderer(keylight::openContext(""), volume, tf);
        keylight::RenderParams params;
        params.width = 48;
        params.height = 40;
        const keylight::Image image = renderer.render(params);
        keylight::writeImage(dir / "consumer.png", image);

        const keylight::Image truth = keylight::reference::render(volume, tf, params);
        const keylight::DiffMetrics m = keylight::compareImages(image, truth);
        std::printf("keylight_consumer: %s against the reference: %s\n",
                    renderer.context().info().deviceName.c_str(),
                    keylight::metricsToJson(m).c_str());
        keylight::Image white(48, 40);
        std::fill(white.rgb.begin(), white.rgb.end(), 1.0f); // the default background
        const keylight::DiffMetrics background = keylight::compareImages(image, white);
        if (!(m.maxAbs < 5e-4) || !(background.maxAbs > 0.2)) {
            std::fprintf(stderr,
                         "keylight_consumer: FAILED (max abs %g against the reference, "
                         "bound 5e-4; the frame must not be blank)\n",
                         m.maxAbs);
            return 1;
        }
        return 0;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "keylight_consumer: %s\n", e.what());
        return 1;
    }
}
