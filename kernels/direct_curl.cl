/*
 * Curl noise in one launch, one work-item per sample (-D CURL=1 -D DERIVATIVES=1 -D GRID_RUNS=0):
 * grid2 and grid3 with the arguments of direct.cl's, whose perm and grad hold the tables of
 * the potentials one after the other (CURL_PERM_ENTRIES and CURL_GRAD_ENTRIES(dim) entries
 * each: potential p's at p times that; pyperlin_cl/engine/fused_curl.py concatenates them).
 * 3D: three potentials psi1, psi2, psi3, and out holds vx, vy, vz,
 *     v = (d psi3/dy - d psi2/dz, d psi1/dz - d psi3/dx, d psi2/dx - d psi1/dy);
 * 2D: one potential psi, and out holds vx = d psi/dy, vy = -d psi/dx.
 * Component c of sample s at out[c * count + s]. Each partial derivative is the sum grid2 and
 * grid3 compute with DERIVATIVES=1 (the same statements), each component the same single
 * subtraction (or negation) as pyperlin_cl/curl.py's combination of those grids: the same bits.
 */

#ifndef PYPERLIN_DIRECT_CURL_CL
#define PYPERLIN_DIRECT_CURL_CL

#include "curl.cl"

__kernel void grid2(__global real *out, const int nx, const int ny,
                    __global const int *cell_x, __global const real *frac_x,
                    __global const int *cell_y, __global const real *frac_y,
                    __global const uchar *perm, __global const real *grad, __global const real *weights)
{
    const int i = get_global_id(0), j = get_global_id(1);
    jet sum = jet_zero(), signal = jet_zero();
#pragma unroll
    for (int o = 0; o < OCTAVES; ++o)
        add_octave_jet(&sum, &signal, noise2_d(cell_x[(long)o * nx + i], cell_y[(long)o * ny + j],
                                      frac_x[(long)o * nx + i], frac_y[(long)o * ny + j], perm, grad), weights, o);
    store_velocity2(out, (long)nx * ny, (long)j * nx + i, &sum);
}

__kernel void grid3(__global real *out, const int nx, const int ny, const int nz,
                    __global const int *cell_x, __global const real *frac_x,
                    __global const int *cell_y, __global const real *frac_y,
                    __global const int *cell_z, __global const real *frac_z,
                    __global const uchar *perm, __global const real *grad, __global const real *weights)
{
    const int i = get_global_id(0), j = get_global_id(1), k = get_global_id(2);
    jet psi[3];
#pragma unroll
    for (int p = 0; p < 3; ++p) {
        __global const uchar *perm_p = perm + p * CURL_PERM_ENTRIES;
        __global const real *grad_p = grad + p * CURL_GRAD_ENTRIES(3);
        jet sum = jet_zero(), signal = jet_zero();
#pragma unroll
        for (int o = 0; o < OCTAVES; ++o)
            add_octave_jet(&sum, &signal, noise3_d(cell_x[(long)o * nx + i], cell_y[(long)o * ny + j],
                                          cell_z[(long)o * nz + k], frac_x[(long)o * nx + i],
                                          frac_y[(long)o * ny + j], frac_z[(long)o * nz + k], perm_p, grad_p),
                           weights, o);
        psi[p] = sum;
    }
    store_velocity3(out, (long)nx * ny * nz, ((long)k * ny + j) * nx + i, psi);
}

#endif /* PYPERLIN_DIRECT_CURL_CL */
