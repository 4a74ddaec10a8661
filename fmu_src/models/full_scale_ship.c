#include <math.h>

#include "full_scale_ship.h"

int prime_scale_of(double rho, double L, double U, double U_min, double u, double v, prime_scale *scale,
                   fmu_diagnostics *diagnostics)
{
    if (!(U >= U_min)) {
        fmu_fail(diagnostics, "the speed through the water U = %g m/s (u = %g m/s, v = %g m/s) is below U_min = %g m/s: "
                 "the coefficients are a fit about the ship's service speed, and the prime expansions are not "
                 "evaluated this far below it (lower U_min to go on regardless)", U, u, v, U_min);
        return 1;
    }
    scale->force = 0.5 * rho * L * L * U * U;
    scale->moment = scale->force * L;
    if (scale->force > 0.0 && isfinite(scale->moment)) return 0;
    fmu_fail(diagnostics, "the speed through the water U = %g m/s (u = %g m/s, v = %g m/s) gives the prime system's "
             "scale 1/2 rho L^2 U^2 = %g N and 1/2 rho L^3 U^2 = %g N m, which must be positive and finite: the "
             "hydrodynamic forces are given per this scale", U, u, v, scale->force, scale->moment);
    return 1;
}

void kinematics_in_current(const planar_heading *h, const double nu_w[3], double current_x, double current_y,
                           double eta_dot[3])
{
    planar_kinematics(h, nu_w, eta_dot);
    eta_dot[0] += current_x;
    eta_dot[1] += current_y;
}

/* The current in the ship's horizontal axes added to the velocity through the water is the velocity
 * over ground in the same axes. */
void speed_and_course_in_current(const planar_heading *h, const double nu_w[3], double current_x, double current_y,
                                 double *sog, double *cog)
{
    double nu_c[3], nu_c_dot[3], nu_g[3];
    int i;
    planar_current(h, nu_w[2], current_x, current_y, nu_c, nu_c_dot);
    for (i = 0; i < 3; i++) nu_g[i] = nu_w[i] + nu_c[i];
    planar_speed_and_course(h->psi, nu_g, sog, cog);
}
