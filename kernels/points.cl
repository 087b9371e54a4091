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
#endif

#if GRID_RUNS
INLINE real point1(int cx, real x, __global const PERM_T *perm, __global const GRAD_T *grad, __global const int *cube)
{
    const cell_t k = cell_constants(planes1(grad), cx);
    return along_x(x, k.A1, k.A0, k.D1, k.D0);
}

INLINE real point2(int cx, int cy, real x, real y,
                   __global const PERM_T *perm, __global const GRAD_T *grad, __global const int *cube)
{
    const cell_t k = cell_constants(planes2(row2(cy, y), 0, grad), cx);
    return along_x(x, k.A1, k.A0, k.D1, k.D0);
}

INLINE real point3(int cx, int cy, int cz, real x, real y, real z,
                   __global const PERM_T *perm, __global const GRAD_T *grad, __global const int *cube)
{
    const cell_t k = cell_constants(planes3(row3(cy, y, cz, z), 0, perm, grad, cube), cx);
    return along_x(x, k.A1, k.A0, k.D1, k.D0);
}
#else
INLINE real point1(int cx, real x, __global const PERM_T *perm, __global const GRAD_T *grad, __global const int *cube)
{
    return noise1(cx, x, perm, grad);
}

INLINE real point2(int cx, int cy, real x, real y,
                   __global const PERM_T *perm, __global const GRAD_T *grad, __global const int *cube)
{
    return noise2(cx, cy, x, y, perm, grad);
}

INLINE real point3(int cx, int cy, int cz, real x, real y, real z,
                   __global const PERM_T *perm, __global const GRAD_T *grad, __global const int *cube)
{
    return noise3(cx, cy, cz, x, y, z, perm, grad);
}
#endif

__kernel void points(__global real *out, const long n, const int dim,
                     __global const int *cells, __global const real *fracs,
                     __global const PERM_T *perm, __global const GRAD_T *grad, __global const int *cube,
                     __global const real *weights)
{
    const long p = get_global_id(0);
    if (p >= n)
        return;
    real acc = (real)0, signal = (real)0;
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
        accumulate(&acc, &signal, o, value, weights);
    }
    out[p] = acc;
}

#endif /* PYPERLIN_POINTS_CL */
