/* Adaptive Dormand-Prince 5(4) over one communication step, allocation-free. */
#ifndef DOPRI5_H
#define DOPRI5_H

#include <stddef.h>

#include "rk4.h"

#if defined(__GNUC__) && !defined(_WIN32)
#pragma GCC visibility push(hidden)
#endif

enum { DOPRI5_STEP_TOO_SMALL = -1, DOPRI5_TOO_MANY_STEPS = -2 };

/* The scratch dopri5_integrate needs: this many vectors of n doubles. */
#define DOPRI5_WORK_VECTORS 9u

/* Called after every accepted step, at its end t: a model may project its state (normalise a quaternion). */
typedef void (*ode_post_step)(void *context, double t, double *x);

/* Integrates x from t0 to exactly t1. *h is the step to try first (<= 0: choose one) and, on
 * return, the step proposed for the next call; no step is longer than h_max. The local error of
 * each step is kept below atol + rtol |x| (RMS over the state); more than max_steps attempts
 * (accepted or rejected) give up with DOPRI5_TOO_MANY_STEPS. work holds DOPRI5_WORK_VECTORS * n
 * doubles. Returns 0, a non-zero status of rhs, or one of the DOPRI5_ codes; after a failure x is
 * the state of the last accepted step (fmi2DoStep restores its own copy). */
int dopri5_integrate(rk4_rhs rhs, ode_post_step post, void *context, size_t n, double t0, double t1, double *x,
                     double *h, double h_max, double rtol, double atol, long max_steps, double *work);

#if defined(__GNUC__) && !defined(_WIN32)
#pragma GCC visibility pop
#endif

#endif
