/*
 * Grids, one work-item per run of samples along x (a "chunk" of RUN_CHUNK samples of a row;
 * -D GRID_RUNS=1). Per octave, the chunk takes one of the paths of runs_rows.cl, with the
 * plane arithmetic of runs_planes.cl.
 *
 * Global sizes are rounded up to whole work-groups: work-items past the grid return at once.
 *
 * The octave loops are kept rolled: unrolled, every path is copied per octave, which makes
 * PoCL's first compile of a many-octave kernel several times longer for no speed.
 *
 * A row unpaired in some octave (a period's wrap rows) walks its own octave loop, in which
 * every plane comes from plane lookups that need no pairing; the other rows' loop stays free
 * of its lookups. Both loops give the same values (the same expressions).
 *
 * Built with -D DERIVATIVES=1|2, the kernels of the same names in runs_derivatives.cl also
 * write the derivatives.
 */

#ifndef PYPERLIN_RUNS_CL
#define PYPERLIN_RUNS_CL

#include "runs_rows.cl"

#if DERIVATIVES
#include "runs_derivatives.cl"
#else

__kernel void grid1_runs(__global real *restrict out, const int nx, const int nchunks,
                         const ulong coherent, const ulong long_runs,
                         __global const int *restrict chunk_first, __global const int *restrict seg_start,
                         __global const int *restrict seg_of,
                         __global const int *restrict cell_x, __global const real *restrict frac_x,
                         __global const int *restrict perm, __global const GRAD_T *restrict grad,
                         __global const real *restrict weights)
{
    const int c = get_global_id(0);
    if (c >= nchunks)
        return;
    __global real *row = out;
    const int slice = chunk_slice();
    CHUNK_ARRAY(cA1, slice);
    CHUNK_ARRAY(cA0, slice);
    CHUNK_ARRAY(cD1, slice);
    CHUNK_ARRAY(cD0, slice);
#if RIDGED
    real cS[RUN_CHUNK];
    const chunk_t chunk = {cA1, cA0, cD1, cD0, cS};
#else
    const chunk_t chunk = {cA1, cA0, cD1, cD0};
#endif
    const planes_t planes = planes1(grad);
#pragma clang loop unroll(disable)
    for (int o = 0; o < OCTAVES; ++o) {
        const chunk_octave_t oc = chunk_octave(o, c, nx, nchunks, chunk_first, seg_start, seg_of, cell_x, frac_x,
                                               weights);
        if ((long_runs >> o) & 1)
            per_long_segment(row, oc, planes, chunk);
        else if ((coherent >> o) & 1)
            per_segment(row, oc, planes, chunk);
        else
            per_row_table(row, oc, planes, chunk);
    }
}

__kernel void grid2_runs(__global real *restrict out, const int nx, const int ny, const int nchunks,
                         const ulong coherent, const ulong long_runs,
                         __global const int *restrict chunk_first, __global const int *restrict seg_start,
                         __global const int *restrict seg_of,
                         __global const int *restrict cell_x, __global const real *restrict frac_x,
                         __global const int *restrict cell_y, __global const real *restrict frac_y,
                         __global const int *restrict perm, __global const GRAD_T *restrict grad,
                         __global const real *restrict weights)
{
    const int c = get_global_id(0), j = get_global_id(1);
    if (c >= nchunks || j >= ny)
        return;
    __global real *row = out + (long)j * nx;
    const int slice = chunk_slice();
    CHUNK_ARRAY(cA1, slice);
    CHUNK_ARRAY(cA0, slice);
    CHUNK_ARRAY(cD1, slice);
    CHUNK_ARRAY(cD0, slice);
#if RIDGED
    real cS[RUN_CHUNK];
    const chunk_t chunk = {cA1, cA0, cD1, cD0, cS};
#else
    const chunk_t chunk = {cA1, cA0, cD1, cD0};
#endif
    if (rows_paired2(cell_y + j, ny)) {
#pragma clang loop unroll(disable)
        for (int o = 0; o < OCTAVES; ++o) {
            const chunk_octave_t oc = chunk_octave(o, c, nx, nchunks, chunk_first, seg_start, seg_of, cell_x, frac_x,
                                                   weights);
            const planes_t planes = planes2(row2(cell_y[(long)o * ny + j], frac_y[(long)o * ny + j]), 1, grad);
            if ((long_runs >> o) & 1)
                per_long_segment(row, oc, planes, chunk);
            else if ((coherent >> o) & 1)
                per_segment(row, oc, planes, chunk);
            else
                per_row_table(row, oc, planes, chunk);
        }
    } else {
#pragma clang loop unroll(disable)
        for (int o = 0; o < OCTAVES; ++o) {
            const chunk_octave_t oc = chunk_octave(o, c, nx, nchunks, chunk_first, seg_start, seg_of, cell_x, frac_x,
                                                   weights);
            const planes_t planes = planes2(row2(cell_y[(long)o * ny + j], frac_y[(long)o * ny + j]), 0, grad);
            if ((coherent >> o) & 1)
                per_segment(row, oc, planes, chunk);
            else
                per_row_table(row, oc, planes, chunk);
        }
    }
}

__kernel void grid3_runs(__global real *restrict out, const int nx, const int ny, const int nz, const int nchunks,
                         const ulong coherent, const ulong long_runs,
                         __global const int *restrict chunk_first, __global const int *restrict seg_start,
                         __global const int *restrict seg_of,
                         __global const int *restrict cell_x, __global const real *restrict frac_x,
                         __global const int *restrict cell_y, __global const real *restrict frac_y,
                         __global const int *restrict cell_z, __global const real *restrict frac_z,
                         __global const int *restrict perm, __global const GRAD_T *restrict grad,
                         __global const int *restrict cube, __global const real *restrict weights)
{
    const int c = get_global_id(0), j = get_global_id(1), k = get_global_id(2);
    if (c >= nchunks || j >= ny || k >= nz)
        return;
    __global real *row = out + ((long)k * ny + j) * nx;
    const int slice = chunk_slice();
    CHUNK_ARRAY(cA1, slice);
    CHUNK_ARRAY(cA0, slice);
    CHUNK_ARRAY(cD1, slice);
    CHUNK_ARRAY(cD0, slice);
#if !GRADIENTS_EDGES
    CHUNK_ARRAY(cE1, slice);
    CHUNK_ARRAY(cE0, slice);
#endif
#if RIDGED
    real cS[RUN_CHUNK];
    const chunk_t chunk = {cA1, cA0, cD1, cD0, cS};
#else
    const chunk_t chunk = {cA1, cA0, cD1, cD0};
#endif
    if (rows_paired3(cell_y + j, ny, cell_z + k, nz)) {
#pragma clang loop unroll(disable)
        for (int o = 0; o < OCTAVES; ++o) {
            const chunk_octave_t oc = chunk_octave(o, c, nx, nchunks, chunk_first, seg_start, seg_of, cell_x, frac_x,
                                                   weights);
            const row3_t r = row3(cell_y[(long)o * ny + j], frac_y[(long)o * ny + j],
                                  cell_z[(long)o * nz + k], frac_z[(long)o * nz + k]);
            const planes_t planes = planes3(r, 1, perm, grad, cube);
            if ((long_runs >> o) & 1)
                per_long_segment(row, oc, planes, chunk);
            else if ((coherent >> o) & 1)
                per_segment(row, oc, planes, chunk);
            else
#if GRADIENTS_EDGES
                per_row_table(row, oc, planes, chunk);
#else
                per_side_tables(row, oc, planes, chunk, cE1, cE0);
#endif
        }
    } else {
#pragma clang loop unroll(disable)
        for (int o = 0; o < OCTAVES; ++o) {
            const chunk_octave_t oc = chunk_octave(o, c, nx, nchunks, chunk_first, seg_start, seg_of, cell_x, frac_x,
                                                   weights);
            const row3_t r = row3(cell_y[(long)o * ny + j], frac_y[(long)o * ny + j],
                                  cell_z[(long)o * nz + k], frac_z[(long)o * nz + k]);
            const planes_t planes = planes3(r, 0, perm, grad, cube);
            if ((coherent >> o) & 1)
                per_segment(row, oc, planes, chunk);
            else
                per_row_table(row, oc, planes, chunk);
        }
    }
}

#endif /* DERIVATIVES */

#endif /* PYPERLIN_RUNS_CL */
