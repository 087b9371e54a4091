/*
 * What every noise kernel shares: the arithmetic type, the fade curve, the lattice hash and
 * the two gradient sets (as Perlin's reference codes evaluate them), and an octave's share
 * of the fractal sum.
 *
 * A packed lattice cell is  c = x0 | (x1 << 8): the table indices of the cell's two corners
 * along one axis (cell_lo, cell_hi), periods and the 256-wrap applied on the host.
 */

#ifndef PYPERLIN_COMMON_CL
#define PYPERLIN_COMMON_CL

#include "real.cl"

#define INLINE inline __attribute__((always_inline))

/* The entry types of the perm and grad tables this program's grid and point kernels read:
 * P and G themselves for the direct kernels (below); P paired and the gradients folded per
 * partial hash for the runs kernels (runs_planes.cl). Macros rather than typedefs, so that
 * the kernels' argument types read as the types themselves. */
#if GRID_RUNS
#define PERM_T int
#if GRADIENTS_EDGES
#define GRAD_T int
#else
#define GRAD_T real
#endif
#else
#define PERM_T uchar
#define GRAD_T real
#endif

INLINE real fade(real t)
{
#if FADE_QUINTIC
    return t * t * t * (t * (t * (real)6 - (real)15) + (real)10);
#else
    return t * t * ((real)3 - (real)2 * t);
#endif
}

INLINE real lerp(real t, real a, real b) { return a + t * (b - a); }

/* The corner indices of a packed cell: its low and its high corner. */
INLINE int cell_lo(int packed) { return packed & 255; }
INLINE int cell_hi(int packed) { return packed >> 8; }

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

/* Tables: perm is P doubled to 512 entries; grad is G doubled (512 x dim reals), read only by
 * the random-gradient set. */

/* Contribution of a 3D corner whose partial hash (P[P[X]+Y]+Z before the last lookup) is idx. */
INLINE real contribution3(int idx, real x, real y, real z, __global const uchar *perm, __global const real *grad)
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
    const int a0 = perm[cell_lo(cx)], a1 = perm[cell_hi(cx)];
    const int y0 = cell_lo(cy), y1 = cell_hi(cy), z0 = cell_lo(cz), z1 = cell_hi(cz);
    const int b00 = perm[a0 + y0], b10 = perm[a1 + y0], b01 = perm[a0 + y1], b11 = perm[a1 + y1];
    const real xm = x - (real)1, ym = y - (real)1, zm = z - (real)1;
    const real u = fade(x), v = fade(y), w = fade(z);
    const real c00 = lerp(u, contribution3(b00 + z0, x, y, z, perm, grad),
                          contribution3(b10 + z0, xm, y, z, perm, grad));
    const real c10 = lerp(u, contribution3(b01 + z0, x, ym, z, perm, grad),
                          contribution3(b11 + z0, xm, ym, z, perm, grad));
    const real c01 = lerp(u, contribution3(b00 + z1, x, y, zm, perm, grad),
                          contribution3(b10 + z1, xm, y, zm, perm, grad));
    const real c11 = lerp(u, contribution3(b01 + z1, x, ym, zm, perm, grad),
                          contribution3(b11 + z1, xm, ym, zm, perm, grad));
    return lerp(w, lerp(v, c00, c10), lerp(v, c01, c11));
}

/* 2D: random gradients G2[P[P[X]+Y]]; edges are the 3D function on the plane z = 0. */
INLINE real contribution2(int idx, real x, real y, __global const uchar *perm, __global const real *grad)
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
    const int a0 = perm[cell_lo(cx)], a1 = perm[cell_hi(cx)];
    const int y0 = cell_lo(cy), y1 = cell_hi(cy);
    const real xm = x - (real)1, ym = y - (real)1;
    const real u = fade(x), v = fade(y);
    const real c0 = lerp(u, contribution2(a0 + y0, x, y, perm, grad), contribution2(a1 + y0, xm, y, perm, grad));
    const real c1 = lerp(u, contribution2(a0 + y1, x, ym, perm, grad), contribution2(a1 + y1, xm, ym, perm, grad));
    return lerp(v, c0, c1);
}

/* 1D: random gradients G1[P[X]]; edges are the 3D function on the line y = z = 0. */
INLINE real contribution1(int X, real x, __global const uchar *perm, __global const real *grad)
{
#if GRADIENTS_EDGES
    return edge_dot(perm[perm[perm[X]]], x, (real)0, (real)0);
#else
    return grad[perm[X]] * x;
#endif
}

INLINE real noise1(int cx, real x, __global const uchar *perm, __global const real *grad)
{
    return lerp(fade(x), contribution1(cell_lo(cx), x, perm, grad),
                contribution1(cell_hi(cx), x - (real)1, perm, grad));
}

#ifndef DERIVATIVES
#define DERIVATIVES 0
#endif
#ifndef RIDGED
#define RIDGED 0
#endif

/* The ridged multifractal's two constants, after every fractal weight in weights[]. */
#define RIDGE_OFFSET_INDEX (OCTAVES * (1 + DERIVATIVES))
#define RIDGE_GAIN_INDEX (RIDGE_OFFSET_INDEX + 1)

/* |n|, by a comparison: fabs() is a library call on PoCL's CPU device, and a call keeps the
 * loops over work-items and samples from being vectorised. (-0 stays -0: the same sums.) */
INLINE real magnitude(real n) { return n < (real)0 ? -n : n; }

/* Octave o's signal, which the fractal sum adds with weight weights[o] = gain^o / sum(gain^k):
 * the noise n itself (fBm), its magnitude (turbulence), or Musgrave's ridged signal
 * s_o = (offset - |n|)^2, times clamp(s_{o-1} * ridge_gain, 0, 1) from octave 1 on (`first`
 * is o == 0), where `previous` is s_{o-1} (read by the ridged sum only). */
INLINE real octave_value(real n, real previous, int first, __global const real *weights)
{
#if RIDGED
    const real ridge = weights[RIDGE_OFFSET_INDEX] - magnitude(n);
    const real signal = ridge * ridge;
    const real weight = previous * weights[RIDGE_GAIN_INDEX];
    return first ? signal : signal * (weight > (real)1 ? (real)1 : weight < (real)0 ? (real)0 : weight);
#elif TURBULENCE
    return magnitude(n);
#else
    return n;
#endif
}

/* Adds octave o of noise n to the fractal sum *acc; *signal is the previous octave's signal
 * on entry (any value at o = 0) and this octave's on return. */
INLINE void accumulate(real *acc, real *signal, int o, real n, __global const real *weights)
{
    *signal = octave_value(n, *signal, o == 0, weights);
    *acc += weights[o] * *signal;
}

#endif /* PYPERLIN_COMMON_CL */
