/*
 * The derivative path of the 4D runs grid kernel (-D DERIVATIVES=1|2; runs4.cl defines
 * grid4_runs): one work-item per chunk of a row as for the value, the output holding every
 * component (component c of sample s at out[c * count + s], count = nx ny nz nw).
 *
 * Per octave the chunk walks its segments (the runs of samples in one x cell): per segment the
 * row's cell constants (the value kernels' plane constants, cell_constants4) and the 16
 * corner gradients are looked up once; per sample the value comes from the cell constants as
 * the value kernels compute it (their bits), the derivatives from the sample's jet of the
 * corner gradients (noise4_derivatives.cl: sample_jet4). Octaves add into the output (the
 * first stores), with add_octave_jet4, which sums the point kernels' octaves, so that at()
 * gives the grids' bits. The ridged sum (-D RIDGED=1) chains each sample's signal jet from the
 * octave before (ridged_signal_jet4), kept per sample in a private chunk array.
 */

#ifndef PYPERLIN_RUNS4_DERIVATIVES_CL
#define PYPERLIN_RUNS4_DERIVATIVES_CL

#include "runs_rows.cl"
#include "noise4_derivatives.cl"

/* A 4D chunk's state: its output row, the launch's samples, the ridged sum's signal jets. */
typedef struct {
    __global real *row;
    long count;
    __private jet4 *signals;
} run4_t;

#define RUN4_T run4_t
#if RIDGED
#define RUN4_ARRAYS(run, row_, count) jet4 signals[RUN_CHUNK]; const run4_t run = {row_, count, signals}
#else
#define RUN4_ARRAYS(run, row_, count) const run4_t run = {row_, count, 0}
#endif
/* Every row as unpaired (cell_constants4 looks each corner up: the same values). */
#define RUN4_ROWS_PAIRED(cy, y_stride, cz, z_stride, cw, w_stride) 0

/* The previous ridged signal jet of the chunk's sample q (none without the ridged sum). */
INLINE __private jet4 *sample_signal4(const run4_t run, const int q)
{
#if RIDGED
    return run.signals + q;
#else
    return 0;
#endif
}

/* Components a 4D sample holds, at o[c * count] (store_jet4's layout). */
INLINE jet4 load_jet4(__global const real *o, const long count)
{
    jet4 j;
    j.v = o[0];
#pragma unroll
    for (int k = 0; k < 4; ++k)
        j.d[k] = o[(1 + k) * count];
#if DERIVATIVES > 1
#pragma unroll
    for (int p = 0; p < 10; ++p)
        j.h[p] = o[(5 + p) * count];
#endif
    return j;
}

/* Adds (store: stores) octave oct of one sample to its components at o[c * count]: the sums
 * as they stand (zero before the first octave) through add_octave_jet4, statement by statement
 * the point kernels' sum (so also their contraction). */
INLINE void add_sample_jet4(__global real *o, const long count, const int store, const real value, const jet4 n,
                            __global const real *weights, const int oct, __private jet4 *previous)
{
    jet4 sum = store ? jet4_zero() : load_jet4(o, count);
    add_octave_jet4(&sum, previous, value, n, weights, oct);
    store_jet4(o, count, 0, sum);
}

/* One octave of a 4D chunk (row y, z, w cells and fractions) into the output, segment by
 * segment. */
INLINE void run_octave4(const run4_t run, const int o, const chunk_octave_t oc, const int paired, const int cy,
                        const real fy, const int cz, const real fz, const int cw, const real fw, const ulong coherent,
                        const ulong long_runs, __global const int *perm, __global const GRAD_T *grad)
{
    const row4_t r = row4(cy, fy, cz, fz, cw, fw);
    for (int s = oc.s_begin; s < oc.s_end; ++s) {
        const int start = oc.seg_start[s], stop = oc.seg_start[s + 1];
        const int cx = oc.cells[start];
        const cell_t cell = cell_constants4(r, paired, cx, perm, grad);
        real g[64];
        corner_gradients4(cx, cy, cz, cw, perm, grad, g);
        for (int i = start; i < stop; ++i) {
            const real x = oc.fracs[i];
            const jet4 n = sample_jet4(g, x, fy, fz, fw);
            add_sample_jet4(run.row + i, run.count, oc.first, along_x(x, cell.A1, cell.A0, cell.D1, cell.D0), n,
                            oc.weights, o, sample_signal4(run, i - oc.sample0));
        }
    }
}

#endif /* PYPERLIN_RUNS4_DERIVATIVES_CL */
