#include "app/cli_common.h"
#include "app/commands.h"
#include "app/render_distributed.h"
#include "app/render_flags.h"
#include "common/error.h"
#include "common/image.h"
#include "common/params.h"
#include "common/progress.h"
#include "common/scene.h"
#include "common/storage.h"
#include "common/transfer_function.h"
#include "common/view_state.h"
#include "common/volume_io.h"
#include "host/memory_plan.h"
#include "host/renderer.h"
#include "reference/reference_renderer.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>
#include <sstream>
#include <tuple>
#include <utility>
#include <vector>

namespace keylight::cli {

namespace {

// The render flags (ParamFlags: shared with the Python module) and those of the command only.
struct RenderOptions : ParamFlags {
    std::string volume;
    std::string output;
    std::string floatOutput;
    bool force = false;
    std::string tf;
    std::string tfName;
    std::string window;
    std::string dims;
    std::string type;
    std::string spacing = "1,1,1";
    bool bigEndian = false;
    int sceneSize = 160;
    std::string backend = "opencl";
    int threads = 0;
    bool profile = false;
    bool noSkip = false;
    bool noLanes = false;
    bool distributed = false;
    std::string split = "auto";
    bool quiet = false;
    int turntable = 0;
    std::string lights;
    std::string view;
    std::string storage = "auto";
    std::string memoryLimit;
    DeviceFlags deviceFlags;
    CLI::App* cmd = nullptr;
    /// With --view, only flags given on the command line override the saved view.
    bool use(const char* flag) const { return view.empty() || cmd->count(flag) > 0; }
};

// "world (LPS) box [lo, hi] x ... x ..." and, for an oblique volume, its rotation.
std::string worldBoxText(const Volume& v) {
    const WorldBox b = worldBox(v);
    char text[256];
    std::snprintf(text, sizeof text, "world (%s) box [%g, %g] x [%g, %g] x [%g, %g]",
                  v.space.empty() ? "no space given" : v.space.c_str(), b.lo.x, b.hi.x, b.lo.y,
                  b.hi.y, b.lo.z, b.hi.z);
    std::string out = text;
    if (const double deg = obliqueDegrees(v); deg > 0.0) {
        std::snprintf(text, sizeof text, ", index axes oblique (up to %.3g degrees from x, y, z)",
                      deg);
        out += text;
    }
    return out;
}

// The volume with its window; for the OpenCL backend, uint8 / uint16 / int16 data stays in its
// own type in `typed` (uploaded as stored, host/device_data.h) and the Volume's f stays empty.
Volume loadVolume(const RenderOptions& o, std::optional<RawVolume>& typed) {
    if (o.volume.empty()) {
        if (o.sceneSize < 8 || o.sceneSize > 1024)
            throw InputError("--scene-size " + std::to_string(o.sceneSize) +
                             ": expected 8..1024 voxels per axis");
        std::fprintf(stderr, "keylight: no VOLUME given: rendering the built-in scene (%d^3)\n",
                     o.sceneSize);
        return makeBuiltinScene(o.sceneSize);
    }
    const std::optional<RawLayout> layout = parseRawLayout(o.dims, o.type, o.spacing, o.bigEndian);
    RawVolume raw = readVolume(o.volume, layout);
    const std::optional<glm::dvec2> window = parseWindow("--window", o.window);
    const bool keepTyped =
        o.backend != "reference" && (raw.type == VoxelType::UInt8 ||
                                     raw.type == VoxelType::UInt16 || raw.type == VoxelType::Int16);
    // The data is normalized to float on the host before upload (4 bytes per voxel): say so
    // instead of failing with bad_alloc where the host (or the --memory-limit cap) cannot hold it.
    const std::uint64_t floatBytes = std::uint64_t(raw.voxelCount()) * sizeof(float);
    const std::optional<std::uint64_t> available = hostMemAvailable(),
                                       cap = memoryLimit(o.memoryLimit);
    const bool capped = cap && (!available || *cap < *available);
    if (const auto usable = capped ? cap : available; !keepTyped && usable && floatBytes > *usable)
        throw InputError(o.volume + ": its " + std::to_string(raw.dims.x) + "x" +
                         std::to_string(raw.dims.y) + "x" + std::to_string(raw.dims.z) +
                         " voxels normalized to float need " + gib(floatBytes) +
                         " of host memory, but " + gib(*usable) +
                         (capped ? " is the memory limit (--memory-limit / KEYLIGHT_MEMORY_LIMIT)"
                                 : " is available (MemAvailable)") +
                         "; use a smaller or cropped volume");
    Volume volume = keepTyped ? normalizedWindow(raw, window) : normalize(raw, window);
    std::fprintf(stderr, "keylight: %s: %dx%dx%d %s, spacing %g,%g,%g, window [%g, %g]%s\n",
                 o.volume.c_str(), volume.dims.x, volume.dims.y, volume.dims.z,
                 voxelTypeName(raw.type), volume.spacing.x, volume.spacing.y, volume.spacing.z,
                 volume.windowLo, volume.windowHi,
                 volume.windowFromData ? " (data min..max; set with --window)" : "");
    if (!raw.space.empty())
        std::fprintf(stderr, "keylight: %s: %s\n", o.volume.c_str(), worldBoxText(volume).c_str());
    if (keepTyped)
        typed = std::move(raw);
    return volume;
}

// Frame i of a batch: NAME.png -> NAME_007.png (a single frame keeps the name).
std::filesystem::path frameName(const std::string& path, int index, int count) {
    if (path.empty() || count == 1)
        return path;
    const std::filesystem::path p(path);
    char suffix[16];
    std::snprintf(suffix, sizeof suffix, "_%03d", index);
    return p.parent_path() / (p.stem().string() + suffix + p.extension().string());
}

// The frames of one run: one, a turntable of the camera, or one per key-light direction. They
// share one Renderer, so only what changes between frames is recomputed (METHOD.md table).
std::vector<RenderParams> batchFrames(const RenderOptions& o, const RenderParams& base) {
    if (o.turntable > 0 && !o.lights.empty())
        throw InputError("--turntable and --lights cannot be combined");
    std::vector<RenderParams> frames;
    if (o.turntable > 0) {
        if (o.turntable > 100000)
            throw InputError("--turntable " + std::to_string(o.turntable) +
                             ": expected 1..100000 frames");
        for (int i = 0; i < o.turntable; ++i) {
            RenderParams p = base;
            p.camera.azimuthDeg = base.camera.azimuthDeg + 360.0 * i / o.turntable;
            frames.push_back(p);
        }
    } else if (!o.lights.empty()) {
        std::stringstream in(o.lights);
        std::string item;
        while (std::getline(in, item, ';')) {
            RenderParams p = base;
            p.keyLight.direction = parseVec3("--lights", item);
            if (!unitDirection(p.keyLight.direction))
                throw InputError("--lights '" + item + "': a direction must not be zero");
            frames.push_back(p);
        }
        if (frames.empty())
            throw InputError("--lights '" + o.lights + "': expected X,Y,Z;X,Y,Z;...");
    } else {
        frames.push_back(base);
    }
    return frames;
}

void printProfile(ClContext& ctx, double loadMs, double renderMs) {
    std::printf("device: %s [%s], sampling: %s\n", ctx.info().deviceName.c_str(),
                ctx.info().platformName.c_str(), ctx.usesImages() ? "image" : "buffer");
    std::printf("%-16s %9s %12s %14s\n", "kernel", "enqueues", "total ms", "ms/enqueue");
    double total = 0.0;
    for (const auto& [name, stat] : ctx.kernelStats()) {
        if (stat.step)
            continue;
        std::printf("%-16s %9llu %12.3f %14.4f\n", name.c_str(), (unsigned long long)stat.enqueues,
                    stat.totalMs, stat.totalMs / double(std::max<std::uint64_t>(stat.enqueues, 1)));
        total += stat.totalMs;
    }
    std::printf("%-16s %9s %12.3f\n", "all kernels", "", total);
    for (const auto& [name, stat] : ctx.kernelStats())
        if (stat.step)
            std::printf("%-16s %9llu   (host step)\n", name.c_str(),
                        (unsigned long long)stat.enqueues);
    std::printf("uploads: %llu (%.1f MiB); volume load %.1f ms; frame wall time %.1f ms "
                "(includes kernel builds: %zu programs)\n",
                (unsigned long long)ctx.uploads(), double(ctx.uploadBytes()) / (1 << 20), loadMs,
                renderMs, ctx.programs().builds());
}

// Device memory of the computed volumes in their stored formats (and the float copies kept to
// repack them), for the last frame's storage choice.
void printVolumeBytes(const Renderer& renderer, const RenderParams& p) {
    const Renderer::VolumeBytes b = renderer.volumeBytes();
    const auto mib = [](std::size_t bytes) { return double(bytes) / (1 << 20); };
    if (b.lightSampled)
        std::printf("light volume: %s %.2f MiB sampled, float working copy %.2f MiB\n",
                    storageName(p.lightStorage), mib(b.lightSampled), mib(b.lightFloat));
    if (b.shapeSampled)
        std::printf("g volume: %s %.2f MiB sampled, float working copy %.2f MiB\n",
                    storageName(p.shapeStorage), mib(b.shapeSampled), mib(b.shapeFloat));
}

// The storage the frames render with (host/memory_plan.h): the requested one where it fits;
// otherwise, with `--storage auto` and no explicit storage flags, the smallest change that fits,
// said in one line; else an InputError with the GiB needed and usable and the flags that fit.
MemoryPlan chooseStorage(const MemoryDemand& demand, const MemoryBudget& budget,
                         const RenderParams& p, bool fixed) {
    const StorageChoice requested{p.lightStorage, p.shapeStorage, p.light.scale, true};
    const double brightest =
        std::max({p.keyLight.intensity.x, p.keyLight.intensity.y, p.keyLight.intensity.z});
    const std::vector<StorageChoice> ladder = storageLadder(requested, brightest <= kHalfMax);
    const MemoryPlan asked = planMemory(demand, ladder[0]);
    std::optional<MemoryPlan> fitting;
    std::size_t step = 0;
    for (; step < ladder.size() && !fitting; ++step) {
        MemoryPlan plan = planMemory(demand, ladder[step]);
        if (plan.fits(budget))
            fitting = plan;
    }
    // Releasing the float working copies changes no image: allowed with fixed storage too.
    const bool sameStorage = fitting && fitting->choice.light == requested.light &&
                             fitting->choice.shape == requested.shape &&
                             fitting->choice.lightScale == requested.lightScale;
    if (fitting && (sameStorage || !fixed)) {
        if (!sameStorage)
            std::fprintf(stderr,
                         "keylight: --storage auto: %s needs %s, %s allows %s; rendering with "
                         "%s (plan peak %s; %s)\n",
                         choiceFlags(requested).c_str(), gib(asked.peak).c_str(),
                         budget.tightest().c_str(), gib(budget.usable()).c_str(),
                         choiceFlags(fitting->choice).c_str(), gib(fitting->peak).c_str(),
                         kAutoRule);
        return *fitting;
    }
    const std::string need = "the volumes need " + gib(asked.peak) + " (largest allocation " +
                             gib(asked.largest) + "), but " + gib(budget.usable()) +
                             " is usable (bound by " + budget.tightest() + "; largest allocation " +
                             gib(budget.maxAllocBytes) + ")";
    if (fitting)
        throw InputError("not enough memory for " + choiceFlags(requested) + ": " + need +
                         "; these flags would fit: " + choiceFlags(fitting->choice) +
                         " (or leave the storage flags out: --storage auto picks them)");
    const MemoryPlan smallest = planMemory(demand, ladder.back());
    throw InputError("not enough memory: " + need + "; even " + choiceFlags(ladder.back()) +
                     " needs " + gib(smallest.peak) +
                     "; use a smaller volume (or raise --memory-limit)");
}

void runRender(const RenderOptions& given) {
    // A saved view (keylight view's Ctrl+S) supplies volume, transfer function and parameters;
    // flags given on the command line override it.
    RenderOptions o = given;
    RenderParams base;
    std::optional<ViewState> view;
    if (!o.view.empty()) {
        view = loadView(o.view);
        base = view->params;
        if (o.volume.empty())
            o.volume = view->volume;
        if (o.tf.empty())
            o.tf = view->transferFunction;
    }
    using Clock = std::chrono::steady_clock;
    auto ms = [](Clock::time_point a, Clock::time_point b) {
        return std::chrono::duration<double, std::milli>(b - a).count();
    };
    if (o.output.empty() && o.floatOutput.empty())
        throw InputError("-o/--output: give an output PNG (or --float out.pfm)");
    if (!o.output.empty()) {
        auto ext = std::filesystem::path(o.output).extension().string();
        std::transform(ext.begin(), ext.end(), ext.begin(),
                       [](unsigned char ch) { return std::tolower(ch); });
        if (ext != ".png" && ext != ".pfm")
            throw InputError("-o '" + o.output + "': expected a .png or .pfm file name");
    }
    if (!o.floatOutput.empty() && std::filesystem::path(o.floatOutput).extension() != ".pfm")
        throw InputError("--float '" + o.floatOutput + "': expected a .pfm file name");
    // Defaults (or the --view file), then the flags: with --view only those given override it.
    const RenderParams params = makeParams(o, base, [&](const char* flag) { return o.use(flag); });
    std::vector<RenderParams> frames = batchFrames(o, params);
    const int count = int(frames.size());
    // Check every output before rendering anything, so a refusal leaves no partial batch.
    for (int i = 0; i < count; ++i)
        for (const auto& [flag, path] :
             {std::pair<std::string, std::string>{"-o", o.output}, {"--float", o.floatOutput}}) {
            if (path.empty())
                continue;
            const auto name = frameName(path, i, count);
            checkOutputPath(flag, name, o.force);
            std::error_code ec;
            if (!o.volume.empty() && std::filesystem::equivalent(name, o.volume, ec))
                throw InputError("output '" + name.string() +
                                 "' is the input volume; refusing to overwrite it");
        }
    if (o.distributed) { // every rank of `mpirun ... --distributed` gets here (host/distributed.h)
        if (o.backend != "opencl" || count != 1)
            throw InputError("--distributed renders one frame with the OpenCL backend (no "
                             "--backend reference, --turntable or --lights)");
        DistributedJob job;
        job.volume = o.volume;
        job.sceneSize = o.sceneSize;
        job.layout = parseRawLayout(o.dims, o.type, o.spacing, o.bigEndian);
        job.window = parseWindow("--window", o.window);
        job.tf = chooseTransferFunction(o.tf, o.tfName, o.volume);
        job.params = params;
        job.output = o.output;
        job.floatOutput = o.floatOutput;
        job.device = o.deviceFlags.device;
        job.memoryLimit = o.memoryLimit;
        job.splitAxis = o.split == "x" ? 0 : o.split == "y" ? 1 : o.split == "z" ? 2 : -1;
        job.lanes = !o.noLanes;
        job.quiet = o.quiet;
        job.profile = o.profile;
        runDistributed(job);
        return;
    }
    // Reading, decompressing, normalizing, the shape pre-pass and the light sweep report here.
    ConsoleProgress progress(progressStyleFor(stderr, o.quiet));
    const ProgressScope progressScope(&progress);
    const auto t0 = Clock::now();
    std::optional<RawVolume> typed;
    Volume volume = loadVolume(o, typed);
    if (view && o.volume == view->volume)
        if (const std::string why = orientationMismatch(*view, orientationOf(volume)); !why.empty())
            std::fprintf(stderr, "keylight: warning: %s: %s\n", o.view.c_str(), why.c_str());
    const TransferFunction tf = chooseTransferFunction(o.tf, o.tfName, o.volume);
    const auto t1 = Clock::now();

    std::shared_ptr<ClContext> ctx;
    std::unique_ptr<Renderer> renderer;
    std::optional<MemoryBudget> budget;
    std::optional<MemoryPlan> plan;
    std::vector<glm::vec4> table;
    if (o.backend == "reference") {
        if (params.lightStorage != Storage::Float || params.shapeStorage != Storage::Float)
            std::fprintf(stderr, "keylight: the reference renderer works in double precision and "
                                 "ignores --light-storage and --shape-storage\n");
    } else {
        ctx = openContext(o.deviceFlags.device, o.deviceFlags.samplingPath());
        // The memory plan, before anything is allocated on the device.
        budget = memoryBudget(ctx->info(), o.memoryLimit);
        const bool fixed = o.storage == "fixed" || o.cmd->count("--light-storage") > 0 ||
                           o.cmd->count("--shape-storage") > 0 || o.cmd->count("--light-scale") > 0;
        MemoryDemand demand = memoryDemand(volume.dims, ctx->usesImages(), frames);
        demand.lanes = !o.noLanes;
        demand.sliceCopies = sliceCopyAxes(volume.dims, volume.spacing, volume.orientation, frames);
        if (typed)
            if (const auto format = typedDataFormat(typed->type, volume.windowLo, volume.windowHi,
                                                    ctx->usesImages()))
                demand.dataBytesPerVoxel = format->bytesPerVoxel();
        if (typed && demand.dataBytesPerVoxel != 4) // released after the upload (typed.reset)
            creditUploadedFile(*budget, typed->bytes.size(), o.volume);
        plan = chooseStorage(demand, *budget, frames.front(), fixed);
        for (RenderParams& f : frames) {
            f.lightStorage = plan->choice.light;
            f.shapeStorage = plan->choice.shape;
            f.light.scale = plan->choice.lightScale;
        }
        renderer = typed ? std::make_unique<Renderer>(ctx, volume, *typed, tf)
                         : std::make_unique<Renderer>(ctx, volume, tf);
        typed.reset(); // the stored bytes are on the device
        // The Renderer holds what it needs on the device (and its brick grid): the host's float
        // copy of the data goes (4 bytes per voxel).
        std::vector<float>().swap(volume.f);
        renderer->setKeepFloatCopies(plan->choice.keepFloat);
        renderer->setEmptySpaceSkipping(!o.noSkip);
        renderer->setLaneSweep(!o.noLanes);
        renderer->setLaneRaycast(!o.noLanes);
    }
    for (int i = 0; i < count; ++i) {
        const auto f0 = Clock::now();
        const Image image = renderer ? renderer->render(frames[i])
                                     : reference::render(volume, tf, frames[i], o.threads);
        const auto f1 = Clock::now();
        for (float v : image.rgb)
            KEYLIGHT_CHECK(std::isfinite(v), "the rendered image has a non-finite pixel");
        const auto png = frameName(o.output, i, count), pfm = frameName(o.floatOutput, i, count);
        if (!png.empty())
            writeImage(png, image);
        if (!pfm.empty())
            writeImage(pfm, image);
        std::fprintf(stderr, "keylight: wrote %s%s%s (%dx%d, %s, %.1f ms)\n", png.c_str(),
                     png.empty() || pfm.empty() ? "" : " and ", pfm.c_str(), image.width,
                     image.height, modeName(frames[i].mode), ms(f0, f1));
    }
    const auto t2 = Clock::now();
    if (o.profile) {
        std::printf("volume: %s\n", worldBoxText(volume).c_str());
        if (ctx) {
            printProfile(*ctx, ms(t0, t1), ms(t1, t2));
            std::printf("%s", describePlan(*plan, *budget).c_str());
            printVolumeBytes(*renderer, frames.back());
        } else
            std::printf("reference renderer: volume load %.1f ms, %d frame(s) %.1f ms\n",
                        ms(t0, t1), count, ms(t1, t2));
    }
}

} // namespace

void addRenderCommand(CLI::App& app) {
    auto o = std::make_shared<RenderOptions>();
    auto* cmd = app.add_subcommand("render", "Render a volume (or the built-in scene) to an image");
    cmd->add_option("volume", o->volume,
                    "Volume file: .nrrd, .nhdr, .mhd, .mha, or raw with --dims/--type (none: the "
                    "built-in scene)");
    cmd->add_option("-o,--output", o->output,
                    "Output image, .png (8-bit, clamped) or .pfm (float)");
    cmd->add_option("--float", o->floatOutput, "Also write the float image to this .pfm");
    cmd->add_flag("-f,--force", o->force, "Overwrite existing output files");
    cmd->add_flag("-q,--quiet", o->quiet,
                  "No progress output (otherwise a bar on a terminal, a line per stage else)");
    cmd->add_option("--mode", o->mode, "GI, GI+L, GI+O, GI+L+O, LOCAL or RDRS10")
        ->capture_default_str();
    cmd->add_option("--light", o->light,
                    "Key light direction X,Y,Z (from the light into the scene, world axes)")
        ->capture_default_str();
    cmd->add_option("--light-intensity", o->lightIntensity, "Key light intensity R,G,B")
        ->capture_default_str();
    cmd->add_option("--camera", o->camera,
                    "Orbit camera AZ,EL,DIST (degrees, degrees, bounding-sphere radii)")
        ->capture_default_str();
    cmd->add_option("--fov", o->fov, "Vertical field of view in degrees")->capture_default_str();
    cmd->add_flag("--ortho", o->ortho, "Orthographic camera");
    cmd->add_option("--up", o->up, "World axis that points up: +x, -x, +y, -y, +z, -z")
        ->capture_default_str();
    cmd->add_option("--size", o->size, "Image size WxH")->capture_default_str();
    cmd->add_option("--tf", o->tf,
                    "Transfer function: ParaView preset JSON file or a built-in name "
                    "(default: by file name, else grey; scene for the built-in scene)");
    cmd->add_option("--tf-name", o->tfName, "Preset name inside a ParaView JSON file with several");
    cmd->add_option("--c", o->c, "Object-space factor c of S = clamp(g + c, 0, 1)")
        ->capture_default_str();
    cmd->add_option("--step", o->step, "Ray step in units of the smallest spacing")
        ->capture_default_str();
    cmd->add_option("--light-scale", o->lightScale,
                    "Light volume resolution per axis (1, 0.5, 0.25)")
        ->capture_default_str();
    cmd->add_option("--softness", o->softness, "Light blur sigma: 1 full 3x3 blur, 0 hard shadow")
        ->capture_default_str();
    cmd->add_option("--chroma", o->chroma, "Chromatic attenuation chi in [0, 1]")
        ->capture_default_str();
    cmd->add_option("--beta", o->beta, "RDRS10 scattered share beta in [0, 1]")
        ->capture_default_str();
    cmd->add_option("--axis-blend", o->axisBlend,
                    "Blend the light sweeps of the axes nearest the key light (on, off): no "
                    "popping where the sweep axis switches")
        ->capture_default_str();
    cmd->add_option("--phase-g", o->phaseG, "Henyey-Greenstein g of the phase function")
        ->capture_default_str();
    cmd->add_option("--ka", o->ka, "Fill light ambient k_a")->capture_default_str();
    cmd->add_option("--kd", o->kd, "Fill light diffuse k_d")->capture_default_str();
    cmd->add_option("--ks", o->ks, "Fill light specular k_s")->capture_default_str();
    cmd->add_option("--shininess", o->shininess, "Fill light specular exponent")
        ->capture_default_str();
    cmd->add_option("--fill-pos", o->fillPos, "Fill light position X,Y,Z (default: the camera)");
    cmd->add_option("--background", o->background, "Background R,G,B")->capture_default_str();
    cmd->add_option("--early-termination", o->earlyTermination,
                    "Stop a ray when its transmittance falls below this (0: never)")
        ->capture_default_str();
    cmd->add_option("--light-storage", o->lightStorage,
                    "Light volume storage the ray cast samples: float, half or 8bit (L / I)")
        ->capture_default_str();
    cmd->add_option("--shape-storage", o->shapeStorage,
                    "g volume storage the ray cast samples: float, half or 8bit (over g's own "
                    "min..max)")
        ->capture_default_str();
    cmd->add_option("--integration", o->integration,
                    "Ray integration: riemann (one classified sample per step), preintegrated "
                    "(the segment between samples with self-attenuation, cues at its opacity "
                    "centroid: METHOD M24 extended, docs/model.md) or split (the same through "
                    "the data at each segment's midpoint, S per half, the ray's first segment "
                    "from the box entry and its last to the box exit). split-box: the same as "
                    "split (its former name)")
        ->capture_default_str();
    cmd->add_option("--window", o->window,
                    "Data window LO,HI mapped to [0, 1] (default: uint8 0,255 unless it "
                    "holds at most 16 values, else the data's min,max)");
    cmd->add_option("--dims", o->dims, "Raw file dimensions X,Y,Z");
    cmd->add_option("--type", o->type,
                    "Raw voxel type: int8, uint8, int16, uint16, int32, uint32, float32, float64");
    cmd->add_option("--spacing", o->spacing, "Raw voxel spacing X,Y,Z")->capture_default_str();
    cmd->add_flag("--big-endian", o->bigEndian, "Raw file is big-endian");
    cmd->add_option("--scene-size", o->sceneSize, "Built-in scene resolution per axis")
        ->capture_default_str();
    cmd->add_option("--backend", o->backend, "opencl, or reference (the CPU reference renderer)")
        ->check(CLI::IsMember({"opencl", "reference"}))
        ->capture_default_str();
    cmd->add_option("--threads", o->threads, "Threads of the reference renderer (0: all)");
    cmd->add_option("--view", o->view,
                    "A view saved by `keylight view` (Ctrl+S): volume, transfer function and "
                    "every parameter; flags given as well override it");
    cmd->add_flag("--profile", o->profile,
                  "Print time per kernel from OpenCL profiling events, and the memory plan");
    cmd->add_option("--storage", o->storage,
                    "auto: where the volumes do not fit, take the smallest change that does (8-bit "
                    "g, half light, a coarser light scale) and say so; fixed: fail instead "
                    "(explicit --light-storage, --shape-storage or --light-scale fix them too)")
        ->check(CLI::IsMember({"auto", "fixed"}))
        ->capture_default_str();
    cmd->add_option("--memory-limit", o->memoryLimit,
                    "Cap on the memory the device volumes may use, e.g. 2G or 512M (default "
                    "$KEYLIGHT_MEMORY_LIMIT; the device's and, on CPU devices, the host's "
                    "available memory bound it anyway; with --distributed: per rank, its host "
                    "memory included)");
    cmd->add_option("--turntable", o->turntable,
                    "Render N frames orbiting the camera by 360/N degrees each (NAME_000.png ...)");
    cmd->add_option(
        "--lights", o->lights,
        "Render one frame per key-light direction 'X,Y,Z;X,Y,Z;...' (NAME_000.png ...)");
    cmd->add_flag("--no-skip", o->noSkip,
                  "Disable empty-space skipping (same image, slower; for comparisons)");
    cmd->add_flag("--no-lanes", o->noLanes,
                  "Light sweep and ray cast with one cell or ray per work-item instead of eight "
                  "lanes (CPU devices; for comparisons)");
    cmd->add_flag("--distributed", o->distributed,
                  "Render on the ranks of mpirun (MPI + IceT): each reads and renders a slab of "
                  "the volume (--split), rank 0 writes the image");
    cmd->add_option("--split", o->split,
                    "--distributed: the axis the volume is cut along (auto: the one the key light "
                    "crosses least, so its main sweep runs on every rank at once)")
        ->check(CLI::IsMember({"auto", "x", "y", "z"}))
        ->capture_default_str();
    o->deviceFlags.add(*cmd);
    o->cmd = cmd;
    cmd->callback([o] { runRender(*o); });
}

} // namespace keylight::cli
