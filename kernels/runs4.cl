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
 * Every path evaluates the same expressions: a sample's value depends only on its cell, its
 * row and its fraction (bitwise the same for any tiling).
 *
 * grid4_runs is defined once; with -D DERIVATIVES=1|2 each octave of a chunk takes the
 * derivative path of runs4_derivatives.cl instead (run_octave4), on every row as if unpaired.
 */

#ifndef PYPERLIN_RUNS4_CL
#define PYPERLIN_RUNS4_CL

#include "runs.cl"
#include "runs4_planes.cl"
#if DERIVATIVES
#include "runs4_derivatives.cl"
#endif

#if !DERIVATIVES
#define RUN4_T run_t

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

/* One octave of a 4D chunk (row constants r) into its row, its path by the masks. */
INLINE void run_octave4(const run_t run, const int o, const chunk_octave_t oc, const int paired, const int cy,
                        const real fy, const int cz, const real fz, const int cw, const real fw, const ulong coherent,
                        const ulong long_runs, __global const int *perm, __global const GRAD_T *grad)
{
    const row4_t r = row4(cy, fy, cz, fz, cw, fw);
    if ((long_runs >> o) & 1)
        per_long_segment4(run.row, oc, r, paired, perm, grad, run.chunk);
    else if ((coherent >> o) & 1)
        per_segment4(run.row, oc, r, paired, perm, grad, run.chunk);
    else
        per_row_table4(run.row, oc, r, paired, perm, grad, run.chunk);
}

#define RUN4_ARRAYS(run, row_, count) RUN_ARRAYS(run, 4, row_)
#define SIDE_ARRAYS_4 SIDE_ARRAYS_1
#define RUN4_ROWS_PAIRED(cy, y_stride, cz, z_stride, cw, w_stride) rows_paired4(cy, y_stride, cz, z_stride, cw, w_stride)
#endif /* !DERIVATIVES */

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
INLINE void octaves4(const RUN4_T run, const int paired, const int c, const runs_x_t xs, const int j, const int ny,
                     __global const int *cell_y, __global const real *frac_y, const int k, const int nz,
                     __global const int *cell_z, __global const real *frac_z, const int l, const int nw,
                     __global const int *cell_w, __global const real *frac_w, __global const int *perm,
                     __global const GRAD_T *grad)
{
#pragma clang loop unroll(disable)
    for (int o = 0; o < OCTAVES; ++o) {
        const chunk_octave_t oc = chunk_octave_of(o, c, xs);
        const int cy = cell_y[(long)o * ny + j], cz = cell_z[(long)o * nz + k], cw = cell_w[(long)o * nw + l];
        const real fy = frac_y[(long)o * ny + j], fz = frac_z[(long)o * nz + k], fw = frac_w[(long)o * nw + l];
        run_octave4(run, o, oc, paired, cy, fy, cz, fz, cw, fw, xs.coherent, xs.long_runs, perm, grad);
    }
}

__kernel void grid4_runs(__global real *restrict out, const int nx, const int ny, const int nz, const int nw,
                         const int nchunks, RUNS_X_ARGS, AXIS_ARGS(y), AXIS_ARGS(z), AXIS_ARGS(w),
                         __global const int *restrict perm, __global const GRAD_T *restrict grad,
                         __global const real *restrict weights)
{
    const int c = get_global_id(0), j = get_global_id(1), kl = get_global_id(2);
    if (c >= nchunks || j >= ny || kl >= nz * nw)
        return;
    const int l = kl / nz, k = kl - l * nz;  /* not kl % nz: its div-rem pair leaves a freeze Oclgrind cannot run */
    RUN4_ARRAYS(run, out + ((long)kl * ny + j) * nx, (long)nx * ny * nz * nw);
    const runs_x_t xs = RUNS_X;
    if (RUN4_ROWS_PAIRED(cell_y + j, ny, cell_z + k, nz, cell_w + l, nw))
        octaves4(run, 1, c, xs, j, ny, cell_y, frac_y, k, nz, cell_z, frac_z, l, nw, cell_w, frac_w, perm, grad);
    else
        octaves4(run, 0, c, xs, j, ny, cell_y, frac_y, k, nz, cell_z, frac_z, l, nw, cell_w, frac_w, perm, grad);
}

#endif /* PYPERLIN_RUNS4_CL */
