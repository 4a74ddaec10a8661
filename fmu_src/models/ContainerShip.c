/* ContainerShip: the high-speed container ship of Son and Nomoto (1982), surge and coupled
 * sway-roll-yaw in the prime system, with the propeller on its shaft and the rudder in the
 * propeller race (the model as Fossen's Marine Systems Simulator carries it). Velocity states
 * through the water; a uniform current is added in the kinematics. */
#include <math.h>

#include "ContainerShip_variables.h"
#include "full_scale_ship.h"
#include "linalg.h"
#include "rudder.h"

struct model_derived { /* ContainerShip_derived */
    double m11;          /* m' + mx' */
    double M_inv[9];     /* of the sway-roll-yaw inertia, for [v', p', r'], from its Cholesky factor */
};

static const double PI = 3.14159265358979323846;

int initialize(const ContainerShip_parameters *p, ContainerShip_derived *d, fmu_diagnostics *diagnostics)
{
    const double m22 = p->m + p->my, m24 = -p->my * p->ly, m26 = p->my * p->alphay;
    const double M[9] = {m22, m24, m26, m24, p->Ix + p->Jx, 0.0, m26, 0.0, p->Iz + p->Jz};
    double L[9];
    d->m11 = p->m + p->mx;
    if (cholesky_factor(3, M, L) != 0) {
        fmu_fail(diagnostics,
                 "the sway-roll-yaw inertia [[m + my, -my ly, my alphay], [-my ly, Ix + Jx, 0], [my alphay, 0, Iz + Jz]] "
                 "is not positive definite (m = %g, my = %g, ly = %g, alphay = %g, Ix = %g, Jx = %g, Iz = %g, Jz = %g)",
                 p->m, p->my, p->ly, p->alphay, p->Ix, p->Jx, p->Iz, p->Jz);
        return 1;
    }
    cholesky_inverse(3, L, d->M_inv);
    return 0;
}

/* The hull's expansion, the same terms in Y', K' and N' with each force's coefficients. */
typedef struct {
    double v, r, p, phi, vvv, rrr, vvr, vrr, vvphi, vphiphi, rrphi, rphiphi;
} hull_coefficients;

static double hull_expansion(const hull_coefficients *c, double v, double r, double p, double phi)
{
    return c->v * v + c->r * r + c->p * p + c->phi * phi + c->vvv * v * v * v + c->rrr * r * r * r +
           c->vvr * v * v * r + c->vrr * v * r * r + c->vvphi * v * v * phi + c->vphiphi * v * phi * phi +
           c->rrphi * r * r * phi + c->rphiphi * r * phi * phi;
}

int derivatives(const ContainerShip_parameters *p, const ContainerShip_derived *d,
                const ContainerShip_inputs *in, const double *x, double *x_dot, fmu_diagnostics *diagnostics)
{
    const double u = x[STATE_u], v = x[STATE_v], phi = x[STATE_phi], delta = x[STATE_delta], n = x[STATE_n];
    const double U = hypot(u, v), L = p->L;
    const hull_coefficients Yc = {p->Yv, p->Yr, p->Yp, p->Yphi, p->Yvvv, p->Yrrr, p->Yvvr, p->Yvrr, p->Yvvphi,
                                  p->Yvphiphi, p->Yrrphi, p->Yrphiphi};
    const hull_coefficients Kc = {p->Kv, p->Kr, p->Kp, p->Kphi, p->Kvvv, p->Krrr, p->Kvvr, p->Kvrr, p->Kvvphi,
                                  p->Kvphiphi, p->Krrphi, p->Krphiphi};
    const hull_coefficients Nc = {p->Nv, p->Nr, p->Np, p->Nphi, p->Nvvv, p->Nrrr, p->Nvvr, p->Nvrr, p->Nvvphi,
                                  p->Nvphiphi, p->Nrrphi, p->Nrphiphi};
    const planar_heading h = planar_heading_of(x[STATE_psi]);
    const double nu_w[3] = {u, v * cos(phi), x[STATE_r] * cos(phi)};
    double up, vp, pp, rp, uP, nD, uPU, KT_nD2, uR, vR, FN, thrust, W, X, YKN[3], accel[3], T_m;
    prime_scale scale;

    if (!(u > 0.0) || !(n >= 0.0)) {
        fmu_fail(diagnostics, "the model holds going ahead on a shaft turning ahead or at rest, u > 0 and n >= 0, but "
                 "u = %g m/s and n = %g rad/s: its K_T(J) is the propeller's characteristic ahead", u, n);
        return 1;
    }
    if (prime_scale_of(p->rho, L, U, p->U_min, u, v, &scale, diagnostics)) return 1;
    up = u / U;
    vp = v / U;
    pp = x[STATE_p] * L / U;
    rp = x[STATE_r] * L / U;

    /* propeller: inflow u_P, and K_T(J) (n D)^2 with J = u_P U / (n D), K_T = KT0 + KTJ J, multiplied out so
     * that the thrust and the race hold at n = 0 (a stopped engine) as they do for n > 0 */
    uP = up * ((1.0 - p->wp) + p->tau * ((vp + p->xp * rp) * (vp + p->xp * rp) + p->cpv * vp + p->cpr * rp));
    nD = n / (2.0 * PI) * p->D_P;
    uPU = uP * U;
    KT_nD2 = p->KT0 * nD * nD + p->KTJ * uPU * nD;
    thrust = 2.0 * p->D_P * p->D_P * KT_nD2 / (U * U * L * L); /* 2 D^4 K_T n |n| / (U^2 L^2) */
    /* rudder in the race, u_R = epsilon u_P sqrt(1 + 8 kappa K_T / (pi J^2)): inflow, angle of attack, normal
     * force (Fujii's slope) */
    uR = uP * p->epsilon * sqrt(1.0 + 8.0 * p->kappa * KT_nD2 / (PI * uPU * uPU));
    vR = p->gamma * vp + p->cRr * rp + p->cRrrr * rp * rp * rp + p->cRrrv * rp * rp * vp;
    FN = -(p->AR / (L * L)) * (uR * uR + vR * vR) * rudder_normal_force_coefficient(p->Lambda, delta + atan(vR / uR));
    W = p->rho * p->g * p->nabla / scale.force;

    X = p->Xuu * up * up + (1.0 - p->t_P) * thrust + p->Xvr * vp * rp + p->Xvv * vp * vp + p->Xrr * rp * rp +
        p->Xphiphi * phi * phi + p->cRX * FN * sin(delta) + (p->m + p->my) * vp * rp + in->tauE_u / scale.force;
    YKN[0] = hull_expansion(&Yc, vp, rp, pp, phi) + (1.0 + p->aH) * FN * cos(delta) - (p->m + p->mx) * up * rp +
             in->tauE_v / scale.force;
    YKN[1] = hull_expansion(&Kc, vp, rp, pp, phi) - (1.0 + p->aH) * p->zR * FN * cos(delta) +
             p->mx * p->lx * up * rp - W * (p->GM / L) * phi + in->tauE_p / scale.moment;
    YKN[2] = hull_expansion(&Nc, vp, rp, pp, phi) + (p->xR + p->aH * p->xH) * FN * cos(delta) +
             in->tauE_r / scale.moment;
    mat_vec(3, d->M_inv, YKN, accel);

    kinematics_in_current(&h, nu_w, in->current_x, in->current_y, x_dot);
    x_dot[STATE_phi] = x[STATE_p];
    x_dot[STATE_u] = X / d->m11 * U * U / L;
    x_dot[STATE_v] = accel[0] * U * U / L;
    x_dot[STATE_p] = accel[1] * U * U / (L * L);
    x_dot[STATE_r] = accel[2] * U * U / (L * L);
    x_dot[STATE_delta] = rudder_servo_rate(in->delta_c, delta, p->T_delta, p->delta_max, p->delta_rate_max);
    T_m = p->shaft_revolutions / (fmax(n, p->n_low) / (2.0 * PI));
    x_dot[STATE_n] = (fmin(in->n_c, p->n_max) - n) / T_m;
    return 0;
}

void outputs(const ContainerShip_parameters *p, const ContainerShip_derived *d, const ContainerShip_inputs *in,
             const double *x, ContainerShip_outputs *out)
{
    const planar_heading h = planar_heading_of(x[STATE_psi]);
    const double nu_w[3] = {x[STATE_u], x[STATE_v] * cos(x[STATE_phi]), x[STATE_r] * cos(x[STATE_phi])};
    (void)p;
    (void)d;
    out->U = hypot(x[STATE_u], x[STATE_v]);
    speed_and_course_in_current(&h, nu_w, in->current_x, in->current_y, &out->sog, &out->cog);
}

/* What the layer calls (fmu_model.h). */
const fmu_model_hooks model_hooks = {
    .derived_size = sizeof(ContainerShip_derived),
    .initialize = initialize,
    .derivatives = derivatives,
    .outputs = outputs,
};
