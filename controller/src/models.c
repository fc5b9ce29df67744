/* Controller models: kinematics, full and simplified inverse dynamics, criterion.
 * Built on the shared mechanics (fivebar_mechanics.h); see fivebar_controller.h. */
#include <math.h>

#include "fivebar_controller.h"

fb_status fbc_state_from_joints(const fb_params *par, const double q[2], const double qd[2],
                                const double qdd[2], int a, double p[4], double pd[4],
                                double pdd[4])
{
    if (!isfinite(qd[0]) || !isfinite(qd[1]) || !isfinite(qdd[0]) || !isfinite(qdd[1]))
        return FB_ERR_NONFINITE;
    double C[2], phi[2], phid[2], phidd[2];
    fb_status st = fb_dgm(par, q, a, C, phi);
    if (st != FB_OK) return st;
    const double pp[4] = {q[0], q[1], phi[0], phi[1]};
    if ((st = fb_passive_velocity(par, pp, qd, phid)) != FB_OK) return st;
    const double ppd[4] = {qd[0], qd[1], phid[0], phid[1]};
    if ((st = fb_passive_acceleration(par, pp, ppd, qdd, phidd)) != FB_OK) return st;
    for (int j = 0; j < 4; j++) { p[j] = pp[j]; pd[j] = ppd[j]; }
    pdd[0] = qdd[0]; pdd[1] = qdd[1]; pdd[2] = phidd[0]; pdd[3] = phidd[1];
    return FB_OK;
}

fb_status fbc_state_from_cartesian(const fb_params *par, const double C[2], const double Cd[2],
                                   const double Cdd[2], const int w[2], double p[4],
                                   double pd[4], double pdd[4])
{
    if (!isfinite(Cd[0]) || !isfinite(Cd[1]) || !isfinite(Cdd[0]) || !isfinite(Cdd[1]))
        return FB_ERR_NONFINITE;
    double q[2], phi[2];
    fb_status st = fb_igm(par, C, w, q, phi);
    if (st != FB_OK) return st;
    const double l1 = par->l1, l2 = par->l2;
    for (int i = 0; i < 2; i++) {
        /* Leg i: C = Ai + l1 e(qi) + l2 e(phi_i); rates solve [l1 e'(qi)  l2 e'(phi_i)] x = Cd */
        const double cq = cos(q[i]), sq = sin(q[i]), cf = cos(phi[i]), sf = sin(phi[i]);
        const double det = l1 * l2 * sin(phi[i] - q[i]);
        if (fabs(det) < 1e-12 * l1 * l2) return FB_ERR_SINGULAR; /* Type 1 */
        const double m00 = -l1 * sq, m10 = l1 * cq, m01 = -l2 * sf, m11 = l2 * cf;
        double r0 = Cd[0], r1 = Cd[1];
        const double qdi = (m11 * r0 - m01 * r1) / det, phidi = (-m10 * r0 + m00 * r1) / det;
        r0 = Cdd[0] + l1 * qdi * qdi * cq + l2 * phidi * phidi * cf;
        r1 = Cdd[1] + l1 * qdi * qdi * sq + l2 * phidi * phidi * sf;
        p[i] = q[i]; p[2 + i] = phi[i];
        pd[i] = qdi; pd[2 + i] = phidi;
        pdd[i] = (m11 * r0 - m01 * r1) / det;
        pdd[2 + i] = (-m10 * r0 + m00 * r1) / det;
    }
    return FB_OK;
}

void fbc_first_order(const fb_params *par, const double p[4], double A[2][2], double b[2])
{
    double C[2], B1[2], B2[2];
    fb_end_effector(par, p, C);
    fb_elbows(par, p, B1, B2);
    A[0][0] = C[0] - B1[0]; A[0][1] = C[1] - B1[1];
    A[1][0] = C[0] - B2[0]; A[1][1] = C[1] - B2[1];
    for (int i = 0; i < 2; i++) b[i] = par->l1 * par->l2 * sin(p[2 + i] - p[i]);
}

void fbc_singular_direction(const double p[4], double ts[2])
{
    ts[0] = -sin(p[2]);
    ts[1] = cos(p[2]);
}

double fbc_type1_clearance(const double p[4])
{
    double s[2];
    fb_type1_measure(p, s);
    return fmin(fabs(s[0]), fabs(s[1]));
}

double fbc_b1b2_distance(const fb_params *par, const double q[2])
{
    double B1[2], B2[2];
    fb_elbows(par, q, B1, B2);
    return hypot(B2[0] - B1[0], B2[1] - B1[1]);
}

void fbc_null_vector(const fb_params *par, const double p[4], double z[2])
{
    double J[2][4];
    fb_constraint_jacobian(par, p, J);
    /* P^T P = [[a, b], [b, c]] with P = Phi_phi; its smallest eigenvector is at
     * angle theta + pi/2, theta = atan2(2b, a - c) / 2 the largest one's angle. */
    const double a = J[0][2] * J[0][2] + J[1][2] * J[1][2];
    const double c = J[0][3] * J[0][3] + J[1][3] * J[1][3];
    const double b = J[0][2] * J[0][3] + J[1][2] * J[1][3];
    const double th = 0.5 * atan2(2.0 * b, a - c);
    z[0] = -sin(th);
    z[1] = cos(th);
    if (z[0] - z[1] < 0.0) { z[0] = -z[0]; z[1] = -z[1]; }
}

/* W = M pdd + h (generalized inertia + bias forces of a motion). */
static void w_vector(const fb_params *par, const double p[4], const double pd[4],
                     const double pdd[4], double W[4])
{
    double M[4][4];
    fb_mass_matrix(par, p, M);
    fb_bias(par, p, pd, W);
    for (int r = 0; r < 4; r++)
        for (int c = 0; c < 4; c++) W[r] += M[r][c] * pdd[c];
}

double fbc_criterion(const fb_params *par, const double p[4], const double pd[4],
                     const double pdd[4])
{
    double W[4], z[2];
    w_vector(par, p, pd, pdd, W);
    fbc_null_vector(par, p, z);
    return z[0] * W[2] + z[1] * W[3]; /* Q_phi = 0: passive joints are frictionless */
}

fb_status fbc_tau_full(const fb_params *par, const double p[4], const double pd[4],
                       const double pdd[4], double tau[2])
{
    return fb_inverse_dynamics(par, p, pd, pdd, tau, NULL);
}

void fbc_tau_simplified(const fb_params *par, const double q[2], const double qd[2],
                        const double qdd[2], double tau[2])
{
    /* Distal link i split statically into m2 (1 - s2/l2) at Bi and m2 s2/l2 at C:
     * the elbow share moves with qi alone, so this model never meets 1/kappa. */
    const double m_elbow = par->m2 * (1.0 - par->s2 / par->l2);
    const double inertia = par->I1 + m_elbow * par->l1 * par->l1;
    const double gy = par->g * sin(par->tilt);
    const double grav = gy * (par->m1 * par->s1 + m_elbow * par->l1);
    for (int i = 0; i < 2; i++)
        tau[i] = inertia * qdd[i] + grav * cos(q[i]) + fb_friction(par, qd[i]);
}

/* The KKT solve of fbc_forward_dynamics; with dq (non-NULL) also the response of qdd to unit
 * motor torques: two more right-hand sides [e_j; 0] through the same elimination (the pivots
 * and the first column's arithmetic are unchanged: pdd has the same bits either way). */
static fb_status kkt_solve(const fb_params *par, const double p[4], const double pd[4],
                           const double tau[2], double pdd[4], double lambda[2], double dq[2][2])
{
    for (int j = 0; j < 4; j++)
        if (!isfinite(p[j]) || !isfinite(pd[j]) || (j < 2 && !isfinite(tau[j])))
            return FB_ERR_NONFINITE;
    const int nc = dq ? 9 : 7; /* columns: KKT matrix, right-hand side(s) */
    double M[4][4], h[4], J[2][4], g[2], K[6][9];
    fb_mass_matrix(par, p, M);
    fb_bias(par, p, pd, h);
    fb_constraint_jacobian(par, p, J);
    fb_constraint_gamma(par, p, pd, g);
    /* augmented KKT matrix [M J^T | Q - h | e_1 e_2; J 0 | -gamma | 0 0] */
    for (int r = 0; r < 6; r++)
        for (int c = 0; c < 9; c++) K[r][c] = 0.0;
    for (int r = 0; r < 4; r++) {
        for (int c = 0; c < 4; c++) K[r][c] = M[r][c];
        K[r][4] = J[0][r];
        K[r][5] = J[1][r];
        K[4][r] = J[0][r];
        K[5][r] = J[1][r];
        K[r][6] = (r < 2 ? tau[r] - fb_friction(par, pd[r]) : 0.0) - h[r];
    }
    K[4][6] = -g[0];
    K[5][6] = -g[1];
    K[0][7] = K[1][8] = 1.0;
    /* Gaussian elimination with partial pivoting (the KKT matrix is indefinite) */
    double scale = 0.0;
    for (int r = 0; r < 6; r++)
        for (int c = 0; c < 6; c++) scale = fmax(scale, fabs(K[r][c]));
    for (int c = 0; c < 6; c++) {
        int piv = c;
        for (int r = c + 1; r < 6; r++)
            if (fabs(K[r][c]) > fabs(K[piv][c])) piv = r;
        if (!(fabs(K[piv][c]) > 1e-14 * scale)) return FB_ERR_SINGULAR;
        if (piv != c)
            for (int k = 0; k < nc; k++) { double t = K[c][k]; K[c][k] = K[piv][k]; K[piv][k] = t; }
        for (int r = c + 1; r < 6; r++) {
            const double f = K[r][c] / K[c][c];
            for (int k = c; k < nc; k++) K[r][k] -= f * K[c][k];
        }
    }
    for (int col = 6; col < nc; col++) {
        double x[6];
        for (int r = 5; r >= 0; r--) {
            double s = K[r][col];
            for (int k = r + 1; k < 6; k++) s -= K[r][k] * x[k];
            x[r] = s / K[r][r];
        }
        if (col == 6) {
            for (int j = 0; j < 4; j++) pdd[j] = x[j];
            if (lambda) { lambda[0] = x[4]; lambda[1] = x[5]; }
        } else {
            dq[0][col - 7] = x[0];
            dq[1][col - 7] = x[1];
        }
    }
    return FB_OK;
}

fb_status fbc_forward_dynamics(const fb_params *par, const double p[4], const double pd[4],
                               const double tau[2], double pdd[4], double lambda[2])
{
    return kkt_solve(par, p, pd, tau, pdd, lambda, NULL);
}

fb_status fbc_forward_dynamics_sensitivity(const fb_params *par, const double p[4],
                                           const double pd[4], const double tau[2],
                                           double pdd[4], double lambda[2], double dqdd_dtau[2][2])
{
    return kkt_solve(par, p, pd, tau, pdd, lambda, dqdd_dtau);
}
