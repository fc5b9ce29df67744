/* FiveBar plant model: full-coordinate DAE of the five-bar robot on SUNDIALS (IDA, ARKODE),
 * behind the generic fmu_model.h interface (packaged as FMI 2.0 and 3.0 by plant_fmu/fmi/).
 *
 * Unknowns y = (p[4], v[4], lambda[2], mu[2]), p = (q1, q2, phi1, phi2).
 * Acausal residuals, stabilized index 2 (Gear-Gupta-Leimkuhler):
 *     p' - v - Phi_p^T mu           = 0    (4)  mu = 0 on the exact solution
 *     M(p) v' + h(p, v) + Phi_p^T lambda - Q(tau_applied, v) = 0   (4)
 *     Phi(p)                        = 0    (2)  loop closure, metres
 *     Phi_p(p) v                    = 0    (2)  velocity constraint
 * lambda, mu are algebraic (IDASetId 0) and kept out of the error test (IDASetSuppressAlg).
 * Phi_p has full rank at Type 2 singularities, so the DAE stays regular through them.
 * Two integrators (parameter solver.method):
 *  - FB_METHOD_DOPRI5 (default): Dormand-Prince 5(4) (ARKODE ERKStep), a one-step method, on
 *    the index-1 ODE p' = v, v' = a(p, v, tau) (a from the KKT system), stop time at every
 *    communication point, state projected onto Phi = 0, Phi_p v = 0 there and ERKStep reset
 *    from it with its last step size. No history, so a torque change at a communication point
 *    costs nothing (the 1 kHz controller case).
 *  - FB_METHOD_IDA: IDA on the DAE above. No stop time while the torques stay the same
 *    (outputs from IDA's interpolant); a torque change restarts IDA at the communication
 *    point (see fb_do_step), ~20x the cost of a step with unchanged torques. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <arkode/arkode_erkstep.h>
#include <ida/ida.h>
#include <ida/ida_ls.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunmatrix/sunmatrix_dense.h>

#include "fivebar_mechanics.h"
#include "fivebar_model.h"
#include "fivebar_variables.h"
#include "small_dense_ls.h"

#if SUNDIALS_VERSION_MAJOR >= 7
#define FB_SUN_COMM SUN_COMM_NULL
#else
#define FB_SUN_COMM NULL
#endif

#define NY 12
#define STATE_MAGIC 0x4642504c414e5432ull /* "FBPLANT2" */
#define FB_METHOD_IDA 1
#define FB_METHOD_DOPRI5 2
#define RK_MAX_STEPS 100000 /* per communication step, as IDASetMaxNumSteps */

/* Everything that a saved FMU state must hold (plain data, copied as bytes). */
typedef struct {
    uint64_t magic;
    fb_params par;
    double q0[2], qd0[2];
    int32_t amode0, cpr;
    double rtol, atol, max_step;
    double tau[2];      /* commanded torques (inputs) */
    double t;
    double y[NY], yp[NY];
    int32_t initialized; /* 1 after exit_init: y, yp are the integrator's state */
    int32_t consistent;  /* 1 when y, yp hold the consistent initial state of the current parameters */
    int64_t steps_before, res_before, jac_before; /* IDA counts before the last (re)start */
    double tau_hist[2];   /* applied torques of IDA's current history */
    double res_solver;    /* |Phi| of IDA's solution at t before the projection, m */
    int32_t method;       /* FB_METHOD_DOPRI5 or FB_METHOD_IDA */
    double rk_h;          /* DOPRI5: ERKStep's next step size at the last communication point, s
                           * (0 = none yet: ERKStep estimates it) */
    int64_t rk_steps, rk_evals; /* DOPRI5: accepted steps, KKT (right-hand side) evaluations */
    double fext[2];       /* external force at C, base frame (inputs fext.x, fext.y), N */
    double fext_hist[2];  /* external force of IDA's current history */
} fb_data;

typedef struct {
    fb_data d;
    fmu_env *env;
    SUNContext ctx;
    void *ida;
    N_Vector yv, ypv, idv;
    SUNMatrix A;
    SUNLinearSolver LS;
    void *erk;   /* ARKODE ERKStep (solver.method 2), created on first use */
    N_Vector xv; /* its state (p, v) */
} fb_model;

/* ---- the residual ---------------------------------------------------------------- */

static double sat(double tau, double tmax) { return tau > tmax ? tmax : (tau < -tmax ? -tmax : tau); }

static const double NO_FORCE[2] = {0.0, 0.0};

/* Generalized force of a force f at C on p: J_C(p)^T f with C expressed along leg 1,
 * C = A1 + l1 u(q1) + l2 u(phi1), so only the q1 and phi1 rows get a share. */
static void external_q(const fb_params *par, const double p[4], const double f[2], double Qe[4])
{
    Qe[0] = par->l1 * (-sin(p[0]) * f[0] + cos(p[0]) * f[1]);
    Qe[1] = 0.0;
    Qe[2] = par->l2 * (-sin(p[2]) * f[0] + cos(p[2]) * f[1]);
    Qe[3] = 0.0;
}

static void residual_f(const fb_params *par, const double tau_applied[2], const double fext[2],
                       const double *y, const double *yp, double *r);

void fb_plant_residual(const fb_params *par, const double tau_applied[2], const double *y,
                       const double *yp, double *r)
{
    residual_f(par, tau_applied, NO_FORCE, y, yp, r);
}

static void residual_f(const fb_params *par, const double tau_applied[2], const double fext[2],
                       const double *y, const double *yp, double *r)
{
    const double *p = y, *v = y + 4, *lam = y + 8, *mu = y + 10;
    double M[4][4], h[4], J[2][4], Phi[2], Qe[4];
    fb_mass_matrix(par, p, M);
    fb_bias(par, p, v, h);
    fb_constraint_jacobian(par, p, J);
    fb_constraint(par, p, Phi);
    external_q(par, p, fext, Qe);
    for (int i = 0; i < 4; i++) {
        r[i] = yp[i] - v[i] - (J[0][i] * mu[0] + J[1][i] * mu[1]);
        double Q = (i < 2 ? tau_applied[i] - fb_friction(par, v[i]) : 0.0) + Qe[i];
        double Mv = 0.0;
        for (int k = 0; k < 4; k++) Mv += M[i][k] * yp[4 + k];
        r[4 + i] = Mv + h[i] + J[0][i] * lam[0] + J[1][i] * lam[1] - Q;
    }
    r[8] = Phi[0];
    r[9] = Phi[1];
    for (int j = 0; j < 2; j++) r[10 + j] = J[j][0] * v[0] + J[j][1] * v[1] + J[j][2] * v[2] + J[j][3] * v[3];
}

static void applied(const fb_data *d, double ta[2])
{
    ta[0] = sat(d->tau[0], d->par.tau_max);
    ta[1] = sat(d->tau[1], d->par.tau_max);
}

static int res_fn(sunrealtype t, N_Vector yy, N_Vector yp, N_Vector rr, void *user)
{
    (void)t;
    const fb_model *m = user;
    double ta[2];
    applied(&m->d, ta);
    residual_f(&m->d.par, ta, m->d.fext, N_VGetArrayPointer(yy), N_VGetArrayPointer(yp),
               N_VGetArrayPointer(rr));
    return 0;
}

/* W(p, v, a) = M(p) a + h(p, v) + friction on the q rows: the part of the dynamic residual
 * whose derivatives are taken by forward differences (from the mechanics functions). */
static void dyn_w(const fb_params *par, const double p[4], const double v[4], const double a[4],
                  double W[4])
{
    double M[4][4], h[4];
    fb_mass_matrix(par, p, M);
    fb_bias(par, p, v, h);
    for (int i = 0; i < 4; i++) {
        W[i] = h[i] + (i < 2 ? fb_friction(par, v[i]) : 0.0);
        for (int k = 0; k < 4; k++) W[i] += M[i][k] * a[k];
    }
}

void fb_plant_jacobian(const fb_params *par, const double *y, const double *yp, double cj,
                       double Jm[12][12])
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
    /* d W / d p and d W / d v by forward differences */
    dyn_w(par, p, v, a, W0);
    for (int j = 0; j < 8; j++) {
        double pp[4], vv[4];
        memcpy(pp, p, sizeof pp);
        memcpy(vv, v, sizeof vv);
        double *x = j < 4 ? &pp[j] : &vv[j - 4];
        const double dx = 1e-7 * fmax(1.0, fabs(*x));
        *x += dx;
        dyn_w(par, pp, vv, a, W1);
        for (int i = 0; i < 4; i++) Jm[4 + i][j] += (W1[i] - W0[i]) / dx;
    }
}

static int jac_fn(sunrealtype t, sunrealtype cj, N_Vector yy, N_Vector yp, N_Vector rr, SUNMatrix Jac,
                  void *user, N_Vector t1, N_Vector t2, N_Vector t3)
{
    (void)t; (void)rr; (void)t1; (void)t2; (void)t3;
    const fb_model *m = user;
    double Jm[12][12];
    fb_plant_jacobian(&m->d.par, N_VGetArrayPointer(yy), N_VGetArrayPointer(yp), cj, Jm);
    /* the external force's share of -dQ/dp (external_q: q1 and phi1 rows only) */
    const double *p = N_VGetArrayPointer(yy), *f = m->d.fext, l1 = m->d.par.l1, l2 = m->d.par.l2;
    Jm[4][0] += l1 * (cos(p[0]) * f[0] + sin(p[0]) * f[1]);
    Jm[6][2] += l2 * (cos(p[2]) * f[0] + sin(p[2]) * f[1]);
    for (int j = 0; j < NY; j++) {
        sunrealtype *col = SUNDenseMatrix_Column(Jac, j);
        for (int i = 0; i < NY; i++) col[i] = Jm[i][j];
    }
    return 0;
}

/* Error weights: angles are periodic, so their tolerance is absolute (rtol x 1 rad + atol), not
 * relative to |p|; velocities relative + absolute; multipliers only in the Newton test. */
static double tolerance(const fb_model *m, int i, double yi)
{
    return i < 4 ? m->d.rtol + m->d.atol : i < 8 ? m->d.rtol * fabs(yi) + m->d.atol : 1.0;
}

static int ewt_fn(N_Vector yv, N_Vector ewt, void *user)
{
    const fb_model *m = user;
    const double *y = N_VGetArrayPointer(yv);
    double *w = N_VGetArrayPointer(ewt);
    for (int i = 0; i < NY; i++) w[i] = 1.0 / tolerance(m, i, y[i]);
    return 0;
}

static void err_fn(int code, const char *module, const char *function, char *msg, void *user)
{
    fb_model *m = user;
    fmu_logf(m->env, code < 0 ? FMU_ERROR : FMU_WARNING, code < 0 ? FMU_LOG_ERROR : FMU_LOG_WARNING,
             "%s %s (flag %d): %s", module, function, code, msg);
}

/* ---- consistent initialization ------------------------------------------------- */

/* Solve A x = b in place (n <= 6) by Gaussian elimination with partial pivoting. */
static int solve_dense(int n, double A[6][6], double b[6])
{
    for (int c = 0; c < n; c++) {
        int piv = c;
        for (int r = c + 1; r < n; r++)
            if (fabs(A[r][c]) > fabs(A[piv][c])) piv = r;
        if (!(fabs(A[piv][c]) > 1e-300)) return -1;
        if (piv != c) {
            for (int k = 0; k < n; k++) { double t = A[c][k]; A[c][k] = A[piv][k]; A[piv][k] = t; }
            double t = b[c]; b[c] = b[piv]; b[piv] = t;
        }
        for (int r = c + 1; r < n; r++) {
            double f = A[r][c] / A[c][c];
            for (int k = c; k < n; k++) A[r][k] -= f * A[c][k];
            b[r] -= f * b[c];
        }
    }
    for (int r = n - 1; r >= 0; r--) {
        for (int k = r + 1; k < n; k++) b[r] -= A[r][k] * b[k];
        b[r] /= A[r][r];
    }
    return 0;
}

static int consistent_derivatives_f(const fb_params *par, const double tau_applied[2],
                                    const double fext[2], double y[12], double yp[12]);

int fb_plant_consistent_derivatives(const fb_params *par, const double tau_applied[2], double y[12],
                                    double yp[12])
{
    return consistent_derivatives_f(par, tau_applied, NO_FORCE, y, yp);
}

static int consistent_derivatives_f(const fb_params *par, const double tau_applied[2],
                                    const double fext[2], double y[12], double yp[12])
{
    const double *p = y, *v = y + 4;
    /* KKT: [M Phi_p^T; Phi_p 0] (v', lambda) = (Q - h, -gamma) */
    double M[4][4], h[4], J[2][4], g[2], K[6][6] = {{0}}, b[6], Qe[4];
    fb_mass_matrix(par, p, M);
    fb_bias(par, p, v, h);
    fb_constraint_jacobian(par, p, J);
    fb_constraint_gamma(par, p, v, g);
    external_q(par, p, fext, Qe);
    for (int i = 0; i < 4; i++) {
        for (int k = 0; k < 4; k++) K[i][k] = M[i][k];
        K[i][4] = K[4][i] = J[0][i];
        K[i][5] = K[5][i] = J[1][i];
        b[i] = (i < 2 ? tau_applied[i] - fb_friction(par, v[i]) : 0.0) + Qe[i] - h[i];
    }
    b[4] = -g[0];
    b[5] = -g[1];
    if (solve_dense(6, K, b) != 0) return -1;
    for (int i = 0; i < 4; i++) {
        yp[i] = v[i];
        yp[4 + i] = b[i];
    }
    y[8] = b[4];
    y[9] = b[5];
    y[10] = y[11] = 0.0;
    for (int i = 8; i < 12; i++) yp[i] = 0.0;
    return 0;
}

int fb_plant_consistent_state(const fb_params *par, const double q0[2], const double qd0[2],
                              int amode, const double tau_applied[2], double y[12], double yp[12],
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
    if (fb_plant_consistent_derivatives(par, tau_applied, y, yp) != 0) {
        snprintf(msg, msg_len, "q0[1] = %g, q0[2] = %g rad: the constrained dynamics cannot be "
                 "solved at this pose (singular KKT matrix)", q0[0], q0[1]);
        return -1;
    }
    return 0;
}

/* ---- parameters ------------------------------------------------------------------ */

/* Robot parameters by value reference (NULL if vr is not one). */
static double *param_ptr(fb_data *d, uint32_t vr)
{
    fb_params *p = &d->par;
    switch (vr) {
    case FB_VR_FRICTION_FV: return &p->fv;
    case FB_VR_FRICTION_FC: return &p->fc;
    case FB_VR_FRICTION_VSMOOTH: return &p->v_smooth;
    case FB_VR_GEOMETRY_D: return &p->d;
    case FB_VR_GEOMETRY_L1: return &p->l1;
    case FB_VR_GEOMETRY_L2: return &p->l2;
    case FB_VR_INERTIA_I1: return &p->I1;
    case FB_VR_INERTIA_M1: return &p->m1;
    case FB_VR_INERTIA_S1: return &p->s1;
    case FB_VR_INERTIA_M2: return &p->m2;
    case FB_VR_INERTIA_S2: return &p->s2;
    case FB_VR_INERTIA_I2: return &p->I2;
    case FB_VR_PAYLOAD_MP: return &p->mp;
    case FB_VR_DRIVE_TAUMAX: return &p->tau_max;
    case FB_VR_GRAVITY_G: return &p->g;
    case FB_VR_GRAVITY_TILT: return &p->tilt;
    case FB_VR_Q0_1: return &d->q0[0];
    case FB_VR_Q0_2: return &d->q0[1];
    case FB_VR_QD0_1: return &d->qd0[0];
    case FB_VR_QD0_2: return &d->qd0[1];
    case FB_VR_SOLVER_RTOL: return &d->rtol;
    case FB_VR_SOLVER_ATOL: return &d->atol;
    case FB_VR_SOLVER_MAXSTEP: return &d->max_step;
    case FB_VR_TAU_1: return &d->tau[0];
    case FB_VR_TAU_2: return &d->tau[1];
    case FB_VR_FEXT_X: return &d->fext[0];
    case FB_VR_FEXT_Y: return &d->fext[1];
    }
    return NULL;
}

static const char *var_name(uint32_t vr)
{
    const fmu_var_info *v = fmu_find_var(&FMU_MODEL, vr);
    return v ? v->name : "?";
}

/* ---- instance life cycle --------------------------------------------------------- */

static void free_solver(fb_model *m)
{
    if (m->ida) IDAFree(&m->ida);
    if (m->LS) SUNLinSolFree(m->LS);
    if (m->A) SUNMatDestroy(m->A);
    if (m->yv) N_VDestroy(m->yv);
    if (m->ypv) N_VDestroy(m->ypv);
    if (m->idv) N_VDestroy(m->idv);
    m->ida = NULL;
    m->LS = NULL;
    m->A = NULL;
    m->yv = m->ypv = m->idv = NULL;
    if (m->erk) ERKStepFree(&m->erk);
    if (m->xv) N_VDestroy(m->xv);
    m->erk = NULL;
    m->xv = NULL;
}

static void fb_free(void *mv)
{
    fb_model *m = mv;
    if (!m) return;
    free_solver(m);
    if (m->ctx) SUNContext_Free(&m->ctx);
    free(m);
}

static fmu_status fb_set_real(void *mv, uint32_t vr, double value);
static fmu_status fb_set_integer(void *mv, uint32_t vr, int32_t value);

static void *fb_instantiate(fmu_env *env, const char *resource_dir)
{
    (void)resource_dir;
    fb_model *m = calloc(1, sizeof *m);
    if (!m) return NULL;
    m->env = env;
    m->d.magic = STATE_MAGIC;
    m->d.par = fb_params_default();
    /* every start value from the generated table (never typed twice) */
    for (size_t i = 0; i < FB_N_STARTS; i++) {
        const fmu_var_info *v = fmu_find_var(&FMU_MODEL, FB_STARTS[i].vr);
        fmu_status st = v->type == FMU_REAL ? fb_set_real(m, v->vr, FB_STARTS[i].start)
                                            : fb_set_integer(m, v->vr, (int32_t)FB_STARTS[i].start);
        if (st != FMU_OK) {
            fb_free(m);
            return NULL;
        }
    }
    if (SUNContext_Create(FB_SUN_COMM, &m->ctx) != 0) {
        fmu_logf(env, FMU_ERROR, FMU_LOG_ERROR, "SUNContext_Create failed");
        fb_free(m);
        return NULL;
    }
    return m;
}

static fmu_status fb_enter_init(void *mv, const fmu_experiment *exp)
{
    fb_model *m = mv;
    m->d.t = exp->start_time;
    /* The importer's tolerance may tighten solver.rtol, never loosen it: tools pass their own
     * defaults (often 1e-4..1e-6), which must not silently cost the plant its accuracy. */
    if (exp->tolerance_defined && exp->tolerance < m->d.rtol) {
        fmu_logf(m->env, FMU_OK, FMU_LOG_EVENTS,
                 "experiment tolerance = %g tightens solver.rtol from %g", exp->tolerance, m->d.rtol);
        m->d.rtol = exp->tolerance;
    }
    return FMU_OK;
}

static int ida_ok(fb_model *m, int flag, const char *what)
{
    if (flag >= 0) return 1;
    fmu_logf(m->env, FMU_ERROR, FMU_LOG_ERROR, "%s failed with flag %d", what, flag);
    return 0;
}

static int set_tolerances(fb_model *m)
{
    return ida_ok(m, IDAWFtolerances(m->ida, ewt_fn), "IDAWFtolerances") &&
           ida_ok(m, IDASetMaxStep(m->ida, m->d.max_step), "IDASetMaxStep");
}

/* First step after a (re)start, where IDA runs backward Euler: its local error on the positions
 * is ~h^2/2 |p''|, so h = sqrt(2 / |p''|_wrms) would just pass; half of it leaves room for the
 * velocities' error (measured: fewest steps per restart). IDA's own guess, from |p'|, is far
 * smaller and costs ~15 step doublings per restart; a restart happens at every torque change. */
static double initial_step(const fb_model *m)
{
    double s = 0.0;
    for (int i = 0; i < 4; i++) {
        double w = m->d.yp[4 + i] / tolerance(m, i, m->d.y[i]); /* p'' = v' */
        s += w * w;
    }
    double wrms = sqrt(s / 4.0);
    return wrms > 0.0 ? fmin(1e-3, 0.5 * sqrt(2.0 / wrms)) : 0.0; /* 0: IDA's own estimate */
}

/* The integrator's counters of the current run: steps, residual (DOPRI5: KKT) evaluations,
 * Jacobian evaluations. */
static void ida_counts(const fb_model *m, int64_t c[3])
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

/* (Re)start IDA at d.t from d.y, d.yp. */
static int start_solver(fb_model *m)
{
    applied(&m->d, m->d.tau_hist);
    memcpy(m->d.fext_hist, m->d.fext, sizeof m->d.fext);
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
        if (!ida_ok(m, IDASetErrHandlerFn(m->ida, err_fn, m), "IDASetErrHandlerFn") ||
            !ida_ok(m, IDAInit(m->ida, res_fn, m->d.t, m->yv, m->ypv), "IDAInit") ||
            !ida_ok(m, IDASetUserData(m->ida, m), "IDASetUserData") ||
            !ida_ok(m, IDASetId(m->ida, m->idv), "IDASetId") ||
            !ida_ok(m, IDASetSuppressAlg(m->ida, SUNTRUE), "IDASetSuppressAlg") ||
            !ida_ok(m, IDASetMaxNumSteps(m->ida, 100000), "IDASetMaxNumSteps"))
            return 0;
        m->A = SUNDenseMatrix(NY, NY, m->ctx);
        m->LS = fb_small_dense_ls(NY, m->ctx);
        if (!m->A || !m->LS || !ida_ok(m, IDASetLinearSolver(m->ida, m->LS, m->A), "IDASetLinearSolver") ||
            !ida_ok(m, IDASetJacFn(m->ida, jac_fn), "IDASetJacFn"))
            return 0;
    } else {
        int64_t c[3];
        ida_counts(m, c);
        m->d.steps_before += c[0];
        m->d.res_before += c[1];
        m->d.jac_before += c[2];
        memcpy(N_VGetArrayPointer(m->yv), m->d.y, sizeof m->d.y);
        memcpy(N_VGetArrayPointer(m->ypv), m->d.yp, sizeof m->d.yp);
        if (!ida_ok(m, IDAReInit(m->ida, m->d.t, m->yv, m->ypv), "IDAReInit")) return 0;
    }
    return set_tolerances(m) && ida_ok(m, IDASetInitStep(m->ida, initial_step(m)), "IDASetInitStep");
}

/* Consistent initial state for the current parameters (cached until a parameter changes). */
static fmu_status ensure_consistent(fb_model *m)
{
    if (m->d.initialized || m->d.consistent) return FMU_OK;
    char msg[400];
    if (fb_params_check(&m->d.par, msg, sizeof msg) != 0) {
        fmu_logf(m->env, FMU_ERROR, FMU_LOG_ERROR, "robot parameters: %s", msg);
        return FMU_ERROR;
    }
    double ta[2];
    applied(&m->d, ta);
    if (fb_plant_consistent_state(&m->d.par, m->d.q0, m->d.qd0, m->d.amode0, ta, m->d.y, m->d.yp,
                                  msg, sizeof msg) != 0) {
        fmu_logf(m->env, FMU_ERROR, FMU_LOG_ERROR, "initial state: %s", msg);
        return FMU_ERROR;
    }
    m->d.consistent = 1;
    return FMU_OK;
}

static fmu_status fb_exit_init(void *mv)
{
    fb_model *m = mv;
    if (ensure_consistent(m) != FMU_OK) return FMU_ERROR;
    double ta[2];
    applied(&m->d, ta);
    if ((m->d.fext[0] != 0.0 || m->d.fext[1] != 0.0) &&
        consistent_derivatives_f(&m->d.par, ta, m->d.fext, m->d.y, m->d.yp) != 0) {
        fmu_logf(m->env, FMU_ERROR, FMU_LOG_ERROR, "initial state: singular KKT matrix");
        return FMU_ERROR;
    }
    if (m->d.method == FB_METHOD_IDA && !start_solver(m)) return FMU_ERROR;
    applied(&m->d, m->d.tau_hist);
    m->d.rk_h = 0.0;
    m->d.rk_steps = m->d.rk_evals = 0;
    m->d.initialized = 1;
    fmu_logf(m->env, FMU_OK, FMU_LOG_EVENTS,
             "initialized at t = %g: q = (%g, %g) rad, phi = (%g, %g) rad, kappa = %g, rtol = %g, atol = %g, %s",
             m->d.t, m->d.y[0], m->d.y[1], m->d.y[2], m->d.y[3], fb_kappa(m->d.y + 2), m->d.rtol, m->d.atol,
             m->d.method == FB_METHOD_IDA ? "IDA (solver.method = 1)" : "Dormand-Prince 5(4) (solver.method = 2)");
    return FMU_OK;
}

static int rk_advance(fb_model *m, double t, double tout);

/* Projects the state reached at tout onto the constraints (the residual before is kept for
 * constraint.residualSolver). */
static void finish_step(fb_model *m, double tout)
{
    double Phi[2];
    fb_constraint(&m->d.par, m->d.y, Phi);
    m->d.res_solver = hypot(Phi[0], Phi[1]);
    fb_plant_project(&m->d.par, m->d.y);
    m->d.t = tout;
}

static fmu_status fb_do_step(void *mv, double t, double h)
{
    fb_model *m = mv;
    double tout = t + h, tret = t, ta[2];
    applied(&m->d, ta);
    if (m->d.method == FB_METHOD_DOPRI5) {
        /* one-step method: it starts from the projected state, a torque change needs nothing */
        if (rk_advance(m, t, tout) != 0) return FMU_ERROR;
        finish_step(m, tout);
        /* lambda and v' of the reported state */
        if (consistent_derivatives_f(&m->d.par, ta, m->d.fext, m->d.y, m->d.yp) != 0) {
            fmu_logf(m->env, FMU_ERROR, FMU_LOG_ERROR, "doStep at t = %.9g: singular KKT matrix", tout);
            return FMU_ERROR;
        }
        return FMU_OK;
    }
    if (ta[0] != m->d.tau_hist[0] || ta[1] != m->d.tau_hist[1] || m->d.fext[0] != m->d.fext_hist[0] ||
        m->d.fext[1] != m->d.fext_hist[1]) {
        /* a torque step is a discontinuity of v': restart IDA from consistent (v', lambda).
         * Measured alternatives (BENCHMARKS.md): no restart with a stop time at every
         * communication point (IDA's error test then finds the jump itself) costs 1.4x more, a
         * first step from IDA's last step or from a fraction of h no less. */
        if (consistent_derivatives_f(&m->d.par, ta, m->d.fext, m->d.y, m->d.yp) != 0) {
            fmu_logf(m->env, FMU_ERROR, FMU_LOG_ERROR, "doStep at t = %.9g: singular KKT matrix", t);
            return FMU_ERROR;
        }
        if (!start_solver(m)) return FMU_ERROR;
    }
    /* No stop time: while the torques stay the same IDA steps freely (past tout if it likes)
     * and returns y(tout), y'(tout) by its interpolant; a torque change restarts it above,
     * from that interpolated state at the communication point. */
    int flag = IDASolve(m->ida, tout, &tret, m->yv, m->ypv, IDA_NORMAL);
    if (flag < 0) {
        fmu_logf(m->env, FMU_ERROR, FMU_LOG_ERROR,
                 "IDASolve failed (flag %d) at t = %.9g stepping from %.9g to %.9g; kappa = %g", flag,
                 tret, t, tout, fb_kappa(N_VGetArrayPointer(m->yv) + 2));
        return FMU_ERROR;
    }
    memcpy(m->d.y, N_VGetArrayPointer(m->yv), sizeof m->d.y);
    memcpy(m->d.yp, N_VGetArrayPointer(m->ypv), sizeof m->d.yp);
    /* IDA's interpolant at tout closes the loop only to the local error (~1e-9 m at rtol 1e-8):
     * the reported state (and a restart from it) is projected back onto the constraints. The
     * integrator's own state is not touched. */
    finish_step(m, tout);
    return FMU_OK;
}

/* ---- DOPRI5: ARKODE ERKStep, Dormand-Prince 5(4), on the index-1 ODE ------------------- */

/* x = (p, v): x' = (v, a) with a from the KKT system (regular at Type 2 singularities), the
 * torques held over the communication step. */
static int erk_rhs(sunrealtype t, N_Vector xv, N_Vector fv, void *user)
{
    (void)t;
    fb_model *m = user;
    double ta[2], y[12] = {0}, yp[12];
    applied(&m->d, ta);
    memcpy(y, N_VGetArrayPointer(xv), 8 * sizeof(double));
    m->d.rk_evals++;
    if (consistent_derivatives_f(&m->d.par, ta, m->d.fext, y, yp) != 0) return -1;
    memcpy(N_VGetArrayPointer(fv), yp, 8 * sizeof(double));
    return 0;
}

/* The error weights of tolerance() (the same as IDA's) on x = (p, v). */
static int erk_ewt(N_Vector xv, N_Vector ewt, void *user)
{
    const fb_model *m = user;
    const double *x = N_VGetArrayPointer(xv);
    double *w = N_VGetArrayPointer(ewt);
    for (int i = 0; i < 8; i++) w[i] = 1.0 / tolerance(m, i, x[i]);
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
    m->xv = N_VNew_Serial(8, m->ctx);
    if (m->xv) {
        N_VEnableFusedOps_Serial(m->xv, SUNTRUE); /* one loop per stage sum, not one per term */
        memcpy(N_VGetArrayPointer(m->xv), m->d.y, 8 * sizeof(double));
        m->erk = ERKStepCreate(erk_rhs, t, m->xv, m->ctx);
    }
    const int ok =
        m->erk && ida_ok(m, ERKStepSetErrHandlerFn(m->erk, err_fn, m), "ERKStepSetErrHandlerFn") &&
        ida_ok(m, ERKStepSetUserData(m->erk, m), "ERKStepSetUserData") &&
        ida_ok(m, ERKStepSetTableNum(m->erk, ARKODE_DORMAND_PRINCE_7_4_5), "ERKStepSetTableNum") &&
        ida_ok(m, ERKStepSetAdaptivityMethod(m->erk, ARK_ADAPT_I, 1, 0, NULL), "ERKStepSetAdaptivityMethod") &&
        ida_ok(m, ERKStepWFtolerances(m->erk, erk_ewt), "ERKStepWFtolerances") &&
        ida_ok(m, ERKStepSetInterpolantType(m->erk, ARK_INTERP_LAGRANGE), "ERKStepSetInterpolantType") &&
        ida_ok(m, ERKStepSetMaxNumSteps(m->erk, RK_MAX_STEPS), "ERKStepSetMaxNumSteps");
    if (!ok) { /* not half set up: the next step tries again */
        if (!m->erk) fmu_logf(m->env, FMU_ERROR, FMU_LOG_ERROR, "ERKStepCreate failed (out of memory?)");
        if (m->erk) ERKStepFree(&m->erk);
        if (m->xv) N_VDestroy(m->xv);
        m->erk = NULL;
        m->xv = NULL;
    }
    return ok;
}

/* Integrates d.y's (p, v) from t to tout with the torques held: ERKStep restarted (Reset) from
 * the projected state at t with the step size it proposed at the end of the last communication
 * step, stop time tout. Returns 0, or -1 with a logged message. */
static int rk_advance(fb_model *m, double t, double tout)
{
    if (!erk_create(m, t)) return -1;
    memcpy(N_VGetArrayPointer(m->xv), m->d.y, 8 * sizeof(double));
    long n0 = 0, n1 = 0;
    double tret = t;
    if (!ida_ok(m, ERKStepReset(m->erk, t, m->xv), "ERKStepReset") ||
        !ida_ok(m, ERKStepSetInitStep(m->erk, m->d.rk_h), "ERKStepSetInitStep") ||
        !ida_ok(m, ERKStepSetMaxStep(m->erk, m->d.max_step), "ERKStepSetMaxStep") ||
        !ida_ok(m, ERKStepSetStopTime(m->erk, tout), "ERKStepSetStopTime"))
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

void fb_plant_project(const fb_params *par, double y[12])
{
    double Phi[2], J[2][4], r[2];
    fb_constraint(par, y, Phi);
    fb_constraint_jacobian(par, y, J);
    min_norm_correct(J, Phi, y); /* one Newton step: the residual is already ~1e-9 */
    fb_constraint_jacobian(par, y, J);
    for (int k = 0; k < 2; k++) r[k] = J[k][0] * y[4] + J[k][1] * y[5] + J[k][2] * y[6] + J[k][3] * y[7];
    min_norm_correct(J, r, y + 4);
}

static double fb_get_time(void *mv) { return ((fb_model *)mv)->d.t; }

/* ---- get / set ------------------------------------------------------------------- */

static fmu_status fb_set_real(void *mv, uint32_t vr, double value)
{
    fb_model *m = mv;
    double *p = param_ptr(&m->d, vr);
    if (!p) {
        fmu_logf(m->env, FMU_ERROR, FMU_LOG_ERROR, "Set: %s (vr %u) is not settable", var_name(vr), vr);
        return FMU_ERROR;
    }
    if (vr == FB_VR_TAU_1 || vr == FB_VR_TAU_2) {
        *p = value; /* saturation happens in the drive model, reported in tauApplied / saturated */
        if (!m->d.initialized) m->d.consistent = 0; /* the initial v', lambda depend on it */
        return FMU_OK;
    }
    if (vr == FB_VR_FEXT_X || vr == FB_VR_FEXT_Y) {
        *p = value; /* exit_init and every step take it into v', lambda (the FMI layer rejects NaN) */
        return FMU_OK;
    }
    fb_data trial = m->d;
    *param_ptr(&trial, vr) = value;
    char msg[400];
    const char *bad = NULL;
    if (fb_params_check(&trial.par, msg, sizeof msg) != 0) bad = msg;
    else if (vr == FB_VR_SOLVER_RTOL && !(value > 0.0 && value < 1.0)) bad = "must be in (0, 1)";
    else if (vr == FB_VR_SOLVER_ATOL && !(value > 0.0)) bad = "must be > 0";
    else if (vr == FB_VR_SOLVER_MAXSTEP && !(value >= 0.0)) bad = "must be >= 0 (0 = unlimited)";
    if (bad) {
        fmu_logf(m->env, FMU_ERROR, FMU_LOG_ERROR, "Set: %s = %g rejected (%s); previous value %g kept",
                 var_name(vr), value, bad, *p);
        return FMU_ERROR;
    }
    *p = value;
    m->d.consistent = 0;
    return FMU_OK;
}

static fmu_status fb_set_integer(void *mv, uint32_t vr, int32_t value)
{
    fb_model *m = mv;
    if (vr == FB_VR_ASSEMBLYMODE0) {
        if (value != 1 && value != -1) {
            fmu_logf(m->env, FMU_ERROR, FMU_LOG_ERROR,
                     "Set: assemblyMode0 = %d rejected (must be +1 or -1); previous value %d kept",
                     (int)value, (int)m->d.amode0);
            return FMU_ERROR;
        }
        m->d.amode0 = value;
    } else if (vr == FB_VR_SOLVER_METHOD) {
        if (value != FB_METHOD_IDA && value != FB_METHOD_DOPRI5) {
            fmu_logf(m->env, FMU_ERROR, FMU_LOG_ERROR,
                     "Set: solver.method = %d rejected (must be 1 = IDA or 2 = Dormand-Prince); previous "
                     "value %d kept", (int)value, (int)m->d.method);
            return FMU_ERROR;
        }
        m->d.method = value;
    } else if (vr == FB_VR_ENCODER_COUNTSPERREV) {
        if (value < 0) {
            fmu_logf(m->env, FMU_ERROR, FMU_LOG_ERROR,
                     "Set: encoder.countsPerRev = %d rejected (must be >= 0, 0 = ideal); previous value %d kept",
                     (int)value, (int)m->d.cpr);
            return FMU_ERROR;
        }
        m->d.cpr = value;
    } else {
        fmu_logf(m->env, FMU_ERROR, FMU_LOG_ERROR, "Set: %s (vr %u) is not settable", var_name(vr), vr);
        return FMU_ERROR;
    }
    m->d.consistent = 0;
    return FMU_OK;
}

static double quantize(double q, int cpr)
{
    if (cpr <= 0) return q;
    const double step = 2.0 * 3.14159265358979323846 / cpr;
    return step * floor(q / step + 0.5);
}

static fmu_status fb_get_real(void *mv, uint32_t vr, double *value)
{
    fb_model *m = mv;
    double *pp = param_ptr(&m->d, vr);
    if (pp) {
        *value = *pp;
        return FMU_OK;
    }
    if (ensure_consistent(m) != FMU_OK) return FMU_ERROR;
    const fb_params *par = &m->d.par;
    const double *y = m->d.y, *p = y, *v = y + 4;
    double ta[2], B1[2], B2[2], Phi[2], J[2][4];
    applied(&m->d, ta);
    switch (vr) {
    case FB_VR_Q_1: *value = quantize(p[0], m->d.cpr); break;
    case FB_VR_Q_2: *value = quantize(p[1], m->d.cpr); break;
    case FB_VR_QTRUE_1: *value = p[0]; break;
    case FB_VR_QTRUE_2: *value = p[1]; break;
    case FB_VR_QD_1: *value = v[0]; break;
    case FB_VR_QD_2: *value = v[1]; break;
    case FB_VR_PHI_1: *value = p[2]; break;
    case FB_VR_PHI_2: *value = p[3]; break;
    case FB_VR_PHID_1: *value = v[2]; break;
    case FB_VR_PHID_2: *value = v[3]; break;
    case FB_VR_EE_X: *value = -0.5 * par->d + par->l1 * cos(p[0]) + par->l2 * cos(p[2]); break;
    case FB_VR_EE_Y: *value = par->l1 * sin(p[0]) + par->l2 * sin(p[2]); break;
    case FB_VR_EE_VX: *value = -par->l1 * sin(p[0]) * v[0] - par->l2 * sin(p[2]) * v[2]; break;
    case FB_VR_EE_VY: *value = par->l1 * cos(p[0]) * v[0] + par->l2 * cos(p[2]) * v[2]; break;
    case FB_VR_KAPPA: *value = fb_kappa(p + 2); break;
    case FB_VR_CONSTRAINT_RESIDUAL:
        fb_constraint(par, p, Phi);
        *value = hypot(Phi[0], Phi[1]);
        break;
    case FB_VR_CONSTRAINT_RESIDUALSOLVER:
        if (m->d.initialized) {
            *value = m->d.res_solver;
        } else {
            fb_constraint(par, p, Phi);
            *value = hypot(Phi[0], Phi[1]);
        }
        break;
    case FB_VR_CONSTRAINT_VELOCITYRESIDUAL:
        fb_constraint_jacobian(par, p, J);
        *value = hypot(J[0][0] * v[0] + J[0][1] * v[1] + J[0][2] * v[2] + J[0][3] * v[3],
                       J[1][0] * v[0] + J[1][1] * v[1] + J[1][2] * v[2] + J[1][3] * v[3]);
        break;
    case FB_VR_ENERGY_KINETIC: *value = fb_kinetic_energy(par, p, v); break;
    case FB_VR_ENERGY_POTENTIAL: *value = fb_potential_energy(par, p); break;
    case FB_VR_ENERGY_TOTAL: *value = fb_kinetic_energy(par, p, v) + fb_potential_energy(par, p); break;
    case FB_VR_ELBOW1_X: fb_elbows(par, p, B1, B2); *value = B1[0]; break;
    case FB_VR_ELBOW1_Y: fb_elbows(par, p, B1, B2); *value = B1[1]; break;
    case FB_VR_ELBOW2_X: fb_elbows(par, p, B1, B2); *value = B2[0]; break;
    case FB_VR_ELBOW2_Y: fb_elbows(par, p, B1, B2); *value = B2[1]; break;
    case FB_VR_LAMBDA_1: *value = y[8]; break;
    case FB_VR_LAMBDA_2: *value = y[9]; break;
    case FB_VR_TAUAPPLIED_1: *value = ta[0]; break;
    case FB_VR_TAUAPPLIED_2: *value = ta[1]; break;
    default:
        fmu_logf(m->env, FMU_ERROR, FMU_LOG_ERROR, "GetReal: %s (vr %u) has no value", var_name(vr), vr);
        return FMU_ERROR;
    }
    if (!isfinite(*value)) { /* e.g. qd0 = 1e300: the energies overflow; never an OK with NaN/inf */
        fmu_logf(m->env, FMU_ERROR, FMU_LOG_ERROR, "GetReal: %s = %g is not finite (state at t = %g s)",
                 var_name(vr), *value, m->d.t);
        return FMU_ERROR;
    }
    return FMU_OK;
}

static fmu_status fb_get_integer(void *mv, uint32_t vr, int32_t *value)
{
    fb_model *m = mv;
    switch (vr) {
    case FB_VR_ASSEMBLYMODE0: *value = m->d.amode0; return FMU_OK;
    case FB_VR_ENCODER_COUNTSPERREV: *value = m->d.cpr; return FMU_OK;
    case FB_VR_SOLVER_METHOD: *value = m->d.method; return FMU_OK;
    case FB_VR_ASSEMBLYMODE: {
        if (ensure_consistent(m) != FMU_OK) return FMU_ERROR;
        double k = fb_kappa(m->d.y + 2);
        *value = k > 0.0 ? 1 : (k < 0.0 ? -1 : 0);
        return FMU_OK;
    }
    case FB_VR_SOLVER_NSTEPS:
    case FB_VR_SOLVER_NRESIDUALEVALS:
    case FB_VR_SOLVER_NJACOBIANEVALS: {
        int64_t c[3];
        ida_counts(m, c);
        *value = (int32_t)(vr == FB_VR_SOLVER_NSTEPS ? m->d.steps_before + c[0] + m->d.rk_steps
                           : vr == FB_VR_SOLVER_NRESIDUALEVALS ? m->d.res_before + c[1] + m->d.rk_evals
                                                              : m->d.jac_before + c[2]);
        return FMU_OK;
    }
    }
    fmu_logf(m->env, FMU_ERROR, FMU_LOG_ERROR, "GetInteger: %s (vr %u) has no value", var_name(vr), vr);
    return FMU_ERROR;
}

static fmu_status fb_get_boolean(void *mv, uint32_t vr, int *value)
{
    fb_model *m = mv;
    if (vr == FB_VR_SATURATED_1 || vr == FB_VR_SATURATED_2) {
        int i = vr == FB_VR_SATURATED_1 ? 0 : 1;
        *value = fabs(m->d.tau[i]) > m->d.par.tau_max;
        return FMU_OK;
    }
    fmu_logf(m->env, FMU_ERROR, FMU_LOG_ERROR, "GetBoolean: %s (vr %u) has no value", var_name(vr), vr);
    return FMU_ERROR;
}

/* ---- FMU state ------------------------------------------------------------------- */

static size_t fb_state_size(void *mv)
{
    (void)mv;
    return sizeof(fb_data);
}

static fmu_status fb_state_save(void *mv, void *buf)
{
    fb_model *m = mv;
    fb_data d = m->d;
    int64_t c[3];
    ida_counts(m, c);
    d.steps_before += c[0];
    d.res_before += c[1];
    d.jac_before += c[2];
    memcpy(buf, &d, sizeof d);
    return FMU_OK;
}

static fmu_status fb_state_restore(void *mv, const void *buf)
{
    fb_model *m = mv;
    fb_data d;
    memcpy(&d, buf, sizeof d);
    char msg[400];
    if (d.magic != STATE_MAGIC || fb_params_check(&d.par, msg, sizeof msg) != 0) {
        fmu_logf(m->env, FMU_ERROR, FMU_LOG_ERROR, "SetFMUstate: not a valid FiveBar state");
        return FMU_ERROR;
    }
    m->d = d;
    if (d.initialized && d.method == FB_METHOD_IDA) {
        /* IDA restarts (order 1) from the saved y, yp: results equal the uninterrupted run
         * within the solver tolerance, not bit for bit (DOPRI5 has no history: bit for bit) */
        if (!start_solver(m)) return FMU_ERROR;
        m->d.steps_before = d.steps_before; /* start_solver added the old run's counts */
        m->d.res_before = d.res_before;
        m->d.jac_before = d.jac_before;
    }
    return FMU_OK;
}

const fmu_model_desc FMU_MODEL = {
    .api_version = FMU_MODEL_API_VERSION,
    .model_identifier = FB_MODEL_IDENTIFIER,
    .instantiation_token = FB_INSTANTIATION_TOKEN,
    .vars = FB_VARS,
    .n_vars = FB_N_VARS,
    .instantiate = fb_instantiate,
    .free_instance = fb_free,
    .enter_init = fb_enter_init,
    .exit_init = fb_exit_init,
    .do_step = fb_do_step,
    .get_time = fb_get_time,
    .get_real = fb_get_real,
    .set_real = fb_set_real,
    .get_integer = fb_get_integer,
    .set_integer = fb_set_integer,
    .get_boolean = fb_get_boolean,
    .set_boolean = NULL,
    .state_size = fb_state_size,
    .state_save = fb_state_save,
    .state_restore = fb_state_restore,
};
