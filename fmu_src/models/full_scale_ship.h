/* What the full-scale ship models share: the prime system their hydrodynamic coefficients are given
 * in, and their motion over ground. Their velocity states are velocities through the water (the
 * hydrodynamic forces depend on nothing else); a uniform current carries the ship over ground. */
#ifndef FULL_SCALE_SHIP_H
#define FULL_SCALE_SHIP_H

#if defined(__GNUC__) && !defined(_WIN32)
#pragma GCC visibility push(hidden)
#endif

#include "fmu_model.h"
#include "planar_vessel.h"

/* Prime system I of SNAME (1950), with the speed through the water U: a force divided by
 * 1/2 rho L^2 U^2 and a moment divided by 1/2 rho L^3 U^2 are their prime (non-dimensional) values. */
typedef struct {
    double force, moment;
} prime_scale;

/* The scale at U, or 1 after saying why the model has none there: U below the model's lowest speed
 * U_min (its coefficients are a fit about the service speed), or a U whose square underflows to 0 (or
 * overflows), which leaves the prime system undefined even where U itself is positive. u and v are
 * the velocity states U was computed from, named in the message. Returns 0 on success. */
int prime_scale_of(double rho, double L, double U, double U_min, double u, double v, prime_scale *scale,
                   fmu_diagnostics *diagnostics);

/* eta_dot = J(psi) nu_w + [current_x, current_y, 0]: nu_w = [u, v_h, psi_dot] is the ship's velocity
 * through the water in the horizontal plane (v_h = v cos(phi) for a heeled ship). */
void kinematics_in_current(const planar_heading *h, const double nu_w[3], double current_x, double current_y,
                           double eta_dot[3]);

/* Speed and course over ground of that motion; course is psi when the ship is at rest over ground. */
void speed_and_course_in_current(const planar_heading *h, const double nu_w[3], double current_x, double current_y,
                                 double *sog, double *cog);

#if defined(__GNUC__) && !defined(_WIN32)
#pragma GCC visibility pop
#endif

#endif
