/*
 * The derivative pieces of the runs grid kernels (-D DERIVATIVES=1|2; runs.cl defines the
 * kernels): every component of runs_fields.cl into the chunk's accumulators, component c of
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
 *
 * The ridged sum (-D RIDGED=1) takes a per-sample chain where the others accumulate a cell's
 * samples: each sample's octave jet comes from the cell's fields by sample_components'
 * statements (as the runs point kernels read it), goes through common.cl's ridged_signal_jet
 * with the sample's previous signal jet (kept per sample of the chunk in a private array, like
 * the value kernels' S), and is added with the octave's weight component by component
 * (accumulate_component): the same operations on the same bits as the point kernels'
 * add_octave_jet, so at() gives the grids' bits, and the value is octave_value's, as the
 * ridged value kernels sum it.
 */

#ifndef PYPERLIN_RUNS_DERIVATIVES_CL
#define PYPERLIN_RUNS_DERIVATIVES_CL

#include "runs_rows.cl"
#include "runs_fields.cl"

/* restrict on the chunk pointers of the helpers below (their loops vectorise without overlap
 * checks; the figures: docs/benchmarks.md, "Kernel source notes"). -D NO_HELPER_RESTRICT=1 drops it: inlined, restrict helpers leave noalias scope intrinsics
 * that Oclgrind cannot run, so the engine sets it on simulator devices. */
#if NO_HELPER_RESTRICT
#define HELPER_RESTRICT
#else
#define HELPER_RESTRICT restrict
#endif

/* The loops over a segment's samples and over a chunk's segments: vectorised, the last partial
 * vector masked (-D SEGMENT_LOOP_HINTS=1, the runs engine on CPU devices). Segments are short,
 * and unmarked, the compiler runs what is left of each after its 8-wide steps as scalar code:
 * most of the samples (the same bits either way; the figures: docs/benchmarks.md). Where the compiler cannot vectorise such a loop (some instances of the segments'
 * loop, whose plane lookups are gathers), the loop stays as it was, and its "loop not
 * vectorized" warning is silenced (-Wpass-failed: LOOP_HINTS_QUIET, here and around the
 * runs kernels, where the compiler reports the loops it inlined). Simulators take no hints: Oclgrind
 * runs no masked vector loads or stores. */
#ifndef SEGMENT_LOOP_HINTS
#define SEGMENT_LOOP_HINTS 0
#endif
#if SEGMENT_LOOP_HINTS
#define SEGMENT_LOOP _Pragma("clang loop vectorize(enable) vectorize_predicate(enable)")
#define LOOP_HINTS_QUIET _Pragma("clang diagnostic push") _Pragma("clang diagnostic ignored \"-Wpass-failed\"")
#define LOOP_HINTS_LOUD _Pragma("clang diagnostic pop")
#else
#define SEGMENT_LOOP
#define LOOP_HINTS_QUIET
#define LOOP_HINTS_LOUD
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

#if RIDGED

/* A sample's octave jet at fraction x of a cell (field constants k): each component by the
 * statement sample_components gives it (runs_fields.cl, component_field and component_form),
 * written out, so that the loop over a cell's samples holds no loop over components. */
INLINE jet cell_sample_jet(const int dim, const real x, const field_cells_t k)
{
    const real u = fade(x), du = fade_slope(x);
    jet n = jet_zero();
    n.v = along_x(x, k.k[0].A1, k.k[0].A0, k.k[0].D1, k.k[0].D0);
    n.dx = along_x_dx(x, u, du, k.k[0]);
    if (dim >= 2)
        n.dy = along_x(x, k.k[1].A1, k.k[1].A0, k.k[1].D1, k.k[1].D0);
    if (dim == 3)
        n.dz = along_x(x, k.k[2].A1, k.k[2].A0, k.k[2].D1, k.k[2].D0);
#if DERIVATIVES == 2
    n.dxx = along_x_dxx(x, du, fade_curvature(x), k.k[0]);
    if (dim >= 2) {   /* dyy: field yy (2 in 2D, 3 in 3D); dxy: d/dx of field y */
        n.dyy = along_x(x, k.k[dim].A1, k.k[dim].A0, k.k[dim].D1, k.k[dim].D0);
        n.dxy = along_x_dx(x, u, du, k.k[1]);
    }
    if (dim == 3) {   /* dzz: field zz; dxz: d/dx of field z; dyz: field yz */
        n.dzz = along_x(x, k.k[4].A1, k.k[4].A0, k.k[4].D1, k.k[4].D0);
        n.dxz = along_x_dx(x, u, du, k.k[2]);
        n.dyz = along_x(x, k.k[5].A1, k.k[5].A0, k.k[5].D1, k.k[5].D0);
    }
#endif
    return n;
}

/* Adds (store: stores) w times jet s to the chunk's accumulators of sample q, component c at
 * acc[c * RUN_CHUNK + q] in the output layout's order. */
INLINE void accumulate_jet(CHUNK_SPACE real *acc, const int q, const int store, const int dim, const real w,
                           const jet *s)
{
    accumulate_component(acc, q, store, w, s->v);
    accumulate_component(acc, RUN_CHUNK + q, store, w, s->dx);
    if (dim >= 2)
        accumulate_component(acc, 2 * RUN_CHUNK + q, store, w, s->dy);
    if (dim == 3)
        accumulate_component(acc, 3 * RUN_CHUNK + q, store, w, s->dz);
#if DERIVATIVES == 2
    accumulate_component(acc, (dim + 1) * RUN_CHUNK + q, store, w, s->dxx);
    if (dim == 2) {
        accumulate_component(acc, 4 * RUN_CHUNK + q, store, w, s->dyy);
        accumulate_component(acc, 5 * RUN_CHUNK + q, store, w, s->dxy);
    } else if (dim == 3) {
        accumulate_component(acc, 5 * RUN_CHUNK + q, store, w, s->dyy);
        accumulate_component(acc, 6 * RUN_CHUNK + q, store, w, s->dzz);
        accumulate_component(acc, 7 * RUN_CHUNK + q, store, w, s->dxy);
        accumulate_component(acc, 8 * RUN_CHUNK + q, store, w, s->dxz);
        accumulate_component(acc, 9 * RUN_CHUNK + q, store, w, s->dyz);
    }
#endif
}

/* Samples [first, last) of one cell (field constants k) into the chunk's accumulators (its
 * first sample at base), octave oc.octave of the ridged sum; oc.signals[i - base] holds the
 * sample's previous signal jet on entry (unread in the first octave) and this one's on return;
 * `store` (the first octave) stores. */
INLINE void ridged_samples_from_cell_fields(CHUNK_SPACE real *acc, const int base, const int first, const int last,
                                            const chunk_octave_t oc, const int dim, const field_cells_t k,
                                            const int store)
{
    for (int i = first; i < last; ++i) {
        const int q = i - base;
        const jet n = cell_sample_jet(dim, oc.fracs[i], k);
        if (store)
            oc.signals[q] = jet_zero();  /* the first octave reads no previous signal: none is left unset */
        ridged_signal_jet(&n, oc.signals + q, oc.octave, oc.weights);
        accumulate_jet(acc, q, store, dim, oc.weight, oc.signals + q);
    }
}

/* The per-sample signal jets of a derivative kernel's chunk (private, as the value kernels' S). */
#define RIDGED_SIGNALS jet ridged_signals[RUN_CHUNK]
#define RIDGED_SIGNALS_ARG ridged_signals
#define WITH_RIDGED_SIGNALS(oc, jets) ((oc).signals = (jets))
#else
#define RIDGED_SIGNALS
#define RIDGED_SIGNALS_ARG ((__private jet *)0)
#define WITH_RIDGED_SIGNALS(oc, jets) ((void)0)
#endif /* RIDGED */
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
 * vectoriser gives up on loops with more components). Called with a constant store. */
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

LOOP_HINTS_QUIET  /* SEGMENT_LOOP where the compiler cannot honour it says so at every build */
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
LOOP_HINTS_LOUD

/* The chunk arrays of a dim-dimensional kernel: the tables (two per field for the plane
 * tables; with DERIVATIVES=1 four, for the segments' cell constants, in the same arrays),
 * then the accumulators. */
#define TABLE_ARRAYS(dim) ((DERIVATIVES == 1 ? 4 : 2) * FIELDS_##dim)
#define CHUNK_ARRAYS(dim) (TABLE_ARRAYS(dim) + COMPONENTS_##dim)

#endif /* PYPERLIN_RUNS_DERIVATIVES_CL */
