/*
 * Derivatives in the runs arithmetic (-D DERIVATIVES=1|2): the plane formulation of
 * runs_planes.cl carried over to every derivative of the noise.
 *
 * Along a row, a plane's blend is P(xo) = sum_c W_c (gx_c xo + gy_c yo_c + gz_c zo_c) over
 * its corners c (W_c the y/z blend weight, yo_c, zo_c the corner's offsets). Its derivatives
 * along y and z are again linear in xo, for instance
 *     dP/dy  = sum_c (dW_c/dy) (gx_c xo + gy_c yo_c + gz_c zo_c) + W_c gy_c
 *     d2P/dydz = sum_c (d2W_c/dydz) (...) + (dW_c/dz) gy_c + (dW_c/dy) gz_c
 * that is: the same plane function, read with a row whose weights are the derivative weights
 * m_c and whose y and z weights are m_c yo_c + ey_c, m_c zo_c + ez_c (ey_c, ez_c the extra
 * weights of gy and gz). Each such "field" (value, y, z and, for the Hessian, yy, zz, yz)
 * has its own plane constants, hence its own cell constants A1, A0, D1, D0, and gives
 *     f    = (A1 x + A0) + u (D1 x + D0)                  (u = fade(x))
 *     df/dx = A1 + u' (D1 x + D0) + u D1
 *     d2f/dx2 = u'' (D1 x + D0) + 2 u' D1
 * The components of a sample, in the order of the output layout (noise.cl):
 *     1D value, dx, dxx            from the value field
 *     2D value, dx, dy, dxx, dyy, dxy        fields value, y, yy
 *     3D value, dx, dy, dz, dxx, dyy, dzz, dxy, dxz, dyz   fields value, y, z, yy, zz, yz
 * (DERIVATIVES=1: the first 1 + dim of them). The value field's row is row2/row3 itself and
 * its value is along_x: the very expressions of the value-only kernels, so the value
 * component keeps their bits.
 */

#ifndef PYPERLIN_RUNS_FIELDS_CL
#define PYPERLIN_RUNS_FIELDS_CL

#include "runs_planes.cl"

/* Fields and components per dimension, and their most (3D). */
#define FIELDS_1 1
#define FIELDS_2 (DERIVATIVES == 2 ? 3 : 2)
#define FIELDS_3 (DERIVATIVES == 2 ? 6 : 3)
#define COMPONENTS_1 (1 + DERIVATIVES)
#define COMPONENTS_2 (DERIVATIVES == 2 ? 6 : 3)
#define COMPONENTS_3 (DERIVATIVES == 2 ? 10 : 4)
#define FIELDS_MAX FIELDS_3
#define COMPONENTS_MAX COMPONENTS_3

INLINE int field_count(int dim) { return dim == 1 ? FIELDS_1 : dim == 2 ? FIELDS_2 : FIELDS_3; }
INLINE int component_count(int dim) { return dim == 1 ? COMPONENTS_1 : dim == 2 ? COMPONENTS_2 : COMPONENTS_3; }

/* The planes of every field of one row in one octave. */
typedef struct {
    planes_t f[FIELDS_MAX];
} fields_t;

/* The constants of one cell in every field. */
typedef struct {
    cell_t k[FIELDS_MAX];
} field_cells_t;

/* A 3D field's row: corner weights m (corners 00, 10, 01, 11: y side, z side), extra weights
 * ey of gy and ez of gz; the offsets are y or y - 1, z or z - 1 by side. */
INLINE row3_t row3_field(const row3_t r, real y, real z, real m00, real m10, real m01, real m11,
                         real ey00, real ey10, real ey01, real ey11, real ez00, real ez10, real ez01, real ez11)
{
    row3_t f = r;
    const real ym = y - (real)1, zm = z - (real)1;
    f.w00 = m00; f.w10 = m10; f.w01 = m01; f.w11 = m11;
    f.wy00 = m00 * y + ey00; f.wy10 = m10 * ym + ey10; f.wy01 = m01 * y + ey01; f.wy11 = m11 * ym + ey11;
    f.wz00 = m00 * z + ez00; f.wz10 = m10 * z + ez10; f.wz01 = m01 * zm + ez01; f.wz11 = m11 * zm + ez11;
    return f;
}

INLINE fields_t fields3(int cy, real y, int cz, real z, const int paired, __global const int *perm,
                        __global const GRAD_T *grad, __global const int *cube)
{
    fields_t s;
    const row3_t r = row3(cy, y, cz, z);
    const real v = fade(y), w = fade(z), v0 = (real)1 - v, w0 = (real)1 - w;
    const real dv = fade_slope(y), dw = fade_slope(z);
    /* dW/dy and dW/dz per corner */
    const real y00 = -dv * w0, y10 = dv * w0, y01 = -dv * w, y11 = dv * w;
    const real z00 = -v0 * dw, z10 = -v * dw, z01 = v0 * dw, z11 = v * dw;
    s.f[0] = planes3(r, paired, perm, grad, cube);
    s.f[1] = planes3(row3_field(r, y, z, y00, y10, y01, y11, r.w00, r.w10, r.w01, r.w11, 0, 0, 0, 0),
                     paired, perm, grad, cube);
    s.f[2] = planes3(row3_field(r, y, z, z00, z10, z01, z11, 0, 0, 0, 0, r.w00, r.w10, r.w01, r.w11),
                     paired, perm, grad, cube);
#if DERIVATIVES == 2
    const real ddv = fade_curvature(y), ddw = fade_curvature(z);
    const real t = dv * dw;
    s.f[3] = planes3(row3_field(r, y, z, -ddv * w0, ddv * w0, -ddv * w, ddv * w,
                                (real)2 * y00, (real)2 * y10, (real)2 * y01, (real)2 * y11, 0, 0, 0, 0),
                     paired, perm, grad, cube);
    s.f[4] = planes3(row3_field(r, y, z, -v0 * ddw, -v * ddw, v0 * ddw, v * ddw,
                                0, 0, 0, 0, (real)2 * z00, (real)2 * z10, (real)2 * z01, (real)2 * z11),
                     paired, perm, grad, cube);
    s.f[5] = planes3(row3_field(r, y, z, t, -t, -t, t, z00, z10, z01, z11, y00, y10, y01, y11),
                     paired, perm, grad, cube);
#endif
    return s;
}

/* A 2D field's row: side weights m0, m1 and extra weights e0, e1 of gy. */
INLINE row2_t row2_field(const row2_t r, real y, real m0, real m1, real e0, real e1)
{
    row2_t f = r;
    f.w0 = m0; f.w1 = m1;
    f.wy0 = m0 * y + e0; f.wy1 = m1 * (y - (real)1) + e1;
    return f;
}

INLINE fields_t fields2(int cy, real y, const int paired, __global const GRAD_T *grad)
{
    fields_t s;
    const row2_t r = row2(cy, y);
    const real dv = fade_slope(y);
    s.f[0] = planes2(r, paired, grad);
    s.f[1] = planes2(row2_field(r, y, -dv, dv, r.w0, r.w1), paired, grad);
#if DERIVATIVES == 2
    const real ddv = fade_curvature(y);
    s.f[2] = planes2(row2_field(r, y, -ddv, ddv, (real)-2 * dv, (real)2 * dv), paired, grad);
#endif
    return s;
}

INLINE fields_t fields1(__global const GRAD_T *grad)
{
    fields_t s;
    s.f[0] = planes1(grad);
    return s;
}

/* The constants of packed (hashed) cell cx in every field of a dim-dimensional row, into *c
 * (written through a pointer: a returned struct this large is passed by a hidden noalias
 * pointer, and inlining that leaves noalias scope intrinsics that Oclgrind cannot run). */
INLINE void field_cells(field_cells_t *c, const int dim, const fields_t s, int cx)
{
#pragma unroll
    for (int f = 0; f < FIELDS_MAX; ++f)
        if (f < field_count(dim))
            c->k[f] = cell_constants(s.f[f], cx);
}

/* d/dx and d2/dx2 of a field at fraction x (u, du, ddu: the fade and its derivatives there). */
INLINE real along_x_dx(real x, real u, real du, const cell_t k)
{
    return k.A1 + (du * (k.D1 * x + k.D0) + u * k.D1);
}

INLINE real along_x_dxx(real x, real du, real ddu, const cell_t k)
{
    return ddu * (k.D1 * x + k.D0) + (real)2 * du * k.D1;
}

/* Where component c of a dim-dimensional sample comes from: its field (runs_fields.cl's
 * order: value, y, z, yy, zz, yz; 2D value, y, yy) and its form along x (0: the field,
 * 1: its d/dx, 2: its d2/dx2). */
INLINE int component_field(const int dim, const int c)
{
    if (c <= dim)
        return c <= 1 ? 0 : c - 1;              /* value, dx, then dy, dz */
    if (c == dim + 1)
        return 0;                               /* dxx */
    if (c <= 2 * dim)
        return c - 2;                           /* dyy (, dzz) */
    if (dim == 2)
        return 1;                               /* dxy */
    return c == 7 ? 1 : (c == 8 ? 2 : 5);       /* dxy, dxz, dyz */
}

INLINE int component_form(const int dim, const int c)
{
    if (c == 1)
        return 1;                               /* dx */
    if (c == dim + 1)
        return 2;                               /* dxx */
    if (c > 2 * dim && c < 3 * dim)
        return 1;                               /* dxy (, dxz) */
    return 0;                                   /* value, dy, dz, dyy, dzz, dyz */
}

/* Component c of a sample at fraction x of a cell (field constants k); c = 0 is along_x of
 * the value field, the value kernels' expression. */
INLINE real sample_component(const int dim, const int c, real x, const field_cells_t k)
{
    const cell_t f = k.k[component_field(dim, c)];
    const int form = component_form(dim, c);
    if (form == 0)
        return along_x(x, f.A1, f.A0, f.D1, f.D0);
    if (form == 1)
        return along_x_dx(x, fade(x), fade_slope(x), f);
    return along_x_dxx(x, fade_slope(x), fade_curvature(x), f);
}

/* Every component of a sample, in output order. */
INLINE void sample_components(const int dim, real x, const field_cells_t k, real *out)
{
#pragma unroll
    for (int c = 0; c < COMPONENTS_MAX; ++c)
        if (c < component_count(dim))
            out[c] = sample_component(dim, c, x, k);
}

/* An octave's three weights: weights[o] for the value, weights[o] lacunarity^o for first and
 * weights[o] lacunarity^(2o) for second derivatives (weights holds OCTAVES of each). */
typedef struct {
    real w[3];
} octave_weights_t;

INLINE octave_weights_t octave_weights(int o, __global const real *weights)
{
    octave_weights_t ow;
    ow.w[0] = weights[o];
    ow.w[1] = weights[OCTAVES + o];
    ow.w[2] = DERIVATIVES == 2 ? weights[2 * OCTAVES + o] : (real)0;
    return ow;
}

/* The factor of an octave's derivatives in the sum: 1 (fBm), sign(n) (turbulence, 0 at 0). */
INLINE real derivative_sign(real n)
{
#if TURBULENCE
    return n > (real)0 ? (real)1 : (n < (real)0 ? (real)-1 : (real)0);
#else
    return (real)1;
#endif
}

#endif /* PYPERLIN_RUNS_FIELDS_CL */
