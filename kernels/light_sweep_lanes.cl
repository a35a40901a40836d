// The light sweep of light_propagation.cl for CPU devices, eight cells per work-item in the
// lanes of float8 (docs/model.md "Light volume"; same recurrence, same arithmetic per cell).
// PoCL runs each work-item's code scalar (it cannot vectorize float4 code across work-items),
// so the lanes are written out by hand: the bilinear reads, the sampling's index arithmetic, the
// transfer function blend and the transcendentals of eight cells go through one vector
// instruction each. Loads that are not contiguous are gathered lane by lane.
// Slices are planar here: a ring slot is four planes (r, g, b and d, the RDRS10 direct factor) of
// kl_plane_stride floats, the product slice four planes of (m_u + 2) x (m_v + 2) plus padding, so
// eight neighbouring cells are eight consecutive floats. The light volume is light_propagation's
// (float4, x fastest), written by the gather (p.ring.z = 1) or by light_flush_lanes.
// Buffers only (never KL_USE_IMAGES); the host uses this file when the data volume has fewer than
// 2^31 voxels (32-bit lane indices). Options: KL_RDRS10, KL_SKIP_EMPTY as in light_propagation.cl.
#include "lanes.clh"
#include "light_store.clh"
#include "sampling.clh"
#include "shared_types.clh"
#include "transfer.clh"

#define KL_PAD 16 // floats after each plane, so that a vload8 at a row's end stays in the buffer

inline size_t kl_plane_stride(const LightParams* p) {
    return (size_t)p->slice.x * (size_t)p->slice.y + KL_PAD;
}
inline size_t kl_product_stride(const LightParams* p) {
    return (size_t)(p->slice.x + 2) * (size_t)(p->slice.y + 2) + KL_PAD;
}
// First float of channel c (0 r, 1 g, 2 b, 3 d) of ring slot `slot`.
inline size_t kl_plane(const LightParams* p, int slot, int c) {
    return ((size_t)slot * 4 + (size_t)c) * kl_plane_stride(p);
}

// Entry slice (M12): I in every cell, d = 1.
__kernel void light_entry_lanes(__global float* ring, __global float4* light, LightParams p) {
    const int a0 = get_global_id(0) * 8, b = get_global_id(1);
    if (a0 >= p.slice.x || b >= p.slice.y)
        return;
    const float value[4] = {p.intensity.x, p.intensity.y, p.intensity.z, 1.0f};
    for (int j = 0; j < 8 && a0 + j < p.slice.x; ++j) {
        const size_t cell = (size_t)b * (size_t)p.slice.x + (size_t)(a0 + j);
        for (int c = 0; c < 4; ++c)
            ring[kl_plane(&p, p.ring.y, c) + cell] = value[c];
        if (p.ring.z != 0)
            kl_store_light(light, &p, a0 + j, b, p.slice.z, p.intensity.xyz);
    }
}

// Channel c of the previous slice, bilinear at the eight lanes' points (a0 + wa, b0 + wb) with
// corners outside the slice reading `border` (M12).
inline float8 kl_bilinear_lanes(__global const float* plane, const LightParams* p, int8 a0,
                                float8 wa, int b0, float wb, float border, bool fast) {
    const int mu = p->slice.x, mv = p->slice.y;
    float8 c00, c10, c01, c11;
    if (fast) { // every corner inside and the lanes' corners consecutive
        __global const float* r0 = plane + (size_t)b0 * (size_t)mu + (size_t)a0.s0;
        __global const float* r1 = r0 + mu;
        c00 = vload8(0, r0);
        c10 = vload8(0, r0 + 1);
        c01 = vload8(0, r1);
        c11 = vload8(0, r1 + 1);
    } else {
        const int8 a1 = a0 + 1;
        const int8 in0 = a0 >= 0 && a0 < mu, in1 = a1 >= 0 && a1 < mu;
        const bool b0in = b0 >= 0 && b0 < mv, b1in = b0 + 1 >= 0 && b0 + 1 < mv;
        const int8 ca0 = clamp(a0, 0, mu - 1), ca1 = clamp(a1, 0, mu - 1);
        const int rb0 = clamp(b0, 0, mv - 1) * mu, rb1 = clamp(b0 + 1, 0, mv - 1) * mu;
        const float8 edge = (float8)(border);
        c00 = b0in ? select(edge, kl_gather(plane, rb0 + ca0), in0) : edge;
        c10 = b0in ? select(edge, kl_gather(plane, rb0 + ca1), in1) : edge;
        c01 = b1in ? select(edge, kl_gather(plane, rb1 + ca0), in0) : edge;
        c11 = b1in ? select(edge, kl_gather(plane, rb1 + ca1), in1) : edge;
    }
    return mix(mix(c00, c10, wa), mix(c01, c11, wa), (float8)(wb));
}

// Channel c of the transfer function at eight scalars (transfer.clh's rule).
inline float8 kl_transfer_channel(__global const float* table, int size, int8 i0, float8 w, int c) {
    const int8 k = i0 * 4 + c;
    return mix(kl_gather(table, k), kl_gather(table, k + 4), w);
}

// light_transmit for the eight extended cells ea0 .. ea0 + 7 of row eb.
__kernel void light_transmit_lanes(__global const float* volume, __global const float* transfer,
                                   __global const uchar* occupancy, __global const float* ring,
                                   __global float* product, LightParams p) {
    const int ea0 = get_global_id(0) * 8, eb = get_global_id(1);
    const int mu = p.slice.x, ew = mu + 2;
    if (ea0 >= ew || eb >= p.slice.y + 2)
        return;
    const int8 lane = (int8)(0, 1, 2, 3, 4, 5, 6, 7);
    const float8 qa = convert_float8(ea0 - 1 + lane) - p.offset.x;
    const float qb = (float)(eb - 1) - p.offset.y;
    const float8 fa = floor(qa);
    const int8 a0 = convert_int8(fa);
    const float8 wa = qa - fa;
    const float fb = floor(qb);
    const int b0 = (int)fb;
    const float wb = qb - fb;
    const bool fast =
        a0.s0 >= 0 && a0.s7 + 1 < mu && a0.s7 == a0.s0 + 7 && b0 >= 0 && b0 + 1 < p.slice.y;
    const int prev = p.ring.x;
    float8 lr =
        kl_bilinear_lanes(ring + kl_plane(&p, prev, 0), &p, a0, wa, b0, wb, p.intensity.x, fast);
    float8 lg =
        kl_bilinear_lanes(ring + kl_plane(&p, prev, 1), &p, a0, wa, b0, wb, p.intensity.y, fast);
    float8 lb =
        kl_bilinear_lanes(ring + kl_plane(&p, prev, 2), &p, a0, wa, b0, wb, p.intensity.z, fast);
#ifdef KL_RDRS10
    float8 ld = kl_bilinear_lanes(ring + kl_plane(&p, prev, 3), &p, a0, wa, b0, wb, 1.0f, fast);
#endif

    // World point of (q, K') as data cell coordinates, per world axis.
    const float3 U = convert_float3(p.axisU.xyz), V = convert_float3(p.axisV.xyz),
                 K = convert_float3(p.axisK.xyz);
    const float kk = (float)p.slice.w;
    const float8 ux = (qa * U.x + qb * V.x + kk * K.x + 0.5f) * p.cellToData.x;
    const float8 uy = (qa * U.y + qb * V.y + kk * K.y + 0.5f) * p.cellToData.y;
    const float8 uz = (qa * U.z + qb * V.z + kk * K.z + 0.5f) * p.cellToData.z;
    const int3 n = p.dims.xyz;
    int8 visible = ux >= 0.0f && ux <= (float)n.x && uy >= 0.0f && uy <= (float)n.y && uz >= 0.0f &&
                   uz <= (float)n.z;
#ifdef KL_SKIP_EMPTY
    {
        // An empty brick gives alpha = 0 exactly, hence tau = 1: same numbers, no sampling.
        const float inv = 1.0f / (float)p.bricks.w;
        const int8 bx = clamp(convert_int8(ux * inv), 0, p.bricks.x - 1);
        const int8 by = clamp(convert_int8(uy * inv), 0, p.bricks.y - 1);
        const int8 bz = clamp(convert_int8(uz * inv), 0, p.bricks.z - 1);
        const int8 bi = (bz * p.bricks.y + by) * p.bricks.x + bx;
        const int8 occupied =
            (int8)(occupancy[bi.s0], occupancy[bi.s1], occupancy[bi.s2], occupancy[bi.s3],
                   occupancy[bi.s4], occupancy[bi.s5], occupancy[bi.s6], occupancy[bi.s7]) != 0;
        visible = visible && occupied;
    }
#endif
    if (any(visible)) {
        const float8 f = kl_trilinear(volume, n, ux, uy, uz);
        const int size = p.dims.w;
        const float8 x = clamp(f, 0.0f, 1.0f) * (float)(size - 1);
        const int8 i0 = min(convert_int8(x), size - 2);
        const float8 w = x - convert_float8(i0);
        const float8 alpha =
            select((float8)(0.0f), kl_transfer_channel(transfer, size, i0, w, 3), visible);
        // A transparent lane has log T = 0, so tau = exp(0) = 1: its light passes unchanged.
        if (any(alpha > 0.0f)) {
            const float8 logT = p.offset.z * fmax(log1p(-clamp(alpha, 0.0f, 1.0f)), -16.118095651f);
            const float chi = p.offset.w;
            // M14: channels the material lacks are absorbed more; exponent >= 1.
            lr *= exp((1.0f + chi * (1.0f - kl_transfer_channel(transfer, size, i0, w, 0))) * logT);
            lg *= exp((1.0f + chi * (1.0f - kl_transfer_channel(transfer, size, i0, w, 1))) * logT);
            lb *= exp((1.0f + chi * (1.0f - kl_transfer_channel(transfer, size, i0, w, 2))) * logT);
#ifdef KL_RDRS10
            ld *= exp(logT);
#endif
        }
    }
#ifndef KL_RDRS10
    const float8 ld = (float8)(1.0f);
#endif
    const size_t stride = kl_product_stride(&p);
    __global float* out = product + (size_t)eb * (size_t)ew + (size_t)ea0;
    if (ea0 + 7 < ew) {
        vstore8(lr, 0, out);
        vstore8(lg, 0, out + stride);
        vstore8(lb, 0, out + 2 * stride);
        vstore8(ld, 0, out + 3 * stride);
    } else {
        for (int j = 0; ea0 + j < ew; ++j) {
            out[j] = kl_lane(lr, j);
            out[j + stride] = kl_lane(lg, j);
            out[j + 2 * stride] = kl_lane(lb, j);
            out[j + 3 * stride] = kl_lane(ld, j);
        }
    }
}

// light_gather for cells a0 .. a0 + 7 of row b: the 3x3 weighted sum of the products.
__kernel void light_gather_lanes(__global const float* product, __global float* ring,
                                 __global float4* light, LightParams p) {
    const int a0 = get_global_id(0) * 8, b = get_global_id(1);
    const int mu = p.slice.x, ew = mu + 2;
    if (a0 >= mu || b >= p.slice.y)
        return;
    const size_t stride = kl_product_stride(&p);
    float8 s[3];
    for (int c = 0; c < 3; ++c) {
        __global const float* plane = product + (size_t)c * stride + (size_t)a0;
        float8 sum = (float8)(0.0f);
        for (int tv = 0; tv < 3; ++tv) {
            __global const float* row = plane + (size_t)(b + tv) * (size_t)ew;
            const float4 w = p.weights[tv];
            sum += w.x * vload8(0, row) + w.y * vload8(0, row + 1) + w.z * vload8(0, row + 2);
        }
        s[c] = sum;
    }
    const float8 d =
        vload8(0, product + 3 * stride + (size_t)(b + 1) * (size_t)ew + (size_t)(a0 + 1));
    const size_t cell = (size_t)b * (size_t)mu + (size_t)a0;
    __global float* next = ring + kl_plane(&p, p.ring.y, 0) + cell;
    const size_t ps = kl_plane_stride(&p);
    const bool full = a0 + 7 < mu;
    if (full) {
        vstore8(s[0], 0, next);
        vstore8(s[1], 0, next + ps);
        vstore8(s[2], 0, next + 2 * ps);
        vstore8(d, 0, next + 3 * ps);
    } else {
        for (int j = 0; a0 + j < mu; ++j) {
            next[j] = kl_lane(s[0], j);
            next[j + ps] = kl_lane(s[1], j);
            next[j + 2 * ps] = kl_lane(s[2], j);
            next[j + 3 * ps] = kl_lane(d, j);
        }
    }
    if (p.ring.z == 0) // light_flush_lanes stores the light from the slot
        return;
#ifdef KL_RDRS10
    const float beta = p.mix.x;
    const float8 lr = (1.0f - beta) * d * p.intensity.x + beta * s[0];
    const float8 lg = (1.0f - beta) * d * p.intensity.y + beta * s[1];
    const float8 lb = (1.0f - beta) * d * p.intensity.z + beta * s[2];
#else
    const float8 lr = s[0], lg = s[1], lb = s[2];
#endif
    for (int j = 0; j < 8 && a0 + j < mu; ++j)
        kl_store_light(light, &p, a0 + j, b, p.slice.z,
                       (float3)(kl_lane(lr, j), kl_lane(lg, j), kl_lane(lb, j)));
}

// light_flush for cells a0 .. a0 + 7 of the slots 0 .. p.ring.y - 1 (slices p.slice.z + i
// p.ring.w): each lane writes a run of consecutive x.
__kernel void light_flush_lanes(__global const float* ring, __global float4* light, LightParams p) {
    const int a0 = get_global_id(0) * 8, b = get_global_id(1);
    const int mu = p.slice.x;
    if (a0 >= mu || b >= p.slice.y)
        return;
    const size_t cell = (size_t)b * (size_t)mu + (size_t)a0;
    const size_t ps = kl_plane_stride(&p);
    for (int j = 0; j < 8 && a0 + j < mu; ++j)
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
