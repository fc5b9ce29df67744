/* Unit tests of the shared five-bar mechanics against independent computation:
 * finite differences of positions and energies, geometric round trips. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "fivebar_mechanics.h"

static int failures = 0, checks = 0;
#define CHECK(cond, ...) do { checks++; if (!(cond)) { failures++; \
    fprintf(stderr, "FAIL %s:%d: ", __FILE__, __LINE__); fprintf(stderr, __VA_ARGS__); \
    fprintf(stderr, "\n"); } } while (0)

static double urand(double lo, double hi) { return lo + (hi - lo) * (rand() / (double)RAND_MAX); }

/* A random pose on the manifold: random q, DGM with a random assembly mode. */
static int random_pose(const fb_params *par, double p[4], int *a)
{
    for (int tries = 0; tries < 1000; tries++) {
        double q[2] = {urand(-M_PI, M_PI), urand(-M_PI, M_PI)}, C[2], phi[2];
        *a = rand() % 2 ? 1 : -1;
        if (fb_dgm(par, q, *a, C, phi) == FB_OK && fabs(fb_kappa(phi)) > 1e-3) {
            p[0] = q[0]; p[1] = q[1]; p[2] = phi[0]; p[3] = phi[1];
            return 1;
        }
    }
    return 0;
}

/* Independent kinetic energy from point velocities (central differences of positions). */
static void points(const fb_params *par, const double p[4], double G[2][2], double Cl[2][2])
{
    for (int i = 0; i < 2; i++) {
        double A[2];
        fb_base(par, i, A);
        double Bx = A[0] + par->l1 * cos(p[i]), By = A[1] + par->l1 * sin(p[i]);
        G[i][0] = Bx + par->s2 * cos(p[2 + i]); G[i][1] = By + par->s2 * sin(p[2 + i]);
        Cl[i][0] = Bx + par->l2 * cos(p[2 + i]); Cl[i][1] = By + par->l2 * sin(p[2 + i]);
    }
}

static double ke_points(const fb_params *par, const double p[4], const double pd[4])
{
    const double e = 1e-6;
    double pp[4], pm[4], Gp[2][2], Gm[2][2], Cp[2][2], Cm[2][2];
    for (int j = 0; j < 4; j++) { pp[j] = p[j] + e * pd[j]; pm[j] = p[j] - e * pd[j]; }
    points(par, pp, Gp, Cp);
    points(par, pm, Gm, Cm);
    double T = 0.0;
    for (int i = 0; i < 2; i++) {
        double vg[2] = {(Gp[i][0] - Gm[i][0]) / (2 * e), (Gp[i][1] - Gm[i][1]) / (2 * e)};
        double vc[2] = {(Cp[i][0] - Cm[i][0]) / (2 * e), (Cp[i][1] - Cm[i][1]) / (2 * e)};
        T += 0.5 * par->I1 * pd[i] * pd[i] + 0.5 * par->I2 * pd[2 + i] * pd[2 + i]
           + 0.5 * par->m2 * (vg[0] * vg[0] + vg[1] * vg[1])
           + 0.25 * par->mp * (vc[0] * vc[0] + vc[1] * vc[1]);
    }
    return T;
}


#include <string.h>

/* The DGM as written before fb_dgm_both (one branch, its own elbows and atan2s): the shared
 * computation must give these bits. */
static fb_status dgm_reference(const fb_params *par, const double q[2], int a, double C[2], double phi[2])
{
    double B1[2], B2[2];
    fb_elbows(par, q, B1, B2);
    double ex = B2[0] - B1[0], ey = B2[1] - B1[1];
    double s = hypot(ex, ey);
    if (s < 1e-12 * par->l1) return FB_ERR_DEGENERATE;
    double hh = par->l2 * par->l2 - 0.25 * s * s;
    if (hh < 0.0) {
        if (s > 2.0 * par->l2 * (1.0 + FB_DGM_STRETCH_TOL)) return FB_ERR_UNREACHABLE;
        hh = 0.0;
    }
    double h = sqrt(hh);
    C[0] = 0.5 * (B1[0] + B2[0]) - a * h * ey / s;
    C[1] = 0.5 * (B1[1] + B2[1]) + a * h * ex / s;
    phi[0] = atan2(C[1] - B1[1], C[0] - B1[0]);
    phi[1] = atan2(C[1] - B2[1], C[0] - B2[0]);
    return FB_OK;
}

/* gamma as written before it was taken from the Jacobian's entries */
static void gamma_reference(const fb_params *par, const double p[4], const double pd[4], double g[2])
{
    const double l1 = par->l1, l2 = par->l2;
    const double w0 = pd[0] * pd[0], w1 = pd[1] * pd[1], w2 = pd[2] * pd[2], w3 = pd[3] * pd[3];
    g[0] = -l1 * cos(p[0]) * w0 + l1 * cos(p[1]) * w1 - l2 * cos(p[2]) * w2 + l2 * cos(p[3]) * w3;
    g[1] = -l1 * sin(p[0]) * w0 + l1 * sin(p[1]) * w1 - l2 * sin(p[2]) * w2 + l2 * sin(p[3]) * w3;
}

static int same_bits(const double *a, const double *b, int n) { return memcmp(a, b, n * sizeof *a) == 0; }

/* The shared computations (both DGM branches at once, the full model from one Jacobian) give
 * bit for bit what the separate calls give, at random q (reachable or not, near stretched). */
static void check_shared_computations(const fb_params *par)
{
    int n_ok = 0, n_fail = 0;
    for (int trial = 0; trial < 20000; trial++) {
        double q[2] = {urand(-M_PI, M_PI), urand(-M_PI, M_PI)};
        if (trial % 4 == 0) { /* elbows close to 2 l2 apart: the stretched branch */
            const double ys = sqrt(par->l1 * par->l1 - (par->l2 - 0.5 * par->d) * (par->l2 - 0.5 * par->d));
            const double x1 = -par->l2 * (1.0 + urand(-2e-4, 2e-4));
            q[0] = atan2(ys, x1 + 0.5 * par->d);
            q[1] = M_PI - q[0] + urand(-1e-5, 1e-5);
        }
        fb_dgm_pair d;
        const fb_status st = fb_dgm_both(par, q, &d);
        double B1[2], B2[2];
        fb_elbows(par, q, B1, B2);
        CHECK(d.s == hypot(B2[0] - B1[0], B2[1] - B1[1]), "|B1B2| of fb_dgm_both %.17g", d.s);
        for (int k = 0; k < 2; k++) {
            const int a = k == 0 ? 1 : -1;
            double C[2], phi[2], Cr[2], phir[2];
            const fb_status sr = dgm_reference(par, q, a, Cr, phir);
            CHECK(st == sr, "q = (%.17g, %.17g) mode %d: status %d, reference %d", q[0], q[1], a, st, sr);
            CHECK(fb_dgm(par, q, a, C, phi) == sr, "fb_dgm status at q = (%.17g, %.17g)", q[0], q[1]);
            if (sr != FB_OK) { n_fail++; continue; }
            n_ok++;
            fb_dgm_angles(&d, a, phi);
            CHECK(same_bits(d.C[k], Cr, 2) && same_bits(phi, phir, 2),
                  "fb_dgm_both mode %d at q = (%.17g, %.17g) differs from the one-branch DGM", a, q[0], q[1]);
            CHECK(same_bits(C, Cr, 2), "fb_dgm mode %d at q = (%.17g, %.17g) differs", a, q[0], q[1]);
            /* the full model from the actuated joints */
            const double p[4] = {q[0], q[1], phir[0], phir[1]};
            const double qd[2] = {urand(-5, 5), urand(-5, 5)}, qdd[2] = {urand(-50, 50), urand(-50, 50)};
            double phid[2], phidd[2], tau[2], pd[4], pdd[4], tauj[2], g[2], gr[2];
            fb_status s1 = fb_passive_velocity(par, p, qd, phid);
            const double pd_r[4] = {qd[0], qd[1], phid[0], phid[1]};
            fb_constraint_gamma(par, p, pd_r, g);
            gamma_reference(par, p, pd_r, gr);
            CHECK(same_bits(g, gr, 2), "gamma differs from its cos/sin formula at q = (%.17g, %.17g)", q[0], q[1]);
            if (s1 == FB_OK) s1 = fb_passive_acceleration(par, p, pd_r, qdd, phidd);
            const double pdd_r[4] = {qdd[0], qdd[1], phidd[0], phidd[1]};
            if (s1 == FB_OK) s1 = fb_inverse_dynamics(par, p, pd_r, pdd_r, tau, NULL);
            const fb_status s2 = fb_inverse_dynamics_joints(par, p, qd, qdd, pd, pdd, tauj);
            CHECK(s1 == s2, "fb_inverse_dynamics_joints status %d, separate calls %d", s2, s1);
            if (s1 == FB_OK)
                CHECK(same_bits(pd, pd_r, 4) && same_bits(pdd, pdd_r, 4) && same_bits(tau, tauj, 2),
                      "fb_inverse_dynamics_joints at q = (%.17g, %.17g): tau %.17g %.17g vs %.17g %.17g",
                      q[0], q[1], tauj[0], tauj[1], tau[0], tau[1]);
        }
    }
    CHECK(n_ok > 10000 && n_fail > 1000, "shared-computation samples: %d reachable, %d not", n_ok, n_fail);
}

int main(void)
{
    srand(12345);
    fb_params par = fb_params_default();
    char msg[128];
    CHECK(fb_params_check(&par, msg, sizeof msg) == 0, "default params rejected: %s", msg);
    fb_params bad = par;
    bad.l1 = -0.1;
    CHECK(fb_params_check(&bad, msg, sizeof msg) != 0 && msg[0] == 'l', "negative l1 accepted");

    int n_round = 0;
    for (int trial = 0; trial < 5000; trial++) {
        double p[4];
        int a;
        if (!random_pose(&par, p, &a)) continue;
        /* kappa's sign is the assembly mode */
        CHECK((fb_kappa(p + 2) > 0) == (a > 0), "kappa sign %g vs mode %d", fb_kappa(p + 2), a);
        /* loop closure holds */
        double Phi[2];
        fb_constraint(&par, p, Phi);
        CHECK(hypot(Phi[0], Phi[1]) < 1e-14, "closure residual %g", hypot(Phi[0], Phi[1]));
        /* IGM(DGM(q)) = q with the working modes read off the pose */
        double C[2], q2[2], phi2[2], s[2];
        fb_end_effector(&par, p, C);
        fb_type1_measure(p, s);
        if (fabs(s[0]) < 1e-3 || fabs(s[1]) < 1e-3) continue;
        /* w_i = +1 when q_i is counter-clockwise of the direction AiC: sin(q - dir) > 0,
           i.e. sin(phi_i - q_i) < 0 */
        int w[2] = {s[0] < 0 ? 1 : -1, s[1] < 0 ? 1 : -1};
        CHECK(fb_igm(&par, C, w, q2, phi2) == FB_OK, "IGM failed on a DGM pose");
        for (int i = 0; i < 2; i++) {
            CHECK(fabs(remainder(q2[i] - p[i], 2 * M_PI)) < 1e-9, "IGM q%d %g vs %g", i + 1, q2[i], p[i]);
            CHECK(fabs(remainder(phi2[i] - p[2 + i], 2 * M_PI)) < 1e-9, "IGM phi%d", i + 1);
        }
        n_round++;

        /* Jacobian against central differences of Phi */
        double J[2][4];
        fb_constraint_jacobian(&par, p, J);
        for (int j = 0; j < 4; j++) {
            double pp[4] = {p[0], p[1], p[2], p[3]}, pm[4] = {p[0], p[1], p[2], p[3]}, Fp[2], Fm[2];
            pp[j] += 1e-6; pm[j] -= 1e-6;
            fb_constraint(&par, pp, Fp);
            fb_constraint(&par, pm, Fm);
            for (int r = 0; r < 2; r++)
                CHECK(fabs((Fp[r] - Fm[r]) / 2e-6 - J[r][j]) < 1e-8, "J[%d][%d]", r, j);
        }
        /* a consistent velocity, and gamma = (dJ/dt) pd by differences */
        double qd[2] = {urand(-5, 5), urand(-5, 5)}, phid[2];
        CHECK(fb_passive_velocity(&par, p, qd, phid) == FB_OK, "passive velocity failed");
        double pd[4] = {qd[0], qd[1], phid[0], phid[1]};
        for (int r = 0; r < 2; r++) {
            double v = 0;
            for (int j = 0; j < 4; j++) v += J[r][j] * pd[j];
            CHECK(fabs(v) < 1e-12 * (1 + fabs(qd[0]) + fabs(qd[1])), "velocity constraint %g", v);
        }
        double gam[2], Jp[2][4], Jm[2][4], pp[4], pm[4];
        const double e = 1e-6;
        for (int j = 0; j < 4; j++) { pp[j] = p[j] + e * pd[j]; pm[j] = p[j] - e * pd[j]; }
        fb_constraint_gamma(&par, p, pd, gam);
        fb_constraint_jacobian(&par, pp, Jp);
        fb_constraint_jacobian(&par, pm, Jm);
        for (int r = 0; r < 2; r++) {
            double g = 0;
            for (int j = 0; j < 4; j++) g += (Jp[r][j] - Jm[r][j]) / (2 * e) * pd[j];
            CHECK(fabs(g - gam[r]) < 1e-6 * (1 + fabs(g)), "gamma[%d] %g vs %g", r, gam[r], g);
        }
        /* kinetic energy from M against point velocities */
        double T = fb_kinetic_energy(&par, p, pd), Tp = ke_points(&par, p, pd);
        CHECK(fabs(T - Tp) < 1e-7 * (1 + T), "kinetic energy %g vs %g", T, Tp);

        /* h against the Lagrange equations by differences: h = (dM/dt) pd - dT/dp + dV/dp */
        par.tilt = urand(-1.5, 1.5);
        double h[4], Mp[4][4], Mm[4][4];
        fb_bias(&par, p, pd, h);
        fb_mass_matrix(&par, pp, Mp);
        fb_mass_matrix(&par, pm, Mm);
        for (int j = 0; j < 4; j++) {
            double dMpd = 0;
            for (int c = 0; c < 4; c++) dMpd += (Mp[j][c] - Mm[j][c]) / (2 * e) * pd[c];
            double a1[4] = {p[0], p[1], p[2], p[3]}, a2[4] = {p[0], p[1], p[2], p[3]};
            a1[j] += e; a2[j] -= e;
            double dTdp = (fb_kinetic_energy(&par, a1, pd) - fb_kinetic_energy(&par, a2, pd)) / (2 * e);
            double dVdp = (fb_potential_energy(&par, a1) - fb_potential_energy(&par, a2)) / (2 * e);
            double hn = dMpd - dTdp + dVdp;
            CHECK(fabs(hn - h[j]) < 1e-6 * (1 + fabs(hn)), "h[%d] %g vs %g", j, h[j], hn);
        }
        /* inverse dynamics satisfies the equations of motion */
        double qdd[2] = {urand(-50, 50), urand(-50, 50)}, phidd[2], tau[2], lam[2];
        CHECK(fb_passive_acceleration(&par, p, pd, qdd, phidd) == FB_OK, "passive acceleration");
        double pdd[4] = {qdd[0], qdd[1], phidd[0], phidd[1]};
        CHECK(fb_inverse_dynamics(&par, p, pd, pdd, tau, lam) == FB_OK, "inverse dynamics");
        double M[4][4];
        fb_mass_matrix(&par, p, M);
        double Q[4] = {tau[0] - fb_friction(&par, qd[0]), tau[1] - fb_friction(&par, qd[1]), 0, 0};
        for (int r = 0; r < 4; r++) {
            double res = h[r] + J[0][r] * lam[0] + J[1][r] * lam[1] - Q[r];
            for (int c = 0; c < 4; c++) res += M[r][c] * pdd[c];
            CHECK(fabs(res) < 1e-9 * (1 + fabs(tau[0]) + fabs(tau[1])), "EOM row %d residual %g", r, res);
        }
        par.tilt = 0.0;
    }
    CHECK(n_round > 1000, "only %d round trips", n_round);

    /* Unreachable and degenerate poses give error codes, not NaN */
    double C[2] = {0.0, 0.5}, q[2], phi[2];
    CHECK(fb_igm(&par, C, par.working_mode, q, phi) == FB_ERR_UNREACHABLE, "far pose accepted");
    double qn[2] = {NAN, 0.0};
    CHECK(fb_dgm(&par, qn, 1, C, phi) == FB_ERR_NONFINITE, "NaN q accepted");
    double qz[2] = {M_PI / 2, M_PI / 2};
    CHECK(fb_dgm(&par, qz, 2, C, phi) == FB_ERR_BAD_MODE, "assembly mode 2 accepted");

    /* The stretched Type 2 pose on the axis (B1, C, B2 aligned, |B1B2| = 2 l2), with q1 off by
     * one 17-bit encoder count outwards: still the singular pose, not "unreachable"; ten
     * times FB_DGM_STRETCH_TOL further out it is unreachable. */
    {
        const double ys = sqrt(par.l1 * par.l1 - pow(par.l2 - 0.5 * par.d, 2));
        const double qs[2] = {atan2(ys, -(par.l2 - 0.5 * par.d)), atan2(ys, par.l2 - 0.5 * par.d)};
        const double count = 2.0 * M_PI / 131072.0;
        double qq[2] = {qs[0] + count, qs[1]}, Cs[2], phs[2];
        fb_status st = fb_dgm(&par, qq, 1, Cs, phs);
        CHECK(st == FB_OK, "stretched pose one count out: status %d", (int)st);
        CHECK(fabs(fb_kappa(phs)) < 1e-6 && fabs(Cs[0]) < 1e-5 && fabs(Cs[1] - ys) < 1e-5,
              "stretched pose one count out: C = (%g, %g), kappa = %g", Cs[0], Cs[1], fb_kappa(phs));
        /* elbows 10 tolerances too far: move B1 outwards along B2 -> B1 */
        double B1[2], B2[2];
        fb_elbows(&par, qs, B1, B2);
        const double far = 2.0 * par.l2 * 10.0 * FB_DGM_STRETCH_TOL;
        const double A1[2] = {-0.5 * par.d, 0.0};
        const double q_far[2] = {atan2(B1[1] - A1[1], B1[0] - far - A1[0]), qs[1]};
        (void)B2;
        CHECK(fb_dgm(&par, q_far, 1, Cs, phs) == FB_ERR_UNREACHABLE, "elbows 2 l2 (1 + 1e-3) apart accepted");
    }

    check_shared_computations(&par);

    printf("mechanics: %d passed, %d failed\n", checks - failures, failures);
    return failures ? 1 : 0;
}
