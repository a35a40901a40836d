// Shape volume (M6, M7): g = f - laplacian(f) = 27 f - sum of the 26 neighbours, clamp-to-edge.
// Computed once per volume; c is applied at render time (M8). The 27 values are summed
// separably, in one order in both forms (so they agree bit for bit): per row
// B = (f[x-1] + f[x]) + f[x+1], across planes R = (B[z-1] + B[z]) + B[z+1], S = (R[y-1] + R[y])
// + R[y+1]; then g = 28 f - S (27 f - (S - f)).
//   f, g: n.x * n.y * n.z floats, x fastest. shape_filter: one work-item per voxel (GPUs);
//   shape_filter_lanes: one per block of rows and planes, KL_LANES voxels at a time (CPU
//   devices). f may be stored in its file's type (data.clh's KL_DATA_* options), read through
//   kl_data.
#include "data.clh"

__kernel void shape_filter(KL_DATA_BUFFER f, __global float* g, int4 n) {
    const int x = get_global_id(0), y = get_global_id(1), z = get_global_id(2);
    if (x >= n.x || y >= n.y || z >= n.z)
        return;
    const size_t sx = (size_t)n.x, sz = (size_t)n.x * (size_t)n.y;
    const int xm = max(x - 1, 0), xp = min(x + 1, n.x - 1);
    float across[3];
    for (int dy = -1; dy <= 1; ++dy) {
        KL_DATA_BUFFER p = f + (size_t)clamp(y + dy, 0, n.y - 1) * sx;
        float rows[3];
        for (int dz = -1; dz <= 1; ++dz) {
            KL_DATA_BUFFER row = p + (size_t)clamp(z + dz, 0, n.z - 1) * sz;
            rows[dz + 1] = (kl_data(row, xm) + kl_data(row, x)) + kl_data(row, xp);
        }
        across[dy + 1] = (rows[0] + rows[1]) + rows[2];
    }
    const size_t i = (size_t)z * sz + (size_t)y * sx + (size_t)x;
    g[i] = 28.0f * kl_data(f, i) - ((across[0] + across[1]) + across[2]);
}

// The same g, KL_LANES voxels at a time along x (CPU devices, where PoCL runs a work-item's code
// scalar and the lanes are the vectorization): a work-item takes a block of KL_SHAPE_ROWS rows
// by KL_SHAPE_PLANES planes and, KL_LANES consecutive voxels of its rows at a time, marches along
// z, carrying the row sums B of planes z - 1 and z, so that each step computes B once per row of
// plane z + 1 only (KL_SHAPE_ROWS + 2 rows per KL_SHAPE_ROWS values; issue 13 item 4), and the
// centre values f those row sums read (the centre term is not read a second time). Plane bases
// are 64-bit, offsets within a plane too. At the x borders the clamped neighbours are the centre
// vector shifted (a full chunk) or gathered lane by lane (a partial one).
#include "lanes.clh"

KL_INLINE lanef kl_shape_gather(KL_DATA_BUFFER row, int x0, int dx, int nx) {
#if KL_LANES == 1
    return kl_data(row, clamp(x0 + dx, 0, nx - 1));
#else
    union {
        lanef v;
        float s[KL_LANES];
    } u;
    for (int j = 0; j < KL_LANES; ++j)
        u.s[j] = kl_data(row, clamp(x0 + j + dx, 0, nx - 1));
    return u.v;
#endif
}

#if KL_LANES > 1
// Whole-vector loads and stores at 4-byte alignment: PoCL's vloadn / vstoren come out as pieces
// of two floats, a typedef with lowered alignment as one unaligned vector move.
typedef lanef __attribute__((aligned(4))) kl_unaligned_lanef;
#define kl_shape_load(p) (*(__global const kl_unaligned_lanef*)(p))
#define kl_shape_store(v, p) (*(__global kl_unaligned_lanef*)(p) = (v))
#else
#define kl_shape_load(p) (*(p))
#define kl_shape_store(v, p) (*(p) = (v))
#endif
#if KL_LANES > 1
// convert_uchar_sat_rte(code) at every lane, stored as one vector: the codes clamped to
// [0, 255], rounded to the nearest integer, ties to even, by adding and subtracting 1.5 * 2^23
// (exact: the sum's unit is 1), then truncated to uchar (already whole). The same bytes as
// vstore(convert_ucharN_sat_rte(code)) for every number (g's window is finite), which PoCL
// compiles to a blend sequence and KL_LANES one-byte stores.
typedef KL_CAT(uchar, KL_LANES) __attribute__((aligned(1))) kl_unaligned_codes;
KL_INLINE void kl_shape_store_codes(lanef code, __global uchar* o) {
    const lanef whole = (clamp(code, 0.0f, 255.0f) + 0x1.8p23f) - 0x1.8p23f;
    *(__global kl_unaligned_codes*)o = KL_CAT(convert_uchar, KL_LANES)(whole);
}
#endif
#ifdef KL_DATA_TYPED
#define kl_shape_load_data(p) kl_vload_data(p)
#else
#define kl_shape_load_data(p) kl_shape_load(p)
#endif

#if KL_LANES > 1
// The chunk's lanes shifted by one along x, the neighbour's voxel shifted in: the left (x - 1)
// and right (x + 1) neighbours from the centre vector and two scalars (shuffle2 index KL_LANES is
// the second vector's lane 0).
#if KL_LANES == 4
#define KL_SHIFT_LEFT ((uint4)(4, 0, 1, 2))
#define KL_SHIFT_RIGHT ((uint4)(1, 2, 3, 4))
#elif KL_LANES == 8
#define KL_SHIFT_LEFT ((uint8)(8, 0, 1, 2, 3, 4, 5, 6))
#define KL_SHIFT_RIGHT ((uint8)(1, 2, 3, 4, 5, 6, 7, 8))
#else
#define KL_SHIFT_LEFT ((uint16)(16, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14))
#define KL_SHIFT_RIGHT ((uint16)(1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16))
#endif
#endif

// B = (f[x-1] + f[x]) + f[x+1] at the chunk's lanes, x clamped to the row; row points at the
// row's first voxel; *centre gets f[x] itself (the filter's centre term, read once). full: the
// chunk lies inside the row (one vector load and two scalars, the clamped neighbours at the row's
// ends being its own end lanes); else lane by lane.
KL_INLINE lanef kl_shape_row(KL_DATA_BUFFER row, int x0, int nx, bool full, lanef* centre) {
    if (full) {
        const lanef c = kl_shape_load_data(row + x0);
        const float before = kl_data(row, max(x0 - 1, 0)),
                    after = kl_data(row, min(x0 + KL_LANES, nx - 1));
        *centre = c;
#if KL_LANES > 1
        return (shuffle2(c, (lanef)(before), KL_SHIFT_LEFT) + c) +
               shuffle2(c, (lanef)(after), KL_SHIFT_RIGHT);
#else
        return (before + c) + after;
#endif
    }
    const lanef c = kl_shape_gather(row, x0, 0, nx);
    *centre = c;
    return (kl_shape_gather(row, x0, -1, nx) + c) + kl_shape_gather(row, x0, 1, nx);
}

#ifndef KL_SHAPE_ROWS
#define KL_SHAPE_ROWS 4
#endif
#ifndef KL_SHAPE_PLANES
#define KL_SHAPE_PLANES 16
#endif

#if defined(KL_SHAPE_RANGE)
#define KL_SHAPE_OUT_T float2
#elif defined(KL_SHAPE_BYTE)
#define KL_SHAPE_OUT_T uchar
#elif defined(KL_SHAPE_HALF)
#define KL_SHAPE_OUT_T half
#else
#define KL_SHAPE_OUT_T float
#endif

__kernel void shape_filter_lanes(KL_DATA_BUFFER f, __global KL_SHAPE_OUT_T* g, int4 n,
                                 float2 window) {
    const int y0 = get_global_id(0) * KL_SHAPE_ROWS, z0 = get_global_id(1) * KL_SHAPE_PLANES;
    if (y0 >= n.y || z0 >= n.z) {
#ifdef KL_SHAPE_RANGE
        g[get_global_id(1) * get_global_size(0) + get_global_id(0)] = (float2)(INFINITY, -INFINITY);
#endif
        return;
    }
    const size_t sz = (size_t)n.x * (size_t)n.y;
    // Rows y0 - 1 .. y0 + KL_SHAPE_ROWS (clamped), as offsets within a plane.
    size_t row[KL_SHAPE_ROWS + 2];
    for (int k = 0; k < KL_SHAPE_ROWS + 2; ++k)
        row[k] = (size_t)clamp(y0 - 1 + k, 0, n.y - 1) * (size_t)n.x;
    const int rows = min(KL_SHAPE_ROWS, n.y - y0), planes = min(KL_SHAPE_PLANES, n.z - z0);
#ifdef KL_SHAPE_RANGE
    lanef lo = (lanef)(INFINITY), hi = (lanef)(-INFINITY);
#endif
    for (int x0 = 0; x0 < n.x; x0 += KL_LANES) {
        const bool full = x0 + KL_LANES <= n.x;
        const int count = min(KL_LANES, n.x - x0);
        // B of the rows in the planes z - 1 (below) and z (here), carried along z, and f itself
        // at the rows of plane z (centre[k], row k's; rows 1 .. KL_SHAPE_ROWS are the outputs').
        lanef below[KL_SHAPE_ROWS + 2], here[KL_SHAPE_ROWS + 2], centre[KL_SHAPE_ROWS + 2];
        {
            KL_DATA_BUFFER planeM = f + (size_t)max(z0 - 1, 0) * sz;
            KL_DATA_BUFFER plane0 = f + (size_t)z0 * sz;
            for (int k = 0; k < KL_SHAPE_ROWS + 2; ++k) {
                lanef unused;
                below[k] = kl_shape_row(planeM + row[k], x0, n.x, full, &unused);
                here[k] = kl_shape_row(plane0 + row[k], x0, n.x, full, &centre[k]);
            }
        }
        for (int dz = 0; dz < planes; ++dz) {
            const int z = z0 + dz;
            KL_DATA_BUFFER planeP = f + (size_t)min(z + 1, n.z - 1) * sz;
            lanef across[KL_SHAPE_ROWS + 2]; // R = (B[z-1] + B[z]) + B[z+1] per row
            lanef mid[KL_SHAPE_ROWS + 2];    // f at plane z; centre moves on to plane z + 1
            for (int k = 0; k < KL_SHAPE_ROWS + 2; ++k) {
                mid[k] = centre[k];
                const lanef above = kl_shape_row(planeP + row[k], x0, n.x, full, &centre[k]);
                across[k] = (below[k] + here[k]) + above;
                below[k] = here[k];
                here[k] = above;
            }
#ifndef KL_SHAPE_RANGE
            __global KL_SHAPE_OUT_T* out = g + (size_t)z * sz;
#endif
            for (int j = 0; j < KL_SHAPE_ROWS; ++j) {
                if (j >= rows)
                    break;
                const lanef value =
                    28.0f * mid[j + 1] - ((across[j] + across[j + 1]) + across[j + 2]);
#if defined(KL_SHAPE_RANGE)
                if (count == KL_LANES) {
                    lo = fmin(lo, value);
                    hi = fmax(hi, value);
                } else {
                    for (int i = 0; i < count; ++i) {
                        lo = fmin(lo, (lanef)(kl_lane(value, i)));
                        hi = fmax(hi, (lanef)(kl_lane(value, i)));
                    }
                }
#else
                __global KL_SHAPE_OUT_T* o = out + row[j + 1] + x0;
#if defined(KL_SHAPE_BYTE)
                const lanef code = (value - window.x) * window.y;
#if KL_LANES > 1
                if (count == KL_LANES)
                    kl_shape_store_codes(code, o);
                else
#endif
                    for (int i = 0; i < count; ++i)
                        o[i] = convert_uchar_sat_rte(kl_lane(code, i));
#elif defined(KL_SHAPE_HALF)
#if KL_LANES > 1
                if (count == KL_LANES)
                    KL_CAT(KL_CAT(vstore_half, KL_LANES), _rte)(value, 0, o);
                else
#endif
                    for (int i = 0; i < count; ++i)
                        vstore_half_rte(kl_lane(value, i), i, o);
#else
                if (count == KL_LANES) {
                    kl_shape_store(value, o);
                } else {
                    for (int i = 0; i < count; ++i)
                        o[i] = kl_lane(value, i);
                }
#endif
#endif
            }
        }
    }
#ifdef KL_SHAPE_RANGE
    float l = INFINITY, h = -INFINITY;
    for (int i = 0; i < KL_LANES; ++i) {
        l = fmin(l, kl_lane(lo, i));
        h = fmax(h, kl_lane(hi, i));
    }
    g[get_global_id(1) * get_global_size(0) + get_global_id(0)] = (float2)(l, h);
#endif
}
