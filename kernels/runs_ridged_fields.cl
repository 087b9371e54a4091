/*
 * The ridged sum's derivatives in the runs grid kernels (-D RIDGED=1 -D DERIVATIVES=1|2): a
 * per-sample chain where runs_derivatives.cl accumulates a cell's samples. Each sample's octave
 * jet comes from the cell's fields by sample_components' statements (as the runs point kernels
 * read it), goes through common.cl's ridged_signal_jet with the sample's previous signal jet
 * (kept per sample of the chunk in a private array, like the value kernels' S), and is added
 * with the octave's weight component by component (accumulate_component): the same operations
 * on the same bits
 * as the point kernels' add_octave_jet, so at() gives the grids' bits, and the value is
 * octave_value's, as the ridged value kernels sum it.
 */

#ifndef PYPERLIN_RUNS_RIDGED_FIELDS_CL
#define PYPERLIN_RUNS_RIDGED_FIELDS_CL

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
#define WITH_RIDGED_SIGNALS(oc) ((oc).signals = ridged_signals)
#else
#define RIDGED_SIGNALS
#define WITH_RIDGED_SIGNALS(oc) ((void)0)
#endif /* RIDGED */

#endif /* PYPERLIN_RUNS_RIDGED_FIELDS_CL */
