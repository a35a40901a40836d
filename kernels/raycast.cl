// Front-to-back ray casting (M17-M23, docs/model.md "Camera" and "Ray march").
//   volume: data f (n, x fastest); shape: g volume (n); light: light volume (m, rgba, rgb = L);
//   transfer: table of p.dims.w float4 entries; image: width * height float4, row 0 at the top.
// Options (each cue is compiled out when its mode does not use it, never multiplied by 1):
//   KL_CUE_GI (light volume), KL_CUE_L (fill light, needs the gradient), KL_CUE_O (shape factor),
//   KL_ORTHO (orthographic camera), KL_USE_IMAGES (sample images instead of buffers),
//   KL_SKIP_EMPTY (leap over bricks the occupancy grid marks empty; same samples, same image),
//   KL_LIGHT_HALF / KL_LIGHT_BYTE, KL_SHAPE_HALF / KL_SHAPE_BYTE (stored formats, storage.clh;
//   decoded with p.lightDecode and p.shapeDecode).
//   KL_PART (host/distributed.*): a rank's part of a distributed render: the box is the whole
//   volume's (p.halfExtent), the grids are the rank's slab plus ghost layers starting at global
//   voxel z = p.part.z, only samples with global u_z in [p.part.x, p.part.y) count, and the pixel
//   is premultiplied (rgb, 1 - T) for IceT's blend (the host sets background 0, no termination).
#include "sampling.clh"
#include "shared_types.clh"
#include "storage.clh"
#include "transfer.clh"

#ifdef KL_CUE_L
// Central differences of the trilinear sample at u +- one voxel on each axis (M17), times 1/(2s).
inline float3 kl_gradient(KL_SCALAR_GRID volume, int3 n, float3 u, float3 halfInvSpacing) {
#ifndef KL_USE_IMAGES
    // Away from the border the six taps share the centre sample's fractional weights, so they
    // need only the 2x2x2 centre block plus one layer of 4 voxels on each side of each axis (32
    // loads instead of 48). The arithmetic is the generic rule's, in the same order.
    const float3 x = u - 0.5f;
    if (all(x >= (float3)(1.0f)) && all(x < convert_float3(n - 2))) {
        const int3 i = convert_int3(floor(x));
        const float3 w = x - convert_float3(i);
        const size_t sy = (size_t)n.x, sz = (size_t)n.x * (size_t)n.y;
        __global const float* o = volume + (size_t)i.z * sz + (size_t)i.y * sy + (size_t)i.x;
#define V(dx, dy, dz) o[(dz) * (ptrdiff_t)sz + (dy) * (ptrdiff_t)sy + (dx)]
#define TRI(ax, ay, az)                                                                            \
    mix(mix(mix(V(ax, ay, az), V(ax + 1, ay, az), w.x),                                            \
            mix(V(ax, ay + 1, az), V(ax + 1, ay + 1, az), w.x), w.y),                              \
        mix(mix(V(ax, ay, az + 1), V(ax + 1, ay, az + 1), w.x),                                    \
            mix(V(ax, ay + 1, az + 1), V(ax + 1, ay + 1, az + 1), w.x), w.y),                      \
        w.z)
        const float3 grad = (float3)(TRI(1, 0, 0) - TRI(-1, 0, 0), TRI(0, 1, 0) - TRI(0, -1, 0),
                                     TRI(0, 0, 1) - TRI(0, 0, -1));
#undef TRI
#undef V
        return grad * halfInvSpacing;
    }
#endif
    const float3 grad = (float3)(kl_sample_scalar(volume, n, u + (float3)(1.0f, 0, 0)) -
                                     kl_sample_scalar(volume, n, u - (float3)(1.0f, 0, 0)),
                                 kl_sample_scalar(volume, n, u + (float3)(0, 1.0f, 0)) -
                                     kl_sample_scalar(volume, n, u - (float3)(0, 1.0f, 0)),
                                 kl_sample_scalar(volume, n, u + (float3)(0, 0, 1.0f)) -
                                     kl_sample_scalar(volume, n, u - (float3)(0, 0, 1.0f)));
    return grad * halfInvSpacing;
}

// M17/M18: Blinn-Phong with |N.l|; an undefined normal gives k_a + k_d and no specular.
inline float kl_fill_light(KL_SCALAR_GRID volume, const RaycastParams* p, float3 pos, float3 u,
                           float3 dir) {
    const float3 grad = kl_gradient(volume, p->dims.xyz, u, 0.5f * p->invSpacing.xyz);
    const float len = length(grad);
    if (len < p->march.w)
        return p->fill.x + p->fill.y;
    const float3 normal = -grad / len;
    const float3 l = normalize(p->fillPos.xyz - pos);
    const float3 h = normalize(l - dir);
    const float nh = dot(normal, h);
    // nh^n for nh > 0 as exp2(n log2 nh), cheaper than pow on PoCL (6 % of a GI+L+O frame on
    // bonsai), relative error about n ulp; pow(0, n) is 0 for n > 0 (1 for n = 0).
    const float specular =
        nh > 0.0f ? exp2(p->fill.w * log2(nh)) : (p->fill.w > 0.0f ? 0.0f : 1.0f);
    return p->fill.x + p->fill.y * fabs(dot(normal, l)) + p->fill.z * specular;
}
#endif

// Ray parameter where the ray leaves the box [lo, hi].
inline float kl_exit(float3 origin, float3 inv, float3 lo, float3 hi) {
    const float3 ta = (lo - origin) * inv, tb = (hi - origin) * inv;
    const float3 tmax = fmax(ta, tb);
    return fmin(fmin(tmax.x, tmax.y), tmax.z);
}

__kernel void raycast(KL_SCALAR_GRID volume, KL_SHAPE_GRID shape, KL_LIGHT_GRID light,
                      __global const float4* transfer, __global const uchar* occupancy,
                      __global float4* image, RaycastParams p) {
    const int px = get_global_id(0), py = get_global_id(1);
    if (px >= p.image.x || py >= p.image.y)
        return;
    const float sx = (2.0f * ((float)px + 0.5f) / (float)p.image.x - 1.0f) * p.screen.x;
    const float sy = (1.0f - 2.0f * ((float)py + 0.5f) / (float)p.image.y) * p.screen.y;
#ifdef KL_ORTHO
    const float3 origin = p.eye.xyz + p.screen.z * (sx * p.right.xyz + sy * p.up.xyz);
    const float3 dir = p.forward.xyz;
#else
    const float3 origin = p.eye.xyz;
    const float3 dir = normalize(p.forward.xyz + sx * p.right.xyz + sy * p.up.xyz);
#endif
    // Slab intersection with [-h, h].
    const float3 inv = 1.0f / dir;
    const float3 ta = (-p.halfExtent.xyz - origin) * inv, tb = (p.halfExtent.xyz - origin) * inv;
    const float3 tmin = fmin(ta, tb), tmax = fmax(ta, tb);
    const float t0 = fmax(fmax(fmax(tmin.x, tmin.y), tmin.z), 0.0f);
    const float t1 = fmin(fmin(tmax.x, tmax.y), tmax.z);

    float3 acc = (float3)(0.0f);
    float transmittance = 1.0f;
    const int3 n = p.dims.xyz;
#ifdef KL_CUE_GI
    // M19: Henyey-Greenstein, isotropic = 1; constant along a ray.
    const float g = p.shading.y;
    const float cosTheta = -dot(p.keyDir.xyz, dir);
    // b^1.5 as b sqrt(b) (b >= (1 - |g|)^2 > 0): pow cost 3 % of a GI frame on PoCL.
    const float base = 1.0f + g * g - 2.0f * g * cosTheta;
    const float phase = (1.0f - g * g) / (base * sqrt(base));
#endif
    const float step = p.march.x;
    // Samples sit at t0 + (i + 0.5) step whatever is skipped, so skipping never moves a sample.
    int i = 0;
    float tEnd = t1;
#ifdef KL_SKIP_EMPTY
    {
        // Start and stop at the tight box of the visible bricks.
        const float3 va = (p.visibleLo.xyz - origin) * inv, vb = (p.visibleHi.xyz - origin) * inv;
        const float3 vmin = fmin(va, vb), vmax = fmax(va, vb);
        const float vt0 = fmax(fmax(vmin.x, vmin.y), vmin.z);
        tEnd = fmin(t1, fmin(fmin(vmax.x, vmax.y), vmax.z));
        if (p.visibleLo.w == 0.0f) // nothing visible at all
            tEnd = t0;
        i = max(0, (int)ceil((vt0 - t0) / step - 0.5f));
    }
    const float3 brickSize = (float)p.bricks.w * p.spacing.xyz;
#endif
#ifdef KL_PART
    if (fabs(dir.z) > 1e-12f) { // only the t range that crosses this part's slab, one step wider
        const float za = p.part.x * p.spacing.z - p.halfExtent.z;
        const float zb = p.part.y * p.spacing.z - p.halfExtent.z;
        const float sa = (za - origin.z) * inv.z, sb = (zb - origin.z) * inv.z;
        i = max(i, (int)ceil((fmin(sa, sb) - t0) / step - 0.5f) - 1);
        tEnd = fmin(tEnd, fmax(sa, sb) + step);
    }
#endif
    for (;; ++i) {
        const float t = t0 + ((float)i + 0.5f) * step;
        if (!(t < tEnd))
            break;
        const float3 pos = origin + t * dir;
#ifdef KL_PART
        // Ownership on the global coordinate, the same float in every rank: each sample counts in
        // exactly one part. u - an integer is exact, so the weights are the global ones.
        const float3 ug = (pos + p.halfExtent.xyz) * p.invSpacing.xyz;
        if (!(ug.z >= p.part.x && ug.z < p.part.y))
            continue;
        const float3 u = ug - (float3)(0.0f, 0.0f, p.part.z);
#else
        const float3 u = (pos + p.halfExtent.xyz) * p.invSpacing.xyz;
#endif
#ifdef KL_SKIP_EMPTY
        const int3 b = kl_brick_of(p.bricks, u);
        if (!kl_brick_visible(occupancy, p.bricks, b)) {
            // Leap to the first sample past this brick (at least one sample on).
            const float3 lo = convert_float3(b) * brickSize - p.halfExtent.xyz;
            const float tExit = kl_exit(origin, inv, lo, lo + brickSize);
            i = max(i, (int)ceil((tExit - t0) / step - 0.5f) - 1);
            continue;
        }
#endif
        const float4 tf = kl_transfer(transfer, p.dims.w, kl_sample_scalar(volume, n, u));
        if (tf.w <= 0.0f) // transparent: adds nothing, skip the shading (docs/model.md)
            continue;
        const float logT = kl_log_transmittance(tf.w, p.march.y);
        const float alpha = -expm1(logT);
        float3 c = tf.xyz;
#ifdef KL_CUE_GI
        c *= phase *
             kl_sample_light(light, p.lightDims.xyz, u * p.lightCellScale.xyz, p.lightDecode);
#endif
#ifdef KL_CUE_L
        c *= kl_fill_light(volume, &p, pos, u, dir);
#endif
#ifdef KL_CUE_O
        c *= clamp(kl_sample_shape(shape, n, u, p.shapeDecode.xy) + p.shading.x, 0.0f, 1.0f);
#endif
        acc += transmittance * alpha * c;
        transmittance *= 1.0f - alpha;
        if (transmittance < p.march.z)
            break;
    }
    const float3 pixel = acc + transmittance * p.background.xyz;
#ifdef KL_PART
    image[(size_t)py * (size_t)p.image.x + (size_t)px] = (float4)(pixel, 1.0f - transmittance);
#else
    image[(size_t)py * (size_t)p.image.x + (size_t)px] = (float4)(pixel, 1.0f);
#endif
}
