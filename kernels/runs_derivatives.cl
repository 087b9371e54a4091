/*
 * The runs grid kernels with derivatives (-D DERIVATIVES=1|2; runs.cl has them for 0): same
 * names and arguments, the output holding every component of runs_fields.cl, component c of
 * sample s at out[c * count + s] (count = nx ny nz). weights holds OCTAVES entries per
 * derivative order (runs_fields.cl: octave_weights).
 *
 * Per octave a chunk takes one of three paths, on paired and unpaired rows alike, by the
 * masks the host sets (runs_tables.py: field_segment_octaves, field_long_run_octaves):
 *   - long_runs (many samples a cell): per_long_segment_fields, every segment's cell
 *     constants in every field (at order 1 in one vectorised loop over the segments, into
 *     the chunk's tables), then each segment's samples in a loop of their own;
 *   - coherent (a sample a cell or more): per_segment_fields, the same constants, then the
 *     chunk's samples in one flat loop, each gathering its segment's (order 1);
 *   - the others: per_row_table_fields, the row's table of all 256 planes per field, then
 *     every sample from its two planes (the segments' statements, sample by sample).
 * Every path gives a sample's components with the same statements (sample_fields,
 * samples_from_cell_fields), which add them into the sums: accumulate_component.
 * The octaves add into the chunk's accumulators (local memory, as the value kernels' chunk
 * arrays), written to the output once at the end: the output, 4 or 10 times the value
 * kernels', is written once and never read back. The cell constants are those of the value
 * kernels' paths (the same expressions; the 3D random set's side tables give the same
 * planes as plane3), and the value is summed as they sum it, in the same type: the value
 * component keeps their bits. Chunk arrays: 2 per field (plane tables; 4 at order 1, the
 * segments' constants) and 1 per component (accumulators); pyperlin_cl/engine/runs_tables.py:
 * chunk_arrays must agree.
 */

#ifndef PYPERLIN_RUNS_DERIVATIVES_CL
#define PYPERLIN_RUNS_DERIVATIVES_CL

#include "runs_rows.cl"

/* restrict on the chunk pointers of the helpers below (measured: 12 % of a 4-octave gradient).
 * -D NO_HELPER_RESTRICT=1 drops it: inlined, restrict helpers leave noalias scope intrinsics
 * that Oclgrind cannot run, so the engine sets it on simulator devices. */
#if NO_HELPER_RESTRICT
#define HELPER_RESTRICT
#else
#define HELPER_RESTRICT restrict
#endif
#include "runs_fields.cl"

/* The loops over a segment's samples and over a chunk's segments: vectorised, the last partial
 * vector masked (-D SEGMENT_LOOP_HINTS=1, the runs engine on CPU devices). Segments are short (14
 * samples at 96^3, step 0.07, one octave; fewer an octave further), and unmarked, the compiler
 * runs what is left of each after its 8-wide steps as scalar code: most of the samples (value +
 * gradient, 3D float32: 2.25x the value's CPU time -> 1.27x at 1 octave, 2.26x -> 1.35x at 4; the
 * same bits). Where the compiler cannot vectorise such a loop (some instances of the segments'
 * loop, whose plane lookups are gathers), the loop stays as it was, and its "loop not
 * vectorized" warning is silenced below (-Wpass-failed). Simulators take no hints: Oclgrind
 * runs no masked vector loads or stores. */
#ifndef SEGMENT_LOOP_HINTS
#define SEGMENT_LOOP_HINTS 0
#endif
#if SEGMENT_LOOP_HINTS
#define SEGMENT_LOOP _Pragma("clang loop vectorize(enable) vectorize_predicate(enable)")
#else
#define SEGMENT_LOOP
#endif

/* The plane tables of a kernel: `arrays` chunk arrays in one, array q at name + q * RUN_CHUNK. */
#if RUN_LOCAL_GROUP
#define FIELD_TABLE(name, arrays)                                                               \
    __local real name##_group[RUN_LOCAL_GROUP * RUN_CHUNK * (arrays)];                          \
    __local real *name = name##_group + chunk_slice() * (arrays)
#else
#define FIELD_TABLE(name, arrays) real name[RUN_CHUNK * (arrays)]
#endif

/* The chunk's accumulators: component c of the chunk's sample i (counted from the chunk's
 * first sample) at acc[c * RUN_CHUNK + i]. Octaves add there; the kernel writes the sums to
 * the output once (write_components), not once per octave: the output, several times the
 * value kernels', is then written once and never read. The first octave stores. The value
 * is added as the value kernels add it to their output, in the same type: the same bits.
 *
 * Adds (or with store, stores) w v at acc[i], in one expression: the statement (and so the
 * contraction) of common.cl's add_octave_jet, which sums the point kernels' octaves, so that
 * at() gives the grids' bits. */
INLINE void accumulate_component(CHUNK_SPACE real *acc, const int i, const int store, const real w, const real v)
{
    if (store)
        acc[i] = (real)0 + w * v;
    else
        acc[i] += w * v;
}

#include "runs_ridged_fields.cl"

/* The per-sample signal jets of the ridged sum (runs_ridged_fields.cl), as an argument. */
#if RIDGED
#define RIDGED_SIGNALS_ARG ridged_signals
#else
#define RIDGED_SIGNALS_ARG ((__private jet *)0)
#endif

/* The value and the gradient of sample i at fraction x, from its cell's field constants k,
 * into the chunk's accumulators (the chunk's first sample at base); `store` (the first octave)
 * stores. The fade and its slope are computed once for all components, each component
 * written out explicitly: the accumulators are one array at constant distances, so the
 * compiler vectorises a loop of these without run-time overlap checks. Called with a
 * constant store. The one place where an octave's components join the sums. */
INLINE void sample_fields(CHUNK_SPACE real *acc, const int base, const int i, const chunk_octave_t oc,
                          const octave_weights_t ow, const int dim, const field_cells_t k, const int store)
{
    const real w1 = ow.w[1];
    const int q = i - base;
    const real x = oc.fracs[i];
    const real u = fade(x), du = fade_slope(x);
    const real n = along_x(x, k.k[0].A1, k.k[0].A0, k.k[0].D1, k.k[0].D0);
    const real s1 = derivative_sign(n) * w1;
    if (store)  /* the value kernels' statements (their contraction too) */
        acc[q] = (real)0 + oc.weight * octave_value(n, (real)0, 1, (__global const real *)0);
    else
        acc[q] += oc.weight * octave_value(n, (real)0, 1, (__global const real *)0);
    accumulate_component(acc, RUN_CHUNK + q, store, s1, along_x_dx(x, u, du, k.k[0]));
    if (dim >= 2)
        accumulate_component(acc, 2 * RUN_CHUNK + q, store,
                   s1, along_x(x, k.k[1].A1, k.k[1].A0, k.k[1].D1, k.k[1].D0));
    if (dim == 3)
        accumulate_component(acc, 3 * RUN_CHUNK + q, store,
                   s1, along_x(x, k.k[2].A1, k.k[2].A0, k.k[2].D1, k.k[2].D0));
}

/* Samples [first, last) of one cell (field constants k) into the chunk's accumulators (its
 * first sample at base); `store` (the first octave) stores. One loop over the samples for
 * the value and the gradient (sample_fields). The Hessian takes two more loops (PoCL's
 * vectoriser gives up on loops with more components; measured there, its 3D diagonal loop
 * stays scalar). Called with a constant store. */
INLINE void samples_from_cell_fields(CHUNK_SPACE real *acc, const int base, const int first, const int last,
                                     const chunk_octave_t oc, const octave_weights_t ow, const int dim,
                                     const field_cells_t k, const int store)
{
#if RIDGED
    ridged_samples_from_cell_fields(acc, base, first, last, oc, dim, k, store);
    return;
#endif
    SEGMENT_LOOP
    for (int i = first; i < last; ++i)
        sample_fields(acc, base, i, oc, ow, dim, k, store);
#if DERIVATIVES == 2
    const real w2 = ow.w[2];
    /* the Hessian: the diagonal, then the mixed terms */
    for (int i = first; i < last; ++i) {
        const int q = i - base;
        const real x = oc.fracs[i];
        const real du = fade_slope(x), ddu = fade_curvature(x);
        const real s2 = derivative_sign(along_x(x, k.k[0].A1, k.k[0].A0, k.k[0].D1, k.k[0].D0)) * w2;
        accumulate_component(acc, (dim + 1) * RUN_CHUNK + q, store, s2, along_x_dxx(x, du, ddu, k.k[0]));
        if (dim >= 2)  /* dyy: field yy */
            accumulate_component(acc, (dim + 2) * RUN_CHUNK + q, store,
                       s2, along_x(x, k.k[dim].A1, k.k[dim].A0, k.k[dim].D1, k.k[dim].D0));
        if (dim == 3)  /* dzz: field zz */
            accumulate_component(acc, 6 * RUN_CHUNK + q, store,
                       s2, along_x(x, k.k[4].A1, k.k[4].A0, k.k[4].D1, k.k[4].D0));
    }
    if (dim == 1)
        return;
    for (int i = first; i < last; ++i) {
        const int q = i - base;
        const real x = oc.fracs[i];
        const real u = fade(x), du = fade_slope(x);
        const real s2 = derivative_sign(along_x(x, k.k[0].A1, k.k[0].A0, k.k[0].D1, k.k[0].D0)) * w2;
        accumulate_component(acc, (2 * dim + 1) * RUN_CHUNK + q, store, s2, along_x_dx(x, u, du, k.k[1]));
        if (dim == 3) {
            accumulate_component(acc, 8 * RUN_CHUNK + q, store, s2, along_x_dx(x, u, du, k.k[2]));
            accumulate_component(acc, 9 * RUN_CHUNK + q, store,
                       s2, along_x(x, k.k[5].A1, k.k[5].A0, k.k[5].D1, k.k[5].D0));
        }
    }
#endif
}

#if SEGMENT_LOOP_HINTS  /* SEGMENT_LOOP where the compiler cannot honour it says so at every build */
#pragma clang diagnostic push
#pragma clang diagnostic ignored "-Wpass-failed"
#endif
#if DERIVATIVES == 1
/* Segmented octaves at order 1 (the Hessian's six fields would not fit the chunk's tables
 * beside its accumulators: it keeps the per-segment constants below). First every segment's
 * cell constants in every field into the chunk's tables, in one loop over the chunk's segments,
 * which the compiler vectorises (field f's A1, A0, D1, D0 at table + 4f RUN_CHUNK, + (4f + 1)
 * RUN_CHUNK, ...: one entry per segment); computed a segment at a time, these plane gathers
 * took most of the time of octaves with a few samples a cell. Then the samples, either
 * segment by segment (per_long_segment_fields: a loop per segment, for long runs) or in one
 * flat loop over the chunk, each sample gathering its segment's constants (per_segment_fields:
 * a few samples a cell, where loops per segment would be a few iterations long). The same
 * constants and the same per-sample statements (sample_fields) either way: the same bits. */
INLINE void store_segment_field(CHUNK_SPACE real *entry, const int f, const cell_t k)
{
    entry[4 * f * RUN_CHUNK] = k.A1;
    entry[(4 * f + 1) * RUN_CHUNK] = k.A0;
    entry[(4 * f + 2) * RUN_CHUNK] = k.D1;
    entry[(4 * f + 3) * RUN_CHUNK] = k.D0;
}

INLINE void fill_segment_fields(CHUNK_SPACE real *HELPER_RESTRICT table, const chunk_octave_t oc, const int dim,
                                const fields_t fields)
{
    SEGMENT_LOOP
    for (int s = oc.s_begin; s < oc.s_end; ++s) {
        const int cx = oc.cells[oc.seg_start[s]];
        CHUNK_SPACE real *entry = table + (s - oc.s_begin);
        store_segment_field(entry, 0, cell_constants(fields.f[0], cx));
        if (dim >= 2)
            store_segment_field(entry, 1, cell_constants(fields.f[1], cx));
        if (dim == 3)
            store_segment_field(entry, 2, cell_constants(fields.f[2], cx));
    }
}

/* Every field's constants of the segment whose entry is at `entry` (fill_segment_fields). */
INLINE cell_t segment_field(CHUNK_SPACE const real *entry, const int f)
{
    cell_t k;
    k.A1 = entry[4 * f * RUN_CHUNK];
    k.A0 = entry[(4 * f + 1) * RUN_CHUNK];
    k.D1 = entry[(4 * f + 2) * RUN_CHUNK];
    k.D0 = entry[(4 * f + 3) * RUN_CHUNK];
    return k;
}

/* Into *k, through a pointer, as field_cells does (runs_fields.cl): a returned struct this
 * large, inlined, leaves noalias scope intrinsics that Oclgrind cannot run. */
INLINE void segment_fields(field_cells_t *k, CHUNK_SPACE const real *entry, const int dim)
{
    k->k[0] = segment_field(entry, 0);
    if (dim >= 2)
        k->k[1] = segment_field(entry, 1);
    if (dim == 3)
        k->k[2] = segment_field(entry, 2);
}

INLINE void samples_from_segment_fields(CHUNK_SPACE real *HELPER_RESTRICT acc, const int base, const chunk_octave_t oc,
                                        const octave_weights_t ow, const int dim,
                                        CHUNK_SPACE const real *HELPER_RESTRICT table, const int store)
{
    const int first = oc.seg_start[oc.s_begin], last = oc.seg_start[oc.s_end];
    for (int i = first; i < last; ++i) {
        field_cells_t k;
        segment_fields(&k, table + oc.segs[i], dim);
#if RIDGED
        ridged_samples_from_cell_fields(acc, base, i, i + 1, oc, dim, k, store);
#else
        sample_fields(acc, base, i, oc, ow, dim, k, store);
#endif
    }
}

/* A few samples a cell: the constants, then one flat loop over the chunk's samples. */
INLINE void per_segment_fields(CHUNK_SPACE real *acc, const int base, const chunk_octave_t oc, const octave_weights_t ow,
                               const int dim, const fields_t fields, CHUNK_SPACE real *table)
{
    fill_segment_fields(table, oc, dim, fields);
    if (oc.first)
        samples_from_segment_fields(acc, base, oc, ow, dim, table, 1);
    else
        samples_from_segment_fields(acc, base, oc, ow, dim, table, 0);
}

/* Long runs: the constants, then the samples segment by segment, a loop each. */
INLINE void per_long_segment_fields(CHUNK_SPACE real *acc, const int base, const chunk_octave_t oc, const octave_weights_t ow,
                                    const int dim, const fields_t fields, CHUNK_SPACE real *table)
{
    fill_segment_fields(table, oc, dim, fields);
    for (int s = oc.s_begin; s < oc.s_end; ++s) {
        const int start = oc.seg_start[s], stop = oc.seg_start[s + 1];
        field_cells_t k;
        segment_fields(&k, table + (s - oc.s_begin), dim);
        if (oc.first)
            samples_from_cell_fields(acc, base, start, stop, oc, ow, dim, k, 1);
        else
            samples_from_cell_fields(acc, base, start, stop, oc, ow, dim, k, 0);
    }
}
#else
/* With the Hessian, segment by segment: every field's cell constants once, then the
 * segment's samples (coherent and long runs alike). */
INLINE void per_long_segment_fields(CHUNK_SPACE real *acc, const int base, const chunk_octave_t oc, const octave_weights_t ow,
                                    const int dim, const fields_t fields, CHUNK_SPACE real *table)
{
    for (int s = oc.s_begin; s < oc.s_end; ++s) {
        const int start = oc.seg_start[s], stop = oc.seg_start[s + 1];
        field_cells_t k;
        field_cells(&k, dim, fields, oc.cells[start]);
        if (oc.first)
            samples_from_cell_fields(acc, base, start, stop, oc, ow, dim, k, 1);
        else
            samples_from_cell_fields(acc, base, start, stop, oc, ow, dim, k, 0);
    }
}

INLINE void per_segment_fields(CHUNK_SPACE real *acc, const int base, const chunk_octave_t oc, const octave_weights_t ow,
                               const int dim, const fields_t fields, CHUNK_SPACE real *table)
{
    per_long_segment_fields(acc, base, oc, ow, dim, fields, table);
}
#endif

/* The row's plane table of every field (field f: slopes at table + 2f RUN_CHUNK, offsets
 * after them), then every sample's cell constants from its two planes. */
INLINE void per_row_table_fields(CHUNK_SPACE real *acc, const int base, const chunk_octave_t oc, const octave_weights_t ow,
                                 const int dim, const fields_t fields, CHUNK_SPACE real *table)
{
    for (int a = 0; a < 256; ++a) {
        for (int f = 0; f < field_count(dim); ++f) {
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
        for (int f = 0; f < field_count(dim); ++f) {
            CHUNK_SPACE const real *slopes = table + 2 * f * RUN_CHUNK, *offsets = slopes + RUN_CHUNK;
            const real a1 = slopes[cell_lo(cx)], a0 = offsets[cell_lo(cx)];
            const real b1 = slopes[cell_hi(cx)], b0 = offsets[cell_hi(cx)];
            k.k[f].A1 = a1;
            k.k[f].A0 = a0;
            k.k[f].D1 = diff_slope(a1, b1);
            k.k[f].D0 = diff_offset(a0, b1, b0);
        }
        /* the segments' explicit per-component statements (no loop over components) */
        if (oc.first)
            samples_from_cell_fields(acc, base, i, i + 1, oc, ow, dim, k, 1);
        else
            samples_from_cell_fields(acc, base, i, i + 1, oc, ow, dim, k, 0);
    }
}

/* The chunk's sums (samples [first, last) of the row) to the output, component c at
 * row[c * count + i]. */
INLINE void write_components(__global real *row, const long count, const int first, const int last,
                             CHUNK_SPACE const real *sums, const int dim)
{
    for (int c = 0; c < component_count(dim); ++c) {
        __global real *out = row + c * count;
        CHUNK_SPACE const real *sum = sums + c * RUN_CHUNK;
        for (int i = first; i < last; ++i)
            out[i] = sum[i - first];
    }
}

/* One octave of a chunk into its accumulators (the chunk's first sample at base), its path
 * by the masks: long_runs segment by segment, coherent in one flat loop (per_segment_fields;
 * both alike with the Hessian), the others from the row's plane tables. */
INLINE void octave_fields(CHUNK_SPACE real *acc, const int base, const int o, const chunk_octave_t oc,
                          const ulong coherent, const ulong long_runs, __global const real *weights, const int dim,
                          const fields_t fields, CHUNK_SPACE real *table)
{
    const octave_weights_t ow = octave_weights(o, weights);
    if ((long_runs >> o) & 1)
        per_long_segment_fields(acc, base, oc, ow, dim, fields, table);
    else if ((coherent >> o) & 1)
        per_segment_fields(acc, base, oc, ow, dim, fields, table);
    else
        per_row_table_fields(acc, base, oc, ow, dim, fields, table);
}
#if SEGMENT_LOOP_HINTS
#pragma clang diagnostic pop
#endif

/* The chunk arrays of a dim-dimensional kernel: the tables (two per field for the plane
 * tables; with DERIVATIVES=1 four, for the segments' cell constants, in the same arrays),
 * then the accumulators. */
#define TABLE_ARRAYS(dim) ((DERIVATIVES == 1 ? 4 : 2) * FIELDS_##dim)
#define CHUNK_ARRAYS(dim) (TABLE_ARRAYS(dim) + COMPONENTS_##dim)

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
    FIELD_TABLE(table, CHUNK_ARRAYS(1));
    RIDGED_SIGNALS;
    const int first = c * RUN_CHUNK, last = min(nx, first + RUN_CHUNK);
    CHUNK_SPACE real *sums = table + TABLE_ARRAYS(1) * RUN_CHUNK;
    const fields_t fields = fields1(grad);
#pragma clang loop unroll(disable)
    for (int o = 0; o < OCTAVES; ++o) {
        chunk_octave_t oc = chunk_octave(o, c, nx, nchunks, chunk_first, seg_start, seg_of, cell_x, frac_x,
                                         weights);
        WITH_RIDGED_SIGNALS(oc);
        octave_fields(sums, first, o, oc, coherent, long_runs, weights, 1, fields, table);
    }
    write_components(out, nx, first, last, sums, 1);
}

/* Every octave of a 2D chunk (chunk c of row j) into its accumulators sums, the planes from
 * tables perm and grad (ridged_signals: the ridged sum's per-sample signals, else unused).
 * Rows paired in every octave and the others walk loops of their own. */
INLINE void chunk_sums2(CHUNK_SPACE real *sums, CHUNK_SPACE real *table, const int c, const int j, const int nx,
                        const int ny, const int nchunks, const ulong coherent, const ulong long_runs, __global const int *chunk_first,
                        __global const int *seg_start, __global const int *seg_of, __global const int *cell_x,
                        __global const real *frac_x, __global const int *cell_y, __global const real *frac_y,
                        __global const GRAD_T *grad, __global const real *weights, __private jet *ridged_signals)
{
    const int first = c * RUN_CHUNK;
    if (rows_paired2(cell_y + j, ny)) {
#pragma clang loop unroll(disable)
        for (int o = 0; o < OCTAVES; ++o) {
            chunk_octave_t oc = chunk_octave(o, c, nx, nchunks, chunk_first, seg_start, seg_of, cell_x, frac_x,
                                             weights);
            WITH_RIDGED_SIGNALS(oc);
            const fields_t fields = fields2(cell_y[(long)o * ny + j], frac_y[(long)o * ny + j], 1, grad);
            octave_fields(sums, first, o, oc, coherent, long_runs, weights, 2, fields, table);
        }
    } else {
#pragma clang loop unroll(disable)
        for (int o = 0; o < OCTAVES; ++o) {
            chunk_octave_t oc = chunk_octave(o, c, nx, nchunks, chunk_first, seg_start, seg_of, cell_x, frac_x,
                                             weights);
            WITH_RIDGED_SIGNALS(oc);
            const fields_t fields = fields2(cell_y[(long)o * ny + j], frac_y[(long)o * ny + j], 0, grad);
            octave_fields(sums, first, o, oc, coherent, long_runs, weights, 2, fields, table);
        }
    }
}

/* Every octave of a 3D chunk (chunk c of row j, k) into its accumulators, as chunk_sums2. */
INLINE void chunk_sums3(CHUNK_SPACE real *sums, CHUNK_SPACE real *table, const int c, const int j, const int k,
                        const int nx, const int ny, const int nz, const int nchunks, const ulong coherent, const ulong long_runs,
                        __global const int *chunk_first, __global const int *seg_start, __global const int *seg_of,
                        __global const int *cell_x, __global const real *frac_x, __global const int *cell_y,
                        __global const real *frac_y, __global const int *cell_z, __global const real *frac_z,
                        __global const int *perm, __global const GRAD_T *grad, __global const int *cube,
                        __global const real *weights, __private jet *ridged_signals)
{
    const int first = c * RUN_CHUNK;
    if (rows_paired3(cell_y + j, ny, cell_z + k, nz)) {
#pragma clang loop unroll(disable)
        for (int o = 0; o < OCTAVES; ++o) {
            chunk_octave_t oc = chunk_octave(o, c, nx, nchunks, chunk_first, seg_start, seg_of, cell_x, frac_x,
                                             weights);
            WITH_RIDGED_SIGNALS(oc);
            const fields_t fields = fields3(cell_y[(long)o * ny + j], frac_y[(long)o * ny + j],
                                            cell_z[(long)o * nz + k], frac_z[(long)o * nz + k], 1, perm, grad, cube);
            octave_fields(sums, first, o, oc, coherent, long_runs, weights, 3, fields, table);
        }
    } else {
#pragma clang loop unroll(disable)
        for (int o = 0; o < OCTAVES; ++o) {
            chunk_octave_t oc = chunk_octave(o, c, nx, nchunks, chunk_first, seg_start, seg_of, cell_x, frac_x,
                                             weights);
            WITH_RIDGED_SIGNALS(oc);
            const fields_t fields = fields3(cell_y[(long)o * ny + j], frac_y[(long)o * ny + j],
                                            cell_z[(long)o * nz + k], frac_z[(long)o * nz + k], 0, perm, grad, cube);
            octave_fields(sums, first, o, oc, coherent, long_runs, weights, 3, fields, table);
        }
    }
}

#if CURL
#include "runs_curl.cl"
#else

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
    write_components(out + (long)j * nx, (long)nx * ny, first, last, sums, 2);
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
    FIELD_TABLE(table, CHUNK_ARRAYS(3));
    RIDGED_SIGNALS;
    const int first = c * RUN_CHUNK, last = min(nx, first + RUN_CHUNK);
    CHUNK_SPACE real *sums = table + TABLE_ARRAYS(3) * RUN_CHUNK;
    chunk_sums3(sums, table, c, j, k, nx, ny, nz, nchunks, coherent, long_runs, chunk_first, seg_start, seg_of,
                cell_x, frac_x, cell_y, frac_y, cell_z, frac_z, perm, grad, cube, weights, RIDGED_SIGNALS_ARG);
    write_components(out + ((long)k * ny + j) * nx, (long)nx * ny * nz, first, last, sums, 3);
}

#endif /* CURL */

#endif /* PYPERLIN_RUNS_DERIVATIVES_CL */
