// Shape volume (M6, M7): g = f - laplacian(f) = 27 f - sum of the 26 neighbours, clamp-to-edge.
// Computed once per volume; c is applied at render time (M8).
//   f, g: n.x * n.y * n.z floats, x fastest. One work-item per voxel.
#include "sampling.clh"

__kernel void shape_filter(__global const float* f, __global float* g, int4 n) {
    const int x = get_global_id(0), y = get_global_id(1), z = get_global_id(2);
    if (x >= n.x || y >= n.y || z >= n.z)
        return;
    const size_t i = ((size_t)z * (size_t)n.y + (size_t)y) * (size_t)n.x + (size_t)x;
    float sum = 0.0f;
    if (x >= 1 && y >= 1 && z >= 1 && x < n.x - 1 && y < n.y - 1 && z < n.z - 1) {
        // Interior: no clamping, the same 27 values summed in the same order.
        const ptrdiff_t sy = n.x, sz = (ptrdiff_t)n.x * n.y;
        for (int dz = -1; dz <= 1; ++dz)
            for (int dy = -1; dy <= 1; ++dy) {
                __global const float* row = f + i + dz * sz + dy * sy;
                sum += row[-1];
                sum += row[0];
                sum += row[1];
            }
        g[i] = 28.0f * f[i] - sum; // 27 f - (sum - f)
        return;
    }
    for (int dz = -1; dz <= 1; ++dz) {
        const size_t zz = (size_t)clamp(z + dz, 0, n.z - 1) * (size_t)n.x * (size_t)n.y;
        for (int dy = -1; dy <= 1; ++dy) {
            const size_t yy = zz + (size_t)clamp(y + dy, 0, n.y - 1) * (size_t)n.x;
            for (int dx = -1; dx <= 1; ++dx)
                sum += f[yy + (size_t)clamp(x + dx, 0, n.x - 1)];
        }
    }
    // sum includes the centre once: 27 f - (sum - f) = 28 f - sum.
    g[i] = 28.0f * f[i] - sum;
}
