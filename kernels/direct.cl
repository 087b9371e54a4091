/*
 * Grids, one work-item per sample (-D GRID_RUNS=0).
 *
 * Per axis, the host's lattice tables, octave-major: the packed cell and the fraction in
 * [0, 1] of coordinate i in octave o at cell_*[o * n + i], frac_*[o * n + i].
 * With -D DERIVATIVES=1|2 the same kernels write every component of a sample, component-major
 * (common.cl, store_jet: component c at out[c * nx * ny * nz + sample]).
 * With -D CURL=1 (and DERIVATIVES=1) grid2 and grid3 are direct_curl.cl's: the same names and
 * arguments, computing curl noise from the tables of its potentials.
 */

#ifndef PYPERLIN_DIRECT_CL
#define PYPERLIN_DIRECT_CL

#include "common.cl"

__kernel void grid1(__global real *out, const int nx,
                    __global const int *cell_x, __global const real *frac_x,
                    __global const uchar *perm, __global const real *grad, __global const real *weights)
{
    const int i = get_global_id(0);
#if DERIVATIVES
    jet sum = jet_zero(), signal = jet_zero();
#pragma unroll
    for (int o = 0; o < OCTAVES; ++o)
        add_octave_jet(&sum, &signal, noise1_d(cell_x[(long)o * nx + i], frac_x[(long)o * nx + i], perm, grad), weights, o);
    store_jet(out, nx, i, 1, sum);
#else
    real acc = (real)0, signal = (real)0;
#pragma unroll
    for (int o = 0; o < OCTAVES; ++o)
        accumulate(&acc, &signal, o, noise1(cell_x[(long)o * nx + i], frac_x[(long)o * nx + i], perm, grad),
                   weights);
    out[i] = acc;
#endif
}

#if CURL
#include "direct_curl.cl"
#else

__kernel void grid2(__global real *out, const int nx, const int ny,
                    __global const int *cell_x, __global const real *frac_x,
                    __global const int *cell_y, __global const real *frac_y,
                    __global const uchar *perm, __global const real *grad, __global const real *weights)
{
    const int i = get_global_id(0), j = get_global_id(1);
#if DERIVATIVES
    jet sum = jet_zero(), signal = jet_zero();
#pragma unroll
    for (int o = 0; o < OCTAVES; ++o)
        add_octave_jet(&sum, &signal, noise2_d(cell_x[(long)o * nx + i], cell_y[(long)o * ny + j],
                                      frac_x[(long)o * nx + i], frac_y[(long)o * ny + j], perm, grad), weights, o);
    store_jet(out, (long)nx * ny, (long)j * nx + i, 2, sum);
#else
    real acc = (real)0, signal = (real)0;
#pragma unroll
    for (int o = 0; o < OCTAVES; ++o)
        accumulate(&acc, &signal, o, noise2(cell_x[(long)o * nx + i], cell_y[(long)o * ny + j],
                                            frac_x[(long)o * nx + i], frac_y[(long)o * ny + j], perm, grad),
                   weights);
    out[(long)j * nx + i] = acc;
#endif
}

__kernel void grid3(__global real *out, const int nx, const int ny, const int nz,
                    __global const int *cell_x, __global const real *frac_x,
                    __global const int *cell_y, __global const real *frac_y,
                    __global const int *cell_z, __global const real *frac_z,
                    __global const uchar *perm, __global const real *grad, __global const real *weights)
{
    const int i = get_global_id(0), j = get_global_id(1), k = get_global_id(2);
#if DERIVATIVES
    jet sum = jet_zero(), signal = jet_zero();
#pragma unroll
    for (int o = 0; o < OCTAVES; ++o)
        add_octave_jet(&sum, &signal, noise3_d(cell_x[(long)o * nx + i], cell_y[(long)o * ny + j], cell_z[(long)o * nz + k],
                                      frac_x[(long)o * nx + i], frac_y[(long)o * ny + j], frac_z[(long)o * nz + k],
                                      perm, grad), weights, o);
    store_jet(out, (long)nx * ny * nz, ((long)k * ny + j) * nx + i, 3, sum);
#else
    real acc = (real)0, signal = (real)0;
#pragma unroll
    for (int o = 0; o < OCTAVES; ++o)
        accumulate(&acc, &signal, o, noise3(cell_x[(long)o * nx + i], cell_y[(long)o * ny + j],
                                            cell_z[(long)o * nz + k], frac_x[(long)o * nx + i],
                                            frac_y[(long)o * ny + j], frac_z[(long)o * nz + k], perm, grad),
                   weights);
    out[((long)k * ny + j) * nx + i] = acc;
#endif
}

#endif /* CURL */

#endif /* PYPERLIN_DIRECT_CL */
