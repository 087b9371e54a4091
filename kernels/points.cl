/*
 * Point sets: cells and fractions laid out [octave][axis][point].
 *
 * A point is evaluated with the arithmetic of this program's grid kernels (and their
 * tables), so at() and grid() of one Noise give bitwise the same value at the same
 * coordinates, whichever grid implementation it uses. cube is read by the runs kernels'
 * 3D edge set only (a placeholder elsewhere).
 */

#ifndef PYPERLIN_POINTS_CL
#define PYPERLIN_POINTS_CL

#include "common.cl"
#if GRID_RUNS
#include "runs_planes.cl"
#if DERIVATIVES
#include "runs_fields.cl"
#endif
#endif

#if GRID_RUNS
/* Whether every row of a point is paired (runs_planes.cl: y1 = y0 + 1 and z1 = z0 + 1, mod 256):
 * so when cells wrap at 256 on every axis in every octave (-D SPLIT_MOD256=1: no period, or
 * 256), and then a 3D plane's four edge codes are one load of the cube table. Else each
 * point reads its corners one by one (the same values). */
#if defined(SPLIT_MOD256) && SPLIT_MOD256
#define POINT_ROWS_PAIRED 1
#else
#define POINT_ROWS_PAIRED 0
#endif

INLINE real point1(int cx, real x, __global const PERM_T *perm, __global const GRAD_T *grad, __global const int *cube)
{
    const cell_t k = cell_constants(planes1(grad), cx);
    return along_x(x, k.A1, k.A0, k.D1, k.D0);
}

INLINE real point2(int cx, int cy, real x, real y,
                   __global const PERM_T *perm, __global const GRAD_T *grad, __global const int *cube)
{
    const cell_t k = cell_constants(planes2(row2(cy, y), POINT_ROWS_PAIRED, grad), cx);
    return along_x(x, k.A1, k.A0, k.D1, k.D0);
}

INLINE real point3(int cx, int cy, int cz, real x, real y, real z,
                   __global const PERM_T *perm, __global const GRAD_T *grad, __global const int *cube)
{
    const cell_t k = cell_constants(planes3(row3(cy, y, cz, z), POINT_ROWS_PAIRED, perm, grad, cube), cx);
    return along_x(x, k.A1, k.A0, k.D1, k.D0);
}

#if DERIVATIVES
/* A point's jet in one octave: its components (the value, then the derivatives of
 * runs_fields.cl, in the output layout's order, which store_jet stores) from the fields of its
 * row, unpaired as point3 reads it; so the point kernels sum and store them as the direct ones. */
INLINE jet point_jet(const int dim, const fields_t fields, const int cx, const real x)
{
    field_cells_t k;
    field_cells(&k, dim, fields, cx);
    real c[COMPONENTS_MAX];
    sample_components(dim, x, k, c);
    jet j = jet_zero();
    j.v = c[0];
    j.dx = c[1];
    if (dim >= 2)
        j.dy = c[2];
    if (dim == 3)
        j.dz = c[3];
#if DERIVATIVES > 1
    j.dxx = c[dim + 1];
    if (dim >= 2)
        j.dyy = c[dim + 2];
    if (dim == 2)
        j.dxy = c[5];
    if (dim == 3) {
        j.dzz = c[6];
        j.dxy = c[7];
        j.dxz = c[8];
        j.dyz = c[9];
    }
#endif
    return j;
}

INLINE jet point1_d(int cx, real x, __global const PERM_T *perm, __global const GRAD_T *grad, __global const int *cube)
{
    return point_jet(1, fields1(grad), cx, x);
}

INLINE jet point2_d(int cx, int cy, real x, real y,
                    __global const PERM_T *perm, __global const GRAD_T *grad, __global const int *cube)
{
    return point_jet(2, fields2(cy, y, POINT_ROWS_PAIRED, grad), cx, x);
}

INLINE jet point3_d(int cx, int cy, int cz, real x, real y, real z,
                    __global const PERM_T *perm, __global const GRAD_T *grad, __global const int *cube)
{
    return point_jet(3, fields3(cy, y, cz, z, POINT_ROWS_PAIRED, perm, grad, cube), cx, x);
}
#endif /* DERIVATIVES */
#else
/* The direct builds' points: common.cl's noise and jets (cube unread); the jets' value is the
 * noise's. */
#define point1(cx, x, perm, grad, cube) noise1(cx, x, perm, grad)
#define point2(cx, cy, x, y, perm, grad, cube) noise2(cx, cy, x, y, perm, grad)
#define point3(cx, cy, cz, x, y, z, perm, grad, cube) noise3(cx, cy, cz, x, y, z, perm, grad)
#define point1_d(cx, x, perm, grad, cube) noise1_d(cx, x, perm, grad)
#define point2_d(cx, cy, x, y, perm, grad, cube) noise2_d(cx, cy, x, y, perm, grad)
#define point3_d(cx, cy, cz, x, y, z, perm, grad, cube) noise3_d(cx, cy, cz, x, y, z, perm, grad)
#endif

/* The fractal sum a point kernel accumulates: a value, or (-D DERIVATIVES=1|2) a jet whose
 * components it stores component-major over the launch's n points (common.cl, store_jet). */
#if DERIVATIVES
#define POINT_SUM jet
#define POINT_SUM_ZERO jet_zero()
#define POINT1 point1_d
#define POINT2 point2_d
#define POINT3 point3_d
#define ADD_OCTAVE(sum, value, o) add_octave_jet(&(sum), &signal, (value), weights, (o))
#define STORE_POINT(out, n, p, dim, sum) store_jet((out), (n), (p), (dim), (sum))
#else
#define POINT_SUM real
#define POINT_SUM_ZERO ((real)0)
#define POINT1 point1
#define POINT2 point2
#define POINT3 point3
#define ADD_OCTAVE(sum, value, o) accumulate(&(sum), &signal, (o), (value), weights)
#define STORE_POINT(out, n, p, dim, sum) ((out)[p] = (sum))
#endif

__kernel void points(__global real *out, const long n, const int dim,
                     __global const int *cells, __global const real *fracs,
                     __global const PERM_T *perm, __global const GRAD_T *grad, __global const int *cube,
                     __global const real *weights)
{
    const long p = get_global_id(0);
    if (p >= n)
        return;
    POINT_SUM acc = POINT_SUM_ZERO;
    POINT_SUM signal = POINT_SUM_ZERO;  /* the ridged sum's previous octave (ADD_OCTAVE) */
    for (int o = 0; o < OCTAVES; ++o) {
        const long base = (long)o * dim * n + p;
        POINT_SUM value;
        if (dim == 1)
            value = POINT1(cells[base], fracs[base], perm, grad, cube);
        else if (dim == 2)
            value = POINT2(cells[base], cells[base + n], fracs[base], fracs[base + n], perm, grad, cube);
        else
            value = POINT3(cells[base], cells[base + n], cells[base + 2 * n],
                           fracs[base], fracs[base + n], fracs[base + 2 * n], perm, grad, cube);
        ADD_OCTAVE(acc, value, o);
    }
    STORE_POINT(out, n, p, dim, acc);
}

#endif /* PYPERLIN_POINTS_CL */
