/*
 * One work-item's chunk of a row (RUN_CHUNK samples along x) in one octave: the paths of the
 * runs kernels (runs.cl).
 *
 * The host cuts each row, per octave, into segments of samples sharing a cell, also cut at
 * chunk boundaries: seg_start lists every segment's first sample (then nx, per octave), and
 * chunk_first[o * (nchunks + 1) + c] is the first segment of chunk c in octave o; seg_of[i]
 * is sample i's segment within its chunk. Each octave takes one of three paths (bit o of the
 * masks; pyperlin_cl/engine/runs_tables.py):
 *   - `long_runs` (many samples a cell): per_long_segment;
 *   - `coherent` (3 or more samples a cell): per_segment;
 *   - otherwise: per_row_table (per_side_tables for the 3D random-gradient set);
 *   - rows whose y or z corners are not neighbours in some octave (a period's wrap rows):
 *     in every octave per_segment or per_row_table, each plane's corners looked up one by one
 *     (no pairing, no cube table).
 * A third pass sharing one plane between two neighbouring cells is not used: its gathers
 * from the chunk arrays cost more than the plane it saves.
 * Every path evaluates the very same expressions, so a sample's value depends only on its
 * cell, its row and its fraction, never on the path, a chunk or a tile: bitwise the same for
 * any tiling.
 */

#ifndef PYPERLIN_RUNS_ROWS_CL
#define PYPERLIN_RUNS_ROWS_CL

#include "runs_planes.cl"

#if RUN_CHUNK < 256
#error "the runs kernels keep a 256-entry plane table in their chunk arrays"
#endif

/* The chunk arrays (cell constants of the segments, or the row's plane table): RUN_CHUNK
 * reals each. With RUN_LOCAL_GROUP > 0 they live in local memory, one slice per work-item
 * of a group of at most that many; each work-item touches its own slice only. PoCL lays
 * private arrays out per work-item of a group and gathers from them with 64-bit addresses;
 * from local memory the gathers take 32-bit offsets from one base. Four arrays; the
 * random-gradient set's 3D side tables need two more (pyperlin_cl/engine/runs_tables.py: chunk_arrays
 * must agree). CHUNK_ARRAY declares one in a kernel's outermost block, where OpenCL wants
 * local arrays declared. */
#if RUN_LOCAL_GROUP
#define CHUNK_SPACE __local
#define CHUNK_ARRAY(name, slice)                                                                \
    __local real name##_group[RUN_LOCAL_GROUP * RUN_CHUNK];                                     \
    __local real *name = name##_group + (slice)
#else
#define CHUNK_SPACE __private
#define CHUNK_ARRAY(name, slice) real name[RUN_CHUNK]
#endif

/* This work-item's slice of the chunk arrays (its index in its group times RUN_CHUNK). */
INLINE int chunk_slice(void)
{
#if RUN_LOCAL_GROUP
    return (int)(get_local_id(0) + get_local_size(0) * (get_local_id(1) + get_local_size(1) * get_local_id(2)))
         * RUN_CHUNK;
#else
    return 0;
#endif
}

/* The chunk arrays; with the ridged sum, S holds each sample's signal of the previous octave
 * (sample i of the chunk at S[i - its first sample]). S is always private: beside chunk arrays
 * in local memory, its stores cannot alias their gathers, so the sample loops still vectorise. */
typedef struct {
    CHUNK_SPACE real *A1, *A0, *D1, *D0;
#if RIDGED
    __private real *S;
#endif
} chunk_t;

/* One chunk's share of octave o: the octave's weight, whether it is the first (which stores
 * rather than adds), the row's x cells, fractions and segment numbers in this octave, and
 * the chunk's segments [s_begin, s_end) of seg_start; the weights buffer and the chunk's
 * first sample, for chunk_signal(). */
typedef struct {
    real weight;
    int first;
    int octave;
    int sample0;
    __global const real *weights;
    __global const int *cells;
    __global const real *fracs;
    __global const int *segs;
    __global const int *seg_start;
    int s_begin, s_end;
#if RIDGED && DERIVATIVES
    __private jet *signals;     /* the derivative kernels' per-sample signal jets (runs_derivatives.cl) */
#endif
} chunk_octave_t;

INLINE chunk_octave_t chunk_octave(int o, int c, int nx, int nchunks, __global const int *chunk_first,
                                   __global const int *seg_start, __global const int *seg_of,
                                   __global const int *cell_x, __global const real *frac_x,
                                   __global const real *weights)
{
    chunk_octave_t oc;
    oc.weight = weights[o];
    oc.first = o == 0;
    oc.octave = o;
    oc.sample0 = c * RUN_CHUNK;
    oc.weights = weights;
    oc.cells = cell_x + (long)o * nx;
    oc.fracs = frac_x + (long)o * nx;
    oc.segs = seg_of + (long)o * nx;
    oc.seg_start = seg_start;
    oc.s_begin = chunk_first[(long)o * (nchunks + 1) + c];
    oc.s_end = chunk_first[(long)o * (nchunks + 1) + c + 1];
    return oc;
}

/* What every octave of a chunk reads along x (the runs grid kernels' arguments of these names:
 * RUNS_X_ARGS, then RUNS_X in the kernel): the grid's nx and chunks, the masks of the octaves'
 * paths, the segments, the x cells and fractions, the weights. */
typedef struct {
    int nx, nchunks;
    ulong coherent, long_runs;
    __global const int *chunk_first, *seg_start, *seg_of, *cell_x;
    __global const real *frac_x, *weights;
} runs_x_t;

#define RUNS_X_ARGS                                                                             \
    const ulong coherent, const ulong long_runs, __global const int *restrict chunk_first,      \
    __global const int *restrict seg_start, __global const int *restrict seg_of, AXIS_ARGS(x)
#define AXIS_ARGS(a) __global const int *restrict cell_##a, __global const real *restrict frac_##a
#define RUNS_X {nx, nchunks, coherent, long_runs, chunk_first, seg_start, seg_of, cell_x, frac_x, weights}

INLINE chunk_octave_t chunk_octave_of(int o, int c, const runs_x_t xs)
{
    return chunk_octave(o, c, xs.nx, xs.nchunks, xs.chunk_first, xs.seg_start, xs.seg_of, xs.cell_x, xs.frac_x,
                        xs.weights);
}

INLINE int next_corner(int c0, int c1) { return c1 == ((c0 + 1) & 255); }

/* Whether a 2D row is paired in every octave: its y cells (packed, one per octave, `stride`
 * apart) all have neighbouring corners. */
INLINE int rows_paired2(__global const int *cy, int y_stride)
{
    int paired = 1;
    for (int o = 0; o < OCTAVES; ++o)
        paired &= next_corner(cell_lo(cy[(long)o * y_stride]), cell_hi(cy[(long)o * y_stride]));
    return paired;
}

/* Whether a 3D row is paired in every octave: its y cells and its z cells all have
 * neighbouring corners. */
INLINE int rows_paired3(__global const int *cy, int y_stride, __global const int *cz, int z_stride)
{
    int paired = 1;
    for (int o = 0; o < OCTAVES; ++o)
        paired &= next_corner(cell_lo(cy[(long)o * y_stride]), cell_hi(cy[(long)o * y_stride]))
                & next_corner(cell_lo(cz[(long)o * z_stride]), cell_hi(cz[(long)o * z_stride]));
    return paired;
}

/* Octave oc's signal at sample i from its noise n (octave_value; `first`, a constant at each
 * call, is oc.first); the ridged sum reads the sample's previous signal from the chunk array S
 * (from the second octave on: the first finds it unset) and leaves this one there. */
INLINE real chunk_signal(const int i, const real n, const chunk_octave_t oc, const chunk_t chunk, const int first)
{
#if RIDGED
    __private real *s = chunk.S + (i - oc.sample0);
    *s = octave_value(n, first ? (real)0 : *s, first, oc.weights);
    return *s;
#else
    return octave_value(n, (real)0, first, oc.weights);
#endif
}

/* Samples [from, to) of the row into it, NOISE(i) being sample i's noise in octave oc: the
 * first octave stores, the others add (a loop each: `first` a constant in chunk_signal). */
#define ADD_SAMPLES(row, from, to, oc, chunk, NOISE)                                           \
    if ((oc).first) {                                                                          \
        for (int i = (from); i < (to); ++i)                                                    \
            (row)[i] = (real)0 + (oc).weight * chunk_signal(i, NOISE(i), (oc), (chunk), 1);     \
    } else {                                                                                   \
        for (int i = (from); i < (to); ++i)                                                    \
            (row)[i] += (oc).weight * chunk_signal(i, NOISE(i), (oc), (chunk), 0);              \
    }

/* Samples [first, last) of a long segment, from its cell's constants. */
INLINE void samples_from_cell(__global real *row, const int first, const int last, const chunk_octave_t oc,
                              const cell_t k, const chunk_t chunk)
{
#define CELL_SAMPLE(i) along_x(oc.fracs[i], k.A1, k.A0, k.D1, k.D0)
    ADD_SAMPLES(row, first, last, oc, chunk, CELL_SAMPLE)
#undef CELL_SAMPLE
}

/* Sample i from its segment's constants in the chunk arrays. */
INLINE real segment_sample(const int i, const chunk_octave_t oc, const chunk_t chunk)
{
    const int q = oc.segs[i];
    return along_x(oc.fracs[i], chunk.A1[q], chunk.A0[q], chunk.D1[q], chunk.D0[q]);
}

/* The chunk's samples from their segments' constants. */
INLINE void samples_from_segments(__global real *row, const chunk_octave_t oc, const chunk_t chunk)
{
#define SEGMENT_SAMPLE(i) segment_sample(i, oc, chunk)
    const int first = oc.seg_start[oc.s_begin], last = oc.seg_start[oc.s_end];
    ADD_SAMPLES(row, first, last, oc, chunk, SEGMENT_SAMPLE)
#undef SEGMENT_SAMPLE
}

/* Sample i from its cell's two planes in the row's plane table (chunk arrays A1, A0). */
INLINE real row_table_sample(const int i, const chunk_octave_t oc, const chunk_t chunk)
{
    const int cx = oc.cells[i];
    const real a1 = chunk.A1[cell_lo(cx)], a0 = chunk.A0[cell_lo(cx)];
    const real b1 = chunk.A1[cell_hi(cx)], b0 = chunk.A0[cell_hi(cx)];
    return along_x(oc.fracs[i], a1, a0, diff_slope(a1, b1), diff_offset(a0, b1, b0));
}

/* The chunk's samples from the row's plane table. */
INLINE void samples_from_row_table(__global real *row, const chunk_octave_t oc, const chunk_t chunk)
{
#define TABLE_SAMPLE(i) row_table_sample(i, oc, chunk)
    const int first = oc.seg_start[oc.s_begin], last = oc.seg_start[oc.s_end];
    ADD_SAMPLES(row, first, last, oc, chunk, TABLE_SAMPLE)
#undef TABLE_SAMPLE
}

/* Long segments (many samples a cell), one by one: the cell constants once, then a plain
 * loop over the segment's samples, which the compiler vectorises. */
INLINE void per_long_segment(__global real *row, const chunk_octave_t oc, const planes_t planes, const chunk_t chunk)
{
    for (int s = oc.s_begin; s < oc.s_end; ++s) {
        const int start = oc.seg_start[s], stop = oc.seg_start[s + 1];
        samples_from_cell(row, start, stop, oc, cell_constants(planes, oc.cells[start]), chunk);
    }
}

/* Two passes over the chunk: the cell constants of every segment (one vectorised loop over
 * segments), then every sample from its segment's constants (one over samples). Each
 * iteration of the first walks a chain of dependent table gathers: two interleaved hide
 * part of their latency. */
INLINE void per_segment(__global real *row, const chunk_octave_t oc, const planes_t planes, const chunk_t chunk)
{
#pragma clang loop interleave_count(2)
    for (int s = oc.s_begin; s < oc.s_end; ++s) {
        const cell_t k = cell_constants(planes, oc.cells[oc.seg_start[s]]);
        chunk.A1[s - oc.s_begin] = k.A1;
        chunk.A0[s - oc.s_begin] = k.A0;
        chunk.D1[s - oc.s_begin] = k.D1;
        chunk.D0[s - oc.s_begin] = k.D0;
    }
    samples_from_segments(row, oc, chunk);
}

/* The plane constants of all 256 hashed x planes of this row (a = P[X] in 0..255; a
 * vectorised loop, over consecutive table entries), then every sample's cell constants from
 * its two planes (gathers from that table). A row of 256 samples whose cells are a cell or
 * more apart needs up to 512 planes: the table halves the planes computed. */
INLINE void per_row_table(__global real *row, const chunk_octave_t oc, const planes_t planes, const chunk_t chunk)
{
    for (int a = 0; a < 256; ++a) {
        real s1, s0;
        plane(planes, a, &s1, &s0);
        chunk.A1[a] = s1;
        chunk.A0[a] = s0;
    }
    samples_from_row_table(row, oc, chunk);
}

#if !GRADIENTS_EDGES
/* The 3D random-gradient set's row table, on paired rows: first each y side's share of a
 * plane for all 256 partial hashes b = P[P[X] + Y] (contiguous gradient rows b + z0 and
 * b + z1; shares in E1, E0 and D1, D0), then every plane as the sum of its two sides' shares
 * (two gathers each from those tables, where plane3 makes twelve from the gradient table):
 * the same values. */
INLINE void per_side_tables(__global real *row, const chunk_octave_t oc, const planes_t planes, const chunk_t chunk,
                            CHUNK_SPACE real *E1, CHUNK_SPACE real *E0)
{
    const row3_t r = planes.r3;
    for (int b = 0; b < 256; ++b) {
        __global const real *g0 = planes.grad + 4 * (b + r.z0), *g1 = planes.grad + 4 * (b + r.z1);
        E1[b] = side_slope(r.w00, r.w01, g0, g1);
        E0[b] = side_offset(r.wy00, r.wz00, r.wy01, r.wz01, g0, g1);
        chunk.D1[b] = side_slope(r.w10, r.w11, g0, g1);
        chunk.D0[b] = side_offset(r.wy10, r.wz10, r.wy11, r.wz11, g0, g1);
    }
    for (int a = 0; a < 256; ++a) {
        const int p = planes.perm[a + r.y0];
        const int b0 = low16(p), b1 = high16(p);
        chunk.A1[a] = E1[b0] + chunk.D1[b1];
        chunk.A0[a] = E0[b0] + chunk.D0[b1];
    }
    samples_from_row_table(row, oc, chunk);
}
#endif

#endif /* PYPERLIN_RUNS_ROWS_CL */
