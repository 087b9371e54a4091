/*
 * Point sets split in the kernel in two passes (-D HAS_FP64=1; what CPU devices run for 2D
 * and 3D points; in 1D the one-pass kernel has one axis only and vectorises as it is).
 *
 * The one-pass kernels (points_split.cl) split all of a point's axes and evaluate the noise in
 * one work-item. On PoCL's CPU device that body is not vectorised across work-items: the
 * compiler first packs the axes' identical float64 split chains into 2-wide vectors, and
 * its loop over work-items does not vectorise code that is already vector code. Here each
 * pass has one axis, or no split at all, and vectorises:
 *
 *   1. points{d}_axis_{f32,f64}[_rows]: for one axis, every octave's packed cell and fraction
 *      of n points, with the one-pass kernels' operations (split_scaled, point_x_cell), into
 *      cells[(o * d + axis) * n + p] and fracs[...] -- the layout of the points kernel's
 *      tables (points.cl). Launched once per axis over a chunk of points. The _rows kernels
 *      read C-ordered (N, d) rows (element first + p * d + axis), a stride known when the
 *      kernel is compiled; the others read element first + p * stride_p + axis * stride_a
 *      (any strided layout; the compiler vectorises the stride_p = 1 case). A coordinate
 *      whose scaled value is not finite or reaches 2^51 sets flags[0], as in points_split.cl.
 *   2. points{d}_tables: the fractal sum at each point from those tables, the points kernel
 *      with the dimension known at build time (its branch on a run-time dimension kept the
 *      loop over work-items from being vectorised), with -D DERIVATIVES the jet of each
 *      point, stored as the one-pass kernels store it (points.cl, STORE_POINT).
 *
 * Values are bitwise those of the one-pass kernels: the same functions on the same numbers.
 */

#ifndef PYPERLIN_POINTS_PASSES_CL
#define PYPERLIN_POINTS_PASSES_CL

#include "points_split.cl"

/* Every octave's cell and fraction of coordinate v on `axis` of point p (of n in the tables),
 * stored where `live`. The loads of the per-octave constants are not conditional, so that the
 * compiler hoists them out of its loop over work-items instead of gathering them (and
 * dividing by the modulus) per work-item. */
INLINE int split_axis(const int dim, const double v, const long p, const long n, const int axis, const int live,
                      __global const double *frequency, __global const double *modulus,
                      __global const PERM_T *perm, __global int *cells, __global real *fracs)
{
    int far = 0;
#pragma unroll
    for (int o = 0; o < OCTAVES; ++o) {
        const double c = o == 0 ? v : frequency[o] * v;
        double fraction;
        const int packed = split_scaled(c, modulus[o * dim + axis], &fraction);
        far |= beyond_split(c);
        const int cell = axis == 0 ? point_x_cell(dim, packed, perm) : packed;
        if (live) {
            const long at = ((long)o * dim + axis) * n + p;
            cells[at] = cell;
            fracs[at] = (real)fraction;
        }
    }
    return far & live;
}

/* Work-items past n (the launch is rounded up to whole groups) read point n - 1 and store
 * nothing; stores go by the work-item's own index, so that they stay contiguous vector stores. */
#define POINTS_AXIS_KERNEL(DIM, NAME, IN_T, ELEMENT)                                                      \
__kernel void NAME(__global int *restrict cells, __global real *restrict fracs, const long n,            \
                   __global const IN_T *restrict pts, const long first, const long stride_p,              \
                   const long stride_a, const int axis, __global const double *restrict frequency,        \
                   __global const double *restrict modulus, __global const PERM_T *restrict perm,         \
                   __global int *restrict flags)                                                          \
{                                                                                                         \
    const long id = get_global_id(0);                                                                     \
    const int live = id < n;                                                                              \
    const long p = live ? id : n - 1;                                                                     \
    const double v = (double)pts[ELEMENT];                                                                \
    if (split_axis(DIM, v, id, n, axis, live, frequency, modulus, perm, cells, fracs))                    \
        flags[0] = 1;                                                                                     \
}

#define POINTS_AXIS_KERNELS(DIM, SUFFIX, IN_T)                                                            \
    POINTS_AXIS_KERNEL(DIM, points##DIM##_axis_##SUFFIX, IN_T, first + p * stride_p + axis * stride_a)   \
    POINTS_AXIS_KERNEL(DIM, points##DIM##_axis_##SUFFIX##_rows, IN_T, first + p * DIM + axis)

POINTS_AXIS_KERNELS(2, f32, float)
POINTS_AXIS_KERNELS(3, f32, float)
POINTS_AXIS_KERNELS(2, f64, double)
POINTS_AXIS_KERNELS(3, f64, double)

/* Point p of the chunk's tables is point p of out + out_first, whose components (-D DERIVATIVES)
 * lie out_count apart: the one-pass kernels' layout over all the points of the call. */
#define POINTS_TABLES_KERNEL(DIM)                                                                         \
__kernel void points##DIM##_tables(__global real *out, const long out_first, const long out_count,        \
                                   const long n, __global const int *cells, __global const real *fracs,   \
                                   __global const PERM_T *perm, __global const GRAD_T *grad,              \
                                   __global const int *cube, __global const real *weights)                \
{                                                                                                         \
    const long p = get_global_id(0);                                                                      \
    if (p >= n)                                                                                           \
        return;                                                                                           \
    POINT_SUM acc = POINT_SUM_ZERO;                                                                       \
    POINT_SUM signal = POINT_SUM_ZERO; /* the ridged sum's previous octave (ADD_OCTAVE) */                \
    _Pragma("unroll")                                                                                     \
    for (int o = 0; o < OCTAVES; ++o) {                                                                   \
        const long base = (long)o * DIM * n + p;                                                          \
        POINT_SUM value;                                                                                  \
        if (DIM == 2)                                                                                     \
            value = POINT2(cells[base], cells[base + n], fracs[base], fracs[base + n], perm, grad, cube); \
        else                                                                                              \
            value = POINT3(cells[base], cells[base + n], cells[base + 2 * n],                             \
                           fracs[base], fracs[base + n], fracs[base + 2 * n], perm, grad, cube);          \
        ADD_OCTAVE(acc, value, o);                                                                        \
    }                                                                                                     \
    STORE_POINT(out + out_first, out_count, p, DIM, acc);                                                 \
}

POINTS_TABLES_KERNEL(2)
POINTS_TABLES_KERNEL(3)

#endif /* PYPERLIN_POINTS_PASSES_CL */
