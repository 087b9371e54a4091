/*
 * The first and second derivatives of the fade curves of common.cl (fade), for the kernels
 * built with -D DERIVATIVES=1|2.
 *
 *   cubic    s(t) = 3t^2 - 2t^3:          s'(t) = 6t(1 - t),        s''(t) = 6 - 12t
 *   quintic  s(t) = 6t^5 - 15t^4 + 10t^3: s'(t) = 30t^2(t - 1)^2,   s''(t) = 60t(t - 1)(2t - 1)
 */

#ifndef FADE_DERIVATIVE_DEFINED
#define FADE_DERIVATIVE_DEFINED

#include "common.cl"

INLINE real fade_derivative(real t)
{
#if FADE_QUINTIC
    const real q = t * (t - (real)1);
    return (real)30 * q * q;
#else
    return (real)6 * t * ((real)1 - t);
#endif
}

INLINE real fade_second_derivative(real t)
{
#if FADE_QUINTIC
    return (real)60 * t * (t - (real)1) * ((real)2 * t - (real)1);
#else
    return (real)6 - (real)12 * t;
#endif
}

#endif /* FADE_DERIVATIVE_DEFINED */
