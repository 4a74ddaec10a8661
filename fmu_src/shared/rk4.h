/* Classical 4th-order Runge-Kutta on a state vector, allocation-free. */
#ifndef RK4_H
#define RK4_H

#include <stddef.h>

#if defined(__GNUC__) && !defined(_WIN32)
#pragma GCC visibility push(hidden)
#endif

/* x_dot = f(t, x): the time lets the inputs vary over a step (first-order hold). Returns 0 on success; a
 * non-zero return of `rhs` aborts the step with that value. */
typedef int (*rk4_rhs)(void *context, double t, const double *x, double *x_dot);

/* Advances x from t by dt in place. `work` holds 5 * n doubles. On failure x is unchanged. */
int rk4_step(rk4_rhs rhs, void *context, size_t n, double t, double dt, double *x, double *work);

#if defined(__GNUC__) && !defined(_WIN32)
#pragma GCC visibility pop
#endif

#endif
