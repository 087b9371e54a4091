/*
 * 4D grids, one work-item per run of samples along x (-D GRID_RUNS=1): the 3D runs kernels'
 * scheme (runs.cl, runs_rows.cl) with the plane constants of 4D rows (runs4_planes.cl). The
 * launch is 3D: (chunk, y, z and w together as k = l * nz + z).
 *
 * Per octave a chunk takes one of three paths, as in 3D: long segments one by one, segments'
 * cell constants then samples, or the row's table of all 256 planes. 4D rows are never
 * "paired" as in 3D when their y, z and w corners are neighbours in every octave (all rows
 * without a period): one paired table entry then holds two corners; other rows (a period's
 * wrap rows) look each corner up. Both give the same values. With the ridged sum (-D RIDGED=1)
 * each sample's previous signal stays in a private chunk array, as in 3D (runs_rows.cl).
 * Built with -D DERIVATIVES=1|2, runs4_derivatives.cl has the kernel of the same name. Every path evaluates the same expressions: a sample's value depends only
 * on its cell, its row and its fraction (bitwise the same for any tiling).
 */

#ifndef PYPERLIN_RUNS4_CL
#define PYPERLIN_RUNS4_CL

#include "runs_rows.cl"
#include "runs4_planes.cl"

#if DERIVATIVES
#include "runs4_derivatives.cl"
#else

INLINE void per_long_segment4(__global real *row, const chunk_octave_t oc, const row4_t r, const int paired,
                              __global const int *perm, __global const GRAD_T *grad, const chunk_t chunk)
{
    for (int s = oc.s_begin; s < oc.s_end; ++s) {
        const int start = oc.seg_start[s], stop = oc.seg_start[s + 1];
        samples_from_cell(row, start, stop, oc, cell_constants4(r, paired, oc.cells[start], perm, grad), chunk);
    }
}

/* Whether each segment of the chunk but the last lies in the cell just above the one before
 * (its low corner is the previous one's high corner): true for increasing x whenever the
 * octave is coherent (3 or more samples a cell). */
INLINE int consecutive_cells(const chunk_octave_t oc)
{
    int consecutive = 1;
    for (int s = oc.s_begin; s + 1 < oc.s_end; ++s)
        consecutive &= cell_lo(oc.cells[oc.seg_start[s + 1]]) == cell_hi(oc.cells[oc.seg_start[s]]);
    return consecutive;
}

/* The cell constants of every segment (chunk arrays), then every sample from them. 4D planes
 * cost twice the 3D ones: where the segments' cells are consecutive, a plane shared by two
 * neighbouring cells is computed once (the plane of segment s + 1's low corner is that of
 * segment s's high corner: the very same values). */
INLINE void per_segment4(__global real *row, const chunk_octave_t oc, const row4_t r, const int paired,
                         __global const int *perm, __global const GRAD_T *grad, const chunk_t chunk)
{
    const int n = oc.s_end - oc.s_begin;
    if (n > 1 && consecutive_cells(oc)) {
#pragma clang loop interleave_count(2)
        for (int s = oc.s_begin; s < oc.s_end; ++s) {
            real s1, s0;
            plane4(cell_lo(oc.cells[oc.seg_start[s]]), r, paired, perm, grad, &s1, &s0);
            chunk.A1[s - oc.s_begin] = s1;
            chunk.A0[s - oc.s_begin] = s0;
        }
        real t1, t0;
        plane4(cell_hi(oc.cells[oc.seg_start[oc.s_end - 1]]), r, paired, perm, grad, &t1, &t0);
        for (int q = 0; q < n; ++q) {
            const real b1 = q + 1 < n ? chunk.A1[q + 1] : t1, b0 = q + 1 < n ? chunk.A0[q + 1] : t0;
            chunk.D1[q] = diff_slope(chunk.A1[q], b1);
            chunk.D0[q] = diff_offset(chunk.A0[q], b1, b0);
        }
    } else {
#pragma clang loop interleave_count(2)
        for (int s = oc.s_begin; s < oc.s_end; ++s) {
            const cell_t k = cell_constants4(r, paired, oc.cells[oc.seg_start[s]], perm, grad);
            chunk.A1[s - oc.s_begin] = k.A1;
            chunk.A0[s - oc.s_begin] = k.A0;
            chunk.D1[s - oc.s_begin] = k.D1;
            chunk.D0[s - oc.s_begin] = k.D0;
        }
    }
    samples_from_segments(row, oc, chunk);
}

INLINE void per_row_table4(__global real *row, const chunk_octave_t oc, const row4_t r, const int paired,
                           __global const int *perm,
                           __global const GRAD_T *grad, const chunk_t chunk)
{
    for (int a = 0; a < 256; ++a) {
        real s1, s0;
        plane4(a, r, paired, perm, grad, &s1, &s0);
        chunk.A1[a] = s1;
        chunk.A0[a] = s0;
    }
    samples_from_row_table(row, oc, chunk);
}

/* Whether a 4D row is paired in every octave: its y, z and w cells all have neighbouring corners. */
INLINE int rows_paired4(__global const int *cy, int y_stride, __global const int *cz, int z_stride,
                        __global const int *cw, int w_stride)
{
    int paired = 1;
    for (int o = 0; o < OCTAVES; ++o)
        paired &= next_corner(cell_lo(cy[(long)o * y_stride]), cell_hi(cy[(long)o * y_stride]))
                & next_corner(cell_lo(cz[(long)o * z_stride]), cell_hi(cz[(long)o * z_stride]))
                & next_corner(cell_lo(cw[(long)o * w_stride]), cell_hi(cw[(long)o * w_stride]));
    return paired;
}

/* One chunk's octaves; the kernel calls it with a constant `paired`, so each copy keeps its
 * own plane lookups only. */
INLINE void octaves4(__global real *row, const int c, const int j, const int k, const int l, const int nx,
                     const int ny, const int nz, const int nw, const int nchunks, const ulong coherent,
                     const ulong long_runs, __global const int *chunk_first, __global const int *seg_start,
                     __global const int *seg_of, __global const int *cell_x, __global const real *frac_x,
                     __global const int *cell_y, __global const real *frac_y, __global const int *cell_z,
                     __global const real *frac_z, __global const int *cell_w, __global const real *frac_w,
                     __global const int *perm, __global const GRAD_T *grad, __global const real *weights,
                     const chunk_t chunk, const int paired)
{
#pragma clang loop unroll(disable)
    for (int o = 0; o < OCTAVES; ++o) {
        const chunk_octave_t oc = chunk_octave(o, c, nx, nchunks, chunk_first, seg_start, seg_of, cell_x, frac_x,
                                               weights);
        const row4_t r = row4(cell_y[(long)o * ny + j], frac_y[(long)o * ny + j], cell_z[(long)o * nz + k],
                              frac_z[(long)o * nz + k], cell_w[(long)o * nw + l], frac_w[(long)o * nw + l]);
        if ((long_runs >> o) & 1)
            per_long_segment4(row, oc, r, paired, perm, grad, chunk);
        else if ((coherent >> o) & 1)
            per_segment4(row, oc, r, paired, perm, grad, chunk);
        else
            per_row_table4(row, oc, r, paired, perm, grad, chunk);
    }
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
#if RIDGED
    real cS[RUN_CHUNK];
    const chunk_t chunk = {cA1, cA0, cD1, cD0, cS};
#else
    const chunk_t chunk = {cA1, cA0, cD1, cD0};
#endif
    if (rows_paired4(cell_y + j, ny, cell_z + k, nz, cell_w + l, nw))
        octaves4(row, c, j, k, l, nx, ny, nz, nw, nchunks, coherent, long_runs, chunk_first, seg_start, seg_of,
                 cell_x, frac_x, cell_y, frac_y, cell_z, frac_z, cell_w, frac_w, perm, grad, weights, chunk, 1);
    else
        octaves4(row, c, j, k, l, nx, ny, nz, nw, nchunks, coherent, long_runs, chunk_first, seg_start, seg_of,
                 cell_x, frac_x, cell_y, frac_y, cell_z, frac_z, cell_w, frac_w, perm, grad, weights, chunk, 0);
}

#endif /* DERIVATIVES */

#endif /* PYPERLIN_RUNS4_CL */
