/*
 * 1D grids, split into cell and fraction in the kernel (-D HAS_FP64=1).
 *
 * A 1D grid's per-sample lattice tables would be as large as the grid itself, and building
 * them on the host would cost far more than the noise. Here sample i sits at
 * origin + (start + i) * step, octave o at frequency[o] times that, and the kernel splits it
 * in float64 with the host's very operations (pyperlin_cl/engine/lattice.py: no contraction, an
 * exact floor and modulo), so the values are bitwise those of the table path. The host uses
 * it while every scaled coordinate stays below 2^51 in magnitude, where floor through a
 * 64-bit integer is exact. modulus[o] is the octave's period, or 256 without one; with
 * -D SPLIT_MOD256=1 (the engines set it when no axis has a period in any octave) the split
 * takes 256 as known, with fewer operations and the same results.
 */

#ifndef PYPERLIN_SPLIT_CL
#define PYPERLIN_SPLIT_CL

#include "points.cl"

#if !REAL_DOUBLE
#pragma OPENCL EXTENSION cl_khr_fp64 : enable
#endif

#ifndef SPLIT_MOD256
#define SPLIT_MOD256 0
#endif

/* floor(c) for |c| < 2^51, exactly. On CPUs (POINTS_BLOCK > 1) clang's own floor, which the
 * vectoriser makes one rounding instruction; OpenCL's floor() is a library call there, which
 * keeps the loop over work-items from being vectorised (docs/benchmarks.md). Elsewhere in
 * plain float64 additions: adding and subtracting 1.5 * 2^52 rounds c to an integer (to
 * nearest), then one step down where that rounded up; this gives +0 for -0 (floor: -0), a
 * difference split_scaled's fraction does not see. */
#if POINTS_BLOCK > 1 && defined(__clang__)
#define FLOOR_BUILTIN 1
#else
#define FLOOR_BUILTIN 0
#endif

INLINE double floor_small(double c)
{
#pragma OPENCL FP_CONTRACT OFF
#if FLOOR_BUILTIN
    return __builtin_floor(c);
#else
    const double t = (c + 0x1.8p52) - 0x1.8p52;
    return t > c ? t - 1.0 : t;
#endif
}

/* The packed cell and the fraction of the scaled coordinate c (an octave's frequency times the
 * coordinate) for modulus m, with no contraction (the host's rounding, operation for operation:
 * pyperlin_cl/engine/lattice.py). For |c| < 2^51 only. The host's zero fraction is +0 (numpy's
 * floor keeps -0, and -0 - -0 = +0); floor_small(-0) is +0, whose difference -0 the + 0.0 turns
 * into +0 (it changes no other value): one addition instead of a test and a select. */
INLINE int split_scaled(double c, double m, double *fraction)
{
#pragma OPENCL FP_CONTRACT OFF
    const double cell = floor_small(c);
#if SPLIT_MOD256
    /* m = 256 (-D SPLIT_MOD256=1: no axis has a period in any octave). cell + 1.5 * 2^52 is
     * exact for |cell| < 2^51, and its low mantissa bits hold 2^51 + cell, whose low byte is
     * cell mod 256: the x0 of the general case below, in two vector operations. */
    const int x0 = (int)(as_long(cell + 0x1.8p52) & 255);
    *fraction = (c - cell) + 0.0;
    return x0 | (((x0 + 1) & 255) << 8);
#else
    /* cell mod m in [0, m), exactly, without a division (slow in vectors): for |cell| < 2^51
     * the product with the rounded reciprocal is within 1/2 of cell / m, so its floor q is the
     * quotient's floor or one off; q * m and cell - q * m are exact integers (below 2^52), and
     * one step of m either way brings the remainder into [0, m). */
    const double q = floor_small(cell * (1.0 / m));
    const double r = cell - q * m;
    const double x0 = r < 0.0 ? r + m : (r >= m ? r - m : r);
    const double x1 = x0 + 1.0 == m ? 0.0 : x0 + 1.0;
    *fraction = (c - cell) + 0.0;
    return ((int)x0 & 255) | (((int)x1 & 255) << 8);
#endif
}

/* The packed cell and the fraction of 1D grid sample `index` (origin + index * step). */
INLINE int split_sample(double origin, double step, double index, int octave, double f, double m, double *fraction)
{
#pragma OPENCL FP_CONTRACT OFF
    const double base = origin + index * step;
    return split_scaled(octave == 0 ? base : f * base, m, fraction);
}

__kernel void grid1_split(__global real *out, const long nx, const long start, const double origin,
                          const double step, __global const double *frequency, __global const double *modulus,
                          __global const PERM_T *perm, __global const GRAD_T *grad, __global const int *cube,
                          __global const real *weights)
{
    const long i = get_global_id(0);
    if (i >= nx)
        return;
    const double index = (double)(start + i);
    POINT_SUM acc = POINT_SUM_ZERO;
    POINT_SUM signal = POINT_SUM_ZERO;  /* the ridged sum's previous octave (ADD_OCTAVE) */
#pragma unroll
    for (int o = 0; o < OCTAVES; ++o) {
        double fraction;
        const int packed = split_sample(origin, step, index, o, frequency[o], modulus[o], &fraction);
        ADD_OCTAVE(acc, POINT1(packed, (real)fraction, perm, grad, cube), o);
    }
    STORE_POINT(out, nx, i, 1, acc);
}

#endif /* PYPERLIN_SPLIT_CL */
