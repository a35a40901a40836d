// Grid sampling, classification, camera and threading shared by the reference renderer's stages.
// Each function is one paragraph of docs/model.md, written out in double precision.
#include "common/error.h"
#include "reference/detail.h"

#include <algorithm>
#include <atomic>
#include <limits>
#include <string>
#include <thread>

namespace keylight::reference::detail {

GridGeometry dataGrid(const Volume& volume) {
    return {volume.dims, volume.spacing, 0.5 * volume.extent()};
}

GridGeometry lightGrid(const Volume& volume, double scale) {
    const glm::ivec3 m = lightGridDims(volume.dims, scale);
    return {m, volume.extent() / glm::dvec3(m), 0.5 * volume.extent()};
}

TrilinearCorners trilinearCorners(const GridGeometry& grid, const glm::dvec3& p) {
    TrilinearCorners c;
    for (int a = 0; a < 3; ++a) {
        const int m = grid.dims[a];
        const double u = (p[a] + grid.halfExtent[a]) / grid.cell[a];
        const double x = std::clamp(u - 0.5, 0.0, double(m - 1));
        c.i0[a] = std::min(int(std::floor(x)), std::max(m - 2, 0));
        c.w[a] = x - double(c.i0[a]);
        c.i1[a] = std::min(c.i0[a] + 1, m - 1);
    }
    return c;
}

bool insideBox(const glm::dvec3& p, const glm::dvec3& halfExtent) {
    for (int a = 0; a < 3; ++a)
        if (!(p[a] >= -halfExtent[a] && p[a] <= halfExtent[a]))
            return false;
    return true;
}

double sampleScalar(const Volume& volume, const GridGeometry& grid, const glm::dvec3& p) {
    return trilinear<double>(trilinearCorners(grid, p), [&](int x, int y, int z) {
        return double(volume.f[grid.index(x, y, z)]);
    });
}

Classification classify(const TransferTable& table, double f) {
    const int n = int(table.size());
    const double x = std::clamp(f, 0.0, 1.0) * double(n - 1);
    const int i0 = std::min(int(std::floor(x)), n - 2);
    const double w = x - double(i0);
    const glm::dvec4 e = (1.0 - w) * table[std::size_t(i0)] + w * table[std::size_t(i0) + 1];
    return {glm::dvec3(e), e.a};
}

double logTransmittancePerReferenceStep(double alpha) {
    return std::log1p(-std::min(std::max(alpha, 0.0), 1.0 - 1e-7));
}

double correctedOpacity(double alpha, double lengthRatio) {
    return -std::expm1(lengthRatio * logTransmittancePerReferenceStep(alpha));
}

glm::dvec3 toBoxFrame(const Volume& volume, const glm::dvec3& world) {
    const glm::dmat3& r = volume.orientation; // column k: world direction of index axis k
    return {glm::dot(r[0], world), glm::dot(r[1], world), glm::dot(r[2], world)};
}

namespace {

// The orbit basis (A, B) and up axis U of docs/model.md "Camera".
void orbitBasis(UpAxis up, glm::dvec3& a, glm::dvec3& b, glm::dvec3& u) {
    const glm::dvec3 x(1, 0, 0), y(0, 1, 0), z(0, 0, 1);
    switch (up) {
    case UpAxis::PosZ:
    case UpAxis::NegZ:
        u = z, a = x, b = y;
        break;
    case UpAxis::PosX:
    case UpAxis::NegX:
        u = x, a = y, b = z;
        break;
    case UpAxis::PosY:
    case UpAxis::NegY:
        u = y, a = z, b = x;
        break;
    }
    if (up == UpAxis::NegX || up == UpAxis::NegY || up == UpAxis::NegZ) {
        u = -u;
        b = -b;
    }
}

} // namespace

ViewFrame viewFrame(const Camera& camera, const glm::dvec3& extent) {
    glm::dvec3 a, b, u;
    orbitBasis(camera.up, a, b, u);
    const double radius = 0.5 * glm::length(extent);
    const double distance = camera.distance * radius;
    const double az = glm::radians(camera.azimuthDeg);
    const double el = glm::radians(camera.elevationDeg);

    ViewFrame frame;
    frame.eye = distance * (std::cos(el) * std::cos(az) * a + std::cos(el) * std::sin(az) * b +
                            std::sin(el) * u);
    frame.forward = -frame.eye / glm::length(frame.eye);
    const glm::dvec3 side = glm::cross(frame.forward, u);
    frame.right = glm::length(side) < 1e-9 ? a : glm::normalize(side);
    frame.up = glm::cross(frame.right, frame.forward);
    frame.distance = distance;
    frame.tanHalfFov = std::tan(0.5 * glm::radians(camera.fovDeg));
    frame.orthographic = camera.orthographic;
    return frame;
}

Ray primaryRay(const ViewFrame& frame, int i, int j, int width, int height) {
    const double sx = (2.0 * (i + 0.5) / width - 1.0) * frame.tanHalfFov * width / height;
    const double sy = (1.0 - 2.0 * (j + 0.5) / height) * frame.tanHalfFov;
    if (frame.orthographic)
        return {frame.eye + frame.distance * (sx * frame.right + sy * frame.up), frame.forward};
    return {frame.eye, glm::normalize(frame.forward + sx * frame.right + sy * frame.up)};
}

bool intersectBox(const Ray& ray, const glm::dvec3& halfExtent, double& t0, double& t1) {
    t0 = -std::numeric_limits<double>::infinity();
    t1 = std::numeric_limits<double>::infinity();
    for (int a = 0; a < 3; ++a) {
        const double o = ray.origin[a], d = ray.direction[a], h = halfExtent[a];
        if (d == 0.0) {
            // Parallel to this slab: either always inside it or never (avoids 0/0).
            if (o < -h || o > h)
                return false;
            continue;
        }
        double ta = (-h - o) / d, tb = (h - o) / d;
        if (ta > tb)
            std::swap(ta, tb);
        t0 = std::max(t0, ta);
        t1 = std::min(t1, tb);
    }
    return t0 <= t1;
}

int resolveThreads(int threads) {
    if (threads > 0)
        return threads;
    return std::max(1, int(std::thread::hardware_concurrency()));
}

void parallelFor(int count, int threads, const std::function<void(int)>& body) {
    const int workers = std::min(resolveThreads(threads), std::max(count, 1));
    if (workers <= 1) {
        for (int i = 0; i < count; ++i)
            body(i);
        return;
    }
    // Items are handed out one at a time because rows and slices differ in cost.
    std::atomic<int> next{0};
    auto work = [&] {
        for (int i = next++; i < count; i = next++)
            body(i);
    };
    std::vector<std::thread> pool;
    pool.reserve(std::size_t(workers - 1));
    for (int w = 1; w < workers; ++w)
        pool.emplace_back(work);
    work();
    for (auto& t : pool)
        t.join();
}

void checkVolume(const Volume& volume) {
    const glm::ivec3 n = volume.dims;
    KEYLIGHT_CHECK(n.x > 0 && n.y > 0 && n.z > 0,
                   "reference renderer: volume dims " + std::to_string(n.x) + "x" +
                       std::to_string(n.y) + "x" + std::to_string(n.z));
    KEYLIGHT_CHECK(volume.f.size() == volume.voxelCount(),
                   "reference renderer: " + std::to_string(volume.f.size()) + " voxels for " +
                       std::to_string(volume.voxelCount()) + " cells");
    const glm::dvec3 s = volume.spacing;
    KEYLIGHT_CHECK(s.x > 0 && s.y > 0 && s.z > 0, "reference renderer: non-positive spacing");
}

void checkTable(const TransferTable& table) {
    KEYLIGHT_CHECK(table.size() >= 2, "reference renderer: transfer table has " +
                                          std::to_string(table.size()) + " entries");
}

} // namespace keylight::reference::detail
