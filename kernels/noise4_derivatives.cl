/*
 * 4D derivatives (-D DERIVATIVES=1: the gradient; 2: and the Hessian), for the 4D grid and point
 * kernels of both implementations (pyperlin_cl/reference.py, lerp_jet, is the specification).
 *
 * A 4D jet holds the value, the gradient (x, y, z, w) and the Hessian in the order of
 * reference.HESSIAN_PAIRS[4]: xx, yy, zz, ww, xy, xz, xw, yz, yw, zw. The 16 corners of a cell
 * (corner q: bit 0 its x side, bit 1 y, bit 2 z, bit 3 w) are blended over x, then y, z and w,
 * lerp by lerp, with the product rule: each corner's contribution g . r has gradient g and no
 * curvature.
 *
 *   direct (GRID_RUNS=0): the corner values are noise4's contributions and the lerps its lerps,
 *                         so the jet's value has noise4's bits;
 *   runs   (GRID_RUNS=1): the corners come from the runs tables (x cells hashed, perm paired,
 *                         gradients folded per partial hash, runs4_planes.cl); a run hashes its
 *                         cell's corners once (corner_gradients4) and each sample blends them
 *                         (sample_jet4). The value the runs kernels report is their own (the
 *                         plane constants' along_x), so that it keeps the value kernels' bits;
 *                         the jet gives the derivatives.
 */

#ifndef PYPERLIN_NOISE4_DERIVATIVES_CL
#define PYPERLIN_NOISE4_DERIVATIVES_CL

#include "common.cl"
#if GRID_RUNS
#include "runs4_planes.cl"
#else
#include "noise4.cl"
#endif

/* The components of a 4D jet: value, 4 first derivatives, then (order 2) 10 second ones. */
#define COMPONENTS4 (DERIVATIVES > 1 ? 15 : 5)

typedef struct {
    real v;
    real d[4];
#if DERIVATIVES > 1
    real h[10];
#endif
} jet4;

INLINE jet4 jet4_zero(void)
{
    jet4 j;
    j.v = (real)0;
#pragma unroll
    for (int k = 0; k < 4; ++k)
        j.d[k] = (real)0;
#if DERIVATIVES > 1
#pragma unroll
    for (int p = 0; p < 10; ++p)
        j.h[p] = (real)0;
#endif
    return j;
}

/* The axes (i, j) of Hessian entry p. */
INLINE int pair_first(int p) { return p < 4 ? p : p < 7 ? 0 : p < 9 ? 1 : 2; }
INLINE int pair_second(int p) { return p < 4 ? p : p < 7 ? p - 3 : p < 9 ? p - 5 : 3; }

/* lerp(t, a, b) of two jets, t a fade of coordinate `axis` with derivatives t1, t2. */
INLINE jet4 lerp_jet4(const int axis, const real t, const real t1, const real t2, const jet4 a, const jet4 b)
{
    jet4 r;
    const real rise = b.v - a.v;
    real e[4];
#pragma unroll
    for (int k = 0; k < 4; ++k) {
        e[k] = b.d[k] - a.d[k];
        r.d[k] = a.d[k] + t * e[k];
    }
    r.d[axis] += t1 * rise;
#if DERIVATIVES > 1
#pragma unroll
    for (int p = 0; p < 10; ++p) {
        const int i = pair_first(p), j = pair_second(p);
        real h = a.h[p] + t * (b.h[p] - a.h[p]);
        if (i == axis)
            h += t1 * e[j];
        if (j == axis)
            h += t1 * e[i];
        if (i == axis && j == axis)
            h += t2 * rise;
        r.h[p] = h;
    }
#endif
    r.v = lerp(t, a.v, b.v);
    return r;
}

/* The jet of a cell whose 16 corners have values val[q] and gradients g[4q .. 4q + 3], at
 * fractions f (x, y, z, w). */
INLINE jet4 blend4(const real *val, const real *g, const real *f)
{
    jet4 j[16];
#pragma unroll
    for (int q = 0; q < 16; ++q) {
        j[q] = jet4_zero();
        j[q].v = val[q];
#pragma unroll
        for (int k = 0; k < 4; ++k)
            j[q].d[k] = g[4 * q + k];
    }
#pragma unroll
    for (int axis = 0; axis < 4; ++axis) {
        const real t = fade(f[axis]), t1 = fade_slope(f[axis]), t2 = fade_curvature(f[axis]);
#pragma unroll
        for (int i = 0; i < (8 >> axis); ++i)
            j[i] = lerp_jet4(axis, t, t1, t2, j[2 * i], j[2 * i + 1]);
    }
    return j[0];
}

#if GRID_RUNS
/* The gradients of the 16 corners of a cell from the runs tables: packed hashed x cell cx
 * (P[X0] | P[X1] << 8), packed y, z, w cells; unpaired lookups, as plane4 makes them. */
INLINE void corner_gradients4(int cx, int cy, int cz, int cw, __global const PERM_T *perm,
                              __global const GRAD_T *grad, real *g)
{
#pragma unroll
    for (int q = 0; q < 16; ++q) {
        const int a = (q & 1) ? cell_hi(cx) : cell_lo(cx);
        const int y = (q & 2) ? cell_hi(cy) : cell_lo(cy), z = (q & 4) ? cell_hi(cz) : cell_lo(cz);
        const int w = (q & 8) ? cell_hi(cw) : cell_lo(cw);
        const int idx = low16(perm[low16(perm[a + y]) + z]) + w;
#if GRADIENTS_EDGES
        const int e = grad[idx];
        g[4 * q] = code_field(e, 30);
        g[4 * q + 1] = code_field(e, 28);
        g[4 * q + 2] = code_field(e, 26);
        g[4 * q + 3] = code_field(e, 24);
#else
#pragma unroll
        for (int k = 0; k < 4; ++k)
            g[4 * q + k] = grad[4 * idx + k];
#endif
    }
}

/* One sample's jet (fractions x, y, z, w) from its cell's corner gradients g. */
INLINE jet4 sample_jet4(const real *g, real x, real y, real z, real w)
{
    const real f[4] = {x, y, z, w};
    real val[16];
#pragma unroll
    for (int q = 0; q < 16; ++q) {
        const real ox = (q & 1) ? x - (real)1 : x, oy = (q & 2) ? y - (real)1 : y;
        const real oz = (q & 4) ? z - (real)1 : z, ow = (q & 8) ? w - (real)1 : w;
        val[q] = ((g[4 * q] * ox + g[4 * q + 1] * oy) + g[4 * q + 2] * oz) + g[4 * q + 3] * ow;
    }
    return blend4(val, g, f);
}

INLINE jet4 noise4_d(int cx, int cy, int cz, int cw, real x, real y, real z, real w, __global const PERM_T *perm,
                     __global const GRAD_T *grad)
{
    real g[64];
    corner_gradients4(cx, cy, cz, cw, perm, grad, g);
    return sample_jet4(g, x, y, z, w);
}
#else
/* The jet of noise4 (its value bit for bit): noise4's hashes, contributions and lerps. */
INLINE jet4 noise4_d(int cx, int cy, int cz, int cw, real x, real y, real z, real w, __global const PERM_T *perm,
                     __global const GRAD_T *grad)
{
    const int a[2] = {perm[cell_lo(cx)], perm[cell_hi(cx)]};
    const int ys[2] = {cell_lo(cy), cell_hi(cy)}, zs[2] = {cell_lo(cz), cell_hi(cz)};
    const int ws[2] = {cell_lo(cw), cell_hi(cw)};
    const real f[4] = {x, y, z, w};
    const real xo[2] = {x, x - (real)1}, yo[2] = {y, y - (real)1}, zo[2] = {z, z - (real)1};
    const real wo[2] = {w, w - (real)1};
    real val[16], g[64];
#pragma unroll
    for (int q = 0; q < 16; ++q) {
        const int i = q & 1, j = (q >> 1) & 1, k = (q >> 2) & 1, l = q >> 3;
        const int idx = perm[perm[a[i] + ys[j]] + zs[k]] + ws[l];
        val[q] = contribution4(idx, xo[i], yo[j], zo[k], wo[l], perm, grad);
#if GRADIENTS_EDGES
        const int h = perm[idx];
        g[4 * q] = edge_dot4(h, (real)1, (real)0, (real)0, (real)0);
        g[4 * q + 1] = edge_dot4(h, (real)0, (real)1, (real)0, (real)0);
        g[4 * q + 2] = edge_dot4(h, (real)0, (real)0, (real)1, (real)0);
        g[4 * q + 3] = edge_dot4(h, (real)0, (real)0, (real)0, (real)1);
#else
#pragma unroll
        for (int c = 0; c < 4; ++c)
            g[4 * q + c] = grad[4 * idx + c];
#endif
    }
    return blend4(val, g, f);
}
#endif

#if RIDGED
/* Octave o's ridged signal and its derivatives (per lattice unit of the sum) from the octave's
 * noise `value` (as this program's value kernels compute it), its jet n (per lattice unit of
 * the octave) and the previous octave's signal jet (unread at o = 0): common.cl's
 * ridged_signal_jet in four dimensions (pyperlin_cl/reference_ridged.py, ridged_signal_jet).
 * The value is octave_value's, bit for bit. */
INLINE jet4 ridged_signal_jet4(const real value, const jet4 n, const jet4 previous, const int o,
                               __global const real *weights)
{
    jet4 s = jet4_zero();
    s.v = octave_value(value, previous.v, o == 0, weights);
    const real minus_sign = value > (real)0 ? (real)-1 : (value < (real)0 ? (real)1 : (real)0);
    const real ridge = weights[RIDGE_OFFSET_INDEX] - magnitude(value), twice = (real)2 * ridge;
    const real f1 = minus_sign * weights[RIDGE_FREQUENCY_INDEX + o];
    real a[4], r[4];  /* da = -sign(n) dn, dr = 2 a da */
#pragma unroll
    for (int k = 0; k < 4; ++k) {
        a[k] = f1 * n.d[k];
        r[k] = twice * a[k];
    }
#if DERIVATIVES > 1
    const real f2 = minus_sign * weights[RIDGE_FREQUENCY_INDEX + OCTAVES + o];
    real rh[10];  /* ddr_ij = 2 (da_i da_j + a dda_ij) */
#pragma unroll
    for (int p = 0; p < 10; ++p)
        rh[p] = (real)2 * (a[pair_first(p)] * a[pair_second(p)] + ridge * (f2 * n.h[p]));
#endif
    if (o == 0) {
#pragma unroll
        for (int k = 0; k < 4; ++k)
            s.d[k] = r[k];
#if DERIVATIVES > 1
#pragma unroll
        for (int p = 0; p < 10; ++p)
            s.h[p] = rh[p];
#endif
        return s;
    }
    const real square = ridge * ridge;
    const real raw = previous.v * weights[RIDGE_GAIN_INDEX];
    const real weight = raw > (real)1 ? (real)1 : raw < (real)0 ? (real)0 : raw;
    const real slope = (raw > (real)0 && raw < (real)1) ? weights[RIDGE_GAIN_INDEX] : (real)0;
    real dw[4];  /* the weight's gradient: 0 where the clamp is active */
#pragma unroll
    for (int k = 0; k < 4; ++k) {
        dw[k] = slope * previous.d[k];
        s.d[k] = weight * r[k] + square * dw[k];
    }
#if DERIVATIVES > 1
    /* dds_ij = w ddr_ij + dr_i dw_j + dw_i dr_j + r ddw_ij */
#pragma unroll
    for (int p = 0; p < 10; ++p) {
        const int i = pair_first(p), j = pair_second(p);
        const real cross = i == j ? (real)2 * (r[i] * dw[i]) : r[i] * dw[j] + dw[i] * r[j];
        s.h[p] = weight * rh[p] + cross + square * (slope * previous.h[p]);
    }
#endif
    return s;
}
#endif

/* Adds octave o to the fractal sum *acc: `value` (the octave's noise as this program's value
 * kernels compute it) as they add it, the gradient weighted by weights[OCTAVES + o] and the
 * Hessian by weights[2 OCTAVES + o]; turbulence takes sign(value) times the derivatives. The
 * ridged sum adds weights[o] times its signal's jet, *signal holding the previous octave's on
 * entry and this one's on return (read by the ridged sum only). */
INLINE void add_octave_jet4(jet4 *acc, jet4 *signal, const real value, const jet4 n, __global const real *weights,
                            const int o)
{
#if RIDGED
    *signal = ridged_signal_jet4(value, n, *signal, o, weights);
    acc->v += weights[o] * signal->v;
#pragma unroll
    for (int k = 0; k < 4; ++k)
        acc->d[k] += weights[o] * signal->d[k];
#if DERIVATIVES > 1
#pragma unroll
    for (int p = 0; p < 10; ++p)
        acc->h[p] += weights[o] * signal->h[p];
#endif
    return;
#endif
    acc->v += weights[o] * octave_value(value, (real)0, o == 0, weights);
#if TURBULENCE
    const real sign = value > (real)0 ? (real)1 : (value < (real)0 ? (real)-1 : (real)0);
#else
    const real sign = (real)1;
#endif
    const real w1 = sign * weights[OCTAVES + o];
#pragma unroll
    for (int k = 0; k < 4; ++k)
        acc->d[k] += w1 * n.d[k];
#if DERIVATIVES > 1
    const real w2 = sign * weights[2 * OCTAVES + o];
#pragma unroll
    for (int p = 0; p < 10; ++p)
        acc->h[p] += w2 * n.h[p];
#endif
}

/* Writes sample s of a launch of `count` samples, component-major (component c at
 * out[c * count + s]): value, dx, dy, dz, dw[, the Hessian in jet4 order]. */
INLINE void store_jet4(__global real *out, const long count, const long s, const jet4 j)
{
    __global real *o = out + s;
    o[0] = j.v;
#pragma unroll
    for (int k = 0; k < 4; ++k)
        o[(1 + k) * count] = j.d[k];
#if DERIVATIVES > 1
#pragma unroll
    for (int p = 0; p < 10; ++p)
        o[(5 + p) * count] = j.h[p];
#endif
}

#endif /* PYPERLIN_NOISE4_DERIVATIVES_CL */
