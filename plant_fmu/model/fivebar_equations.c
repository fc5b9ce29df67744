/* FiveBar plant equations (see fivebar_equations.h). The mass matrix, bias and constraint
 * terms are those of mechanics/ (METHOD.md section 3), written here over one fb_trig per pose:
 * the integrators evaluate them ~10^4 times per simulated second, and the pose's sines and
 * cosines are most of their cost. test_model.c checks them against mechanics/ and a dense
 * KKT solve. */
#include "fivebar_equations.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

void fb_eq_trig(const double p[4], fb_trig *t)
{
    for (int j = 0; j < 4; j++) {
        const double x = p[j]; /* one load: t may alias p, and one sincos needs one argument */
        t->s[j] = sin(x);
        t->c[j] = cos(x);
    }
}

void fb_eq_trig_near(const double p[4], const double p0[4], const fb_trig *t0, fb_trig *t)
{
    for (int j = 0; j < 4; j++) {
        const double x = p[j], d = x - p0[j], d2 = d * d;
        if (!(fabs(d) <= 0.05)) {
            t->s[j] = sin(x);
            t->c[j] = cos(x);
            continue;
        }
        /* Horner forms of sin d to d^9 and cos d to d^10 (next terms < 2e-22 at 0.05) */
        const double sd = d * (1.0 - d2 * (1.0 / 6.0) * (1.0 - d2 * (1.0 / 20.0) *
                                   (1.0 - d2 * (1.0 / 42.0) * (1.0 - d2 * (1.0 / 72.0)))));
        const double cd = 1.0 - d2 * 0.5 * (1.0 - d2 * (1.0 / 12.0) * (1.0 - d2 * (1.0 / 30.0) *
                                  (1.0 - d2 * (1.0 / 56.0) * (1.0 - d2 * (1.0 / 90.0)))));
        const double s0 = t0->s[j], c0 = t0->c[j];
        t->s[j] = s0 * cd + c0 * sd;
        t->c[j] = c0 * cd - s0 * sd;
    }
}

/* Phi_p from the trig (2x4, columns q1, q2, phi1, phi2), as fb_constraint_jacobian. */
static void jacobian(const fb_params *par, const fb_trig *t, double J[2][4])
{
    const double l1 = par->l1, l2 = par->l2;
    J[0][0] = -l1 * t->s[0]; J[0][1] = l1 * t->s[1];
    J[0][2] = -l2 * t->s[2]; J[0][3] = l2 * t->s[3];
    J[1][0] = l1 * t->c[0];  J[1][1] = -l1 * t->c[1];
    J[1][2] = l2 * t->c[2];  J[1][3] = -l2 * t->c[3];
}

/* Per-leg inertia a (q q), b (phi phi), k (coupling, times cos(q - phi)), as mechanics/. */
typedef struct {
    double a, b, k, A, B; /* A, B: gravity moments of the q and phi bodies per in-plane g */
} leg_coef;

static leg_coef coefficients(const fb_params *par)
{
    const double mh = 0.5 * par->mp;
    leg_coef L = {
        .a = par->I1 + (par->m2 + mh) * par->l1 * par->l1,
        .b = par->I2 + par->m2 * par->s2 * par->s2 + mh * par->l2 * par->l2,
        .k = (par->m2 * par->s2 + mh * par->l2) * par->l1,
        .A = par->m1 * par->s1 + (par->m2 + mh) * par->l1,
        .B = par->m2 * par->s2 + mh * par->l2,
    };
    return L;
}

/* Generalized forces minus bias, F = Q - h (4), and the legs' coupling cos(q_i - phi_i). */
static void forces(const fb_params *par, const leg_coef *L, const fb_loads *ld, const fb_trig *t,
                   const double v[4], double F[4], double cq[2])
{
    const double gy = par->tilt == 0.0 ? 0.0 : par->g * sin(par->tilt); /* in-plane, along -y */
    for (int i = 0; i < 2; i++) {
        const double sc = t->s[i] * t->c[2 + i] - t->c[i] * t->s[2 + i]; /* sin(q_i - phi_i) */
        cq[i] = t->c[i] * t->c[2 + i] + t->s[i] * t->s[2 + i];             /* cos(q_i - phi_i) */
        F[i] = ld->tau[i] - fb_friction(par, v[i]) - L->k * sc * v[2 + i] * v[2 + i] -
               gy * L->A * t->c[i];
        F[2 + i] = L->k * sc * v[i] * v[i] - gy * L->B * t->c[2 + i];
    }
    /* J_C^T fext through leg 1: dC/dq1 = l1 (-sin q1, cos q1), dC/dphi1 = l2 (-sin phi1, cos phi1) */
    F[0] += par->l1 * (-t->s[0] * ld->fext[0] + t->c[0] * ld->fext[1]);
    F[2] += par->l2 * (-t->s[2] * ld->fext[0] + t->c[2] * ld->fext[1]);
}

void fb_eq_constraint(const fb_params *par, const fb_trig *t, double Phi[2])
{
    Phi[0] = -par->d + par->l1 * (t->c[0] - t->c[1]) + par->l2 * (t->c[2] - t->c[3]);
    Phi[1] = par->l1 * (t->s[0] - t->s[1]) + par->l2 * (t->s[2] - t->s[3]);
}

void fb_eq_velocity_residual(const fb_params *par, const fb_trig *t, const double v[4], double r[2])
{
    double J[2][4];
    jacobian(par, t, J);
    for (int k = 0; k < 2; k++) r[k] = J[k][0] * v[0] + J[k][1] * v[1] + J[k][2] * v[2] + J[k][3] * v[3];
}

void fb_eq_energy(const fb_params *par, const fb_trig *t, const double v[4], double *T, double *V)
{
    const leg_coef L = coefficients(par);
    double twoT = 0.0, U = 0.0;
    for (int i = 0; i < 2; i++) {
        const double cq = t->c[i] * t->c[2 + i] + t->s[i] * t->s[2 + i]; /* cos(q_i - phi_i) */
        twoT += L.a * v[i] * v[i] + 2.0 * L.k * cq * v[i] * v[2 + i] + L.b * v[2 + i] * v[2 + i];
        U += L.A * t->s[i] + L.B * t->s[2 + i];
    }
    *T = 0.5 * twoT;
    *V = par->g * sin(par->tilt) * U;
}

int fb_eq_accel(const fb_params *par, const fb_loads *ld, const fb_trig *t, const double v[4],
                double a[4], double lambda[2])
{
    const leg_coef L = coefficients(par);
    double F[4], cq[2], J[2][4];
    forces(par, &L, ld, t, v, F, cq);
    jacobian(par, t, J);
    /* per leg: Minv = [b, -k c; -k c, a] / det on (q_i, phi_i); X = Minv J_i^T (2x2), y = Minv F_i */
    double S[2][2] = {{0, 0}, {0, 0}}, u[2] = {0, 0}, X[2][2][2], Y[2][2];
    for (int i = 0; i < 2; i++) {
        const double kc = L.k * cq[i], det = L.a * L.b - kc * kc;
        if (!(det > 0.0)) return -1;
        const double id = 1.0 / det, b = L.b * id, a = L.a * id, c = kc * id;
        for (int r = 0; r < 2; r++) { /* column r of J_i^T: (J[r][i], J[r][2+i]) */
            X[i][r][0] = b * J[r][i] - c * J[r][2 + i];
            X[i][r][1] = a * J[r][2 + i] - c * J[r][i];
        }
        Y[i][0] = b * F[i] - c * F[2 + i];
        Y[i][1] = a * F[2 + i] - c * F[i];
        for (int r = 0; r < 2; r++) {
            u[r] += J[r][i] * Y[i][0] + J[r][2 + i] * Y[i][1];
            for (int c = 0; c < 2; c++) S[r][c] += J[r][i] * X[i][c][0] + J[r][2 + i] * X[i][c][1];
        }
    }
    /* Phi_p a = -gamma with a = Minv (F - Phi_p^T lambda): S lambda = u + gamma */
    const double l1 = par->l1, l2 = par->l2;
    const double w0 = v[0] * v[0], w1 = v[1] * v[1], w2 = v[2] * v[2], w3 = v[3] * v[3];
    const double g0 = -l1 * t->c[0] * w0 + l1 * t->c[1] * w1 - l2 * t->c[2] * w2 + l2 * t->c[3] * w3;
    const double g1 = -l1 * t->s[0] * w0 + l1 * t->s[1] * w1 - l2 * t->s[2] * w2 + l2 * t->s[3] * w3;
    const double r0 = u[0] + g0, r1 = u[1] + g1;
    const double dS = S[0][0] * S[1][1] - S[0][1] * S[1][0];
    if (!(fabs(dS) > 0.0) || !isfinite(dS)) return -1;
    const double idS = 1.0 / dS;
    const double lam0 = (S[1][1] * r0 - S[0][1] * r1) * idS, lam1 = (S[0][0] * r1 - S[1][0] * r0) * idS;
    for (int i = 0; i < 2; i++) {
        a[i] = Y[i][0] - X[i][0][0] * lam0 - X[i][1][0] * lam1;
        a[2 + i] = Y[i][1] - X[i][0][1] * lam0 - X[i][1][1] * lam1;
    }
    if (lambda) {
        lambda[0] = lam0;
        lambda[1] = lam1;
    }
    return 0;
}

/* W(p, v, a) = M(p) a - F(p, v): the dynamic residual without the multiplier term; t holds the
 * trig of p. */
static void dyn_w_trig(const fb_params *par, const fb_loads *ld, const fb_trig *t, const double v[4],
                       const double a[4], double W[4])
{
    const leg_coef L = coefficients(par);
    double F[4], cq[2];
    forces(par, &L, ld, t, v, F, cq);
    for (int i = 0; i < 2; i++) {
        W[i] = L.a * a[i] + L.k * cq[i] * a[2 + i] - F[i];
        W[2 + i] = L.k * cq[i] * a[i] + L.b * a[2 + i] - F[2 + i];
    }
}

void fb_plant_residual(const fb_params *par, const fb_loads *ld, const double *y, const double *yp,
                       double *r)
{
    const double *p = y, *v = y + 4, *lam = y + 8, *mu = y + 10;
    fb_trig t;
    double J[2][4], W[4];
    fb_eq_trig(p, &t);
    jacobian(par, &t, J);
    dyn_w_trig(par, ld, &t, v, yp + 4, W);
    for (int i = 0; i < 4; i++) {
        r[i] = yp[i] - v[i] - (J[0][i] * mu[0] + J[1][i] * mu[1]);
        r[4 + i] = W[i] + J[0][i] * lam[0] + J[1][i] * lam[1];
    }
    fb_eq_constraint(par, &t, r + 8);
    for (int j = 0; j < 2; j++) r[10 + j] = J[j][0] * v[0] + J[j][1] * v[1] + J[j][2] * v[2] + J[j][3] * v[3];
}

void fb_plant_jacobian(const fb_params *par, const fb_loads *ld, const double *y, const double *yp,
                       double cj, double Jm[12][12])
{
    const double *p = y, *v = y + 4, *lam = y + 8, *mu = y + 10, *a = yp + 4;
    double J[2][4], M[4][4], W0[4], W1[4];
    fb_constraint_jacobian(par, p, J);
    fb_mass_matrix(par, p, M);
    memset(Jm, 0, sizeof(double[12][12]));
    /* Phi is a sum of +-l (cos p_c, sin p_c): d(column c of Phi_p)/dp_c is that column turned
     * by +90 deg, (-J[1][c], J[0][c]); other derivatives of Phi_p vanish. */
    for (int c = 0; c < 4; c++) {
        const double d0 = -J[1][c], d1 = J[0][c];
        Jm[c][c] = cj - (d0 * mu[0] + d1 * mu[1]);
        Jm[c][4 + c] = -1.0;
        Jm[4 + c][c] = d0 * lam[0] + d1 * lam[1];
        for (int r = 0; r < 2; r++) {
            Jm[c][10 + r] = -J[r][c];
            Jm[4 + c][8 + r] = J[r][c];
            Jm[8 + r][c] = J[r][c];
            Jm[10 + r][4 + c] = J[r][c];
        }
        Jm[10][c] = d0 * v[c];
        Jm[11][c] = d1 * v[c];
        for (int k = 0; k < 4; k++) Jm[4 + c][4 + k] = cj * M[c][k];
    }
    /* d W / d p and d W / d v by forward differences (W includes J_C^T fext and friction); the
     * perturbed poses' trig by the addition formulas from p's */
    fb_trig t0, t1;
    fb_eq_trig(p, &t0);
    dyn_w_trig(par, ld, &t0, v, a, W0);
    for (int j = 0; j < 8; j++) {
        double pp[4], vv[4];
        memcpy(pp, p, sizeof pp);
        memcpy(vv, v, sizeof vv);
        double *x = j < 4 ? &pp[j] : &vv[j - 4];
        const double dx = 1e-7 * fmax(1.0, fabs(*x));
        *x += dx;
        if (j < 4) fb_eq_trig_near(pp, p, &t0, &t1);
        dyn_w_trig(par, ld, j < 4 ? &t1 : &t0, vv, a, W1);
        for (int i = 0; i < 4; i++) Jm[4 + i][j] += (W1[i] - W0[i]) / dx;
    }
}

int fb_plant_consistent_derivatives(const fb_params *par, const fb_loads *ld, double y[12],
                                    double yp[12])
{
    fb_trig t;
    double a[4], lam[2];
    fb_eq_trig(y, &t);
    if (fb_eq_accel(par, ld, &t, y + 4, a, lam) != 0) return -1;
    for (int i = 0; i < 4; i++) {
        yp[i] = y[4 + i];
        yp[4 + i] = a[i];
    }
    y[8] = lam[0];
    y[9] = lam[1];
    y[10] = y[11] = 0.0;
    for (int i = 8; i < 12; i++) yp[i] = 0.0;
    return 0;
}

int fb_plant_consistent_state(const fb_params *par, const double q0[2], const double qd0[2],
                              int amode, const fb_loads *ld, double y[12], double yp[12],
                              char *msg, size_t msg_len)
{
    double C[2], phi[2];
    fb_status st = fb_dgm(par, q0, amode, C, phi);
    if (st != FB_OK) {
        snprintf(msg, msg_len, "q0[1] = %g, q0[2] = %g rad with assemblyMode0 = %d: %s", q0[0], q0[1],
                 amode, fb_status_text(st));
        return -1;
    }
    double p[4] = {q0[0], q0[1], phi[0], phi[1]}, phid[2];
    st = fb_passive_velocity(par, p, qd0, phid);
    if (st != FB_OK) {
        snprintf(msg, msg_len, "q0[1] = %g, q0[2] = %g rad: exactly Type 2 singular (kappa = %g), "
                 "the passive velocities are undetermined; start off the singularity", q0[0], q0[1],
                 fb_kappa(phi));
        return -1;
    }
    double v[4] = {qd0[0], qd0[1], phid[0], phid[1]};
    for (int i = 0; i < 4; i++) {
        y[i] = p[i];
        y[4 + i] = v[i];
    }
    if (fb_plant_consistent_derivatives(par, ld, y, yp) != 0) {
        snprintf(msg, msg_len, "q0[1] = %g, q0[2] = %g rad: the constrained dynamics cannot be "
                 "solved at this pose (singular KKT matrix)", q0[0], q0[1]);
        return -1;
    }
    return 0;
}

/* x -= J^T (J J^T)^-1 r: the smallest correction (in the Euclidean norm of p or v) that
 * cancels the linearized constraint residual r. J J^T stays invertible at Type 2
 * singularities (Phi_p keeps rank 2). */
static void min_norm_correct(const double J[2][4], const double r[2], double x[4])
{
    double g00 = 0, g01 = 0, g11 = 0;
    for (int c = 0; c < 4; c++) {
        g00 += J[0][c] * J[0][c];
        g01 += J[0][c] * J[1][c];
        g11 += J[1][c] * J[1][c];
    }
    const double det = g00 * g11 - g01 * g01;
    if (!(fabs(det) > 0.0)) return;
    const double a = (g11 * r[0] - g01 * r[1]) / det, b = (g00 * r[1] - g01 * r[0]) / det;
    for (int c = 0; c < 4; c++) x[c] -= J[0][c] * a + J[1][c] * b;
}

double fb_plant_project(const fb_params *par, double y[12], const fb_trig *t_in, fb_trig *t_out)
{
    fb_trig t;
    double Phi[2], J[2][4], r[2];
    if (t_in) t = *t_in;
    else fb_eq_trig(y, &t);
    fb_eq_constraint(par, &t, Phi);
    jacobian(par, &t, J);
    double p0[4];
    memcpy(p0, y, sizeof p0);
    min_norm_correct(J, Phi, y); /* one Newton step: the residual is already ~1e-9 */
    /* trig of the corrected angles by Taylor's formula: for |d| <= 1e-5 its remainder
     * |d|^3 / 6 < 2e-16 is below rounding; larger corrections (rare) recompute them */
    for (int j = 0; j < 4; j++) {
        const double d = y[j] - p0[j], sj = t.s[j], cj = t.c[j];
        if (fabs(d) <= 1e-5) {
            t.s[j] = sj + d * cj - 0.5 * d * d * sj;
            t.c[j] = cj - d * sj - 0.5 * d * d * cj;
        } else {
            t.s[j] = sin(y[j]);
            t.c[j] = cos(y[j]);
        }
    }
    jacobian(par, &t, J);
    for (int k = 0; k < 2; k++) r[k] = J[k][0] * y[4] + J[k][1] * y[5] + J[k][2] * y[6] + J[k][3] * y[7];
    min_norm_correct(J, r, y + 4);
    if (t_out) *t_out = t;
    return hypot(Phi[0], Phi[1]);
}
