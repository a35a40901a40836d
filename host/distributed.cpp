#include "host/distributed.h"

#include "common/error.h"
#include "common/image.h"
#include "common/scene.h"
#include "common/volume.h"
#include "host/cl_error.h"
#include "host/device.h"
#include "host/light_volume.h"
#include "host/memory_plan.h"
#include "host/preintegration.h"
#include "host/raycast.h"
#include "host/shape_volume.h"

#include <IceT.h>
#include <IceTMPI.h>
#include <algorithm>
#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <fstream>
#include <functional>
#include <mpi.h>
#include <new>
#include <sstream>
#include <sys/resource.h>
#include <unistd.h>

namespace keylight {

Slab slabOf(int nz, int rank, int ranks, int ghost) {
    const int base = nz / ranks, extra = nz % ranks;
    Slab s;
    s.z0 = rank * base + std::min(rank, extra);
    s.z1 = s.z0 + base + (rank < extra ? 1 : 0);
    s.lo = std::max(0, s.z0 - ghost);
    s.hi = std::min(nz, s.z1 + ghost);
    return s;
}

std::vector<int> slabOrder(const std::vector<Slab>& slabs, double eyeVoxelZ, double forwardZ,
                           bool orthographic) {
    const int n = int(slabs.size());
    std::vector<int> order;
    if (orthographic) {
        for (int i = 0; i < n; ++i)
            order.push_back(forwardZ < 0.0 ? n - 1 - i : i);
        return order;
    }
    int eye = 0; // the slab whose z range holds the eye (clamped to the first or last)
    while (eye + 1 < n && eyeVoxelZ >= double(slabs[eye].z1))
        ++eye;
    order.push_back(eye);
    for (int i = eye - 1; i >= 0; --i)
        order.push_back(i);
    for (int i = eye + 1; i < n; ++i)
        order.push_back(i);
    return order;
}

bool startedByMpiLauncher() {
    for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMI_RANK", "PMIX_RANK"})
        if (std::getenv(name))
            return true;
    return false;
}

namespace {

// Times (seconds) and bytes of one rank, gathered to rank 0 for --profile.
struct RankStats {
    double setup = 0, shape = 0, light = 0, lightIdle = 0, raycast = 0, rayWait = 0, composite = 0,
           total = 0;
    double deviceBytes = 0, hostBytes = 0, peakRss = 0, readRss = 0, slices = 0;
};
constexpr int kStatCount = sizeof(RankStats) / sizeof(double);

struct World {
    int rank = 0, size = 1;
};

[[noreturn]] void abortWith(const World& w, const std::string& message) {
    std::fprintf(stderr, "keylight: rank %d of %d: %s\n", w.rank, w.size, message.c_str());
    std::fflush(stderr);
    MPI_Abort(MPI_COMM_WORLD, 1);
    std::abort(); // not reached
}

// Collective: every rank passes its error ("" if none). If any failed, the lowest failing rank
// prints its message and aborts every rank; the others wait in the barrier until it does.
void agree(const World& w, const std::string& error) {
    int mine = error.empty() ? INT_MAX : w.rank, first = INT_MAX;
    MPI_Allreduce(&mine, &first, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
    if (first == INT_MAX)
        return;
    if (first == w.rank)
        abortWith(w, error);
    MPI_Barrier(MPI_COMM_WORLD); // never completes: rank `first` aborts
    std::abort();
}

bool hostBigEndian() {
    const std::uint16_t one = 1;
    return *reinterpret_cast<const std::uint8_t*>(&one) == 0;
}

// v with components `axis` and z swapped (its own inverse): the frame the ranks work in, whose z
// is the split axis.
template <class V> V swapAxis(V v, int axis) {
    std::swap(v[axis], v[2]);
    return v;
}

// The voxels of a box of dims n (x fastest, T each) with axes `axis` and z swapped, in 32 x 32
// tiles of the two swapped axes (one side of a transpose is strided: tiles keep it in cache).
template <class T> void swapTiles(const T* src, T* out, glm::ivec3 n, int axis) {
    const glm::ivec3 m = swapAxis(n, axis);
    const std::size_t sn[3] = {1, std::size_t(n.x), std::size_t(n.x) * n.y};
    const std::size_t sm[3] = {1, std::size_t(m.x), std::size_t(m.x) * m.y};
    const int other = 1 - axis; // 0 or 1 (axis is 0 or 1): the axis that stays
    constexpr int tile = 32;
    for (int o = 0; o < m[other]; ++o)
        for (int z0 = 0; z0 < m.z; z0 += tile)
            for (int a0 = 0; a0 < m[axis]; a0 += tile)
                for (int z = z0; z < std::min(z0 + tile, m.z); ++z)
                    for (int a = a0; a < std::min(a0 + tile, m[axis]); ++a)
                        // out (a on `axis`, o, z) = src (z on `axis`, o, a on z)
                        out[a * sm[axis] + o * sm[other] + z * sm[2]] =
                            src[z * sn[axis] + o * sn[other] + a * sn[2]];
}

std::vector<std::uint8_t> swapVoxels(std::vector<std::uint8_t>&& src, glm::ivec3 n, int axis,
                                     std::size_t size) {
    if (axis == 2)
        return std::move(src);
    std::vector<std::uint8_t> out(src.size());
    const auto run = [&](auto* type) {
        using T = std::remove_pointer_t<decltype(type)>;
        swapTiles(reinterpret_cast<const T*>(src.data()), reinterpret_cast<T*>(out.data()), n,
                  axis);
    };
    switch (size) {
    case 1:
        run((std::uint8_t*)nullptr);
        break;
    case 2:
        run((std::uint16_t*)nullptr);
        break;
    case 4:
        run((std::uint32_t*)nullptr);
        break;
    default:
        run((std::uint64_t*)nullptr);
        break;
    }
    return out;
}

// Slices [lo, hi) along `axis` of a headerless raw file, and nothing else of it, in the frame
// with `axis` and z swapped.
RawVolume readRawPart(const std::string& path, const RawLayout& layout, int axis, int lo, int hi) {
    const std::uint64_t vs = voxelSize(layout.type);
    const glm::ivec3 n = layout.dims;
    const std::uint64_t slice = std::uint64_t(n.x) * std::uint64_t(n.y) * vs;
    const std::uint64_t total = slice * std::uint64_t(n.z);
    std::error_code ec;
    const std::uint64_t size = std::filesystem::file_size(path, ec);
    if (ec)
        throw InputError("'" + path + "': cannot read: " + ec.message());
    if (size > total)
        throw InputError("'" + path + "': " + std::to_string(size) + " bytes, more than the " +
                         std::to_string(total) + " that --dims and --type give");
    const char* names = "xyz";
    // Along z a part is slices lo..hi-1; along x or y it spans the file up to its last slice.
    const std::uint64_t need = axis == 2 ? slice * std::uint64_t(hi) : total;
    if (size < need)
        throw InputError("'" + path + "': " + std::to_string(size) + " bytes; this rank's part " +
                         names[axis] + " " + std::to_string(lo) + ".." + std::to_string(hi - 1) +
                         " needs " + std::to_string(need) + " (the whole volume " +
                         std::to_string(total) + ")");
    glm::ivec3 box = n;
    box[axis] = hi - lo;
    std::vector<std::uint8_t> bytes(std::uint64_t(box.x) * box.y * box.z * vs);
    // pread: a part along x is one short run per row, too many for a stream's seeks.
    const int fd = ::open(path.c_str(), O_RDONLY);
    if (fd < 0)
        throw InputError("'" + path + "': cannot open: " + std::strerror(errno));
    bool ok = true;
    auto read = [&](std::uint64_t offset, std::uint8_t* out, std::uint64_t count) {
        while (ok && count > 0) {
            const ssize_t got = ::pread(fd, out, std::size_t(count), off_t(offset));
            ok = got > 0;
            if (ok) {
                out += got;
                offset += std::uint64_t(got);
                count -= std::uint64_t(got);
            }
        }
    };
    if (axis == 2) { // one run
        read(slice * std::uint64_t(lo), bytes.data(), bytes.size());
    } else if (axis == 1) { // one run of rows per slice
        const std::uint64_t run = std::uint64_t(box.y) * n.x * vs;
        for (int z = 0; z < n.z; ++z)
            read(slice * z + std::uint64_t(lo) * n.x * vs, &bytes[run * z], run);
    } else { // one run of x per row
        const std::uint64_t run = std::uint64_t(box.x) * vs;
        for (int z = 0; z < n.z; ++z)
            for (int y = 0; y < n.y; ++y)
                read(slice * z + (std::uint64_t(y) * n.x + std::uint64_t(lo)) * vs,
                     &bytes[run * (std::uint64_t(z) * n.y + y)], run);
    }
    ::close(fd);
    if (!ok)
        throw InputError("'" + path + "': reading its part " + std::string(1, names[axis]) + " " +
                         std::to_string(lo) + ".." + std::to_string(hi - 1) + " failed");
    if (layout.bigEndian != hostBigEndian() && vs > 1)
        for (std::size_t i = 0; i < bytes.size(); i += vs)
            std::reverse(bytes.begin() + std::ptrdiff_t(i), bytes.begin() + std::ptrdiff_t(i + vs));
    RawVolume raw;
    raw.dims = swapAxis(box, axis);
    raw.spacing = swapAxis(layout.spacing, axis);
    raw.type = layout.type;
    raw.source = path;
    raw.bytes = swapVoxels(std::move(bytes), box, axis, vs);
    return raw;
}

// The global window of docs/model.md "Data values and windows" from every rank's own slices
// (collective): min..max, or for uint8 /255 unless it holds 2..kFewValues distinct values.
glm::dvec2 globalWindow(VoxelType type, const RawVolume& part, std::size_t ownFirst,
                        std::size_t ownCount, std::string& error, bool& fromData) {
    // `type` is the layout's: a rank whose read failed holds no part but takes the same branch.
    if (type == VoxelType::UInt8) {
        unsigned char seen[256] = {0}, all[256] = {0};
        if (error.empty())
            for (std::size_t i = ownFirst; i < ownFirst + ownCount; ++i)
                seen[part.bytes[i]] = 1;
        MPI_Allreduce(seen, all, 256, MPI_UNSIGNED_CHAR, MPI_BOR, MPI_COMM_WORLD);
        int count = 0, lo = 256, hi = -1;
        for (int v = 0; v < 256; ++v)
            if (all[v]) {
                ++count;
                lo = std::min(lo, v);
                hi = std::max(hi, v);
            }
        fromData = count >= 2 && count <= kFewValues;
        return fromData ? glm::dvec2(lo, hi) : glm::dvec2(0.0, 255.0);
    }
    double mm[2] = {INFINITY, INFINITY}; // min, -max
    if (error.empty())
        for (std::size_t i = ownFirst; i < ownFirst + ownCount; ++i) {
            const double v = part.value(i);
            if (!std::isfinite(v)) {
                const std::size_t nx = std::size_t(part.dims.x), ny = std::size_t(part.dims.y);
                std::ostringstream msg;
                msg << "'" << part.source << "': a voxel of z slice (part-local) " << i / (nx * ny)
                    << " is " << (std::isnan(v) ? "NaN" : "infinite")
                    << "; float volumes must hold finite values only";
                error = msg.str();
                break;
            }
            mm[0] = std::min(mm[0], v);
            mm[1] = std::min(mm[1], -v);
        }
    double out[2];
    MPI_Allreduce(mm, out, 2, MPI_DOUBLE, MPI_MIN, MPI_COMM_WORLD);
    fromData = true;
    double lo = out[0], hi = -out[1];
    if (!(lo < hi))
        hi = lo + 1.0;
    return {lo, hi};
}

// Slices [lo, hi) along `axis` of a whole volume, in the frame with `axis` and z swapped.
Volume cropSlices(const Volume& v, int axis, int lo, int hi) {
    Volume out;
    const glm::ivec3 m = swapAxis(v.dims, axis);
    out.dims = {m.x, m.y, hi - lo};
    out.spacing = swapAxis(v.spacing, axis);
    out.windowLo = v.windowLo;
    out.windowHi = v.windowHi;
    out.windowFromData = v.windowFromData;
    out.name = v.name;
    out.f.resize(std::size_t(m.x) * m.y * (hi - lo));
    std::size_t i = 0;
    for (int z = lo; z < hi; ++z)
        for (int y = 0; y < m.y; ++y)
            for (int x = 0; x < m.x; ++x) {
                const glm::ivec3 o = swapAxis(glm::ivec3(x, y, z), axis);
                out.f[i++] = v.at(o.x, o.y, o.z);
            }
    return out;
}

} // namespace

int splitAxisFor(glm::dvec3 direction, glm::dvec3 spacing) {
    const glm::dvec3 w = glm::abs(direction) / spacing; // index-space light direction (scale 1)
    int axis = 2;
    for (int i = 0; i < 2; ++i)
        if (w[i] < w[axis])
            axis = i;
    return axis;
}

namespace {

// This rank's slab (with ghosts) of the normalized volume, and the global dims, in the frame
// whose z is the split axis (`axis` of the file swapped with z). Collective.
struct Part {
    Volume volume; ///< slices [slab.lo, slab.hi)
    glm::ivec3 dims{0};
    Slab slab;
    int axis = 2;                ///< the split axis of the file's (world) frame
    glm::dmat3 orientation{1.0}; ///< the volume's index-to-world rotation (Volume::orientation)
    std::string error;
    double readRss = 0; ///< peak RSS after reading (bytes), before the OpenCL runtime loads
};

Part readPart(const World& w, const DistributedJob& job) {
    Part part;
    auto split = [&](glm::ivec3 dims, glm::dvec3 spacing) {
        part.axis =
            job.splitAxis >= 0
                ? job.splitAxis
                : splitAxisFor(glm::transpose(part.orientation) * job.params.keyLight.direction,
                               spacing);
        part.dims = swapAxis(dims, part.axis);
        if (part.dims.z / w.size < kGhost)
            throw InputError("'" + job.volume + "' has " + std::to_string(part.dims.z) +
                             " slices along " + std::string(1, "xyz"[part.axis]) +
                             " (the split axis); " + std::to_string(w.size) +
                             " ranks need at least " + std::to_string(kGhost) + " each");
        part.slab = slabOf(part.dims.z, w.rank, w.size);
    };
    VoxelType type = job.layout ? job.layout->type : VoxelType::UInt8;
    try {
        if (job.volume.empty()) { // the built-in scene: generated, then cropped
            const Volume all = makeBuiltinScene(job.sceneSize);
            split(all.dims, all.spacing);
            part.volume = cropSlices(all, part.axis, part.slab.lo, part.slab.hi);
        } else if (job.layout) { // raw: only this rank's slices are read
            split(job.layout->dims, job.layout->spacing);
        } else { // NRRD and MetaImage: the header, then only this rank's slices
            const RawVolume header = readVolumeHeader(job.volume);
            part.orientation = header.orientation;
            type = header.type;
            split(header.dims, header.spacing);
        }
    } catch (const std::bad_alloc&) {
        part.error = "out of memory reading the volume";
    } catch (const std::exception& e) {
        part.error = e.what();
    }
    if (job.volume.empty()) {
        agree(w, part.error);
        return part;
    }
    // A header's type decides the window's reductions below: every rank must know it.
    if (!job.layout)
        agree(w, part.error);
    // Every rank reaches the window's reductions, even one that failed.
    RawVolume raw;
    try {
        if (part.error.empty() && job.layout) {
            raw = readRawPart(job.volume, *job.layout, part.axis, part.slab.lo, part.slab.hi);
        } else if (part.error.empty()) { // in the frame with the split axis and z swapped
            raw = readVolumePart(job.volume, part.axis, part.slab.lo, part.slab.hi);
            const glm::ivec3 box = raw.dims;
            raw.bytes = swapVoxels(std::move(raw.bytes), box, part.axis, voxelSize(raw.type));
            raw.dims = swapAxis(box, part.axis);
            raw.spacing = swapAxis(raw.spacing, part.axis);
        }
    } catch (const std::bad_alloc&) {
        part.error = "out of memory reading its slices";
    } catch (const std::exception& e) {
        part.error = e.what();
    }
    const std::size_t slice = std::size_t(part.dims.x) * std::size_t(part.dims.y);
    const std::size_t first = part.error.empty() ? slice * (part.slab.z0 - part.slab.lo) : 0;
    const std::size_t count = part.error.empty() ? slice * (part.slab.z1 - part.slab.z0) : 0;
    bool fromData = false;
    glm::dvec2 window{0.0, 1.0};
    if (job.window)
        window = *job.window;
    else
        window = globalWindow(type, raw, first, count, part.error, fromData);
    try {
        if (part.error.empty()) {
            part.volume = normalize(raw, window);
            part.volume.windowFromData = fromData;
        }
    } catch (const std::exception& e) {
        part.error = e.what();
    }
    agree(w, part.error);
    struct rusage ru {};
    getrusage(RUSAGE_SELF, &ru);
    part.readRss = double(ru.ru_maxrss) * 1024.0;
    return part;
}

double seconds() {
    return MPI_Wtime();
}

// The sweep's plan for this rank's slab: the global plan (axis, offsets, weights, path ratio
// from the global grid, so every rank has the same numbers) with the local grid's sizes.
SweepPlan localPlan(const SweepPlan& global, glm::ivec3 local) {
    SweepPlan p = global;
    p.lightDims = local;
    p.firstSlice = p.direction > 0 ? 0 : local[p.axisK] - 1;
    LightParams& lp = p.params;
    lp.dims = {{local.x, local.y, local.z, lp.dims.s[3]}};
    lp.lightDims = {{local.x, local.y, local.z, 0}};
    lp.slice = {{local[p.axisU], local[p.axisV], 0, 0}};
    const glm::ivec3 s = xFastestStrides(local); // the rank's light, x fastest
    lp.lightStride = {{s.x, s.y, s.z, 0}};
    return p;
}

class DistributedRender {
public:
    DistributedRender(const World& w, const DistributedJob& job, Part&& part)
        : w_(w), job_(job), part_(std::move(part)), params_(job.params) {
        // Everything below works in the frame whose z is the split axis: the world vectors are
        // swapped like the volume's axes (dot products, lengths and the image do not change).
        // An oblique volume's world vectors are first turned into its box's frame, as
        // makeRaycastParams and the Renderer's light do (docs/model.md "World space").
        const glm::dmat3 toBox = glm::transpose(part_.orientation);
        auto toPart = [&](glm::dvec3 v) { return swapAxis(toBox * v, part_.axis); };
        params_.keyLight.direction = toPart(params_.keyLight.direction);
        if (params_.fill.position)
            params_.fill.position = toPart(*params_.fill.position);
        const glm::dvec3 extent = glm::dvec3(part_.dims) * part_.volume.spacing;
        frame_ = cameraFrame(params_.camera, swapAxis(extent, part_.axis)); // the world's
        frame_.eye = toPart(frame_.eye);
        frame_.forward = toPart(frame_.forward);
        frame_.right = toPart(frame_.right);
        frame_.up = toPart(frame_.up);
    }

    void run() {
        // Collective, like reading: a device that cannot be opened or cannot hold the part gives
        // one message (the lowest such rank's) however many ranks it concerns.
        local_ = part_.volume.dims;
        const Cues cues = cuesOf(params_.mode);
        const std::size_t voxels = std::size_t(local_.x) * local_.y * local_.z;
        std::string error;
        try {
            ctx_ = openContext(job_.device, SamplingPath::Buffer);
            checkMemory(cues, voxels);
        } catch (const std::exception& e) {
            error = e.what();
        }
        agree(w_, error);
        data_ = allocate(voxels * sizeof(float), "its slab of the data");
        upload(data_, part_.volume.f.data(), voxels * sizeof(float));
        table_ = job_.tf.table(kTransferTableSize, {part_.volume.windowLo, part_.volume.windowHi});
        transfer_ = allocate(table_.size() * sizeof(cl_float4), "the transfer table");
        upload(transfer_, table_.data(), table_.size() * sizeof(cl_float4));
        dummy_ = allocate(16, "a placeholder");
        stats_.hostBytes = double(part_.volume.f.size() * sizeof(float));
        stats_.slices = part_.slab.z1 - part_.slab.z0;
        ctx_->finish();
        stats_.setup = seconds() - start_; // MPI start, reading, opening the device, uploads

        double t = seconds();
        if (cues.object) {
            shape_ = allocate(voxels * sizeof(float), "its g volume");
            ShapeFilterKernel filter(*ctx_);
            filter(data_, shape_, local_);
            ctx_->finish();
        }
        stats_.shape = seconds() - t;

        t = seconds();
        if (cues.lightVolume)
            sweepLight(cues.rdrs10);
        ctx_->finish();
        stats_.light = seconds() - t;

        t = seconds();
        std::vector<cl_float4> pixels = raycast(cues);
        stats_.raycast = seconds() - t;

        composite(pixels);
        stats_.total = seconds() - start_;
        struct rusage ru {};
        getrusage(RUSAGE_SELF, &ru);
        stats_.peakRss = double(ru.ru_maxrss) * 1024.0;
        stats_.readRss = part_.readRss;
        report();
    }

    double start_ = seconds();

private:
    // What this rank will allocate on its device, against the device's limits: a part that does
    // not fit is refused with the numbers before anything runs (a device that fails an
    // allocation later reports CL_MEM_OBJECT_ALLOCATION_FAILURE, which ends the run too).
    // The rank's real needs, before anything is allocated: every device buffer (against the
    // device's sizes) and, with the host memory the rank holds or will hold (its slab of f, the
    // image and IceT's buffers; on a CPU device the device buffers too), against the cap
    // (--memory-limit / KEYLIGHT_MEMORY_LIMIT, per rank), the host's MemAvailable and the
    // address-space limit (RLIMIT_AS, `ulimit -v`): a rank that would run out says so here,
    // collectively, instead of failing inside the OpenCL runtime (PoCL asserts; exit 134).
    void checkMemory(const Cues& cues, std::size_t voxels) const {
        const std::size_t slot = LightPropagationKernels::slotBytes(local_);
        const std::size_t pixels = std::size_t(params_.width) * params_.height;
        std::vector<std::pair<const char*, std::size_t>> parts = {{"data", voxels * 4},
                                                                  {"image", pixels * 16}};
        if (cues.object)
            parts.push_back({"g volume", voxels * 4});
        if (params_.integration != Integration::Riemann)
            parts.push_back({"pre-integration table", std::size_t(kSegmentTableSize) *
                                                          kSegmentTableSize * kSegmentEntryFloats *
                                                          sizeof(float)});
        if (cues.lightVolume) {
            parts.push_back({"light volume", voxels * 16});
            parts.push_back({"light ring", LightPropagationKernels::kRingSlots * slot});
            parts.push_back({"light product slice", slot});
            parts.push_back({"y-fastest data copy", voxels * 4}); // where a sweep runs along x
        }
        std::size_t device = 0;
        const DeviceInfo& d = ctx_->info();
        const auto mib = [](std::size_t b) {
            char text[32];
            std::snprintf(text, sizeof text, "%.1f MiB", double(b) / 1048576.0);
            return std::string(text);
        };
        for (const auto& [what, bytes] : parts) {
            device += bytes;
            if (d.maxAllocBytes && bytes > d.maxAllocBytes)
                throw Error("out of device memory: its " + std::string(what) + " needs " +
                            mib(bytes) + ", more than one allocation on '" + d.deviceName +
                            "' may hold (" + mib(d.maxAllocBytes) + "); use more ranks");
        }
        if (d.globalMemBytes && device > d.globalMemBytes)
            throw Error("out of device memory: its part needs " + mib(device) + ", '" +
                        d.deviceName + "' has " + mib(d.globalMemBytes) + "; use more ranks");
        // Host: f (held), the read-back image, IceT's colour buffers (about 3 images).
        const std::size_t held = part_.volume.f.size() * sizeof(float);
        const std::size_t host = held + 4 * pixels * 16 + (d.isGpu ? 0 : device);
        const std::string what = "its part needs " + mib(host) + " of host memory (" +
                                 (d.isGpu ? "" : mib(device) + " of device buffers, ") + mib(held) +
                                 " for its slab of f, " + mib(4 * pixels * 16) +
                                 " for the image and IceT)";
        const MemoryBudget budget = memoryBudget(d, job_.memoryLimit);
        if (budget.limit && host > *budget.limit)
            throw Error("out of memory: " + what + ", more than the memory limit of " +
                        mib(*budget.limit) +
                        " per rank (--memory-limit / KEYLIGHT_MEMORY_LIMIT); use more ranks");
        if (budget.hostAvailable && !d.isGpu && device > *budget.hostAvailable)
            throw Error("out of memory: " + what + ", more than the host's available " +
                        mib(*budget.hostAvailable) + " (MemAvailable); use more ranks");
        struct rlimit as {};
        if (getrlimit(RLIMIT_AS, &as) == 0 && as.rlim_cur != RLIM_INFINITY) {
            // Address space already mapped (the OpenCL runtime and its compiler included), what
            // is still to come, and a reserve for the kernels' builds and the runtime's threads.
            const std::size_t mapped = mappedBytes();
            const std::size_t reserve = std::size_t(256) << 20;
            const std::size_t toCome = (host - held) + reserve;
            if (mapped + toCome > as.rlim_cur)
                throw Error("out of memory: " + what + "; with the " + mib(mapped) +
                            " already mapped and a reserve of " + mib(reserve) +
                            " for the OpenCL runtime it exceeds the address-space limit of " +
                            mib(as.rlim_cur) + " (RLIMIT_AS, ulimit -v); use more ranks");
        }
    }

    // VmSize of /proc/self/status in bytes (0 where it cannot be read).
    static std::size_t mappedBytes() {
        std::ifstream in("/proc/self/status");
        for (std::string line; std::getline(in, line);)
            if (line.rfind("VmSize:", 0) == 0)
                return std::size_t(std::strtoull(line.c_str() + 7, nullptr, 10)) << 10;
        return 0;
    }

    cl::Buffer allocate(std::size_t bytes, const std::string& what) {
        cl::Buffer b;
        withClErrors("allocating " + what, [&] {
            b = cl::Buffer(ctx_->context(), CL_MEM_READ_WRITE, std::max<std::size_t>(bytes, 16));
        });
        stats_.deviceBytes += double(bytes);
        return b;
    }
    void upload(const cl::Buffer& b, const void* src, std::size_t bytes) {
        withClErrors("uploading",
                     [&] { ctx_->queue().enqueueWriteBuffer(b, CL_TRUE, 0, bytes, src); });
        ctx_->countUpload(bytes);
    }

    void sweepLight(bool rdrs10) {
        const glm::ivec3 n = part_.dims, m = local_;
        const std::vector<SweepPlan> plans = planSweeps(n, part_.volume.spacing, params_.keyLight,
                                                        params_.light, kTransferTableSize);
        const std::size_t cells = std::size_t(m.x) * m.y * m.z;
        light_ = allocate(cells * sizeof(cl_float4), "its light volume");
        const std::size_t slot = LightPropagationKernels::slotBytes(m);
        ring_ = allocate(LightPropagationKernels::kRingSlots * slot, "its light slice ring");
        product_ = allocate(slot, "its light product slice");
        const int lanes =
            job_.lanes && !ctx_->info().isGpu ? LightPropagationKernels::kCpuLanes : 1;
        LightPropagationKernels kernels(*ctx_, rdrs10, false, lanes);
        std::optional<cl::Buffer> transposed;
        for (std::size_t i = 0; i < plans.size(); ++i) {
            const SweepPlan plan = localPlan(plans[i], m);
            const cl::Buffer* slices = &data_;
            if (plan.axisK == 0) {
                if (!transposed) {
                    transposed = allocate(cells * sizeof(float), "its y-fastest data copy");
                    kernels.transpose(data_, m, *transposed, 1);
                }
                slices = &*transposed;
            }
            SweepBoundary boundary;
            std::vector<float> entry;
            if (plan.axisK == 2)
                alongSplit(plan, int(i), entry, boundary);
            else
                acrossSplit(plan, int(i), boundary);
            kernels.sweep(plan, i > 0, data_, slices, transfer_, clearEnds(table_), dummy_,
                          glm::ivec3(1), ring_, product_, light_, boundary);
        }
    }

    // Planar rows [row, row + rows) of the four planes of a ring slot, to or from `host`
    // (4 * rows * m_u floats).
    void slotRows(const SweepPlan& plan, int slot, int row, int rows, float* host, bool write) {
        const std::size_t mu = std::size_t(plan.params.slice.s[0]),
                          mv = std::size_t(plan.params.slice.s[1]);
        const std::size_t stride = mu * mv + LightPropagationKernels::kSlicePadding;
        const std::size_t count = std::size_t(rows) * mu;
        withClErrors("the light slice's boundary rows", [&] {
            for (int c = 0; c < 4; ++c) {
                const std::size_t offset =
                    ((std::size_t(slot) * 4 + std::size_t(c)) * stride + std::size_t(row) * mu) *
                    sizeof(float);
                if (write)
                    ctx_->queue().enqueueWriteBuffer(ring_, CL_TRUE, offset, count * sizeof(float),
                                                     host + c * count);
                else
                    ctx_->queue().enqueueReadBuffer(ring_, CL_TRUE, offset, count * sizeof(float),
                                                    host + c * count);
            }
        });
    }

    // Sweep along z, the split axis: the entry slice comes from the rank upstream, and the slice
    // where the rank downstream starts (its first ghost layer) goes to it when it is computed.
    void alongSplit(const SweepPlan& plan, int tag, std::vector<float>& entry,
                    SweepBoundary& boundary) {
        const int dir = plan.direction;
        const int up = w_.rank - dir, down = w_.rank + dir;
        const int mu = plan.params.slice.s[0], mv = plan.params.slice.s[1];
        const std::size_t floats = 4 * std::size_t(mu) * std::size_t(mv);
        if (up >= 0 && up < w_.size) {
            entry.resize(floats);
            const double t = seconds();
            MPI_Recv(entry.data(), int(floats), MPI_FLOAT, up, tag, MPI_COMM_WORLD,
                     MPI_STATUS_IGNORE);
            stats_.lightIdle += seconds() - t;
            boundary.entry = &entry;
        }
        if (down < 0 || down >= w_.size)
            return;
        const Slab ds = slabOf(part_.dims.z, down, w_.size);
        const int global = dir > 0 ? ds.lo : ds.hi - 1; // the downstream's entry slice
        const int step = dir > 0 ? global - part_.slab.lo : part_.slab.hi - 1 - global;
        boundary.afterSlice = [this, plan, step, floats, down, tag, mv](int s, const cl::Buffer&,
                                                                        int slot) {
            if (s != step)
                return;
            std::vector<float> out(floats);
            slotRows(plan, slot, 0, mv, out.data(), false);
            MPI_Send(out.data(), int(floats), MPI_FLOAT, down, tag, MPI_COMM_WORLD);
        };
    }

    // Sweep along x or y: a slice spans every rank (v = z), so after each slice the rows that
    // the next slice's taps read across the boundary (kGhost of them) are exchanged.
    void acrossSplit(const SweepPlan& plan, int tag, SweepBoundary& boundary) {
        const int mu = plan.params.slice.s[0];
        const Slab s = part_.slab;
        const int own0 = s.z0 - s.lo, own1 = s.z1 - s.lo;
        const int below = s.z0 > 0 ? w_.rank - 1 : MPI_PROC_NULL;
        const int above = s.z1 < part_.dims.z ? w_.rank + 1 : MPI_PROC_NULL;
        const std::size_t count = 4 * std::size_t(kGhost) * std::size_t(mu);
        boundary.afterSlice = [this, plan, own0, own1, below, above, count,
                               tag](int step, const cl::Buffer&, int slot) {
            if (step == 0) // the entry slice is I in every cell on every rank
                return;
            std::vector<float> sendLo(count), sendHi(count), recvLo(count), recvHi(count);
            if (below != MPI_PROC_NULL)
                slotRows(plan, slot, own0, kGhost, sendLo.data(), false);
            if (above != MPI_PROC_NULL)
                slotRows(plan, slot, own1 - kGhost, kGhost, sendHi.data(), false);
            const double t = seconds();
            MPI_Request req[4];
            MPI_Irecv(recvLo.data(), int(count), MPI_FLOAT, below, 2 * tag + 1, MPI_COMM_WORLD,
                      &req[0]);
            MPI_Irecv(recvHi.data(), int(count), MPI_FLOAT, above, 2 * tag, MPI_COMM_WORLD,
                      &req[1]);
            MPI_Isend(sendLo.data(), int(count), MPI_FLOAT, below, 2 * tag, MPI_COMM_WORLD,
                      &req[2]);
            MPI_Isend(sendHi.data(), int(count), MPI_FLOAT, above, 2 * tag + 1, MPI_COMM_WORLD,
                      &req[3]);
            MPI_Waitall(4, req, MPI_STATUSES_IGNORE);
            stats_.lightIdle += seconds() - t;
            if (below != MPI_PROC_NULL)
                slotRows(plan, slot, own0 - kGhost, kGhost, recvLo.data(), true);
            if (above != MPI_PROC_NULL)
                slotRows(plan, slot, own1, kGhost, recvHi.data(), true);
        };
    }

    std::vector<cl_float4> raycast(const Cues& cues) {
        const RenderParams& rp = params_;
        const glm::dvec3 spacing = part_.volume.spacing;
        RaycastParams p =
            makeRaycastParams(part_.dims, spacing, part_.dims, kTransferTableSize, rp);
        const auto f4 = [](glm::dvec3 v) {
            return cl_float4{{float(v.x), float(v.y), float(v.z), 0.0f}};
        };
        p.eye = f4(frame_.eye); // the world's camera, in the split frame
        p.forward = f4(frame_.forward);
        p.right = f4(frame_.right);
        p.up = f4(frame_.up);
        p.fillPos = f4(rp.fill.position.value_or(frame_.eye));
        p.dims.s[0] = local_.x;
        p.dims.s[1] = local_.y;
        p.dims.s[2] = local_.z;
        p.lightDims = {{local_.x, local_.y, local_.z, 0}};
        p.background = {{0.0f, 0.0f, 0.0f, 0.0f}};
        p.march.s[2] = 0.0f; // no early termination: a part cannot know the light in front of it
        p.part = {{float(part_.slab.z0), float(part_.slab.z1), float(part_.slab.lo),
                   float(part_.dims.z)}};
        // Rays in lanes on CPU devices, as the Renderer casts them (a part is far below 2^31
        // voxels).
        const int lanes = job_.lanes && !ctx_->info().isGpu ? RaycastKernel::kCpuLanes : 1;
        cl::Kernel kernel =
            ctx_->programs().kernel("raycast.cl", "raycast",
                                    raycastOptions(rp.mode, rp.camera.orthographic, false, false,
                                                   {}, lanes, rp.integration) +
                                        " -DKL_PART");
        // Pre-integration: the table of the Renderer (host/preintegration.h), built per rank.
        cl::Buffer segments = dummy_;
        if (rp.integration != Integration::Riemann) {
            const std::vector<float> table = segmentTable(
                table_, kSegmentTableSize, segmentLengthRatio(rp.integration, rp.stepScale));
            segments = allocate(table.size() * sizeof(float), "the pre-integration table");
            upload(segments, table.data(), table.size() * sizeof(float));
            p.segments = {{kSegmentTableSize, 0, 0, 0}};
        }
        const std::size_t count = std::size_t(rp.width) * std::size_t(rp.height);
        cl::Buffer image = allocate(count * sizeof(cl_float4), "its image");
        withClErrors("raycast arguments", [&] {
            kernel.setArg(0, data_);
            kernel.setArg(1, cues.object ? shape_ : dummy_);
            kernel.setArg(2, cues.lightVolume ? light_ : dummy_);
            kernel.setArg(3, transfer_);
            kernel.setArg(4, dummy_);
            kernel.setArg(5, image);
            kernel.setArg(6, p);
            kernel.setArg(7, segments); // unread with Riemann sums
        });
        if (lanes > 1)
            ctx_->enqueue("raycast", kernel, cl::NDRange((rp.width + lanes - 1) / lanes, rp.height),
                          cl::NDRange(2, 4));
        else
            ctx_->enqueue("raycast", kernel, cl::NDRange(rp.width, rp.height), cl::NDRange(8, 8));
        std::vector<cl_float4> pixels(count);
        withClErrors("reading the image", [&] {
            ctx_->queue().enqueueReadBuffer(image, CL_TRUE, 0, count * sizeof(cl_float4),
                                            pixels.data());
        });
        ctx_->finish();
        return pixels;
    }

    void composite(std::vector<cl_float4>& pixels) {
        const RenderParams& rp = params_;
        std::vector<Slab> slabs;
        for (int r = 0; r < w_.size; ++r)
            slabs.push_back(slabOf(part_.dims.z, r, w_.size));
        const glm::dvec3 spacing = part_.volume.spacing;
        const glm::dvec3 extent = glm::dvec3(part_.dims) * spacing;
        const double eyeZ = (frame_.eye.z + 0.5 * extent.z) / spacing.z; // in voxels
        const std::vector<int> order =
            slabOrder(slabs, eyeZ, frame_.forward.z, rp.camera.orthographic);
        // Ranks that finished their ray cast early wait here, so that the composite time is
        // IceT's own, not the imbalance.
        const double t = seconds();
        MPI_Barrier(MPI_COMM_WORLD);
        stats_.rayWait = seconds() - t;

        IceTCommunicator comm = icetCreateMPICommunicator(MPI_COMM_WORLD);
        IceTContext context = icetCreateContext(comm);
        icetSetColorFormat(ICET_IMAGE_COLOR_RGBA_FLOAT);
        icetSetDepthFormat(ICET_IMAGE_DEPTH_NONE);
        icetCompositeMode(ICET_COMPOSITE_MODE_BLEND);
        icetEnable(ICET_ORDERED_COMPOSITE);
        std::vector<IceTInt> iceOrder(order.begin(), order.end());
        icetCompositeOrder(iceOrder.data());
        icetStrategy(ICET_STRATEGY_REDUCE);
        icetSingleImageStrategy(ICET_SINGLE_IMAGE_STRATEGY_AUTOMATIC);
        icetResetTiles();
        icetAddTile(0, 0, rp.width, rp.height, 0);
        const IceTDouble identity[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
        const IceTFloat black[4] = {0, 0, 0, 0};
        const double c0 = seconds();
        IceTImage result =
            icetCompositeImage(pixels.data(), nullptr, nullptr, identity, identity, black);
        stats_.composite = seconds() - c0;
        if (w_.rank == 0) {
            if (icetImageIsNull(result))
                throw Error("IceT returned no image on rank 0");
            const IceTFloat* c = icetImageGetColorcf(result);
            Image out(rp.width, rp.height);
            const std::size_t count = std::size_t(rp.width) * std::size_t(rp.height);
            for (std::size_t i = 0; i < count; ++i)
                for (int ch = 0; ch < 3; ++ch) // premultiplied over the background
                    out.rgb[i * 3 + ch] =
                        c[i * 4 + ch] + (1.0f - c[i * 4 + 3]) * float(rp.background[ch]);
            image_ = std::move(out);
        }
        icetDestroyContext(context);
        icetDestroyMPICommunicator(comm);
    }

    void report() {
        std::vector<double> all(std::size_t(kStatCount) * std::size_t(w_.size));
        MPI_Gather(reinterpret_cast<double*>(&stats_), kStatCount, MPI_DOUBLE, all.data(),
                   kStatCount, MPI_DOUBLE, 0, MPI_COMM_WORLD);
        if (w_.rank != 0 || !job_.profile)
            return;
        std::printf("distributed: %d rank(s), slabs along %c (%d slices), %d ghost layers; "
                    "times in ms, memory in MiB\n",
                    w_.size, "xyz"[part_.axis], part_.dims.z, kGhost);
        std::printf("%4s %6s %7s %6s %8s %6s %7s %7s %7s %7s %7s %8s %9s %8s\n", "rank", "slices",
                    "device", "slab", "read RSS", "RSS", "setup", "shape", "light", "idle", "ray",
                    "ray wait", "composite", "total");
        for (int r = 0; r < w_.size; ++r) {
            const RankStats& s =
                *reinterpret_cast<const RankStats*>(&all[std::size_t(r) * kStatCount]);
            std::printf("%4d %6.0f %7.1f %6.1f %8.0f %6.0f %7.1f %7.1f %7.1f %7.1f %7.1f %8.1f "
                        "%9.1f %8.1f\n",
                        r, s.slices, s.deviceBytes / 1048576.0, s.hostBytes / 1048576.0,
                        s.readRss / 1048576.0, s.peakRss / 1048576.0, s.setup * 1e3, s.shape * 1e3,
                        s.light * 1e3, s.lightIdle * 1e3, s.raycast * 1e3, s.rayWait * 1e3,
                        s.composite * 1e3, s.total * 1e3);
        }
    }

public:
    std::optional<Image> image_;

private:
    World w_;
    const DistributedJob& job_;
    Part part_;
    glm::ivec3 local_{0};
    std::shared_ptr<ClContext> ctx_;
    RenderParams params_; ///< the job's, in the split frame
    CameraFrame frame_;   ///< the world's camera, in the split frame
    std::vector<glm::vec4> table_;
    cl::Buffer data_, transfer_, dummy_, shape_, light_, ring_, product_;
    RankStats stats_;
};

} // namespace

void renderDistributed(const DistributedJob& job) {
    if (!startedByMpiLauncher())
        throw InputError("--distributed: start keylight with an MPI launcher, e.g. `mpirun -np 4 "
                         "keylight render VOLUME --distributed ...` (one rank is allowed)");
    const RenderParams& rp = job.params;
    if (rp.light.scale != 1.0)
        throw InputError("--distributed: --light-scale must be 1 (the light grid is the data "
                         "grid, split with it)");
    if (rp.lightStorage != Storage::Float || rp.shapeStorage != Storage::Float)
        throw InputError("--distributed: --light-storage and --shape-storage must be float");
    const double maxStep = isSplit(rp.integration) ? kMaxSplitStep : kMaxPreintegratedStep;
    if (rp.integration != Integration::Riemann && rp.stepScale > maxStep) {
        char text[256];
        std::snprintf(text, sizeof text,
                      "--distributed --integration %s: --step %g is over %g (a segment across a "
                      "slab boundary reads voxels up to step + 1 slices away%s)",
                      integrationName(rp.integration), rp.stepScale, maxStep,
                      isSplit(rp.integration) ? ", g exact on 3 ghost layers"
                                              : ", within the 4 ghost layers");
        throw InputError(text);
    }
    int provided = 0;
    MPI_Init_thread(nullptr, nullptr, MPI_THREAD_SINGLE, &provided);
    World w;
    MPI_Comm_rank(MPI_COMM_WORLD, &w.rank);
    MPI_Comm_size(MPI_COMM_WORLD, &w.size);
    const double start = MPI_Wtime();
    Part part = readPart(w, job);
    std::optional<Image> image;
    try {
        DistributedRender render(w, job, std::move(part));
        render.start_ = start;
        render.run();
        image = std::move(render.image_);
        if (w.rank == 0) {
            for (float v : image->rgb)
                KEYLIGHT_CHECK(std::isfinite(v), "the composited image has a non-finite pixel");
            if (!job.output.empty())
                writeImage(job.output, *image);
            if (!job.floatOutput.empty())
                writeImage(job.floatOutput, *image);
            if (!job.quiet)
                std::fprintf(stderr, "keylight: wrote %s%s%s (%dx%d, %s, %d ranks, %.1f ms)\n",
                             job.output.c_str(),
                             job.output.empty() || job.floatOutput.empty() ? "" : " and ",
                             job.floatOutput.c_str(), image->width, image->height,
                             modeName(rp.mode), w.size, (MPI_Wtime() - start) * 1e3);
        }
    } catch (const std::bad_alloc&) {
        abortWith(w, "out of host memory");
    } catch (const std::exception& e) {
        abortWith(w, e.what());
    }
    MPI_Finalize();
}

} // namespace keylight
