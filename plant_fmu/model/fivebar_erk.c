/* solver.method = 2 (default): SUNDIALS ARKODE ERKStep, Dormand-Prince 5(4), a one-step method,
 * on the index-1 ODE x = (p, v), x' = (v, a(p, v, loads)) with a in closed form
 * (fb_eq_accel). Stop time at every communication point, where the state is projected onto
 * Phi = 0, Phi_p v = 0 and ERKStep reset from it with its last step size. No history, so a
 * torque change at a communication point costs nothing (the 1 kHz controller case). */
#include <math.h>
#include <string.h>

#include <arkode/arkode_erkstep.h>

#include "fivebar_plant.h"

#define RK_MAX_STEPS 100000 /* per communication step, as IDA's */
#define NX 8                 /* x = (p, v) */

/* ---- vector kernels for x = (p, v), 8 entries --------------------------------------------
 * ERKStep's own work per step is stage sums, a weighted norm and copies on N_Vectors; the
 * serial N_Vector's generic loops cost ~25 instructions per entry on 8 entries (callgrind,
 * BENCHMARKS.md). SUNDIALS lets a user supply vector operations: these are the same
 * operations with the length fixed at 8 (unrolled by the compiler), installed on this
 * instance's vector and inherited by every clone ERKStep makes of it. */

static int lincomb8(int nvec, sunrealtype *c, N_Vector *X, N_Vector z)
{
    double acc[NX];
    const double *x0 = NV_DATA_S(X[0]);
    for (int j = 0; j < NX; j++) acc[j] = c[0] * x0[j];
    for (int i = 1; i < nvec; i++) {
        const double *xi = NV_DATA_S(X[i]), ci = c[i];
        for (int j = 0; j < NX; j++) acc[j] += ci * xi[j];
    }
    memcpy(NV_DATA_S(z), acc, sizeof acc); /* z may be one of X: written after the sums */
    return 0;
}

static void linsum8(sunrealtype a, N_Vector x, sunrealtype b, N_Vector y, N_Vector z)
{
    const double *xd = NV_DATA_S(x), *yd = NV_DATA_S(y);
    double *zd = NV_DATA_S(z);
    for (int j = 0; j < NX; j++) zd[j] = a * xd[j] + b * yd[j];
}

static void scale8(sunrealtype c, N_Vector x, N_Vector z)
{
    const double *xd = NV_DATA_S(x);
    double *zd = NV_DATA_S(z);
    for (int j = 0; j < NX; j++) zd[j] = c * xd[j];
}

static sunrealtype wrms8(N_Vector x, N_Vector w)
{
    const double *xd = NV_DATA_S(x), *wd = NV_DATA_S(w);
    double s = 0.0;
    for (int j = 0; j < NX; j++) s += (xd[j] * wd[j]) * (xd[j] * wd[j]);
    return sqrt(s / NX);
}

static void use_kernels8(N_Vector v)
{
    v->ops->nvlinearcombination = lincomb8;
    v->ops->nvlinearsum = linsum8;
    v->ops->nvscale = scale8;
    v->ops->nvwrmsnorm = wrms8;
}

/* the loads held over the communication step (regular at Type 2 singularities) */
static int erk_rhs(sunrealtype t, N_Vector xv, N_Vector fv, void *user)
{
    (void)t;
    fb_model *m = user;
    const double *x = N_VGetArrayPointer(xv);
    double *f = N_VGetArrayPointer(fv);
    fb_trig tr;
    fb_eq_trig(x, &tr);
    m->d.rk_evals++;
    if (fb_eq_accel(&m->d.par, &m->erk_loads, &tr, x + 4, f + 4, NULL) != 0) return -1;
    memcpy(f, x + 4, 4 * sizeof(double));
    return 0;
}

/* The error weights of fb_tolerance (the same as IDA's) on x = (p, v). */
static int erk_ewt(N_Vector xv, N_Vector ewt, void *user)
{
    const fb_model *m = user;
    const double *x = N_VGetArrayPointer(xv);
    double *w = N_VGetArrayPointer(ewt);
    for (int i = 0; i < 8; i++) w[i] = 1.0 / fb_tolerance(&m->d, i, x[i]);
    return 0;
}

/* ERKStep memory of this instance, created on first use. Options: the Dormand-Prince table; the
 * I controller (no error history: all ERKStep carries from one communication step to the next
 * is the step size, which is in the FMU state, so a replay is bit-identical); fused vector
 * operations (one loop per stage sum); the Lagrange interpolant: ERKStep returns y(tstop) by
 * interpolation from a step that ends 4 ulp short of it, and Hermite would cost one more
 * right-hand side per step (measured: 8 instead of 7). */
static int erk_create(fb_model *m, double t)
{
    if (m->erk) return 1;
    m->xv = N_VNew_Serial(NX, m->ctx);
    if (m->xv) {
        N_VEnableFusedOps_Serial(m->xv, SUNTRUE); /* one loop per stage sum, not one per term */
        use_kernels8(m->xv);
        memcpy(N_VGetArrayPointer(m->xv), m->d.y, 8 * sizeof(double));
        m->erk = ERKStepCreate(erk_rhs, t, m->xv, m->ctx);
    }
    const int ok =
        m->erk && fb_sun_ok(m, ERKStepSetErrHandlerFn(m->erk, fb_sun_err, m), "ERKStepSetErrHandlerFn") &&
        fb_sun_ok(m, ERKStepSetUserData(m->erk, m), "ERKStepSetUserData") &&
        fb_sun_ok(m, ERKStepSetTableNum(m->erk, ARKODE_DORMAND_PRINCE_7_4_5), "ERKStepSetTableNum") &&
        fb_sun_ok(m, ERKStepSetAdaptivityMethod(m->erk, ARK_ADAPT_I, 1, 0, NULL), "ERKStepSetAdaptivityMethod") &&
        fb_sun_ok(m, ERKStepWFtolerances(m->erk, erk_ewt), "ERKStepWFtolerances") &&
        fb_sun_ok(m, ERKStepSetInterpolantType(m->erk, ARK_INTERP_LAGRANGE), "ERKStepSetInterpolantType") &&
        fb_sun_ok(m, ERKStepSetMaxNumSteps(m->erk, RK_MAX_STEPS), "ERKStepSetMaxNumSteps");
    if (!ok) { /* not half set up: the next step tries again */
        if (!m->erk) fmu_logf(m->env, FMU_ERROR, FMU_LOG_ERROR, "ERKStepCreate failed (out of memory?)");
        if (m->erk) ERKStepFree(&m->erk);
        if (m->xv) N_VDestroy(m->xv);
        m->erk = NULL;
        m->xv = NULL;
    }
    return ok;
}

int fb_erk_advance(fb_model *m, double t, double tout)
{
    if (!erk_create(m, t)) return -1;
    m->erk_loads = fb_applied_loads(&m->d);
    memcpy(N_VGetArrayPointer(m->xv), m->d.y, 8 * sizeof(double));
    long n0 = 0, n1 = 0;
    double tret = t;
    if (!fb_sun_ok(m, ERKStepReset(m->erk, t, m->xv), "ERKStepReset") ||
        !fb_sun_ok(m, ERKStepSetInitStep(m->erk, m->d.rk_h), "ERKStepSetInitStep") ||
        !fb_sun_ok(m, ERKStepSetMaxStep(m->erk, m->d.max_step), "ERKStepSetMaxStep") ||
        !fb_sun_ok(m, ERKStepSetStopTime(m->erk, tout), "ERKStepSetStopTime"))
        return -1;
    ERKStepGetNumSteps(m->erk, &n0);
    int flag = ERKStepEvolve(m->erk, tout, m->xv, &tret, ARK_NORMAL);
    ERKStepGetNumSteps(m->erk, &n1);
    m->d.rk_steps += n1 - n0;
    if (flag < 0) {
        fmu_logf(m->env, FMU_ERROR, FMU_LOG_ERROR,
                 "ERKStepEvolve (Dormand-Prince) failed (flag %d) at t = %.9g stepping from %.9g to %.9g; "
                 "kappa = %g", flag, tret, t, tout, fb_kappa(N_VGetArrayPointer(m->xv) + 2));
        return -1;
    }
    ERKStepGetCurrentStep(m->erk, &m->d.rk_h);
    memcpy(m->d.y, N_VGetArrayPointer(m->xv), 8 * sizeof(double));
    return 0;
}
