/*
 * Grids, one work-item per sample (-D GRID_RUNS=0).
 *
 * Per axis, the host's lattice tables, octave-major: the packed cell and the fraction in
 * [0, 1] of coordinate i in octave o at cell_*[o * n + i], frac_*[o * n + i].
 * Each kernel is defined once; what it sums per sample and how it stores the sum depends on the
 * build (the pieces below):
 *   the value                 accumulate, out[sample]
 *   -D DERIVATIVES=1|2        a jet (common.cl), every component of the sample, component-major
 *                             (store_jet: component c at out[c * nx * ny * nz + sample])
 *   -D CURL=1                 (with DERIVATIVES=1) grid2 and grid3: a jet per potential, each
 *                             from its own tables (curl.cl: one after the other), and the
 *                             velocity stored; grid1 stays the 1D gradient's (no 1D curl)
 */

#ifndef PYPERLIN_DIRECT_CL
#define PYPERLIN_DIRECT_CL

#include "common.cl"
#include "curl.cl"

#if DERIVATIVES
#define GRID_SUM jet
#define GRID_SUM_ZERO jet_zero()
#define GRID_OCTAVE1 noise1_d
#define GRID_OCTAVE2 noise2_d
#define GRID_OCTAVE3 noise3_d
#define GRID_ADD(sum, value, o) add_octave_jet(&(sum), &signal, (value), weights, (o))
#define GRID_STORE(out, count, s, dim, sum) store_jet((out), (count), (s), (dim), (sum))
#else
#define GRID_SUM real
#define GRID_SUM_ZERO ((real)0)
#define GRID_OCTAVE1 noise1
#define GRID_OCTAVE2 noise2
#define GRID_OCTAVE3 noise3
#define GRID_ADD(sum, value, o) accumulate(&(sum), &signal, (o), (value), weights)
#define GRID_STORE(out, count, s, dim, sum) ((out)[s] = (sum))
#endif

#if CURL
/* Every potential's octave at a sample, each from its own tables. */
INLINE curl_sum2 curl_octave2(int cx, int cy, real x, real y, __global const uchar *perm, __global const real *grad)
{
    curl_sum2 s;
    s.p[0] = noise2_d(cx, cy, x, y, perm, grad);
    return s;
}

INLINE curl_sum3 curl_octave3(int cx, int cy, int cz, real x, real y, real z, __global const uchar *perm,
                              __global const real *grad)
{
    curl_sum3 s;
#pragma unroll
    for (int k = 0; k < 3; ++k)
        s.p[k] = noise3_d(cx, cy, cz, x, y, z, perm + k * CURL_PERM_ENTRIES, grad + k * CURL_GRAD_ENTRIES(3));
    return s;
}

#define GRID_PIECES_2 curl_sum2, curl_sum2_zero(), curl_octave2, ADD_CURL, STORE_CURL
#define GRID_PIECES_3 curl_sum3, curl_sum3_zero(), curl_octave3, ADD_CURL, STORE_CURL
#else
#define GRID_PIECES_2 GRID_SUM, GRID_SUM_ZERO, GRID_OCTAVE2, GRID_ADD, GRID_STORE
#define GRID_PIECES_3 GRID_SUM, GRID_SUM_ZERO, GRID_OCTAVE3, GRID_ADD, GRID_STORE
#endif
#define GRID_PIECES_1 GRID_SUM, GRID_SUM_ZERO, GRID_OCTAVE1, GRID_ADD, GRID_STORE

/* A sample's fractal sum over the octaves (SUM_T sum, SUM_T signal: the ridged sum's previous
 * octave), OCTAVE(...) being one octave's value or jet(s) at the sample's cells and fractions. */
#define GRID_SUM_OF(SUM_T, SUM_ZERO, OCTAVE, ADD, ...)                                                     \
    SUM_T sum = SUM_ZERO, signal = SUM_ZERO;                                                               \
    _Pragma("unroll")                                                                                      \
    for (int o = 0; o < OCTAVES; ++o) {                                                                    \
        const SUM_T value = OCTAVE(__VA_ARGS__);                                                           \
        ADD(sum, value, o);                                                                                \
    }

#define GRID1_BODY(SUM_T, SUM_ZERO, OCTAVE, ADD, STORE)                                                    \
    const int i = get_global_id(0);                                                                        \
    GRID_SUM_OF(SUM_T, SUM_ZERO, OCTAVE, ADD, cell_x[(long)o * nx + i], frac_x[(long)o * nx + i], perm, grad) \
    STORE(out, nx, i, 1, sum);

#define GRID2_BODY(SUM_T, SUM_ZERO, OCTAVE, ADD, STORE)                                                    \
    const int i = get_global_id(0), j = get_global_id(1);                                                  \
    GRID_SUM_OF(SUM_T, SUM_ZERO, OCTAVE, ADD, cell_x[(long)o * nx + i], cell_y[(long)o * ny + j],          \
                frac_x[(long)o * nx + i], frac_y[(long)o * ny + j], perm, grad)                            \
    STORE(out, (long)nx * ny, (long)j * nx + i, 2, sum);

#define GRID3_BODY(SUM_T, SUM_ZERO, OCTAVE, ADD, STORE)                                                    \
    const int i = get_global_id(0), j = get_global_id(1), k = get_global_id(2);                            \
    GRID_SUM_OF(SUM_T, SUM_ZERO, OCTAVE, ADD, cell_x[(long)o * nx + i], cell_y[(long)o * ny + j],          \
                cell_z[(long)o * nz + k], frac_x[(long)o * nx + i], frac_y[(long)o * ny + j],              \
                frac_z[(long)o * nz + k], perm, grad)                                                      \
    STORE(out, (long)nx * ny * nz, ((long)k * ny + j) * nx + i, 3, sum);

/* The bodies with their pieces expanded into arguments first. */
#define GRID_BODY_OF(BODY, ...) BODY(__VA_ARGS__)

__kernel void grid1(__global real *out, const int nx,
                    __global const int *cell_x, __global const real *frac_x,
                    __global const uchar *perm, __global const real *grad, __global const real *weights)
{
    GRID_BODY_OF(GRID1_BODY, GRID_PIECES_1)
}

__kernel void grid2(__global real *out, const int nx, const int ny,
                    __global const int *cell_x, __global const real *frac_x,
                    __global const int *cell_y, __global const real *frac_y,
                    __global const uchar *perm, __global const real *grad, __global const real *weights)
{
    GRID_BODY_OF(GRID2_BODY, GRID_PIECES_2)
}

__kernel void grid3(__global real *out, const int nx, const int ny, const int nz,
                    __global const int *cell_x, __global const real *frac_x,
                    __global const int *cell_y, __global const real *frac_y,
                    __global const int *cell_z, __global const real *frac_z,
                    __global const uchar *perm, __global const real *grad, __global const real *weights)
{
    GRID_BODY_OF(GRID3_BODY, GRID_PIECES_3)
}

#endif /* PYPERLIN_DIRECT_CL */
