// Packing the float g and light volumes (written by shape_filter.cl and light_sweep.cl)
// into the stored formats the ray cast samples (docs/model.md "Storage precision"), and the
// range of g that the 8-bit g encoding spans. One work-item per voxel or cell.
//   g: count floats; light: count float4 (rgb = L, w unused), x fastest.
//   half: binary16 rounded to nearest even; 8-bit: round to nearest, saturated to 0..255.
#include "sampling.clh"
__kernel void shape_pack_half(__global const float* g, __global half* out, ulong count) {
    const size_t i = get_global_id(0);
    if (i < count)
        vstore_half_rte(g[i], i, out);
}

// window: x: lo = g_min, y: 255 / (g_max - g_min) (0 for a constant volume).
__kernel void shape_pack_byte(__global const float* g, __global uchar* out, ulong count,
                              float2 window) {
    const size_t i = get_global_id(0);
    if (i < count)
        out[i] = convert_uchar_sat_rte((g[i] - window.x) * window.y);
}

__kernel void light_pack_half(__global const float4* light, __global half* out, ulong count) {
    const size_t i = get_global_id(0);
    if (i < count)
        vstore_half4_rte(light[i], i, out);
}

// inverse: rgb: 255 / I_c (0 where I_c = 0), w: 0. Stores L_c / I_c in [0, 1] as unorm8.
// KL_PACK_CELLS cells per work-item (1, or 16 on CPU devices: four float16 products and four
// uchar16 conversions per 16 cells, the same product and rounding per channel).
#ifndef KL_PACK_CELLS
#define KL_PACK_CELLS 1
#endif
#if KL_PACK_CELLS == 16
typedef float16 __attribute__((aligned(4))) kl_float16_u;
typedef uchar16 __attribute__((aligned(1))) kl_uchar16_u;
#endif
__kernel void light_pack_byte(__global const float4* light, __global uchar4* out, ulong count,
                              float4 inverse) {
    const size_t i0 = get_global_id(0) * (size_t)KL_PACK_CELLS;
#if KL_PACK_CELLS == 16
    if (i0 + 16 <= count) {
        const float16 inv = (float16)(inverse, inverse, inverse, inverse);
        __global const float* in = (__global const float*)(light + i0);
        __global uchar* o = (__global uchar*)(out + i0);
        for (int j = 0; j < 4; ++j) // whole-vector moves (vload16 / vstore16 come out in pieces)
            *(__global kl_uchar16_u*)(o + 16 * j) =
                convert_uchar16_sat_rte(*(__global const kl_float16_u*)(in + 16 * j) * inv);
        return;
    }
#endif
    for (size_t i = i0; i < i0 + KL_PACK_CELLS && i < count; ++i)
        out[i] = convert_uchar4_sat_rte(light[i] * inverse);
}

// Min and max of g: work-item j covers the contiguous chunk [j chunk, (j + 1) chunk) and writes
// partial[j] = (min, max) (inf, -inf when the chunk is empty); the host folds the partials.
__kernel void shape_range(__global const float* g, __global float2* partial, ulong count,
                          ulong chunk) {
    const size_t j = get_global_id(0);
    const size_t begin = j * chunk, end = min((size_t)count, begin + (size_t)chunk);
    float lo = INFINITY, hi = -INFINITY;
    for (size_t i = begin; i < end; ++i) {
        lo = fmin(lo, g[i]);
        hi = fmax(hi, g[i]);
    }
    partial[j] = (float2)(lo, hi);
}

#ifdef KL_USE_IMAGES
// Probe of the device's image path for a format: out[0] = the linear sample at cell coordinate u
// (host/storage.cpp checks it against the texels it wrote).
__kernel void image_probe(__read_only image3d_t image, __global float4* out, float4 u) {
    out[0] = read_imagef(image, kl_linear_sampler, u);
}
#endif
