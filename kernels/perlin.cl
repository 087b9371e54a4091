/*
 * Perlin noise over grids and point sets (pyperlin-cl).
 *
 * Build options (all required; pyperlin_cl/program.py sets them):
 *   -D REAL_DOUBLE=0|1        float32 or float64 arithmetic and output
 *   -D FADE_QUINTIC=0|1       3t^2-2t^3 (Perlin 1985) or 6t^5-15t^4+10t^3 (Perlin 2002)
 *   -D GRADIENTS_EDGES=0|1    table G of pseudo-random gradients (noise.c) or the 16
 *                             cube-edge gradients picked by hash & 15 (ImprovedNoise.java)
 *   -D OCTAVES=n              octaves of the fractal sum (known at build time: unrolled)
 *   -D TURBULENCE=0|1         sum noise (fBm) or |noise| (turbulence)
 *   -D GRID_RUNS=0|1          grid kernels: one work-item per sample (grid1/2/3) or one per run
 *                             of samples along x (grid1_runs/2_runs/3_runs, see below)
 *   -D RUN_CHUNK=n            samples along x of one work-item of the runs kernels
 *
 * Coordinates arrive already split on the host (in float64): per axis and octave, a packed
 * lattice cell  c = x0 | (x1 << 8)  with x0, x1 the table indices of the cell's two corners
 * (periods and the 256-wrap applied), and the fraction f in [0, 1] inside the cell. The
 * kernels therefore never hold a large coordinate, and periodicity costs nothing here.
 *
 * Tables (direct kernels): perm is P doubled to 512 entries; grad is G doubled (512 x dim
 * reals), read only by the random-gradient set. The runs kernels read tables derived from
 * these (described with them). weights[o] = gain^o / sum(gain^k), the fractal weights.
 */

#if REAL_DOUBLE
#pragma OPENCL EXTENSION cl_khr_fp64 : enable
typedef double real;
#else
typedef float real;
#endif

#define INLINE inline __attribute__((always_inline))

INLINE real fade(real t)
{
#if FADE_QUINTIC
    return t * t * t * (t * (t * (real)6 - (real)15) + (real)10);
#else
    return t * t * ((real)3 - (real)2 * t);
#endif
}

INLINE real lerp(real t, real a, real b) { return a + t * (b - a); }

INLINE int corner0(int packed) { return packed & 255; }
INLINE int corner1(int packed) { return packed >> 8; }

#if GRADIENTS_EDGES
/* ImprovedNoise.java's grad(): the edge vector selected by h & 15, dotted with (x, y, z). */
INLINE real edge_dot(int h, real x, real y, real z)
{
    h &= 15;
    real u = h < 8 ? x : y;
    real v = h < 4 ? y : ((h == 12 || h == 14) ? x : z);
    return ((h & 1) ? -u : u) + ((h & 2) ? -v : v);
}
#endif

/* Contribution of a 3D corner whose partial hash (P[P[X]+Y]+Z before the last lookup) is idx. */
INLINE real corner3(int idx, real x, real y, real z, __global const uchar *perm, __global const real *grad)
{
#if GRADIENTS_EDGES
    return edge_dot(perm[idx], x, y, z);
#else
    __global const real *g = grad + 3 * idx;
    return g[0] * x + g[1] * y + g[2] * z;
#endif
}

INLINE real noise3(int cx, int cy, int cz, real x, real y, real z,
                   __global const uchar *perm, __global const real *grad)
{
    const int a0 = perm[corner0(cx)], a1 = perm[corner1(cx)];
    const int y0 = corner0(cy), y1 = corner1(cy), z0 = corner0(cz), z1 = corner1(cz);
    const int b00 = perm[a0 + y0], b10 = perm[a1 + y0], b01 = perm[a0 + y1], b11 = perm[a1 + y1];
    const real xm = x - (real)1, ym = y - (real)1, zm = z - (real)1;
    const real u = fade(x), v = fade(y), w = fade(z);
    const real c00 = lerp(u, corner3(b00 + z0, x, y, z, perm, grad), corner3(b10 + z0, xm, y, z, perm, grad));
    const real c10 = lerp(u, corner3(b01 + z0, x, ym, z, perm, grad), corner3(b11 + z0, xm, ym, z, perm, grad));
    const real c01 = lerp(u, corner3(b00 + z1, x, y, zm, perm, grad), corner3(b10 + z1, xm, y, zm, perm, grad));
    const real c11 = lerp(u, corner3(b01 + z1, x, ym, zm, perm, grad), corner3(b11 + z1, xm, ym, zm, perm, grad));
    return lerp(w, lerp(v, c00, c10), lerp(v, c01, c11));
}

/* 2D: random gradients G2[P[P[X]+Y]]; edges are the 3D function on the plane z = 0. */
INLINE real corner2(int idx, real x, real y, __global const uchar *perm, __global const real *grad)
{
#if GRADIENTS_EDGES
    return edge_dot(perm[perm[idx]], x, y, (real)0);
#else
    __global const real *g = grad + 2 * perm[idx];
    return g[0] * x + g[1] * y;
#endif
}

INLINE real noise2(int cx, int cy, real x, real y, __global const uchar *perm, __global const real *grad)
{
    const int a0 = perm[corner0(cx)], a1 = perm[corner1(cx)];
    const int y0 = corner0(cy), y1 = corner1(cy);
    const real xm = x - (real)1, ym = y - (real)1;
    const real u = fade(x), v = fade(y);
    const real c0 = lerp(u, corner2(a0 + y0, x, y, perm, grad), corner2(a1 + y0, xm, y, perm, grad));
    const real c1 = lerp(u, corner2(a0 + y1, x, ym, perm, grad), corner2(a1 + y1, xm, ym, perm, grad));
    return lerp(v, c0, c1);
}

/* 1D: random gradients G1[P[X]]; edges are the 3D function on the line y = z = 0. */
INLINE real corner1d(int X, real x, __global const uchar *perm, __global const real *grad)
{
#if GRADIENTS_EDGES
    return edge_dot(perm[perm[perm[X]]], x, (real)0, (real)0);
#else
    return grad[perm[X]] * x;
#endif
}

INLINE real noise1(int cx, real x, __global const uchar *perm, __global const real *grad)
{
    return lerp(fade(x), corner1d(corner0(cx), x, perm, grad), corner1d(corner1(cx), x - (real)1, perm, grad));
}

INLINE real octave_value(real n)
{
#if TURBULENCE
    return fabs(n);
#else
    return n;
#endif
}

#if !GRID_RUNS

/* ---- grids: one work-item per sample; per-axis cell/fraction tables, octave-major ---- */

__kernel void grid1(__global real *out, const int nx,
                    __global const int *cell_x, __global const real *frac_x,
                    __global const uchar *perm, __global const real *grad, __global const real *weights)
{
    const int i = get_global_id(0);
    real acc = (real)0;
#pragma unroll
    for (int o = 0; o < OCTAVES; ++o)
        acc += weights[o] * octave_value(noise1(cell_x[(long)o * nx + i], frac_x[(long)o * nx + i], perm, grad));
    out[i] = acc;
}

__kernel void grid2(__global real *out, const int nx, const int ny,
                    __global const int *cell_x, __global const real *frac_x,
                    __global const int *cell_y, __global const real *frac_y,
                    __global const uchar *perm, __global const real *grad, __global const real *weights)
{
    const int i = get_global_id(0), j = get_global_id(1);
    real acc = (real)0;
#pragma unroll
    for (int o = 0; o < OCTAVES; ++o)
        acc += weights[o] * octave_value(noise2(cell_x[o * nx + i], cell_y[o * ny + j],
                                                frac_x[o * nx + i], frac_y[o * ny + j], perm, grad));
    out[(long)j * nx + i] = acc;
}

__kernel void grid3(__global real *out, const int nx, const int ny, const int nz,
                    __global const int *cell_x, __global const real *frac_x,
                    __global const int *cell_y, __global const real *frac_y,
                    __global const int *cell_z, __global const real *frac_z,
                    __global const uchar *perm, __global const real *grad, __global const real *weights)
{
    const int i = get_global_id(0), j = get_global_id(1), k = get_global_id(2);
    real acc = (real)0;
#pragma unroll
    for (int o = 0; o < OCTAVES; ++o)
        acc += weights[o] * octave_value(noise3(cell_x[o * nx + i], cell_y[o * ny + j], cell_z[o * nz + k],
                                                frac_x[o * nx + i], frac_y[o * ny + j], frac_z[o * nz + k],
                                                perm, grad));
    out[((long)k * ny + j) * nx + i] = acc;
}

#else /* GRID_RUNS */

/* ---- grids: one work-item per run of samples along x (a "chunk" of a row) ----
 *
 * Samples of one row (fixed y, z) that fall in the same lattice cell share the cell's eight
 * corner hashes and gradients, and the y/z parts of the dot products and of the blend. With
 * d = g . (x, yo, zo) = gx x + k per corner, blending the four corners of each x side over
 * y and z (weights fade(y), fade(z)) leaves two linear functions of the x fraction:
 *     a(x) = A1 x + A0  (side x0)      b(x) = B1 (x - 1) + B0  (side x1)
 * and the noise is a + u (b - a) with u = fade(x). Per cell we compute A1, A0 and
 * D1 = B1 - A1, D0 = B0 - B1 - A0; per sample only n = (A1 x + A0) + u (D1 x + D0).
 *
 * The host cuts each row, per octave, into segments of samples sharing a cell, also cut at
 * chunk boundaries: seg_start lists every segment's first sample (then nx, per octave), and
 * chunk_first[o * (nchunks + 1) + c] is the first segment of chunk c in octave o. Octaves
 * whose bit is set in `long_runs` (many samples a cell) walk the segments one by one;
 * those set in `coherent` (a few samples a cell) compute all segments' constants, then all
 * samples; the others compute the cell constants per sample. The loops over samples or
 * segments are vectorised by the compiler. All paths evaluate the very same expressions, and a sample's value depends only on its cell, its row
 * and its fraction, never on where a chunk or a tile starts: bitwise the same for any tiling.
 *
 * Global sizes are rounded up to whole work-groups: work-items past the grid return at once.
 *
 * Tables (pyperlin_cl/runs.py): entries are pairs, so that the corners at Y and Y+1 (or Z
 * and Z+1) cost one load. perm[i] = P[i] | P[i+1] << 16. grad is folded per partial hash,
 * the last lookups done: for the edge set a 6-bit code per corner, gx | gy << 2 | gz << 4 in
 * 2-bit two's complement, paired as code[i] | code[i+1] << 8; for the random set
 * the gradient values (3D rows padded to 4). A row is "paired" when y1 = y0 + 1 and
 * z1 = z0 + 1 (mod 256): always without a period, all but the wrap rows with one; unpaired
 * rows read the low halves only, and get the same values.
 */

#define LOW16(p) ((p) & 0xFFFF)
#define HIGH16(p) ((p) >> 16)

/* GRAD_TABLE: the kernels' parameter; GRAD_PARAM: the helpers' (no restrict on inlined
 * helpers: it would leave noalias scope intrinsics that some OpenCL implementations, such
 * as Oclgrind, cannot run). */
#if GRADIENTS_EDGES
#define GRAD_TABLE __global const int *restrict grad
#define GRAD_PARAM __global const int *grad
/* Component of the code at bit `at` of entry e (at = 0: the entry's own corner, 8: the next):
 * 2-bit two's complement fields, sign-extended by shifting them to the top and back. */
INLINE real code_field(int e, int shift) { return (real)(as_int(as_uint(e) << shift) >> 30); }
INLINE real code_x(int e, int at) { return code_field(e, 30 - at); }
INLINE real code_y(int e, int at) { return code_field(e, 28 - at); }
INLINE real code_z(int e, int at) { return code_field(e, 26 - at); }
#else
#define GRAD_TABLE __global const real *restrict grad
#define GRAD_PARAM __global const real *grad
#endif

/* The per-cell constants of one x side: blend of four corners (gx and k) over y then z. */
INLINE void side_blend(real v, real w, real gx00, real gx10, real gx01, real gx11,
                       real k00, real k10, real k01, real k11, real *slope, real *offset)
{
    *slope = lerp(w, lerp(v, gx00, gx10), lerp(v, gx01, gx11));
    *offset = lerp(w, lerp(v, k00, k10), lerp(v, k01, k11));
}

/* What a row (fixed y, z) shares in one octave: corner indices, fractions, fades. */
typedef struct {
    int y0, y1, z0, z1;
    real y, ym, z, zm, v, w;
} row_t;

INLINE row_t row_of(int cy, real y, int cz, real z)
{
    row_t r;
    r.y0 = corner0(cy); r.y1 = corner1(cy); r.z0 = corner0(cz); r.z1 = corner1(cz);
    r.y = y; r.ym = y - (real)1; r.z = z; r.zm = z - (real)1; r.v = fade(y); r.w = fade(z);
    return r;
}

INLINE int next_corner(int c0, int c1) { return c1 == ((c0 + 1) & 255); }

/* gx and k = gy*yo + gz*zo of the 3D corners at partial hashes i (z0) and i' (z1);
 * PAIRED: i' = i + 1, both from one load. */
#if GRADIENTS_EDGES
#define CORNER_PAIR3(name, b, r, yo, PAIRED)                                                      \
    const int name##_e0 = grad[(b) + (r).z0];                                                     \
    const int name##_e1 = (PAIRED) ? name##_e0 : grad[(b) + (r).z1];                              \
    const int name##_at1 = (PAIRED) ? 8 : 0;                                                      \
    const real name##0_x = code_x(name##_e0, 0);                                                  \
    const real name##0_k = code_y(name##_e0, 0) * (yo) + code_z(name##_e0, 0) * (r).z;            \
    const real name##1_x = code_x(name##_e1, name##_at1);                                         \
    const real name##1_k = code_y(name##_e1, name##_at1) * (yo) + code_z(name##_e1, name##_at1) * (r).zm;
#else
#define CORNER_PAIR3(name, b, r, yo, PAIRED)                                                      \
    __global const real *name##_g0 = grad + 4 * ((b) + (r).z0);                                   \
    __global const real *name##_g1 = grad + 4 * ((b) + (r).z1);                                   \
    const real name##0_x = name##_g0[0], name##0_k = name##_g0[1] * (yo) + name##_g0[2] * (r).z;  \
    const real name##1_x = name##_g1[0], name##1_k = name##_g1[1] * (yo) + name##_g1[2] * (r).zm;
#endif

/* The per-cell constants (A1, A0, D1, D0) of the noise along a row, for x cell cx. */
INLINE void cell3(int cx, row_t r, const int paired, __global const int *perm, GRAD_PARAM,
                  real *A1, real *A0, real *D1, real *D0)
{
    const int a0 = LOW16(perm[corner0(cx)]), a1 = LOW16(perm[corner1(cx)]);
    const int p0 = perm[a0 + r.y0], p1 = perm[a1 + r.y0];
    const int b00 = LOW16(p0), b10 = LOW16(p1);
    const int b01 = paired ? HIGH16(p0) : LOW16(perm[a0 + r.y1]);
    const int b11 = paired ? HIGH16(p1) : LOW16(perm[a1 + r.y1]);
    CORNER_PAIR3(g00, b00, r, r.y, paired)   /* g<x side><y side><z side> */
    CORNER_PAIR3(g01, b01, r, r.ym, paired)
    CORNER_PAIR3(g10, b10, r, r.y, paired)
    CORNER_PAIR3(g11, b11, r, r.ym, paired)
    real B1, B0;
    side_blend(r.v, r.w, g000_x, g010_x, g001_x, g011_x, g000_k, g010_k, g001_k, g011_k, A1, A0);
    side_blend(r.v, r.w, g100_x, g110_x, g101_x, g111_x, g100_k, g110_k, g101_k, g111_k, &B1, &B0);
    *D1 = B1 - *A1;
    *D0 = B0 - B1 - *A0;
}

/* 2D: grad folded per P[X] + Y. */
INLINE void cell2(int cx, int y0, int y1, real y, real ym, real v, const int paired,
                  __global const int *perm, GRAD_PARAM, real *A1, real *A0, real *D1, real *D0)
{
    const int a0 = LOW16(perm[corner0(cx)]), a1 = LOW16(perm[corner1(cx)]);
#if GRADIENTS_EDGES
    const int e00 = grad[a0 + y0], e10 = grad[a1 + y0];
    const int e01 = paired ? e00 : grad[a0 + y1], e11 = paired ? e10 : grad[a1 + y1];
    const int at1 = paired ? 8 : 0;
    *A1 = lerp(v, code_x(e00, 0), code_x(e01, at1));
    *A0 = lerp(v, code_y(e00, 0) * y, code_y(e01, at1) * ym);
    const real B1 = lerp(v, code_x(e10, 0), code_x(e11, at1));
    const real B0 = lerp(v, code_y(e10, 0) * y, code_y(e11, at1) * ym);
#else
    __global const real *g00 = grad + 2 * (a0 + y0), *g01 = grad + 2 * (a0 + y1);
    __global const real *g10 = grad + 2 * (a1 + y0), *g11 = grad + 2 * (a1 + y1);
    *A1 = lerp(v, g00[0], g01[0]);
    *A0 = lerp(v, g00[1] * y, g01[1] * ym);
    const real B1 = lerp(v, g10[0], g11[0]), B0 = lerp(v, g10[1] * y, g11[1] * ym);
#endif
    *D1 = B1 - *A1;
    *D0 = B0 - B1 - *A0;
}

/* 1D: grad folded per X. */
INLINE void cell1(int cx, GRAD_PARAM, real *A1, real *A0, real *D1, real *D0)
{
#if GRADIENTS_EDGES
    const real g0 = code_x(grad[corner0(cx)], 0), g1 = code_x(grad[corner1(cx)], 0);
#else
    const real g0 = grad[corner0(cx)], g1 = grad[corner1(cx)];
#endif
    *A1 = g0;
    *A0 = (real)0;
    *D1 = g1 - g0;
    *D0 = -g1;
}

INLINE real along_x(real x, real A1, real A0, real D1, real D0)
{
    return (A1 * x + A0) + fade(x) * (D1 * x + D0);
}

/* Per sample: the cell constants recomputed for every sample (vectorised over samples). */
/* Loops whose every iteration walks a chain of dependent table gathers: two iterations
 * interleaved hide part of the gathers' latency (measured: +35% here; four spill registers). */
#define GATHER_LOOP _Pragma("clang loop interleave_count(2)")
#define PER_SAMPLE(CELL_CONSTANTS)                                                              \
    {                                                                                           \
        const int i_end = seg_start[s_end];                                                     \
        if (o == 0) {                                                                           \
            GATHER_LOOP                                                                         \
            for (int i = seg_start[s_begin]; i < i_end; ++i) {                                  \
                const int cx = cells[i];                                                        \
                real A1, A0, D1, D0;                                                            \
                CELL_CONSTANTS;                                                                 \
                row[i] = (real)0 + weight * octave_value(along_x(fracs[i], A1, A0, D1, D0));    \
            }                                                                                   \
        } else {                                                                                \
            GATHER_LOOP                                                                         \
            for (int i = seg_start[s_begin]; i < i_end; ++i) {                                  \
                const int cx = cells[i];                                                        \
                real A1, A0, D1, D0;                                                            \
                CELL_CONSTANTS;                                                                 \
                row[i] += weight * octave_value(along_x(fracs[i], A1, A0, D1, D0));             \
            }                                                                                   \
        }                                                                                       \
    }

/* Per segment, in two passes over the chunk: the cell constants of every segment (one
 * vectorised loop over segments), then every sample from its segment's constants (one
 * vectorised loop over samples; seg_of[i] is sample i's segment within its chunk). */
#define PER_SEGMENT(CELL_CONSTANTS)                                                             \
    {                                                                                           \
        GATHER_LOOP                                                                             \
        for (int s = s_begin; s < s_end; ++s) {                                                 \
            const int cx = cells[seg_start[s]];                                                 \
            real A1, A0, D1, D0;                                                                \
            CELL_CONSTANTS;                                                                     \
            cA1[s - s_begin] = A1; cA0[s - s_begin] = A0;                                       \
            cD1[s - s_begin] = D1; cD0[s - s_begin] = D0;                                       \
        }                                                                                       \
        const int i_end = seg_start[s_end];                                                     \
        if (o == 0)                                                                             \
            for (int i = seg_start[s_begin]; i < i_end; ++i) {                                  \
                const int q = segs[i];                                                          \
                row[i] = (real)0 + weight * octave_value(along_x(fracs[i], cA1[q], cA0[q], cD1[q], cD0[q])); \
            }                                                                                   \
        else                                                                                    \
            for (int i = seg_start[s_begin]; i < i_end; ++i) {                                  \
                const int q = segs[i];                                                          \
                row[i] += weight * octave_value(along_x(fracs[i], cA1[q], cA0[q], cD1[q], cD0[q])); \
            }                                                                                   \
    }

/* Per segment, for long segments (many samples a cell): the cell constants once, then a
 * plain loop over the segment's samples, which the compiler vectorises. */
#define PER_LONG_SEGMENT(CELL_CONSTANTS)                                                        \
    for (int s = s_begin; s < s_end; ++s) {                                                     \
        const int start = seg_start[s], stop = seg_start[s + 1];                                \
        const int cx = cells[start];                                                            \
        real A1, A0, D1, D0;                                                                    \
        CELL_CONSTANTS;                                                                         \
        if (o == 0)                                                                             \
            for (int i = start; i < stop; ++i)                                                  \
                row[i] = (real)0 + weight * octave_value(along_x(fracs[i], A1, A0, D1, D0));    \
        else                                                                                    \
            for (int i = start; i < stop; ++i)                                                  \
                row[i] += weight * octave_value(along_x(fracs[i], A1, A0, D1, D0));             \
    }

#define CHUNK_CONSTANTS real cA1[RUN_CHUNK], cA0[RUN_CHUNK], cD1[RUN_CHUNK], cD0[RUN_CHUNK];

#define OCTAVE_SETUP                                                                            \
    const real weight = weights[o];                                                             \
    __global const int *cells = cell_x + (long)o * nx;                                          \
    __global const real *fracs = frac_x + (long)o * nx;                                         \
    __global const int *segs = seg_of + (long)o * nx;                                           \
    const int s_begin = chunk_first[o * (nchunks + 1) + c];                                     \
    const int s_end = chunk_first[o * (nchunks + 1) + c + 1];

__kernel void grid1_runs(__global real *restrict out, const int nx, const int nchunks, const ulong coherent, const ulong long_runs,
                         __global const int *restrict chunk_first, __global const int *restrict seg_start,
                         __global const int *restrict seg_of,
                         __global const int *restrict cell_x, __global const real *restrict frac_x,
                         __global const int *restrict perm, GRAD_TABLE,
                         __global const real *restrict weights)
{
    const int c = get_global_id(0);
    if (c >= nchunks)
        return;
    __global real *row = out;
    CHUNK_CONSTANTS
#pragma unroll
    for (int o = 0; o < OCTAVES; ++o) {
        OCTAVE_SETUP
        if ((long_runs >> o) & 1)
            PER_LONG_SEGMENT(cell1(cx, grad, &A1, &A0, &D1, &D0))
        else if ((coherent >> o) & 1)
            PER_SEGMENT(cell1(cx, grad, &A1, &A0, &D1, &D0))
        else
            PER_SAMPLE(cell1(cx, grad, &A1, &A0, &D1, &D0))
    }
}

__kernel void grid2_runs(__global real *restrict out, const int nx, const int ny, const int nchunks,
                         const ulong coherent, const ulong long_runs,
                         __global const int *restrict chunk_first, __global const int *restrict seg_start,
                         __global const int *restrict seg_of,
                         __global const int *restrict cell_x, __global const real *restrict frac_x,
                         __global const int *restrict cell_y, __global const real *restrict frac_y,
                         __global const int *restrict perm, GRAD_TABLE,
                         __global const real *restrict weights)
{
    const int c = get_global_id(0), j = get_global_id(1);
    if (c >= nchunks || j >= ny)
        return;
    __global real *row = out + (long)j * nx;
    CHUNK_CONSTANTS
#pragma unroll
    for (int o = 0; o < OCTAVES; ++o) {
        OCTAVE_SETUP
        const int cy = cell_y[o * ny + j];
        const int y0 = corner0(cy), y1 = corner1(cy);
        const real y = frac_y[o * ny + j], ym = y - (real)1, v = fade(y);
        if (!next_corner(y0, y1))
            PER_SAMPLE(cell2(cx, y0, y1, y, ym, v, 0, perm, grad, &A1, &A0, &D1, &D0))
        else if ((long_runs >> o) & 1)
            PER_LONG_SEGMENT(cell2(cx, y0, y1, y, ym, v, 1, perm, grad, &A1, &A0, &D1, &D0))
        else if ((coherent >> o) & 1)
            PER_SEGMENT(cell2(cx, y0, y1, y, ym, v, 1, perm, grad, &A1, &A0, &D1, &D0))
        else
            PER_SAMPLE(cell2(cx, y0, y1, y, ym, v, 1, perm, grad, &A1, &A0, &D1, &D0))
    }
}

__kernel void grid3_runs(__global real *restrict out, const int nx, const int ny, const int nz, const int nchunks,
                         const ulong coherent, const ulong long_runs,
                         __global const int *restrict chunk_first, __global const int *restrict seg_start,
                         __global const int *restrict seg_of,
                         __global const int *restrict cell_x, __global const real *restrict frac_x,
                         __global const int *restrict cell_y, __global const real *restrict frac_y,
                         __global const int *restrict cell_z, __global const real *restrict frac_z,
                         __global const int *restrict perm, GRAD_TABLE,
                         __global const real *restrict weights)
{
    const int c = get_global_id(0), j = get_global_id(1), k = get_global_id(2);
    if (c >= nchunks || j >= ny || k >= nz)
        return;
    __global real *row = out + ((long)k * ny + j) * nx;
    CHUNK_CONSTANTS
#pragma unroll
    for (int o = 0; o < OCTAVES; ++o) {
        OCTAVE_SETUP
        const row_t r = row_of(cell_y[o * ny + j], frac_y[o * ny + j], cell_z[o * nz + k], frac_z[o * nz + k]);
        if (!(next_corner(r.y0, r.y1) && next_corner(r.z0, r.z1)))
            PER_SAMPLE(cell3(cx, r, 0, perm, grad, &A1, &A0, &D1, &D0))
        else if ((long_runs >> o) & 1)
            PER_LONG_SEGMENT(cell3(cx, r, 1, perm, grad, &A1, &A0, &D1, &D0))
        else if ((coherent >> o) & 1)
            PER_SEGMENT(cell3(cx, r, 1, perm, grad, &A1, &A0, &D1, &D0))
        else
            PER_SAMPLE(cell3(cx, r, 1, perm, grad, &A1, &A0, &D1, &D0))
    }
}

#endif /* GRID_RUNS */

/* ---- point sets: cells and fractions laid out [octave][axis][point] ----
 *
 * A point is evaluated with the arithmetic of this program's grid kernels (and their
 * tables), so at() and grid() of one Noise give bitwise the same value at the same
 * coordinates, whichever grid implementation it uses. */

#if GRID_RUNS
#define POINT_TABLES __global const int *perm, GRAD_PARAM

INLINE real point1(int cx, real x, POINT_TABLES)
{
    real A1, A0, D1, D0;
    cell1(cx, grad, &A1, &A0, &D1, &D0);
    return along_x(x, A1, A0, D1, D0);
}

INLINE real point2(int cx, int cy, real x, real y, POINT_TABLES)
{
    real A1, A0, D1, D0;
    cell2(cx, corner0(cy), corner1(cy), y, y - (real)1, fade(y), 0, perm, grad, &A1, &A0, &D1, &D0);
    return along_x(x, A1, A0, D1, D0);
}

INLINE real point3(int cx, int cy, int cz, real x, real y, real z, POINT_TABLES)
{
    real A1, A0, D1, D0;
    cell3(cx, row_of(cy, y, cz, z), 0, perm, grad, &A1, &A0, &D1, &D0);
    return along_x(x, A1, A0, D1, D0);
}
#else
#define POINT_TABLES __global const uchar *perm, __global const real *grad
#define point1 noise1
#define point2 noise2
#define point3 noise3
#endif

__kernel void points(__global real *out, const long n, const int dim,
                     __global const int *cells, __global const real *fracs,
                     POINT_TABLES, __global const real *weights)
{
    const long p = get_global_id(0);
    if (p >= n)
        return;
    real acc = (real)0;
    for (int o = 0; o < OCTAVES; ++o) {
        const long base = (long)o * dim * n + p;
        real value;
        if (dim == 1)
            value = point1(cells[base], fracs[base], perm, grad);
        else if (dim == 2)
            value = point2(cells[base], cells[base + n], fracs[base], fracs[base + n], perm, grad);
        else
            value = point3(cells[base], cells[base + n], cells[base + 2 * n],
                           fracs[base], fracs[base + n], fracs[base + 2 * n], perm, grad);
        acc += weights[o] * octave_value(value);
    }
    out[p] = acc;
}
