/*
 * 4D grids, one work-item per sample (-D GRID_RUNS=0). The launch is 3D: (x, y, z and w
 * together as k = l * nz + z), OpenCL having no fourth dimension. Lattice tables per axis
 * as in direct.cl. With -D DERIVATIVES=1|2 the kernel writes every component of a sample,
 * component-major (noise4_derivatives.cl, store_jet4: component c at out[c * count + sample]).
 */

#ifndef PYPERLIN_DIRECT4_CL
#define PYPERLIN_DIRECT4_CL

#include "noise4.cl"
#if DERIVATIVES
#include "noise4_derivatives.cl"
#endif

__kernel void grid4(__global real *out, const int nx, const int ny, const int nz, const int nw,
                    __global const int *cell_x, __global const real *frac_x,
                    __global const int *cell_y, __global const real *frac_y,
                    __global const int *cell_z, __global const real *frac_z,
                    __global const int *cell_w, __global const real *frac_w,
                    __global const uchar *perm, __global const real *grad, __global const real *weights)
{
    const int i = get_global_id(0), j = get_global_id(1), kl = get_global_id(2);
    const int k = kl % nz, l = kl / nz;
#if DERIVATIVES
    jet4 sum = jet4_zero(), signal = jet4_zero();
#pragma unroll
    for (int o = 0; o < OCTAVES; ++o) {
        const jet4 n = noise4_d(cell_x[(long)o * nx + i], cell_y[(long)o * ny + j], cell_z[(long)o * nz + k],
                                cell_w[(long)o * nw + l], frac_x[(long)o * nx + i], frac_y[(long)o * ny + j],
                                frac_z[(long)o * nz + k], frac_w[(long)o * nw + l], perm, grad);
        add_octave_jet4(&sum, &signal, n.v, n, weights, o);
    }
    store_jet4(out, (long)nx * ny * nz * nw, (((long)l * nz + k) * ny + j) * nx + i, sum);
#else
    real acc = (real)0, signal = (real)0;
#pragma unroll
    for (int o = 0; o < OCTAVES; ++o)
        accumulate(&acc, &signal, o, noise4(cell_x[(long)o * nx + i], cell_y[(long)o * ny + j],
                                            cell_z[(long)o * nz + k], cell_w[(long)o * nw + l],
                                            frac_x[(long)o * nx + i], frac_y[(long)o * ny + j],
                                            frac_z[(long)o * nz + k], frac_w[(long)o * nw + l], perm, grad),
                   weights);
    out[(((long)l * nz + k) * ny + j) * nx + i] = acc;
#endif
}

#endif /* PYPERLIN_DIRECT4_CL */
