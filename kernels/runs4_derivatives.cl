/*
 * The 4D runs grid kernel with derivatives (-D DERIVATIVES=1|2; runs4.cl has it for 0): the same
 * name and arguments, one work-item per chunk of a row as there, the output holding every
 * component (component c of sample s at out[c * count + s], count = nx ny nz nw).
 *
 * Per octave the chunk walks its segments (the runs of samples in one x cell): per segment the
 * row's cell constants (the value kernels' plane constants, cell_constants4) and the 16
 * corner gradients are looked up once; per sample the value comes from the cell constants as
 * the value kernels compute it (their bits), the derivatives from the sample's jet of the
 * corner gradients (noise4_derivatives.cl: sample_jet4). Octaves add into the output (the
 * first stores), with the statements of add_octave_jet4, which sums the point kernels'
 * octaves, so that at() gives the grids' bits. The ridged sum (-D RIDGED=1) chains each sample's
 * signal jet from the octave before (ridged_signal_jet4), kept per sample in a private chunk array.
 */

#ifndef PYPERLIN_RUNS4_DERIVATIVES_CL
#define PYPERLIN_RUNS4_DERIVATIVES_CL

#include "runs_rows.cl"
#include "noise4_derivatives.cl"

/* Adds (store: stores) octave o of one sample to the output components at o[c * count]: the
 * arithmetic of add_octave_jet4, statement by statement (so also their contraction). */
INLINE void add_sample_jet4(__global real *o, const long count, const int store, const real value, const jet4 n,
                            __global const real *weights, const int oct, __private jet4 *previous)
{
#if RIDGED
    /* the ridged sum: weights[oct] times the signal's jet, chained from the sample's previous one */
    const jet4 s = ridged_signal_jet4(value, n, *previous, oct, weights);
    *previous = s;
    if (store) {
        o[0] = (real)0 + weights[oct] * s.v;
#pragma unroll
        for (int k = 0; k < 4; ++k)
            o[(1 + k) * count] = (real)0 + weights[oct] * s.d[k];
#if DERIVATIVES > 1
#pragma unroll
        for (int p = 0; p < 10; ++p)
            o[(5 + p) * count] = (real)0 + weights[oct] * s.h[p];
#endif
    } else {
        o[0] += weights[oct] * s.v;
#pragma unroll
        for (int k = 0; k < 4; ++k)
            o[(1 + k) * count] += weights[oct] * s.d[k];
#if DERIVATIVES > 1
#pragma unroll
        for (int p = 0; p < 10; ++p)
            o[(5 + p) * count] += weights[oct] * s.h[p];
#endif
    }
    return;
#endif
    const real signal = octave_value(value, (real)0, oct == 0, weights);
#if TURBULENCE
    const real sign = value > (real)0 ? (real)1 : (value < (real)0 ? (real)-1 : (real)0);
#else
    const real sign = (real)1;
#endif
    const real w1 = sign * weights[OCTAVES + oct];
#if DERIVATIVES > 1
    const real w2 = sign * weights[2 * OCTAVES + oct];
#endif
    if (store) {
        o[0] = (real)0 + weights[oct] * signal;
#pragma unroll
        for (int k = 0; k < 4; ++k)
            o[(1 + k) * count] = (real)0 + w1 * n.d[k];
#if DERIVATIVES > 1
#pragma unroll
        for (int p = 0; p < 10; ++p)
            o[(5 + p) * count] = (real)0 + w2 * n.h[p];
#endif
    } else {
        o[0] += weights[oct] * signal;
#pragma unroll
        for (int k = 0; k < 4; ++k)
            o[(1 + k) * count] += w1 * n.d[k];
#if DERIVATIVES > 1
#pragma unroll
        for (int p = 0; p < 10; ++p)
            o[(5 + p) * count] += w2 * n.h[p];
#endif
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
    const long count = (long)nx * ny * nz * nw;
    __global real *row = out + ((long)kl * ny + j) * nx;
#if RIDGED
    jet4 signals[RUN_CHUNK];  /* each sample's previous ridged signal jet, at i - the chunk's first sample */
#endif
#pragma clang loop unroll(disable)
    for (int o = 0; o < OCTAVES; ++o) {
        const chunk_octave_t oc = chunk_octave(o, c, nx, nchunks, chunk_first, seg_start, seg_of, cell_x, frac_x,
                                               weights);
        const int cy = cell_y[(long)o * ny + j], cz = cell_z[(long)o * nz + k], cw = cell_w[(long)o * nw + l];
        const real fy = frac_y[(long)o * ny + j], fz = frac_z[(long)o * nz + k], fw = frac_w[(long)o * nw + l];
        const row4_t r = row4(cy, fy, cz, fz, cw, fw);
        for (int s = oc.s_begin; s < oc.s_end; ++s) {
            const int start = oc.seg_start[s], stop = oc.seg_start[s + 1];
            const int cx = oc.cells[start];
            const cell_t cell = cell_constants4(r, 0, cx, perm, grad);
            real g[64];
            corner_gradients4(cx, cy, cz, cw, perm, grad, g);
            for (int i = start; i < stop; ++i) {
                const real x = oc.fracs[i];
                const jet4 n = sample_jet4(g, x, fy, fz, fw);
#if RIDGED
                __private jet4 *previous = signals + (i - oc.sample0);
#else
                __private jet4 *previous = 0;
#endif
                add_sample_jet4(row + i, count, oc.first, along_x(x, cell.A1, cell.A0, cell.D1, cell.D0), n,
                                weights, o, previous);
            }
        }
    }
}

#endif /* PYPERLIN_RUNS4_DERIVATIVES_CL */
