#include <math.h>
#include <string.h>

#include "dopri5.h"

/* Dormand and Prince (1980), the coefficients of the 5(4) pair with local extrapolation. */
static const double C2 = 1.0 / 5.0; /* the stages' times, t + C h */
static const double C3 = 3.0 / 10.0;
static const double C4 = 4.0 / 5.0;
static const double C5 = 8.0 / 9.0;
static const double A21 = 1.0 / 5.0;
static const double A31 = 3.0 / 40.0;
static const double A32 = 9.0 / 40.0;
static const double A41 = 44.0 / 45.0;
static const double A42 = -56.0 / 15.0;
static const double A43 = 32.0 / 9.0;
static const double A51 = 19372.0 / 6561.0;
static const double A52 = -25360.0 / 2187.0;
static const double A53 = 64448.0 / 6561.0;
static const double A54 = -212.0 / 729.0;
static const double A61 = 9017.0 / 3168.0;
static const double A62 = -355.0 / 33.0;
static const double A63 = 46732.0 / 5247.0;
static const double A64 = 49.0 / 176.0;
static const double A65 = -5103.0 / 18656.0;
static const double B1 = 35.0 / 384.0;
static const double B3 = 500.0 / 1113.0;
static const double B4 = 125.0 / 192.0;
static const double B5 = -2187.0 / 6784.0;
static const double B6 = 11.0 / 84.0;
static const double E1 = 71.0 / 57600.0;
static const double E3 = -71.0 / 16695.0;
static const double E4 = 71.0 / 1920.0;
static const double E5 = -17253.0 / 339200.0;
static const double E6 = 22.0 / 525.0;
static const double E7 = -1.0 / 40.0;

int dopri5_integrate(rk4_rhs rhs, ode_post_step post, void *context, size_t n, double t0, double t1, double *x,
                     double *h, double h_max, double rtol, double atol, long max_steps, double *work)
{
    double *k1 = work, *k2 = work + n, *k3 = work + 2 * n, *k4 = work + 3 * n, *k5 = work + 4 * n;
    double *k6 = work + 5 * n, *k7 = work + 6 * n, *xs = work + 7 * n, *x_new = work + 8 * n;
    double t = t0, step = *h > 0.0 ? *h : t1 - t0;
    long steps = 0;
    size_t i;
    int status;

    if (step > h_max) step = h_max;
    while (t < t1) {
        double err = 0.0, factor, tried, t_end;
        int last = 0;
        if (++steps > max_steps) return DOPRI5_TOO_MANY_STEPS;
        tried = step;
        if (t + step >= t1 - 1e-13 * (fabs(t1) + 1.0)) {
            step = t1 - t; /* the last step lands on t1 exactly */
            last = 1;
        }
        t_end = last ? t1 : t + step;
        if ((status = rhs(context, t, x, k1)) != 0) return status;
        for (i = 0; i < n; i++) xs[i] = x[i] + step * A21 * k1[i];
        if ((status = rhs(context, t + C2 * step, xs, k2)) != 0) return status;
        for (i = 0; i < n; i++) xs[i] = x[i] + step * (A31 * k1[i] + A32 * k2[i]);
        if ((status = rhs(context, t + C3 * step, xs, k3)) != 0) return status;
        for (i = 0; i < n; i++) xs[i] = x[i] + step * (A41 * k1[i] + A42 * k2[i] + A43 * k3[i]);
        if ((status = rhs(context, t + C4 * step, xs, k4)) != 0) return status;
        for (i = 0; i < n; i++) xs[i] = x[i] + step * (A51 * k1[i] + A52 * k2[i] + A53 * k3[i] + A54 * k4[i]);
        if ((status = rhs(context, t + C5 * step, xs, k5)) != 0) return status;
        for (i = 0; i < n; i++)
            xs[i] = x[i] + step * (A61 * k1[i] + A62 * k2[i] + A63 * k3[i] + A64 * k4[i] + A65 * k5[i]);
        if ((status = rhs(context, t_end, xs, k6)) != 0) return status;
        for (i = 0; i < n; i++)
            x_new[i] = x[i] + step * (B1 * k1[i] + B3 * k3[i] + B4 * k4[i] + B5 * k5[i] + B6 * k6[i]);
        if ((status = rhs(context, t_end, x_new, k7)) != 0) return status;
        for (i = 0; i < n; i++) {
            const double e = step * (E1 * k1[i] + E3 * k3[i] + E4 * k4[i] + E5 * k5[i] + E6 * k6[i] + E7 * k7[i]);
            const double scale = atol + rtol * fmax(fabs(x[i]), fabs(x_new[i]));
            err += (e / scale) * (e / scale);
        }
        err = sqrt(err / (double)n);
        /* the usual controller: safety 0.9, growth between 0.2 and 5 per step */
        factor = isfinite(err) ? (err > 0.0 ? 0.9 * pow(err, -0.2) : 5.0) : 0.2;
        factor = factor < 0.2 ? 0.2 : factor > 5.0 ? 5.0 : factor;
        if (err <= 1.0) {
            memcpy(x, x_new, n * sizeof(double));
            if (post) post(context, t_end, x);
            t = t_end;
            /* a step cut short to land on t1 says little about the step that would have fitted */
            step = last ? fmax(tried, step * factor) : step * factor;
        } else {
            step *= factor;
            if (step < 1e-14 * (fabs(t) + 1.0)) return DOPRI5_STEP_TOO_SMALL;
        }
        if (step > h_max) step = h_max;
    }
    *h = step;
    return 0;
}
