/*
 * Point sets split into cells and fractions in the kernel (-D HAS_FP64=1).
 *
 * The points arrive as the caller holds them, float32 or float64, at element
 * pts[first + p * stride_p + axis * stride_a] (any strided (N, d) layout). Per octave o and
 * axis a the kernel forms c = frequency[o] * coordinate (the coordinate itself at o = 0) and
 * splits it in float64 with the host's operations (split.cl), modulus[o * dim + a] being the
 * axis's period in that octave, or 256. The values are therefore bitwise those of the host
 * split (pyperlin_cl/engine/lattice.py) and of the grids. A point with a non-finite
 * coordinate, or one whose scaled coordinate reaches 2^51 (where this split stops being
 * exact), sets flags[0]; the host then evaluates that chunk with its own split (and refuses
 * what it refuses).
 *
 * With -D SPLIT_FLOAT32=1 (the engines set it for float32 output where every axis wraps at 256
 * and every octave's frequency is a power of two: lattice.py, split_float32_macro) the float32
 * inputs' kernels split in float32 instead: the scaled coordinate f x is then exact in float32,
 * its floor too, and c - floor(c) rounded once to float32 is the float64 difference rounded to
 * float32 (that difference is exact in float64), so the cells and fractions are the float64
 * split's, bit for bit, in vectors twice as wide. Where a scaled coordinate reaches 2^22 (or is
 * not finite) that split would not be exact: flags[0] is set, and the host evaluates the chunk
 * with the float64 kernel (pyperlin_cl/engine/points.py).
 *
 * Kernels points{1,2,3}_split_{f32,f64} (and points4.cl's points4_split_*): dimension and input
 * type known at build time.
 */

#ifndef PYPERLIN_POINTS_SPLIT_CL
#define PYPERLIN_POINTS_SPLIT_CL

#include "split.cl"
#include "curl.cl"

#ifndef POINTS_BLOCK
#error "points_split.cl needs -D POINTS_BLOCK (BuildOptions.points_block)"
#endif

/* The loops over a block's points, marked for vectorisation (see POINTS_SPLIT_KERNEL), with
 * -D DERIVATIVES too: the sums are kept component-major (BLOCK_GET) and the runs fields' loops
 * over fields and components unrolled (runs_fields.cl), so the jets' loops vectorise as well. */
#define BLOCK_LOOP _Pragma("clang loop vectorize(enable) vectorize_width(8)")
/* The octave loop over a block, by dimension: vectorised too, but for 4D jets, whose blend of
 * sixteen corners (noise4_derivatives.cl) the vectoriser refuses (it would warn at every build). */
#define OCTAVE_LOOP_1 BLOCK_LOOP
#define OCTAVE_LOOP_2 BLOCK_LOOP
#define OCTAVE_LOOP_3 BLOCK_LOOP
#if DERIVATIVES
#define OCTAVE_LOOP_4
#else
#define OCTAVE_LOOP_4 BLOCK_LOOP
#endif

/* A block's fractal sums, component-major: a sum (a real, or a jet of reals) of point i is
 * block[c][i] for its words c, so that the loops over a block's points read and write every
 * component at consecutive addresses (an array of jets would be an array of aggregates, which
 * the vectoriser refuses). */
#define SUM_WORDS(T) (sizeof(T) / sizeof(real))
#define BLOCK_GET(T, value, block, i)                                  \
    _Pragma("unroll") for (int c_ = 0; c_ < SUM_WORDS(T); ++c_)        \
        ((real *)&(value))[c_] = (block)[c_][i]
#define BLOCK_SET(T, block, i, value)                                  \
    _Pragma("unroll") for (int c_ = 0; c_ < SUM_WORDS(T); ++c_)        \
        (block)[c_][i] = ((const real *)&(value))[c_]

#define SPLIT_BOUND 0x1p51

/* Whether c is outside (-2^51, 2^51) or NaN; |c| by clearing the sign bit, as fabs() for double
 * is a call here, which would keep the loop over work-items from being vectorised. */
INLINE int beyond_split(double c) { return !(as_double(as_long(c) & 0x7FFFFFFFFFFFFFFFL) < SPLIT_BOUND); }

/* The x cell as the point functions read it: hashed once in 2D and 3D for the runs kernels
 * (perm[i] = P[i] | P[i + 1] << 16 there), as pyperlin_cl/engine/runs_tables.py does on the host;
 * where x1 = x0 + 1 (mod 256) on every axis (POINT_ROWS_PAIRED, points.cl) one entry holds both. */
INLINE int point_x_cell(const int dim, int packed, __global const PERM_T *perm)
{
#if GRID_RUNS
    if (dim > 1) {
#if POINT_ROWS_PAIRED
        const int pair = perm[cell_lo(packed)];
        return (pair & 0xFFFF) | ((pair >> 16) << 8);
#else
        return (perm[cell_lo(packed)] & 0xFFFF) | ((perm[cell_hi(packed)] & 0xFFFF) << 8);
#endif
    }
#endif
    return packed;
}

/* Octave o's noise at (x[, y[, z]]) (frequency f, moduli m of its axes; w is the 4D kernels', unread
 * here); *far is set where the split would not be exact. */
INLINE POINT_SUM split_octave(const int dim, const int o, const double f, __global const double *m, double x,
                              double y, double z, double w, __global const PERM_T *perm, __global const GRAD_T *grad,
                              __global const int *cube, int *far)
{
    const double cx = o == 0 ? x : f * x;
    const double cy = o == 0 ? y : f * y;
    const double cz = o == 0 ? z : f * z;
    double fx, fy, fz;
    const int px = split_scaled(cx, m[0], &fx);
    if (dim == 1) {
        *far |= beyond_split(cx);
        return POINT1(px, (real)fx, perm, grad, cube);
    } else if (dim == 2) {
        *far |= beyond_split(cx) | beyond_split(cy);
        const int py = split_scaled(cy, m[1], &fy);
        return POINT2(point_x_cell(dim, px, perm), py, (real)fx, (real)fy, perm, grad, cube);
    } else {
        *far |= beyond_split(cx) | beyond_split(cy) | beyond_split(cz);
        const int py = split_scaled(cy, m[1], &fy);
        const int pz = split_scaled(cz, m[2], &fz);
        return POINT3(point_x_cell(dim, px, perm), py, pz, (real)fx, (real)fy, (real)fz, perm, grad, cube);
    }
}

#ifndef SPLIT_FLOAT32
#define SPLIT_FLOAT32 0
#endif
#if SPLIT_FLOAT32 && (REAL_DOUBLE || !SPLIT_MOD256)
#error "-D SPLIT_FLOAT32=1 needs float32 output and -D SPLIT_MOD256=1"
#endif

#define SPLIT32_BOUND 0x1p22f

/* Whether c is outside (-2^22, 2^22) or NaN: the float32 split below is exact inside. */
INLINE int beyond_split32(float c) { return !(c < SPLIT32_BOUND && c > -SPLIT32_BOUND); }

/* floor(c) for |c| < 2^22, exactly, in float32 (floor_small's ways: clang's floor where FLOOR_BUILTIN,
 * else 1.5 * 2^23 for 1.5 * 2^52). */
INLINE float floor_small32(float c)
{
#pragma OPENCL FP_CONTRACT OFF
#if FLOOR_BUILTIN
    return __builtin_floorf(c);
#else
    const float t = (c + 0x1.8p23f) - 0x1.8p23f;
    return t > c ? t - 1.0f : t;
#endif
}

/* split_scaled for modulus 256 in float32 (|c| < 2^22): the same cell, and the fraction the float64
 * split gives once rounded to float32. cell + 1.5 * 2^23 is exact, its low mantissa bits hold
 * 2^22 + cell, whose low byte is cell mod 256. */
INLINE int split_scaled32(float c, float *fraction)
{
#pragma OPENCL FP_CONTRACT OFF
    const float cell = c == 0.0f ? c : floor_small32(c);
    const int x0 = as_int(cell + 0x1.8p23f) & 255;
    *fraction = c - cell;
    return x0 | (((x0 + 1) & 255) << 8);
}

/* split_octave with the float32 split (-D SPLIT_FLOAT32=1: f a power of two, so f x is exact);
 * *far is set where that split would not be exact. */
INLINE POINT_SUM split_octave32(const int dim, const int o, const float f, __global const double *m, float x,
                                float y, float z, float w, __global const PERM_T *perm, __global const GRAD_T *grad,
                                __global const int *cube, int *far)
{
    const float cx = o == 0 ? x : f * x;
    const float cy = o == 0 ? y : f * y;
    const float cz = o == 0 ? z : f * z;
    float fx, fy, fz;
    const int px = split_scaled32(cx, &fx);
    if (dim == 1) {
        *far |= beyond_split32(cx);
        return POINT1(px, fx, perm, grad, cube);
    } else if (dim == 2) {
        *far |= beyond_split32(cx) | beyond_split32(cy);
        const int py = split_scaled32(cy, &fy);
        return POINT2(point_x_cell(dim, px, perm), py, fx, fy, perm, grad, cube);
    } else {
        *far |= beyond_split32(cx) | beyond_split32(cy) | beyond_split32(cz);
        const int py = split_scaled32(cy, &fy);
        const int pz = split_scaled32(cz, &fz);
        return POINT3(point_x_cell(dim, px, perm), py, pz, fx, fy, fz, perm, grad, cube);
    }
}

/* A work-item takes the block of POINTS_BLOCK points from get_global_id(0) * POINTS_BLOCK (in a
 * last, partial block those past n redo point n - 1): their coordinates first (into private
 * arrays, read once for every octave), then octave by octave, each octave a loop over the block,
 * then the sums. A whole block of C-ordered (N, d) or Fortran-ordered points is read, and every
 * whole block stored, with indices the compiler sees are consecutive (vector loads and stores,
 * faster than element by element: docs/benchmarks.md); other layouts and the last block element by
 * element. On CPUs (points_block > 1) these loops are marked for vectorisation, 8 points wide:
 * PoCL's own loop over work-items leaves the body scalar wherever LLVM's cost model deems the
 * table lookups' emulated gathers too dear (LLVM 14 under znver3, a Zen 5's CPU name:
 * engine/pocl_cpu.py), and picks 4 wide for float64 inputs. On GPUs a block is one point. Per point the octaves are summed in order, with the same operations: the same bits
 * either way. SPLIT_OCTAVE evaluates an octave at a point (split_octave here, split_octave4 in
 * points4.cl), giving a SUM_T; ADD and STORE are the fractal sum's (points.cl's ADD_OCTAVE and
 * STORE_POINT, or points4.cl's). */
#define POINTS_SPLIT_KERNEL(DIM, SUFFIX, IN_T, COORD_T, SPLIT_OCTAVE, SUM_T, SUM_ZERO, ADD, STORE)        \
__kernel void points##DIM##_split_##SUFFIX(                                                                \
    __global real *restrict out, const long out_first, const long n, __global const IN_T *restrict pts,    \
    const long first, const long stride_p, const long stride_a, __global const double *restrict frequency, \
    __global const double *restrict modulus, __global const PERM_T *restrict perm,                        \
    __global const GRAD_T *restrict grad, __global const int *restrict cube,                              \
    __global const real *restrict weights, __global int *restrict flags)                                   \
{                                                                                                          \
    const long block = get_global_id(0) * POINTS_BLOCK;                                                    \
    if (block >= n)                                                                                        \
        return;                                                                                            \
    real sums[SUM_WORDS(SUM_T)][POINTS_BLOCK], signals[SUM_WORDS(SUM_T)][POINTS_BLOCK];                   \
    COORD_T xs[POINTS_BLOCK], ys[POINTS_BLOCK], zs[POINTS_BLOCK], ws[POINTS_BLOCK];                        \
    const int full = block + POINTS_BLOCK <= n;                                                            \
    if (full && stride_a == 1 && stride_p == DIM) {                                                        \
        __global const IN_T *q = pts + first + block * DIM;                                                \
        BLOCK_LOOP                                                                                         \
        for (int i = 0; i < POINTS_BLOCK; ++i) {                                                           \
            xs[i] = (COORD_T)q[i * DIM];                                                                   \
            ys[i] = DIM > 1 ? (COORD_T)q[i * DIM + 1] : (COORD_T)0;                                        \
            zs[i] = DIM > 2 ? (COORD_T)q[i * DIM + 2] : (COORD_T)0;                                        \
            ws[i] = DIM > 3 ? (COORD_T)q[i * DIM + 3] : (COORD_T)0;                                        \
        }                                                                                                  \
    } else if (full && stride_p == 1) {                                                                    \
        __global const IN_T *q = pts + first + block;                                                      \
        BLOCK_LOOP                                                                                         \
        for (int i = 0; i < POINTS_BLOCK; ++i) {                                                           \
            xs[i] = (COORD_T)q[i];                                                                         \
            ys[i] = DIM > 1 ? (COORD_T)q[i + stride_a] : (COORD_T)0;                                       \
            zs[i] = DIM > 2 ? (COORD_T)q[i + 2 * stride_a] : (COORD_T)0;                                   \
            ws[i] = DIM > 3 ? (COORD_T)q[i + 3 * stride_a] : (COORD_T)0;                                   \
        }                                                                                                  \
    } else {                                                                                               \
        BLOCK_LOOP                                                                                         \
        for (int i = 0; i < POINTS_BLOCK; ++i) {                                                           \
            const long p = block + i < n ? block + i : n - 1;                                              \
            __global const IN_T *q = pts + first + p * stride_p;                                           \
            xs[i] = (COORD_T)q[0];                                                                         \
            ys[i] = DIM > 1 ? (COORD_T)q[stride_a] : (COORD_T)0;                                           \
            zs[i] = DIM > 2 ? (COORD_T)q[2 * stride_a] : (COORD_T)0;                                       \
            ws[i] = DIM > 3 ? (COORD_T)q[3 * stride_a] : (COORD_T)0;                                       \
        }                                                                                                  \
    }                                                                                                      \
    int far = 0;                                                                                           \
    _Pragma("unroll")                                                                                      \
    for (int o = 0; o < OCTAVES; ++o) {                                                                    \
        const COORD_T f = (COORD_T)frequency[o];                                                           \
        __global const double *m = modulus + o * DIM;                                                      \
        OCTAVE_LOOP_##DIM                                                                                  \
        for (int i = 0; i < POINTS_BLOCK; ++i) {                                                           \
            const SUM_T value = SPLIT_OCTAVE(DIM, o, f, m, xs[i], ys[i], zs[i], ws[i], perm, grad, cube, &far); \
            SUM_T acc = SUM_ZERO, signal = SUM_ZERO;                                                       \
            if (o > 0) {                                                                                   \
                BLOCK_GET(SUM_T, acc, sums, i);                                                            \
                BLOCK_GET(SUM_T, signal, signals, i);                                                      \
            }                                                                                              \
            ADD(acc, value, o);                                                                            \
            BLOCK_SET(SUM_T, sums, i, acc);                                                                \
            BLOCK_SET(SUM_T, signals, i, signal);                                                          \
        }                                                                                                  \
    }                                                                                                      \
    if (far)                                                                                               \
        flags[0] = 1;                                                                                      \
    if (full) {                                                                                            \
        BLOCK_LOOP                                                                                         \
        for (int i = 0; i < POINTS_BLOCK; ++i) {                                                           \
            SUM_T acc;                                                                                     \
            BLOCK_GET(SUM_T, acc, sums, i);                                                                \
            STORE(out + out_first, n, block + i, DIM, acc);                                                \
        }                                                                                                  \
    } else {                  /* the last block: clamped indices, scattered stores, left scalar */         \
        for (int i = 0; i < POINTS_BLOCK; ++i) {                                                           \
            const long p = block + i < n ? block + i : n - 1;                                              \
            SUM_T acc;                                                                                     \
            BLOCK_GET(SUM_T, acc, sums, i);                                                                \
            STORE(out + out_first, n, p, DIM, acc);                                                        \
        }                                                                                                  \
    }                                                                                                      \
}

#if CURL
/* Curl at points (-D CURL=1, curl.cl): the 2D and 3D kernels evaluate every potential's octave
 * at a point (each with its own tables, with the statements of the gradient's kernels, so the
 * partials are the gradients' bits), sum each potential apart and store only the velocity.
 * The 1D kernels stay the gradient's: a field has no 1D curl. The sums and the store are
 * curl.cl's; here the octave of every potential at a point, by SPLIT (split_octave, or
 * split_octave32 for COORD_T float). */
#define CURL_SPLIT_OCTAVE(DIM, SPLIT, COORD_T)                                                             \
INLINE curl_sum##DIM SPLIT##_curl##DIM(const int dim, const int o, const COORD_T f, __global const double *m, \
    COORD_T x, COORD_T y, COORD_T z, COORD_T w, __global const PERM_T *perm, __global const GRAD_T *grad, \
    __global const int *cube, int *far)                                                                    \
{                                                                                                          \
    curl_sum##DIM s;                                                                                       \
    _Pragma("unroll") for (int k = 0; k < CURL_POTENTIALS(DIM); ++k)                                       \
        s.p[k] = SPLIT(dim, o, f, m, x, y, z, w, perm + k * CURL_PERM_ENTRIES,                             \
                       grad + k * CURL_GRAD_ENTRIES(DIM), cube + k * CURL_CUBE_ENTRIES, far);              \
    return s;                                                                                              \
}

CURL_SPLIT_OCTAVE(2, split_octave, double)
CURL_SPLIT_OCTAVE(2, split_octave32, float)
CURL_SPLIT_OCTAVE(3, split_octave, double)
CURL_SPLIT_OCTAVE(3, split_octave32, float)

/* The octave, sum and store of each dimension's kernels (SPLIT is split_octave or split_octave32). */
#define SPLIT_PIECES_2(SPLIT) SPLIT##_curl2, curl_sum2, curl_sum2_zero(), ADD_CURL, STORE_CURL
#define SPLIT_PIECES_3(SPLIT) SPLIT##_curl3, curl_sum3, curl_sum3_zero(), ADD_CURL, STORE_CURL
#else
#define SPLIT_PIECES_2(SPLIT) SPLIT, POINT_SUM, POINT_SUM_ZERO, ADD_OCTAVE, STORE_POINT
#define SPLIT_PIECES_3(SPLIT) SPLIT, POINT_SUM, POINT_SUM_ZERO, ADD_OCTAVE, STORE_POINT
#endif
#define SPLIT_PIECES_1(SPLIT) SPLIT, POINT_SUM, POINT_SUM_ZERO, ADD_OCTAVE, STORE_POINT

/* The 1D-3D kernels (their pieces expanded into POINTS_SPLIT_KERNEL's arguments first). */
#define POINTS_SPLIT_KERNEL_OF(...) POINTS_SPLIT_KERNEL(__VA_ARGS__)
#define POINTS_SPLIT_KERNEL_3(DIM, SUFFIX, IN_T, COORD_T, SPLIT) \
    POINTS_SPLIT_KERNEL_OF(DIM, SUFFIX, IN_T, COORD_T, SPLIT_PIECES_##DIM(SPLIT))

#if SPLIT_FLOAT32
POINTS_SPLIT_KERNEL_3(1, f32, float, float, split_octave32)
POINTS_SPLIT_KERNEL_3(2, f32, float, float, split_octave32)
POINTS_SPLIT_KERNEL_3(3, f32, float, float, split_octave32)
#else
POINTS_SPLIT_KERNEL_3(1, f32, float, double, split_octave)
POINTS_SPLIT_KERNEL_3(2, f32, float, double, split_octave)
POINTS_SPLIT_KERNEL_3(3, f32, float, double, split_octave)
#endif
POINTS_SPLIT_KERNEL_3(1, f64, double, double, split_octave)
POINTS_SPLIT_KERNEL_3(2, f64, double, double, split_octave)
POINTS_SPLIT_KERNEL_3(3, f64, double, double, split_octave)

#endif /* PYPERLIN_POINTS_SPLIT_CL */
