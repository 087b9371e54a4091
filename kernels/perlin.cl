/*
 * Perlin noise over grids and point sets (pyperlin-cl).
 *
 * Build options (all required; pyperlin_cl/program.py sets them):
 *   -D REAL_DOUBLE=0|1        float32 or float64 arithmetic and output
 *   -D FADE_QUINTIC=0|1       3t^2-2t^3 (Perlin 1985) or 6t^5-15t^4+10t^3 (Perlin 2002)
 *   -D GRADIENTS_EDGES=0|1    table G of pseudo-random gradients (noise.c) or the 16
 *                             cube-edge gradients picked by hash & 15 (ImprovedNoise.java)
 *   -D OCTAVES=n              octaves of the fractal sum (known at build time: unrolled)
 *   -D TURBULENCE=0|1         sum noise (fBm) or |noise| (turbulence)
 *
 * Coordinates arrive already split on the host (in float64): per axis and octave, a packed
 * lattice cell  c = x0 | (x1 << 8)  with x0, x1 the table indices of the cell's two corners
 * (periods and the 256-wrap applied), and the fraction f in [0, 1] inside the cell. The
 * kernels therefore never hold a large coordinate, and periodicity costs nothing here.
 *
 * Tables: perm is P doubled to 512 entries; grad is G doubled (512 x dim reals), read only
 * by the random-gradient set. weights[o] = gain^o / sum(gain^k), the fractal weights.
 */

#if REAL_DOUBLE
#pragma OPENCL EXTENSION cl_khr_fp64 : enable
typedef double real;
#else
typedef float real;
#endif

#define INLINE inline __attribute__((always_inline))

INLINE real fade(real t)
{
#if FADE_QUINTIC
    return t * t * t * (t * (t * (real)6 - (real)15) + (real)10);
#else
    return t * t * ((real)3 - (real)2 * t);
#endif
}

INLINE real lerp(real t, real a, real b) { return a + t * (b - a); }

INLINE int corner0(int packed) { return packed & 255; }
INLINE int corner1(int packed) { return packed >> 8; }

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

/* Contribution of a 3D corner whose partial hash (P[P[X]+Y]+Z before the last lookup) is idx. */
INLINE real corner3(int idx, real x, real y, real z, __global const uchar *perm, __global const real *grad)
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
    const int a0 = perm[corner0(cx)], a1 = perm[corner1(cx)];
    const int y0 = corner0(cy), y1 = corner1(cy), z0 = corner0(cz), z1 = corner1(cz);
    const int b00 = perm[a0 + y0], b10 = perm[a1 + y0], b01 = perm[a0 + y1], b11 = perm[a1 + y1];
    const real xm = x - (real)1, ym = y - (real)1, zm = z - (real)1;
    const real u = fade(x), v = fade(y), w = fade(z);
    const real c00 = lerp(u, corner3(b00 + z0, x, y, z, perm, grad), corner3(b10 + z0, xm, y, z, perm, grad));
    const real c10 = lerp(u, corner3(b01 + z0, x, ym, z, perm, grad), corner3(b11 + z0, xm, ym, z, perm, grad));
    const real c01 = lerp(u, corner3(b00 + z1, x, y, zm, perm, grad), corner3(b10 + z1, xm, y, zm, perm, grad));
    const real c11 = lerp(u, corner3(b01 + z1, x, ym, zm, perm, grad), corner3(b11 + z1, xm, ym, zm, perm, grad));
    return lerp(w, lerp(v, c00, c10), lerp(v, c01, c11));
}

/* 2D: random gradients G2[P[P[X]+Y]]; edges are the 3D function on the plane z = 0. */
INLINE real corner2(int idx, real x, real y, __global const uchar *perm, __global const real *grad)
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
    const int a0 = perm[corner0(cx)], a1 = perm[corner1(cx)];
    const int y0 = corner0(cy), y1 = corner1(cy);
    const real xm = x - (real)1, ym = y - (real)1;
    const real u = fade(x), v = fade(y);
    const real c0 = lerp(u, corner2(a0 + y0, x, y, perm, grad), corner2(a1 + y0, xm, y, perm, grad));
    const real c1 = lerp(u, corner2(a0 + y1, x, ym, perm, grad), corner2(a1 + y1, xm, ym, perm, grad));
    return lerp(v, c0, c1);
}

/* 1D: random gradients G1[P[X]]; edges are the 3D function on the line y = z = 0. */
INLINE real corner1d(int X, real x, __global const uchar *perm, __global const real *grad)
{
#if GRADIENTS_EDGES
    return edge_dot(perm[perm[perm[X]]], x, (real)0, (real)0);
#else
    return grad[perm[X]] * x;
#endif
}

INLINE real noise1(int cx, real x, __global const uchar *perm, __global const real *grad)
{
    return lerp(fade(x), corner1d(corner0(cx), x, perm, grad), corner1d(corner1(cx), x - (real)1, perm, grad));
}

INLINE real octave_value(real n)
{
#if TURBULENCE
    return fabs(n);
#else
    return n;
#endif
}

/* ---- grids: one work-item per sample; per-axis cell/fraction tables, octave-major ---- */

__kernel void grid1(__global real *out, const int nx,
                    __global const int *cell_x, __global const real *frac_x,
                    __global const uchar *perm, __global const real *grad, __global const real *weights)
{
    const int i = get_global_id(0);
    real acc = (real)0;
#pragma unroll
    for (int o = 0; o < OCTAVES; ++o)
        acc += weights[o] * octave_value(noise1(cell_x[(long)o * nx + i], frac_x[(long)o * nx + i], perm, grad));
    out[i] = acc;
}

__kernel void grid2(__global real *out, const int nx, const int ny,
                    __global const int *cell_x, __global const real *frac_x,
                    __global const int *cell_y, __global const real *frac_y,
                    __global const uchar *perm, __global const real *grad, __global const real *weights)
{
    const int i = get_global_id(0), j = get_global_id(1);
    real acc = (real)0;
#pragma unroll
    for (int o = 0; o < OCTAVES; ++o)
        acc += weights[o] * octave_value(noise2(cell_x[o * nx + i], cell_y[o * ny + j],
                                                frac_x[o * nx + i], frac_y[o * ny + j], perm, grad));
    out[(long)j * nx + i] = acc;
}

__kernel void grid3(__global real *out, const int nx, const int ny, const int nz,
                    __global const int *cell_x, __global const real *frac_x,
                    __global const int *cell_y, __global const real *frac_y,
                    __global const int *cell_z, __global const real *frac_z,
                    __global const uchar *perm, __global const real *grad, __global const real *weights)
{
    const int i = get_global_id(0), j = get_global_id(1), k = get_global_id(2);
    real acc = (real)0;
#pragma unroll
    for (int o = 0; o < OCTAVES; ++o)
        acc += weights[o] * octave_value(noise3(cell_x[o * nx + i], cell_y[o * ny + j], cell_z[o * nz + k],
                                                frac_x[o * nx + i], frac_y[o * ny + j], frac_z[o * nz + k],
                                                perm, grad));
    out[((long)k * ny + j) * nx + i] = acc;
}

/* ---- point sets: cells and fractions laid out [octave][axis][point] ---- */

__kernel void points(__global real *out, const long n, const int dim,
                     __global const int *cells, __global const real *fracs,
                     __global const uchar *perm, __global const real *grad, __global const real *weights)
{
    const long p = get_global_id(0);
    if (p >= n)
        return;
    real acc = (real)0;
    for (int o = 0; o < OCTAVES; ++o) {
        const long base = (long)o * dim * n + p;
        real value;
        if (dim == 1)
            value = noise1(cells[base], fracs[base], perm, grad);
        else if (dim == 2)
            value = noise2(cells[base], cells[base + n], fracs[base], fracs[base + n], perm, grad);
        else
            value = noise3(cells[base], cells[base + n], cells[base + 2 * n],
                           fracs[base], fracs[base + n], fracs[base + 2 * n], perm, grad);
        acc += weights[o] * octave_value(value);
    }
    out[p] = acc;
}
