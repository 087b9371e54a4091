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

/* Tables: perm is P doubled; grad is G doubled (512 x dim reals), read only by the
 * random-gradient set.
 *
 * -D PERM_PAIRS=1 (the direct engine's choice per device: pyperlin_cl/engine/direct.py): perm
 * holds after those 512 entries, at PAIR_TABLE, a byte table of the hashes the kernels of its
 * dimension look up first (pyperlin_cl/engine/direct_tables.py), so that one independent
 * load replaces two or three dependent ones, with the same values:
 *   3D: [x][y] = P[P[x] + y], the partial hash before the z lookup (64 KiB);
 *   2D: [x][y] = the corner's gradient code, P[P[P[x] + y]] (edges) or P[P[x] + y] (random);
 *   1D: [x]    = the corner's gradient code, P[P[P[x]]] (edges) or P[x] (random).
 * Indices x, y are table indices (0..255), [x][y] at x * 256 + y. The derivative kernels read
 * the doubled P as before. */
#ifndef PERM_PAIRS
#define PERM_PAIRS 0
#endif
#define PAIR_TABLE 512

/* P[P[x] + y] of corner indices x, y (0..255). */
INLINE int hash_xy(int x, int y, __global const uchar *perm)
{
#if PERM_PAIRS
    return perm[PAIR_TABLE + (x << 8) + y];
#else
    return perm[perm[x] + y];
#endif
}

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
    const int x0 = cell_lo(cx), x1 = cell_hi(cx);
    const int y0 = cell_lo(cy), y1 = cell_hi(cy), z0 = cell_lo(cz), z1 = cell_hi(cz);
    const int b00 = hash_xy(x0, y0, perm), b10 = hash_xy(x1, y0, perm);
    const int b01 = hash_xy(x0, y1, perm), b11 = hash_xy(x1, y1, perm);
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

/* The gradient code of 2D corner (x, y): the G2 index P[P[x]+y] (random) or the edge hash
 * P[P[P[x]+y]] (edges), and the contribution of a corner of that code (contribution2's). */
INLINE int corner_code2(int x, int y, __global const uchar *perm)
{
#if PERM_PAIRS
    return perm[PAIR_TABLE + (x << 8) + y];
#elif GRADIENTS_EDGES
    return perm[hash_xy(x, y, perm)];
#else
    return hash_xy(x, y, perm);
#endif
}

INLINE real code_dot2(int code, real x, real y, __global const real *grad)
{
#if GRADIENTS_EDGES
    return edge_dot(code, x, y, (real)0);
#else
    __global const real *g = grad + 2 * code;
    return g[0] * x + g[1] * y;
#endif
}

INLINE real noise2(int cx, int cy, real x, real y, __global const uchar *perm, __global const real *grad)
{
    const int x0 = cell_lo(cx), x1 = cell_hi(cx);
    const int y0 = cell_lo(cy), y1 = cell_hi(cy);
    const real xm = x - (real)1, ym = y - (real)1;
    const real u = fade(x), v = fade(y);
    const real c0 = lerp(u, code_dot2(corner_code2(x0, y0, perm), x, y, grad),
                         code_dot2(corner_code2(x1, y0, perm), xm, y, grad));
    const real c1 = lerp(u, code_dot2(corner_code2(x0, y1, perm), x, ym, grad),
                         code_dot2(corner_code2(x1, y1, perm), xm, ym, grad));
    return lerp(v, c0, c1);
}

/* 1D: random gradients G1[P[X]]; edges are the 3D function on the line y = z = 0. */
INLINE real contribution1(int X, real x, __global const uchar *perm, __global const real *grad)
{
#if PERM_PAIRS
    const int code = perm[PAIR_TABLE + X];
#elif GRADIENTS_EDGES
    const int code = perm[perm[perm[X]]];
#else
    const int code = perm[X];
#endif
#if GRADIENTS_EDGES
    return edge_dot(code, x, (real)0, (real)0);
#else
    return grad[code] * x;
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
#ifndef CURL
#define CURL 0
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

#if DERIVATIVES
/* --- Analytic derivatives (-D DERIVATIVES=1: the gradient; 2: and the Hessian) ----------------
 *
 * The noise is a blend of corner contributions g . r by lerps whose weights are fades of one
 * coordinate each, so its derivatives follow from the product rule, lerp by lerp
 * (pyperlin_cl/reference.py, lerp_jet). The value is computed with the very expressions of
 * noise1/2/3, so it keeps their bits. Derivatives are per lattice unit of the octave. */

/* s'(t) and s''(t) of the fade curve. */
INLINE real fade_slope(real t)
{
#if FADE_QUINTIC
    const real tm = t - (real)1;
    return (real)30 * t * t * tm * tm;
#else
    return (real)6 * t * ((real)1 - t);
#endif
}

INLINE real fade_curvature(real t)
{
#if FADE_QUINTIC
    return (real)60 * t * (t - (real)1) * ((real)2 * t - (real)1);
#else
    return (real)6 - (real)12 * t;
#endif
}

/* A field's value, gradient and Hessian at one point (unused axes stay 0). */
typedef struct {
    real v, dx, dy, dz, dxx, dyy, dzz, dxy, dxz, dyz;
} jet;

INLINE jet jet_zero(void)
{
    jet j = {(real)0, (real)0, (real)0, (real)0, (real)0, (real)0, (real)0, (real)0, (real)0, (real)0};
    return j;
}

/* lerp(u, a, b) along x of two corner contributions a = ga . r and b = gb . (r - e_x), which are
 * linear: gradients ga, gb, no curvature; u1, u2 are the fade's derivatives. */
INLINE jet lerp_corners(real u, real u1, real u2, real a, real b, const real *ga, const real *gb)
{
    const real rise = b - a;
    const real sx = gb[0] - ga[0], sy = gb[1] - ga[1], sz = gb[2] - ga[2];
    jet r = jet_zero();
    r.v = lerp(u, a, b);
    r.dx = ga[0] + u * sx + u1 * rise;
    r.dy = ga[1] + u * sy;
    r.dz = ga[2] + u * sz;
    r.dxx = (real)2 * u1 * sx + u2 * rise;
    r.dxy = u1 * sy;
    r.dxz = u1 * sz;
    return r;
}

/* lerp(t, a, b) of two jets, t a fade of coordinate `axis` (1: y, 2: z), t1 and t2 its derivatives. */
INLINE jet lerp_jet(int axis, real t, real t1, real t2, jet a, jet b)
{
    const real rise = b.v - a.v;
    const real ex = b.dx - a.dx, ey = b.dy - a.dy, ez = b.dz - a.dz;
    jet r;
    r.v = lerp(t, a.v, b.v);
    r.dx = a.dx + t * ex;
    r.dy = a.dy + t * ey;
    r.dz = a.dz + t * ez;
    r.dxx = a.dxx + t * (b.dxx - a.dxx);
    r.dyy = a.dyy + t * (b.dyy - a.dyy);
    r.dzz = a.dzz + t * (b.dzz - a.dzz);
    r.dxy = a.dxy + t * (b.dxy - a.dxy);
    r.dxz = a.dxz + t * (b.dxz - a.dxz);
    r.dyz = a.dyz + t * (b.dyz - a.dyz);
    if (axis == 1) {
        r.dy += t1 * rise;
        r.dyy += (real)2 * t1 * ey + t2 * rise;
        r.dxy += t1 * ex;
        r.dyz += t1 * ez;
    } else {
        r.dz += t1 * rise;
        r.dzz += (real)2 * t1 * ez + t2 * rise;
        r.dxz += t1 * ex;
        r.dyz += t1 * ey;
    }
    return r;
}

/* The gradient vector g of a corner, the derivative of its contribution: the edge vector
 * (edge_dot at the unit vectors) or the table's entry, as contribution1/2/3 pick them. */
INLINE void corner_gradient3(int idx, __global const uchar *perm, __global const real *grad, real *g)
{
#if GRADIENTS_EDGES
    const int h = perm[idx];
    g[0] = edge_dot(h, (real)1, (real)0, (real)0);
    g[1] = edge_dot(h, (real)0, (real)1, (real)0);
    g[2] = edge_dot(h, (real)0, (real)0, (real)1);
#else
    g[0] = grad[3 * idx];
    g[1] = grad[3 * idx + 1];
    g[2] = grad[3 * idx + 2];
#endif
}

INLINE void corner_gradient2(int idx, __global const uchar *perm, __global const real *grad, real *g)
{
#if GRADIENTS_EDGES
    const int h = perm[perm[idx]];
    g[0] = edge_dot(h, (real)1, (real)0, (real)0);
    g[1] = edge_dot(h, (real)0, (real)1, (real)0);
#else
    g[0] = grad[2 * perm[idx]];
    g[1] = grad[2 * perm[idx] + 1];
#endif
    g[2] = (real)0;
}

INLINE void corner_gradient1(int X, __global const uchar *perm, __global const real *grad, real *g)
{
#if GRADIENTS_EDGES
    g[0] = edge_dot(perm[perm[perm[X]]], (real)1, (real)0, (real)0);
#else
    g[0] = grad[perm[X]];
#endif
    g[1] = g[2] = (real)0;
}

/* The x lerp of the 3D corners with partial hashes ia (low x) and ib (high x). */
INLINE jet corners3(int ia, int ib, real u, real u1, real u2, real x, real xm, real y, real z,
                    __global const uchar *perm, __global const real *grad)
{
    real ga[3], gb[3];
    corner_gradient3(ia, perm, grad, ga);
    corner_gradient3(ib, perm, grad, gb);
    return lerp_corners(u, u1, u2, contribution3(ia, x, y, z, perm, grad),
                        contribution3(ib, xm, y, z, perm, grad), ga, gb);
}

INLINE jet noise3_d(int cx, int cy, int cz, real x, real y, real z,
                    __global const uchar *perm, __global const real *grad)
{
    const int a0 = perm[cell_lo(cx)], a1 = perm[cell_hi(cx)];
    const int y0 = cell_lo(cy), y1 = cell_hi(cy), z0 = cell_lo(cz), z1 = cell_hi(cz);
    const int b00 = perm[a0 + y0], b10 = perm[a1 + y0], b01 = perm[a0 + y1], b11 = perm[a1 + y1];
    const real xm = x - (real)1, ym = y - (real)1, zm = z - (real)1;
    const real u = fade(x), v = fade(y), w = fade(z);
    const real u1 = fade_slope(x), v1 = fade_slope(y), w1 = fade_slope(z);
    const real u2 = fade_curvature(x), v2 = fade_curvature(y), w2 = fade_curvature(z);
    const jet c00 = corners3(b00 + z0, b10 + z0, u, u1, u2, x, xm, y, z, perm, grad);
    const jet c10 = corners3(b01 + z0, b11 + z0, u, u1, u2, x, xm, ym, z, perm, grad);
    const jet c01 = corners3(b00 + z1, b10 + z1, u, u1, u2, x, xm, y, zm, perm, grad);
    const jet c11 = corners3(b01 + z1, b11 + z1, u, u1, u2, x, xm, ym, zm, perm, grad);
    return lerp_jet(2, w, w1, w2, lerp_jet(1, v, v1, v2, c00, c10), lerp_jet(1, v, v1, v2, c01, c11));
}

INLINE jet corners2(int ia, int ib, real u, real u1, real u2, real x, real xm, real y,
                    __global const uchar *perm, __global const real *grad)
{
    real ga[3], gb[3];
    corner_gradient2(ia, perm, grad, ga);
    corner_gradient2(ib, perm, grad, gb);
    return lerp_corners(u, u1, u2, contribution2(ia, x, y, perm, grad), contribution2(ib, xm, y, perm, grad), ga, gb);
}

INLINE jet noise2_d(int cx, int cy, real x, real y, __global const uchar *perm, __global const real *grad)
{
    const int a0 = perm[cell_lo(cx)], a1 = perm[cell_hi(cx)];
    const int y0 = cell_lo(cy), y1 = cell_hi(cy);
    const real xm = x - (real)1, ym = y - (real)1;
    const real u = fade(x), v = fade(y);
    const real u1 = fade_slope(x), v1 = fade_slope(y), u2 = fade_curvature(x), v2 = fade_curvature(y);
    const jet c0 = corners2(a0 + y0, a1 + y0, u, u1, u2, x, xm, y, perm, grad);
    const jet c1 = corners2(a0 + y1, a1 + y1, u, u1, u2, x, xm, ym, perm, grad);
    return lerp_jet(1, v, v1, v2, c0, c1);
}

INLINE jet noise1_d(int cx, real x, __global const uchar *perm, __global const real *grad)
{
    real ga[3], gb[3];
    corner_gradient1(cell_lo(cx), perm, grad, ga);
    corner_gradient1(cell_hi(cx), perm, grad, gb);
    return lerp_corners(fade(x), fade_slope(x), fade_curvature(x), contribution1(cell_lo(cx), x, perm, grad),
                        contribution1(cell_hi(cx), x - (real)1, perm, grad), ga, gb);
}

/* acc += w j, component by component (the statement, and so the contraction, of the runs
 * kernels' accumulate_component: at() gives the runs grids' bits). */
INLINE void add_weighted_jet(jet *acc, const real w, const jet *j)
{
    acc->v += w * j->v;
    acc->dx += w * j->dx;
    acc->dy += w * j->dy;
    acc->dz += w * j->dz;
#if DERIVATIVES > 1
    acc->dxx += w * j->dxx;
    acc->dyy += w * j->dyy;
    acc->dzz += w * j->dzz;
    acc->dxy += w * j->dxy;
    acc->dxz += w * j->dxz;
    acc->dyz += w * j->dyz;
#endif
}

#if RIDGED
/* With derivatives, the ridged sum's octave frequencies follow its two constants in weights:
 * lacunarity^o at RIDGE_FREQUENCY_INDEX + o, lacunarity^(2o) OCTAVES entries on (order 2). */
#define RIDGE_FREQUENCY_INDEX (RIDGE_GAIN_INDEX + 1)

/* Octave o's ridged signal and its derivatives (per lattice unit of the sum, not of the octave)
 * into *signal, from the octave's noise jet n and the previous octave's signal jet, *signal on
 * entry (unread at o = 0; read field by field, so that it stays in registers), by the
 * chain rule of pyperlin_cl/reference_ridged.py (ridged_signal_jet): the ridge a = offset - |n|
 * (da = -sign(n) dn, sign(0) = 0), its square r = a^2, the weight w = clamp(ridge_gain s_prev,
 * 0, 1) whose derivatives are ridge_gain times s_prev's strictly inside the clamp and 0 where it
 * is active (its boundary included), and s = r w. The value is octave_value's, bit for bit. */
INLINE void ridged_signal_jet(const jet *n, jet *signal, const int o, __global const real *weights)
{
    /* the previous octave's signal jet, read before *signal is overwritten */
    const real pv = signal->v, px = signal->dx, py = signal->dy, pz = signal->dz;
#if DERIVATIVES > 1
    const real pxx = signal->dxx, pyy = signal->dyy, pzz = signal->dzz;
    const real pxy = signal->dxy, pxz = signal->dxz, pyz = signal->dyz;
#endif
    signal->v = octave_value(n->v, pv, o == 0, weights);
    const real minus_sign = n->v > (real)0 ? (real)-1 : (n->v < (real)0 ? (real)1 : (real)0);
    const real ridge = weights[RIDGE_OFFSET_INDEX] - magnitude(n->v), twice = (real)2 * ridge;
    const real f1 = minus_sign * weights[RIDGE_FREQUENCY_INDEX + o];
    const real ax = f1 * n->dx, ay = f1 * n->dy, az = f1 * n->dz;       /* da */
    const real rx = twice * ax, ry = twice * ay, rz = twice * az;       /* dr = 2 a da */
#if DERIVATIVES > 1
    const real f2 = minus_sign * weights[RIDGE_FREQUENCY_INDEX + OCTAVES + o];
    /* ddr_ij = 2 (da_i da_j + a dda_ij) */
    const real rxx = (real)2 * (ax * ax + ridge * (f2 * n->dxx)), ryy = (real)2 * (ay * ay + ridge * (f2 * n->dyy));
    const real rzz = (real)2 * (az * az + ridge * (f2 * n->dzz)), rxy = (real)2 * (ax * ay + ridge * (f2 * n->dxy));
    const real rxz = (real)2 * (ax * az + ridge * (f2 * n->dxz)), ryz = (real)2 * (ay * az + ridge * (f2 * n->dyz));
#endif
    if (o == 0) {
        signal->dx = rx; signal->dy = ry; signal->dz = rz;
#if DERIVATIVES > 1
        signal->dxx = rxx; signal->dyy = ryy; signal->dzz = rzz;
        signal->dxy = rxy; signal->dxz = rxz; signal->dyz = ryz;
#endif
        return;
    }
    const real square = ridge * ridge;
    const real raw = pv * weights[RIDGE_GAIN_INDEX];
    const real weight = raw > (real)1 ? (real)1 : raw < (real)0 ? (real)0 : raw;
    const real slope = ((raw > (real)0) & (raw < (real)1)) ? weights[RIDGE_GAIN_INDEX] : (real)0;
    const real wx = slope * px, wy = slope * py, wz = slope * pz;       /* dw */
    signal->dx = weight * rx + square * wx;
    signal->dy = weight * ry + square * wy;
    signal->dz = weight * rz + square * wz;
#if DERIVATIVES > 1
    /* dds_ij = w ddr_ij + dr_i dw_j + dw_i dr_j + r ddw_ij */
    signal->dxx = weight * rxx + (real)2 * (rx * wx) + square * (slope * pxx);
    signal->dyy = weight * ryy + (real)2 * (ry * wy) + square * (slope * pyy);
    signal->dzz = weight * rzz + (real)2 * (rz * wz) + square * (slope * pzz);
    signal->dxy = weight * rxy + (rx * wy + wx * ry) + square * (slope * pxy);
    signal->dxz = weight * rxz + (rx * wz + wx * rz) + square * (slope * pxz);
    signal->dyz = weight * ryz + (ry * wz + wy * rz) + square * (slope * pyz);
#endif
}
#endif

/* Add octave o's jet n to the fractal sum: the value as the value kernels add it, the gradient
 * weighted by weights[OCTAVES + o] = weights[o] lacunarity^o and the Hessian by
 * weights[2 OCTAVES + o] = weights[o] lacunarity^(2o); turbulence takes sign(n) n' (0 at n = 0).
 * The ridged sum adds weights[o] times its signal's jet (ridged_signal_jet), *signal holding the
 * previous octave's on entry and this one's on return (read by the ridged sum only). */
INLINE void add_octave_jet(jet *acc, jet *signal, const jet n, __global const real *weights, const int o)
{
#if RIDGED
    ridged_signal_jet(&n, signal, o, weights);
    add_weighted_jet(acc, weights[o], signal);
#else
    acc->v += weights[o] * octave_value(n.v, (real)0, o == 0, weights);
#if TURBULENCE
    const real sign = n.v > (real)0 ? (real)1 : (n.v < (real)0 ? (real)-1 : (real)0);
    const real w1 = sign * weights[OCTAVES + o];
#else
    const real w1 = weights[OCTAVES + o];
#endif
    acc->dx += w1 * n.dx;
    acc->dy += w1 * n.dy;
    acc->dz += w1 * n.dz;
#if DERIVATIVES > 1
#if TURBULENCE
    const real w2 = sign * weights[2 * OCTAVES + o];
#else
    const real w2 = weights[2 * OCTAVES + o];
#endif
    acc->dxx += w2 * n.dxx;
    acc->dyy += w2 * n.dyy;
    acc->dzz += w2 * n.dzz;
    acc->dxy += w2 * n.dxy;
    acc->dxz += w2 * n.dxz;
    acc->dyz += w2 * n.dyz;
#endif
#endif
}

/* Write sample s of a launch of `count` samples, component-major: component c at out[c * count + s].
 * Components: value, the dim first derivatives, then (DERIVATIVES=2) xx[, yy[, zz], xy[, xz, yz]]. */
INLINE void store_jet(__global real *out, const long count, const long s, const int dim, const jet j)
{
    __global real *o = out + s;
    o[0] = j.v;
    o[count] = j.dx;
    if (dim > 1)
        o[2 * count] = j.dy;
    if (dim > 2)
        o[3 * count] = j.dz;
#if DERIVATIVES > 1
    __global real *h = o + (long)(1 + dim) * count;
    h[0] = j.dxx;
    if (dim == 2) {
        h[count] = j.dyy;
        h[2 * count] = j.dxy;
    } else if (dim == 3) {
        h[count] = j.dyy;
        h[2 * count] = j.dzz;
        h[3 * count] = j.dxy;
        h[4 * count] = j.dxz;
        h[5 * count] = j.dyz;
    }
#endif
}
#endif /* DERIVATIVES */

#endif /* PYPERLIN_COMMON_CL */
