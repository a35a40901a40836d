// raycast.cl for CPU devices: eight rays (pixels px0 .. px0 + 7 of one row) per work-item in the
// lanes of float8. Same rays, same sample positions, same arithmetic per sample as raycast.cl
// (docs/model.md "Camera" and "Ray march"); PoCL cannot vectorize raycast.cl across work-items,
// so the lanes are written out by hand. Each lane keeps its own sample index: a lane in an empty
// brick leaps while the others shade, a finished lane (past its box, or opaque) idles until all
// eight are done. Loads are gathered lane by lane.
// Buffers only (images: raycast.cl), volumes of fewer than 2^31 voxels and light values. Options:
// KL_CUE_GI, KL_CUE_L, KL_CUE_O, KL_ORTHO, KL_SKIP_EMPTY and the stored formats KL_LIGHT_HALF /
// KL_LIGHT_BYTE, KL_SHAPE_HALF / KL_SHAPE_BYTE as raycast.cl (storage.clh's decode, per corner).
// The ray cast is written for eight lanes (float8) throughout.
#undef KL_LANES
#define KL_LANES 8
#include "lanes.clh"
#include "shared_types.clh"

// The stored light and g volumes (storage.clh): the same blend with each corner decoded.
#define KL_DEFINE_BLEND(NAME, GRID, LOAD)                                                          \
    inline lanef NAME(GRID grid, const kl_corners8* k, int channels, int c, float scale,           \
                      float offset) {                                                              \
        const lanei a0 = k->x0 * channels + c, a1 = k->x1 * channels + c;                          \
        lanef v[8];                                                                                \
        const lanei idx[8] = {k->r00 * channels + a0, k->r00 * channels + a1,                      \
                              k->r10 * channels + a0, k->r10 * channels + a1,                      \
                              k->r01 * channels + a0, k->r01 * channels + a1,                      \
                              k->r11 * channels + a0, k->r11 * channels + a1};                     \
        for (int q = 0; q < 8; ++q) {                                                              \
            const lanei i = idx[q];                                                                \
            v[q] = (lanef)(LOAD(i.s0), LOAD(i.s1), LOAD(i.s2), LOAD(i.s3), LOAD(i.s4), LOAD(i.s5), \
                           LOAD(i.s6), LOAD(i.s7));                                                \
        }                                                                                          \
        const lanef c00 = mix(v[0], v[1], k->wx), c10 = mix(v[2], v[3], k->wx);                    \
        const lanef c01 = mix(v[4], v[5], k->wx), c11 = mix(v[6], v[7], k->wx);                    \
        return mix(mix(c00, c10, k->wy), mix(c01, c11, k->wy), k->wz);                             \
    }

#if defined(KL_LIGHT_HALF)
#define KL_LIGHT_GRID __global const half*
#define KL_LOAD_LIGHT(i) vload_half((i), grid)
#elif defined(KL_LIGHT_BYTE)
#define KL_LIGHT_GRID __global const uchar*
#define KL_LOAD_LIGHT(i) ((float)grid[(i)] * scale) // code * light per code step
#else
#define KL_LIGHT_GRID __global const float*
#define KL_LOAD_LIGHT(i) grid[(i)]
#endif
KL_DEFINE_BLEND(kl_blend_light, KL_LIGHT_GRID, KL_LOAD_LIGHT)

#if defined(KL_SHAPE_HALF)
#define KL_SHAPE_GRID __global const half*
#define KL_LOAD_SHAPE(i) vload_half((i), grid)
#elif defined(KL_SHAPE_BYTE)
#define KL_SHAPE_GRID __global const uchar*
#define KL_LOAD_SHAPE(i) fma((float)grid[(i)], scale, offset) // g of code 0 + code * step
#else
#define KL_SHAPE_GRID __global const float*
#define KL_LOAD_SHAPE(i) grid[(i)]
#endif
KL_DEFINE_BLEND(kl_blend_shape, KL_SHAPE_GRID, KL_LOAD_SHAPE)

#ifdef KL_CUE_L
// The gradient's differences f(u + e_i) - f(u - e_i) (raycast.cl's kl_gradient). For a lane at
// least a voxel inside the border the six samples are the centre sample's corner block `at`
// shifted by one voxel, with its weights (32 distinct voxels); elsewhere the generic rule. The
// choice is per lane, by the lane's own position (never by its neighbours), so a sample's value
// does not depend on where the other rays are: skipping stays bit-exact.
inline void kl_gradient_lanes(__global const float* v, int3 n, const kl_corners8* at, lanef ux,
                              lanef uy, lanef uz, lanei shade, lanef* gx, lanef* gy, lanef* gz) {
    const lanef x = ux - 0.5f, y = uy - 0.5f, z = uz - 0.5f;
    const lanei interior = x >= 1.0f && y >= 1.0f && z >= 1.0f && x < (float)(n.x - 2) &&
                           y < (float)(n.y - 2) && z < (float)(n.z - 2);
    const int sy = n.x, sz = n.x * n.y;
    // Lanes that are not interior read around a safe interior voxel; their result is replaced.
    const lanei base = select((lanei)(sz + sy + 1), at->r00 + at->x0, interior);
    const lanef wx = at->wx, wy = at->wy, wz = at->wz;
#define V(dx, dy, dz) kl_gather(v, base + ((dx) + (dy)*sy + (dz)*sz))
#define TRI(ax, ay, az)                                                                            \
    mix(mix(mix(V(ax, ay, az), V(ax + 1, ay, az), wx),                                             \
            mix(V(ax, ay + 1, az), V(ax + 1, ay + 1, az), wx), wy),                                \
        mix(mix(V(ax, ay, az + 1), V(ax + 1, ay, az + 1), wx),                                     \
            mix(V(ax, ay + 1, az + 1), V(ax + 1, ay + 1, az + 1), wx), wy),                        \
        wz)
    *gx = TRI(1, 0, 0) - TRI(-1, 0, 0);
    *gy = TRI(0, 1, 0) - TRI(0, -1, 0);
    *gz = TRI(0, 0, 1) - TRI(0, 0, -1);
#undef TRI
#undef V
    const lanei border = shade && !interior;
    if (any(border)) {
        *gx = select(*gx,
                     kl_trilinear(v, n, ux + 1.0f, uy, uz) - kl_trilinear(v, n, ux - 1.0f, uy, uz),
                     border);
        *gy = select(*gy,
                     kl_trilinear(v, n, ux, uy + 1.0f, uz) - kl_trilinear(v, n, ux, uy - 1.0f, uz),
                     border);
        *gz = select(*gz,
                     kl_trilinear(v, n, ux, uy, uz + 1.0f) - kl_trilinear(v, n, ux, uy, uz - 1.0f),
                     border);
    }
}
#endif

inline lanef kl_len(lanef x, lanef y, lanef z) {
    return sqrt(x * x + y * y + z * z);
}

__kernel void raycast_lanes(__global const float* volume, KL_SHAPE_GRID shape, KL_LIGHT_GRID light,
                            __global const float* transfer, __global const uchar* occupancy,
                            __global float4* image, RaycastParams p) {
    const int px0 = get_global_id(0) * 8, py = get_global_id(1);
    if (px0 >= p.image.x || py >= p.image.y)
        return;
    const lanei lane = (lanei)(0, 1, 2, 3, 4, 5, 6, 7);
    const lanei valid = px0 + lane < p.image.x;
    const lanef sx =
        (2.0f * (convert_float8(px0 + lane) + 0.5f) / (float)p.image.x - 1.0f) * p.screen.x;
    const float sy = (1.0f - 2.0f * ((float)py + 0.5f) / (float)p.image.y) * p.screen.y;
#ifdef KL_ORTHO
    const lanef ox = p.eye.x + p.screen.z * (sx * p.right.x + sy * p.up.x);
    const lanef oy = p.eye.y + p.screen.z * (sx * p.right.y + sy * p.up.y);
    const lanef oz = p.eye.z + p.screen.z * (sx * p.right.z + sy * p.up.z);
    const lanef dx = (lanef)(p.forward.x), dy = (lanef)(p.forward.y), dz = (lanef)(p.forward.z);
#else
    const lanef ox = (lanef)(p.eye.x), oy = (lanef)(p.eye.y), oz = (lanef)(p.eye.z);
    const lanef rx = p.forward.x + sx * p.right.x + sy * p.up.x;
    const lanef ry = p.forward.y + sx * p.right.y + sy * p.up.y;
    const lanef rz = p.forward.z + sx * p.right.z + sy * p.up.z;
    const lanef rl = kl_len(rx, ry, rz);
    const lanef dx = rx / rl, dy = ry / rl, dz = rz / rl;
#endif
    // Slab intersection with [-h, h].
    const lanef ix = 1.0f / dx, iy = 1.0f / dy, iz = 1.0f / dz;
    const float3 h = p.halfExtent.xyz;
    const lanef tax = (-h.x - ox) * ix, tbx = (h.x - ox) * ix;
    const lanef tay = (-h.y - oy) * iy, tby = (h.y - oy) * iy;
    const lanef taz = (-h.z - oz) * iz, tbz = (h.z - oz) * iz;
    const lanef t0 =
        fmax(fmax(fmax(fmin(tax, tbx), fmin(tay, tby)), fmin(taz, tbz)), (lanef)(0.0f));
    const lanef t1 = fmin(fmin(fmax(tax, tbx), fmax(tay, tby)), fmax(taz, tbz));

    lanef accR = 0.0f, accG = 0.0f, accB = 0.0f, trans = 1.0f;
    const int3 n = p.dims.xyz;
#ifdef KL_CUE_GI
    const float g = p.shading.y;
    const lanef cosTheta = -(p.keyDir.x * dx + p.keyDir.y * dy + p.keyDir.z * dz);
    const lanef base = 1.0f + g * g - 2.0f * g * cosTheta;
    const lanef phase = (1.0f - g * g) / (base * sqrt(base));
#endif
    const float step = p.march.x;
    lanei i = 0;
    lanef tEnd = t1;
#ifdef KL_SKIP_EMPTY
    {
        const lanef vax = (p.visibleLo.x - ox) * ix, vbx = (p.visibleHi.x - ox) * ix;
        const lanef vay = (p.visibleLo.y - oy) * iy, vby = (p.visibleHi.y - oy) * iy;
        const lanef vaz = (p.visibleLo.z - oz) * iz, vbz = (p.visibleHi.z - oz) * iz;
        const lanef vt0 = fmax(fmax(fmin(vax, vbx), fmin(vay, vby)), fmin(vaz, vbz));
        tEnd = fmin(t1, fmin(fmin(fmax(vax, vbx), fmax(vay, vby)), fmax(vaz, vbz)));
        if (p.visibleLo.w == 0.0f)
            tEnd = t0;
        i = max((lanei)(0), convert_int8_sat(ceil((vt0 - t0) / step - 0.5f)));
    }
    const float3 brick = (float)p.bricks.w * p.spacing.xyz;
#endif
    lanei active = valid;
    for (;;) {
        const lanef t = t0 + (convert_float8(i) + 0.5f) * step;
        active = active & (t < tEnd);
        if (!any(active))
            break;
        const lanef posx = ox + t * dx, posy = oy + t * dy, posz = oz + t * dz;
        const lanef ux = (posx + h.x) * p.invSpacing.x;
        const lanef uy = (posy + h.y) * p.invSpacing.y;
        const lanef uz = (posz + h.z) * p.invSpacing.z;
        lanei work = active;
#ifdef KL_SKIP_EMPTY
        {
            const float inv = 1.0f / (float)p.bricks.w;
            const lanei bx = clamp(convert_int8(ux * inv), 0, p.bricks.x - 1);
            const lanei by = clamp(convert_int8(uy * inv), 0, p.bricks.y - 1);
            const lanei bz = clamp(convert_int8(uz * inv), 0, p.bricks.z - 1);
            const lanei bi = (bz * p.bricks.y + by) * p.bricks.x + bx;
            const lanei occupied = (lanei)(occupancy[bi.s0], occupancy[bi.s1], occupancy[bi.s2],
                                           occupancy[bi.s3], occupancy[bi.s4], occupancy[bi.s5],
                                           occupancy[bi.s6], occupancy[bi.s7]) != 0;
            const lanei leap = active & !occupied;
            if (any(leap)) {
                // Leap to the first sample past this brick (raycast.cl's rule, per lane).
                const lanef lox = convert_float8(bx) * brick.x - h.x;
                const lanef loy = convert_float8(by) * brick.y - h.y;
                const lanef loz = convert_float8(bz) * brick.z - h.z;
                const lanef ex = fmax((lox - ox) * ix, (lox + brick.x - ox) * ix);
                const lanef ey = fmax((loy - oy) * iy, (loy + brick.y - oy) * iy);
                const lanef ez = fmax((loz - oz) * iz, (loz + brick.z - oz) * iz);
                const lanef tExit = fmin(fmin(ex, ey), ez);
                const lanei to = convert_int8_sat(ceil((tExit - t0) / step - 0.5f)) - 1;
                i = select(i, max(i, to), leap);
            }
            work = active & occupied;
        }
#endif
        if (any(work)) {
            const kl_corners8 at = kl_corners_lanes(n, ux, uy, uz); // the data's and g's
            const lanef f = kl_blend(volume, &at, 1, 0);
            const int size = p.dims.w;
            const lanef x = clamp(f, 0.0f, 1.0f) * (float)(size - 1);
            const lanei i0 = min(convert_int8(x), size - 2);
            const lanef w = x - convert_float8(i0);
            const lanei k = i0 * 4;
            const lanef alphaTf = mix(kl_gather(transfer, k + 3), kl_gather(transfer, k + 7), w);
            const lanei shade = work & (alphaTf > 0.0f); // transparent: adds nothing
            if (any(shade)) {
                const lanef logT =
                    p.march.y * fmax(log1p(-clamp(alphaTf, 0.0f, 1.0f)), -16.118095651f);
                const lanef alpha = -expm1(logT);
                lanef cr = mix(kl_gather(transfer, k), kl_gather(transfer, k + 4), w);
                lanef cg = mix(kl_gather(transfer, k + 1), kl_gather(transfer, k + 5), w);
                lanef cb = mix(kl_gather(transfer, k + 2), kl_gather(transfer, k + 6), w);
#ifdef KL_CUE_GI
                {
                    const int3 m = p.lightDims.xyz;
                    const lanef lx = ux * p.lightCellScale.x, ly = uy * p.lightCellScale.y,
                                lz = uz * p.lightCellScale.z;
                    const kl_corners8 lk = kl_corners_lanes(m, lx, ly, lz);
                    cr *= phase * kl_blend_light(light, &lk, 4, 0, p.lightDecode.x, 0.0f);
                    cg *= phase * kl_blend_light(light, &lk, 4, 1, p.lightDecode.y, 0.0f);
                    cb *= phase * kl_blend_light(light, &lk, 4, 2, p.lightDecode.z, 0.0f);
                }
#endif
#ifdef KL_CUE_L
                {
                    // M17: central differences of the trilinear sample, times 1 / (2 s).
                    lanef gx, gy, gz;
                    kl_gradient_lanes(volume, n, &at, ux, uy, uz, shade, &gx, &gy, &gz);
                    gx *= 0.5f * p.invSpacing.x;
                    gy *= 0.5f * p.invSpacing.y;
                    gz *= 0.5f * p.invSpacing.z;
                    const lanef len = kl_len(gx, gy, gz);
                    const lanei defined = len >= p.march.w;
                    const lanef safe = select((lanef)(1.0f), len, defined);
                    const lanef nx = -gx / safe, ny = -gy / safe, nz = -gz / safe;
                    lanef lx = p.fillPos.x - posx, ly = p.fillPos.y - posy, lz = p.fillPos.z - posz;
                    const lanef ll = kl_len(lx, ly, lz);
                    lx /= ll;
                    ly /= ll;
                    lz /= ll;
                    lanef hx = lx - dx, hy = ly - dy, hz = lz - dz;
                    const lanef hl = kl_len(hx, hy, hz);
                    hx /= hl;
                    hy /= hl;
                    hz /= hl;
                    const lanef nh = nx * hx + ny * hy + nz * hz;
                    const float shininess = p.fill.w;
                    // raycast.cl's rule: nh^n as exp2(n log2 nh) for nh > 0, else 0 (1 if n = 0).
                    const lanef specular =
                        select((lanef)(shininess > 0.0f ? 0.0f : 1.0f),
                               exp2(shininess * log2(fmax(nh, FLT_MIN))), nh > 0.0f);
                    const lanef lit = p.fill.x + p.fill.y * fabs(nx * lx + ny * ly + nz * lz) +
                                      p.fill.z * specular;
                    const lanef fill = select((lanef)(p.fill.x + p.fill.y), lit, defined);
                    cr *= fill;
                    cg *= fill;
                    cb *= fill;
                }
#endif
#ifdef KL_CUE_O
                {
                    const lanef s =
                        clamp(kl_blend_shape(shape, &at, 1, 0, p.shapeDecode.y, p.shapeDecode.x) +
                                  p.shading.x,
                              0.0f, 1.0f);
                    cr *= s;
                    cg *= s;
                    cb *= s;
                }
#endif
                const lanef weight = select((lanef)(0.0f), trans * alpha, shade);
                accR += weight * cr;
                accG += weight * cg;
                accB += weight * cb;
                trans = select(trans, trans * (1.0f - alpha), shade);
                active = active & !(shade & (trans < p.march.z)); // early termination
            }
        }
        i = select(i, i + 1, active);
    }
    for (int j = 0; j < 8 && px0 + j < p.image.x; ++j) {
        const float T = kl_lane(trans, j);
        image[(size_t)py * (size_t)p.image.x + (size_t)(px0 + j)] =
            (float4)(kl_lane(accR, j) + T * p.background.x, kl_lane(accG, j) + T * p.background.y,
                     kl_lane(accB, j) + T * p.background.z, 1.0f);
    }
}
