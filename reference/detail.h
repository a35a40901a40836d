#pragma once
// Building blocks shared by the reference renderer's stages (private to reference/). Each follows
// one paragraph of docs/model.md; everything is double precision.
#include "common/params.h"
#include "common/volume.h"
#include "reference/transfer_function.h"

#include <cmath>
#include <cstddef>
#include <functional>
#include <glm/glm.hpp>
#include <vector>

namespace keylight::reference::detail {

/// A cell-centred grid covering the volume box [-h, h] (docs/model.md "Sampling a grid").
struct GridGeometry {
    glm::ivec3 dims{1};
    glm::dvec3 cell{1.0};       ///< cell size in world units
    glm::dvec3 halfExtent{0.5}; ///< h

    std::size_t index(int x, int y, int z) const {
        return (std::size_t(z) * std::size_t(dims.y) + std::size_t(y)) * std::size_t(dims.x) +
               std::size_t(x);
    }
};

/// The data grid of a volume: dims n, cell s.
GridGeometry dataGrid(const Volume& volume);
/// The light grid of a volume at a scale: dims lightGridDims(n, r), cell E / m.
GridGeometry lightGrid(const Volume& volume, double scale);

/// The 8 corners and weights of the trilinear rule (clamp to edge) at a world point.
struct TrilinearCorners {
    glm::ivec3 i0;
    glm::ivec3 i1;
    glm::dvec3 w; ///< weight of i1 per axis
};
TrilinearCorners trilinearCorners(const GridGeometry& grid, const glm::dvec3& p);

/// Trilinear blend of fetch(x, y, z) over the corners; Value is double or glm::dvec3.
template <class Value, class Fetch> Value trilinear(const TrilinearCorners& c, Fetch fetch) {
    Value sum(0.0);
    for (int corner = 0; corner < 8; ++corner) {
        const bool hx = corner & 1, hy = corner & 2, hz = corner & 4;
        const double weight =
            (hx ? c.w.x : 1.0 - c.w.x) * (hy ? c.w.y : 1.0 - c.w.y) * (hz ? c.w.z : 1.0 - c.w.z);
        sum += weight * fetch(hx ? c.i1.x : c.i0.x, hy ? c.i1.y : c.i0.y, hz ? c.i1.z : c.i0.z);
    }
    return sum;
}

/// -h <= p <= h on every axis (inclusive): outside, the data is empty (M3).
bool insideBox(const glm::dvec3& p, const glm::dvec3& halfExtent);

/// Clamped trilinear sample of the normalized scalar f; no box test (gradient taps need it).
double sampleScalar(const Volume& volume, const GridGeometry& grid, const glm::dvec3& p);

/// TF(f) by linear interpolation of the table (M4).
struct Classification {
    glm::dvec3 color;
    double alpha;
};
Classification classify(const TransferTable& table, double f);

/// log1p(-alpha) with alpha clamped to [0, 1 - 1e-7] (M5): the log transmittance of one Delta0.
double logTransmittancePerReferenceStep(double alpha);
/// alpha' for a path of lengthRatio = Delta / Delta0 (M5).
double correctedOpacity(double alpha, double lengthRatio);

/// A world-space vector (camera, light direction, fill position) in the box's own frame, in
/// which index axis k is +k: the inverse (transpose) of the volume's index-to-world rotation.
glm::dvec3 toBoxFrame(const Volume& volume, const glm::dvec3& world);

/// The orbit camera of M22, built once per frame.
struct ViewFrame {
    glm::dvec3 eye;
    glm::dvec3 forward;
    glm::dvec3 right;
    glm::dvec3 up;
    double distance; ///< D
    double tanHalfFov;
    bool orthographic;
};
ViewFrame viewFrame(const Camera& camera, const glm::dvec3& extent);

struct Ray {
    glm::dvec3 origin;
    glm::dvec3 direction;
};
/// Ray through the centre of pixel (i, j), j = 0 at the top.
Ray primaryRay(const ViewFrame& frame, int i, int j, int width, int height);

/// Slab intersection with [-h, h]; false when the ray misses.
bool intersectBox(const Ray& ray, const glm::dvec3& halfExtent, double& t0, double& t1);

/// threads <= 0: all hardware threads.
int resolveThreads(int threads);
/// Runs body(i) for every i in [0, count) on up to `threads` threads. Items are independent, so
/// the result does not depend on the thread count.
void parallelFor(int count, int threads, const std::function<void(int)>& body);

/// Throws unless the volume's dims, spacing and voxel count are consistent.
void checkVolume(const Volume& volume);
/// Throws unless the table has at least 2 entries.
void checkTable(const TransferTable& table);

} // namespace keylight::reference::detail
