/*
 * The arithmetic of the runs kernels (runs.cl) and of their point sets (points.cl): lattice
 * planes blended over a row, and the cell constants of a sample's cell.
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
 * In 2D and 3D the x cells arrive hashed: c = P[x0] | (P[x1] << 8), the first lookup done on
 * the host (pyperlin_cl/engine/runs_tables.py: hashed_cells), for grids and point sets alike. In 3D, on
 * paired rows of the edge set, one entry of the cube table holds a plane's four corner codes.
 *
 * Tables (pyperlin_cl/engine/runs_tables.py): entries are pairs, so that the corners at Y and Y+1 (or Z
 * and Z+1) cost one load. perm[i] = P[i] | P[i+1] << 16. grad is folded per partial hash,
 * the last lookups done: for the edge set a 6-bit code per corner, gx | gy << 2 | gz << 4 in
 * 2-bit two's complement, paired as code[i] | code[i+1] << 8; for the random set
 * the gradient values (3D rows padded to 4). A row is "paired" when y1 = y0 + 1 and
 * z1 = z0 + 1 (mod 256): always without a period, all but the wrap rows with one; unpaired
 * rows read the low halves only, and get the same values.
 *
 * Helpers take their table pointers without restrict (the kernels' own parameters have it):
 * on inlined helpers it would leave noalias scope intrinsics that some OpenCL
 * implementations, such as Oclgrind, cannot run.
 */

#ifndef PYPERLIN_RUNS_PLANES_CL
#define PYPERLIN_RUNS_PLANES_CL

#include "common.cl"

/* The halves of a paired perm entry: P[i] and P[i + 1]. */
INLINE int low16(int p) { return p & 0xFFFF; }
INLINE int high16(int p) { return p >> 16; }

#if GRADIENTS_EDGES
/* Component of the code at bit `at` of entry e (at = 0: the entry's own corner, 8: the next):
 * 2-bit two's complement fields, sign-extended by shifting them to the top and back. */
INLINE real code_field(int e, int shift) { return (real)(as_int(as_uint(e) << shift) >> 30); }
INLINE real code_x(int e, int at) { return code_field(e, 30 - at); }
INLINE real code_y(int e, int at) { return code_field(e, 28 - at); }
INLINE real code_z(int e, int at) { return code_field(e, 26 - at); }
#endif

/* What a 3D row (fixed y, z) shares in one octave: corner indices and, per corner
 * (y side, z side), its blend weight and that weight times its y and z offsets. */
typedef struct {
    int y0, y1, z0, z1;
    real w00, w10, w01, w11, wy00, wy10, wy01, wy11, wz00, wz10, wz01, wz11;
} row3_t;

INLINE row3_t row3(int cy, real y, int cz, real z)
{
    row3_t r;
    r.y0 = cell_lo(cy); r.y1 = cell_hi(cy); r.z0 = cell_lo(cz); r.z1 = cell_hi(cz);
    const real v = fade(y), w = fade(z), ym = y - (real)1, zm = z - (real)1;
    const real v0 = (real)1 - v, w0 = (real)1 - w;
    r.w00 = v0 * w0; r.w10 = v * w0; r.w01 = v0 * w; r.w11 = v * w;
    r.wy00 = r.w00 * y; r.wy10 = r.w10 * ym; r.wy01 = r.w01 * y; r.wy11 = r.w11 * ym;
    r.wz00 = r.w00 * z; r.wz10 = r.w10 * z; r.wz01 = r.w01 * zm; r.wz11 = r.w11 * zm;
    return r;
}

/* What a 2D row shares in one octave: corner indices, per y side the blend weight and that
 * weight times the y offset. */
typedef struct {
    int y0, y1;
    real w0, w1, wy0, wy1;
} row2_t;

INLINE row2_t row2(int cy, real y)
{
    row2_t r;
    r.y0 = cell_lo(cy); r.y1 = cell_hi(cy);
    const real v = fade(y);
    r.w0 = (real)1 - v; r.w1 = v; r.wy0 = r.w0 * y; r.wy1 = v * (y - (real)1);
    return r;
}

/* 3D plane constants of the plane whose hashed x is a = P[X] (grad folded per P[P[X]+Y]+Z).
 * paired: y1 = y0 + 1 and z1 = z0 + 1; then, for the edge set, one entry of `cube` holds the
 * codes of all four corners, else each corner is looked up. */
#if GRADIENTS_EDGES
/* The plane from four corner codes e<y side><z side>, code at bit at<..> of its entry. */
INLINE void plane3_codes(const row3_t r, int e00, int at00, int e10, int at10, int e01, int at01, int e11, int at11,
                         real *slope, real *offset)
{
    *slope = (r.w00 * code_x(e00, at00) + r.w10 * code_x(e10, at10))
           + (r.w01 * code_x(e01, at01) + r.w11 * code_x(e11, at11));
    *offset = ((r.wy00 * code_y(e00, at00) + r.wz00 * code_z(e00, at00))
               + (r.wy10 * code_y(e10, at10) + r.wz10 * code_z(e10, at10)))
            + ((r.wy01 * code_y(e01, at01) + r.wz01 * code_z(e01, at01))
               + (r.wy11 * code_y(e11, at11) + r.wz11 * code_z(e11, at11)));
}

INLINE void plane3(int a, const row3_t r, const int paired, __global const int *perm, __global const GRAD_T *grad,
                   __global const int *cube, real *slope, real *offset)
{
    if (paired) {
        const int e = cube[(r.z0 << 9) + a + r.y0];
        plane3_codes(r, e, 0, e, 16, e, 8, e, 24, slope, offset);
    } else {
        const int b0 = low16(perm[a + r.y0]), b1 = low16(perm[a + r.y1]);
        plane3_codes(r, grad[b0 + r.z0], 0, grad[b1 + r.z0], 0, grad[b0 + r.z1], 0, grad[b1 + r.z1], 0, slope, offset);
    }
}
#else
/* One y side's share of a plane's constants: its corners at z0 (gradient g0, weights w0,
 * wy0, wz0) and z1 (g1, ...). A plane is the sum of its two y sides' shares, so the row's
 * plane table can take them from per-row tables of all 256 partial hashes (runs_rows.cl:
 * per_side_tables). */
INLINE real side_slope(real w0, real w1, __global const real *g0, __global const real *g1)
{
    return w0 * g0[0] + w1 * g1[0];
}

INLINE real side_offset(real wy0, real wz0, real wy1, real wz1, __global const real *g0, __global const real *g1)
{
    return (wy0 * g0[1] + wz0 * g0[2]) + (wy1 * g1[1] + wz1 * g1[2]);
}

INLINE void plane3(int a, const row3_t r, const int paired, __global const int *perm, __global const GRAD_T *grad,
                   __global const int *cube, real *slope, real *offset)
{
    const int p = perm[a + r.y0];
    const int b0 = low16(p), b1 = paired ? high16(p) : low16(perm[a + r.y1]);
    __global const real *g00 = grad + 4 * (b0 + r.z0), *g10 = grad + 4 * (b1 + r.z0);
    __global const real *g01 = grad + 4 * (b0 + r.z1), *g11 = grad + 4 * (b1 + r.z1);
    *slope = side_slope(r.w00, r.w01, g00, g01) + side_slope(r.w10, r.w11, g10, g11);
    *offset = side_offset(r.wy00, r.wz00, r.wy01, r.wz01, g00, g01)
            + side_offset(r.wy10, r.wz10, r.wy11, r.wz11, g10, g11);
}
#endif

/* 2D plane constants, grad folded per P[X] + Y. */
INLINE void plane2(int a, const row2_t r, const int paired, __global const GRAD_T *grad, real *slope, real *offset)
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
INLINE void plane1(int X, __global const GRAD_T *grad, real *slope, real *offset)
{
#if GRADIENTS_EDGES
    *slope = code_x(grad[X], 0);
#else
    *slope = grad[X];
#endif
    *offset = (real)0;
}

/* The planes of one row in one octave: what plane() reads to give any plane's constants.
 * The kernels build it with a constant dim and paired, so that after inlining each keeps
 * only its own plane function. Members a dimension does not read are zero. */
typedef struct {
    int dim, paired;
    row2_t r2;
    row3_t r3;
    __global const int *perm;
    __global const GRAD_T *grad;
    __global const int *cube;
} planes_t;

INLINE planes_t planes1(__global const GRAD_T *grad)
{
    planes_t p = {0};
    p.dim = 1; p.paired = 1; p.grad = grad;
    return p;
}

INLINE planes_t planes2(const row2_t r, const int paired, __global const GRAD_T *grad)
{
    planes_t p = {0};
    p.dim = 2; p.paired = paired; p.r2 = r; p.grad = grad;
    return p;
}

INLINE planes_t planes3(const row3_t r, const int paired, __global const int *perm, __global const GRAD_T *grad,
                        __global const int *cube)
{
    planes_t p = {0};
    p.dim = 3; p.paired = paired; p.r3 = r; p.perm = perm; p.grad = grad; p.cube = cube;
    return p;
}

/* The constants of the plane whose (hashed) x is a. */
INLINE void plane(const planes_t p, int a, real *slope, real *offset)
{
    if (p.dim == 1)
        plane1(a, p.grad, slope, offset);
    else if (p.dim == 2)
        plane2(a, p.r2, p.paired, p.grad, slope, offset);
    else
        plane3(a, p.r3, p.paired, p.perm, p.grad, p.cube, slope, offset);
}

/* Cell constants from the planes at X0 (a1, a0) and X1 (b1, b0); the one expression for them. */
INLINE real diff_slope(real a1, real b1) { return b1 - a1; }
INLINE real diff_offset(real a0, real b1, real b0) { return (b0 - b1) - a0; }

/* The constants of one lattice cell. */
typedef struct {
    real A1, A0, D1, D0;
} cell_t;

/* The constants of packed (hashed) cell cx, from its two planes. */
INLINE cell_t cell_constants(const planes_t p, int cx)
{
    cell_t k;
    real b1, b0;
    plane(p, cell_lo(cx), &k.A1, &k.A0);
    plane(p, cell_hi(cx), &b1, &b0);
    k.D1 = diff_slope(k.A1, b1);
    k.D0 = diff_offset(k.A0, b1, b0);
    return k;
}

/* The noise at fraction x of a cell with constants A1, A0, D1, D0. */
INLINE real along_x(real x, real A1, real A0, real D1, real D0)
{
    return (A1 * x + A0) + fade(x) * (D1 * x + D0);
}

#endif /* PYPERLIN_RUNS_PLANES_CL */
