// Shape volume (M6, M7): g = f - laplacian(f) = 27 f - sum of the 26 neighbours, clamp-to-edge.
// Computed once per volume; c is applied at render time (M8).
//   f, g: n.x * n.y * n.z floats, x fastest. shape_filter: one work-item per voxel (GPUs);
//   shape_filter_lanes: one per row, KL_LANES voxels at a time (CPU devices).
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

// The same g, KL_LANES voxels at a time along x (CPU devices, where PoCL runs a work-item's code
// scalar and the lanes are the vectorization): one work-item per row (y, z) of the volume, its
// nine neighbouring rows (clamped in y and z) addressed from 64-bit row bases, KL_LANES voxels
// per step from three unaligned vector loads per row; the chunks at the x borders gather their
// clamped neighbours lane by lane. The 27 values are summed in the order of shape_filter, so
// interior voxels get the same bits.
#include "lanes.clh"

KL_INLINE lanef kl_shape_gather(__global const float* row, int x0, int dx, int nx) {
#if KL_LANES == 1
    return row[clamp(x0 + dx, 0, nx - 1)];
#else
    union {
        lanef v;
        float s[KL_LANES];
    } u;
    for (int j = 0; j < KL_LANES; ++j)
        u.s[j] = row[clamp(x0 + j + dx, 0, nx - 1)];
    return u.v;
#endif
}

__kernel void shape_filter_lanes(__global const float* f, __global float* g, int4 n) {
    const int y = get_global_id(0), z = get_global_id(1);
    if (y >= n.y || z >= n.z)
        return;
    __global const float* rows[9];
    for (int dz = -1; dz <= 1; ++dz)
        for (int dy = -1; dy <= 1; ++dy) {
            const size_t base = ((size_t)clamp(z + dz, 0, n.z - 1) * (size_t)n.y +
                                 (size_t)clamp(y + dy, 0, n.y - 1)) *
                                (size_t)n.x;
            rows[(dz + 1) * 3 + dy + 1] = f + base;
        }
    __global float* out = g + ((size_t)z * (size_t)n.y + (size_t)y) * (size_t)n.x;
    __global const float* centre = rows[4];
    for (int x0 = 0; x0 < n.x; x0 += KL_LANES) {
        lanef sum = (lanef)(0.0f), mid;
        if (x0 >= 1 && x0 + KL_LANES < n.x) {
            for (int r = 0; r < 9; ++r) {
                __global const float* p = rows[r] + x0;
                sum += kl_vload(p - 1);
                sum += kl_vload(p);
                sum += kl_vload(p + 1);
            }
            mid = kl_vload(centre + x0);
        } else {
            for (int r = 0; r < 9; ++r) {
                sum += kl_shape_gather(rows[r], x0, -1, n.x);
                sum += kl_shape_gather(rows[r], x0, 0, n.x);
                sum += kl_shape_gather(rows[r], x0, 1, n.x);
            }
            mid = kl_shape_gather(centre, x0, 0, n.x);
        }
        const lanef value = 28.0f * mid - sum;
        if (x0 + KL_LANES <= n.x) {
            kl_vstore(value, out + x0);
        } else {
            for (int j = 0; j < n.x - x0; ++j)
                out[x0 + j] = kl_lane(value, j);
        }
    }
}
