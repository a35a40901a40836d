// Light volume sweep (M10-M15, docs/model.md "Light volume"). Per slice, two kernels:
//  light_transmit: P(q) = L_prev(q) * tau(q) at the tap points q = (a - o_u, b - o_v) of every cell
//    (a, b) of an extended grid (m_u + 2) x (m_v + 2), a, b in [-1, m]. Tap t of cell (a, b) is
//    q_t = (a + t_u - o_u, b + t_v - o_v), i.e. the tap point of cell (a + t_u, b + t_v), so each
//    product is computed once instead of 9 times, with the same value.
//  light_gather: L_K(a, b) = sum_t w_t P(a + t_u, b + t_v), written to the next slice and the
//  volume.
// Slices live in a ring of slots of m_u * m_v float4, u fastest: rgb = scattered light S, w =
// RDRS10 direct factor d. p.ring.x is the slot read, p.ring.y the slot written. Light volume: m.x *
// m.y * m.z float4 (rgb = L), x fastest. When the sweep runs along x, a slice is a plane of cells
// m.x apart: writing it cell by cell touches a new cache line (and page) per cell. Then the gather
// leaves the volume alone (p.ring.z = 0) and light_flush copies the ring's last slices into it,
// each work-item writing a run of consecutive x. With axis blending (docs/model.md) each sweep adds
// its weight times its light to the volume: p.mix.y = weight, p.mix.z = 1 when the volume already
// holds an earlier sweep (else overwritten). Options: KL_RDRS10 keeps the direct term (M15);
// KL_USE_IMAGES samples the data from an image; KL_SKIP_EMPTY skips sampling in bricks the
// occupancy grid marks empty.
#include "light_store.clh"
#include "sampling.clh"
#include "shared_types.clh"
#include "transfer.clh"

inline size_t kl_slot(const LightParams* p, int slot) {
    return (size_t)slot * (size_t)p->slice.x * (size_t)p->slice.y;
}

// Entry slice: unattenuated light I everywhere (M12).
__kernel void light_entry(__global float4* ring, __global float4* light, LightParams p) {
    const int a = get_global_id(0), b = get_global_id(1);
    if (a >= p.slice.x || b >= p.slice.y)
        return;
    ring[kl_slot(&p, p.ring.y) + (size_t)b * (size_t)p.slice.x + (size_t)a] =
        (float4)(p.intensity.xyz, 1.0f);
    if (p.ring.z != 0)
        kl_store_light(light, &p, a, b, p.slice.z, p.intensity.xyz);
}

// Bilinear read of the previous slice; corners outside the slice read the border (I, 1) (M12).
inline float4 kl_slice_bilinear(__global const float4* slice, const LightParams* p, float qa,
                                float qb) {
    const float fa = floor(qa), fb = floor(qb);
    const int a0 = (int)fa, b0 = (int)fb;
    const float wa = qa - fa, wb = qb - fb;
    const float4 border = (float4)(p->intensity.xyz, 1.0f);
    float4 c[4];
    for (int j = 0; j < 4; ++j) {
        const int a = a0 + (j & 1), b = b0 + (j >> 1);
        const bool inside = a >= 0 && a < p->slice.x && b >= 0 && b < p->slice.y;
        c[j] = inside ? slice[(size_t)b * (size_t)p->slice.x + (size_t)a] : border;
    }
    return mix(mix(c[0], c[1], wa), mix(c[2], c[3], wa), wb);
}

__kernel void light_transmit(KL_SCALAR_GRID volume, __global const float4* transfer,
                             __global const uchar* occupancy, __global const float4* ring,
                             __global float4* product, LightParams p) {
    const int ea = get_global_id(0), eb = get_global_id(1);
    const int ew = p.slice.x + 2;
    if (ea >= ew || eb >= p.slice.y + 2)
        return;
    __global const float4* prev = ring + kl_slot(&p, p.ring.x);
    const float qa = (float)(ea - 1) - p.offset.x, qb = (float)(eb - 1) - p.offset.y;
    const float4 lprev = kl_slice_bilinear(prev, &p, qa, qb);

    // World point of (q, K') as a data cell coordinate.
    const float3 index = qa * convert_float3(p.axisU.xyz) + qb * convert_float3(p.axisV.xyz) +
                         (float)p.slice.w * convert_float3(p.axisK.xyz);
    const float3 u = (index + 0.5f) * p.cellToData.xyz;
    float4 tf = (float4)(0.0f);
    bool visible = kl_inside(p.dims.xyz, u);
#ifdef KL_SKIP_EMPTY
    // An empty brick gives alpha = 0 exactly, hence tau = 1: same numbers, no sampling.
    visible = visible && kl_brick_visible(occupancy, p.bricks, kl_brick_of(p.bricks, u));
#endif
    if (visible)
        tf = kl_transfer(transfer, p.dims.w, kl_sample_scalar(volume, p.dims.xyz, u));
    float4 out = (float4)(lprev.xyz, 1.0f);
#ifdef KL_RDRS10
    out.w = lprev.w;
#endif
    // A transparent tap has log T = 0 exactly, so tau = exp(0) = 1: the same numbers without
    // the four transcendentals (most taps of a typical volume are transparent).
    if (tf.w > 0.0f) {
        const float logT = kl_log_transmittance(tf.w, p.offset.z);
        // M14: channels the material lacks are absorbed more; exponent >= 1, so never lighter.
        out.xyz *= exp((1.0f + p.offset.w * (1.0f - tf.xyz)) * logT);
#ifdef KL_RDRS10
        out.w *= exp(logT);
#endif
    }
    product[(size_t)eb * (size_t)ew + (size_t)ea] = out;
}

__kernel void light_gather(__global const float4* product, __global float4* ring,
                           __global float4* light, LightParams p) {
    const int a = get_global_id(0), b = get_global_id(1);
    if (a >= p.slice.x || b >= p.slice.y)
        return;
    __global float4* next = ring + kl_slot(&p, p.ring.y);
    const size_t ew = (size_t)p.slice.x + 2;
    float3 s = (float3)(0.0f);
    for (int tv = 0; tv < 3; ++tv) {
        __global const float4* row = product + (size_t)(b + tv) * ew + (size_t)a;
        const float4 w = p.weights[tv];
        s += w.x * row[0].xyz + w.y * row[1].xyz + w.z * row[2].xyz;
    }
    const float d = product[(size_t)(b + 1) * ew + (size_t)(a + 1)].w;
    next[(size_t)b * (size_t)p.slice.x + (size_t)a] = (float4)(s, d);
#ifdef KL_RDRS10
    const float3 l = (1.0f - p.mix.x) * d * p.intensity.xyz + p.mix.x * s;
#else
    const float3 l = s;
#endif
    if (p.ring.z != 0) // else light_flush stores it from the slot
        kl_store_light(light, &p, a, b, p.slice.z, l);
}

// Stores the light of slots 0 .. p.ring.y - 1, slices p.slice.z + i * p.ring.w, into the volume.
// The slot holds S (and d for RDRS10); the stored L is recombined exactly as light_gather does.
__kernel void light_flush(__global const float4* ring, __global float4* light, LightParams p) {
    const int a = get_global_id(0), b = get_global_id(1);
    if (a >= p.slice.x || b >= p.slice.y)
        return;
    const size_t cell = (size_t)b * (size_t)p.slice.x + (size_t)a;
    for (int i = 0; i < p.ring.y; ++i) {
        const float4 v = ring[kl_slot(&p, i) + cell];
#ifdef KL_RDRS10
        const float3 l = (1.0f - p.mix.x) * v.w * p.intensity.xyz + p.mix.x * v.xyz;
#else
        const float3 l = v.xyz;
#endif
        kl_store_light(light, &p, a, b, p.slice.z + i * p.ring.w, l);
    }
}
