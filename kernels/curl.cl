/*
 * What the curl builds share (-D CURL=1 -D DERIVATIVES=1): the potentials' tables, one after
 * the other, and the velocity from their gradients.
 *
 * The grid and point kernels of a curl build read potential p's tables at p times one
 * potential's entries (pyperlin_cl/engine/fused_curl.py concatenates them): direct builds
 * their perm (with its hash table under -D PERM_PAIRS=1: direct_tables.py) and grad, runs
 * builds their paired perm, folded gradients and cube codes (runs_tables.py).
 * 3D: three potentials psi1, psi2, psi3, v = (d psi3/dy - d psi2/dz, d psi1/dz - d psi3/dx,
 *     d psi2/dx - d psi1/dy);
 * 2D: one potential psi, vx = d psi/dy, vy = -d psi/dx.
 * Each component is the one subtraction (or negation) of pyperlin_cl/curl.py's combination of
 * the potentials' gradients: the same bits.
 */

#ifndef PYPERLIN_CURL_CL
#define PYPERLIN_CURL_CL

#include "common.cl"

#if GRID_RUNS
#define CURL_PERM_ENTRIES 512
#if GRADIENTS_EDGES
#define CURL_GRAD_ENTRIES(dim) 512
#define CURL_CUBE_ENTRIES (256 * 512)
#else
#define CURL_GRAD_ENTRIES(dim) (512 * ((dim) == 3 ? 4 : (dim)))
#define CURL_CUBE_ENTRIES 1
#endif
#else
#define CURL_PERM_ENTRIES (PERM_PAIRS ? PAIR_TABLE + 256 * 256 : 512)
#define CURL_GRAD_ENTRIES(dim) (512 * (dim))
#define CURL_CUBE_ENTRIES 1
#endif

/* Entries of one 4D potential's tables (4D programs: runs4_planes.cl, noise4.cl; no hash table). */
#define CURL4_PERM_ENTRIES 512
#if GRID_RUNS && GRADIENTS_EDGES
#define CURL4_GRAD_ENTRIES 512
#else
#define CURL4_GRAD_ENTRIES 2048
#endif

/* The potentials a dim-dimensional field reads. */
#define CURL_POTENTIALS(dim) ((dim) == 3 ? 3 : 1)

#if DERIVATIVES
/* v from the three potentials' fractal sums (their gradients), sample s of count. */
INLINE void store_velocity3(__global real *out, const long count, const long s, const jet *psi)
{
    out[s] = psi[2].dy - psi[1].dz;
    out[count + s] = psi[0].dz - psi[2].dx;
    out[2 * count + s] = psi[1].dx - psi[0].dy;
}

/* v of a 2D field from its potential's fractal sum, sample s of count. */
INLINE void store_velocity2(__global real *out, const long count, const long s, const jet *psi)
{
    out[s] = psi[0].dy;
    out[count + s] = -psi[0].dx;
}

/* The fractal sums of a field's potentials, a jet (type JET, ZERO() its zero) each: type
 * NAME, NAME##_zero() all zero. */
#define CURL_SUM(NAME, JET, ZERO, POTENTIALS)                                                   \
    typedef struct { JET p[POTENTIALS]; } NAME;                                                \
    INLINE NAME NAME##_zero(void)                                                              \
    {                                                                                          \
        NAME s;                                                                                \
        _Pragma("unroll") for (int k = 0; k < (POTENTIALS); ++k) s.p[k] = ZERO();               \
        return s;                                                                              \
    }
CURL_SUM(curl_sum2, jet, jet_zero, 1)
CURL_SUM(curl_sum3, jet, jet_zero, 3)

/* Each potential's octave added to its own sum (add_octave_jet: the gradient kernels' statements;
 * `signal`, the ridged sums' previous octaves, is the caller's), and the velocity stored. */
#define ADD_CURL(sum, value, o)                                                                            \
    _Pragma("unroll") for (int k_ = 0; k_ < (int)(sizeof((sum).p) / sizeof(jet)); ++k_)                    \
        add_octave_jet(&(sum).p[k_], &signal.p[k_], (value).p[k_], weights, (o))
#define STORE_CURL(out, count, s, dim, sum) store_velocity##dim((out), (count), (s), (sum).p)
#endif

#endif /* PYPERLIN_CURL_CL */
