// The machine's ray-marching ceiling (keylight bench, part "ceiling"): the ray cast's rays, box
// and sample positions (docs/model.md "Camera", "Ray march"), with only a trilinear sample of a
// float buffer and a bare front-to-back composite per step: no transfer function, no shading,
// no early termination. Its samples per second bound what raycast.cl can reach on a device
// (ceiling_march_lanes below: the same for its CPU form, KL_LANES 8).
//   volume: data f (n = dims.xyz, x fastest); image: width * height float4 (rgb = composite,
//   w = transmittance), row 0 at the top; counts: samples marched per pixel.
//   eye, forward, right, up: camera (world); screen: x tan(fov/2) * W/H, y tan(fov/2);
//   halfExtent: h = n * s / 2 (world); invSpacing: 1 / s; march: x step (world), y opacity per
//   unit f; size: x width, y height.
// Self-contained on purpose (no sampling.clh): the ceiling must not move when the renderer's
// sampling code is tuned.

inline float cm_sample(__global const float* grid, int3 n, float3 u) {
    const float3 x = clamp(u - 0.5f, (float3)(0.0f), convert_float3(n - 1));
    const int3 i0 = min(convert_int3(floor(x)), max(n - 2, (int3)(0)));
    const int3 i1 = min(i0 + 1, n - 1);
    const float3 w = x - convert_float3(i0);
    const size_t sy = (size_t)n.x, sz = (size_t)n.x * (size_t)n.y;
    const size_t z0 = (size_t)i0.z * sz, z1 = (size_t)i1.z * sz;
    const size_t y0 = (size_t)i0.y * sy, y1 = (size_t)i1.y * sy;
    const float c00 = mix(grid[z0 + y0 + i0.x], grid[z0 + y0 + i1.x], w.x);
    const float c10 = mix(grid[z0 + y1 + i0.x], grid[z0 + y1 + i1.x], w.x);
    const float c01 = mix(grid[z1 + y0 + i0.x], grid[z1 + y0 + i1.x], w.x);
    const float c11 = mix(grid[z1 + y1 + i0.x], grid[z1 + y1 + i1.x], w.x);
    return mix(mix(c00, c10, w.y), mix(c01, c11, w.y), w.z);
}

__kernel void ceiling_march(__global const float* volume, __global float4* image,
                            __global uint* counts, float4 eye, float4 forward, float4 right,
                            float4 up, float4 screen, float4 halfExtent, float4 invSpacing,
                            float4 march, int4 dims, int4 size) {
    const int px = get_global_id(0), py = get_global_id(1);
    if (px >= size.x || py >= size.y)
        return;
    const float sx = (2.0f * ((float)px + 0.5f) / (float)size.x - 1.0f) * screen.x;
    const float sy = (1.0f - 2.0f * ((float)py + 0.5f) / (float)size.y) * screen.y;
    const float3 origin = eye.xyz;
    const float3 dir = normalize(forward.xyz + sx * right.xyz + sy * up.xyz);
    const float3 inv = 1.0f / dir;
    const float3 ta = (-halfExtent.xyz - origin) * inv, tb = (halfExtent.xyz - origin) * inv;
    const float3 tmin = fmin(ta, tb), tmax = fmax(ta, tb);
    const float t0 = fmax(fmax(fmax(tmin.x, tmin.y), tmin.z), 0.0f);
    const float t1 = fmin(fmin(tmax.x, tmax.y), tmax.z);
    const int3 n = dims.xyz;
    float acc = 0.0f, transmittance = 1.0f;
    uint samples = 0;
    for (float k = 0.5f;; k += 1.0f) {
        const float t = t0 + k * march.x;
        if (!(t < t1))
            break;
        const float3 u = (origin + t * dir + halfExtent.xyz) * invSpacing.xyz;
        const float f = cm_sample(volume, n, u);
        const float alpha = clamp(f * march.y, 0.0f, 1.0f);
        acc += transmittance * alpha * f;
        transmittance *= 1.0f - alpha;
        ++samples;
    }
    const size_t i = (size_t)py * (size_t)size.x + (size_t)px;
    image[i] = (float4)(acc, acc, acc, transmittance);
    counts[i] = samples;
}

// The same march with eight rays (pixels px0 .. px0 + 7 of a row) per work-item in float8
// lanes, as raycast.cl at KL_LANES 8 packs the ray cast on CPU devices; the bench takes the faster of
// the two as the ceiling. Loads are gathered lane by lane.
inline float8 cm_gather(__global const float* a, int8 i) {
    return (float8)(a[i.s0], a[i.s1], a[i.s2], a[i.s3], a[i.s4], a[i.s5], a[i.s6], a[i.s7]);
}

__kernel void ceiling_march_lanes(__global const float* volume, __global float4* image,
                                  __global uint* counts, float4 eye, float4 forward, float4 right,
                                  float4 up, float4 screen, float4 halfExtent, float4 invSpacing,
                                  float4 march, int4 dims, int4 size) {
    const int px0 = get_global_id(0) * 8, py = get_global_id(1);
    if (px0 >= size.x || py >= size.y)
        return;
    const int8 lane = (int8)(0, 1, 2, 3, 4, 5, 6, 7);
    const float8 sx =
        (2.0f * (convert_float8(px0 + lane) + 0.5f) / (float)size.x - 1.0f) * screen.x;
    const float sy = (1.0f - 2.0f * ((float)py + 0.5f) / (float)size.y) * screen.y;
    const float8 rx = forward.x + sx * right.x + sy * up.x;
    const float8 ry = forward.y + sx * right.y + sy * up.y;
    const float8 rz = forward.z + sx * right.z + sy * up.z;
    const float8 rl = sqrt(rx * rx + ry * ry + rz * rz);
    const float8 dx = rx / rl, dy = ry / rl, dz = rz / rl;
    const float8 ix = 1.0f / dx, iy = 1.0f / dy, iz = 1.0f / dz;
    const float3 h = halfExtent.xyz;
    const float8 tax = (-h.x - eye.x) * ix, tbx = (h.x - eye.x) * ix;
    const float8 tay = (-h.y - eye.y) * iy, tby = (h.y - eye.y) * iy;
    const float8 taz = (-h.z - eye.z) * iz, tbz = (h.z - eye.z) * iz;
    const float8 t0 =
        fmax(fmax(fmax(fmin(tax, tbx), fmin(tay, tby)), fmin(taz, tbz)), (float8)(0.0f));
    const float8 t1 = fmin(fmin(fmax(tax, tbx), fmax(tay, tby)), fmax(taz, tbz));
    const int3 n = dims.xyz;
    const int sY = n.x, sZ = n.x * n.y;
    float8 acc = 0.0f, transmittance = 1.0f;
    int8 samples = 0;
    int8 active = px0 + lane < size.x;
    for (float k = 0.5f;; k += 1.0f) {
        const float8 t = t0 + k * march.x;
        active = active & (t < t1);
        if (!any(active))
            break;
        const float8 x =
            clamp((eye.x + t * dx + h.x) * invSpacing.x - 0.5f, 0.0f, (float)(n.x - 1));
        const float8 y =
            clamp((eye.y + t * dy + h.y) * invSpacing.y - 0.5f, 0.0f, (float)(n.y - 1));
        const float8 z =
            clamp((eye.z + t * dz + h.z) * invSpacing.z - 0.5f, 0.0f, (float)(n.z - 1));
        const int8 x0 = min(convert_int8(floor(x)), max(n.x - 2, 0));
        const int8 y0 = min(convert_int8(floor(y)), max(n.y - 2, 0));
        const int8 z0 = min(convert_int8(floor(z)), max(n.z - 2, 0));
        const int8 x1 = min(x0 + 1, n.x - 1), y1 = min(y0 + 1, n.y - 1), z1 = min(z0 + 1, n.z - 1);
        const float8 wx = x - convert_float8(x0), wy = y - convert_float8(y0),
                     wz = z - convert_float8(z0);
        const int8 r00 = z0 * sZ + y0 * sY, r10 = z0 * sZ + y1 * sY;
        const int8 r01 = z1 * sZ + y0 * sY, r11 = z1 * sZ + y1 * sY;
        const float8 c00 = mix(cm_gather(volume, r00 + x0), cm_gather(volume, r00 + x1), wx);
        const float8 c10 = mix(cm_gather(volume, r10 + x0), cm_gather(volume, r10 + x1), wx);
        const float8 c01 = mix(cm_gather(volume, r01 + x0), cm_gather(volume, r01 + x1), wx);
        const float8 c11 = mix(cm_gather(volume, r11 + x0), cm_gather(volume, r11 + x1), wx);
        const float8 f = mix(mix(c00, c10, wy), mix(c01, c11, wy), wz);
        const float8 alpha = select((float8)(0.0f), clamp(f * march.y, 0.0f, 1.0f), active);
        acc += transmittance * alpha * f;
        transmittance *= 1.0f - alpha;
        samples -= active; // active lanes are -1
    }
    float a[8], tr[8];
    int c[8];
    vstore8(acc, 0, a);
    vstore8(transmittance, 0, tr);
    vstore8(samples, 0, c);
    for (int j = 0; j < 8 && px0 + j < size.x; ++j) {
        const size_t i = (size_t)py * (size_t)size.x + (size_t)(px0 + j);
        image[i] = (float4)(a[j], a[j], a[j], tr[j]);
        counts[i] = (uint)c[j];
    }
}
