/* MarinerShip: the Mariner-class cargo ship of Chislett and Strom-Tejsen (1965), the nonlinear
 * manoeuvring model in the prime system as Fossen's Handbook (2011, 2021) reproduces it, with the
 * steering gear. Velocity states through the water; a uniform current is added in the kinematics. */
#include <math.h>

#include "MarinerShip_variables.h"
#include "full_scale_ship.h"
#include "rudder.h"

struct model_derived { /* MarinerShip_derived */
    double m11;           /* m' - Xudot' */
    double M_sway_yaw[4]; /* [[m' - Yvdot', m' xG' - Yrdot'], [m' xG' - Nvdot', Iz' - Nrdot']], row-major */
    double determinant;   /* of M_sway_yaw */
};

int initialize(const MarinerShip_parameters *p, MarinerShip_derived *d, fmu_diagnostics *diagnostics)
{
    double *M = d->M_sway_yaw;
    d->m11 = p->m - p->Xudot;
    M[0] = p->m - p->Yvdot;
    M[1] = p->m * p->xG - p->Yrdot;
    M[2] = p->m * p->xG - p->Nvdot;
    M[3] = p->Iz - p->Nrdot;
    d->determinant = M[0] * M[3] - M[1] * M[2];
    /* the diagonal is positive by the declared bounds; a sway-yaw coupling that large would make the
     * ship accelerate against the force */
    if (!(d->determinant > 0.0)) {
        fmu_fail(diagnostics,
                 "the sway-yaw inertia [[m - Yvdot, m xG - Yrdot], [m xG - Nvdot, Iz - Nrdot]] has the determinant %g, "
                 "which must be > 0 (m = %g, Iz = %g, xG = %g, Yvdot = %g, Yrdot = %g, Nvdot = %g, Nrdot = %g)",
                 d->determinant, p->m, p->Iz, p->xG, p->Yvdot, p->Yrdot, p->Nvdot, p->Nrdot);
        return 1;
    }
    if (!(p->U_min < p->U0)) {
        fmu_fail(diagnostics, "the lowest speed U_min = %g m/s must be below U0 = %g m/s, about which the model was "
                 "fitted", p->U_min, p->U0);
        return 1;
    }
    return 0;
}

/* The third-order Taylor expansions of the table in the prime variables u', v', r' and the
 * coefficients' rudder angle d. */
static void prime_forces(const MarinerShip_parameters *p, double u, double v, double r, double d, double *X,
                         double *Y, double *N)
{
    *X = p->Xu * u + p->Xuu * u * u + p->Xuuu * u * u * u + p->Xvv * v * v + p->Xrr * r * r + p->Xrv * r * v +
         p->Xdd * d * d + p->Xudd * u * d * d + p->Xvd * v * d + p->Xuvd * u * v * d;
    *Y = p->Yv * v + p->Yr * r + p->Yvvv * v * v * v + p->Yvvr * v * v * r + p->Yvu * v * u + p->Yru * r * u +
         p->Yd * d + p->Yddd * d * d * d + p->Yud * u * d + p->Yuud * u * u * d + p->Yvdd * v * d * d +
         p->Yvvd * v * v * d + p->Y0 + p->Y0u * u + p->Y0uu * u * u;
    *N = p->Nv * v + p->Nr * r + p->Nvvv * v * v * v + p->Nvvr * v * v * r + p->Nvu * v * u + p->Nru * r * u +
         p->Nd * d + p->Nddd * d * d * d + p->Nud * u * d + p->Nuud * u * u * d + p->Nvdd * v * d * d +
         p->Nvvd * v * v * d + p->N0 + p->N0u * u + p->N0uu * u * u;
}

int derivatives(const MarinerShip_parameters *p, const MarinerShip_derived *d, const MarinerShip_inputs *in,
                const double *x, double *x_dot, fmu_diagnostics *diagnostics)
{
    const double u = x[STATE_u], v = x[STATE_v], r = x[STATE_r];
    const double U = hypot(p->U0 + u, v);
    const double *M = d->M_sway_yaw;
    const planar_heading h = planar_heading_of(x[STATE_psi]);
    const double nu_w[3] = {p->U0 + u, v, r};
    prime_scale scale;
    double X, Y, N, surge, sway, yaw;

    if (!(p->U0 + u > 0.0)) {
        fmu_fail(diagnostics, "the model holds going ahead, U0 + u > 0, but U0 + u = %g m/s (u = %g m/s, v = %g m/s, "
                 "U = %g m/s): its coefficients were fitted about U0 = %g m/s ahead", p->U0 + u, u, v, U, p->U0);
        return 1;
    }
    if (prime_scale_of(p->rho, p->L, U, p->U_min, u, v, &scale, diagnostics)) return 1;
    /* d = -delta: the table's rudder sign is the opposite of the FMU's */
    prime_forces(p, u / U, v / U, r * p->L / U, -x[STATE_delta], &X, &Y, &N);
    X += in->tauE_u / scale.force;
    Y += in->tauE_v / scale.force;
    N += in->tauE_r / scale.moment;

    surge = X / d->m11;
    sway = (M[3] * Y - M[1] * N) / d->determinant; /* the 2 x 2 inverse, by its adjugate */
    yaw = (M[0] * N - M[2] * Y) / d->determinant;
    kinematics_in_current(&h, nu_w, in->current_x, in->current_y, x_dot);
    x_dot[STATE_u] = surge * U * U / p->L;
    x_dot[STATE_v] = sway * U * U / p->L;
    x_dot[STATE_r] = yaw * U * U / (p->L * p->L);
    x_dot[STATE_delta] = rudder_servo_rate(in->delta_c, x[STATE_delta], p->T_delta, p->delta_max, p->delta_rate_max);
    return 0;
}

void outputs(const MarinerShip_parameters *p, const MarinerShip_derived *d, const MarinerShip_inputs *in,
             const double *x, MarinerShip_outputs *out)
{
    const planar_heading h = planar_heading_of(x[STATE_psi]);
    const double nu_w[3] = {p->U0 + x[STATE_u], x[STATE_v], x[STATE_r]};
    (void)d;
    out->U = hypot(nu_w[0], nu_w[1]);
    speed_and_course_in_current(&h, nu_w, in->current_x, in->current_y, &out->sog, &out->cog);
}

/* What the layer calls (fmu_model.h). */
const fmu_model_hooks model_hooks = {
    .derived_size = sizeof(MarinerShip_derived),
    .initialize = initialize,
    .derivatives = derivatives,
    .outputs = outputs,
};
