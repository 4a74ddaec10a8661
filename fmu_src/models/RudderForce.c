/* RudderForce: a rudder behind a ship, moved by its steering gear; its normal force by Fujii's
 * aspect-ratio formula in the local inflow, acting on the ship's surge, sway and yaw. */
#include <math.h>

#include "RudderForce_variables.h"
#include "control_law.h"
#include "rudder.h"

struct model_derived { /* RudderForce_derived */
    char unused; /* every parameter is used as given */
};

int initialize(const RudderForce_parameters *p, RudderForce_derived *d, fmu_diagnostics *diagnostics)
{
    (void)p; /* the declared bounds say all there is to check */
    (void)d;
    (void)diagnostics;
    return 0;
}

int derivatives(const RudderForce_parameters *p, const RudderForce_derived *d, const RudderForce_inputs *in,
                const double *x, double *x_dot, fmu_diagnostics *diagnostics)
{
    (void)d;
    (void)diagnostics;
    x_dot[STATE_delta] = rudder_servo_rate(in->delta_c, x[STATE_delta], p->T_delta, p->delta_max, p->delta_rate_max);
    return 0;
}

void outputs(const RudderForce_parameters *p, const RudderForce_derived *d, const RudderForce_inputs *in,
             const double *x, RudderForce_outputs *out)
{
    const double delta = x[STATE_delta];
    const double u_R = in->u, v_R = in->v + p->x_R * in->r; /* the ship's velocity at the rudder */
    const double beta_R = atan2(v_R, u_R);                  /* the drift angle there */
    const double dynamic_pressure_area = 0.5 * p->rho * p->A_R * (u_R * u_R + v_R * v_R);
    const double F_N = dynamic_pressure_area * rudder_normal_force_coefficient(p->Lambda, delta + beta_R);
    /* amidships the rudder is a fin, F_N(beta_R) in sway alone: the damping of a hull identified with its
     * rudder on holds that already, and only the part due to the rudder angle is added to it */
    const double F_N_amidships =
        p->rudder_in_hull_damping ? dynamic_pressure_area * rudder_normal_force_coefficient(p->Lambda, beta_R) : 0.0;
    (void)d;
    out->alpha_R = ssa(delta + beta_R); /* near +-pi when the water comes from astern */
    /* the blade's normal, turned by delta from the port side: (-sin(delta), -cos(delta)) */
    out->tauRudder_u = -F_N * sin(delta);
    out->tauRudder_v = -F_N * cos(delta) + F_N_amidships;
    out->tauRudder_r = p->x_R * out->tauRudder_v;
}

/* What the layer calls (fmu_model.h). */
const fmu_model_hooks model_hooks = {
    .derived_size = sizeof(RudderForce_derived),
    .initialize = initialize,
    .derivatives = derivatives,
    .outputs = outputs,
};
