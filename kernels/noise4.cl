/*
 * 4D noise, one sample at a time (the direct grid kernels and their point sets): Perlin's
 * ImprovedNoise4D with the 32 hypercube edges as intended, and noise.c's random gradients
 * extended by one hashing level (pyperlin_cl/reference_4d.py is the specification).
 *
 * Corner (X, Y, Z, W) hashes to P[P[P[P[X]+Y]+Z]+W]; its partial hash P[P[P[X]+Y]+Z]+W (in
 * 0..511, the doubled tables) indexes the random set's G4 directly. Cells are packed per axis
 * as in common.cl.
 */

#ifndef PYPERLIN_NOISE4_CL
#define PYPERLIN_NOISE4_CL

#include "common.cl"

#if GRADIENTS_EDGES
/* ImprovedNoise4D's grad() as intended: h >> 3 picks the zero component (0: w, 1: z, 2: y,
 * 3: x), (a, b, c) the other three in Perlin's order, bits 2, 1, 0 their signs (set: +). */
INLINE real edge_dot4(int h, real x, real y, real z, real w)
{
    h &= 31;
    const int group = h >> 3;
    const real a = group == 0 ? x : group == 1 ? w : group == 2 ? z : y;
    const real b = group == 0 ? y : group == 1 ? x : group == 2 ? w : z;
    const real c = group == 0 ? z : group == 1 ? y : group == 2 ? x : w;
    return (((h & 4) ? a : -a) + ((h & 2) ? b : -b)) + ((h & 1) ? c : -c);
}
#endif

/* Contribution of a 4D corner whose partial hash is idx, at offset (x, y, z, w). */
INLINE real contribution4(int idx, real x, real y, real z, real w, __global const uchar *perm,
                          __global const real *grad)
{
#if GRADIENTS_EDGES
    return edge_dot4(perm[idx], x, y, z, w);
#else
    __global const real *g = grad + 4 * idx;
    return ((g[0] * x + g[1] * y) + g[2] * z) + g[3] * w;
#endif
}

/* The 8 corners of one w side (w index wi, offset wo): blended over x, y and z. */
INLINE real noise4_side(int a0, int a1, int y0, int y1, int z0, int z1, int wi, real x, real y, real z, real wo,
                        real u, real v, real t, __global const uchar *perm, __global const real *grad)
{
    const int b00 = perm[a0 + y0], b10 = perm[a1 + y0], b01 = perm[a0 + y1], b11 = perm[a1 + y1];
    const real xm = x - (real)1, ym = y - (real)1, zm = z - (real)1;
    const real c00 = lerp(u, contribution4(perm[b00 + z0] + wi, x, y, z, wo, perm, grad),
                          contribution4(perm[b10 + z0] + wi, xm, y, z, wo, perm, grad));
    const real c10 = lerp(u, contribution4(perm[b01 + z0] + wi, x, ym, z, wo, perm, grad),
                          contribution4(perm[b11 + z0] + wi, xm, ym, z, wo, perm, grad));
    const real c01 = lerp(u, contribution4(perm[b00 + z1] + wi, x, y, zm, wo, perm, grad),
                          contribution4(perm[b10 + z1] + wi, xm, y, zm, wo, perm, grad));
    const real c11 = lerp(u, contribution4(perm[b01 + z1] + wi, x, ym, zm, wo, perm, grad),
                          contribution4(perm[b11 + z1] + wi, xm, ym, zm, wo, perm, grad));
    return lerp(t, lerp(v, c00, c10), lerp(v, c01, c11));
}

INLINE real noise4(int cx, int cy, int cz, int cw, real x, real y, real z, real w,
                   __global const uchar *perm, __global const real *grad)
{
    const int a0 = perm[cell_lo(cx)], a1 = perm[cell_hi(cx)];
    const int y0 = cell_lo(cy), y1 = cell_hi(cy), z0 = cell_lo(cz), z1 = cell_hi(cz);
    const real u = fade(x), v = fade(y), t = fade(z), s = fade(w);
    return lerp(s, noise4_side(a0, a1, y0, y1, z0, z1, cell_lo(cw), x, y, z, w, u, v, t, perm, grad),
                noise4_side(a0, a1, y0, y1, z0, z1, cell_hi(cw), x, y, z, w - (real)1, u, v, t, perm, grad));
}

#endif /* PYPERLIN_NOISE4_CL */
