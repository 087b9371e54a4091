/*
 * 4D grids, one work-item per run of samples along x (-D GRID_RUNS=1): the 3D runs kernels'
 * scheme (runs.cl, runs_rows.cl) with the plane constants of 4D rows (runs4_planes.cl). The
 * launch is 3D: (chunk, y, z and w together as k = l * nz + z).
 *
 * Per octave a chunk takes one of three paths, as in 3D: long segments one by one, segments'
 * cell constants then samples, or the row's table of all 256 planes. 4D rows are never
 * "paired": each plane's corners are looked up one by one, so a period's wrap rows need no
 * path of their own. Every path evaluates the same expressions: a sample's value depends only
 * on its cell, its row and its fraction (bitwise the same for any tiling).
 */

#ifndef PYPERLIN_RUNS4_CL
#define PYPERLIN_RUNS4_CL

#include "runs_rows.cl"
#include "runs4_planes.cl"

INLINE void per_long_segment4(__global real *row, const chunk_octave_t oc, const row4_t r,
                              __global const int *perm, __global const GRAD_T *grad)
{
    for (int s = oc.s_begin; s < oc.s_end; ++s) {
        const int start = oc.seg_start[s], stop = oc.seg_start[s + 1];
        samples_from_cell(row, start, stop, oc, cell_constants4(r, oc.cells[start], perm, grad));
    }
}

INLINE void per_segment4(__global real *row, const chunk_octave_t oc, const row4_t r, __global const int *perm,
                         __global const GRAD_T *grad, const chunk_t chunk)
{
#pragma clang loop interleave_count(2)
    for (int s = oc.s_begin; s < oc.s_end; ++s) {
        const cell_t k = cell_constants4(r, oc.cells[oc.seg_start[s]], perm, grad);
        chunk.A1[s - oc.s_begin] = k.A1;
        chunk.A0[s - oc.s_begin] = k.A0;
        chunk.D1[s - oc.s_begin] = k.D1;
        chunk.D0[s - oc.s_begin] = k.D0;
    }
    samples_from_segments(row, oc, chunk);
}

INLINE void per_row_table4(__global real *row, const chunk_octave_t oc, const row4_t r, __global const int *perm,
                           __global const GRAD_T *grad, const chunk_t chunk)
{
    for (int a = 0; a < 256; ++a) {
        real s1, s0;
        plane4(a, r, perm, grad, &s1, &s0);
        chunk.A1[a] = s1;
        chunk.A0[a] = s0;
    }
    samples_from_row_table(row, oc, chunk);
}

__kernel void grid4_runs(__global real *restrict out, const int nx, const int ny, const int nz, const int nw,
                         const int nchunks, const ulong coherent, const ulong long_runs,
                         __global const int *restrict chunk_first, __global const int *restrict seg_start,
                         __global const int *restrict seg_of,
                         __global const int *restrict cell_x, __global const real *restrict frac_x,
                         __global const int *restrict cell_y, __global const real *restrict frac_y,
                         __global const int *restrict cell_z, __global const real *restrict frac_z,
                         __global const int *restrict cell_w, __global const real *restrict frac_w,
                         __global const int *restrict perm, __global const GRAD_T *restrict grad,
                         __global const real *restrict weights)
{
    const int c = get_global_id(0), j = get_global_id(1), kl = get_global_id(2);
    if (c >= nchunks || j >= ny || kl >= nz * nw)
        return;
    const int k = kl % nz, l = kl / nz;
    __global real *row = out + ((long)kl * ny + j) * nx;
    const int slice = chunk_slice();
    CHUNK_ARRAY(cA1, slice);
    CHUNK_ARRAY(cA0, slice);
    CHUNK_ARRAY(cD1, slice);
    CHUNK_ARRAY(cD0, slice);
    const chunk_t chunk = {cA1, cA0, cD1, cD0};
#pragma clang loop unroll(disable)
    for (int o = 0; o < OCTAVES; ++o) {
        const chunk_octave_t oc = chunk_octave(o, c, nx, nchunks, chunk_first, seg_start, seg_of, cell_x, frac_x,
                                               weights);
        const row4_t r = row4(cell_y[(long)o * ny + j], frac_y[(long)o * ny + j], cell_z[(long)o * nz + k],
                              frac_z[(long)o * nz + k], cell_w[(long)o * nw + l], frac_w[(long)o * nw + l]);
        if ((long_runs >> o) & 1)
            per_long_segment4(row, oc, r, perm, grad);
        else if ((coherent >> o) & 1)
            per_segment4(row, oc, r, perm, grad, chunk);
        else
            per_row_table4(row, oc, r, perm, grad, chunk);
    }
}

#endif /* PYPERLIN_RUNS4_CL */
