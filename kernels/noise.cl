/*
 * Perlin noise over grids and point sets (pyperlin-cl): the program the builder compiles
 * (pyperlin_cl/engine/program.py, with -I set to this folder; each engine of
 * pyperlin_cl/engine/ declares its kernels' arguments).
 *
 * Build options (pyperlin_cl/engine/program.py sets them; the two RUN_ ones only with GRID_RUNS=1):
 *   -D REAL_DOUBLE=0|1        float32 or float64 arithmetic and output
 *   -D FADE_QUINTIC=0|1       3t^2-2t^3 (Perlin 1985) or 6t^5-15t^4+10t^3 (Perlin 2002)
 *   -D GRADIENTS_EDGES=0|1    table G of pseudo-random gradients (noise.c) or the 16
 *                             cube-edge gradients picked by hash & 15 (ImprovedNoise.java)
 *   -D OCTAVES=n              octaves of the fractal sum (known at build time)
 *   -D TURBULENCE=0|1         sum noise (fBm) or |noise| (turbulence)
 *   -D RIDGED=0|1             Musgrave's ridged multifractal instead (common.cl: octave_value);
 *                             its offset and ridge gain follow the per-octave weights in weights[]
 *                             (with DERIVATIVES, then the octaves' frequencies: ridged_signal_jet,
 *                             and runs_derivatives.cl in the runs grid kernels)
 *   -D GRID_RUNS=0|1          grid kernels: one work-item per sample (grid1/2/3, direct.cl) or
 *                             one per run of samples along x (grid1_runs/2_runs/3_runs, runs.cl)
 *   -D RUN_CHUNK=n            samples along x of one work-item of the runs kernels
 *   -D HAS_FP64=0|1           the device does float64: build grid1_split (1D grids split into
 *                             cells and fractions in the kernel, split.cl) and the point-set
 *                             kernels that split their points themselves (points_split.cl)
 *   -D PERM_PAIRS=0|1         direct kernels (GRID_RUNS=0): perm is followed by a hash table of
 *                             its dimension (common.cl, PAIR_TABLE: 3D P[P[x]+y], 2D and 1D the
 *                             corners' gradient codes), one load for a chain of two or three;
 *                             the direct engine sets it on CPU devices (direct.py)
 *   -D SPLIT_MOD256=0|1       the split of split.cl takes every modulus as 256 (no axis has a
 *                             period in any octave: both engines set it then), and the runs
 *                             point functions take every row as paired (points.cl); same values
 *   -D SPLIT_FLOAT32=0|1      float32 output with SPLIT_MOD256 and power-of-two frequencies: the
 *                             float32 inputs' point kernels split in float32, with the float64
 *                             split's results (points_split.cl; both engines set it then)
 *   -D POINTS_BLOCK=n         points per work-item of the split point kernels (points_split.cl):
 *                             a block on CPUs, in a loop the compiler vectorises; 1 elsewhere
 *   -D NO_HELPER_RESTRICT=0|1 runs derivative kernels: 1 drops restrict from their helpers'
 *                             chunk pointers (the runs engine sets it on simulator devices,
 *                             Oclgrind, which cannot run what inlining restrict helpers leaves)
 *   -D SEGMENT_LOOP_HINTS=0|1 runs derivative kernels: 1 marks their loops over a segment's samples
 *                             and a chunk's segments for vectorisation with a masked remainder
 *                             (runs_derivatives.cl; the runs engine sets it on CPU devices)
 *   -D RUN_LOCAL_GROUP=n      runs kernels: chunk arrays in local memory for groups of up to n
 *                             work-items (0: in private memory)
 *   -D DERIVATIVES=0|1|2      what each sample holds: the value (0, the default), the value and
 *                             the gradient (1), or also the Hessian (2), with respect to the
 *                             coordinates in lattice units. The kernels keep their names and
 *                             arguments; the output holds the components component-major:
 *                             component c of the launch's sample s at out[c * count + s], count
 *                             being the launch's samples (nx*ny*nz of its grid or tile, or n
 *                             points). Components: 1D value, dx, dxx; 2D value, dx, dy, dxx, dyy,
 *                             dxy; 3D value, dx, dy, dz, dxx, dyy, dzz, dxy, dxz, dyz; 4D value, dx,
 *                             dy, dz, dw, dxx, dyy, dzz, dww, dxy, dxz, dxw, dyz, dyw, dzw
 *                             (DERIVATIVES=1 writes the first 1 + d). weights then holds OCTAVES * (1 + DERIVATIVES)
 *                             entries: weights[o], weights[o] * lacunarity^o at OCTAVES + o and
 *                             weights[o] * lacunarity^(2o) at 2 * OCTAVES + o. Turbulence gives
 *                             |n|, sign(n) grad n and sign(n) H(n) (sign(0) = 0). The value
 *                             component has the bits of the DERIVATIVES=0 value.
 *   -D CURL=0|1             curl builds (with DERIVATIVES=1): the grid and point kernels read
 *                             the potentials' tables one after the other and store only the
 *                             velocity (curl.cl; pyperlin_cl/engine/fused_curl.py)
 *   -D WITH_4D=0|1            also build the 4D kernels (grid4 or grid4_runs, points4, and
 *                             points4_split_* with HAS_FP64): a program of its own, built on a
 *                             Noise's first 4D call, so that 1D-3D programs do not compile 4D kernels
 *
 * Grid coordinates arrive already split on the host (in float64): per axis and octave, a packed
 * lattice cell (common.cl) and the fraction f in [0, 1] inside the cell. The kernels
 * therefore never hold a large coordinate, and periodicity costs nothing here.
 * weights[o] = gain^o / sum(gain^k), the fractal weights; with RIDGED=1, then the offset and the
 * ridge gain (weights[RIDGE_OFFSET_INDEX], weights[RIDGE_GAIN_INDEX]: after every per-octave entry).
 *
 * Files (include guards keep one copy of each; each kernel is defined once):
 *   real.cl               the real type (float or double) by REAL_DOUBLE
 *   common.cl             fades, hashing, gradients, the fractal sum, 1D-3D jets (DERIVATIVES)
 *   direct.cl             grid1/2/3, one work-item per sample (GRID_RUNS=0; value, jets, curl)
 *   runs.cl               grid1/2/3_runs, one work-item per run of samples along x (GRID_RUNS=1;
 *                         value, derivatives, curl: the pieces by the build)
 *   runs_rows.cl          the runs kernels' value paths of a row's chunk: chunks, segments, octaves
 *   runs_planes.cl        the plane constants of a row (cells hashed once per row and octave)
 *   runs_fields.cl        the planes of the derivative fields (DERIVATIVES)
 *   runs_derivatives.cl   the runs kernels' derivative paths, accumulators and ridged chain rule
 *   curl.cl               what curl builds share: the potentials' table layout, the velocity store
 *   points.cl             points: cells and fractions split on the host, both implementations
 *   split.cl              grid1_split and the split of coordinates in the kernel (HAS_FP64)
 *   points_split.cl       points{1,2,3}_split_*: points split in the kernel, in blocks (CPUs);
 *                         with CURL=1 the velocity at 2D/3D points
 *   noise4.cl             one 4D sample's arithmetic (pyperlin_cl/reference_4d.py)
 *   noise4_derivatives.cl 4D jets
 *   direct4.cl            grid4 (WITH_4D=1)
 *   runs4.cl              grid4_runs (WITH_4D=1, GRID_RUNS=1) and its value paths
 *   runs4_planes.cl       the plane constants of 4D rows
 *   runs4_derivatives.cl  grid4_runs's derivative path (DERIVATIVES)
 *   points4.cl            points4 and points4_split_* (with CURL=1, the velocity at 4D points)
 *   limits.cl             the bench's store and FMA peak kernels (a program of their own)
 */

#include "common.cl"
#if GRID_RUNS
#include "runs.cl"
#else
#include "direct.cl"
#endif
#include "points.cl"
#if HAS_FP64
#include "split.cl"
#include "points_split.cl"
#endif
#if WITH_4D
#if GRID_RUNS
#include "runs4.cl"
#else
#include "direct4.cl"
#endif
#include "points4.cl"
#endif
