// Light volume sweep (M10-M15, docs/model.md "Light volume"), one source for every device: each
// work-item takes KL_LANES consecutive cells along u (lanes.clh; 1 on GPUs, 8 or 16 on CPU
// devices, where PoCL runs a work-item's code scalar and the lanes are the vectorization).
// Per slice, two kernels:
//  light_transmit: P(q) = L_prev(q) * tau(q) at the tap points q = (a - o_u, b - o_v) of every cell
//    (a, b) of an extended grid (m_u + 2) x (m_v + 2), a, b in [-1, m]. Tap t of cell (a, b) is
//    q_t = (a + t_u - o_u, b + t_v - o_v), i.e. the tap point of cell (a + t_u, b + t_v), so each
//    product is computed once instead of 9 times, with the same value.
//  light_gather: L_K(a, b) = sum_t w_t P(a + t_u, b + t_v), written to the next slice and the
//    volume.
// Slices are planar: a ring slot is four planes (r, g, b and d, the RDRS10 direct factor) of
// kl_plane_stride floats, the product slice four planes of (m_u + 2) x (m_v + 2) plus padding, u
// fastest, so a work-item's cells are consecutive floats. The light volume is m.x * m.y * m.z
// float4 (rgb = L) in the layout p.lightStride (light_store.clh), chosen by the host to follow
// the sweep. Where u is the layout's fastest axis the gather writes the volume itself
// (p.ring.z = 1), a run of consecutive cells per work-item; a single sweep's volume is stored
// slice after slice (k slowest, then v, then u), so each slice is one contiguous block. Where k is
// the fastest axis (the x-sweep of an axis blend) a slice is a plane of cells one apart along
// none of its axes; the gather leaves the volume alone (p.ring.z = 0) and light_flush copies the
// ring's last slices into it as runs of consecutive k.
// Where the light grid is the data grid (light scale 1, buffers: p.view.w = 1) a tap point lies in
// data slice K' with the light cell's own bilinear corners and weights, so tau reads four voxels
// of that slice (`slices`: the data volume, or its copy with u fastest from light_transpose)
// instead of the general trilinear sample. Taps whose scalar lies where the transfer function is
// transparent at both ends of its table interval (p.clear) skip the table and the transcendentals:
// their tau is exactly 1. Options: KL_RDRS10 keeps the direct term (M15); KL_USE_IMAGES samples the
// data from an image (KL_LANES 1 only); KL_SKIP_EMPTY skips sampling in bricks the occupancy grid
// marks empty (general path); KL_DATA_* (data.clh) reads the data, and light_transpose copies it,
// in its file's type. Volumes of fewer than 2^31 voxels (32-bit lane indices) for
// KL_LANES > 1.
#include "data.clh"
#include "lanes.clh"
#include "light_store.clh"
#include "sampling.clh"
#include "shared_types.clh"
#include "transfer.clh"

#if defined(KL_USE_IMAGES) && KL_LANES != 1
#error "image sampling is one cell per work-item (KL_LANES 1)"
#endif

#define KL_PAD 32 // floats after each plane, so that a vector load at a row's end stays inside

// Channels a slice carries: rgb, and the RDRS10 direct factor d.
#ifdef KL_RDRS10
#define KL_CHANNELS 4
#else
#define KL_CHANNELS 3
#endif

KL_INLINE size_t kl_plane_stride(const LightParams* p) {
    return (size_t)p->slice.x * (size_t)p->slice.y + KL_PAD;
}
KL_INLINE size_t kl_product_stride(const LightParams* p) {
    return (size_t)(p->slice.x + 2) * (size_t)(p->slice.y + 2) + KL_PAD;
}
// First float of channel c (0 r, 1 g, 2 b, 3 d) of ring slot `slot`.
KL_INLINE size_t kl_plane(const LightParams* p, int slot, int c) {
    return ((size_t)slot * 4 + (size_t)c) * kl_plane_stride(p);
}

// Stores lanes 0 .. count - 1 of v at out[0 .. count - 1].
KL_INLINE void kl_store_lanes(lanef v, __global float* out, int count) {
    if (count >= KL_LANES) {
        kl_vstore(v, out);
    } else {
        for (int j = 0; j < count; ++j)
            out[j] = kl_lane(v, j);
    }
}

#if KL_LANES == 16 || KL_LANES == 8
// Cells 4i .. 4i + 3 of (r, g, b) as float4 (r, g, b, 0) each, interleaved in one vector
// (i = 0 .. KL_LANES / 4 - 1): the light volume's layout, from the lanes' planar channels.
typedef struct {
    lanef v[4];
} kl_quads;
KL_INLINE kl_quads kl_interleave(lanef r, lanef g, lanef b) {
    const lanef zero = (lanef)(0.0f);
    kl_quads q;
#if KL_LANES == 16
    const uint16 lo = (uint16)(0, 16, 1, 17, 2, 18, 3, 19, 4, 20, 5, 21, 6, 22, 7, 23);
    const uint16 hi = lo + 8;
    const uint16 q0 = (uint16)(0, 1, 16, 17, 2, 3, 18, 19, 4, 5, 20, 21, 6, 7, 22, 23);
    const uint16 q1 = q0 + 8;
#else
    const uint8 lo = (uint8)(0, 8, 1, 9, 2, 10, 3, 11);
    const uint8 hi = lo + 4;
    const uint8 q0 = (uint8)(0, 1, 8, 9, 2, 3, 10, 11);
    const uint8 q1 = q0 + 4;
#endif
    const lanef rg0 = shuffle2(r, g, lo), rg1 = shuffle2(r, g, hi);
    const lanef bz0 = shuffle2(b, zero, lo), bz1 = shuffle2(b, zero, hi);
    q.v[0] = shuffle2(rg0, bz0, q0);
    q.v[1] = shuffle2(rg0, bz0, q1);
    q.v[2] = shuffle2(rg1, bz1, q0);
    q.v[3] = shuffle2(rg1, bz1, q1);
    return q;
}
#endif

// Where the sweep packs (p.mix.w = 1: the last sweep of a light stored in 8 bits), the light of
// cell i goes to packed[i] as storage.cl's light_pack_byte would write it from light[i],
// convert_uchar4_sat_rte(L * inverse) of the same float4 L, and light[i] is not written.
typedef struct {
    __global uchar4* cells;
    float4 inverse; // rgb: 255 / I_c (0 where I_c = 0), w: 0
} kl_pack;

#if KL_LANES == 16 || KL_LANES == 8
typedef KL_CAT(uchar, KL_LANES) __attribute__((aligned(1))) kl_unaligned_bytes;
#endif

// This sweep's share of L at KL_LANES consecutive cells of the volume from cell i on (lanes in
// memory order): (r, g, b) times the weight, added to what is there (p.mix.z) or written with w
// = 1, as kl_store_light does per cell; packed to 8 bits with p.mix.w. The first count lanes
// only.
KL_INLINE void kl_store_run(__global float4* light, size_t i, const kl_pack* pack,
                            const LightParams* p, lanef r, lanef g, lanef bl, int count) {
    const float w = p->mix.y;
    const bool add = p->mix.z != 0.0f, packs = p->mix.w != 0.0f;
    __global float4* dst = light + i;
#if KL_LANES == 16 || KL_LANES == 8
    if (count == KL_LANES) {
        const kl_quads q = kl_interleave(w * r, w * g, w * bl);
        __global float* out = (__global float*)dst;
#if KL_LANES == 16
        const lanef one = (lanef)(0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1);
        const lanef inverse = (lanef)(pack->inverse, pack->inverse, pack->inverse, pack->inverse);
#else
        const lanef one = (lanef)(0, 0, 0, 1, 0, 0, 0, 1);
        const lanef inverse = (lanef)(pack->inverse, pack->inverse);
#endif
        for (int c = 0; c < 4; ++c) {
            __global float* o = out + c * KL_LANES;
            if (packs) // KL_LANES / 4 cells of 4 bytes
                *(__global kl_unaligned_bytes*)(pack->cells + i + c * (KL_LANES / 4)) =
                    KL_CAT(KL_CAT(convert_uchar, KL_LANES), _sat_rte)(
                        (add ? kl_vload(o) + q.v[c] : q.v[c] + one) * inverse);
            else if (add)
                kl_vstore(kl_vload(o) + q.v[c], o);
            else if (((size_t)o & (sizeof(lanef) - 1)) == 0) // aligned: past the caches
                __builtin_nontemporal_store(q.v[c] + one, (__global lanef*)o);
            else
                kl_vstore(q.v[c] + one, o);
        }
        return;
    }
#endif
    for (int j = 0; j < KL_LANES && j < count; ++j) {
        const float3 share = w * (float3)(kl_lane(r, j), kl_lane(g, j), kl_lane(bl, j));
        const float4 l = (float4)(add ? dst[j].xyz + share : share, 1.0f);
        if (packs)
            pack->cells[i + j] = convert_uchar4_sat_rte(l * pack->inverse);
        else
            dst[j] = l;
    }
}

// This sweep's share of L at cells a0 .. a0 + count - 1 of row b in slice k. Where u is the
// layout's fastest axis the cells are consecutive float4 of the volume, written as whole vectors.
// Packing (p.mix.w) needs u to be the fastest axis.
KL_INLINE void kl_store_light_lanes(__global float4* light, const kl_pack* pack,
                                    const LightParams* p, int a0, int b, int k, lanef r, lanef g,
                                    lanef bl, int count) {
    const int4 u = p->axisU * p->lightStride;
    if (u.x + u.y + u.z != 1) {
        for (int j = 0; j < KL_LANES && j < count; ++j)
            kl_store_light(light, p, a0 + j, b, k,
                           (float3)(kl_lane(r, j), kl_lane(g, j), kl_lane(bl, j)));
        return;
    }
    kl_store_run(light, kl_light_index(p, a0, b, k), pack, p, r, g, bl, count);
}

// Entry slice (M12): I in every cell, d = 1.
__kernel void light_entry(__global float* ring, __global float4* light, __global uchar4* packed,
                          float4 inverse, LightParams p) {
    const int a0 = get_global_id(0) * KL_LANES, b = get_global_id(1);
    if (a0 >= p.slice.x || b >= p.slice.y)
        return;
    const int count = min(KL_LANES, p.slice.x - a0);
    const size_t cell = (size_t)b * (size_t)p.slice.x + (size_t)a0;
    kl_store_lanes((lanef)(p.intensity.x), ring + kl_plane(&p, p.ring.y, 0) + cell, count);
    kl_store_lanes((lanef)(p.intensity.y), ring + kl_plane(&p, p.ring.y, 1) + cell, count);
    kl_store_lanes((lanef)(p.intensity.z), ring + kl_plane(&p, p.ring.y, 2) + cell, count);
    kl_store_lanes((lanef)(1.0f), ring + kl_plane(&p, p.ring.y, 3) + cell, count);
    const kl_pack pack = {packed, inverse};
    if (p.ring.z != 0)
        kl_store_light_lanes(light, &pack, &p, a0, b, p.slice.z, (lanef)(p.intensity.x),
                             (lanef)(p.intensity.y), (lanef)(p.intensity.z), count);
}

// A plane of m_u x m_v floats (row stride `stride`), bilinear at the lanes' points (a0 + wa,
// b0 + wb) with corners outside the plane reading `border` (M12). fast: every corner inside and
// the lanes' corners consecutive.
KL_INLINE lanef kl_bilinear_lanes(__global const float* plane, int mu, int mv, size_t stride,
                               lanei a0, lanef wa, int b0, float wb, float border, bool fast) {
    lanef c00, c10, c01, c11;
    if (fast) {
        __global const float* r0 = plane + (size_t)b0 * stride + (size_t)kl_lane_i(a0, 0);
        __global const float* r1 = r0 + stride;
        c00 = kl_vload(r0);
        c10 = kl_vload(r0 + 1);
        c01 = kl_vload(r1);
        c11 = kl_vload(r1 + 1);
    } else {
        const lanei a1 = a0 + 1;
        const lanei in0 = a0 >= 0 && a0 < mu, in1 = a1 >= 0 && a1 < mu;
        const bool b0in = b0 >= 0 && b0 < mv, b1in = b0 + 1 >= 0 && b0 + 1 < mv;
        const lanei ca0 = clamp(a0, 0, mu - 1), ca1 = clamp(a1, 0, mu - 1);
        const int rb0 = clamp(b0, 0, mv - 1) * (int)stride;
        const int rb1 = clamp(b0 + 1, 0, mv - 1) * (int)stride;
        const lanef edge = (lanef)(border);
        c00 = b0in ? select(edge, kl_gather(plane, rb0 + ca0), in0) : edge;
        c10 = b0in ? select(edge, kl_gather(plane, rb0 + ca1), in1) : edge;
        c01 = b1in ? select(edge, kl_gather(plane, rb1 + ca0), in0) : edge;
        c11 = b1in ? select(edge, kl_gather(plane, rb1 + ca1), in1) : edge;
    }
    return mix(mix(c00, c10, wa), mix(c01, c11, wa), (lanef)(wb));
}

// 1 (true) in lane j where brick bi_j is occupied.
KL_INLINE lanei kl_occupied(__global const uchar* occupancy, lanei bi) {
#if KL_LANES == 1
    return occupancy[bi] != 0;
#else
    union {
        lanei v;
        int s[KL_LANES];
    } in, out;
    in.v = bi;
    for (int j = 0; j < KL_LANES; ++j)
        out.s[j] = occupancy[in.s[j]] != 0 ? -1 : 0;
    return out.v;
#endif
}

// Channel c of the transfer table (float4 entries) at table indices i0 with weights w
// (transfer.clh's rule).
KL_INLINE lanef kl_transfer_channel(__global const float* table, lanei i0, lanef w, int c) {
    const lanei k = i0 * 4 + c;
    return mix(kl_gather(table, k), kl_gather(table, k + 4), w);
}

// The data at the tap points of light scale 1: data slice K' (p.slice.w) of `slices`, whose rows
// along v are p.view.y floats apart and whose slices p.view.x; cell coordinates (qa, qb) are the
// voxel coordinates there. The trilinear rule of docs/model.md with the k-weight 0 (exactly on
// the slice; at the last slice the rule's weight is 1 on the same voxel). fast: the bilinear
// corners are the light's (a0, b0), all inside. *visible: the tap point is inside the box.
KL_INLINE lanef kl_slice_sample(KL_DATA_BUFFER slices, const LightParams* p, lanef qa,
                             float qb, lanei a0, lanef wa, int b0, float wb, bool fast,
                             lanei* visible) {
    const int nu = p->slice.x, nv = p->slice.y;
    KL_DATA_BUFFER plane = slices + (size_t)p->slice.w * (size_t)p->view.x;
    const size_t stride = (size_t)p->view.y;
    if (fast) { // kl_bilinear_lanes' fast form, the data read through data.clh
        *visible = KL_TRUE;
        KL_DATA_BUFFER r0 = plane + (size_t)b0 * stride + (size_t)kl_lane_i(a0, 0);
        KL_DATA_BUFFER r1 = r0 + stride;
        return mix(mix(kl_vload_data(r0), kl_vload_data(r0 + 1), wa),
                   mix(kl_vload_data(r1), kl_vload_data(r1 + 1), wa), (lanef)(wb));
    }
    const lanef x = clamp(qa, 0.0f, (float)(nu - 1));
    const float y = clamp(qb, 0.0f, (float)(nv - 1));
    const lanei x0 = min(kl_convert_lanei(floor(x)), max(nu - 2, 0));
    const int y0 = min((int)floor(y), max(nv - 2, 0));
    const lanei x1 = min(x0 + 1, nu - 1);
    const int y1 = min(y0 + 1, nv - 1);
    const lanef wx = x - kl_convert_lanef(x0);
    const float wy = y - (float)y0;
    const int r0 = y0 * (int)stride, r1 = y1 * (int)stride;
    const lanef c0 = mix(kl_gather_data(plane, r0 + x0), kl_gather_data(plane, r0 + x1), wx);
    const lanef c1 = mix(kl_gather_data(plane, r1 + x0), kl_gather_data(plane, r1 + x1), wx);
    const lanef ua = qa + 0.5f;
    const float ub = qb + 0.5f;
    *visible = ub >= 0.0f && ub <= (float)nv ? (ua >= 0.0f && ua <= (float)nu) : (lanei)(0);
    return mix(c0, c1, (lanef)(wy));
}

// Index axis i (0 x, 1 y, 2 z) of v.
KL_INLINE int kl_axis_of(int4 v) { return v.y + 2 * v.z; }
KL_INLINE int kl_pick_i(int4 v, int i) { return i == 0 ? v.x : (i == 1 ? v.y : v.z); }
KL_INLINE float kl_pick_f(float4 v, int i) { return i == 0 ? v.x : (i == 1 ? v.y : v.z); }

#if KL_LANES == 16
typedef KL_CAT(KL_DATA_T, 16) kl_data16;
typedef kl_data16 __attribute__((aligned(sizeof(KL_DATA_T)))) kl_unaligned_data16;
#ifdef KL_DATA_TYPED
#define kl_normalize16(v)                                                                          \
    clamp(fma(kl_convert_lanef(v), (lanef)(KL_DATA_SCALE), (lanef)(KL_DATA_OFFSET)), 0.0f, 1.0f)
#else
#define kl_normalize16(v) (v)
#endif
// f at the 32 consecutive voxels from a, through two vector loads: d[0] lane j = f(a[2j]),
// d[1] lane j = f(a[2j + 1]) (kl_data's values, as kl_gather_data reads them one by one).
KL_INLINE void kl_pairs_data(KL_DATA_BUFFER a, lanef d[2]) {
    const kl_data16 lo = *(__global const kl_unaligned_data16*)a;
    const kl_data16 hi = *(__global const kl_unaligned_data16*)(a + 16);
    d[0] = kl_normalize16(__builtin_shufflevector(lo, hi, 0, 2, 4, 6, 8, 10, 12, 14, 16, 18, 20,
                                                  22, 24, 26, 28, 30));
    d[1] = kl_normalize16(__builtin_shufflevector(lo, hi, 1, 3, 5, 7, 9, 11, 13, 15, 17, 19, 21,
                                                  23, 25, 27, 29, 31));
}
#endif

// The data at the tap points of a light scale other than 1 on buffers (p.view.w = 2): the general
// path's trilinear rule (lanes.clh's kl_corners_lanes and kl_blend_data: the same coordinates,
// clamps, weights and mixing order, x then y then z) with the corners read from two planes of
// `slices`, the two data planes along k that every tap of the slice lies between. Plane k of
// `slices` starts p.view.x values after plane p.lightDims.w (the first it holds), rows along v are
// p.view.y values apart and u is contiguous: the data volume itself along y or z, along x a chunk
// of its planes with y fastest (light_transpose_planes). Plane and row bases are 64-bit, the lanes'
// offsets in a row 32-bit. *visible: the tap point is inside the box.
KL_INLINE lanef kl_scaled_sample(KL_DATA_BUFFER slices, const LightParams* p, lanef qa, float qb,
                                 lanei* visible) {
    const int iu = kl_axis_of(p->axisU), iv = kl_axis_of(p->axisV), ik = kl_axis_of(p->axisK);
    const int nu = kl_pick_i(p->dims, iu), nv = kl_pick_i(p->dims, iv), nk = kl_pick_i(p->dims, ik);
    const lanef du = (qa + 0.5f) * kl_pick_f(p->cellToData, iu);
    const float dv = (qb + 0.5f) * kl_pick_f(p->cellToData, iv);
    const float dk = ((float)p->slice.w + 0.5f) * kl_pick_f(p->cellToData, ik);
    *visible = dv >= 0.0f && dv <= (float)nv && dk >= 0.0f && dk <= (float)nk
                   ? (du >= 0.0f && du <= (lanef)((float)nu))
                   : (lanei)(0);
    // kl_corners_lanes per axis.
    const lanef u = clamp(du - 0.5f, 0.0f, (float)(nu - 1));
    const float v = clamp(dv - 0.5f, 0.0f, (float)(nv - 1));
    const float k = clamp(dk - 0.5f, 0.0f, (float)(nk - 1));
    const lanei u0 = min(kl_convert_lanei(floor(u)), max(nu - 2, 0));
    const int v0 = min((int)floor(v), max(nv - 2, 0));
    const int k0 = min((int)floor(k), max(nk - 2, 0));
    const lanei u1 = min(u0 + 1, nu - 1);
    const int v1 = min(v0 + 1, nv - 1), k1 = min(k0 + 1, nk - 1);
    const lanef wu = u - kl_convert_lanef(u0);
    const lanef wv = (lanef)(v - (float)v0), wk = (lanef)(k - (float)k0);
    const size_t plane = (size_t)p->view.x, row = (size_t)p->view.y;
    KL_DATA_BUFFER p0 = slices + (size_t)(k0 - p->lightDims.w) * plane;
    KL_DATA_BUFFER p1 = slices + (size_t)(k1 - p->lightDims.w) * plane;
    KL_DATA_BUFFER r00 = p0 + (size_t)v0 * row; // r[k][v]
    KL_DATA_BUFFER r01 = p0 + (size_t)v1 * row;
    KL_DATA_BUFFER r10 = p1 + (size_t)v0 * row;
    KL_DATA_BUFFER r11 = p1 + (size_t)v1 * row;
    // The corners along u of each row: d0 at u0, d1 at u1.
    lanef d00[2], d01[2], d10[2], d11[2];
#if KL_LANES == 16
    const int base = kl_lane_i(u0, 0);
    if (kl_all(u0 == base + 2 * KL_IOTA)) { // light scale 1/2: one run of 32 voxels per row
        kl_pairs_data(r00 + base, d00);
        kl_pairs_data(r01 + base, d01);
        kl_pairs_data(r10 + base, d10);
        kl_pairs_data(r11 + base, d11);
    } else
#endif
    {
        d00[0] = kl_gather_data(r00, u0), d00[1] = kl_gather_data(r00, u1);
        d01[0] = kl_gather_data(r01, u0), d01[1] = kl_gather_data(r01, u1);
        d10[0] = kl_gather_data(r10, u0), d10[1] = kl_gather_data(r10, u1);
        d11[0] = kl_gather_data(r11, u0), d11[1] = kl_gather_data(r11, u1);
    }
    if (ik == 0) { // x = k, y = u, z = v
        const lanef c00 = mix(d00[0], d10[0], wk);
        const lanef c10 = mix(d00[1], d10[1], wk);
        const lanef c01 = mix(d01[0], d11[0], wk);
        const lanef c11 = mix(d01[1], d11[1], wk);
        return mix(mix(c00, c10, wu), mix(c01, c11, wu), wv);
    }
    const lanef a00 = mix(d00[0], d00[1], wu); // x = u first
    const lanef a01 = mix(d01[0], d01[1], wu);
    const lanef a10 = mix(d10[0], d10[1], wu);
    const lanef a11 = mix(d11[0], d11[1], wu);
    if (ik == 1) // y = k, z = v
        return mix(mix(a00, a10, wk), mix(a01, a11, wk), wv);
    return mix(mix(a00, a01, wv), mix(a10, a11, wv), wk); // z = k, y = v
}

// P = L_prev * tau at the tap points of extended cells ea0 .. ea0 + KL_LANES - 1 of extended row
// eb (cell (ea - 1, eb - 1)): out[0..2] = rgb, out[3] = the RDRS10 direct factor d.
KL_INLINE void kl_product(KL_DATA_GRID volume, KL_DATA_BUFFER slices,
                          __global const float* transfer, __global const uchar* occupancy,
                          __global const float* ring, const LightParams* p, int ea0, int eb,
                          lanef* out) {
    const int mu = p->slice.x, mv = p->slice.y;
    const lanef qa = kl_convert_lanef(ea0 - 1 + KL_IOTA) - p->offset.x;
    const float qb = (float)(eb - 1) - p->offset.y;
    const lanef fa = floor(qa);
    const lanei a0 = kl_convert_lanei(fa);
    const lanef wa = qa - fa;
    const float fb = floor(qb);
    const int b0 = (int)fb;
    const float wb = qb - fb;
    const int first = kl_lane_i(a0, 0), last = kl_lane_i(a0, KL_LANES - 1);
    const bool fast =
        first >= 0 && last + 1 < mu && last == first + KL_LANES - 1 && b0 >= 0 && b0 + 1 < mv;
    const size_t stride = (size_t)mu;
    const int prev = p->ring.x;
    lanef lr = kl_bilinear_lanes(ring + kl_plane(p, prev, 0), mu, mv, stride, a0, wa, b0, wb,
                                 p->intensity.x, fast);
    lanef lg = kl_bilinear_lanes(ring + kl_plane(p, prev, 1), mu, mv, stride, a0, wa, b0, wb,
                                 p->intensity.y, fast);
    lanef lb = kl_bilinear_lanes(ring + kl_plane(p, prev, 2), mu, mv, stride, a0, wa, b0, wb,
                                 p->intensity.z, fast);
#ifdef KL_RDRS10
    lanef ld = kl_bilinear_lanes(ring + kl_plane(p, prev, 3), mu, mv, stride, a0, wa, b0, wb, 1.0f,
                                 fast);
#endif

    lanef f;
    lanei visible;
    const int3 n = p->dims.xyz;
    if (p->view.w == 1) {
        f = kl_slice_sample(slices, p, qa, qb, a0, wa, b0, wb, fast, &visible);
    } else if (p->view.w == 2) {
        f = kl_scaled_sample(slices, p, qa, qb, &visible);
    } else {
        // World point of (q, K') as data cell coordinates, per world axis.
        const float3 U = convert_float3(p->axisU.xyz), V = convert_float3(p->axisV.xyz),
                     K = convert_float3(p->axisK.xyz);
        const float kk = (float)p->slice.w;
        const lanef ux = (qa * U.x + qb * V.x + kk * K.x + 0.5f) * p->cellToData.x;
        const lanef uy = (qa * U.y + qb * V.y + kk * K.y + 0.5f) * p->cellToData.y;
        const lanef uz = (qa * U.z + qb * V.z + kk * K.z + 0.5f) * p->cellToData.z;
        visible = ux >= 0.0f && ux <= (float)n.x && uy >= 0.0f && uy <= (float)n.y &&
                  uz >= 0.0f && uz <= (float)n.z;
#ifdef KL_SKIP_EMPTY
        {
            // An empty brick gives alpha = 0 exactly, hence tau = 1: same numbers, no sampling.
            const float inv = 1.0f / (float)p->bricks.w;
            const lanei bx = clamp(kl_convert_lanei(ux * inv), 0, p->bricks.x - 1);
            const lanei by = clamp(kl_convert_lanei(uy * inv), 0, p->bricks.y - 1);
            const lanei bz = clamp(kl_convert_lanei(uz * inv), 0, p->bricks.z - 1);
            const lanei bi = (bz * p->bricks.y + by) * p->bricks.x + bx;
            visible = visible && kl_occupied(occupancy, bi);
        }
#endif
        f = (lanef)(0.0f);
        if (kl_any(visible)) {
#if KL_LANES == 1
            f = kl_sample_data(volume, n, (float3)(ux, uy, uz));
#else
            f = kl_trilinear_data(volume, n, ux, uy, uz);
#endif
        }
    }
    // Table coordinate of the scalar (transfer.clh); a tap is clear where alpha is 0 at both
    // ends of its table interval (p->clear, computed by the host from the table): tau = 1.
    const int size = p->dims.w;
    const lanef x = clamp(f, 0.0f, 1.0f) * (float)(size - 1);
    const lanei clear = !visible || x <= p->clear.x || x >= p->clear.y;
    if (!kl_all(clear)) {
        const lanei i0 = min(kl_convert_lanei(x), size - 2);
        const lanef w = x - kl_convert_lanef(i0);
        const lanef alpha =
            select(kl_transfer_channel(transfer, i0, w, 3), (lanef)(0.0f), clear);
        // A transparent lane has log T = 0, so tau = exp(0) = 1: its light passes unchanged.
        if (kl_any(alpha > 0.0f)) {
            const lanef logT =
                p->offset.z * fmax(log1p(-clamp(alpha, 0.0f, 1.0f)), -16.118095651f);
            const float chi = p->offset.w;
            // M14: channels the material lacks are absorbed more; exponent >= 1.
            lr *= exp((1.0f + chi * (1.0f - kl_transfer_channel(transfer, i0, w, 0))) * logT);
            lg *= exp((1.0f + chi * (1.0f - kl_transfer_channel(transfer, i0, w, 1))) * logT);
            lb *= exp((1.0f + chi * (1.0f - kl_transfer_channel(transfer, i0, w, 2))) * logT);
#ifdef KL_RDRS10
            ld *= exp(logT);
#endif
        }
    }
    out[0] = lr;
    out[1] = lg;
    out[2] = lb;
#ifdef KL_RDRS10
    out[3] = ld;
#endif
}

__kernel void light_transmit(KL_DATA_GRID volume, KL_DATA_BUFFER slices,
                             __global const float* transfer, __global const uchar* occupancy,
                             __global const float* ring, __global float* product, LightParams p) {
    const int ea0 = get_global_id(0) * KL_LANES, eb = get_global_id(1);
    const int ew = p.slice.x + 2;
    if (ea0 >= ew || eb >= p.slice.y + 2)
        return;
    lanef v[4];
    kl_product(volume, slices, transfer, occupancy, ring, &p, ea0, eb, v);
    const size_t ps = kl_product_stride(&p);
    __global float* out = product + (size_t)eb * (size_t)ew + (size_t)ea0;
    const int count = min(KL_LANES, ew - ea0);
    for (int c = 0; c < KL_CHANNELS; ++c)
        kl_store_lanes(v[c], out + c * ps, count);
}

// L_K = sum_t w_t P(a + t_u, b + t_v) for cells a0 .. a0 + KL_LANES - 1 of a row, from the three
// product rows `rows[t_v + 1]` (planar channels `ps` floats apart, extended cell 0 at a = -1),
// stored into the next slice `next` (planar, `ns` apart) and, with p.ring.z, the volume.
KL_INLINE void kl_gather_store(__global const float* const rows[3], size_t ps, int a0, int b,
                               __global float* next, size_t ns, __global float4* light,
                               const kl_pack* pack, const LightParams* p) {
    lanef s[3];
    for (int c = 0; c < 3; ++c) {
        lanef sum = (lanef)(0.0f);
        for (int tv = 0; tv < 3; ++tv) {
            __global const float* row = rows[tv] + (size_t)c * ps + (size_t)a0;
            const float4 w = p->weights[tv];
            sum += w.x * kl_vload(row) + w.y * kl_vload(row + 1) + w.z * kl_vload(row + 2);
        }
        s[c] = sum;
    }
    const int count = min(KL_LANES, p->slice.x - a0);
    next += (size_t)a0;
    kl_store_lanes(s[0], next, count);
    kl_store_lanes(s[1], next + ns, count);
    kl_store_lanes(s[2], next + 2 * ns, count);
#ifdef KL_RDRS10
    const lanef d = kl_vload(rows[1] + 3 * ps + (size_t)(a0 + 1));
    kl_store_lanes(d, next + 3 * ns, count);
#endif
    if (p->ring.z == 0) // light_flush stores the light from the slot
        return;
#ifdef KL_RDRS10
    const float beta = p->mix.x;
    const lanef lr = (1.0f - beta) * d * p->intensity.x + beta * s[0];
    const lanef lg = (1.0f - beta) * d * p->intensity.y + beta * s[1];
    const lanef lb = (1.0f - beta) * d * p->intensity.z + beta * s[2];
#else
    const lanef lr = s[0], lg = s[1], lb = s[2];
#endif
    kl_store_light_lanes(light, pack, p, a0, b, p->slice.z, lr, lg, lb, count);
}

// light_gather for cells a0 .. a0 + KL_LANES - 1 of row b: the 3x3 weighted sum of the products.
__kernel void light_gather(__global const float* product, __global float* ring,
                           __global float4* light, __global uchar4* packed, float4 inverse,
                           LightParams p) {
    const int a0 = get_global_id(0) * KL_LANES, b = get_global_id(1);
    const int mu = p.slice.x, ew = mu + 2;
    if (a0 >= mu || b >= p.slice.y)
        return;
    __global const float* const rows[3] = {product + (size_t)b * (size_t)ew,
                                           product + (size_t)(b + 1) * (size_t)ew,
                                           product + (size_t)(b + 2) * (size_t)ew};
    const kl_pack pack = {packed, inverse};
    kl_gather_store(rows, kl_product_stride(&p), a0, b,
                    ring + kl_plane(&p, p.ring.y, 0) + (size_t)b * (size_t)mu,
                    kl_plane_stride(&p), light, &pack, &p);
}

// Both steps of a slice in one enqueue (CPU devices): work-item s takes rows s * R .. s * R + R - 1
// (R = p.view.z) of the slice, whole rows, computing the product rows b - 1 .. b + 1 it needs
// into its own three-row scratch (`scratch`: KL_CHANNELS planes of m_u + 2 floats per row, padded;
// it stays in the core's cache) and gathering each row from there. The two rows above and below
// a strip are computed by both neighbours: (R + 2) / R products per cell, for half the enqueues
// and no product slice in memory. Same products and sums as light_transmit + light_gather.
__kernel void light_step(KL_DATA_GRID volume, KL_DATA_BUFFER slices,
                         __global const float* transfer, __global const uchar* occupancy,
                         __global float* ring, __global float* scratch, __global float4* light,
                         __global uchar4* packed, float4 inverse, LightParams p) {
    const int strip = get_global_id(0), rowsPer = p.view.z;
    const int mu = p.slice.x, mv = p.slice.y, ew = mu + 2;
    const int b0 = strip * rowsPer, b1 = min(b0 + rowsPer, mv);
    if (b0 >= mv)
        return;
    const size_t ps = (size_t)(ew + KL_PAD); // one row of one channel
    __global float* mine = scratch + (size_t)strip * 3 * KL_CHANNELS * ps;
    __global float* next = ring + kl_plane(&p, p.ring.y, 0);
    const size_t ns = kl_plane_stride(&p);
    const kl_pack pack = {packed, inverse};
    // Product row eb (extended) into scratch row eb % 3.
    for (int eb = b0; eb < b1 + 2; ++eb) {
        __global float* row = mine + (size_t)(eb % 3) * KL_CHANNELS * ps;
        for (int ea0 = 0; ea0 < ew; ea0 += KL_LANES) {
            lanef v[4];
            kl_product(volume, slices, transfer, occupancy, ring, &p, ea0, eb, v);
            const int count = min(KL_LANES, ew - ea0);
            for (int c = 0; c < KL_CHANNELS; ++c)
                kl_store_lanes(v[c], row + c * ps + ea0, count);
        }
        if (eb < b0 + 2)
            continue;
        const int b = eb - 2; // its three product rows are in the scratch now
        __global const float* const rows[3] = {mine + (size_t)(b % 3) * KL_CHANNELS * ps,
                                               mine + (size_t)((b + 1) % 3) * KL_CHANNELS * ps,
                                               mine + (size_t)((b + 2) % 3) * KL_CHANNELS * ps};
        for (int a0 = 0; a0 < mu; a0 += KL_LANES)
            kl_gather_store(rows, ps, a0, b, next + (size_t)b * (size_t)mu, ns, light, &pack,
                            &p);
    }
}

#if KL_LANES == 16
// Transposes the 16 x 16 block m[0 .. 15] (rows of a 16-vector type) in place: afterwards lane
// j of m[i] is what lane i of m[j] was. The off-diagonal blocks of 8, 4, 2 and 1 are swapped in
// turn, each swap two shuffles of whole rows: clang's __builtin_shufflevector, which PoCL
// compiles to vector permutes (its shuffle2 is a library call per vector). CPU lanes only. Data
// movement only: no value is computed.
#define KL_SWAP_BLOCKS(m, b, lo, hi)                                                               \
    for (int i = 0; i < 16; ++i)                                                                   \
        if ((i & (b)) == 0) {                                                                      \
            const __typeof__(m[0]) x_ = m[i], y_ = m[i + (b)];                                     \
            m[i] = __builtin_shufflevector(x_, y_, lo);                                            \
            m[i + (b)] = __builtin_shufflevector(x_, y_, hi);                                      \
        }
#define KL_LO8 0, 1, 2, 3, 4, 5, 6, 7, 16, 17, 18, 19, 20, 21, 22, 23
#define KL_HI8 8, 9, 10, 11, 12, 13, 14, 15, 24, 25, 26, 27, 28, 29, 30, 31
#define KL_LO4 0, 1, 2, 3, 16, 17, 18, 19, 8, 9, 10, 11, 24, 25, 26, 27
#define KL_HI4 4, 5, 6, 7, 20, 21, 22, 23, 12, 13, 14, 15, 28, 29, 30, 31
#define KL_LO2 0, 1, 16, 17, 4, 5, 20, 21, 8, 9, 24, 25, 12, 13, 28, 29
#define KL_HI2 2, 3, 18, 19, 6, 7, 22, 23, 10, 11, 26, 27, 14, 15, 30, 31
#define KL_LO1 0, 16, 2, 18, 4, 20, 6, 22, 8, 24, 10, 26, 12, 28, 14, 30
#define KL_HI1 1, 17, 3, 19, 5, 21, 7, 23, 9, 25, 11, 27, 13, 29, 15, 31
#define KL_TRANSPOSE16(m)                                                                          \
    do {                                                                                           \
        KL_SWAP_BLOCKS(m, 8, KL_LO8, KL_HI8)                                                       \
        KL_SWAP_BLOCKS(m, 4, KL_LO4, KL_HI4)                                                       \
        KL_SWAP_BLOCKS(m, 2, KL_LO2, KL_HI2)                                                       \
        KL_SWAP_BLOCKS(m, 1, KL_LO1, KL_HI1)                                                       \
    } while (0)

// The 16 slots' values of 16 consecutive cells from `at` on (slot i at at + i * slot):
// column[j] = cell j's value in slots 0 .. 15, from one vector load per slot.
typedef float16 __attribute__((aligned(4))) kl_unaligned16;
KL_INLINE void kl_ring_columns(__global const float* at, size_t slot, lanef column[16]) {
    for (int i = 0; i < 16; ++i) // one unaligned vector move each (see shape_filter.cl)
        column[i] = *(__global const kl_unaligned16*)(at + (size_t)i * slot);
    KL_TRANSPOSE16(column);
}
#endif

// Stores the light of slots 0 .. p.ring.y - 1 (slices p.slice.z + i * p.ring.w) for cells
// a0 .. a0 + KL_LANES - 1 of row b into the volume: each cell's slices are a run of consecutive
// cells (k is the layout's fastest axis). The slot holds S (and d for RDRS10); the stored L is recombined exactly as light_gather does.
__kernel void light_flush(__global const float* ring, __global float4* light, LightParams p) {
    const int a0 = get_global_id(0) * KL_LANES, b = get_global_id(1);
    const int mu = p.slice.x;
    if (a0 >= mu || b >= p.slice.y)
        return;
    const size_t cell = (size_t)b * (size_t)mu + (size_t)a0;
    const size_t ps = kl_plane_stride(&p);
#if KL_LANES == 16
    // A full ring (16 slots, one per lane): each cell's 16 slices are one run along k, written as
    // whole vectors (in k order: reversed when the sweep goes down). A full chunk of 16 cells
    // reads each slot's 16 cells as one vector and transposes the 16 x 16 block in registers
    // (kl_ring_columns); a partial chunk gathers across the slots cell by cell.
    if (p.ring.y == KL_LANES) {
        const kl_pack none = {0, (float4)(0.0f)}; // the flush never packs (p.mix.w = 0)
        const bool down = p.ring.w < 0;
        const uint16 reverse = (uint16)(15, 14, 13, 12, 11, 10, 9, 8, 7, 6, 5, 4, 3, 2, 1, 0);
        const int x0 = down ? p.slice.z - (KL_LANES - 1) : p.slice.z;
        if (a0 + KL_LANES <= mu) {
            lanef r[KL_LANES], g[KL_LANES], bl[KL_LANES];
            kl_ring_columns(ring + cell, 4 * ps, r);
            kl_ring_columns(ring + cell + ps, 4 * ps, g);
            kl_ring_columns(ring + cell + 2 * ps, 4 * ps, bl);
#ifdef KL_RDRS10
            lanef d[KL_LANES];
            kl_ring_columns(ring + cell + 3 * ps, 4 * ps, d);
#endif
            for (int j = 0; j < KL_LANES; ++j) {
#ifdef KL_RDRS10
                r[j] = (1.0f - p.mix.x) * d[j] * p.intensity.x + p.mix.x * r[j];
                g[j] = (1.0f - p.mix.x) * d[j] * p.intensity.y + p.mix.x * g[j];
                bl[j] = (1.0f - p.mix.x) * d[j] * p.intensity.z + p.mix.x * bl[j];
#endif
                if (down) {
                    r[j] = shuffle(r[j], reverse);
                    g[j] = shuffle(g[j], reverse);
                    bl[j] = shuffle(bl[j], reverse);
                }
                kl_store_run(light, kl_light_index(&p, a0 + j, b, x0), &none, &p, r[j], g[j],
                             bl[j], KL_LANES);
            }
            return;
        }
        const lanei slots = KL_IOTA * (int)(4 * ps);
        for (int j = 0; j < KL_LANES && a0 + j < mu; ++j) {
            __global const float* at = ring + cell + j;
            lanef r = kl_gather(at, slots), g = kl_gather(at + ps, slots),
                  bl = kl_gather(at + 2 * ps, slots);
#ifdef KL_RDRS10
            const lanef d = kl_gather(at + 3 * ps, slots);
            r = (1.0f - p.mix.x) * d * p.intensity.x + p.mix.x * r;
            g = (1.0f - p.mix.x) * d * p.intensity.y + p.mix.x * g;
            bl = (1.0f - p.mix.x) * d * p.intensity.z + p.mix.x * bl;
#endif
            if (down) {
                r = shuffle(r, reverse);
                g = shuffle(g, reverse);
                bl = shuffle(bl, reverse);
            }
            kl_store_run(light, kl_light_index(&p, a0 + j, b, x0), &none, &p, r, g, bl, KL_LANES);
        }
        return;
    }
#endif
    for (int j = 0; j < KL_LANES && a0 + j < mu; ++j)
        for (int i = 0; i < p.ring.y; ++i) {
            __global const float* slot = ring + kl_plane(&p, i, 0) + cell + j;
            const float3 s = (float3)(slot[0], slot[ps], slot[2 * ps]);
#ifdef KL_RDRS10
            const float3 l = (1.0f - p.mix.x) * slot[3 * ps] * p.intensity.xyz + p.mix.x * s;
#else
            const float3 l = s;
#endif
            kl_store_light(light, &p, a0 + j, b, p.slice.z + i * p.ring.w, l);
        }
}

// The data volume in another layout (host dataSliceStrides): out[x * s.x + y * s.y + z * s.z]
// with axis axes.x fastest (s = 1 there), so that the slices of sweeps whose u is that axis are
// planes of rows of consecutive values (light scale 1). One work-item per run along axes.x at
// (axes.y, axes.z) = (gid 1, gid 2), KL_LANES values of it at a time.
__kernel void light_transpose(KL_DATA_BUFFER data, __global KL_DATA_T* out, int4 dims, int4 s,
                              int4 axes) {
    int c[3];
    const int f0 = get_global_id(0) * KL_LANES;
    c[axes.y] = get_global_id(1);
    c[axes.z] = get_global_id(2);
    const int n[3] = {dims.x, dims.y, dims.z};
    if (f0 >= n[axes.x] || c[axes.y] >= n[axes.y] || c[axes.z] >= n[axes.z])
        return;
    c[axes.x] = f0;
    __global KL_DATA_T* dst =
        out + (size_t)c[0] * (size_t)s.x + (size_t)c[1] * (size_t)s.y + (size_t)c[2] * (size_t)s.z;
    KL_DATA_BUFFER src =
        data + ((size_t)c[2] * (size_t)dims.y + (size_t)c[1]) * (size_t)dims.x + (size_t)c[0];
    const size_t step = axes.x == 0 ? 1 : axes.x == 1 ? (size_t)dims.x : (size_t)dims.x * dims.y;
    for (int j = 0; j < KL_LANES && f0 + j < n[axes.x]; ++j)
        dst[j] = src[(size_t)j * step];
}

// Planes x0 .. x0 + dims.w - 1 of the data with y fastest, then z (out[((x - x0) * nz + z) * ny +
// y]): the chunk a sweep along x at a light scale other than 1 reads its taps from
// (kl_scaled_sample). One work-item per run of KL_TRANSPOSE_ROWS values of y in plane z, all the
// chunk's x: it reads that many short rows of x and writes, per x, one run of y (whole cache
// lines for 8-bit data). With 16 lanes, blocks of 16 rows by 16 planes are transposed in
// registers (16 vector loads, KL_TRANSPOSE16, 16 vector stores); what is left of a run or of
// the chunk's planes is copied value by value.
#define KL_TRANSPOSE_ROWS 64
__kernel void light_transpose_planes(KL_DATA_BUFFER data, __global KL_DATA_T* out, int4 dims,
                                     int x0) {
    const int y0 = get_global_id(0) * KL_TRANSPOSE_ROWS, z = get_global_id(1);
    const int nx = dims.x, ny = dims.y, nz = dims.z, count = dims.w;
    if (y0 >= ny || z >= nz)
        return;
    const int rows = min(KL_TRANSPOSE_ROWS, ny - y0);
    KL_DATA_BUFFER src = data + ((size_t)z * (size_t)ny + (size_t)y0) * (size_t)nx + (size_t)x0;
    __global KL_DATA_T* dst = out + (size_t)z * (size_t)ny + (size_t)y0;
    const size_t plane = (size_t)nz * (size_t)ny;
#if KL_LANES == 16
    const int blockRows = rows & ~15, blockPlanes = count & ~15;
    for (int xb = 0; xb < blockPlanes; xb += 16)
        for (int jb = 0; jb < blockRows; jb += 16) {
            kl_data16 m[16];
            for (int i = 0; i < 16; ++i)
                m[i] = *(__global const kl_unaligned_data16*)(src + (size_t)(jb + i) * (size_t)nx +
                                                             (size_t)xb);
            KL_TRANSPOSE16(m);
            for (int t = 0; t < 16; ++t)
                *(__global kl_unaligned_data16*)(dst + (size_t)(xb + t) * plane + (size_t)jb) =
                    m[t];
        }
#else
    const int blockRows = 0, blockPlanes = 0;
#endif
    for (int x = 0; x < count; ++x) // the rows stay in the cache across x
        for (int j = x < blockPlanes ? blockRows : 0; j < rows; ++j)
            dst[(size_t)x * plane + (size_t)j] = src[(size_t)j * (size_t)nx + (size_t)x];
}
