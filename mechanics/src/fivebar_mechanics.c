/* Five-bar mechanics: see fivebar_mechanics.h for conventions. */
#include "fivebar_mechanics.h"

#include <math.h>
#include <stdio.h>

#include "fivebar_params_default.h"

fb_params fb_params_default(void)
{
    fb_params p = {
        .d = FB_DEFAULT_D, .l1 = FB_DEFAULT_L1, .l2 = FB_DEFAULT_L2,
        .I1 = FB_DEFAULT_I1, .m1 = FB_DEFAULT_M1, .s1 = FB_DEFAULT_S1,
        .m2 = FB_DEFAULT_M2, .s2 = FB_DEFAULT_S2, .I2 = FB_DEFAULT_I2,
        .mp = FB_DEFAULT_MP,
        .fv = FB_DEFAULT_FV, .fc = FB_DEFAULT_FC, .v_smooth = FB_DEFAULT_V_SMOOTH,
        .tau_max = FB_DEFAULT_TAU_MAX,
        .g = FB_DEFAULT_G, .tilt = FB_DEFAULT_TILT,
        .working_mode = {FB_DEFAULT_WORKING_MODE_1, FB_DEFAULT_WORKING_MODE_2},
    };
    return p;
}

int fb_params_check(const fb_params *par, char *msg, size_t n)
{
    /* name, value, must be > 0 (1) or >= 0 (0) */
    struct { const char *name; double v; int strict; } c[] = {
        {"d", par->d, 1}, {"l1", par->l1, 1}, {"l2", par->l2, 1},
        {"I1", par->I1, 1}, {"m1", par->m1, 0}, {"s1", par->s1, 0},
        {"m2", par->m2, 0}, {"s2", par->s2, 0}, {"I2", par->I2, 0},
        {"mp", par->mp, 0}, {"fv", par->fv, 0}, {"fc", par->fc, 0},
        {"v_smooth", par->v_smooth, 1}, {"tau_max", par->tau_max, 1},
        {"g", par->g, 0},
    };
    for (size_t i = 0; i < sizeof c / sizeof c[0]; i++) {
        if (!isfinite(c[i].v) || (c[i].strict ? c[i].v <= 0.0 : c[i].v < 0.0)) {
            snprintf(msg, n, "%s = %g: must be a finite number %s 0", c[i].name, c[i].v,
                     c[i].strict ? ">" : ">=");
            return -1;
        }
    }
    if (!isfinite(par->tilt)) {
        snprintf(msg, n, "tilt = %g: must be finite", par->tilt);
        return -1;
    }
    if (par->s2 > par->l2) {
        snprintf(msg, n, "s2 = %g: exceeds l2 = %g", par->s2, par->l2);
        return -1;
    }
    for (int i = 0; i < 2; i++) {
        if (par->working_mode[i] != 1 && par->working_mode[i] != -1) {
            snprintf(msg, n, "working_mode[%d] = %d: must be +1 or -1", i + 1,
                     par->working_mode[i]);
            return -1;
        }
    }
    return 0;
}

const char *fb_status_text(fb_status s)
{
    switch (s) {
    case FB_OK: return "ok";
    case FB_ERR_NONFINITE: return "non-finite input";
    case FB_ERR_UNREACHABLE: return "pose does not exist (legs cannot close)";
    case FB_ERR_DEGENERATE: return "degenerate configuration B1 = B2";
    case FB_ERR_BAD_MODE: return "mode must be +1 or -1";
    case FB_ERR_SINGULAR: return "Type 2 singular: matrix cannot be inverted";
    }
    return "unknown status";
}

void fb_base(const fb_params *par, int i, double A[2])
{
    A[0] = (i == 0 ? -0.5 : 0.5) * par->d;
    A[1] = 0.0;
}

void fb_elbows(const fb_params *par, const double q[2], double B1[2], double B2[2])
{
    B1[0] = -0.5 * par->d + par->l1 * cos(q[0]);
    B1[1] = par->l1 * sin(q[0]);
    B2[0] = 0.5 * par->d + par->l1 * cos(q[1]);
    B2[1] = par->l1 * sin(q[1]);
}

fb_status fb_dgm_both(const fb_params *par, const double q[2], fb_dgm_pair *d)
{
    const double *B1 = d->B1, *B2 = d->B2;
    fb_elbows(par, q, d->B1, d->B2);
    double ex = B2[0] - B1[0], ey = B2[1] - B1[1];
    double s = d->s = hypot(ex, ey); /* set on every path (NaN for a non-finite q) */
    if (!isfinite(q[0]) || !isfinite(q[1])) return FB_ERR_NONFINITE;
    if (s < 1e-12 * par->l1) return FB_ERR_DEGENERATE;
    double hh = par->l2 * par->l2 - 0.25 * s * s;
    if (hh < 0.0) {
        /* At a Type 2 crossing the elbows are exactly 2 l2 apart: measured (quantized,
         * rounded) angles put them a hair further. Within FB_DGM_STRETCH_TOL the pose is
         * the stretched singular one (h = 0); beyond, the legs cannot close. */
        if (s > 2.0 * par->l2 * (1.0 + FB_DGM_STRETCH_TOL)) return FB_ERR_UNREACHABLE;
        hh = 0.0;
    }
    double h = sqrt(hh);
    /* C = (B1 + B2)/2 + a h ez x (B2 - B1)/s */
    for (int k = 0; k < 2; k++) {
        const int a = k == 0 ? 1 : -1;
        d->C[k][0] = 0.5 * (B1[0] + B2[0]) - a * h * ey / s;
        d->C[k][1] = 0.5 * (B1[1] + B2[1]) + a * h * ex / s;
    }
    return FB_OK;
}

void fb_dgm_angles(const fb_dgm_pair *d, int a, double phi[2])
{
    const double *C = d->C[a > 0 ? 0 : 1];
    phi[0] = atan2(C[1] - d->B1[1], C[0] - d->B1[0]);
    phi[1] = atan2(C[1] - d->B2[1], C[0] - d->B2[0]);
}

fb_status fb_dgm(const fb_params *par, const double q[2], int a, double C[2], double phi[2])
{
    if (!isfinite(q[0]) || !isfinite(q[1])) return FB_ERR_NONFINITE;
    if (a != 1 && a != -1) return FB_ERR_BAD_MODE;
    fb_dgm_pair d;
    fb_status st = fb_dgm_both(par, q, &d);
    if (st != FB_OK) return st;
    C[0] = d.C[a > 0 ? 0 : 1][0];
    C[1] = d.C[a > 0 ? 0 : 1][1];
    fb_dgm_angles(&d, a, phi);
    return FB_OK;
}

fb_status fb_igm(const fb_params *par, const double C[2], const int w[2], double q[2],
                 double phi[2])
{
    if (!isfinite(C[0]) || !isfinite(C[1])) return FB_ERR_NONFINITE;
    for (int i = 0; i < 2; i++) {
        if (w[i] != 1 && w[i] != -1) return FB_ERR_BAD_MODE;
        double A[2];
        fb_base(par, i, A);
        double dx = C[0] - A[0], dy = C[1] - A[1];
        double rho = hypot(dx, dy);
        if (rho < 1e-12 * par->l1) return FB_ERR_UNREACHABLE;
        double c = (par->l1 * par->l1 + rho * rho - par->l2 * par->l2) / (2.0 * par->l1 * rho);
        if (c > 1.0 || c < -1.0) return FB_ERR_UNREACHABLE;
        q[i] = atan2(dy, dx) + w[i] * acos(c);
        double Bx = A[0] + par->l1 * cos(q[i]), By = A[1] + par->l1 * sin(q[i]);
        phi[i] = atan2(C[1] - By, C[0] - Bx);
    }
    return FB_OK;
}

double fb_kappa(const double phi[2]) { return sin(phi[1] - phi[0]); }

void fb_type1_measure(const double p[4], double s[2])
{
    s[0] = sin(p[2] - p[0]);
    s[1] = sin(p[3] - p[1]);
}

void fb_end_effector(const fb_params *par, const double p[4], double C[2])
{
    C[0] = -0.5 * par->d + par->l1 * cos(p[0]) + par->l2 * cos(p[2]);
    C[1] = par->l1 * sin(p[0]) + par->l2 * sin(p[2]);
}

void fb_constraint(const fb_params *par, const double p[4], double Phi[2])
{
    Phi[0] = -par->d + par->l1 * (cos(p[0]) - cos(p[1])) + par->l2 * (cos(p[2]) - cos(p[3]));
    Phi[1] = par->l1 * (sin(p[0]) - sin(p[1])) + par->l2 * (sin(p[2]) - sin(p[3]));
}

void fb_constraint_jacobian(const fb_params *par, const double p[4], double J[2][4])
{
    const double l1 = par->l1, l2 = par->l2;
    J[0][0] = -l1 * sin(p[0]); J[0][1] = l1 * sin(p[1]);
    J[0][2] = -l2 * sin(p[2]); J[0][3] = l2 * sin(p[3]);
    J[1][0] = l1 * cos(p[0]);  J[1][1] = -l1 * cos(p[1]);
    J[1][2] = l2 * cos(p[2]);  J[1][3] = -l2 * cos(p[3]);
}

/* gamma from the Jacobian's entries (+-l cos, +-l sin: a negation is exact, so these are the
 * bits of -l1 cos(q1) w0 + l1 cos(q2) w1 - l2 cos(phi1) w2 + l2 cos(phi2) w3 and its sine twin) */
static void gamma_of_jacobian(const double J[2][4], const double pd[4], double gamma[2])
{
    const double w0 = pd[0] * pd[0], w1 = pd[1] * pd[1], w2 = pd[2] * pd[2], w3 = pd[3] * pd[3];
    gamma[0] = (-J[1][0]) * w0 + (-J[1][1]) * w1 - J[1][2] * w2 + (-J[1][3]) * w3;
    gamma[1] = J[0][0] * w0 + J[0][1] * w1 - (-J[0][2]) * w2 + J[0][3] * w3;
}

void fb_constraint_gamma(const fb_params *par, const double p[4], const double pd[4],
                         double gamma[2])
{
    double J[2][4];
    fb_constraint_jacobian(par, p, J);
    gamma_of_jacobian(J, pd, gamma);
}

/* Per-leg inertia coefficients: a (qi qi), b (phi_i phi_i), k (coupling, times cos(qi - phi_i)). */
static void leg_inertia(const fb_params *par, double *a, double *b, double *k)
{
    const double mh = 0.5 * par->mp;
    *a = par->I1 + (par->m2 + mh) * par->l1 * par->l1;
    *b = par->I2 + par->m2 * par->s2 * par->s2 + mh * par->l2 * par->l2;
    *k = (par->m2 * par->s2 + mh * par->l2) * par->l1;
}

void fb_mass_matrix(const fb_params *par, const double p[4], double M[4][4])
{
    double a, b, k;
    leg_inertia(par, &a, &b, &k);
    for (int r = 0; r < 4; r++)
        for (int c = 0; c < 4; c++) M[r][c] = 0.0;
    for (int i = 0; i < 2; i++) {
        M[i][i] = a;
        M[2 + i][2 + i] = b;
        M[i][2 + i] = M[2 + i][i] = k * cos(p[i] - p[2 + i]);
    }
}

void fb_bias(const fb_params *par, const double p[4], const double pd[4], double h[4])
{
    double a, b, k;
    leg_inertia(par, &a, &b, &k);
    const double gy = par->g * sin(par->tilt); /* in-plane gravity, along -y */
    const double mh = 0.5 * par->mp;
    for (int i = 0; i < 2; i++) {
        const double sn = sin(p[i] - p[2 + i]);
        h[i] = k * sn * pd[2 + i] * pd[2 + i]
             + gy * (par->m1 * par->s1 + (par->m2 + mh) * par->l1) * cos(p[i]);
        h[2 + i] = -k * sn * pd[i] * pd[i]
                 + gy * (par->m2 * par->s2 + mh * par->l2) * cos(p[2 + i]);
    }
}

double fb_friction(const fb_params *par, double qd)
{
    return par->fv * qd + par->fc * tanh(qd / par->v_smooth);
}

double fb_kinetic_energy(const fb_params *par, const double p[4], const double pd[4])
{
    double M[4][4], T = 0.0;
    fb_mass_matrix(par, p, M);
    for (int r = 0; r < 4; r++)
        for (int c = 0; c < 4; c++) T += pd[r] * M[r][c] * pd[c];
    return 0.5 * T;
}

double fb_potential_energy(const fb_params *par, const double p[4])
{
    const double gy = par->g * sin(par->tilt);
    const double mh = 0.5 * par->mp;
    double V = 0.0;
    for (int i = 0; i < 2; i++)
        V += (par->m1 * par->s1 + (par->m2 + mh) * par->l1) * sin(p[i])
           + (par->m2 * par->s2 + mh * par->l2) * sin(p[2 + i]);
    return gy * V;
}

/* Solve the 2x2 system P x = r for P = Phi_phi (transposed when trans != 0). */
static fb_status solve_phi_block(const double J[2][4], int trans, const double r[2], double x[2])
{
    double a = J[0][2], b = J[0][3], c = J[1][2], d = J[1][3];
    if (trans) { double t = b; b = c; c = t; }
    const double det = a * d - b * c;
    if (det == 0.0 || !isfinite(det)) return FB_ERR_SINGULAR;
    x[0] = (d * r[0] - b * r[1]) / det;
    x[1] = (-c * r[0] + a * r[1]) / det;
    if (!isfinite(x[0]) || !isfinite(x[1])) return FB_ERR_SINGULAR;
    return FB_OK;
}

/* Phi_phi phid = -Phi_q qd */
static fb_status passive_velocity_of(const double J[2][4], const double qd[2], double phid[2])
{
    double r[2] = {-(J[0][0] * qd[0] + J[0][1] * qd[1]), -(J[1][0] * qd[0] + J[1][1] * qd[1])};
    return solve_phi_block(J, 0, r, phid);
}

/* Phi_phi phidd = -(Phi_q qdd + gamma) */
static fb_status passive_acceleration_of(const double J[2][4], const double pd[4],
                                         const double qdd[2], double phidd[2])
{
    double g[2];
    gamma_of_jacobian(J, pd, g);
    double r[2] = {-(J[0][0] * qdd[0] + J[0][1] * qdd[1] + g[0]),
                   -(J[1][0] * qdd[0] + J[1][1] * qdd[1] + g[1])};
    return solve_phi_block(J, 0, r, phidd);
}

fb_status fb_passive_velocity(const fb_params *par, const double p[4], const double qd[2],
                              double phid[2])
{
    double J[2][4];
    fb_constraint_jacobian(par, p, J);
    return passive_velocity_of(J, qd, phid);
}

fb_status fb_passive_acceleration(const fb_params *par, const double p[4], const double pd[4],
                                  const double qdd[2], double phidd[2])
{
    double J[2][4];
    fb_constraint_jacobian(par, p, J);
    return passive_acceleration_of(J, pd, qdd, phidd);
}

static fb_status inverse_dynamics_of(const fb_params *par, const double p[4], const double J[2][4],
                                     const double pd[4], const double pdd[4], double tau[2],
                                     double lambda_out[2])
{
    double M[4][4], h[4], W[4];
    fb_mass_matrix(par, p, M);
    fb_bias(par, p, pd, h);
    for (int r = 0; r < 4; r++) {
        W[r] = h[r];
        for (int c = 0; c < 4; c++) W[r] += M[r][c] * pdd[c];
    }
    /* passive rows: W_phi + Phi_phi^T lambda = 0 */
    double rhs[2] = {-W[2], -W[3]}, lambda[2];
    fb_status st = solve_phi_block(J, 1, rhs, lambda);
    if (st != FB_OK) return st;
    for (int i = 0; i < 2; i++)
        tau[i] = W[i] + J[0][i] * lambda[0] + J[1][i] * lambda[1] + fb_friction(par, pd[i]);
    if (lambda_out) { lambda_out[0] = lambda[0]; lambda_out[1] = lambda[1]; }
    return FB_OK;
}

fb_status fb_inverse_dynamics(const fb_params *par, const double p[4], const double pd[4],
                              const double pdd[4], double tau[2], double lambda_out[2])
{
    double J[2][4];
    fb_constraint_jacobian(par, p, J);
    return inverse_dynamics_of(par, p, J, pd, pdd, tau, lambda_out);
}

fb_status fb_inverse_dynamics_joints(const fb_params *par, const double p[4], const double qd[2],
                                     const double qdd[2], double pd[4], double pdd[4],
                                     double tau[2])
{
    double J[2][4], phid[2] = {NAN, NAN}, phidd[2] = {NAN, NAN};
    fb_constraint_jacobian(par, p, J);
    fb_status st = passive_velocity_of(J, qd, phid);
    pd[0] = qd[0]; pd[1] = qd[1]; pd[2] = phid[0]; pd[3] = phid[1];
    if (st == FB_OK) st = passive_acceleration_of(J, pd, qdd, phidd);
    pdd[0] = qdd[0]; pdd[1] = qdd[1]; pdd[2] = phidd[0]; pdd[3] = phidd[1];
    if (st == FB_OK) st = inverse_dynamics_of(par, p, J, pd, pdd, tau, NULL);
    return st;
}
