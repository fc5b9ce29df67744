/* Unit tests of the controller's models against independent computation:
 * geometric round trips, finite differences of the IGM, numeric Jacobians,
 * brute-force singular vectors, power balance, and the 1/kappa behaviour. */
#include <math.h>
#ifndef M_PI
#define M_PI 3.14159265358979323846 /* not in strict C11 */
#endif
#include <stdlib.h>
#include <string.h>

#include "test_util.h"

static double wrap(double a) { return a - 2.0 * M_PI * floor((a + M_PI) / (2.0 * M_PI)); }

static void test_round_trips(const fb_params *par)
{
    int tested = 0;
    for (int n = 0; n < 20000 && tested < 5000; n++) {
        double q[2] = {tu_urand(-M_PI, M_PI), tu_urand(-M_PI, M_PI)}, C[2], phi[2];
        int a = rand() % 2 ? 1 : -1;
        if (fb_dgm(par, q, a, C, phi) != FB_OK) continue;
        const double p[4] = {q[0], q[1], phi[0], phi[1]};
        if (fbc_type1_clearance(p) < 1e-3 || fabs(fb_kappa(phi)) < 1e-6) continue;
        tested++;
        /* the working mode of this pose: elbow side of the line Ai -> C */
        const int w[2] = {sin(phi[0] - q[0]) < 0 ? 1 : -1, sin(phi[1] - q[1]) < 0 ? 1 : -1};
        double q2[2], phi2[2];
        fb_status st = fb_igm(par, C, w, q2, phi2);
        CHECK(st == FB_OK, "IGM of DGM(q = %g, %g) failed: %s", q[0], q[1], fb_status_text(st));
        for (int i = 0; i < 2; i++) {
            CHECK(fabs(wrap(q2[i] - q[i])) < 1e-9, "IGM(DGM(q))[%d] = %.15g, q = %.15g", i, q2[i], q[i]);
            CHECK(fabs(wrap(phi2[i] - phi[i])) < 1e-9, "phi mismatch leg %d", i);
        }
        /* the assembly mode is the sign of kappa */
        CHECK((fb_kappa(phi) > 0) == (a > 0), "sign(kappa) = %g for assembly mode %d",
              fb_kappa(phi), a);
    }
    CHECK(tested == 5000, "only %d random poses", tested);
    for (int n = 0; n < 2000; n++) {
        double C[2], q[2], phi[2], C2[2], phi2[2];
        tu_random_pose(par, 1e-4, 1e-3, C);
        fb_igm(par, C, par->working_mode, q, phi);
        int a = fb_kappa(phi) > 0 ? 1 : -1;
        CHECK(fb_dgm(par, q, a, C2, phi2) == FB_OK, "DGM failed");
        CHECK(hypot(C2[0] - C[0], C2[1] - C[1]) < 1e-12, "DGM(IGM(C)) != C");
    }
}

static void test_cartesian_state(const fb_params *par)
{
    for (int n = 0; n < 300; n++) {
        double C0[2], Cd[2] = {tu_urand(-1, 1), tu_urand(-1, 1)},
               Cdd[2] = {tu_urand(-20, 20), tu_urand(-20, 20)};
        tu_random_pose(par, 0.05, 0.05, C0);
        double p[4], pd[4], pdd[4];
        CHECK(fbc_state_from_cartesian(par, C0, Cd, Cdd, par->working_mode, p, pd, pdd) == FB_OK,
              "state_from_cartesian failed");
        /* 5-point differences of the IGM along C(t) = C0 + Cd t + Cdd t^2 / 2 */
        const double h = 1e-5;
        double qq[5][2], ph[5][2];
        for (int j = 0; j < 5; j++) {
            const double t = (j - 2) * h;
            const double C[2] = {C0[0] + Cd[0] * t + 0.5 * Cdd[0] * t * t,
                                 C0[1] + Cd[1] * t + 0.5 * Cdd[1] * t * t};
            fb_igm(par, C, par->working_mode, qq[j], ph[j]);
        }
        for (int i = 0; i < 2; i++) {
            double fd[4], an[4] = {pd[i], pd[2 + i], pdd[i], pdd[2 + i]};
            for (int m = 0; m < 2; m++) {
                double f[5];
                for (int j = 0; j < 5; j++) f[j] = m ? ph[j][i] : qq[j][i];
                fd[m] = (-f[4] + 8 * f[3] - 8 * f[1] + f[0]) / (12 * h);
                fd[2 + m] = (-f[4] + 16 * f[3] - 30 * f[2] + 16 * f[1] - f[0]) / (12 * h * h);
            }
            for (int k = 0; k < 4; k++)
                CHECK(fabs(fd[k] - an[k]) < 1e-6 * (1 + fabs(an[k])) + (k >= 2 ? 1e-3 : 0),
                      "rate %d of leg %d: analytic %.9g vs finite difference %.9g", k, i, an[k], fd[k]);
        }
        /* the joint-space route gives the same passive rates */
        double p2[4], pd2[4], pdd2[4];
        int a = fb_kappa(p + 2) > 0 ? 1 : -1;
        CHECK(fbc_state_from_joints(par, p, pd, pdd, a, p2, pd2, pdd2) == FB_OK, "from_joints failed");
        for (int j = 0; j < 4; j++) {
            CHECK(fabs(wrap(p2[j] - p[j])) < 1e-10, "p[%d]", j);
            CHECK(fabs(pd2[j] - pd[j]) < 1e-9 * (1 + fabs(pd[j])), "pd[%d]", j);
            CHECK(fabs(pdd2[j] - pdd[j]) < 1e-8 * (1 + fabs(pdd[j])), "pdd[%d]", j);
        }
    }
    /* a stretched leg is Type 1: an error code, not NaN */
    const double C[2] = {-0.5 * par->d, par->l1 + par->l2}, z[2] = {0, 0};
    double p[4], pd[4], pdd[4];
    fb_status st = fbc_state_from_cartesian(par, C, z, z, par->working_mode, p, pd, pdd);
    CHECK(st == FB_ERR_SINGULAR || st == FB_ERR_UNREACHABLE, "Type 1 pose gave %d", st);
    const double far[2] = {1.0, 1.0};
    CHECK(fbc_state_from_cartesian(par, far, z, z, par->working_mode, p, pd, pdd) ==
          FB_ERR_UNREACHABLE, "unreachable pose accepted");
    const double nan2[2] = {NAN, 0.0};
    CHECK(fbc_state_from_cartesian(par, nan2, z, z, par->working_mode, p, pd, pdd) ==
          FB_ERR_NONFINITE, "NaN pose accepted");
    CHECK(fbc_state_from_joints(par, z, nan2, z, 1, p, pd, pdd) == FB_ERR_NONFINITE, "NaN qd accepted");
}

/* Closure of leg i: |C - B_i(q)|^2 - l2^2 (zero on the manifold). */
static double closure(const fb_params *par, int i, const double C[2], const double q[2])
{
    double B1[2], B2[2];
    fb_elbows(par, q, B1, B2);
    const double *B = i ? B2 : B1;
    return pow(C[0] - B[0], 2) + pow(C[1] - B[1], 2) - par->l2 * par->l2;
}

static void test_first_order(const fb_params *par)
{
    for (int n = 0; n < 300; n++) {
        double C[2], q[2], phi[2];
        tu_random_pose(par, 0.05, 0.05, C);
        fb_igm(par, C, par->working_mode, q, phi);
        const double p[4] = {q[0], q[1], phi[0], phi[1]};
        const int a = fb_kappa(phi) > 0 ? 1 : -1;
        double A[2][2], b[2], Jn[2][2];
        fbc_first_order(par, p, A, b);
        /* numeric Jacobian dC/dq of the DGM */
        const double h = 1e-5;
        for (int j = 0; j < 2; j++) {
            double Cs[4][2], f[2];
            for (int m = 0; m < 4; m++) {
                double qs[2] = {q[0], q[1]};
                qs[j] += (m < 2 ? m - 2 : m - 1) * h; /* -2h, -h, +h, +2h */
                fb_dgm(par, qs, a, Cs[m], f);
            }
            for (int r = 0; r < 2; r++)
                Jn[r][j] = (Cs[0][r] - 8 * Cs[1][r] + 8 * Cs[2][r] - Cs[3][r]) / (12 * h);
        }
        /* A dC/dq = B, and B is diagonal */
        for (int r = 0; r < 2; r++)
            for (int c = 0; c < 2; c++) {
                const double AJ = A[r][0] * Jn[0][c] + A[r][1] * Jn[1][c];
                const double Bv = r == c ? b[r] : 0.0;
                CHECK(fabs(AJ - Bv) < 1e-7 * par->l1 * par->l2, "A J[%d][%d] = %g, B = %g", r, c, AJ, Bv);
            }
        /* A and B as numeric Jacobians of the leg closures f_i = |C - B_i(q)|^2 - l2^2:
         * df/dC = 2 A, df/dq = -2 B (B diagonal: leg i depends on q_i only) */
        for (int i = 0; i < 2; i++)
            for (int j = 0; j < 2; j++) {
                double Cp[2] = {C[0], C[1]}, Cm[2] = {C[0], C[1]}, qp[2] = {q[0], q[1]},
                       qm[2] = {q[0], q[1]};
                Cp[j] += h; Cm[j] -= h; qp[j] += h; qm[j] -= h;
                const double dfdC = (closure(par, i, Cp, q) - closure(par, i, Cm, q)) / (2 * h);
                const double dfdq = (closure(par, i, C, qp) - closure(par, i, C, qm)) / (2 * h);
                const double Bij = i == j ? b[i] : 0.0;
                CHECK(fabs(0.5 * dfdC - A[i][j]) < 1e-9, "A[%d][%d] = %g, numeric %g", i, j, A[i][j],
                      0.5 * dfdC);
                CHECK(fabs(-0.5 * dfdq - Bij) < 1e-9, "B[%d][%d] = %g, numeric %g", i, j, Bij, -0.5 * dfdq);
            }
        /* det A = l2^2 sin(phi2 - phi1) (METHOD.md section 2) */
        const double detA = A[0][0] * A[1][1] - A[0][1] * A[1][0];
        CHECK(fabs(detA - par->l2 * par->l2 * fb_kappa(phi)) < 1e-15, "det A = %g", detA);
        /* clearances by hand from the points */
        double B1[2], B2[2];
        fb_elbows(par, q, B1, B2);
        CHECK(fabs(fbc_b1b2_distance(par, q) - sqrt(pow(B2[0] - B1[0], 2) + pow(B2[1] - B1[1], 2)))
              < 1e-15, "b1b2 distance");
        double s1 = ((B1[0] + 0.5 * par->d) * (C[1] - B1[1]) - B1[1] * (C[0] - B1[0])) /
                    (par->l1 * par->l2);
        double s2 = ((B2[0] - 0.5 * par->d) * (C[1] - B2[1]) - B2[1] * (C[0] - B2[0])) /
                    (par->l1 * par->l2);
        CHECK(fabs(fbc_type1_clearance(p) - fmin(fabs(s1), fabs(s2))) < 1e-9, "type 1 clearance %g vs %g",
              fbc_type1_clearance(p), fmin(fabs(s1), fabs(s2)));
    }
}

/* smallest singular vector of Phi_phi by brute force over the unit circle */
static void brute_null(const fb_params *par, const double p[4], double z[2])
{
    double J[2][4], best = INFINITY, th_best = 0;
    fb_constraint_jacobian(par, p, J);
    for (int pass = 0; pass < 3; pass++) {
        const double span = pass == 0 ? M_PI : 1e-3 / pow(1e3, pass - 1), c0 = pass ? th_best : 0;
        for (int k = 0; k <= 20000; k++) {
            const double th = c0 + span * (2.0 * k / 20000 - 1.0);
            const double u = cos(th), v = sin(th);
            const double r = hypot(J[0][2] * u + J[0][3] * v, J[1][2] * u + J[1][3] * v);
            if (r < best) { best = r; th_best = th; }
        }
    }
    z[0] = cos(th_best);
    z[1] = sin(th_best);
}

static void test_singular_geometry(const fb_params *par)
{
    for (int n = 0; n < 50; n++) {
        double C[2], q[2], phi[2], z[2], zb[2];
        tu_random_pose(par, 0.01, 0.05, C);
        fb_igm(par, C, par->working_mode, q, phi);
        const double p[4] = {q[0], q[1], phi[0], phi[1]};
        fbc_null_vector(par, p, z);
        brute_null(par, p, zb);
        CHECK(fabs(hypot(z[0], z[1]) - 1) < 1e-12, "z not unit");
        CHECK(fabs(fabs(z[0] * zb[0] + z[1] * zb[1]) - 1) < 1e-8, "z = (%g, %g) vs brute (%g, %g)",
              z[0], z[1], zb[0], zb[1]);
        CHECK(z[0] - z[1] >= 0, "sign convention");
    }
    double Cs[2];
    CHECK(tu_singular_point(par, 0.0, 0.05, 0.15, Cs) == 0, "no Type 2 point on x = 0");
    double q[2], phi[2], A[2][2], b[2], ts[2], z[2], J[2][4];
    fb_igm(par, Cs, par->working_mode, q, phi);
    const double p[4] = {q[0], q[1], phi[0], phi[1]};
    CHECK(fabs(fb_kappa(phi)) < 1e-12, "bisection kappa = %g", fb_kappa(phi));
    fbc_first_order(par, p, A, b);
    fbc_singular_direction(p, ts);
    /* A t_s = 0 at Type 2: the actuators cannot see motion along t_s */
    CHECK(hypot(A[0][0] * ts[0] + A[0][1] * ts[1], A[1][0] * ts[0] + A[1][1] * ts[1]) < 1e-12,
          "A t_s != 0 at Type 2");
    /* ... so moving C along t_s changes q only to second order */
    for (double e = 1e-3; e > 1e-6; e /= 10) {
        const double Ce[2] = {Cs[0] + e * ts[0], Cs[1] + e * ts[1]};
        double qe[2], fe[2];
        fb_igm(par, Ce, par->working_mode, qe, fe);
        const double dq = hypot(qe[0] - q[0], qe[1] - q[1]);
        CHECK(dq < 50 * e * e / par->l1, "q moved %g for |dC| = %g along t_s", dq, e);
    }
    fbc_null_vector(par, p, z);
    fb_constraint_jacobian(par, p, J);
    CHECK(hypot(J[0][2] * z[0] + J[0][3] * z[1], J[1][2] * z[0] + J[1][3] * z[1]) < 1e-12,
          "Phi_phi z != 0 at Type 2");
}

/* Power balance of the full model: (tau - friction) . qd = d(T + V)/dt along motions. */
static void test_full_model_power(fb_params par)
{
    par.tilt = 0.4; /* gravity in the plane too */
    for (int n = 0; n < 300; n++) {
        double C0[2], Cd[2] = {tu_urand(-1, 1), tu_urand(-1, 1)},
               Cdd[2] = {tu_urand(-20, 20), tu_urand(-20, 20)};
        tu_random_pose(&par, 0.1, 0.05, C0);
        double p[4], pd[4], pdd[4], tau[2], E[4];
        fbc_state_from_cartesian(&par, C0, Cd, Cdd, par.working_mode, p, pd, pdd);
        CHECK(fbc_tau_full(&par, p, pd, pdd, tau) == FB_OK, "full model failed");
        const double h = 3e-6;
        for (int j = 0; j < 4; j++) {
            const double t = (j < 2 ? j - 2 : j - 1) * h; /* -2h, -h, +h, +2h */
            const double C[2] = {C0[0] + Cd[0] * t + 0.5 * Cdd[0] * t * t,
                                 C0[1] + Cd[1] * t + 0.5 * Cdd[1] * t * t};
            const double V[2] = {Cd[0] + Cdd[0] * t, Cd[1] + Cdd[1] * t};
            double pp[4], ppd[4], ppdd[4];
            fbc_state_from_cartesian(&par, C, V, Cdd, par.working_mode, pp, ppd, ppdd);
            E[j] = fb_kinetic_energy(&par, pp, ppd) + fb_potential_energy(&par, pp);
        }
        const double dE = (E[0] - 8 * E[1] + 8 * E[2] - E[3]) / (12 * h);
        double P = 0;
        for (int i = 0; i < 2; i++) P += (tau[i] - fb_friction(&par, pd[i])) * pd[i];
        CHECK(fabs(P - dE) < 1e-6 * (1 + fabs(dE)), "power %.10g vs dE/dt %.10g", P, dE);
        /* criterion = z^T W_phi = -(Phi_phi z) . lambda away from Type 2 */
        double lam[2], J[2][4], z[2], tau2[2];
        fb_inverse_dynamics(&par, p, pd, pdd, tau2, lam);
        fb_constraint_jacobian(&par, p, J);
        fbc_null_vector(&par, p, z);
        const double Pz[2] = {J[0][2] * z[0] + J[0][3] * z[1], J[1][2] * z[0] + J[1][3] * z[1]};
        const double crit = fbc_criterion(&par, p, pd, pdd);
        CHECK(fabs(crit + Pz[0] * lam[0] + Pz[1] * lam[1]) < 1e-9 * (1 + fabs(crit)),
              "criterion %g vs -(Phi_phi z).lambda %g", crit, -(Pz[0] * lam[0] + Pz[1] * lam[1]));
    }
}

/* With the distal mass at the elbow, no distal inertia and no payload the full
 * model has nothing degenerate: it must equal the simplified model. */
static void test_simplified_model(fb_params par)
{
    par.tilt = 0.7;
    par.s2 = 0.0; par.I2 = 0.0; par.mp = 0.0;
    for (int n = 0; n < 300; n++) {
        double C0[2], Cd[2] = {tu_urand(-1, 1), tu_urand(-1, 1)},
               Cdd[2] = {tu_urand(-20, 20), tu_urand(-20, 20)};
        tu_random_pose(&par, 0.05, 0.05, C0);
        double p[4], pd[4], pdd[4], tf[2], ts[2];
        fbc_state_from_cartesian(&par, C0, Cd, Cdd, par.working_mode, p, pd, pdd);
        fbc_tau_full(&par, p, pd, pdd, tf);
        fbc_tau_simplified(&par, p, pd, pdd, ts);
        for (int i = 0; i < 2; i++)
            CHECK(fabs(tf[i] - ts[i]) < 1e-10 * (1 + fabs(tf[i])), "full %g vs simplified %g", tf[i], ts[i]);
    }
}

/* Motion through the Type 2 point Cs along t_s at speed v with acceleration a:
 * torque and kappa at time t. */
static void crossing_motion(const fb_params *par, const double Cs[2], const double ts[2], double v,
                            const double a[2], double t, double tau[2], double *kappa, double *crit)
{
    const double C[2] = {Cs[0] + v * ts[0] * t + 0.5 * a[0] * t * t,
                         Cs[1] + v * ts[1] * t + 0.5 * a[1] * t * t};
    const double Cd[2] = {v * ts[0] + a[0] * t, v * ts[1] + a[1] * t};
    double p[4], pd[4], pdd[4];
    fbc_state_from_cartesian(par, C, Cd, a, par->working_mode, p, pd, pdd);
    *kappa = fb_kappa(p + 2);
    *crit = fbc_criterion(par, p, pd, pdd);
    if (fbc_tau_full(par, p, pd, pdd, tau) != FB_OK) tau[0] = tau[1] = INFINITY;
}

static void test_criterion(const fb_params *par)
{
    const double xs[3] = {0.0, 0.02, -0.03};
    for (int k = 0; k < 3; k++) {
        double Cs[2], q[2], phi[2], ts[2], tau[2], kap, c0, cx, cy;
        CHECK(tu_singular_point(par, xs[k], 0.05, 0.15, Cs) == 0, "no Type 2 point at x = %g", xs[k]);
        fb_igm(par, Cs, par->working_mode, q, phi);
        const double p[4] = {q[0], q[1], phi[0], phi[1]};
        fbc_singular_direction(p, ts);
        const double v = 0.5, zero[2] = {0, 0}, ex[2] = {1, 0}, ey[2] = {0, 1};
        /* the criterion at the crossing is affine in the acceleration of C */
        crossing_motion(par, Cs, ts, v, zero, 0.0, tau, &kap, &c0);
        crossing_motion(par, Cs, ts, v, ex, 0.0, tau, &kap, &cx);
        crossing_motion(par, Cs, ts, v, ey, 0.0, tau, &kap, &cy);
        const double gx = cx - c0, gy = cy - c0, g2 = gx * gx + gy * gy;
        const double a[2] = {-c0 * gx / g2, -c0 * gy / g2};
        double cm;
        crossing_motion(par, Cs, ts, v, a, 0.0, tau, &kap, &cm);
        CHECK(fabs(c0) > 1e-4, "constant-velocity crossing meets the criterion (%g)?", c0);
        CHECK(fabs(cm) < 1e-12, "criterion after correction = %g", cm);
        /* Only the acceleration along t_s (transverse to the Type 2 locus) enters:
         * the links carry forces along u1. With distal inertia, 0.5 m/s needs a
         * nonzero one (METHOD.md); with a massless-link robot, zero acceleration. */
        const double a_ts = a[0] * ts[0] + a[1] * ts[1], a_u = fabs(a[0] * ts[1] - a[1] * ts[0]);
        CHECK(fabs(a_ts) > 0.01 && a_u < 0.05 * fabs(a_ts), "acceleration along t_s %g, along u1 %g",
              a_ts, a_u);
        fb_params pm = *par;
        pm.m2 = 0.0; pm.I2 = 0.0; pm.s2 = 0.0;
        crossing_motion(&pm, Cs, ts, v, zero, 0.0, tau, &kap, &cm);
        CHECK(fabs(cm) < 1e-12, "massless links: constant-velocity crossing gives %g", cm);
        if (k == 0)
            printf("criterion at C = (%g, %g), v = %g m/s along t_s: z^T W_phi = %g N.m at a = 0; "
                   "met with a = %g m/s^2 along t_s (%g across)\n", Cs[0], Cs[1], v, c0, a_ts, a_u);
        /* violating: tau ~ 1/kappa; meeting: bounded */
        double prod_prev = 0, tmax_meet = 0, tau_ref = 0;
        for (int e = 3; e <= 7; e++) {
            const double t = pow(10.0, -e);
            double tv[2], tm[2], kv, km, cc;
            crossing_motion(par, Cs, ts, v, zero, t, tv, &kv, &cc);
            crossing_motion(par, Cs, ts, v, a, t, tm, &km, &cc);
            const double prod = fabs(tv[0]) * fabs(kv);
            if (e >= 5)
                CHECK(fabs(prod - prod_prev) < 0.02 * prod_prev && prod > 1e-5,
                      "violating: |tau| |kappa| = %g at t = %g (previous %g)", prod, t, prod_prev);
            prod_prev = prod;
            if (e == 3) tau_ref = fmax(fabs(tm[0]), fabs(tm[1]));
            tmax_meet = fmax(tmax_meet, fmax(fabs(tm[0]), fabs(tm[1])));
            if (k == 0)
                printf("  t = %.0e s: kappa = %.3e, violating |tau1| = %.4g N.m, meeting |tau1| = "
                       "%.4g N.m\n", t, kv, fabs(tv[0]), fabs(tm[0]));
        }
        CHECK(tmax_meet < 1.5 * tau_ref + 1e-3, "meeting: torque grows to %g (at 1 ms: %g)", tmax_meet,
              tau_ref);
    }
}


/* Forward dynamics: inverse dynamics of its result gives the torque back; the
 * constraint holds at acceleration level; regular at a Type 2 singularity. */
static void test_forward_dynamics(fb_params par)
{
    par.tilt = 0.3;
    for (int n = 0; n < 300; n++) {
        double C0[2], Cd[2] = {tu_urand(-1, 1), tu_urand(-1, 1)}, zero[2] = {0, 0};
        tu_random_pose(&par, 0.05, 0.05, C0);
        double p[4], pd[4], pdd[4], fd[4], tau[2] = {tu_urand(-1, 1), tu_urand(-1, 1)}, tb[2], J[2][4], g[2];
        fbc_state_from_cartesian(&par, C0, Cd, zero, par.working_mode, p, pd, pdd);
        CHECK(fbc_forward_dynamics(&par, p, pd, tau, fd, NULL) == FB_OK, "forward dynamics failed");
        fbc_tau_full(&par, p, pd, fd, tb);
        for (int i = 0; i < 2; i++)
            CHECK(fabs(tb[i] - tau[i]) < 1e-9 * (1 + fabs(tau[i])) / fabs(fb_kappa(p + 2)),
                  "ID(FD(tau)) = %g, tau = %g", tb[i], tau[i]);
        fb_constraint_jacobian(&par, p, J);
        fb_constraint_gamma(&par, p, pd, g);
        for (int r = 0; r < 2; r++) {
            double a = g[r];
            for (int c = 0; c < 4; c++) a += J[r][c] * fd[c];
            CHECK(fabs(a) < 1e-9, "Phi_p pdd + gamma = %g", a);
        }
    }
    double Cs[2], q[2], phi[2], pdd[4], lam[2];
    tu_singular_point(&par, 0.0, 0.05, 0.15, Cs);
    fb_igm(&par, Cs, par.working_mode, q, phi);
    const double p[4] = {q[0], q[1], phi[0], phi[1]}, pd[4] = {1, -1, 0.5, -0.5}, tau[2] = {0.1, 0.2};
    CHECK(fbc_forward_dynamics(&par, p, pd, tau, pdd, lam) == FB_OK && isfinite(pdd[2]) && isfinite(lam[1]),
          "forward dynamics not regular at Type 2");
    const double bad[2] = {NAN, 0};
    CHECK(fbc_forward_dynamics(&par, p, pd, bad, pdd, lam) == FB_ERR_NONFINITE, "NaN torque accepted");
}

/* Infinity-norm condition number of the KKT matrix [M J^T; J 0] at p and the norm of its
 * inverse (Gauss-Jordan with partial pivoting); -1 if singular. */
static double kkt_condition(const fb_params *par, const double p[4], double *inv_norm)
{
    double M[4][4], J[2][4], A[6][12] = {{0}}, nA = 0.0, nI = 0.0;
    *inv_norm = NAN;
    fb_mass_matrix(par, p, M);
    fb_constraint_jacobian(par, p, J);
    for (int r = 0; r < 4; r++)
        for (int c = 0; c < 4; c++) A[r][c] = M[r][c];
    for (int r = 0; r < 4; r++)
        for (int k = 0; k < 2; k++) A[r][4 + k] = A[4 + k][r] = J[k][r];
    for (int r = 0; r < 6; r++) {
        double row = 0.0;
        for (int c = 0; c < 6; c++) row += fabs(A[r][c]);
        nA = fmax(nA, row);
        A[r][6 + r] = 1.0;
    }
    for (int c = 0; c < 6; c++) {
        int piv = c;
        for (int r = c + 1; r < 6; r++)
            if (fabs(A[r][c]) > fabs(A[piv][c])) piv = r;
        if (A[piv][c] == 0.0) return -1.0;
        for (int k = 0; k < 12; k++) { double t = A[c][k]; A[c][k] = A[piv][k]; A[piv][k] = t; }
        const double d = A[c][c];
        for (int k = 0; k < 12; k++) A[c][k] /= d;
        for (int r = 0; r < 6; r++)
            if (r != c) {
                const double f = A[r][c];
                for (int k = 0; k < 12; k++) A[r][k] -= f * A[c][k];
            }
    }
    for (int r = 0; r < 6; r++) {
        double row = 0.0;
        for (int c = 0; c < 6; c++) row += fabs(A[r][6 + c]);
        nI = fmax(nI, row);
    }
    *inv_norm = nI;
    return nA * nI;
}

/* fbc_forward_dynamics_sensitivity against a central difference of fbc_forward_dynamics in
 * the torque, at random poses of both assembly modes, far from (|kappa| > 0.3) and near
 * (|kappa| < 0.01, down to the stretched pose) the Type 2 singularity, random rates and
 * torques. The central difference's truncation error is h^2/6 times the third derivative in
 * tau: 0, qdd is affine in tau (the second difference, checked against the same bound, is
 * rounding only). What is left is rounding: each 6x6 solve (x = [pdd; lambda], Gaussian
 * elimination) has a relative error within 3n u kappa_inf(K) (n = 6, growth taken as 1), so
 * the difference of two divided by 2h errs by at most 18 u kappa (|x+| + |x-|) / 2h, and the
 * sensitivity column (the solution for a unit torque, |x| <= |K^-1|) by 18 u kappa |K^-1|:
 * the tolerance is their sum. A wrong sensitivity (the torque on a wrong joint, the
 * constraint dropped, a sign) misses by orders of magnitude; a transposed one cannot be told
 * apart: the block is symmetric (the KKT matrix is), also checked. pdd and lambda have
 * fbc_forward_dynamics' bits. */
static void test_forward_dynamics_sensitivity(fb_params par)
{
    par.tilt = 0.3;
    const double u = 0x1p-53, h = 0.5; /* N.m: exact for any h (affine); a large h divides the rounding */
    int far[2] = {0, 0}, near[2] = {0, 0};
    double worst = 0.0, kmax = 0.0; /* largest error / tolerance, largest condition number */
    for (int n = 0; n < 4000; n++) {
        double C[2], q[2], phi[2];
        const int is_near = n % 2;
        if (is_near) {
            if (tu_singular_point(&par, tu_urand(-0.05, 0.05), 0.05, 0.15, C) != 0) continue;
            if (fb_igm(&par, C, par.working_mode, q, phi) != FB_OK) continue;
            const double dq = pow(10.0, tu_urand(-9, -3)); /* from the stretched pose outwards */
            q[0] += tu_urand(-dq, dq);
            q[1] += tu_urand(-dq, dq);
        } else {
            tu_random_pose(&par, 0.3, 0.05, C);
            fb_igm(&par, C, par.working_mode, q, phi);
        }
        for (int a = -1; a <= 1; a += 2) {
            if (fb_dgm(&par, q, a, C, phi) != FB_OK) continue;
            const double p[4] = {q[0], q[1], phi[0], phi[1]};
            const double ak = fabs(fb_kappa(phi));
            if (is_near ? ak >= 0.01 : ak <= 0.3) continue;
            const double pd[4] = {tu_urand(-2, 2), tu_urand(-2, 2), tu_urand(-2, 2), tu_urand(-2, 2)};
            const double tau[2] = {tu_urand(-1, 1), tu_urand(-1, 1)};
            double S[2][2], pdd[4], lam[2], pdd0[4], lam0[2], inv;
            CHECK(fbc_forward_dynamics_sensitivity(&par, p, pd, tau, pdd, lam, S) == FB_OK &&
                  fbc_forward_dynamics(&par, p, pd, tau, pdd0, lam0) == FB_OK, "solve failed");
            CHECK(memcmp(pdd, pdd0, sizeof pdd) == 0 && memcmp(lam, lam0, sizeof lam) == 0,
                  "pdd / lambda not fbc_forward_dynamics' bits");
            const double kap = kkt_condition(&par, p, &inv), e = 18 * u * kap;
            kmax = fmax(kmax, kap);
            for (int j = 0; j < 2; j++) {
                double tp[2] = {tau[0], tau[1]}, tm[2] = {tau[0], tau[1]}, fp[4], fm[4], lp[2], lm[2];
                tp[j] += h;
                tm[j] -= h;
                fbc_forward_dynamics(&par, p, pd, tp, fp, lp);
                fbc_forward_dynamics(&par, p, pd, tm, fm, lm);
                double xp = fmax(fabs(lp[0]), fabs(lp[1])), xm = fmax(fabs(lm[0]), fabs(lm[1]));
                double x0 = fmax(fabs(lam0[0]), fabs(lam0[1]));
                for (int r = 0; r < 4; r++) {
                    xp = fmax(xp, fabs(fp[r]));
                    xm = fmax(xm, fabs(fm[r]));
                    x0 = fmax(x0, fabs(pdd0[r]));
                }
                const double tol = e * ((xp + xm) / (2 * h) + inv);
                for (int i = 0; i < 2; i++) {
                    const double cd = (fp[i] - fm[i]) / (2 * h);
                    const double second = fabs(fp[i] - 2 * pdd0[i] + fm[i]);
                    CHECK(second <= e * (xp + 2 * x0 + xm), "not affine in tau: second difference "
                          "%g at kappa %+g", second, fb_kappa(phi));
                    CHECK(fabs(S[i][j] - cd) <= tol, "d qdd%d / d tau%d = %.17g, central "
                          "difference %.17g (tolerance %g) at kappa %+g", i + 1, j + 1, S[i][j],
                          cd, tol, fb_kappa(phi));
                    worst = fmax(worst, fabs(S[i][j] - cd) / tol);
                }
            }
            CHECK(fabs(S[0][1] - S[1][0]) <= 2 * e * inv, "not symmetric: %.17g, %.17g", S[0][1],
                  S[1][0]);
            (is_near ? near : far)[a > 0]++;
        }
    }
    CHECK(far[0] >= 500 && far[1] >= 500 && near[0] >= 500 && near[1] >= 500,
          "poses: far %d / %d, near %d / %d (modes -1 / +1)", far[0], far[1], near[0], near[1]);
    printf("forward dynamics sensitivity: poses far %d / %d, near %d / %d; worst error / tolerance "
           "%.3g, largest KKT condition number %.3g\n", far[0], far[1], near[0], near[1], worst, kmax);
}

int main(void)
{
    srand(12345);
    const fb_params par = fb_params_default();
    test_round_trips(&par);
    test_cartesian_state(&par);
    test_first_order(&par);
    test_singular_geometry(&par);
    test_full_model_power(par);
    test_simplified_model(par);
    test_criterion(&par);
    test_forward_dynamics(par);
    test_forward_dynamics_sensitivity(par);
    return tu_report("test_models");
}
