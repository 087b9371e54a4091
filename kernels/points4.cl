/*
 * 4D point sets, with the arithmetic of this program's 4D grid kernels (so that at() and
 * grid() agree bitwise): noise4() (noise4.cl) for the direct kernels, the plane constants of
 * runs4_planes.cl for the runs kernels (x cells hashed once, as their grids read them).
 *
 *   points4                   cells and fractions split on the host, laid out
 *                             [octave][axis][point] (points.cl's layout with dim = 4)
 *   points4_split_{f32,f64}   (-D HAS_FP64=1) the caller's points split in the kernel with the
 *                             host's operations (points_split.cl), any element strides
 */

#ifndef PYPERLIN_POINTS4_CL
#define PYPERLIN_POINTS4_CL

#include "common.cl"
#if GRID_RUNS
#include "runs4_planes.cl"
#else
#include "noise4.cl"
#endif

INLINE real point4(int cx, int cy, int cz, int cw, real x, real y, real z, real w,
                   __global const PERM_T *perm, __global const GRAD_T *grad)
{
#if GRID_RUNS
    const cell_t k = cell_constants4(row4(cy, y, cz, z, cw, w), 0, cx, perm, grad);
    return along_x(x, k.A1, k.A0, k.D1, k.D0);
#else
    return noise4(cx, cy, cz, cw, x, y, z, w, perm, grad);
#endif
}

__kernel void points4(__global real *out, const long n, __global const int *cells, __global const real *fracs,
                      __global const PERM_T *perm, __global const GRAD_T *grad, __global const int *cube,
                      __global const real *weights)
{
    const long p = get_global_id(0);
    if (p >= n)
        return;
    real acc = (real)0, signal = (real)0;
    for (int o = 0; o < OCTAVES; ++o) {
        const long base = (long)o * 4 * n + p;
        accumulate(&acc, &signal, o, point4(cells[base], cells[base + n], cells[base + 2 * n], cells[base + 3 * n],
                                            fracs[base], fracs[base + n], fracs[base + 2 * n],
                                            fracs[base + 3 * n], perm, grad), weights);
    }
    out[p] = acc;
}

#if HAS_FP64
#include "points_split.cl"

/* The fractal sum at (x, y, z, w); *far is set where the split would not be exact. */
INLINE real split_point4(double x, double y, double z, double w, __global const double *frequency,
                         __global const double *modulus, __global const PERM_T *perm,
                         __global const GRAD_T *grad, __global const real *weights, int *far)
{
    real acc = (real)0, signal = (real)0;
#pragma unroll
    for (int o = 0; o < OCTAVES; ++o) {
        const double f = frequency[o];
        __global const double *m = modulus + o * 4;
        const double cx = o == 0 ? x : f * x, cy = o == 0 ? y : f * y;
        const double cz = o == 0 ? z : f * z, cw = o == 0 ? w : f * w;
        *far |= beyond_split(cx) | beyond_split(cy) | beyond_split(cz) | beyond_split(cw);
        double fx, fy, fz, fw;
        const int px = split_scaled(cx, m[0], &fx), py = split_scaled(cy, m[1], &fy);
        const int pz = split_scaled(cz, m[2], &fz), pw = split_scaled(cw, m[3], &fw);
        accumulate(&acc, &signal, o, point4(point_x_cell(4, px, perm), py, pz, pw, (real)fx, (real)fy, (real)fz,
                                            (real)fw, perm, grad), weights);
    }
    return acc;
}

#define POINTS4_SPLIT_KERNEL(SUFFIX, IN_T)                                                                \
__kernel void points4_split_##SUFFIX(                                                                      \
    __global real *out, const long out_first, const long n, __global const IN_T *pts, const long first,    \
    const long stride_p, const long stride_a, __global const double *frequency,                            \
    __global const double *modulus, __global const PERM_T *perm, __global const GRAD_T *grad,              \
    __global const int *cube, __global const real *weights, __global int *flags)                           \
{                                                                                                          \
    const long p = get_global_id(0);                                                                       \
    if (p >= n)                                                                                            \
        return;                                                                                            \
    __global const IN_T *q = pts + first + p * stride_p;                                                   \
    int far = 0;                                                                                           \
    const real value = split_point4((double)q[0], (double)q[stride_a], (double)q[2 * stride_a],            \
                                    (double)q[3 * stride_a], frequency, modulus, perm, grad, weights, &far); \
    if (far)                                                                                               \
        flags[0] = 1;                                                                                      \
    out[out_first + p] = value;                                                                            \
}

POINTS4_SPLIT_KERNEL(f32, float)
POINTS4_SPLIT_KERNEL(f64, double)
#endif

#endif /* PYPERLIN_POINTS4_CL */
