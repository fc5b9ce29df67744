/* C unit tests of the FiveBar model internals: consistent initialization, the analytic /
 * finite-difference iteration matrix against a central difference of the residual, and
 * the small dense linear solver. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include <nvector/nvector_serial.h>
#include <sunmatrix/sunmatrix_dense.h>

#include "fivebar_model.h"
#include "small_dense_ls.h"

static int failures;
#define EXPECT(cond, ...)                                     \
    do {                                                      \
        if (!(cond)) {                                        \
            printf("FAIL line %d: ", __LINE__);               \
            printf(__VA_ARGS__);                              \
            printf("\n");                                     \
            failures++;                                       \
        }                                                     \
    } while (0)

static void consistent_state_has_zero_residual(void)
{
    fb_params par = fb_params_default();
    par.tilt = 0.7; /* gravity terms too */
    double q0[2] = {1.8472594687358428, 1.2943331848539505}, qd0[2] = {0.7, -0.4};
    const fb_loads ta = {{0.1, -0.05}, {0.3, -0.2}};
    double y[12], yp[12], r[12];
    char msg[256];
    EXPECT(fb_plant_consistent_state(&par, q0, qd0, 1, &ta, y, yp, msg, sizeof msg) == 0, "%s", msg);
    fb_plant_residual(&par, &ta, y, yp, r);
    double worst = 0.0;
    for (int i = 0; i < 12; i++) worst = fmax(worst, fabs(r[i]));
    EXPECT(worst < 1e-12, "residual at the consistent state = %g", worst);
    EXPECT(yp[4] != 0.0 && y[8] != 0.0, "accelerations and multipliers must be computed");
    /* unreachable pose: a clear message naming q0 */
    double far[2] = {3.14159, 0.0};
    EXPECT(fb_plant_consistent_state(&par, far, qd0, 1, &ta, y, yp, msg, sizeof msg) == -1, "far pose");
    EXPECT(strstr(msg, "q0[1] = 3.14159") && strstr(msg, "does not exist"), "message: %s", msg);
}

static void jacobian_matches_finite_differences(void)
{
    fb_params par = fb_params_default();
    par.tilt = 0.3;
    double q0[2] = {1.9, 1.25}, qd0[2] = {1.3, -0.6};
    const fb_loads ta = {{0.02, 0.01}, {-0.4, 0.25}};
    double y[12], yp[12], J[12][12], r1[12], r0[12];
    char msg[256];
    EXPECT(fb_plant_consistent_state(&par, q0, qd0, 1, &ta, y, yp, msg, sizeof msg) == 0, "%s", msg);
    y[10] = 0.3; y[11] = -0.2; /* mu off zero so its terms are checked too */
    y[8] += 0.1;
    const double cj = 1234.5;
    fb_plant_jacobian(&par, &ta, y, yp, cj, J);
    double worst = 0.0;
    for (int j = 0; j < 12; j++) {
        double yy[12], yyp[12];
        const double h = 1e-6 * fmax(1.0, fabs(y[j]));
        memcpy(yy, y, sizeof yy);
        memcpy(yyp, yp, sizeof yyp);
        yy[j] += h;
        yyp[j] += cj * h; /* the iteration matrix is dF/dy + cj dF/dyp */
        fb_plant_residual(&par, &ta, yy, yyp, r1);
        yy[j] -= 2 * h;
        yyp[j] -= 2 * cj * h;
        fb_plant_residual(&par, &ta, yy, yyp, r0);
        for (int i = 0; i < 12; i++) {
            double fd = (r1[i] - r0[i]) / (2 * h);
            double err = fabs(fd - J[i][j]) / (1.0 + fabs(fd));
            if (err > worst) worst = err;
        }
    }
    EXPECT(worst < 1e-5, "iteration matrix vs central differences: relative error %g", worst);
}

/* Solve A x = b (n = 6) by Gaussian elimination with partial pivoting (reference only). */
static int solve6(double A[6][6], double b[6])
{
    for (int c = 0; c < 6; c++) {
        int piv = c;
        for (int r = c + 1; r < 6; r++)
            if (fabs(A[r][c]) > fabs(A[piv][c])) piv = r;
        if (!(fabs(A[piv][c]) > 0.0)) return -1;
        for (int k = 0; k < 6; k++) { double t = A[c][k]; A[c][k] = A[piv][k]; A[piv][k] = t; }
        double t = b[c]; b[c] = b[piv]; b[piv] = t;
        for (int r = c + 1; r < 6; r++) {
            double f = A[r][c] / A[c][c];
            for (int k = c; k < 6; k++) A[r][k] -= f * A[c][k];
            b[r] -= f * b[c];
        }
    }
    for (int r = 5; r >= 0; r--) {
        for (int k = r + 1; k < 6; k++) b[r] -= A[r][k] * b[k];
        b[r] /= A[r][r];
    }
    return 0;
}

/* The closed-form accelerations (block M, Schur complement on the constraints, one trig per
 * pose) equal a dense KKT solve built from mechanics/ (M, h, Phi_p, gamma), with the external
 * force mapped by a central difference of C(p) (fb_end_effector), also at a Type 2 pose. */
static void closed_form_matches_dense_kkt(void)
{
    fb_params par = fb_params_default();
    par.tilt = 0.4;
    const double poses[2][4] = {{1.9, 1.25, 0.0, 0.0}, {1.8472594687358428, 1.2943331848539505, 0, 0}};
    for (int k = 0; k < 3; k++) {
        double p[4], C[2], phi[2];
        if (k < 2) {
            memcpy(p, poses[k], sizeof p);
            EXPECT(fb_dgm(&par, p, 1, C, phi) == FB_OK, "dgm");
            p[2] = phi[0];
            p[3] = phi[1];
        } else { /* Type 2 (kappa = 0, phi1 = phi2): the equations hold off the loop too */
            p[0] = 2.2; p[1] = 1.0; p[2] = 0.3; p[3] = 0.3;
        }
        const double v[4] = {0.7, -1.1, 0.4, -0.3};
        const fb_loads ld = {{0.03, -0.02}, {0.5, -0.8}};
        fb_trig t;
        double a[4], lam[2];
        fb_eq_trig(p, &t);
        EXPECT(fb_eq_accel(&par, &ld, &t, v, a, lam) == 0, "closed form failed, pose %d", k);
        double M[4][4], h[4], J[2][4], g[2], K[6][6] = {{0}}, b[6];
        fb_mass_matrix(&par, p, M);
        fb_bias(&par, p, v, h);
        fb_constraint_jacobian(&par, p, J);
        fb_constraint_gamma(&par, p, v, g);
        double JC[2][4] = {{0}}; /* dC/dp by central differences (C through leg 1) */
        for (int j = 0; j < 4; j++) {
            double pp[4], Cp[2], Cm[2];
            memcpy(pp, p, sizeof pp);
            pp[j] += 1e-6;
            fb_end_effector(&par, pp, Cp);
            pp[j] -= 2e-6;
            fb_end_effector(&par, pp, Cm);
            for (int r = 0; r < 2; r++) JC[r][j] = (Cp[r] - Cm[r]) / 2e-6;
        }
        for (int i = 0; i < 4; i++) {
            for (int c = 0; c < 4; c++) K[i][c] = M[i][c];
            K[i][4] = K[4][i] = J[0][i];
            K[i][5] = K[5][i] = J[1][i];
            b[i] = (i < 2 ? ld.tau[i] - fb_friction(&par, v[i]) : 0.0) - h[i] + JC[0][i] * ld.fext[0] +
                   JC[1][i] * ld.fext[1];
        }
        b[4] = -g[0];
        b[5] = -g[1];
        EXPECT(solve6(K, b) == 0, "dense KKT singular, pose %d", k);
        double worst = 0.0;
        for (int i = 0; i < 4; i++) worst = fmax(worst, fabs(a[i] - b[i]) / (1.0 + fabs(b[i])));
        for (int i = 0; i < 2; i++) worst = fmax(worst, fabs(lam[i] - b[4 + i]) / (1.0 + fabs(b[4 + i])));
        EXPECT(worst < 1e-8, "pose %d: closed form vs dense KKT, relative error %g", k, worst);
        /* the outputs' trig-based forms against mechanics/ */
        double Phi[2], Phi_m[2], T, V, rv[2];
        fb_eq_constraint(&par, &t, Phi);
        fb_constraint(&par, p, Phi_m);
        fb_eq_energy(&par, &t, v, &T, &V);
        fb_eq_velocity_residual(&par, &t, v, rv);
        double rv_m[2] = {0, 0};
        for (int i = 0; i < 4; i++) {
            rv_m[0] += J[0][i] * v[i];
            rv_m[1] += J[1][i] * v[i];
        }
        EXPECT(fabs(Phi[0] - Phi_m[0]) < 1e-15 && fabs(Phi[1] - Phi_m[1]) < 1e-15, "constraint, pose %d", k);
        EXPECT(fabs(rv[0] - rv_m[0]) < 1e-14 && fabs(rv[1] - rv_m[1]) < 1e-14, "velocity residual, pose %d", k);
        EXPECT(fabs(T - fb_kinetic_energy(&par, p, v)) < 1e-14 * (1 + T), "kinetic energy, pose %d", k);
        EXPECT(fabs(V - fb_potential_energy(&par, p)) < 1e-14 * (1 + fabs(V)), "potential energy, pose %d", k);
        EXPECT(fabs(V) > 0 && T > 0, "energies non-trivial");
        EXPECT(fabs(ld.fext[0]) > 0 && fabs(a[0]) > 0, "a non-trivial case");
    }
}

/* The addition-formula trig near a known pose equals libm's within a few ulp, near and far. */
static void trig_near_matches_libm(void)
{
    const double p0[4] = {1.9, -2.7, 0.3, 3.1};
    fb_trig t0, t, ref;
    fb_eq_trig(p0, &t0);
    double worst = 0.0;
    for (int k = -60; k <= 60; k++) {
        const double d = 1e-3 * k; /* -0.06 .. 0.06: both branches */
        const double p[4] = {p0[0] + d, p0[1] - 0.5 * d, p0[2] + 0.9 * d, p0[3] - d};
        fb_eq_trig_near(p, p0, &t0, &t);
        fb_eq_trig(p, &ref);
        for (int j = 0; j < 4; j++)
            worst = fmax(worst, fmax(fabs(t.s[j] - ref.s[j]), fabs(t.c[j] - ref.c[j])));
    }
    EXPECT(worst < 1e-15, "fb_eq_trig_near vs sin/cos: %g", worst);
}

static void small_solver_solves(void)
{
    SUNContext ctx;
    if (SUNContext_Create(NULL, &ctx) != 0) { failures++; return; }
    const int n = 12;
    SUNMatrix A = SUNDenseMatrix(n, n, ctx);
    N_Vector x = N_VNew_Serial(n, ctx), b = N_VNew_Serial(n, ctx);
    SUNLinearSolver S = fb_small_dense_ls(n, ctx);
    double xs[12];
    for (int i = 0; i < n; i++) {
        xs[i] = sin(i + 1.0);
        for (int j = 0; j < n; j++) SM_ELEMENT_D(A, i, j) = (i == j ? 0.0 : 1.0 / (1.0 + i + 2 * j)) + (i == (j + 5) % n ? 3.0 : 0.0);
    }
    double *bv = N_VGetArrayPointer(b);
    for (int i = 0; i < n; i++) {
        bv[i] = 0.0;
        for (int j = 0; j < n; j++) bv[i] += SM_ELEMENT_D(A, i, j) * xs[j];
    }
    EXPECT(SUNLinSolSetup(S, A) == 0, "setup (needs pivoting: zero diagonal)");
    EXPECT(SUNLinSolSolve(S, A, x, b, 0.0) == 0, "solve");
    double worst = 0.0;
    for (int i = 0; i < n; i++) worst = fmax(worst, fabs(N_VGetArrayPointer(x)[i] - xs[i]));
    EXPECT(worst < 1e-12, "solution error %g", worst);
    SUNMatZero(A);
    EXPECT(SUNLinSolSetup(S, A) != 0, "a singular matrix must be reported");
    SUNLinSolFree(S);
    N_VDestroy(x);
    N_VDestroy(b);
    SUNMatDestroy(A);
    SUNContext_Free(&ctx);
}

int main(void)
{
    consistent_state_has_zero_residual();
    jacobian_matches_finite_differences();
    closed_form_matches_dense_kkt();
    trig_near_matches_libm();
    small_solver_solves();
    if (failures) {
        printf("%d failure(s)\n", failures);
        return 1;
    }
    printf("plant model tests passed\n");
    return 0;
}
