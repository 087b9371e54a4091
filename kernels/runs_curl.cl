/*
 * Curl noise in one launch, one work-item per chunk of a row (-D CURL=1 -D DERIVATIVES=1
 * -D GRID_RUNS=1): grid2_runs and grid3_runs with the arguments of runs_derivatives.cl's,
 * whose tables hold those of the potentials one after the other: potential p's x cells (hashed
 * with its own permutation) at cell_x + p * OCTAVES * nx, its perm, grad and cube at p times
 * CURL_PERM_ENTRIES, CURL_GRAD_ENTRIES(dim) and CURL_CUBE_ENTRIES (pyperlin_cl/engine/fused_curl.py
 * concatenates them; the segments are the potentials' common ones: hashing permutes cells).
 * 3D: three potentials, out holds vx, vy, vz,
 *     v = (d psi3/dy - d psi2/dz, d psi1/dz - d psi3/dx, d psi2/dx - d psi1/dy);
 * 2D: one potential, vx = d psi/dy, vy = -d psi/dx.
 * Each potential's sums are those of the DERIVATIVES=1 kernels (chunk_sums2, chunk_sums3: the
 * same statements) and each component the one subtraction (or negation) of
 * pyperlin_cl/curl.py's combination of those grids: the same bits. Between potentials a chunk
 * holds two partials in two more chunk arrays (runs_tables.py: CURL_HELD_ARRAYS).
 */

#ifndef PYPERLIN_RUNS_CURL_CL
#define PYPERLIN_RUNS_CURL_CL

#include "curl.cl"

/* Partials a 3D chunk holds from one potential to the next. */
#define CURL_HELD 2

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
    FIELD_TABLE(table, CHUNK_ARRAYS(2));
    RIDGED_SIGNALS;
    const int first = c * RUN_CHUNK, last = min(nx, first + RUN_CHUNK);
    CHUNK_SPACE real *sums = table + TABLE_ARRAYS(2) * RUN_CHUNK;
    chunk_sums2(sums, table, c, j, nx, ny, nchunks, coherent, long_runs, chunk_first, seg_start, seg_of,
                cell_x, frac_x, cell_y, frac_y, grad, weights, RIDGED_SIGNALS_ARG);
    const long count = (long)nx * ny;
    __global real *row = out + (long)j * nx;
    CHUNK_SPACE const real *dx = sums + RUN_CHUNK, *dy = sums + 2 * RUN_CHUNK;
    for (int i = first; i < last; ++i) {
        row[i] = dy[i - first];
        row[count + i] = -dx[i - first];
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
    FIELD_TABLE(table, CHUNK_ARRAYS(3) + CURL_HELD);
    RIDGED_SIGNALS;  /* each potential's own: its first octave sets them */
    const int first = c * RUN_CHUNK, last = min(nx, first + RUN_CHUNK), n = last - first;
    CHUNK_SPACE real *sums = table + TABLE_ARRAYS(3) * RUN_CHUNK;
    CHUNK_SPACE const real *dx = sums + RUN_CHUNK, *dy = sums + 2 * RUN_CHUNK, *dz = sums + 3 * RUN_CHUNK;
    /* held: psi1's dz (for vy) and, from psi1 to psi2, psi1's dy (for vz), then psi2's dz (for vx) */
    CHUNK_SPACE real *held_y = sums + COMPONENTS_3 * RUN_CHUNK, *held_xz = held_y + RUN_CHUNK;
    const long count = (long)nx * ny * nz;
    __global real *row = out + ((long)k * ny + j) * nx + first;
    /* the potentials in turn, in one rolled loop (three inlined copies measured 8 % slower) */
#pragma clang loop unroll(disable)
    for (int p = 0; p < 3; ++p) {
        chunk_sums3(sums, table, c, j, k, nx, ny, nz, nchunks, coherent, long_runs, chunk_first, seg_start, seg_of,
                    cell_x + p * (long)OCTAVES * nx, frac_x, cell_y, frac_y, cell_z, frac_z,
                    perm + p * CURL_PERM_ENTRIES, grad + p * CURL_GRAD_ENTRIES(3), cube + p * CURL_CUBE_ENTRIES,
                    weights, RIDGED_SIGNALS_ARG);
        if (p == 0) {
            for (int q = 0; q < n; ++q) {
                held_y[q] = dz[q];
                held_xz[q] = dy[q];
            }
        } else if (p == 1) {
            for (int q = 0; q < n; ++q) {
                row[2 * count + q] = dx[q] - held_xz[q];  /* vz = d psi2/dx - d psi1/dy */
                held_xz[q] = dz[q];
            }
        } else {
            for (int q = 0; q < n; ++q) {
                row[q] = dy[q] - held_xz[q];              /* vx = d psi3/dy - d psi2/dz */
                row[count + q] = held_y[q] - dx[q];       /* vy = d psi1/dz - d psi3/dx */
            }
        }
    }
}

#endif /* PYPERLIN_RUNS_CURL_CL */
