/*
 * The runs grid kernels with derivatives (-D DERIVATIVES=1|2; runs.cl has them for 0): same
 * names and arguments, the output holding every component of runs_fields.cl, component c of
 * sample s at out[c * count + s] (count = nx ny nz). weights holds OCTAVES entries per
 * derivative order (runs_fields.cl: octave_weights).
 *
 * Per octave a chunk takes one of two paths, on paired and unpaired rows alike:
 *   - coherent octaves (bit o of coherent or long_runs): per_long_segment_fields, every
 *     segment's cell constants in every field once, then its samples;
 *   - the others: per_row_table_fields, the row's table of all 256 planes per field, then
 *     every sample from its two planes.
 * The cell constants are those of the value kernels' paths (the same expressions; the 3D
 * random set's side tables give the same planes as plane3), so the value component keeps
 * the value kernels' bits. The plane tables live in local memory as the value kernels'
 * chunk arrays do (2 * fields arrays of RUN_CHUNK reals; pyperlin_cl/engine/runs_tables.py:
 * chunk_arrays must agree).
 */

#ifndef PYPERLIN_RUNS_DERIVATIVES_CL
#define PYPERLIN_RUNS_DERIVATIVES_CL

#include "runs_rows.cl"
#include "runs_fields.cl"

/* The plane tables of a kernel: `arrays` chunk arrays in one, array q at name + q * RUN_CHUNK. */
#if RUN_LOCAL_GROUP
#define FIELD_TABLE(name, arrays)                                                               \
    __local real name##_group[RUN_LOCAL_GROUP * RUN_CHUNK * (arrays)];                          \
    __local real *name = name##_group + chunk_slice() * (arrays)
#else
#define FIELD_TABLE(name, arrays) real name[RUN_CHUNK * (arrays)]
#endif

/* Adds sample i's components (comp) to the row's outputs, component c at row[c * count + i];
 * the first octave stores. The value is added as the value kernels add it. */
INLINE void add_components(__global real *row, const long count, const int i, const chunk_octave_t oc,
                           const octave_weights_t ow, const int dim, const real *comp)
{
    const int n = component_count(dim);
    if (oc.first) {
        row[i] = (real)0 + oc.weight * octave_value(comp[0]);
        for (int c = 1; c < n; ++c)
            row[c * count + i] = (real)0 + component_share(dim, c, ow, comp);
    } else {
        row[i] += oc.weight * octave_value(comp[0]);
        for (int c = 1; c < n; ++c)
            row[c * count + i] += component_share(dim, c, ow, comp);
    }
}

/* Segment by segment: every field's cell constants once, then the segment's samples. */
INLINE void per_long_segment_fields(__global real *row, const long count, const chunk_octave_t oc,
                                    const octave_weights_t ow, const int dim, const fields_t fields)
{
    for (int s = oc.s_begin; s < oc.s_end; ++s) {
        const int start = oc.seg_start[s], stop = oc.seg_start[s + 1];
        const field_cells_t k = field_cells(fields, oc.cells[start]);
        for (int i = start; i < stop; ++i) {
            real comp[COMPONENTS_MAX];
            sample_components(dim, oc.fracs[i], k, comp);
            add_components(row, count, i, oc, ow, dim, comp);
        }
    }
}

/* The row's plane table of every field (field f: slopes at table + 2f RUN_CHUNK, offsets
 * after them), then every sample's cell constants from its two planes. */
INLINE void per_row_table_fields(__global real *row, const long count, const chunk_octave_t oc,
                                 const octave_weights_t ow, const int dim, const fields_t fields,
                                 CHUNK_SPACE real *table)
{
    for (int a = 0; a < 256; ++a) {
        for (int f = 0; f < fields.count; ++f) {
            real s1, s0;
            plane(fields.f[f], a, &s1, &s0);
            table[2 * f * RUN_CHUNK + a] = s1;
            table[(2 * f + 1) * RUN_CHUNK + a] = s0;
        }
    }
    const int first = oc.seg_start[oc.s_begin], last = oc.seg_start[oc.s_end];
    for (int i = first; i < last; ++i) {
        const int cx = oc.cells[i];
        field_cells_t k;
        for (int f = 0; f < fields.count; ++f) {
            CHUNK_SPACE const real *slopes = table + 2 * f * RUN_CHUNK, *offsets = slopes + RUN_CHUNK;
            const real a1 = slopes[cell_lo(cx)], a0 = offsets[cell_lo(cx)];
            const real b1 = slopes[cell_hi(cx)], b0 = offsets[cell_hi(cx)];
            k.k[f].A1 = a1;
            k.k[f].A0 = a0;
            k.k[f].D1 = diff_slope(a1, b1);
            k.k[f].D0 = diff_offset(a0, b1, b0);
        }
        real comp[COMPONENTS_MAX];
        sample_components(dim, oc.fracs[i], k, comp);
        add_components(row, count, i, oc, ow, dim, comp);
    }
}

/* One octave of a chunk: its path by the masks (coherent: segment by segment). */
INLINE void octave_fields(__global real *row, const long count, const int o, const chunk_octave_t oc,
                          const ulong segmented, __global const real *weights, const int dim, const fields_t fields,
                          CHUNK_SPACE real *table)
{
    const octave_weights_t ow = octave_weights(o, weights);
    if ((segmented >> o) & 1)
        per_long_segment_fields(row, count, oc, ow, dim, fields);
    else
        per_row_table_fields(row, count, oc, ow, dim, fields, table);
}

__kernel void grid1_runs(__global real *restrict out, const int nx, const int nchunks,
                         const ulong coherent, const ulong long_runs,
                         __global const int *restrict chunk_first, __global const int *restrict seg_start,
                         __global const int *restrict seg_of,
                         __global const int *restrict cell_x, __global const real *restrict frac_x,
                         __global const int *restrict perm, __global const GRAD_T *restrict grad,
                         __global const real *restrict weights)
{
    const int c = get_global_id(0);
    if (c >= nchunks)
        return;
    FIELD_TABLE(table, 2 * FIELDS_1);
    const fields_t fields = fields1(grad);
#pragma clang loop unroll(disable)
    for (int o = 0; o < OCTAVES; ++o) {
        const chunk_octave_t oc = chunk_octave(o, c, nx, nchunks, chunk_first, seg_start, seg_of, cell_x, frac_x,
                                               weights);
        octave_fields(out, nx, o, oc, coherent | long_runs, weights, 1, fields, table);
    }
}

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
    const long count = (long)nx * ny;
    __global real *row = out + (long)j * nx;
    FIELD_TABLE(table, 2 * FIELDS_2);
    const ulong segmented = coherent | long_runs;
    if (rows_paired2(cell_y + j, ny)) {
#pragma clang loop unroll(disable)
        for (int o = 0; o < OCTAVES; ++o) {
            const chunk_octave_t oc = chunk_octave(o, c, nx, nchunks, chunk_first, seg_start, seg_of, cell_x, frac_x,
                                                   weights);
            const fields_t fields = fields2(cell_y[(long)o * ny + j], frac_y[(long)o * ny + j], 1, grad);
            octave_fields(row, count, o, oc, segmented, weights, 2, fields, table);
        }
    } else {
#pragma clang loop unroll(disable)
        for (int o = 0; o < OCTAVES; ++o) {
            const chunk_octave_t oc = chunk_octave(o, c, nx, nchunks, chunk_first, seg_start, seg_of, cell_x, frac_x,
                                                   weights);
            const fields_t fields = fields2(cell_y[(long)o * ny + j], frac_y[(long)o * ny + j], 0, grad);
            octave_fields(row, count, o, oc, segmented, weights, 2, fields, table);
        }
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
    const long count = (long)nx * ny * nz;
    __global real *row = out + ((long)k * ny + j) * nx;
    FIELD_TABLE(table, 2 * FIELDS_3);
    const ulong segmented = coherent | long_runs;
    if (rows_paired3(cell_y + j, ny, cell_z + k, nz)) {
#pragma clang loop unroll(disable)
        for (int o = 0; o < OCTAVES; ++o) {
            const chunk_octave_t oc = chunk_octave(o, c, nx, nchunks, chunk_first, seg_start, seg_of, cell_x, frac_x,
                                                   weights);
            const fields_t fields = fields3(cell_y[(long)o * ny + j], frac_y[(long)o * ny + j],
                                            cell_z[(long)o * nz + k], frac_z[(long)o * nz + k], 1, perm, grad, cube);
            octave_fields(row, count, o, oc, segmented, weights, 3, fields, table);
        }
    } else {
#pragma clang loop unroll(disable)
        for (int o = 0; o < OCTAVES; ++o) {
            const chunk_octave_t oc = chunk_octave(o, c, nx, nchunks, chunk_first, seg_start, seg_of, cell_x, frac_x,
                                                   weights);
            const fields_t fields = fields3(cell_y[(long)o * ny + j], frac_y[(long)o * ny + j],
                                            cell_z[(long)o * nz + k], frac_z[(long)o * nz + k], 0, perm, grad, cube);
            octave_fields(row, count, o, oc, segmented, weights, 3, fields, table);
        }
    }
}

#endif /* PYPERLIN_RUNS_DERIVATIVES_CL */
