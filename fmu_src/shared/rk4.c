#include "rk4.h"

int rk4_step(rk4_rhs rhs, void *context, size_t n, double t, double dt, double *x, double *work)
{
    double *k1 = work, *k2 = work + n, *k3 = work + 2 * n, *k4 = work + 3 * n, *xs = work + 4 * n;
    size_t i;
    int status;

    if ((status = rhs(context, t, x, k1)) != 0) return status;
    for (i = 0; i < n; i++) xs[i] = x[i] + 0.5 * dt * k1[i];
    if ((status = rhs(context, t + 0.5 * dt, xs, k2)) != 0) return status;
    for (i = 0; i < n; i++) xs[i] = x[i] + 0.5 * dt * k2[i];
    if ((status = rhs(context, t + 0.5 * dt, xs, k3)) != 0) return status;
    for (i = 0; i < n; i++) xs[i] = x[i] + dt * k3[i];
    if ((status = rhs(context, t + dt, xs, k4)) != 0) return status;
    for (i = 0; i < n; i++) x[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    return 0;
}
