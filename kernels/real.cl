/*
 * The arithmetic type of a program: `real` is float, or double with -D REAL_DOUBLE=1.
 * Shared by the noise program (common.cl) and the machine-limits program (limits.cl).
 */

#ifndef PYPERLIN_REAL_CL
#define PYPERLIN_REAL_CL

#if REAL_DOUBLE
#pragma OPENCL EXTENSION cl_khr_fp64 : enable
typedef double real;
#else
typedef float real;
#endif

#endif /* PYPERLIN_REAL_CL */
