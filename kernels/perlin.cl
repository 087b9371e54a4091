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
 *
 * Coordinates arrive already split on the host (in float64): per axis and octave, a packed
 * lattice cell  c = x0 | (x1 << 8)  with x0, x1 the table indices of the cell's two corners
 * (periods and the 256-wrap applied), and the fraction f in [0, 1] inside the cell. The
 * kernels therefore never hold a large coordinate, and periodicity costs nothing here.
 *
 * Tables: perm is P doubled to 512 entries; grad is G doubled (512 x dim reals), read only
 * by the random-gradient set. weights[o] = gain^o / sum(gain^k), the fractal weights.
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
 * chunk_first[o * (nchunks + 1) + c] is the first segment of chunk c in octave o. A sample's
 * value depends only on its cell, its row and its fraction, never on where a chunk or a tile
 * starts, so the result is bitwise the same for any tiling.
 *
 * Tables: perm here is int (word loads gather better than bytes), and grad is folded: the
 * gradient of each partial hash with the last lookups done (pyperlin_cl/runs.py).
 */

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

/* The per-cell constants (A1, A0, D1, D0) of the noise along a row, for x cell cx.
 * grad here is the folded table: the gradient of partial hash P[P[X]+Y]+Z, 4 reals a row. */
INLINE void cell3(int cx, row_t r, __global const int *perm, __global const real *grad,
                  real *A1, real *A0, real *D1, real *D0)
{
    const int a0 = perm[corner0(cx)], a1 = perm[corner1(cx)];
    const int b00 = perm[a0 + r.y0], b10 = perm[a1 + r.y0], b01 = perm[a0 + r.y1], b11 = perm[a1 + r.y1];
#define CORNER(name, b, zc, yo, zo) \
    __global const real *name = grad + 4 * ((b) + (zc)); \
    const real name##_k = name[1] * (yo) + name[2] * (zo);
    CORNER(g000, b00, r.z0, r.y, r.z)  CORNER(g010, b01, r.z0, r.ym, r.z)
    CORNER(g001, b00, r.z1, r.y, r.zm) CORNER(g011, b01, r.z1, r.ym, r.zm)
    CORNER(g100, b10, r.z0, r.y, r.z)  CORNER(g110, b11, r.z0, r.ym, r.z)
    CORNER(g101, b10, r.z1, r.y, r.zm) CORNER(g111, b11, r.z1, r.ym, r.zm)
#undef CORNER
    real B1, B0;
    side_blend(r.v, r.w, g000[0], g010[0], g001[0], g011[0], g000_k, g010_k, g001_k, g011_k, A1, A0);
    side_blend(r.v, r.w, g100[0], g110[0], g101[0], g111[0], g100_k, g110_k, g101_k, g111_k, &B1, &B0);
    *D1 = B1 - *A1;
    *D0 = B0 - B1 - *A0;
}

/* 2D: grad is the folded table indexed by P[X]+Y, 2 reals a row. */
INLINE void cell2(int cx, int y0, int y1, real y, real ym, real v, __global const int *perm,
                  __global const real *grad, real *A1, real *A0, real *D1, real *D0)
{
    const int a0 = perm[corner0(cx)], a1 = perm[corner1(cx)];
    __global const real *g00 = grad + 2 * (a0 + y0), *g01 = grad + 2 * (a0 + y1);
    __global const real *g10 = grad + 2 * (a1 + y0), *g11 = grad + 2 * (a1 + y1);
    *A1 = lerp(v, g00[0], g01[0]);
    *A0 = lerp(v, g00[1] * y, g01[1] * ym);
    const real B1 = lerp(v, g10[0], g11[0]), B0 = lerp(v, g10[1] * y, g11[1] * ym);
    *D1 = B1 - *A1;
    *D0 = B0 - B1 - *A0;
}

/* 1D: grad is the folded table indexed by X. */
INLINE void cell1(int cx, __global const real *grad, real *A1, real *A0, real *D1, real *D0)
{
    const real g0 = grad[corner0(cx)], g1 = grad[corner1(cx)];
    *A1 = g0;
    *A0 = (real)0;
    *D1 = g1 - g0;
    *D0 = -g1;
}

INLINE real along_x(real x, real A1, real A0, real D1, real D0)
{
    return (A1 * x + A0) + fade(x) * (D1 * x + D0);
}

INLINE void accumulate(__global real *restrict out, int i, real weight, real n, int first)
{
    if (first)
        out[i] = (real)0 + weight * octave_value(n);
    else
        out[i] += weight * octave_value(n);
}

/* The samples of chunk c in one octave. Coherent octaves (several samples a cell) walk the
 * segments, computing the cell constants once per segment; the others compute them per
 * sample in a loop the compiler vectorises. Both evaluate the very same expressions, so a
 * sample's value does not depend on the path either. */
#define RUN_OCTAVE(CELL_CONSTANTS)                                                              \
    {                                                                                           \
        const int s_begin = chunk_first[o * (nchunks + 1) + c];                                 \
        const int s_end = chunk_first[o * (nchunks + 1) + c + 1];                               \
        if ((coherent >> o) & 1) {                                                              \
            for (int s = s_begin; s < s_end; ++s) {                                             \
                const int start = seg_start[s], stop = seg_start[s + 1];                        \
                const int cx = cells[start];                                                    \
                real A1, A0, D1, D0;                                                            \
                CELL_CONSTANTS;                                                                 \
                if (o == 0)                                                                     \
                    for (int i = start; i < stop; ++i)                                          \
                        row[i] = (real)0 + weight * octave_value(along_x(fracs[i], A1, A0, D1, D0)); \
                else                                                                            \
                    for (int i = start; i < stop; ++i)                                          \
                        row[i] += weight * octave_value(along_x(fracs[i], A1, A0, D1, D0));     \
            }                                                                                   \
        } else {                                                                                \
            const int i_end = seg_start[s_end];                                                 \
            for (int i = seg_start[s_begin]; i < i_end; ++i) {                                  \
                const int cx = cells[i];                                                        \
                real A1, A0, D1, D0;                                                            \
                CELL_CONSTANTS;                                                                 \
                accumulate(row, i, weight, along_x(fracs[i], A1, A0, D1, D0), o == 0);          \
            }                                                                                   \
        }                                                                                       \
    }

__kernel void grid1_runs(__global real *restrict out, const int nx, const int nchunks, const ulong coherent,
                         __global const int *restrict chunk_first, __global const int *restrict seg_start,
                         __global const int *restrict cell_x, __global const real *restrict frac_x,
                         __global const int *restrict perm, __global const real *restrict grad,
                         __global const real *restrict weights)
{
    const int c = get_global_id(0);
    __global real *row = out;
#pragma unroll
    for (int o = 0; o < OCTAVES; ++o) {
        const real weight = weights[o];
        __global const int *cells = cell_x + (long)o * nx;
        __global const real *fracs = frac_x + (long)o * nx;
        RUN_OCTAVE(cell1(cx, grad, &A1, &A0, &D1, &D0))
    }
}

__kernel void grid2_runs(__global real *restrict out, const int nx, const int ny, const int nchunks,
                         const ulong coherent,
                         __global const int *restrict chunk_first, __global const int *restrict seg_start,
                         __global const int *restrict cell_x, __global const real *restrict frac_x,
                         __global const int *restrict cell_y, __global const real *restrict frac_y,
                         __global const int *restrict perm, __global const real *restrict grad,
                         __global const real *restrict weights)
{
    const int c = get_global_id(0), j = get_global_id(1);
    __global real *row = out + (long)j * nx;
#pragma unroll
    for (int o = 0; o < OCTAVES; ++o) {
        const real weight = weights[o];
        __global const int *cells = cell_x + (long)o * nx;
        __global const real *fracs = frac_x + (long)o * nx;
        const int cy = cell_y[o * ny + j];
        const int y0 = corner0(cy), y1 = corner1(cy);
        const real y = frac_y[o * ny + j], ym = y - (real)1, v = fade(y);
        RUN_OCTAVE(cell2(cx, y0, y1, y, ym, v, perm, grad, &A1, &A0, &D1, &D0))
    }
}

__kernel void grid3_runs(__global real *restrict out, const int nx, const int ny, const int nz, const int nchunks,
                         const ulong coherent,
                         __global const int *restrict chunk_first, __global const int *restrict seg_start,
                         __global const int *restrict cell_x, __global const real *restrict frac_x,
                         __global const int *restrict cell_y, __global const real *restrict frac_y,
                         __global const int *restrict cell_z, __global const real *restrict frac_z,
                         __global const int *restrict perm, __global const real *restrict grad,
                         __global const real *restrict weights)
{
    const int c = get_global_id(0), j = get_global_id(1), k = get_global_id(2);
    __global real *row = out + ((long)k * ny + j) * nx;
#pragma unroll
    for (int o = 0; o < OCTAVES; ++o) {
        const real weight = weights[o];
        __global const int *cells = cell_x + (long)o * nx;
        __global const real *fracs = frac_x + (long)o * nx;
        const row_t r = row_of(cell_y[o * ny + j], frac_y[o * ny + j], cell_z[o * nz + k], frac_z[o * nz + k]);
        RUN_OCTAVE(cell3(cx, r, perm, grad, &A1, &A0, &D1, &D0))
    }
}

#endif /* GRID_RUNS */

/* ---- point sets: cells and fractions laid out [octave][axis][point] ---- */

__kernel void points(__global real *out, const long n, const int dim,
                     __global const int *cells, __global const real *fracs,
                     __global const uchar *perm, __global const real *grad, __global const real *weights)
{
    const long p = get_global_id(0);
    if (p >= n)
        return;
    real acc = (real)0;
    for (int o = 0; o < OCTAVES; ++o) {
        const long base = (long)o * dim * n + p;
        real value;
        if (dim == 1)
            value = noise1(cells[base], fracs[base], perm, grad);
        else if (dim == 2)
            value = noise2(cells[base], cells[base + n], fracs[base], fracs[base + n], perm, grad);
        else
            value = noise3(cells[base], cells[base + n], cells[base + 2 * n],
                           fracs[base], fracs[base + n], fracs[base + 2 * n], perm, grad);
        acc += weights[o] * octave_value(value);
    }
    out[p] = acc;
}
