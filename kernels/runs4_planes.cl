/*
 * The plane constants of 4D rows (the runs kernels, runs4.cl, and their point sets, points4.cl).
 *
 * Along a row (fixed y, z, w) the eight corners of lattice plane X (its y, z and w sides)
 * blended over y, z and w leave a linear function of the x offset, as in 3D
 * (runs_planes.cl): slope S1 = sum_c W_c gx_c, offset S0 = sum_c W_c (gy_c yo_c + gz_c zo_c +
 * gw_c wo_c), W_c the corner's y/z/w blend weight. A cell between planes X0 and X1 then takes
 * the cell constants and along_x() of runs_planes.cl.
 *
 * Tables (pyperlin_cl/engine/runs_tables_4d.py): x cells arrive hashed (P[x0] | P[x1] << 8), perm
 * is the paired permutation of the 3D kernels (P[i] | P[i+1] << 16), and grad is folded per
 * partial hash P[P[P[X]+Y]+Z]+W (0..511): for the edge set the code
 * gx | gy << 2 | gz << 4 | gw << 6 of edge P[idx] & 31 (2-bit two's complement fields), paired
 * with the next entry's code in bits 8..15; for the random set G4[idx] (4 reals).
 */

#ifndef PYPERLIN_RUNS4_PLANES_CL
#define PYPERLIN_RUNS4_PLANES_CL

#include "runs_planes.cl"

/* What a 4D row shares in one octave: corner indices and, per corner c (bit 0: y side,
 * bit 1: z side, bit 2: w side), its blend weight and that weight times its y, z, w offsets. */
typedef struct {
    int y0, y1, z0, z1, w0, w1;
    real W[8], WY[8], WZ[8], WW[8];
} row4_t;

INLINE row4_t row4(int cy, real y, int cz, real z, int cw, real w)
{
    row4_t r;
    r.y0 = cell_lo(cy); r.y1 = cell_hi(cy); r.z0 = cell_lo(cz); r.z1 = cell_hi(cz);
    r.w0 = cell_lo(cw); r.w1 = cell_hi(cw);
    const real v = fade(y), t = fade(z), s = fade(w);
    const real vy[2] = {(real)1 - v, v}, vz[2] = {(real)1 - t, t}, vw[2] = {(real)1 - s, s};
    const real oy[2] = {y, y - (real)1}, oz[2] = {z, z - (real)1}, ow[2] = {w, w - (real)1};
#pragma unroll
    for (int c = 0; c < 8; ++c) {
        const int j = c & 1, k = (c >> 1) & 1, l = c >> 2;
        r.W[c] = (vy[j] * vz[k]) * vw[l];
        r.WY[c] = r.W[c] * oy[j];
        r.WZ[c] = r.W[c] * oz[k];
        r.WW[c] = r.W[c] * ow[l];
    }
    return r;
}

/* The constants of the plane whose hashed x is a = P[X]. paired: y1 = y0 + 1, z1 = z0 + 1 and
 * w1 = w0 + 1 (mod 256), so that one paired entry gives both y (or z, or w) corners: 7 loads
 * rather than 14; otherwise each corner is looked up. Both give the same values. */
INLINE void plane4(int a, const row4_t r, const int paired, __global const int *perm, __global const GRAD_T *grad,
                   real *slope, real *offset)
{
    int c[4];
    if (paired) {
        const int p = perm[a + r.y0];
        const int q0 = perm[low16(p) + r.z0], q1 = perm[high16(p) + r.z0];
        c[0] = low16(q0); c[2] = high16(q0); c[1] = low16(q1); c[3] = high16(q1);
    } else {
        const int b0 = low16(perm[a + r.y0]), b1 = low16(perm[a + r.y1]);
        c[0] = low16(perm[b0 + r.z0]); c[1] = low16(perm[b1 + r.z0]);
        c[2] = low16(perm[b0 + r.z1]); c[3] = low16(perm[b1 + r.z1]);
    }
    real gx[8], rest[8];
#pragma unroll
    for (int q = 0; q < 8; ++q) {
        const int w_side = q >> 2;
#if GRADIENTS_EDGES
        /* grad[i] = code[i] | code[i + 1] << 8: on paired rows the w1 corner's code is the
         * second of the w0 corner's entry */
        const int e = paired ? grad[c[q & 3] + r.w0] : grad[c[q & 3] + (w_side ? r.w1 : r.w0)];
        const int at = paired && w_side ? 8 : 0;
        gx[q] = r.W[q] * code_field(e, 30 - at);
        rest[q] = (r.WY[q] * code_field(e, 28 - at) + r.WZ[q] * code_field(e, 26 - at))
                + r.WW[q] * code_field(e, 24 - at);
#else
        __global const real *g = grad + 4 * (c[q & 3] + (w_side ? r.w1 : r.w0));
        gx[q] = r.W[q] * g[0];
        rest[q] = (r.WY[q] * g[1] + r.WZ[q] * g[2]) + r.WW[q] * g[3];
#endif
    }
    *slope = ((gx[0] + gx[1]) + (gx[2] + gx[3])) + ((gx[4] + gx[5]) + (gx[6] + gx[7]));
    *offset = ((rest[0] + rest[1]) + (rest[2] + rest[3])) + ((rest[4] + rest[5]) + (rest[6] + rest[7]));
}

/* The constants of packed (hashed) cell cx of a 4D row, from its two planes. */
INLINE cell_t cell_constants4(const row4_t r, const int paired, int cx, __global const int *perm,
                              __global const GRAD_T *grad)
{
    cell_t k;
    real b1, b0;
    plane4(cell_lo(cx), r, paired, perm, grad, &k.A1, &k.A0);
    plane4(cell_hi(cx), r, paired, perm, grad, &b1, &b0);
    k.D1 = diff_slope(k.A1, b1);
    k.D0 = diff_offset(k.A0, b1, b0);
    return k;
}

#endif /* PYPERLIN_RUNS4_PLANES_CL */
