/* SUNDIALS ARKODE ERKStep, one-step explicit Runge-Kutta on the index-1 ODE x = (p, v),
 * x' = (v, a(p, v, loads)) with a in closed form (fb_eq_accel). At every communication point
 * the state is projected onto Phi = 0, Phi_p v = 0 and ERKStep reset from it: no history, so a
 * torque change at a communication point costs nothing (the 1 kHz controller case).
 *  - solver.method = 3 (default): classic RK4 (Butcher table given to ERKStep) at a fixed step,
 *    the communication step cut into equal steps <= RK4_H_REF (rtol / 1e-8)^(1/4), <=
 *    solver.maxStep, and within RK4's stability limit for the friction's damping. RK4's global
 *    error goes as h^4: the step that meets the default tolerance's accuracy at 1 ms
 *    (measured against a fine reference, tested in test_input_changes.py) shrinks by the
 *    fourth root of a tighter rtol. No error estimate, no rejected steps: 4 right-hand sides
 *    per 1 ms communication step.
 *  - solver.method = 2: Dormand-Prince 5(4), adaptive (stop time at every communication point),
 *    7 right-hand sides per communication step, error controlled by rtol, atol. */
#include <math.h>
#include <string.h>

#include <arkode/arkode_erkstep.h>

#include "fivebar_plant.h"

#define RK_MAX_STEPS 100000 /* per communication step, as IDA's */
#define NX 8                 /* x = (p, v) */
#define RK4_H_REF 1e-3       /* RK4 step at the reference tolerance RK4_RTOL_REF, s */
#define RK4_RTOL_REF 1e-8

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

static int constarray8(int nvec, sunrealtype c, N_Vector *Z)
{
    for (int i = 0; i < nvec; i++) {
        double *zd = NV_DATA_S(Z[i]);
        for (int j = 0; j < NX; j++) zd[j] = c;
    }
    return 0;
}

static void use_kernels8(N_Vector v)
{
    v->ops->nvconstvectorarray = constarray8;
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
    const double *x = NV_DATA_S(xv);
    double *f = NV_DATA_S(fv);
    fb_trig tr;
    fb_eq_trig_near(x, m->d.y, &m->d.trig, &tr); /* d.y: the step's start, its trig known */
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

/* Classic fourth-order Runge-Kutta (Kutta 1901) as an ERKStep table without an embedding. */
static int set_rk4_table(fb_model *m)
{
    sunrealtype c[4] = {0.0, 0.5, 0.5, 1.0}, b[4] = {1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0};
    sunrealtype A[16] = {0.0, 0.0, 0.0, 0.0, 0.5, 0.0, 0.0, 0.0, 0.0, 0.5, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0};
    ARKodeButcherTable B = ARKodeButcherTable_Create(4, 4, 0, c, A, b, NULL);
    if (!B) return fb_sun_ok(m, -1, "ARKodeButcherTable_Create (RK4)");
    const int ok = fb_sun_ok(m, ERKStepSetTable(m->erk, B), "ERKStepSetTable (RK4)");
    ARKodeButcherTable_Free(B);
    return ok;
}

/* ERKStep memory of this instance, created on first use (again when solver.method changed,
 * e.g. by a restored FMU state). Options (method 2): the Dormand-Prince table; the
 * I controller (no error history: all ERKStep carries from one communication step to the next
 * is the step size, which is in the FMU state, so a replay is bit-identical); fused vector
 * operations (one loop per stage sum); the Lagrange interpolant: ERKStep returns y(tstop) by
 * interpolation from a step that ends 4 ulp short of it, and Hermite would cost one more
 * right-hand side per step (measured: 8 instead of 7). RK4 (method 3) never interpolates (each
 * call is one step to its end): its interpolant has the lowest degree, the cheapest to keep. */
static int erk_create(fb_model *m, double t)
{
    if (m->erk && m->erk_method == m->d.method) return 1;
    if (m->erk) ERKStepFree(&m->erk);
    if (m->xv) N_VDestroy(m->xv);
    m->erk = NULL;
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
        (m->d.method == FB_METHOD_RK4
             ? set_rk4_table(m)
             : fb_sun_ok(m, ERKStepSetTableNum(m->erk, ARKODE_DORMAND_PRINCE_7_4_5), "ERKStepSetTableNum")) &&
        fb_sun_ok(m, ERKStepSetAdaptivityMethod(m->erk, ARK_ADAPT_I, 1, 0, NULL), "ERKStepSetAdaptivityMethod") &&
        fb_sun_ok(m, ERKStepWFtolerances(m->erk, erk_ewt), "ERKStepWFtolerances") &&
        fb_sun_ok(m, ERKStepSetInterpolantType(m->erk, ARK_INTERP_LAGRANGE), "ERKStepSetInterpolantType") &&
        (m->d.method != FB_METHOD_RK4 || fb_sun_ok(m, ERKStepSetInterpolantDegree(m->erk, 1), "ERKStepSetInterpolantDegree")) &&
        fb_sun_ok(m, ERKStepSetMaxNumSteps(m->erk, RK_MAX_STEPS), "ERKStepSetMaxNumSteps");
    if (!ok) { /* not half set up: the next step tries again */
        if (!m->erk) fmu_logf(m->env, FMU_ERROR, FMU_LOG_ERROR, "ERKStepCreate failed (out of memory?)");
        if (m->erk) ERKStepFree(&m->erk);
        if (m->xv) N_VDestroy(m->xv);
        m->erk = NULL;
        m->xv = NULL;
    }
    m->erk_method = m->d.method;
    return ok;
}

/* Method 3: the communication step in n equal RK4 steps, each one ERKStep step from a reset
 * (ARK_ONE_STEP, no stop time: no step shortened by ulps, no interpolation). The reset also
 * makes ERKStep evaluate f at the start of every step: measured, ERKStep 6.4 reuses the last
 * stage of this table as the next step's first (FSAL) when steps follow each other, which
 * RK4 is not. */
static double rk4_hmax(fb_model *m)
{
    /* stability: friction damps each actuated joint at a rate <= (fv + fc / vSmooth) / I1 (the
     * kinetic energy is at least I1 qd^2 / 2 per joint); RK4 is stable for h rate < 2.78 */
    const fb_params *par = &m->d.par;
    const double rate = (par->fv + par->fc / par->v_smooth) / par->I1;
    double *key = m->rk4_key; /* pow costs ~80 instructions: computed when an input changed */
    if (key[0] == m->d.rtol && key[1] == m->d.max_step && key[2] == rate) return m->rk4_hmax;
    double hmax = RK4_H_REF * pow(m->d.rtol / RK4_RTOL_REF, 0.25);
    if (m->d.max_step > 0.0 && m->d.max_step < hmax) hmax = m->d.max_step;
    if (rate > 0.0 && 2.5 / rate < hmax) hmax = 2.5 / rate;
    key[0] = m->d.rtol; /* rtol > 0: the zeroed key of a new instance never matches */
    key[1] = m->d.max_step;
    key[2] = rate;
    return m->rk4_hmax = hmax;
}

static int rk4_advance(fb_model *m, double t, double tout, double refine, long *nsteps)
{
    const double hmax = rk4_hmax(m);
    const double n = refine * ceil((tout - t) / hmax * (1.0 - 1e-12)); /* 1 ms at rtol 1e-8: one step */
    if (!(n >= 1.0 && n <= RK_MAX_STEPS)) {
        fmu_logf(m->env, FMU_ERROR, FMU_LOG_ERROR,
                 "RK4: a communication step of %g s needs %g steps of <= %g s (more than %d)", tout - t,
                 n, hmax, RK_MAX_STEPS);
        return -1;
    }
    const double h = (tout - t) / n;
    double tret = t;
    for (long k = 0; k < (long)n; k++) {
        const double tk = k == 0 ? t : t + k * h;
        if ((k > 0 && !fb_sun_ok(m, ERKStepReset(m->erk, tk, m->xv), "ERKStepReset")) ||
            !fb_sun_ok(m, ERKStepSetFixedStep(m->erk, k + 1 == (long)n ? tout - tk : h), "ERKStepSetFixedStep"))
            return -1;
        const int flag = ERKStepEvolve(m->erk, tout, m->xv, &tret, ARK_ONE_STEP);
        if (flag < 0) {
            fmu_logf(m->env, FMU_ERROR, FMU_LOG_ERROR,
                     "ERKStepEvolve (RK4) failed (flag %d) at t = %.9g stepping from %.9g to %.9g; kappa = %g",
                     flag, tret, t, tout, fb_kappa(N_VGetArrayPointer(m->xv) + 2));
            return -1;
        }
    }
    *nsteps = (long)n;
    return 0;
}

/* Method 2: Dormand-Prince from the step size it proposed at the end of the last
 * communication step, stop time tout. */
static int dopri5_advance(fb_model *m, double t, double tout, long *nsteps)
{
    long n0 = 0, n1 = 0;
    double tret = t;
    if (!fb_sun_ok(m, ERKStepSetInitStep(m->erk, m->d.rk_h), "ERKStepSetInitStep") ||
        !fb_sun_ok(m, ERKStepSetMaxStep(m->erk, m->d.max_step), "ERKStepSetMaxStep") ||
        !fb_sun_ok(m, ERKStepSetStopTime(m->erk, tout), "ERKStepSetStopTime"))
        return -1;
    ERKStepGetNumSteps(m->erk, &n0);
    int flag = ERKStepEvolve(m->erk, tout, m->xv, &tret, ARK_NORMAL);
    ERKStepGetNumSteps(m->erk, &n1);
    *nsteps = n1 - n0;
    if (flag < 0) {
        fmu_logf(m->env, FMU_ERROR, FMU_LOG_ERROR,
                 "ERKStepEvolve (Dormand-Prince) failed (flag %d) at t = %.9g stepping from %.9g to %.9g; "
                 "kappa = %g", flag, tret, t, tout, fb_kappa(N_VGetArrayPointer(m->xv) + 2));
        return -1;
    }
    ERKStepGetCurrentStep(m->erk, &m->d.rk_h);
    return 0;
}

/* RK4 has no error estimate; the loop closure is its check: an accurate step drifts from
 * Phi = 0 by ~1e-12 m, and the projection (one Newton step) is valid to ~1e-6 m. A larger
 * (or non-finite) residual means the step was not accurate (violent or stiff motion): the
 * communication step is redone with twice as many steps, up to RK_MAX_STEPS, then fails. */
#define RK4_PHI_MAX 1e-6 /* m */

static double closure_residual(fb_model *m, const double *x)
{
    fb_trig *tr = &m->end_trig; /* kept for the projection */
    double Phi[2];
    fb_eq_trig_near(x, m->d.y, &m->d.trig, tr);
    fb_eq_constraint(&m->d.par, tr, Phi);
    const double r = hypot(Phi[0], Phi[1]);
    for (int i = 0; i < NX; i++)
        if (!isfinite(x[i])) return INFINITY;
    return isfinite(r) ? r : INFINITY;
}

int fb_erk_advance(fb_model *m, double t, double tout)
{
    if (!erk_create(m, t)) return -1;
    m->erk_loads = fb_applied_loads(&m->d);
    m->end_trig_valid = 0;
    for (double refine = 1.0;; refine *= 2.0) {
        memcpy(N_VGetArrayPointer(m->xv), m->d.y, NX * sizeof(double));
        if (!fb_sun_ok(m, ERKStepReset(m->erk, t, m->xv), "ERKStepReset")) return -1;
        long n = 0;
        const int rc = m->d.method == FB_METHOD_RK4 ? rk4_advance(m, t, tout, refine, &n)
                                                    : dopri5_advance(m, t, tout, &n);
        m->d.rk_steps += n;
        if (rc != 0) return -1;
        if (m->d.method != FB_METHOD_RK4) break;
        const double r = closure_residual(m, N_VGetArrayPointer(m->xv));
        if (r <= RK4_PHI_MAX) break;
        if (2 * n > RK_MAX_STEPS) {
            fmu_logf(m->env, FMU_ERROR, FMU_LOG_ERROR,
                     "RK4 failed stepping from %.9g to %.9g: loop-closure residual %g m (> %g m) after %ld "
                     "steps; the motion is too violent or stiff for a fixed step (solver.method = 2 or 1 "
                     "control their error)", t, tout, r, RK4_PHI_MAX, n);
            return -1;
        }
        fmu_logf(m->env, FMU_OK, FMU_LOG_EVENTS,
                 "RK4 at t = %.9g: loop-closure residual %g m after %ld steps, redone with %ld", t, r, n, 2 * n);
    }
    memcpy(m->d.y, N_VGetArrayPointer(m->xv), NX * sizeof(double));
    m->end_trig_valid = m->d.method == FB_METHOD_RK4; /* closure_residual's, of d.y now */
    return 0;
}
