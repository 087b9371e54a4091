/*
 * Grids, one work-item per run of samples along x (a "chunk" of RUN_CHUNK samples of a row;
 * -D GRID_RUNS=1): grid1_runs, grid2_runs and grid3_runs, each defined once. Per octave the
 * chunk takes one of the paths of runs_rows.cl (the value) or runs_derivatives.cl (the
 * derivative fields), by the masks coherent and long_runs; what it sums and how it stores the
 * sums depends on the build (the pieces below):
 *   the value                 octaves add into the output row (the first stores)
 *   -D DERIVATIVES=1|2        octaves add every component into the chunk's accumulators,
 *                             written to the output once at the end, component-major
 *   -D CURL=1                 (with DERIVATIVES=1) grid2_runs and grid3_runs: the potentials'
 *                             tables one after the other, potential p's x cells (hashed with
 *                             its own permutation) at cell_x + p * OCTAVES * nx, its perm, grad
 *                             and cube at p times CURL_PERM_ENTRIES, CURL_GRAD_ENTRIES(dim) and
 *                             CURL_CUBE_ENTRIES (curl.cl; the segments are the potentials'
 *                             common ones: hashing permutes cells). Each potential's sums are
 *                             the DERIVATIVES=1 kernels' and each velocity component the one
 *                             subtraction (or negation) of pyperlin_cl/curl.py: the same bits.
 *                             A 3D chunk holds two partials between potentials in two more
 *                             chunk arrays (runs_tables.py: CURL_HELD_ARRAYS).
 *
 * Global sizes are rounded up to whole work-groups: work-items past the grid return at once.
 *
 * The octave loops are kept rolled: unrolled, every path is copied per octave, which makes
 * PoCL's first compile of a many-octave kernel longer for no speed (docs/benchmarks.md).
 *
 * A row unpaired in some octave (a period's wrap rows) walks its own octave loop, in which
 * every plane comes from plane lookups that need no pairing; the other rows' loop stays free
 * of its lookups. Both loops give the same values (the same expressions).
 */

#ifndef PYPERLIN_RUNS_CL
#define PYPERLIN_RUNS_CL

#include "runs_rows.cl"
#include "curl.cl"
#if DERIVATIVES
#include "runs_derivatives.cl"
#endif

#ifndef LOOP_HINTS_QUIET  /* value builds: no loop hints */
#define LOOP_HINTS_QUIET
#define LOOP_HINTS_LOUD
#endif
LOOP_HINTS_QUIET  /* the loop hints the compiler cannot honour, in the loops it inlines here */

#if DERIVATIVES
/* A chunk's state: its output row, its tables and accumulators (runs_derivatives.cl), its first
 * sample and the ridged sum's per-sample signal jets. */
typedef struct {
    __global real *row;
    CHUNK_SPACE real *table, *sums;
    int first;
    __private jet *signals;
} run_t;

#define ROW_PLANES_T fields_t
#define ROW_PLANES1(grad) fields1(grad)
#define ROW_PLANES2(cy, y, paired, grad) fields2(cy, y, paired, grad)
#define ROW_PLANES3(cy, y, cz, z, paired, perm, grad, cube) fields3(cy, y, cz, z, paired, perm, grad, cube)

/* Chunk arrays a 3D curl chunk holds from one potential to the next. */
#define RUN_HELD(dim) (CURL && (dim) == 3 ? 2 : 0)

/* The chunk's arrays in the kernel's outermost block, and its state `run`. */
#define RUN_ARRAYS(run, dim, row_)                                                              \
    FIELD_TABLE(table, CHUNK_ARRAYS(dim) + RUN_HELD(dim));                                      \
    RIDGED_SIGNALS;                                                                             \
    const run_t run = {row_, table, table + TABLE_ARRAYS(dim) * RUN_CHUNK, c * RUN_CHUNK, RIDGED_SIGNALS_ARG}

/* One octave of the chunk into its accumulators (octave_fields: every row alike). */
INLINE void run_octave(const run_t run, const int o, chunk_octave_t oc, const fields_t fields, const ulong coherent,
                       const ulong long_runs, const int dim, const int paired)
{
    WITH_RIDGED_SIGNALS(oc, run.signals);
    octave_fields(run.sums, run.first, o, oc, coherent, long_runs, oc.weights, dim, fields, run.table);
}

#if CURL
/* The velocity from potential p's sums (chunk samples [run.first, last) of the row): 2D
 * vx = d psi/dy, vy = -d psi/dx; 3D, psi1's dz and dy held, then psi2's dz, until psi3 gives
 * v = (d psi3/dy - d psi2/dz, d psi1/dz - d psi3/dx, d psi2/dx - d psi1/dy). */
INLINE void run_store(const run_t run, const long count, const int last, const int dim, const int p)
{
    const int first = run.first, n = last - first;
    if (dim == 1) {  /* no 1D curl: the gradient */
        write_components(run.row, count, first, last, run.sums, dim);
        return;
    }
    CHUNK_SPACE const real *dx = run.sums + RUN_CHUNK, *dy = run.sums + 2 * RUN_CHUNK, *dz = run.sums + 3 * RUN_CHUNK;
    if (dim == 2) {
        for (int i = first; i < last; ++i) {
            run.row[i] = dy[i - first];
            run.row[count + i] = -dx[i - first];
        }
        return;
    }
    CHUNK_SPACE real *held_y = run.sums + COMPONENTS_3 * RUN_CHUNK, *held_xz = held_y + RUN_CHUNK;
    __global real *row = run.row + first;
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

/* The potentials in turn, in one rolled loop (faster than three inlined copies: docs/benchmarks.md). */
#define RUN_POTENTIALS(dim) CURL_POTENTIALS(dim)
#define POTENTIAL_LOOP _Pragma("clang loop unroll(disable)")
#else
/* The chunk's sums to the output, component c of row sample i at row[c * count + i]. */
INLINE void run_store(const run_t run, const long count, const int last, const int dim, const int p)
{
    write_components(run.row, count, run.first, last, run.sums, dim);
}
#endif
#else
/* A chunk's state: its output row, its chunk arrays and (3D random set) its side tables. */
typedef struct {
    __global real *row;
    chunk_t chunk;
    CHUNK_SPACE real *E1, *E0;
} run_t;

#define ROW_PLANES_T planes_t
#define ROW_PLANES1(grad) planes1(grad)
#define ROW_PLANES2(cy, y, paired, grad) planes2(row2(cy, y), paired, grad)
#define ROW_PLANES3(cy, y, cz, z, paired, perm, grad, cube) planes3(row3(cy, y, cz, z), paired, perm, grad, cube)

/* The side tables: 3D rows of the random set only. */
#define SIDE_ARRAYS_1 CHUNK_SPACE real *const cE1 = 0, *const cE0 = 0
#define SIDE_ARRAYS_2 SIDE_ARRAYS_1
#if GRADIENTS_EDGES
#define SIDE_ARRAYS_3 SIDE_ARRAYS_1
#else
#define SIDE_ARRAYS_3 CHUNK_ARRAY(cE1, slice); CHUNK_ARRAY(cE0, slice)
#endif
#if RIDGED
#define CHUNK_INIT {cA1, cA0, cD1, cD0, cS}
#define RIDGED_ARRAY real cS[RUN_CHUNK]
#else
#define CHUNK_INIT {cA1, cA0, cD1, cD0}
#define RIDGED_ARRAY
#endif

/* The chunk's arrays in the kernel's outermost block, and its state `run`. */
#define RUN_ARRAYS(run, dim, row_)                                                              \
    __global real *const run_row = (row_);                                                      \
    const int slice = chunk_slice();                                                            \
    CHUNK_ARRAY(cA1, slice);                                                                    \
    CHUNK_ARRAY(cA0, slice);                                                                    \
    CHUNK_ARRAY(cD1, slice);                                                                    \
    CHUNK_ARRAY(cD0, slice);                                                                    \
    SIDE_ARRAYS_##dim;                                                                          \
    RIDGED_ARRAY;                                                                               \
    const run_t run = {run_row, CHUNK_INIT, cE1, cE0}

/* One octave of the chunk into its row, its path by the masks; unpaired rows take neither the
 * long runs' path nor the side tables (their lookups need pairing). */
INLINE void run_octave(const run_t run, const int o, const chunk_octave_t oc, const planes_t planes,
                       const ulong coherent, const ulong long_runs, const int dim, const int paired)
{
    if (paired && ((long_runs >> o) & 1))
        per_long_segment(run.row, oc, planes, run.chunk);
    else if ((coherent >> o) & 1)
        per_segment(run.row, oc, planes, run.chunk);
#if !GRADIENTS_EDGES
    else if (paired && dim == 3)
        per_side_tables(run.row, oc, planes, run.chunk, run.E1, run.E0);
#endif
    else
        per_row_table(run.row, oc, planes, run.chunk);
}

/* The value is in the row already. */
INLINE void run_store(const run_t run, const long count, const int last, const int dim, const int p) {}
#endif

#ifndef RUN_POTENTIALS
#define RUN_POTENTIALS(dim) 1
#define POTENTIAL_LOOP
#endif

/* Every octave of chunk c of a 2D row j, and of a 3D row j, k; `paired` (a constant at each
 * call: the row is paired in every octave) picks the plane lookups. */
INLINE void octaves2(const run_t run, const int paired, const int c, const runs_x_t xs, const int j, const int ny,
                     __global const int *cell_y, __global const real *frac_y, __global const GRAD_T *grad)
{
#pragma clang loop unroll(disable)
    for (int o = 0; o < OCTAVES; ++o) {
        const chunk_octave_t oc = chunk_octave_of(o, c, xs);
        const ROW_PLANES_T planes = ROW_PLANES2(cell_y[(long)o * ny + j], frac_y[(long)o * ny + j], paired, grad);
        run_octave(run, o, oc, planes, xs.coherent, xs.long_runs, 2, paired);
    }
}

INLINE void octaves3(const run_t run, const int paired, const int c, const runs_x_t xs, const int j, const int ny,
                     __global const int *cell_y, __global const real *frac_y, const int k, const int nz,
                     __global const int *cell_z, __global const real *frac_z, __global const int *perm,
                     __global const GRAD_T *grad, __global const int *cube)
{
#pragma clang loop unroll(disable)
    for (int o = 0; o < OCTAVES; ++o) {
        const chunk_octave_t oc = chunk_octave_of(o, c, xs);
        const ROW_PLANES_T planes = ROW_PLANES3(cell_y[(long)o * ny + j], frac_y[(long)o * ny + j],
                                                cell_z[(long)o * nz + k], frac_z[(long)o * nz + k], paired, perm,
                                                grad, cube);
        run_octave(run, o, oc, planes, xs.coherent, xs.long_runs, 3, paired);
    }
}

__kernel void grid1_runs(__global real *restrict out, const int nx, const int nchunks, RUNS_X_ARGS,
                         __global const int *restrict perm, __global const GRAD_T *restrict grad,
                         __global const real *restrict weights)
{
    const int c = get_global_id(0);
    if (c >= nchunks)
        return;
    RUN_ARRAYS(run, 1, out);
    const runs_x_t xs = RUNS_X;
    const ROW_PLANES_T planes = ROW_PLANES1(grad);
#pragma clang loop unroll(disable)
    for (int o = 0; o < OCTAVES; ++o)
        run_octave(run, o, chunk_octave_of(o, c, xs), planes, coherent, long_runs, 1, 1);
    run_store(run, nx, min(nx, (c + 1) * RUN_CHUNK), 1, 0);
}

__kernel void grid2_runs(__global real *restrict out, const int nx, const int ny, const int nchunks, RUNS_X_ARGS,
                         AXIS_ARGS(y), __global const int *restrict perm, __global const GRAD_T *restrict grad,
                         __global const real *restrict weights)
{
    const int c = get_global_id(0), j = get_global_id(1);
    if (c >= nchunks || j >= ny)
        return;
    RUN_ARRAYS(run, 2, out + (long)j * nx);
    const runs_x_t xs = RUNS_X;
    if (rows_paired2(cell_y + j, ny))
        octaves2(run, 1, c, xs, j, ny, cell_y, frac_y, grad);
    else
        octaves2(run, 0, c, xs, j, ny, cell_y, frac_y, grad);
    run_store(run, (long)nx * ny, min(nx, (c + 1) * RUN_CHUNK), 2, 0);
}

__kernel void grid3_runs(__global real *restrict out, const int nx, const int ny, const int nz, const int nchunks,
                         RUNS_X_ARGS, AXIS_ARGS(y), AXIS_ARGS(z), __global const int *restrict perm,
                         __global const GRAD_T *restrict grad, __global const int *restrict cube,
                         __global const real *restrict weights)
{
    const int c = get_global_id(0), j = get_global_id(1), k = get_global_id(2);
    if (c >= nchunks || j >= ny || k >= nz)
        return;
    RUN_ARRAYS(run, 3, out + ((long)k * ny + j) * nx);
    const int paired = rows_paired3(cell_y + j, ny, cell_z + k, nz);
    POTENTIAL_LOOP
    for (int p = 0; p < RUN_POTENTIALS(3); ++p) {
        runs_x_t xs = RUNS_X;
        xs.cell_x += p * (long)OCTAVES * nx;
        __global const int *pp = perm + p * CURL_PERM_ENTRIES, *pc = cube + p * CURL_CUBE_ENTRIES;
        __global const GRAD_T *pg = grad + p * CURL_GRAD_ENTRIES(3);
        if (paired)
            octaves3(run, 1, c, xs, j, ny, cell_y, frac_y, k, nz, cell_z, frac_z, pp, pg, pc);
        else
            octaves3(run, 0, c, xs, j, ny, cell_y, frac_y, k, nz, cell_z, frac_z, pp, pg, pc);
        run_store(run, (long)nx * ny * nz, min(nx, (c + 1) * RUN_CHUNK), 3, p);
    }
}

LOOP_HINTS_LOUD

#endif /* PYPERLIN_RUNS_CL */
