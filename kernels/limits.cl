/*
 * Machine limits for the benchmark (pyperlin_cl/bench/measuring.py), measured beside the noise
 * kernels.
 *
 *   store_only  writes one constant per work-item: the device's output-writing limit.
 *   fma_peak    runs FMA_CHAINS independent multiply-add chains (contracted to FMA) of FMA_STEPS steps per
 *               work-item (vectorised across work-items like the noise kernels): the
 *               device's FMA rate, counted as FMA_CHAINS * FMA_STEPS per work-item.
 *
 * Build options: -D REAL_DOUBLE=0|1 (real.cl), -D FMA_STEPS=n (FMA_CHAINS is fixed at 8 here),
 * -I <this folder>.
 */

#include "real.cl"

__kernel void store_only(__global real *out, const real value)
{
    out[get_global_id(0)] = value;
}

__kernel void fma_peak(__global real *out, const real a, const real b)
{
    real x0 = (real)get_global_id(0) * (real)1e-9;
    real x1 = x0 + (real)1, x2 = x0 + (real)2, x3 = x0 + (real)3;
    real x4 = x0 + (real)4, x5 = x0 + (real)5, x6 = x0 + (real)6, x7 = x0 + (real)7;
#pragma unroll
    for (int i = 0; i < FMA_STEPS; ++i) {
        x0 = x0 * a + b; x1 = x1 * a + b; x2 = x2 * a + b; x3 = x3 * a + b;
        x4 = x4 * a + b; x5 = x5 * a + b; x6 = x6 * a + b; x7 = x7 * a + b;
    }
    out[get_global_id(0)] = ((x0 + x1) + (x2 + x3)) + ((x4 + x5) + (x6 + x7));
}
