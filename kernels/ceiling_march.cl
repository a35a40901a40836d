// The machine's ray-marching ceiling (keylight bench, part "ceiling"): the ray cast's rays, box
// and sample positions (docs/model.md "Camera", "Ray march"), with only a trilinear sample of a
// float buffer and a bare front-to-back composite per step: no transfer function, no shading,
// no early termination. Its samples per second bound what raycast.cl can reach on a device.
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
