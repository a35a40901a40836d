// Front-to-back ray casting (M17-M23, docs/model.md "Camera" and "Ray march"), one source for
// every device: each work-item casts KL_LANES rays, pixels px0 .. px0 + KL_LANES - 1 of one row, in
// the lanes of one vector (lanes.clh; 1 on GPUs, 8 on CPU devices, where PoCL runs a work-item's
// code scalar and the lanes are the vectorization). Each lane keeps its own sample index: a lane
// in an empty brick leaps while the others shade, a finished lane (past its box, or opaque) idles
// until all are done.
//   volume: data f (n, x fastest); shape: g volume (n); light: light volume (m, rgba, rgb = L;
//   on buffers in the layout p.lightStride, cells between neighbours along x, y, z);
//   transfer: table of p.dims.w rgba entries (4 floats each); image: width * height float4, row 0
//   at the top.
// Options (each cue is compiled out when its mode does not use it, never multiplied by 1):
//   KL_CUE_GI (light volume), KL_CUE_L (fill light, needs the gradient), KL_CUE_O (shape factor),
//   KL_ORTHO (orthographic camera), KL_USE_IMAGES (sample images instead of buffers; KL_LANES 1),
//   KL_SKIP_EMPTY (leap over bricks the occupancy grid marks empty; same samples, same image),
//   KL_LIGHT_HALF / KL_LIGHT_BYTE, KL_SHAPE_HALF / KL_SHAPE_BYTE (stored formats, storage.clh;
//   decoded with p.lightDecode and p.shapeDecode, per corner), KL_PREINTEGRATED (M24 as
//   extended in docs/model.md: each sample composites the segment from the previous sample, read
//   from `segments`, a table of p.segments.x^2 entries of 5 floats over (f_b, f_e), row f_b
//   (host/preintegration.h), and samples the cues at the segment's opacity centroid; unread
//   without it). KL_SPLIT with it: split segments (docs/model.md "Split segments"), each two
//   halves through the data at its midpoint, read from the table of half the step; a ray's first
//   segment is half 2 alone, from the box entry, and its last sample takes on the tail to the box
//   exit.
//   KL_PART (host/distributed.*): a rank's part of a distributed render: the box is the whole
//   volume's (p.halfExtent), the grids are the rank's slab plus ghost layers starting at global
//   voxel z = p.part.z, only samples with global u_z in [p.part.x, p.part.y) count (pre-
//   integrated: segments whose centroid has; p.part.w: the global slice count), and the pixel
//   is premultiplied (rgb, 1 - T) for IceT's blend (the host sets background 0, no termination).
//   KL_DATA_UINT8 / KL_DATA_UINT16 / KL_DATA_INT16: the data in its file's type (data.clh).
// With KL_LANES 1 the grids are sampled through sampling.clh and storage.clh (size_t indices, any
// volume size); with more lanes the loads are gathered lane by lane with 32-bit indices (volumes
// of fewer than 2^31 voxels and light values).
#include "data.clh"
#include "lanes.clh"
#include "sampling.clh"
#include "shared_types.clh"
#include "transfer.clh"

// The pixel's alpha: premultiplied coverage 1 - T for a distributed part (IceT blends them),
// else 1.
#ifdef KL_PART
#define kl_alpha(T) (1.0f - (T))
#else
#define kl_alpha(T) 1.0f
#endif

#if defined(KL_USE_IMAGES) && KL_LANES != 1
#error "image sampling is one ray per work-item (KL_LANES 1)"
#endif

#if KL_LANES == 1
#include "storage.clh"

// The grids at one point: sampling.clh's and storage.clh's rules.
typedef float3 kl_point;
KL_INLINE kl_point kl_point_at(int3 n, lanef ux, lanef uy, lanef uz) {
    return (float3)(ux, uy, uz);
}
KL_INLINE lanef kl_ray_data(KL_DATA_GRID volume, int3 n, const kl_point* at) {
    return kl_sample_data(volume, n, *at);
}
KL_INLINE lanef kl_ray_shape(KL_SHAPE_GRID shape, int3 n, const kl_point* at, float4 decode) {
    return kl_sample_shape(shape, n, *at, decode.xy);
}
KL_INLINE void kl_ray_light(KL_LIGHT_GRID light, int3 m, int3 stride, lanef lx, lanef ly,
                            lanef lz, float4 decode, lanef* r, lanef* g, lanef* b) {
    const float3 v = kl_sample_light(light, m, stride, (float3)(lx, ly, lz), decode);
    *r = v.x;
    *g = v.y;
    *b = v.z;
}

#ifdef KL_CUE_L
// The gradient's differences f(u + e_i) - f(u - e_i) (M17).
KL_INLINE void kl_ray_gradient(KL_DATA_GRID volume, int3 n, const kl_point* at,
                               const lanef* centre, lanef ux, lanef uy, lanef uz, lanei shade,
                               lanef* gx, lanef* gy, lanef* gz) {
    const float3 u = *at;
#ifndef KL_USE_IMAGES
    // Away from the border the six taps share the centre sample's fractional weights, so they
    // need only the 2x2x2 centre block plus one layer of 4 voxels on each side of each axis (32
    // loads instead of 48). The arithmetic is the generic rule's, in the same order.
    const float3 x = u - 0.5f;
    if (all(x >= (float3)(1.0f)) && all(x < convert_float3(n - 2))) {
        const int3 i = convert_int3(floor(x));
        const float3 w = x - convert_float3(i);
        const size_t sy = (size_t)n.x, sz = (size_t)n.x * (size_t)n.y;
        KL_DATA_BUFFER o = volume + (size_t)i.z * sz + (size_t)i.y * sy + (size_t)i.x;
#define V(dx, dy, dz) kl_data(o, (dz) * (ptrdiff_t)sz + (dy) * (ptrdiff_t)sy + (dx))
#define TRI(ax, ay, az)                                                                            \
    mix(mix(mix(V(ax, ay, az), V(ax + 1, ay, az), w.x),                                            \
            mix(V(ax, ay + 1, az), V(ax + 1, ay + 1, az), w.x), w.y),                              \
        mix(mix(V(ax, ay, az + 1), V(ax + 1, ay, az + 1), w.x),                                    \
            mix(V(ax, ay + 1, az + 1), V(ax + 1, ay + 1, az + 1), w.x), w.y),                      \
        w.z)
        *gx = TRI(1, 0, 0) - TRI(-1, 0, 0);
        *gy = TRI(0, 1, 0) - TRI(0, -1, 0);
        *gz = TRI(0, 0, 1) - TRI(0, 0, -1);
#undef TRI
#undef V
        return;
    }
#endif
    *gx = kl_sample_data(volume, n, u + (float3)(1.0f, 0, 0)) -
          kl_sample_data(volume, n, u - (float3)(1.0f, 0, 0));
    *gy = kl_sample_data(volume, n, u + (float3)(0, 1.0f, 0)) -
          kl_sample_data(volume, n, u - (float3)(0, 1.0f, 0));
    *gz = kl_sample_data(volume, n, u + (float3)(0, 0, 1.0f)) -
          kl_sample_data(volume, n, u - (float3)(0, 0, 1.0f));
}
#endif

// occupancy[i].
KL_INLINE lanei kl_gather_occupancy(__global const uchar* occupancy, lanei i) {
    return occupancy[i];
}

#else // KL_LANES > 1: corner blocks gathered lane by lane

// dst = LOAD(i) for every lane of the index vector i.
#if KL_LANES == 8
#define KL_GATHER_INTO(dst, LOAD, i)                                                               \
    dst = (lanef)(LOAD((i).s0), LOAD((i).s1), LOAD((i).s2), LOAD((i).s3), LOAD((i).s4),            \
                  LOAD((i).s5), LOAD((i).s6), LOAD((i).s7))
#else
#define KL_GATHER_INTO(dst, LOAD, i)                                                               \
    {                                                                                              \
        union {                                                                                    \
            lanex v;                                                                               \
            kl_index_t s[KL_LANES];                                                                \
        } ii_;                                                                                     \
        union {                                                                                    \
            lanef v;                                                                               \
            float s[KL_LANES];                                                                     \
        } oo_;                                                                                     \
        ii_.v = (i);                                                                               \
        for (int j_ = 0; j_ < KL_LANES; ++j_)                                                      \
            oo_.s[j_] = LOAD(ii_.s[j_]);                                                           \
        dst = oo_.v;                                                                               \
    }
#endif

// The stored light and g volumes (storage.clh): the same blend with each corner decoded.
#define KL_DEFINE_BLEND(NAME, GRID, LOAD)                                                          \
    inline lanef NAME(GRID grid, const kl_corners8* k, int channels, int c, float scale,           \
                      float offset) {                                                              \
        const lanex a0 = k->x0 * channels + c, a1 = k->x1 * channels + c;                          \
        lanef v[8];                                                                                \
        const lanex idx[8] = {k->r00 * channels + a0, k->r00 * channels + a1,                      \
                              k->r10 * channels + a0, k->r10 * channels + a1,                      \
                              k->r01 * channels + a0, k->r01 * channels + a1,                      \
                              k->r11 * channels + a0, k->r11 * channels + a1};                     \
        for (int q = 0; q < 8; ++q) {                                                              \
            const lanex i = idx[q];                                                                \
            KL_GATHER_INTO(v[q], LOAD, i);                                                         \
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

// The grids at KL_LANES points: the data's and g's corner block, shared by their samples.
typedef kl_corners8 kl_point;
KL_INLINE kl_point kl_point_at(int3 n, lanef ux, lanef uy, lanef uz) {
    return kl_corners_lanes(n, ux, uy, uz);
}
KL_INLINE lanef kl_ray_data(KL_DATA_GRID volume, int3 n, const kl_point* at) {
    return kl_blend_data(volume, at);
}
KL_INLINE lanef kl_ray_shape(KL_SHAPE_GRID shape, int3 n, const kl_point* at, float4 decode) {
    return kl_blend_shape(shape, at, 1, 0, decode.y, decode.x);
}
// The light volume's corners at the lanes' points: kl_corners_lanes' rule, addressed in the
// light's layout (cell strides s along x, y, z; p.lightStride): x0 and x1 are the corners' x
// offsets in cells, the rows their y and z offsets.
KL_INLINE kl_corners8 kl_light_corners(int3 m, int3 s, lanef lx, lanef ly, lanef lz) {
    kl_corners8 k;
    const lanef x = clamp(lx - 0.5f, 0.0f, (float)(m.x - 1));
    const lanef y = clamp(ly - 0.5f, 0.0f, (float)(m.y - 1));
    const lanef z = clamp(lz - 0.5f, 0.0f, (float)(m.z - 1));
    const lanei x0 = min(kl_convert_lanei(floor(x)), max(m.x - 2, 0));
    const lanei y0 = min(kl_convert_lanei(floor(y)), max(m.y - 2, 0));
    const lanei z0 = min(kl_convert_lanei(floor(z)), max(m.z - 2, 0));
    const lanei x1 = min(x0 + 1, m.x - 1);
    const lanei y1 = min(y0 + 1, m.y - 1), z1 = min(z0 + 1, m.z - 1);
    k.wx = x - kl_convert_lanef(x0);
    k.wy = y - kl_convert_lanef(y0);
    k.wz = z - kl_convert_lanef(z0);
    k.x0 = kl_convert_lanex(x0) * s.x;
    k.x1 = kl_convert_lanex(x1) * s.x;
    k.r00 = kl_convert_lanex(z0) * s.z + kl_convert_lanex(y0) * s.y;
    k.r10 = kl_convert_lanex(z0) * s.z + kl_convert_lanex(y1) * s.y;
    k.r01 = kl_convert_lanex(z1) * s.z + kl_convert_lanex(y0) * s.y;
    k.r11 = kl_convert_lanex(z1) * s.z + kl_convert_lanex(y1) * s.y;
    return k;
}
KL_INLINE void kl_ray_light(KL_LIGHT_GRID light, int3 m, int3 stride, lanef lx, lanef ly,
                            lanef lz, float4 decode, lanef* r, lanef* g, lanef* b) {
    const kl_corners8 lk = kl_light_corners(m, stride, lx, ly, lz);
    *r = kl_blend_light(light, &lk, 4, 0, decode.x, 0.0f);
    *g = kl_blend_light(light, &lk, 4, 1, decode.y, 0.0f);
    *b = kl_blend_light(light, &lk, 4, 2, decode.z, 0.0f);
}

#if defined(KL_CUE_L) && !defined(KL_PREINTEGRATED)
// The data's sample keeps its 8 corner values for the gradient, whose centre block they are
// (the cues sit at the sample; with KL_PREINTEGRATED they sit elsewhere).
#define KL_KEEP_CENTRE 1
// kl_blend_data, keeping the corners: c[dx + 2 dy + 4 dz] is f at corner (x_dx, y_dy, z_dz).
KL_INLINE lanef kl_blend_data_keep(KL_DATA_BUFFER grid, const kl_corners8* k, lanef* c) {
    c[0] = kl_gather_data_x(grid, k->r00 + k->x0);
    c[1] = kl_gather_data_x(grid, k->r00 + k->x1);
    c[2] = kl_gather_data_x(grid, k->r10 + k->x0);
    c[3] = kl_gather_data_x(grid, k->r10 + k->x1);
    c[4] = kl_gather_data_x(grid, k->r01 + k->x0);
    c[5] = kl_gather_data_x(grid, k->r01 + k->x1);
    c[6] = kl_gather_data_x(grid, k->r11 + k->x0);
    c[7] = kl_gather_data_x(grid, k->r11 + k->x1);
    const lanef c00 = mix(c[0], c[1], k->wx), c10 = mix(c[2], c[3], k->wx);
    const lanef c01 = mix(c[4], c[5], k->wx), c11 = mix(c[6], c[7], k->wx);
    return mix(mix(c00, c10, k->wy), mix(c01, c11, k->wy), k->wz);
}
#endif

#ifdef KL_CUE_L
// The gradient's differences f(u + e_i) - f(u - e_i) (M17). For a lane at least a voxel inside
// the border the six samples are the centre sample's corner block `at` shifted by one voxel, with
// its weights (32 distinct voxels); elsewhere the generic rule. The choice is per lane, by the
// lane's own position (never by its neighbours), so a sample's value does not depend on where the
// other rays are: skipping stays bit-exact.
inline void kl_ray_gradient(KL_DATA_GRID v, int3 n, const kl_point* at, const lanef* centre,
                            lanef ux, lanef uy, lanef uz, lanei shade, lanef* gx, lanef* gy,
                            lanef* gz) {
    const lanef x = ux - 0.5f, y = uy - 0.5f, z = uz - 0.5f;
    const lanei interior = x >= 1.0f && y >= 1.0f && z >= 1.0f && x < (float)(n.x - 2) &&
                           y < (float)(n.y - 2) && z < (float)(n.z - 2);
    const int sy = n.x, sz = n.x * n.y;
    // Lanes that are not interior read around a safe interior voxel; their result is replaced.
    const lanex base =
        select((lanex)(sz + sy + 1), at->r00 + at->x0, kl_convert_lanex(interior));
    const lanef wx = at->wx, wy = at->wy, wz = at->wz;
#ifdef KL_KEEP_CENTRE
    // The centre block, dx, dy, dz in {0, 1}, is the data sample's own corners (interior lanes:
    // base = r00 + x0, x1 = x0 + 1, rows sy and sz apart).
#define V(dx, dy, dz)                                                                              \
    ((dx) >= 0 && (dx) <= 1 && (dy) >= 0 && (dy) <= 1 && (dz) >= 0 && (dz) <= 1                   \
         ? centre[(dx) + 2 * (dy) + 4 * (dz)]                                                      \
         : kl_gather_data_x(v, base + ((dx) + (dy)*sy + (dz)*sz)))
#else
#define V(dx, dy, dz) kl_gather_data_x(v, base + ((dx) + (dy)*sy + (dz)*sz))
#endif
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
                     kl_trilinear_data(v, n, ux + 1.0f, uy, uz) -
                         kl_trilinear_data(v, n, ux - 1.0f, uy, uz),
                     border);
        *gy = select(*gy,
                     kl_trilinear_data(v, n, ux, uy + 1.0f, uz) -
                         kl_trilinear_data(v, n, ux, uy - 1.0f, uz),
                     border);
        *gz = select(*gz,
                     kl_trilinear_data(v, n, ux, uy, uz + 1.0f) -
                         kl_trilinear_data(v, n, ux, uy, uz - 1.0f),
                     border);
    }
}
#endif

// occupancy[i] for every lane.
KL_INLINE lanei kl_gather_occupancy(__global const uchar* occupancy, lanei i) {
#if KL_LANES == 8
    return (lanei)(occupancy[i.s0], occupancy[i.s1], occupancy[i.s2], occupancy[i.s3],
                   occupancy[i.s4], occupancy[i.s5], occupancy[i.s6], occupancy[i.s7]);
#else
    union {
        lanei v;
        int s[KL_LANES];
    } idx, out;
    idx.v = i;
    for (int j = 0; j < KL_LANES; ++j)
        out.s[j] = occupancy[idx.s[j]];
    return out.v;
#endif
}
#endif

inline lanef kl_len(lanef x, lanef y, lanef z) {
    return sqrt(x * x + y * y + z * z);
}

#ifdef KL_PREINTEGRATED
// Channels 0..2 (alpha c_seg) of the segment table's entries at e, per lane: with 8 lanes one
// 16-byte load per lane, transposed, instead of three scalar loads per lane (the same floats).
KL_INLINE void kl_gather_rgb(__global const float* a, lanei e, lanef* r, lanef* g, lanef* b) {
#if KL_LANES == 8
    const float4 q0 = vload4(0, a + e.s0), q1 = vload4(0, a + e.s1);
    const float4 q2 = vload4(0, a + e.s2), q3 = vload4(0, a + e.s3);
    const float4 q4 = vload4(0, a + e.s4), q5 = vload4(0, a + e.s5);
    const float4 q6 = vload4(0, a + e.s6), q7 = vload4(0, a + e.s7);
    *r = (lanef)(q0.x, q1.x, q2.x, q3.x, q4.x, q5.x, q6.x, q7.x);
    *g = (lanef)(q0.y, q1.y, q2.y, q3.y, q4.y, q5.y, q6.y, q7.y);
    *b = (lanef)(q0.z, q1.z, q2.z, q3.z, q4.z, q5.z, q6.z, q7.z);
#else
    *r = kl_gather(a, e);
    *g = kl_gather(a, e + 1);
    *b = kl_gather(a, e + 2);
#endif
}
// alpha c_seg bilinear over the entries at r0, r0 + 5 (row f_b) and r1, r1 + 5 (the next row),
// the blend of KL_ENTRY below.
KL_INLINE void kl_segment_rgb(__global const float* a, lanei r0, lanei r1, lanef wr, lanef wc,
                              lanef* r, lanef* g, lanef* b) {
    lanef r00, g00, b00, r01, g01, b01, r10, g10, b10, r11, g11, b11;
    kl_gather_rgb(a, r0, &r00, &g00, &b00);
    kl_gather_rgb(a, r0 + 5, &r01, &g01, &b01);
    kl_gather_rgb(a, r1, &r10, &g10, &b10);
    kl_gather_rgb(a, r1 + 5, &r11, &g11, &b11);
    *r = mix(mix(r00, r01, wc), mix(r10, r11, wc), wr);
    *g = mix(mix(g00, g01, wc), mix(g10, g11, wc), wr);
    *b = mix(mix(b00, b01, wc), mix(b10, b11, wc), wr);
}
#endif

#ifdef KL_SKIP_EMPTY
// The brick holding grid coordinates u (clamped to the grid of bricks), its index and, where
// wanted, its coordinates.
KL_INLINE lanei kl_brick_at(const RaycastParams* p, lanef ux, lanef uy, lanef uz, lanei* bx,
                            lanei* by, lanei* bz) {
    const float inv = 1.0f / (float)p->bricks.w;
    *bx = clamp(kl_convert_lanei(ux * inv), 0, p->bricks.x - 1);
    *by = clamp(kl_convert_lanei(uy * inv), 0, p->bricks.y - 1);
    *bz = clamp(kl_convert_lanei(uz * inv), 0, p->bricks.z - 1);
    return (*bz * p->bricks.y + *by) * p->bricks.x + *bx;
}
#endif

#ifdef KL_PREINTEGRATED
// The opacity centroid of a constant segment of optical depth tau, as a fraction of it:
// 1 / tau - e^-tau / (1 - e^-tau), a series below 1e-2 (host/preintegration.h constantCentroid).
KL_INLINE lanef kl_constant_centroid(lanef tau) {
    return select(1.0f / tau + 1.0f / expm1(-tau) + 1.0f,
                  0.5f - tau / 12.0f + tau * tau * tau / 720.0f, tau < 1e-2f);
}
#endif

#if defined(KL_PREINTEGRATED)
// The grids' point at sample i of the ray o + t d, in the march's own arithmetic (the same floats
// as the loop's ux, uy, uz there, KL_PART's offset included): g at a sample that was not shaded
// is read only when the next segment needs it, and after a leap the segment into sample i has no
// carried f_b (nor g_b), so they are read again at sample i - 1.
KL_INLINE kl_point kl_sample_point(int3 n, const RaycastParams* p, lanef ox, lanef oy, lanef oz,
                                   lanef dx, lanef dy, lanef dz, lanef t0, lanei i, float step) {
    const float3 h = p->halfExtent.xyz;
    const lanef t = t0 + (kl_convert_lanef(i) + 0.5f) * step;
    const lanef posx = ox + t * dx, posy = oy + t * dy, posz = oz + t * dz;
#ifdef KL_PART
    const lanef uz = (posz + h.z) * p->invSpacing.z - (float)p->part.z;
#else
    const lanef uz = (posz + h.z) * p->invSpacing.z;
#endif
    return kl_point_at(n, (posx + h.x) * p->invSpacing.x, (posy + h.y) * p->invSpacing.y, uz);
}
#endif

__kernel void raycast(KL_DATA_GRID volume, KL_SHAPE_GRID shape, KL_LIGHT_GRID light,
                      __global const float* transfer, __global const uchar* occupancy,
                      __global float4* image, RaycastParams p, __global const float* segments) {
    const int px0 = get_global_id(0) * KL_LANES, py = get_global_id(1);
    if (px0 >= p.image.x || py >= p.image.y)
        return;
    const lanei lane = KL_IOTA;
    const lanei valid = px0 + lane < p.image.x;
    const lanef sx =
        (2.0f * (kl_convert_lanef(px0 + lane) + 0.5f) / (float)p.image.x - 1.0f) * p.screen.x;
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
    // M19: Henyey-Greenstein, isotropic = 1; constant along a ray. b^1.5 as b sqrt(b)
    // (b >= (1 - |g|)^2 > 0): pow cost 3 % of a GI frame on PoCL.
    const float g = p.shading.y;
    const lanef cosTheta = -(p.keyDir.x * dx + p.keyDir.y * dy + p.keyDir.z * dz);
    const lanef base = 1.0f + g * g - 2.0f * g * cosTheta;
    const lanef phase = (1.0f - g * g) / (base * sqrt(base));
#endif
    const float step = p.march.x;
    // Samples sit at t0 + (i + 0.5) step whatever is skipped, so skipping never moves a sample.
    lanei i = 0;
    lanef tEnd = t1;
#ifdef KL_PREINTEGRATED
    // f at sample i - 1 where havePrev; the first sample of a ray (i = 0) is a constant segment.
    lanef fPrev = 0.0f;
    lanei havePrev = 0;
#if defined(KL_SPLIT) && defined(KL_CUE_O)
    // g at sample i - 1 where haveG: read where that sample shaded, else when a segment needs it.
    lanef gPrev = 0.0f;
    lanei haveG = 0;
#endif
#ifdef KL_SKIP_EMPTY
    // Sample i - 1 lies in an empty brick (or before the visible box): a segment between two
    // such samples is transparent (host/empty_space.h), one from a visible sample is not.
    lanei prevEmpty = KL_TRUE;
#endif
#endif
#ifdef KL_SKIP_EMPTY
    {
        // Start and stop at the tight box of the visible bricks.
        const lanef vax = (p.visibleLo.x - ox) * ix, vbx = (p.visibleHi.x - ox) * ix;
        const lanef vay = (p.visibleLo.y - oy) * iy, vby = (p.visibleHi.y - oy) * iy;
        const lanef vaz = (p.visibleLo.z - oz) * iz, vbz = (p.visibleHi.z - oz) * iz;
        const lanef vt0 = fmax(fmax(fmin(vax, vbx), fmin(vay, vby)), fmin(vaz, vbz));
        tEnd = fmin(t1, fmin(fmin(fmax(vax, vbx), fmax(vay, vby)), fmax(vaz, vbz)));
#ifdef KL_PREINTEGRATED
        tEnd = fmin(t1, tEnd + step); // the segment that leaves the last visible brick
#endif
        if (p.visibleLo.w == 0.0f) // nothing visible at all
            tEnd = t0;
        i = max((lanei)(0), kl_convert_lanei_sat(ceil((vt0 - t0) / step - 0.5f)));
    }
    const float3 brick = (float)p.bricks.w * p.spacing.xyz;
    __global const uchar* leapGrid = occupancy + (size_t)p.bricks.x * p.bricks.y * p.bricks.z;
#ifdef KL_PREINTEGRATED
    // A segment is leapt over only where it is transparent. A step within neighbouring bricks:
    // their f ranges overlap, so f_b to f_e (and, split, to and from f_m when the midpoint's
    // brick is empty too, checked below) is transparent whatever brick the segment cuts; a
    // longer step: its end's brick at least 1 + ceil(step / brick) from every visible one, so
    // all of it lies in empty bricks (empty_space_test.cpp).
    const float crossed = ceil(step / fmin(fmin(brick.x, brick.y), brick.z));
    const int minLeap = crossed <= 1.0f ? 1 : 1 + (int)crossed;
#ifdef KL_SPLIT
    // The last sample takes on the tail to the box exit, constant at f at the tail's middle
    // (below): a leap passes over it only where that middle lies in an empty brick, the tail
    // transparent too (empty_space_test.cpp, "a segment that cuts a visible brick's corner").
    // Never leaping over it would shade every ray's last sample: 40 % of a bonsai frame.
    const lanei lastSample = kl_convert_lanei_sat(ceil((t1 - t0) / step - 0.5f) - 1.0f);
    lanei keepLast;
    {
        const lanef tl = t0 + (kl_convert_lanef(lastSample) + 0.5f) * step;
        const lanef tt = tl + 0.5f * (t1 - tl); // the fold's t + 0.5 tail
#ifdef KL_PART
        const lanef wz = (oz + tt * dz + h.z) * p.invSpacing.z - (float)p.part.z;
#else
        const lanef wz = (oz + tt * dz + h.z) * p.invSpacing.z;
#endif
        lanei wx, wy, wb;
        const lanei wi = kl_brick_at(&p, (ox + tt * dx + h.x) * p.invSpacing.x,
                                     (oy + tt * dy + h.y) * p.invSpacing.y, wz, &wx, &wy, &wb);
        keepLast = kl_gather_occupancy(leapGrid, wi) == 0;
    }
#endif
#endif
#endif
#ifdef KL_PART
    { // only the t range that crosses this part's slab, one step wider
        const float za = p.part.x * p.spacing.z - h.z, zb = p.part.y * p.spacing.z - h.z;
        const lanef sa = (za - oz) * iz, sb = (zb - oz) * iz;
        const lanei crosses = fabs(dz) > 1e-12f;
        const lanei first = kl_convert_lanei_sat(ceil((fmin(sa, sb) - t0) / step - 0.5f)) - 1;
        i = select(i, max(i, first), crosses);
        tEnd = select(tEnd, fmin(tEnd, fmax(sa, sb) + step), crosses);
    }
#endif
    lanei active = valid;
    for (;;) {
        const lanef t = t0 + (kl_convert_lanef(i) + 0.5f) * step;
        active = active & (t < tEnd);
        if (!kl_any(active))
            break;
        const lanef posx = ox + t * dx, posy = oy + t * dy, posz = oz + t * dz;
        const lanef ux = (posx + h.x) * p.invSpacing.x;
        const lanef uy = (posy + h.y) * p.invSpacing.y;
#ifdef KL_PART
        // Ownership on the global coordinate, the same float in every rank: each sample counts in
        // exactly one part. u - an integer is exact, so the weights are the global ones.
        const lanef ug = (posz + h.z) * p.invSpacing.z;
        const lanef uz = ug - (float)p.part.z;
#ifdef KL_PREINTEGRATED
        // Every sample of the range carries f_b on; a segment counts where its centroid lies
        // (below), so the segment into the slab is composited here with its f_b from in front.
        lanei work = active;
#else
        lanei work = active & (ug >= p.part.x) & (ug < p.part.y);
#endif
#else
        const lanef uz = (posz + h.z) * p.invSpacing.z;
        lanei work = active;
#endif
#ifdef KL_SKIP_EMPTY
        lanei occupied;
        {
            lanei bx, by, bz;
            const lanei bi = kl_brick_at(&p, ux, uy, uz, &bx, &by, &bz);
            // The leap grid, after the visible flags (host/empty_space.h): 0 where visible, else
            // the Chebyshev distance d to the nearest visible brick.
            const lanei d = kl_gather_occupancy(leapGrid, bi);
            occupied = d == 0;
#ifdef KL_PREINTEGRATED
            lanei leap = active & (d >= minLeap) & prevEmpty;
#ifdef KL_SPLIT
            if (kl_any(leap)) { // the midpoint's brick, half a step back
                const float back = -0.5f * step;
                lanei mx, my, mz;
                const lanei mi = kl_brick_at(&p, ux + back * dx * p.invSpacing.x,
                                             uy + back * dy * p.invSpacing.y,
                                             uz + back * dz * p.invSpacing.z, &mx, &my, &mz);
                leap = leap & (kl_gather_occupancy(leapGrid, mi) != 0);
            }
#endif
#ifdef KL_SPLIT
            leap = leap & ((i < lastSample) | !keepLast);
#endif
#else
            const lanei leap = active & !occupied;
#endif
            if (kl_any(leap)) {
                // Leap to the first sample past the cube of bricks less than d from this one, all
                // empty (at least one sample on).
                const lanef r = kl_convert_lanef(d - 1), w = 2.0f * r + 1.0f;
                const lanef lox = (kl_convert_lanef(bx) - r) * brick.x - h.x;
                const lanef loy = (kl_convert_lanef(by) - r) * brick.y - h.y;
                const lanef loz = (kl_convert_lanef(bz) - r) * brick.z - h.z;
                // A ray parallel to an axis never leaves the cube that way; on a face of it the
                // slab formula gives 0 * inf (NaN) and -inf for d = -0 (empty_space_test.cpp).
                const lanef ex = select(fmax((lox - ox) * ix, (lox + w * brick.x - ox) * ix),
                                        (lanef)(INFINITY), dx == 0.0f);
                const lanef ey = select(fmax((loy - oy) * iy, (loy + w * brick.y - oy) * iy),
                                        (lanef)(INFINITY), dy == 0.0f);
                const lanef ez = select(fmax((loz - oz) * iz, (loz + w * brick.z - oz) * iz),
                                        (lanef)(INFINITY), dz == 0.0f);
                const lanef tExit = fmin(fmin(ex, ey), ez);
                // The last sample before the exit, - 1 in float: an integer - 1 wraps INT_MIN
                // (tExit behind the eye) to INT_MAX, and i + 1 then back to INT_MIN, before
                // the ray, for ever.
                const lanei to = kl_convert_lanei_sat(ceil((tExit - t0) / step - 0.5f) - 1.0f);
#ifdef KL_SPLIT
                i = select(i, max(i, select(to, min(to, lastSample - 1), keepLast)), leap);
#else
                i = select(i, max(i, to), leap);
#endif
            }
#ifdef KL_PREINTEGRATED
            havePrev = havePrev & !leap;
#if defined(KL_SPLIT) && defined(KL_CUE_O)
            haveG = haveG & !leap;
#endif
            work = active & !leap;
#else
            work = active & occupied;
#endif
        }
#endif
        if (kl_any(work)) {
            const kl_point at = kl_point_at(n, ux, uy, uz); // the data's and g's
#ifdef KL_KEEP_CENTRE
            lanef centre[8];
            const lanef f = kl_blend_data_keep(volume, &at, centre);
#else
            const lanef f = kl_ray_data(volume, n, &at);
#endif
            // M4: the transfer table at f.
            const int size = p.dims.w;
            const lanef x = clamp(f, 0.0f, 1.0f) * (float)(size - 1);
            const lanei i0 = min(kl_convert_lanei(x), size - 2);
            const lanef w = x - kl_convert_lanef(i0);
            const lanei k = i0 * 4;
            const lanef alphaTf = mix(kl_gather(transfer, k + 3), kl_gather(transfer, k + 7), w);
#ifndef KL_PREINTEGRATED
            const lanei shade = work & (alphaTf > 0.0f); // transparent: adds nothing
#else
#ifdef KL_SPLIT
            // docs/model.md "Pre-integrated segments": the segment from sample i - 1 to i is two
            // halves through the data at its midpoint, each read from the table of Delta / 2.
            // f_b at the previous sample, carried, or sampled again after a leap; a ray's first
            // segment is constant (f_b = f_m = f, and below g_b = g_m = g).
            lanei hasPrev = havePrev;
            lanef fb = fPrev;
#ifdef KL_SKIP_EMPTY
            const lanei refetch = work & !havePrev & (i > 0);
            if (kl_any(refetch)) {
                const kl_point atb =
                    kl_sample_point(n, &p, ox, oy, oz, dx, dy, dz, t0, i - 1, step);
                fb = select(fb, kl_ray_data(volume, n, &atb), refetch);
            }
            hasPrev = hasPrev | refetch;
            prevEmpty = select(prevEmpty, !occupied, work);
#endif
            // The midpoint, half a step before the sample.
            const lanef tm = t - 0.5f * step;
#ifdef KL_PART
            const lanef mz = (oz + tm * dz + h.z) * p.invSpacing.z - (float)p.part.z;
#else
            const lanef mz = (oz + tm * dz + h.z) * p.invSpacing.z;
#endif
            const kl_point atm = kl_point_at(n, (ox + tm * dx + h.x) * p.invSpacing.x,
                                             (oy + tm * dy + h.y) * p.invSpacing.y, mz);
            // split-box: the ray's first segment is half 2 alone, from the box entry (the
            // midpoint of sample 0 is t0) to the sample; half 1 is empty (KL_HALF1 below).
            const lanei entry = work & !hasPrev & (i == 0);
            const lanei withMid = hasPrev | entry;
            const lanef fm = select(f, kl_ray_data(volume, n, &atm), withMid);
            fb = select(fm, fb, hasPrev);
            fPrev = select(fPrev, f, work);
            havePrev = havePrev | work;
            // (alpha c, alpha, alpha s) of each half, bilinear in the table: half 1 at
            // (f_b, f_m), half 2 at (f_m, f_e = f). Where f_b = f_m = f the segment is constant:
            // the plain sample's alpha and colour (M21), exactly.
            const int ns = p.segments.x;
            const lanef xb = clamp(fb, 0.0f, 1.0f) * (float)(ns - 1);
            const lanef xm = clamp(fm, 0.0f, 1.0f) * (float)(ns - 1);
            const lanef xe = clamp(f, 0.0f, 1.0f) * (float)(ns - 1);
            const lanei ib = min(kl_convert_lanei(xb), ns - 2);
            const lanei im = min(kl_convert_lanei(xm), ns - 2);
            const lanei ie = min(kl_convert_lanei(xe), ns - 2);
            const lanef wb = xb - kl_convert_lanef(ib), wm = xm - kl_convert_lanef(im);
            const lanef we = xe - kl_convert_lanef(ie);
            const lanei h10 = (ib * ns + im) * 5, h11 = h10 + ns * 5;
            const lanei h20 = (im * ns + ie) * 5, h21 = h20 + ns * 5;
#define KL_ENTRY(r0, r1, wr, wc, c)                                                                \
    mix(mix(kl_gather(segments, (r0) + (c)), kl_gather(segments, (r0) + 5 + (c)), wc),             \
        mix(kl_gather(segments, (r1) + (c)), kl_gather(segments, (r1) + 5 + (c)), wc), wr)
#define KL_HALF1(c) select(KL_ENTRY(h10, h11, wb, wm, c), (lanef)(0.0f), entry)
#define KL_HALF2(c) KL_ENTRY(h20, h21, wm, we, c)
            const lanef alpha1 = KL_HALF1(3), alpha2 = KL_HALF2(3);
            const lanei flat = (fb == fm) & (fm == f);
            // The last sample takes on the tail to the box exit (below).
            const lanef tail = t1 - t;
            const lanei last = tail <= step;
            const lanei shade =
                work & (select((alpha1 > 0.0f) | (alpha2 > 0.0f), alphaTf > 0.0f, flat) | last);
#else
            // M24: f_b at the previous sample, carried, or sampled again after a leap.
            lanef fb = select(f, fPrev, havePrev);
#ifdef KL_SKIP_EMPTY
            const lanei refetch = work & !havePrev & (i > 0);
            if (kl_any(refetch)) {
                const kl_point atb =
                    kl_sample_point(n, &p, ox, oy, oz, dx, dy, dz, t0, i - 1, step);
                fb = select(fb, kl_ray_data(volume, n, &atb), refetch);
            }
            prevEmpty = select(prevEmpty, !occupied, work);
#endif
            fPrev = select(fPrev, f, work);
            havePrev = havePrev | work;
            // (alpha c, alpha, alpha s_c) bilinear in the segment table at (f_b, f_e = f); where
            // f_b == f the segment is constant: the plain sample's alpha and colour (M21),
            // exactly, with the centroid of a constant kappa.
            const int ns = p.segments.x;
            const lanef xb = clamp(fb, 0.0f, 1.0f) * (float)(ns - 1);
            const lanef xe = clamp(f, 0.0f, 1.0f) * (float)(ns - 1);
            const lanei ib = min(kl_convert_lanei(xb), ns - 2);
            const lanei ie = min(kl_convert_lanei(xe), ns - 2);
            const lanef wb = xb - kl_convert_lanef(ib), we = xe - kl_convert_lanef(ie);
            const lanei s0 = (ib * ns + ie) * 5, s1 = s0 + ns * 5;
#define KL_SEGMENT(c)                                                                              \
    mix(mix(kl_gather(segments, s0 + (c)), kl_gather(segments, s0 + 5 + (c)), we),                 \
        mix(kl_gather(segments, s1 + (c)), kl_gather(segments, s1 + 5 + (c)), we), wb)
            const lanef aSeg = KL_SEGMENT(3);
            const lanei flat = fb == f;
            const lanei shade = work & select(aSeg > 0.0f, alphaTf > 0.0f, flat);
#endif
#endif
            if (kl_any(shade)) {
#ifdef KL_PREINTEGRATED
                // The plain sample's alpha and colour serve constant segments alone: read and
                // computed only where a lane has one (the other lanes' values are replaced).
                const lanei plain = shade & flat;
                lanef logT = 0.0f, cr = 0.0f, cg = 0.0f, cb = 0.0f;
                if (kl_any(plain)) {
                    logT = p.march.y * fmax(log1p(-clamp(alphaTf, 0.0f, 1.0f)), -16.118095651f);
                    cr = mix(kl_gather(transfer, k), kl_gather(transfer, k + 4), w);
                    cg = mix(kl_gather(transfer, k + 1), kl_gather(transfer, k + 5), w);
                    cb = mix(kl_gather(transfer, k + 2), kl_gather(transfer, k + 6), w);
                }
#else
                // M5 (transfer.clh's kl_log_transmittance, per lane).
                lanef logT = p.march.y * fmax(log1p(-clamp(alphaTf, 0.0f, 1.0f)), -16.118095651f);
                lanef cr = mix(kl_gather(transfer, k), kl_gather(transfer, k + 4), w);
                lanef cg = mix(kl_gather(transfer, k + 1), kl_gather(transfer, k + 5), w);
                lanef cb = mix(kl_gather(transfer, k + 2), kl_gather(transfer, k + 6), w);
#endif
#ifdef KL_PREINTEGRATED
#ifdef KL_SPLIT
                // A constant segment: the plain sample's alpha; each half's centroid is
                // 1 / tau_h - e^-tau_h / (1 - e^-tau_h) of its optical depth tau_h = tau / 2
                // (host/preintegration.h constantCentroid), and the segment's
                // 1 / tau - e^-tau / (1 - e^-tau).
                lanef centroid = 0.0f, s1 = 0.0f, alpha = 0.0f, wH = 0.0f;
                if (kl_any(plain)) {
                    const lanef tau = -logT, tauH = 0.5f * tau;
                    centroid = kl_constant_centroid(tau);
                    s1 = kl_constant_centroid(tauH);
                    alpha = -expm1(logT);
                    // A constant first segment of split-box is its half 2 alone.
                    alpha = select(alpha, -expm1(-tauH), entry);
                    centroid = select(centroid, 0.5f * (1.0f + s1), entry);
#ifdef KL_CUE_O
                    // S of a constant segment: its halves' S weighed by their alpha.
                    const lanef aH = -expm1(-tauH);
                    wH = aH / select((lanef)(1.0f), aH + (1.0f - aH) * aH, aH > 0.0f);
#endif
                }
                lanef s2 = s1;
                // Otherwise the halves: alpha = 1 - (1 - alpha_1)(1 - alpha_2), s_h = (alpha s)_h
                // / alpha_h, the segment's centroid from both.
                const lanei segment = shade & !flat;
                const lanef a1 = select((lanef)(1.0f), alpha1, alpha1 > 0.0f);
                const lanef a2 = select((lanef)(1.0f), alpha2, alpha2 > 0.0f);
                const lanef as1 = KL_HALF1(4), as2 = KL_HALF2(4); // (alpha s)_h
                s1 = select(s1, as1 / a1, segment);
                s2 = select(s2, as2 / a2, segment);
                const lanef behind = 1.0f - alpha1; // half 2 seen through half 1
                const lanef aSeg = alpha1 + behind * alpha2;
                // (a segment shaded for its tail alone is transparent itself)
                const lanef inv = 1.0f / select((lanef)(1.0f), aSeg, segment & (aSeg > 0.0f));
                alpha = select(alpha, aSeg, segment);
                centroid = select(
                    centroid,
                    0.5f * (as1 + behind * (alpha2 + as2)) * inv, segment);
#ifdef KL_CUE_O
                // g at the three points, read only where a lane shades: g_b carried where
                // sample i - 1 shaded, else read there now.
                const lanef ge = kl_ray_shape(shape, n, &at, p.shapeDecode);
                const lanef gm = select(ge, kl_ray_shape(shape, n, &atm, p.shapeDecode), withMid);
                lanef gb = gPrev;
                const lanei readB = shade & hasPrev & !haveG;
                if (kl_any(readB)) {
                    const kl_point atb =
                        kl_sample_point(n, &p, ox, oy, oz, dx, dy, dz, t0, i - 1, step);
                    gb = select(gb, kl_ray_shape(shape, n, &atb, p.shapeDecode), readB);
                }
                gb = select(gm, gb, hasPrev);
                gPrev = select(gPrev, ge, shade);
                // S per half at the half's centroid, from g linear between the three points;
                // a constant segment weighs them by its halves' alpha.
                const lanef shape1 = clamp(gb + (gm - gb) * s1 + p.shading.x, 0.0f, 1.0f);
                const lanef shape2 = clamp(gm + (ge - gm) * s2 + p.shading.x, 0.0f, 1.0f);
                lanef segS = mix(shape2, shape1, wH);
                segS = select(segS, shape2, entry);
                segS = select(segS, (lanef)(1.0f), segment);
#else
                const lanef shape1 = 1.0f, shape2 = 1.0f;
#endif
                // c_seg = (alpha c)_1 S_1 + (1 - alpha_1) (alpha c)_2 S_2, over alpha.
                lanef r1, g1, b1, r2, g2, b2;
                kl_segment_rgb(segments, h10, h11, wb, wm, &r1, &g1, &b1);
                kl_segment_rgb(segments, h20, h21, wm, we, &r2, &g2, &b2);
                r1 = select(r1, (lanef)(0.0f), entry);
                g1 = select(g1, (lanef)(0.0f), entry);
                b1 = select(b1, (lanef)(0.0f), entry);
                cr = select(cr, (r1 * shape1 + behind * r2 * shape2) * inv, segment);
                cg = select(cg, (g1 * shape1 + behind * g2 * shape2) * inv, segment);
                cb = select(cb, (b1 * shape1 + behind * b2 * shape2) * inv, segment);
                // The last sample: the tail from it to the box exit, constant at f and g at the
                // tail's middle (the plain sample's alpha over the tail's length, centroid at
                // the middle), seen through the segment.
                const lanei folds = shade & last;
                if (kl_any(folds)) {
                    const lanef tt = t + 0.5f * tail;
#ifdef KL_PART
                    const lanef ttz = (oz + tt * dz + h.z) * p.invSpacing.z - (float)p.part.z;
#else
                    const lanef ttz = (oz + tt * dz + h.z) * p.invSpacing.z;
#endif
                    const kl_point att = kl_point_at(n, (ox + tt * dx + h.x) * p.invSpacing.x,
                                                     (oy + tt * dy + h.y) * p.invSpacing.y, ttz);
                    const lanef ft = kl_ray_data(volume, n, &att);
                    const lanef xt = clamp(ft, 0.0f, 1.0f) * (float)(size - 1);
                    const lanei it = min(kl_convert_lanei(xt), size - 2);
                    const lanef wt = xt - kl_convert_lanef(it);
                    const lanei kt = it * 4;
                    const lanef at =
                        mix(kl_gather(transfer, kt + 3), kl_gather(transfer, kt + 7), wt);
#ifdef KL_CUE_O
                    const lanef sSeg = segS;
                    const lanef sTail =
                        clamp(kl_ray_shape(shape, n, &att, p.shapeDecode) + p.shading.x, 0.0f, 1.0f);
                    segS = select(segS, (lanef)(1.0f), folds);
#else
                    const lanef sSeg = 1.0f, sTail = 1.0f;
#endif
                    const lanef logTt = fmax(log1p(-clamp(at, 0.0f, 1.0f)), -16.118095651f);
                    const lanef aTail = -expm1(logTt * fmax(tail, 0.0f) * p.march.y / step);
                    const lanef wTail = select((lanef)(0.0f), (1.0f - alpha) * aTail, folds);
                    const lanef aAll = alpha + wTail;
                    const lanef invAll = 1.0f / select((lanef)(1.0f), aAll, aAll > 0.0f);
                    const lanef tr = mix(kl_gather(transfer, kt), kl_gather(transfer, kt + 4), wt);
                    const lanef tg = mix(kl_gather(transfer, kt + 1), kl_gather(transfer, kt + 5), wt);
                    const lanef tb = mix(kl_gather(transfer, kt + 2), kl_gather(transfer, kt + 6), wt);
                    cr = select(cr, (alpha * sSeg * cr + wTail * sTail * tr) * invAll, folds);
                    cg = select(cg, (alpha * sSeg * cg + wTail * sTail * tg) * invAll, folds);
                    cb = select(cb, (alpha * sSeg * cb + wTail * sTail * tb) * invAll, folds);
                    centroid = select(centroid,
                                      (alpha * centroid + wTail * (1.0f + 0.5f * tail / step)) *
                                          invAll,
                                      folds);
                    alpha = select(alpha, aAll, folds);
                }
#undef KL_HALF2
#undef KL_HALF1
#undef KL_ENTRY
#else
                // A constant segment: the centroid 1 / tau - e^-tau / (1 - e^-tau) of its
                // optical depth tau (host/preintegration.h constantCentroid).
                lanef centroid = 0.0f, alpha = 0.0f;
                if (kl_any(plain)) {
                    const lanef tau = -logT;
                    centroid = kl_constant_centroid(tau);
                    alpha = -expm1(logT);
                }
                // Otherwise alpha_seg and c_seg, s_c = (alpha c, alpha s_c) / alpha_seg.
                const lanei segment = shade & !flat;
                if (kl_any(segment)) {
                    const lanef inv = 1.0f / select((lanef)(1.0f), aSeg, segment);
                    alpha = select(alpha, aSeg, segment);
                    lanef rs, gs, bs;
                    kl_segment_rgb(segments, s0, s1, wb, we, &rs, &gs, &bs);
                    cr = select(cr, rs * inv, segment);
                    cg = select(cg, gs * inv, segment);
                    cb = select(cb, bs * inv, segment);
                    centroid = select(centroid, KL_SEGMENT(4) * inv, segment);
                }
#undef KL_SEGMENT
#endif
                // The cues at the segment's centroid, (1 - s_c) Delta before the sample.
                const lanef back = select((lanef)(0.0f), (1.0f - centroid) * step, shade);
                const lanef qx = posx - back * dx, qy = posy - back * dy, qz = posz - back * dz;
                const lanef vx = (qx + h.x) * p.invSpacing.x, vy = (qy + h.y) * p.invSpacing.y;
#ifdef KL_PART
                // The part holding the centroid's global u_z counts the segment (the first part
                // also everything before the box, the last everything after): the same float in
                // every rank, and the centroid moves monotonically along a ray, so each segment
                // counts once and a part's segments are one run along the ray.
                const lanef vg = (qz + h.z) * p.invSpacing.z;
                const lanef vz = vg - (float)p.part.z;
                const float za = p.part.x == 0.0f ? -INFINITY : p.part.x;
                const float zb = p.part.y == p.part.w ? INFINITY : p.part.y;
                alpha = select((lanef)(0.0f), alpha, (vg >= za) & (vg < zb));
#else
                const lanef vz = (qz + h.z) * p.invSpacing.z;
#endif
                const kl_point cueAt = kl_point_at(n, vx, vy, vz);
                const kl_point* cue = &cueAt;
#else
                const lanef alpha = -expm1(logT);
                // The cues at the sample.
                const lanef qx = posx, qy = posy, qz = posz, vx = ux, vy = uy, vz = uz;
                const kl_point* cue = &at;
#endif
#ifdef KL_CUE_GI
                {
                    lanef lr, lg, lb;
                    kl_ray_light(light, p.lightDims.xyz, p.lightStride.xyz,
                                 vx * p.lightCellScale.x, vy * p.lightCellScale.y,
                                 vz * p.lightCellScale.z, p.lightDecode, &lr, &lg, &lb);
                    cr *= phase * lr;
                    cg *= phase * lg;
                    cb *= phase * lb;
                }
#endif
#ifdef KL_CUE_L
                {
                    // M17/M18: Blinn-Phong with |N.l| on the central differences of the
                    // trilinear sample, times 1 / (2 s); an undefined normal gives k_a + k_d and
                    // no specular.
                    lanef gx, gy, gz;
#ifdef KL_KEEP_CENTRE
                    kl_ray_gradient(volume, n, cue, centre, vx, vy, vz, shade, &gx, &gy, &gz);
#else
                    kl_ray_gradient(volume, n, cue, 0, vx, vy, vz, shade, &gx, &gy, &gz);
#endif
                    gx *= 0.5f * p.invSpacing.x;
                    gy *= 0.5f * p.invSpacing.y;
                    gz *= 0.5f * p.invSpacing.z;
                    const lanef len = kl_len(gx, gy, gz);
                    const lanei defined = len >= p.march.w;
                    const lanef safe = select((lanef)(1.0f), len, defined);
                    const lanef nx = -gx / safe, ny = -gy / safe, nz = -gz / safe;
                    lanef lx = p.fillPos.x - qx, ly = p.fillPos.y - qy, lz = p.fillPos.z - qz;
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
                    // nh^n for nh > 0 as exp2(n log2 nh), cheaper than pow on PoCL (6 % of a
                    // GI+L+O frame on bonsai), relative error about n ulp; pow(0, n) is 0 for
                    // n > 0 (1 for n = 0).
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
#ifdef KL_SPLIT
                    const lanef s = segS; // per half (above)
#else
                    const lanef s =
                        clamp(kl_ray_shape(shape, n, cue, p.shapeDecode) + p.shading.x, 0.0f, 1.0f);
#endif
                    cr *= s;
                    cg *= s;
                    cb *= s;
                }
#endif
                // A lane that does not shade adds nothing, even where its colour is not finite
                // (a lane whose ray misses the box samples at t = inf: 0 * NaN).
                const lanef weight = select((lanef)(0.0f), trans * alpha, shade);
                accR += select((lanef)(0.0f), weight * cr, shade);
                accG += select((lanef)(0.0f), weight * cg, shade);
                accB += select((lanef)(0.0f), weight * cb, shade);
                trans = select(trans, trans * (1.0f - alpha), shade);
                active = active & !(shade & (trans < p.march.z)); // early termination
            }
#if defined(KL_SPLIT) && defined(KL_CUE_O)
            haveG = select(haveG, shade, work);
#endif
        }
        i = select(i, i + 1, active);
    }
    for (int j = 0; j < KL_LANES && px0 + j < p.image.x; ++j) {
        const float T = kl_lane(trans, j);
        image[(size_t)py * (size_t)p.image.x + (size_t)(px0 + j)] =
            (float4)(kl_lane(accR, j) + T * p.background.x, kl_lane(accG, j) + T * p.background.y,
                     kl_lane(accB, j) + T * p.background.z, kl_alpha(T));
    }
}
