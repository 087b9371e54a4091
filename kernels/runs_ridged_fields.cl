/*
 * The ridged sum's derivatives in the runs grid kernels (-D RIDGED=1 -D DERIVATIVES=1|2): a
 * per-sample chain where runs_derivatives.cl accumulates a cell's samples. Each sample's octave
 * jet comes from the cell's fields by sample_components (as the runs point kernels read it), goes
 * through common.cl's ridged_signal_jet with the sample's previous signal jet (kept per sample
 * of the chunk in a private array, like the value kernels' S), and is added with the octave's
 * weight component by component (accumulate_component): the same operations on the same bits
 * as the point kernels' add_octave_jet, so at() gives the grids' bits, and the value is
 * octave_value's, as the ridged value kernels sum it.
 */

#ifndef PYPERLIN_RUNS_RIDGED_FIELDS_CL
#define PYPERLIN_RUNS_RIDGED_FIELDS_CL

#if RIDGED

/* A sample's components (output order, runs_fields.cl) as a jet, and back. */
INLINE jet components_jet(const int dim, const real *c)
{
    jet j = jet_zero();
    j.v = c[0];
    j.dx = c[1];
    if (dim > 1)
        j.dy = c[2];
    if (dim > 2)
        j.dz = c[3];
#if DERIVATIVES > 1
    const real *h = c + 1 + dim;
    j.dxx = h[0];
    if (dim == 2) {
        j.dyy = h[1];
        j.dxy = h[2];
    } else if (dim == 3) {
        j.dyy = h[1];
        j.dzz = h[2];
        j.dxy = h[3];
        j.dxz = h[4];
        j.dyz = h[5];
    }
#endif
    return j;
}

INLINE void jet_components(const int dim, const jet j, real *c)
{
    c[0] = j.v;
    c[1] = j.dx;
    if (dim > 1)
        c[2] = j.dy;
    if (dim > 2)
        c[3] = j.dz;
#if DERIVATIVES > 1
    real *h = c + 1 + dim;
    h[0] = j.dxx;
    if (dim == 2) {
        h[1] = j.dyy;
        h[2] = j.dxy;
    } else if (dim == 3) {
        h[1] = j.dyy;
        h[2] = j.dzz;
        h[3] = j.dxy;
        h[4] = j.dxz;
        h[5] = j.dyz;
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
        real c[COMPONENTS_MAX];
        sample_components(dim, oc.fracs[i], k, c);
        const jet s = ridged_signal_jet(components_jet(dim, c), oc.signals[q], oc.octave, oc.weights);
        oc.signals[q] = s;
        jet_components(dim, s, c);
        for (int m = 0; m < component_count(dim); ++m)
            accumulate_component(acc, m * RUN_CHUNK + q, store, oc.weight, c[m]);
    }
}

/* The per-sample signal jets of a derivative kernel's chunk (private, as the value kernels' S). */
#define RIDGED_SIGNALS jet ridged_signals[RUN_CHUNK]
#define WITH_RIDGED_SIGNALS(oc) ((oc).signals = ridged_signals)
#else
#define RIDGED_SIGNALS
#define WITH_RIDGED_SIGNALS(oc) ((void)0)
#endif /* RIDGED */

#endif /* PYPERLIN_RUNS_RIDGED_FIELDS_CL */
