/* Classical 4th-order Runge-Kutta on a state vector, allocation-free. */
#ifndef RK4_H
#define RK4_H

#include <stddef.h>

#if defined(__GNUC__) && !defined(_WIN32)
#pragma GCC visibility push(hidden)
#endif

/* Returns 0 on success; a non-zero return of `rhs` aborts the step with that value. */
typedef int (*rk4_rhs)(void *context, const double *x, double *x_dot);

/* Advances x by dt in place. `work` holds 5 * n doubles. On failure x is unchanged. */
int rk4_step(rk4_rhs rhs, void *context, size_t n, double dt, double *x, double *work);

#if defined(__GNUC__) && !defined(_WIN32)
#pragma GCC visibility pop
#endif

#endif
