/*
 * 4D point sets, with the arithmetic of this program's 4D grid kernels (so that at() and
 * grid() agree bitwise): noise4() (noise4.cl) for the direct kernels, the plane constants of
 * runs4_planes.cl for the runs kernels (x cells hashed once, as their grids read them).
 *
 *   points4                   cells and fractions split on the host, laid out
 *                             [octave][axis][point] (points.cl's layout with dim = 4)
 *   points4_split_{f32,f64}   (-D HAS_FP64=1) the caller's points split in the kernel with the
 *                             host's operations (points_split.cl), any element strides
 *
 * With -D DERIVATIVES=1|2 a point's jet (noise4_derivatives.cl) whose value is point4's, summed
 * and stored as the 4D grid kernels sum and store theirs (component c at out[c * n + p]).
 */

#ifndef PYPERLIN_POINTS4_CL
#define PYPERLIN_POINTS4_CL

#include "common.cl"
#if GRID_RUNS
#include "runs4_planes.cl"
#else
#include "noise4.cl"
#endif
#if DERIVATIVES
#include "noise4_derivatives.cl"
#endif
#if HAS_FP64
#include "points_split.cl"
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

#if DERIVATIVES
/* A point's jet in one octave: the derivatives of noise4_d, the value point4's (the grids'). */
INLINE jet4 point4_d(int cx, int cy, int cz, int cw, real x, real y, real z, real w,
                     __global const PERM_T *perm, __global const GRAD_T *grad)
{
    jet4 j = noise4_d(cx, cy, cz, cw, x, y, z, w, perm, grad);
#if GRID_RUNS
    j.v = point4(cx, cy, cz, cw, x, y, z, w, perm, grad);
#endif
    return j;
}

#define POINT4_SUM jet4
#define POINT4_SUM_ZERO jet4_zero()
#define POINT4 point4_d
#define ADD_OCTAVE4(sum, n, o) add_octave_jet4(&(sum), &signal, (n).v, (n), weights, (o))
#define STORE_POINT4(out, n, p, dim, sum) store_jet4((out), (n), (p), (sum))
#define POINT4_SIGNAL jet4 signal = jet4_zero()
#else
#define POINT4_SUM real
#define POINT4_SUM_ZERO ((real)0)
#define POINT4 point4
#define ADD_OCTAVE4(sum, n, o) accumulate(&(sum), &signal, (o), (n), weights)
#define STORE_POINT4(out, n, p, dim, sum) ((out)[p] = (sum))
#define POINT4_SIGNAL real signal = (real)0
#endif

__kernel void points4(__global real *out, const long n, __global const int *cells, __global const real *fracs,
                      __global const PERM_T *perm, __global const GRAD_T *grad, __global const int *cube,
                      __global const real *weights)
{
    const long p = get_global_id(0);
    if (p >= n)
        return;
    POINT4_SUM acc = POINT4_SUM_ZERO;
    POINT4_SIGNAL;  /* the ridged sum's previous octave (ADD_OCTAVE4) */
    for (int o = 0; o < OCTAVES; ++o) {
        const long base = (long)o * 4 * n + p;
        const POINT4_SUM value = POINT4(cells[base], cells[base + n], cells[base + 2 * n], cells[base + 3 * n],
                                        fracs[base], fracs[base + n], fracs[base + 2 * n], fracs[base + 3 * n],
                                        perm, grad);
        ADD_OCTAVE4(acc, value, o);
    }
    STORE_POINT4(out, n, p, 4, acc);
}

#if HAS_FP64
/* Octave o's noise at (x, y, z, w) (frequency f, moduli m of its axes; points_split.cl's
 * split_octave in 4D, dim and cube unread); *far is set where the split would not be exact. */
INLINE POINT4_SUM split_octave4(const int dim, const int o, const double f, __global const double *m, double x,
                                double y, double z, double w, __global const PERM_T *perm,
                                __global const GRAD_T *grad, __global const int *cube, int *far)
{
    const double cx = o == 0 ? x : f * x, cy = o == 0 ? y : f * y;
    const double cz = o == 0 ? z : f * z, cw = o == 0 ? w : f * w;
    *far |= beyond_split(cx) | beyond_split(cy) | beyond_split(cz) | beyond_split(cw);
    double fx, fy, fz, fw;
    const int px = split_scaled(cx, m[0], &fx), py = split_scaled(cy, m[1], &fy);
    const int pz = split_scaled(cz, m[2], &fz), pw = split_scaled(cw, m[3], &fw);
    return POINT4(point_x_cell(4, px, perm), py, pz, pw, (real)fx, (real)fy, (real)fz, (real)fw, perm, grad);
}

#if CURL
/* Curl at 4D points (-D CURL=1, curl.cl): the three potentials' 4D octaves at a point (each with
 * its own tables, the gradient kernels' statements), summed apart; the velocity is their curl
 * over x, y, z (pyperlin_cl/curl.py's CURL_TERMS, the same subtractions: the same bits). */
CURL_SUM(curl_sum4, jet4, jet4_zero, 3)

INLINE curl_sum4 split_octave4_curl(const int dim, const int o, const double f, __global const double *m, double x,
                                    double y, double z, double w, __global const PERM_T *perm,
                                    __global const GRAD_T *grad, __global const int *cube, int *far)
{
    curl_sum4 s;
#pragma unroll
    for (int k = 0; k < 3; ++k)
        s.p[k] = split_octave4(dim, o, f, m, x, y, z, w, perm + k * CURL4_PERM_ENTRIES, grad + k * CURL4_GRAD_ENTRIES,
                               cube, far);
    return s;
}

INLINE void store_velocity4(__global real *out, const long count, const long s, const curl_sum4 psi)
{
    out[s] = psi.p[2].d[1] - psi.p[1].d[2];
    out[count + s] = psi.p[0].d[2] - psi.p[2].d[0];
    out[2 * count + s] = psi.p[1].d[0] - psi.p[0].d[1];
}

#define ADD_CURL4(sum, n, o)                                                                               \
    _Pragma("unroll") for (int k_ = 0; k_ < 3; ++k_)                                                       \
        add_octave_jet4(&(sum).p[k_], &signal.p[k_], (n).p[k_].v, (n).p[k_], weights, (o))
#define STORE_CURL4(out, count, s, dim, sum) store_velocity4((out), (count), (s), (sum))
#define SPLIT4_PIECES split_octave4_curl, curl_sum4, curl_sum4_zero(), ADD_CURL4, STORE_CURL4
#else
#define SPLIT4_PIECES split_octave4, POINT4_SUM, POINT4_SUM_ZERO, ADD_OCTAVE4, STORE_POINT4
#endif

/* points4_split_{f32,f64}: points_split.cl's blocks in 4D (a work-item takes POINTS_BLOCK points,
 * octave by octave), with this file's octaves, sums and stores. */
#define POINTS4_SPLIT_KERNEL(SUFFIX, IN_T) POINTS_SPLIT_KERNEL_OF(4, SUFFIX, IN_T, double, SPLIT4_PIECES)

POINTS4_SPLIT_KERNEL(f32, float)
POINTS4_SPLIT_KERNEL(f64, double)
#endif

#endif /* PYPERLIN_POINTS4_CL */
