/*
 * Perlin noise over grids and point sets (pyperlin-cl).
 *
 * Build options (all required; pyperlin_cl/program.py sets them):
 *   -D REAL_DOUBLE=0|1        float32 or float64 arithmetic and output
 *   -D FADE_QUINTIC=0|1       3t^2-2t^3 (Perlin 1985) or 6t^5-15t^4+10t^3 (Perlin 2002)
 *   -D GRADIENTS_EDGES=0|1    table G of pseudo-random gradients (noise.c) or the 16
 *                             cube-edge gradients picked by hash & 15 (ImprovedNoise.java)
 *   -D OCTAVES=n              octaves of the fractal sum (known at build time)
 *   -D TURBULENCE=0|1         sum noise (fBm) or |noise| (turbulence)
 *   -D GRID_RUNS=0|1          grid kernels: one work-item per sample (grid1/2/3) or one per run
 *                             of samples along x (grid1_runs/2_runs/3_runs, see below)
 *   -D RUN_CHUNK=n            samples along x of one work-item of the runs kernels
 *   -D HAS_FP64=0|1           the device does float64: build grid1_split (1D grids split into
 *                             cells and fractions in the kernel)
 *   -D RUN_LOCAL_GROUP=n      runs kernels: chunk arrays in local memory for groups of up to n
 *                             work-items (0: in private memory)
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

#include "real.cl"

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
 * Along a row (fixed y, z), the four corners of a lattice plane X (its y0/y1, z0/z1 corners)
 * blended over y and z (weights fade(y), fade(z)) leave a linear function of the x offset:
 *     S1(X) * xo + S0(X),   S1 = sum_c W_c gx_c,   S0 = sum_c W_c (gy_c yo_c + gz_c zo_c)
 * over the plane's corners c, with W_c the corner's y/z blend weight and yo, zo its offsets:
 * the "plane constants" (slope S1, offset S0), which depend on the plane and the row only.
 * A cell between planes X0 and X1 then has the constants
 *     A1 = S1(X0), A0 = S0(X0), D1 = S1(X1) - A1, D0 = (S0(X1) - S1(X1)) - A0
 * and a sample at fraction x is n = (A1 x + A0) + u (D1 x + D0) with u = fade(x): about nine
 * operations.
 *
 * The host cuts each row, per octave, into segments of samples sharing a cell, also cut at
 * chunk boundaries: seg_start lists every segment's first sample (then nx, per octave), and
 * chunk_first[o * (nchunks + 1) + c] is the first segment of chunk c in octave o; seg_of[i]
 * is sample i's segment within its chunk. Each octave takes one of three paths (bit o of the
 * masks; pyperlin_cl/runs.py):
 *   - `long_runs` (many samples a cell): segment by segment, the cell constants, then a plain
 *     loop over the segment's samples, which the compiler vectorises;
 *   - `coherent` (3 or more samples a cell): two vectorised passes over the chunk, the
 *     constants of every segment, then every sample from its segment's constants;
 *   - otherwise: the row's table of all 256 planes (a = P[X] takes 256 values), then every
 *     sample's two planes from it: half the planes of computing two per sample;
 *   - rows whose y or z corners are not neighbours in some octave (a period's wrap rows):
 *     in every octave the two passes or the row table, each plane's corners looked up one
 *     by one (no pairing, no cube table).
 * Measured here, sharing one plane between two neighbouring cells (a third pass) lost to
 * these: the passes' gathers from private arrays cost more than the plane they save.
 * Every path evaluates the very same expressions, so a sample's value depends only on its
 * cell, its row and its fraction, never on the path, a chunk or a tile: bitwise the same for
 * any tiling.
 *
 * Global sizes are rounded up to whole work-groups: work-items past the grid return at once.
 *
 * In 2D and 3D the x cells arrive hashed: c = P[x0] | (P[x1] << 8), the first lookup done on
 * the host (pyperlin_cl/runs.py: hashed_cells), for grids and point sets alike. In 3D, on
 * paired rows of the edge set, one entry of the cube table holds a plane's four corner codes.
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

INLINE int next_corner(int c0, int c1) { return c1 == ((c0 + 1) & 255); }

/* Whether a row is paired in every octave: its y cells (packed, one per octave, `stride`
 * apart) and its z cells (the y cells again in 2D) all have neighbouring corners. */
INLINE int rows_paired(__global const int *cy, int y_stride, __global const int *cz, int z_stride)
{
    int paired = 1;
    for (int o = 0; o < OCTAVES; ++o)
        paired &= next_corner(corner0(cy[o * y_stride]), corner1(cy[o * y_stride]))
                & next_corner(corner0(cz[o * z_stride]), corner1(cz[o * z_stride]));
    return paired;
}

/* Cell constants from the planes at X0 (a1, a0) and X1 (b1, b0); the one expression for them. */
#define DIFF_SLOPE(a1, b1) ((b1) - (a1))
#define DIFF_OFFSET(a0, b1, b0) (((b0) - (b1)) - (a0))

INLINE real along_x(real x, real A1, real A0, real D1, real D0)
{
    return (A1 * x + A0) + fade(x) * (D1 * x + D0);
}

/* What a 3D row (fixed y, z) shares in one octave: corner indices and, per corner
 * (y side, z side), its blend weight and that weight times its y and z offsets. */
typedef struct {
    int y0, y1, z0, z1;
    real w00, w10, w01, w11, wy00, wy10, wy01, wy11, wz00, wz10, wz01, wz11;
} row3_t;

INLINE row3_t row3(int cy, real y, int cz, real z)
{
    row3_t r;
    r.y0 = corner0(cy); r.y1 = corner1(cy); r.z0 = corner0(cz); r.z1 = corner1(cz);
    const real v = fade(y), w = fade(z), ym = y - (real)1, zm = z - (real)1;
    const real v0 = (real)1 - v, w0 = (real)1 - w;
    r.w00 = v0 * w0; r.w10 = v * w0; r.w01 = v0 * w; r.w11 = v * w;
    r.wy00 = r.w00 * y; r.wy10 = r.w10 * ym; r.wy01 = r.w01 * y; r.wy11 = r.w11 * ym;
    r.wz00 = r.w00 * z; r.wz10 = r.w10 * z; r.wz01 = r.w01 * zm; r.wz11 = r.w11 * zm;
    return r;
}

/* Plane constants of the plane whose hashed x is a = P[X] (3D: grad folded per P[P[X]+Y]+Z).
 * PAIRED: y1 = y0 + 1 and z1 = z0 + 1; then, for the edge set, one entry of `cube` holds the
 * codes of all four corners (the cube table below), else each corner is looked up. */
#if GRADIENTS_EDGES
#define CUBE_PARAM __global const int *cube
/* The plane from four corner codes e<y side><z side>, code at bit at<..> of its entry. */
INLINE void plane3_codes(const row3_t r, int e00, int at00, int e10, int at10, int e01, int at01, int e11, int at11,
                         real *slope, real *offset)
{
    *slope = (r.w00 * code_x(e00, at00) + r.w10 * code_x(e10, at10)) + (r.w01 * code_x(e01, at01) + r.w11 * code_x(e11, at11));
    *offset = ((r.wy00 * code_y(e00, at00) + r.wz00 * code_z(e00, at00)) + (r.wy10 * code_y(e10, at10) + r.wz10 * code_z(e10, at10)))
            + ((r.wy01 * code_y(e01, at01) + r.wz01 * code_z(e01, at01)) + (r.wy11 * code_y(e11, at11) + r.wz11 * code_z(e11, at11)));
}

INLINE void plane3(int a, const row3_t r, const int paired, __global const int *perm, GRAD_PARAM, CUBE_PARAM,
                   real *slope, real *offset)
{
    if (paired) {
        const int e = cube[(r.z0 << 9) + a + r.y0];
        plane3_codes(r, e, 0, e, 16, e, 8, e, 24, slope, offset);
    } else {
        const int b0 = LOW16(perm[a + r.y0]), b1 = LOW16(perm[a + r.y1]);
        plane3_codes(r, grad[b0 + r.z0], 0, grad[b1 + r.z0], 0, grad[b0 + r.z1], 0, grad[b1 + r.z1], 0, slope, offset);
    }
}
#else
#define CUBE_PARAM __global const int *cube
/* One y side's share of a plane's constants: its corners at z0 (gradient g0, weights w0,
 * wy0, wz0) and z1 (g1, ...). A plane is the sum of its two y sides' shares, so the row's
 * plane table can take them from per-row tables of all 256 partial hashes (PER_SIDE_TABLES). */
INLINE real side_slope(real w0, real w1, __global const real *g0, __global const real *g1)
{
    return w0 * g0[0] + w1 * g1[0];
}

INLINE real side_offset(real wy0, real wz0, real wy1, real wz1, __global const real *g0, __global const real *g1)
{
    return (wy0 * g0[1] + wz0 * g0[2]) + (wy1 * g1[1] + wz1 * g1[2]);
}

INLINE void plane3(int a, const row3_t r, const int paired, __global const int *perm, GRAD_PARAM, CUBE_PARAM,
                   real *slope, real *offset)
{
    const int p = perm[a + r.y0];
    const int b0 = LOW16(p), b1 = paired ? HIGH16(p) : LOW16(perm[a + r.y1]);
    __global const real *g00 = grad + 4 * (b0 + r.z0), *g10 = grad + 4 * (b1 + r.z0);
    __global const real *g01 = grad + 4 * (b0 + r.z1), *g11 = grad + 4 * (b1 + r.z1);
    *slope = side_slope(r.w00, r.w01, g00, g01) + side_slope(r.w10, r.w11, g10, g11);
    *offset = side_offset(r.wy00, r.wz00, r.wy01, r.wz01, g00, g01)
            + side_offset(r.wy10, r.wz10, r.wy11, r.wz11, g10, g11);
}
#endif

/* 2D rows: corner indices, per y side the blend weight and that weight times the y offset. */
typedef struct {
    int y0, y1;
    real w0, w1, wy0, wy1;
} row2_t;

INLINE row2_t row2(int cy, real y)
{
    row2_t r;
    r.y0 = corner0(cy); r.y1 = corner1(cy);
    const real v = fade(y);
    r.w0 = (real)1 - v; r.w1 = v; r.wy0 = r.w0 * y; r.wy1 = v * (y - (real)1);
    return r;
}

/* 2D plane constants, grad folded per P[X] + Y. */
INLINE void plane2(int a, const row2_t r, const int paired, GRAD_PARAM, real *slope, real *offset)
{
#if GRADIENTS_EDGES
    const int e0 = grad[a + r.y0], e1 = paired ? e0 : grad[a + r.y1];
    const int at = paired ? 8 : 0;
    *slope = r.w0 * code_x(e0, 0) + r.w1 * code_x(e1, at);
    *offset = r.wy0 * code_y(e0, 0) + r.wy1 * code_y(e1, at);
#else
    __global const real *g0 = grad + 2 * (a + r.y0), *g1 = grad + 2 * (a + r.y1);
    *slope = r.w0 * g0[0] + r.w1 * g1[0];
    *offset = r.wy0 * g0[1] + r.wy1 * g1[1];
#endif
}

/* 1D plane constants, grad folded per X: the gradient itself, no offset. */
INLINE void plane1(int X, GRAD_PARAM, real *slope, real *offset)
{
#if GRADIENTS_EDGES
    *slope = code_x(grad[X], 0);
#else
    *slope = grad[X];
#endif
    *offset = (real)0;
}

/* The cell constants A1, A0, D1, D0 of packed (hashed) cell cx from its two planes. */
#define CELL(PLANE, cx)                                                                         \
    real A1, A0, D1, D0;                                                                        \
    {                                                                                           \
        real b1_, b0_;                                                                          \
        PLANE(corner0(cx), &A1, &A0);                                                           \
        PLANE(corner1(cx), &b1_, &b0_);                                                         \
        D1 = DIFF_SLOPE(A1, b1_);                                                               \
        D0 = DIFF_OFFSET(A0, b1_, b0_);                                                         \
    }

/* Loops whose every iteration walks a chain of dependent table gathers: two iterations
 * interleaved hide part of the gathers' latency (measured: +35% here; four spill registers). */
#define GATHER_LOOP _Pragma("clang loop interleave_count(2)")
#define NO_PRAGMA

/* for i in [first, last): SETUP, then this octave's share of VALUE into row[i]. */
#define SAMPLE_LOOP(PRAGMA, first, last, SETUP, VALUE)                                          \
    {                                                                                           \
    const int i_first = (first), i_last = (last); /* read once: a countable loop vectorises */  \
    if (o == 0) {                                                                               \
        PRAGMA                                                                                  \
        for (int i = i_first; i < i_last; ++i) {                                                \
            SETUP;                                                                              \
            row[i] = (real)0 + weight * octave_value(VALUE);                                    \
        }                                                                                       \
    } else {                                                                                    \
        PRAGMA                                                                                  \
        for (int i = i_first; i < i_last; ++i) {                                                \
            SETUP;                                                                              \
            row[i] += weight * octave_value(VALUE);                                             \
        }                                                                                       \
    }                                                                                           \
    }

/* The plane constants of all 256 hashed x planes of this row (a = P[X] in 0..255; a
 * vectorised loop, over consecutive table entries), then every sample's cell constants from
 * its two planes (gathers from that private table). A row of 256 samples whose cells are a
 * cell or more apart needs up to 512 planes: the table halves the planes computed. */
#if RUN_CHUNK < 256
#error "the runs kernels keep a 256-entry plane table in their chunk arrays"
#endif
#define PER_ROW_TABLE(PLANE)                                                                    \
    {                                                                                           \
        for (int a = 0; a < 256; ++a) {                                                         \
            real s1, s0;                                                                        \
            PLANE(a, &s1, &s0);                                                                 \
            cA1[a] = s1;                                                                        \
            cA0[a] = s0;                                                                        \
        }                                                                                       \
        ROW_TABLE_SAMPLES                                                                       \
    }

/* Every sample's cell constants from the row's plane table in cA1 / cA0. */
#define ROW_TABLE_SAMPLES                                                                       \
    SAMPLE_LOOP(NO_PRAGMA, seg_start[s_begin], seg_start[s_end],                                \
                const int cx = cells[i];                                                        \
                const real a1 = cA1[corner0(cx)]; const real a0 = cA0[corner0(cx)];             \
                const real b1 = cA1[corner1(cx)]; const real b0 = cA0[corner1(cx)],             \
                along_x(fracs[i], a1, a0, DIFF_SLOPE(a1, b1), DIFF_OFFSET(a0, b1, b0)))

/* The 3D random-gradient set's row table, on paired rows: first each y side's share of a
 * plane for all 256 partial hashes b = P[P[X] + Y] (contiguous gradient rows b + z0 and
 * b + z1), then every plane as the sum of its two sides' shares (two gathers each from
 * those tables, where plane3 makes twelve from the gradient table): the same values. */
#define PER_SIDE_TABLES                                                                         \
    {                                                                                           \
        for (int b = 0; b < 256; ++b) {                                                         \
            __global const real *g0 = grad + 4 * (b + r.z0), *g1 = grad + 4 * (b + r.z1);       \
            cE1[b] = side_slope(r.w00, r.w01, g0, g1);                                          \
            cE0[b] = side_offset(r.wy00, r.wz00, r.wy01, r.wz01, g0, g1);                       \
            cD1[b] = side_slope(r.w10, r.w11, g0, g1);                                          \
            cD0[b] = side_offset(r.wy10, r.wz10, r.wy11, r.wz11, g0, g1);                       \
        }                                                                                       \
        for (int a = 0; a < 256; ++a) {                                                         \
            const int p = perm[a + r.y0];                                                       \
            const int b0 = LOW16(p), b1 = HIGH16(p);                                            \
            cA1[a] = cE1[b0] + cD1[b1];                                                         \
            cA0[a] = cE0[b0] + cD0[b1];                                                         \
        }                                                                                       \
        ROW_TABLE_SAMPLES                                                                       \
    }

/* Two passes over the chunk: the cell constants of every segment (one vectorised loop over
 * segments), then every sample from its segment's constants (one over samples). */
#define PER_SEGMENT(PLANE)                                                                      \
    {                                                                                           \
        GATHER_LOOP                                                                             \
        for (int s = s_begin; s < s_end; ++s) {                                                 \
            const int cx = cells[seg_start[s]];                                                 \
            CELL(PLANE, cx)                                                                     \
            cA1[s - s_begin] = A1;                                                              \
            cA0[s - s_begin] = A0;                                                              \
            cD1[s - s_begin] = D1;                                                              \
            cD0[s - s_begin] = D0;                                                              \
        }                                                                                       \
        SAMPLE_LOOP(NO_PRAGMA, seg_start[s_begin], seg_start[s_end], const int q = segs[i],     \
                    along_x(fracs[i], cA1[q], cA0[q], cD1[q], cD0[q]))                          \
    }

/* Segment by segment, for long segments: the cell constants once, then a plain loop over
 * the segment's samples, which the compiler vectorises. */
#define PER_LONG_SEGMENT(PLANE)                                                                 \
    for (int s = s_begin; s < s_end; ++s) {                                                     \
        const int start = seg_start[s], stop = seg_start[s + 1];                                \
        const int cx = cells[start];                                                            \
        CELL(PLANE, cx)                                                                         \
        SAMPLE_LOOP(NO_PRAGMA, start, stop, NO_PRAGMA, along_x(fracs[i], A1, A0, D1, D0))       \
    }

/* A paired row's octave: one of the three paths (see above). ROW_TABLE is the name of a
 * function-like macro without arguments, expanded only here: a path passed as text through
 * two macro levels would split at its commas. */
#define OCTAVE_PATHS(PAIRED_PLANE, ROW_TABLE)                                                   \
    if ((long_runs >> o) & 1)                                                                   \
        PER_LONG_SEGMENT(PAIRED_PLANE)                                                          \
    else if ((coherent >> o) & 1)                                                               \
        PER_SEGMENT(PAIRED_PLANE)                                                               \
    else                                                                                        \
        ROW_TABLE()

/* The octave loops are kept rolled. Unrolled, they measured no faster here (within the
 * machine's noise), and their per-octave copies of every path made PoCL's first compile of
 * an 8-octave kernel 2.9 s (0.4-1.1 s rolled; a one-line kernel's is 0.04-0.06 s).
 *
 * A row unpaired in some octave (a period's wrap rows) walks its own octave loop, in which
 * every plane comes from plane lookups that need no pairing: by segment where the octave is
 * coherent, else by the row's table. Its values are the same as the paths' (the same
 * expressions); the other rows' loop stays free of its lookups. */
#define UNPAIRED_ROW(ROW_SETUP, ANY_PLANE)                                                      \
    _Pragma("clang loop unroll(disable)")                                                       \
    for (int o = 0; o < OCTAVES; ++o) {                                                         \
        OCTAVE_SETUP                                                                            \
        ROW_SETUP;                                                                              \
        if ((coherent >> o) & 1)                                                                \
            PER_SEGMENT(ANY_PLANE)                                                              \
        else                                                                                    \
            PER_ROW_TABLE(ANY_PLANE)                                                            \
    }

#define PAIRED_ROW(ROW_SETUP, PAIRED_PLANE, ROW_TABLE)                                          \
    _Pragma("clang loop unroll(disable)")                                                       \
    for (int o = 0; o < OCTAVES; ++o) {                                                         \
        OCTAVE_SETUP                                                                            \
        ROW_SETUP;                                                                              \
        OCTAVE_PATHS(PAIRED_PLANE, ROW_TABLE)                                                   \
    }

/* A 2D or 3D row's octaves: the paired rows' loop where `paired` (every octave), else the
 * unpaired rows' loop. */
#define ROW_OCTAVES(paired, ROW_SETUP, PAIRED_PLANE, ANY_PLANE, ROW_TABLE)                      \
    if (paired) {                                                                               \
        PAIRED_ROW(ROW_SETUP, PAIRED_PLANE, ROW_TABLE)                                          \
    } else {                                                                                    \
        UNPAIRED_ROW(ROW_SETUP, ANY_PLANE)                                                      \
    }

/* The chunk arrays (cell constants of the segments, or the row's plane table). With
 * RUN_LOCAL_GROUP > 0 they live in local memory, one slice per work-item of a group of at
 * most that many: PoCL lays private arrays out per work-item of a group and gathers from
 * them with 64-bit addresses; from local memory the gathers take 32-bit offsets from one
 * base, which measured 9-15% faster here. Each work-item touches its own slice only. */
#if RUN_LOCAL_GROUP
#define CHUNK_ARRAY(name) __local real name##_[RUN_LOCAL_GROUP * RUN_CHUNK]; __local real *name = name##_ + slice;
#define CHUNK_SLICE                                                                             \
    const int slice = (int)(get_local_id(0) + get_local_size(0) *                               \
                            (get_local_id(1) + get_local_size(1) * get_local_id(2))) * RUN_CHUNK;
#else
#define CHUNK_ARRAY(name) real name[RUN_CHUNK];
#define CHUNK_SLICE
#endif
/* Four arrays; the random-gradient set's 3D row table needs two more (pyperlin_cl/runs.py:
 * chunk_arrays must agree). */
#if GRADIENTS_EDGES
#define CHUNK_CONSTANTS CHUNK_SLICE CHUNK_ARRAY(cA1) CHUNK_ARRAY(cA0) CHUNK_ARRAY(cD1) CHUNK_ARRAY(cD0)
#else
#define CHUNK_CONSTANTS CHUNK_SLICE CHUNK_ARRAY(cA1) CHUNK_ARRAY(cA0) CHUNK_ARRAY(cD1) CHUNK_ARRAY(cD0) \
    CHUNK_ARRAY(cE1) CHUNK_ARRAY(cE0)
#endif

#define OCTAVE_SETUP                                                                            \
    const real weight = weights[o];                                                             \
    __global const int *cells = cell_x + (long)o * nx;                                          \
    __global const real *fracs = frac_x + (long)o * nx;                                         \
    __global const int *segs = seg_of + (long)o * nx;                                           \
    const int s_begin = chunk_first[o * (nchunks + 1) + c];                                     \
    const int s_end = chunk_first[o * (nchunks + 1) + c + 1];

#define RUNS_ARGS                                                                               \
    const ulong coherent, const ulong long_runs,                                                  \
    __global const int *restrict chunk_first, __global const int *restrict seg_start,           \
    __global const int *restrict seg_of

__kernel void grid1_runs(__global real *restrict out, const int nx, const int nchunks, RUNS_ARGS,
                         __global const int *restrict cell_x, __global const real *restrict frac_x,
                         __global const int *restrict perm, GRAD_TABLE,
                         __global const real *restrict weights)
{
    const int c = get_global_id(0);
    if (c >= nchunks)
        return;
    __global real *row = out;
    CHUNK_CONSTANTS
#define PLANE1(X, s1, s0) plane1(X, grad, s1, s0)
#define ROW_TABLE1() PER_ROW_TABLE(PLANE1)
    PAIRED_ROW(NO_PRAGMA, PLANE1, ROW_TABLE1)
#undef ROW_TABLE1
#undef PLANE1
}

__kernel void grid2_runs(__global real *restrict out, const int nx, const int ny, const int nchunks, RUNS_ARGS,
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
#define PLANE2_PAIRED(a, s1, s0) plane2(a, r, 1, grad, s1, s0)
#define PLANE2_ANY(a, s1, s0) plane2(a, r, 0, grad, s1, s0)
#define ROW2 const row2_t r = row2(cell_y[o * ny + j], frac_y[o * ny + j])
#define ROW_TABLE2() PER_ROW_TABLE(PLANE2_PAIRED)
    ROW_OCTAVES(rows_paired(cell_y + j, ny, cell_y + j, ny), ROW2, PLANE2_PAIRED, PLANE2_ANY, ROW_TABLE2)
#undef ROW_TABLE2
#undef ROW2
#undef PLANE2_PAIRED
#undef PLANE2_ANY
}

__kernel void grid3_runs(__global real *restrict out, const int nx, const int ny, const int nz, const int nchunks,
                         RUNS_ARGS,
                         __global const int *restrict cell_x, __global const real *restrict frac_x,
                         __global const int *restrict cell_y, __global const real *restrict frac_y,
                         __global const int *restrict cell_z, __global const real *restrict frac_z,
                         __global const int *restrict perm, GRAD_TABLE, __global const int *restrict cube,
                         __global const real *restrict weights)
{
    const int c = get_global_id(0), j = get_global_id(1), k = get_global_id(2);
    if (c >= nchunks || j >= ny || k >= nz)
        return;
    __global real *row = out + ((long)k * ny + j) * nx;
    CHUNK_CONSTANTS
#define PLANE3_PAIRED(a, s1, s0) plane3(a, r, 1, perm, grad, cube, s1, s0)
#define PLANE3_ANY(a, s1, s0) plane3(a, r, 0, perm, grad, cube, s1, s0)
#define ROW3 const row3_t r = row3(cell_y[o * ny + j], frac_y[o * ny + j], cell_z[o * nz + k], frac_z[o * nz + k])
#if GRADIENTS_EDGES
#define ROW_TABLE3() PER_ROW_TABLE(PLANE3_PAIRED)
#else
#define ROW_TABLE3() PER_SIDE_TABLES
#endif
    ROW_OCTAVES(rows_paired(cell_y + j, ny, cell_z + k, nz), ROW3, PLANE3_PAIRED, PLANE3_ANY, ROW_TABLE3)
#undef ROW_TABLE3
#undef ROW3
#undef PLANE3_PAIRED
#undef PLANE3_ANY
}

#endif /* GRID_RUNS */

/* ---- point sets: cells and fractions laid out [octave][axis][point] ----
 *
 * A point is evaluated with the arithmetic of this program's grid kernels (and their
 * tables), so at() and grid() of one Noise give bitwise the same value at the same
 * coordinates, whichever grid implementation it uses. */

#if GRID_RUNS
#define POINT_TABLES __global const int *perm, GRAD_PARAM, CUBE_PARAM

INLINE real point1(int cx, real x, POINT_TABLES)
{
#define PLANE1(X, s1, s0) plane1(X, grad, s1, s0)
    CELL(PLANE1, cx)
#undef PLANE1
    return along_x(x, A1, A0, D1, D0);
}

INLINE real point2(int cx, int cy, real x, real y, POINT_TABLES)
{
    const row2_t r = row2(cy, y);
#define PLANE2_ANY(a, s1, s0) plane2(a, r, 0, grad, s1, s0)
    CELL(PLANE2_ANY, cx)
#undef PLANE2_ANY
    return along_x(x, A1, A0, D1, D0);
}

INLINE real point3(int cx, int cy, int cz, real x, real y, real z, POINT_TABLES)
{
    const row3_t r = row3(cy, y, cz, z);
#define PLANE3_ANY(a, s1, s0) plane3(a, r, 0, perm, grad, cube, s1, s0)
    CELL(PLANE3_ANY, cx)
#undef PLANE3_ANY
    return along_x(x, A1, A0, D1, D0);
}
#else
#define POINT_TABLES __global const uchar *perm, __global const real *grad, __global const int *cube
INLINE real point1(int cx, real x, POINT_TABLES) { return noise1(cx, x, perm, grad); }
INLINE real point2(int cx, int cy, real x, real y, POINT_TABLES) { return noise2(cx, cy, x, y, perm, grad); }
INLINE real point3(int cx, int cy, int cz, real x, real y, real z, POINT_TABLES)
{
    return noise3(cx, cy, cz, x, y, z, perm, grad);
}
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
            value = point1(cells[base], fracs[base], perm, grad, cube);
        else if (dim == 2)
            value = point2(cells[base], cells[base + n], fracs[base], fracs[base + n], perm, grad, cube);
        else
            value = point3(cells[base], cells[base + n], cells[base + 2 * n],
                           fracs[base], fracs[base + n], fracs[base + 2 * n], perm, grad, cube);
        acc += weights[o] * octave_value(value);
    }
    out[p] = acc;
}


#if HAS_FP64
#if !REAL_DOUBLE
#pragma OPENCL EXTENSION cl_khr_fp64 : enable
#endif

/* ---- 1D grids, split into cell and fraction in the kernel ----
 *
 * A 1D grid's per-sample lattice tables would be as large as the grid itself, and building
 * them on the host would cost far more than the noise. Here sample i sits at
 * origin + (start + i) * step, octave o at frequency[o] times that, and the kernel splits it
 * in float64 with the host's very operations (pyperlin_cl/lattice.py: no contraction, an
 * exact floor and modulo), so the values are bitwise those of the table path. The host uses
 * it while every scaled coordinate stays below 2^51 in magnitude, where floor through a
 * 64-bit integer is exact. modulus[o] is the octave's period, or 256 without one.
 */

/* floor(c) for |c| < 2^52, through an integer conversion (floor() is a library call here,
 * which would keep the loop over work-items from being vectorised). */
INLINE double floor_small(double c)
{
    const double t = (double)(long)c;
    return t > c ? t - 1.0 : t;
}

/* The packed cell and the fraction of sample `index` in the octave of frequency f and modulus m,
 * with no contraction (the host's rounding, operation for operation). */
INLINE int split_sample(double origin, double step, double index, int octave, double f, double m, double *fraction)
{
#pragma OPENCL FP_CONTRACT OFF
    const double base = origin + index * step;
    const double c = octave == 0 ? base : f * base;
    const double cell = floor_small(c);
    /* cell mod m in [0, m): for |cell| < 2^51 the quotient never rounds across an integer
     * (its ulp is below 1/(2m)), and the product and difference are exact integers. */
    const double x0 = cell - floor_small(cell / m) * m;
    const double x1 = x0 + 1.0 == m ? 0.0 : x0 + 1.0;
    *fraction = c - cell;
    return ((int)x0 & 255) | (((int)x1 & 255) << 8);
}

__kernel void grid1_split(__global real *out, const long nx, const long start, const double origin,
                          const double step, __global const double *frequency, __global const double *modulus,
                          POINT_TABLES, __global const real *weights)
{
    const long i = get_global_id(0);
    if (i >= nx)
        return;
    const double index = (double)(start + i);
    real acc = (real)0;
#pragma unroll
    for (int o = 0; o < OCTAVES; ++o) {
        double fraction;
        const int packed = split_sample(origin, step, index, o, frequency[o], modulus[o], &fraction);
        acc += weights[o] * octave_value(point1(packed, (real)fraction, perm, grad, cube));
    }
    out[i] = acc;
}
#endif /* HAS_FP64 */
