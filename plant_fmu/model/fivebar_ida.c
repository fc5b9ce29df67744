/* solver.method = 1: SUNDIALS IDA on the stabilized index-2 DAE (Gear-Gupta-Leimkuhler),
 * unknowns y = (p[4], v[4], lambda[2], mu[2]):
 *     p' - v - Phi_p^T mu = 0,  M(p) v' + h(p, v) + Phi_p^T lambda - Q = 0,  Phi(p) = 0,  Phi_p v = 0
 * lambda, mu are algebraic (IDASetId 0) and kept out of the error test (IDASetSuppressAlg).
 * No stop time while the loads stay the same (outputs from IDA's interpolant); a load change
 * restarts IDA at the communication point, ~20x the cost of a step with unchanged loads. */
#include <math.h>
#include <string.h>

#include <ida/ida.h>
#include <ida/ida_ls.h>
#include <sunmatrix/sunmatrix_dense.h>

#include "fivebar_plant.h"
#include "small_dense_ls.h"

#define IDA_MAX_STEPS 100000 /* per communication step */

static int res_fn(sunrealtype t, N_Vector yy, N_Vector yp, N_Vector rr, void *user)
{
    (void)t;
    const fb_model *m = user;
    fb_plant_residual(&m->d.par, &m->d.loads_hist, N_VGetArrayPointer(yy), N_VGetArrayPointer(yp),
                      N_VGetArrayPointer(rr));
    return 0;
}

static int jac_fn(sunrealtype t, sunrealtype cj, N_Vector yy, N_Vector yp, N_Vector rr, SUNMatrix Jac,
                  void *user, N_Vector t1, N_Vector t2, N_Vector t3)
{
    (void)t; (void)rr; (void)t1; (void)t2; (void)t3;
    const fb_model *m = user;
    double Jm[12][12];
    fb_plant_jacobian(&m->d.par, &m->d.loads_hist, N_VGetArrayPointer(yy), N_VGetArrayPointer(yp), cj, Jm);
    for (int j = 0; j < NY; j++) {
        sunrealtype *col = SUNDenseMatrix_Column(Jac, j);
        for (int i = 0; i < NY; i++) col[i] = Jm[i][j];
    }
    return 0;
}

/* fb_tolerance on (p, v); multipliers only in the Newton test */
static int ewt_fn(N_Vector yv, N_Vector ewt, void *user)
{
    const fb_model *m = user;
    const double *y = N_VGetArrayPointer(yv);
    double *w = N_VGetArrayPointer(ewt);
    for (int i = 0; i < NY; i++) w[i] = i < 8 ? 1.0 / fb_tolerance(&m->d, i, y[i]) : 1.0;
    return 0;
}

/* First step after a (re)start, where IDA runs backward Euler: its local error on the positions
 * is ~h^2/2 |p''|, so h = sqrt(2 / |p''|_wrms) would just pass; half of it leaves room for the
 * velocities' error (measured: fewest steps per restart). IDA's own guess, from |p'|, is far
 * smaller and costs ~15 step doublings per restart; a restart happens at every torque change. */
static double initial_step(const fb_model *m)
{
    double s = 0.0;
    for (int i = 0; i < 4; i++) {
        double w = m->d.yp[4 + i] / fb_tolerance(&m->d, i, m->d.y[i]); /* p'' = v' */
        s += w * w;
    }
    double wrms = sqrt(s / 4.0);
    return wrms > 0.0 ? fmin(1e-3, 0.5 * sqrt(2.0 / wrms)) : 0.0; /* 0: IDA's own estimate */
}

void fb_ida_counts(const fb_model *m, int64_t c[3])
{
    long n = 0, nre = 0, nreLS = 0, nje = 0;
    if (m->ida && m->d.initialized && m->d.method == FB_METHOD_IDA) {
        IDAGetNumSteps(m->ida, &n);
        IDAGetNumResEvals(m->ida, &nre);
        IDAGetNumLinResEvals(m->ida, &nreLS);
        IDAGetNumJacEvals(m->ida, &nje);
    }
    c[0] = n;
    c[1] = nre + nreLS;
    c[2] = nje;
}

int fb_ida_start(fb_model *m)
{
    m->d.loads_hist = fb_applied_loads(&m->d);
    if (!m->ida) {
        m->yv = N_VNew_Serial(NY, m->ctx);
        m->ypv = N_VNew_Serial(NY, m->ctx);
        m->idv = N_VNew_Serial(NY, m->ctx);
        m->ida = IDACreate(m->ctx);
        if (!m->yv || !m->ypv || !m->idv || !m->ida) {
            fmu_logf(m->env, FMU_ERROR, FMU_LOG_ERROR, "IDA: out of memory");
            return 0;
        }
        memcpy(N_VGetArrayPointer(m->yv), m->d.y, sizeof m->d.y);
        memcpy(N_VGetArrayPointer(m->ypv), m->d.yp, sizeof m->d.yp);
        double *id = N_VGetArrayPointer(m->idv);
        for (int i = 0; i < NY; i++) id[i] = i < 8 ? 1.0 : 0.0;
        if (!fb_sun_ok(m, IDASetErrHandlerFn(m->ida, fb_sun_err, m), "IDASetErrHandlerFn") ||
            !fb_sun_ok(m, IDAInit(m->ida, res_fn, m->d.t, m->yv, m->ypv), "IDAInit") ||
            !fb_sun_ok(m, IDASetUserData(m->ida, m), "IDASetUserData") ||
            !fb_sun_ok(m, IDASetId(m->ida, m->idv), "IDASetId") ||
            !fb_sun_ok(m, IDASetSuppressAlg(m->ida, SUNTRUE), "IDASetSuppressAlg") ||
            !fb_sun_ok(m, IDASetMaxNumSteps(m->ida, IDA_MAX_STEPS), "IDASetMaxNumSteps"))
            return 0;
        m->A = SUNDenseMatrix(NY, NY, m->ctx);
        m->LS = fb_small_dense_ls(NY, m->ctx);
        if (!m->A || !m->LS || !fb_sun_ok(m, IDASetLinearSolver(m->ida, m->LS, m->A), "IDASetLinearSolver") ||
            !fb_sun_ok(m, IDASetJacFn(m->ida, jac_fn), "IDASetJacFn"))
            return 0;
    } else {
        int64_t c[3];
        fb_ida_counts(m, c);
        m->d.steps_before += c[0];
        m->d.res_before += c[1];
        m->d.jac_before += c[2];
        memcpy(N_VGetArrayPointer(m->yv), m->d.y, sizeof m->d.y);
        memcpy(N_VGetArrayPointer(m->ypv), m->d.yp, sizeof m->d.yp);
        if (!fb_sun_ok(m, IDAReInit(m->ida, m->d.t, m->yv, m->ypv), "IDAReInit")) return 0;
    }
    return fb_sun_ok(m, IDAWFtolerances(m->ida, ewt_fn), "IDAWFtolerances") &&
           fb_sun_ok(m, IDASetMaxStep(m->ida, m->d.max_step), "IDASetMaxStep") &&
           fb_sun_ok(m, IDASetInitStep(m->ida, initial_step(m)), "IDASetInitStep");
}

int fb_ida_advance(fb_model *m, double t, double tout)
{
    const fb_loads ld = fb_applied_loads(&m->d);
    if (memcmp(&ld, &m->d.loads_hist, sizeof ld) != 0) {
        /* a load step is a discontinuity of v': restart IDA from consistent (v', lambda).
         * Measured alternatives (BENCHMARKS.md): no restart with a stop time at every
         * communication point (IDA's error test then finds the jump itself) costs 1.4x more, a
         * first step from IDA's last step or from a fraction of h no less. */
        if (fb_plant_consistent_derivatives(&m->d.par, &ld, m->d.y, m->d.yp) != 0) {
            fmu_logf(m->env, FMU_ERROR, FMU_LOG_ERROR, "doStep at t = %.9g: singular KKT matrix", t);
            return -1;
        }
        if (!fb_ida_start(m)) return -1;
    }
    /* No stop time: while the loads stay the same IDA steps freely (past tout if it likes)
     * and returns y(tout), y'(tout) by its interpolant; a load change restarts it above,
     * from that interpolated state at the communication point. */
    double tret = t;
    int flag = IDASolve(m->ida, tout, &tret, m->yv, m->ypv, IDA_NORMAL);
    if (flag < 0) {
        fmu_logf(m->env, FMU_ERROR, FMU_LOG_ERROR,
                 "IDASolve failed (flag %d) at t = %.9g stepping from %.9g to %.9g; kappa = %g", flag,
                 tret, t, tout, fb_kappa(N_VGetArrayPointer(m->yv) + 2));
        return -1;
    }
    memcpy(m->d.y, N_VGetArrayPointer(m->yv), sizeof m->d.y);
    memcpy(m->d.yp, N_VGetArrayPointer(m->ypv), sizeof m->d.yp);
    return 0;
}
