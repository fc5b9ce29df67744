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
    double q0[2] = {1.8472594687358428, 1.2943331848539505}, qd0[2] = {0.7, -0.4}, ta[2] = {0.1, -0.05};
    double y[12], yp[12], r[12];
    char msg[256];
    EXPECT(fb_plant_consistent_state(&par, q0, qd0, 1, ta, y, yp, msg, sizeof msg) == 0, "%s", msg);
    fb_plant_residual(&par, ta, y, yp, r);
    double worst = 0.0;
    for (int i = 0; i < 12; i++) worst = fmax(worst, fabs(r[i]));
    EXPECT(worst < 1e-12, "residual at the consistent state = %g", worst);
    EXPECT(yp[4] != 0.0 && y[8] != 0.0, "accelerations and multipliers must be computed");
    /* unreachable pose: a clear message naming q0 */
    double far[2] = {3.14159, 0.0};
    EXPECT(fb_plant_consistent_state(&par, far, qd0, 1, ta, y, yp, msg, sizeof msg) == -1, "far pose");
    EXPECT(strstr(msg, "q0[1] = 3.14159") && strstr(msg, "does not exist"), "message: %s", msg);
}

static void jacobian_matches_finite_differences(void)
{
    fb_params par = fb_params_default();
    par.tilt = 0.3;
    double q0[2] = {1.9, 1.25}, qd0[2] = {1.3, -0.6}, ta[2] = {0.02, 0.01};
    double y[12], yp[12], J[12][12], r1[12], r0[12];
    char msg[256];
    EXPECT(fb_plant_consistent_state(&par, q0, qd0, 1, ta, y, yp, msg, sizeof msg) == 0, "%s", msg);
    y[10] = 0.3; y[11] = -0.2; /* mu off zero so its terms are checked too */
    y[8] += 0.1;
    const double cj = 1234.5;
    fb_plant_jacobian(&par, y, yp, cj, J);
    double worst = 0.0;
    for (int j = 0; j < 12; j++) {
        double yy[12], yyp[12];
        const double h = 1e-6 * fmax(1.0, fabs(y[j]));
        memcpy(yy, y, sizeof yy);
        memcpy(yyp, yp, sizeof yyp);
        yy[j] += h;
        yyp[j] += cj * h; /* the iteration matrix is dF/dy + cj dF/dyp */
        fb_plant_residual(&par, ta, yy, yyp, r1);
        yy[j] -= 2 * h;
        yyp[j] -= 2 * cj * h;
        fb_plant_residual(&par, ta, yy, yyp, r0);
        for (int i = 0; i < 12; i++) {
            double fd = (r1[i] - r0[i]) / (2 * h);
            double err = fabs(fd - J[i][j]) / (1.0 + fabs(fd));
            if (err > worst) worst = err;
        }
    }
    EXPECT(worst < 1e-5, "iteration matrix vs central differences: relative error %g", worst);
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
    small_solver_solves();
    if (failures) {
        printf("%d failure(s)\n", failures);
        return 1;
    }
    printf("plant model tests passed\n");
    return 0;
}
