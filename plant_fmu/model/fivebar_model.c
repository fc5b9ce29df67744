/* FiveBar plant model behind the generic fmu_model.h interface (packaged as FMI 2.0 and 3.0
 * by plant_fmu/fmi/): variables, parameters, instance life cycle, communication steps and FMU
 * state. The equations are in fivebar_equations.c, the integrators in fivebar_ida.c
 * (solver.method = 1) and fivebar_erk.c (solver.method = 2, default); fivebar_plant.h lists
 * the parts. Phi_p has full rank at Type 2 singularities, so both stay regular through them. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <arkode/arkode_erkstep.h>
#include <ida/ida.h>
#include <sundials/sundials_linearsolver.h>

#include "fivebar_mechanics.h"
#include "fivebar_model.h"
#include "fivebar_plant.h"
#include "fivebar_variables.h"

#if SUNDIALS_VERSION_MAJOR >= 7
#define FB_SUN_COMM SUN_COMM_NULL
#else
#define FB_SUN_COMM NULL
#endif

#define STATE_MAGIC 0x4642504c414e5434ull /* "FBPLANT4" (fb_data layout with tau_acted) */

static double sat(double tau, double tmax) { return tau > tmax ? tmax : (tau < -tmax ? -tmax : tau); }

fb_loads fb_applied_loads(const fb_data *d)
{
    fb_loads ld = {{sat(d->tau[0], d->par.tau_max), sat(d->tau[1], d->par.tau_max)},
                   {d->fext[0], d->fext[1]}};
    return ld;
}

int fb_sun_ok(fb_model *m, int flag, const char *what)
{
    if (flag >= 0) return 1;
    fmu_logf(m->env, FMU_ERROR, FMU_LOG_ERROR, "%s failed with flag %d", what, flag);
    return 0;
}

void fb_sun_err(int code, const char *module, const char *function, char *msg, void *user)
{
    fb_model *m = user;
    fmu_logf(m->env, code < 0 ? FMU_ERROR : FMU_WARNING, code < 0 ? FMU_LOG_ERROR : FMU_LOG_WARNING,
             "%s %s (flag %d): %s", module, function, code, msg);
}

void fb_solvers_free(fb_model *m)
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

static void fb_free(void *mv)
{
    fb_model *m = mv;
    if (!m) return;
    fb_solvers_free(m);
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

/* Consistent initial state for the current parameters (cached until a parameter changes). */
static fmu_status ensure_consistent(fb_model *m)
{
    if (m->d.initialized || m->d.consistent) return FMU_OK;
    char msg[400];
    if (fb_params_check(&m->d.par, msg, sizeof msg) != 0) {
        fmu_logf(m->env, FMU_ERROR, FMU_LOG_ERROR, "robot parameters: %s", msg);
        return FMU_ERROR;
    }
    const fb_loads ld = fb_applied_loads(&m->d);
    if (fb_plant_consistent_state(&m->d.par, m->d.q0, m->d.qd0, m->d.amode0, &ld, m->d.y, m->d.yp,
                                  msg, sizeof msg) != 0) {
        fmu_logf(m->env, FMU_ERROR, FMU_LOG_ERROR, "initial state: %s", msg);
        return FMU_ERROR;
    }
    fb_eq_trig(m->d.y, &m->d.trig);
    m->d.consistent = 1;
    return FMU_OK;
}

static fmu_status fb_exit_init(void *mv)
{
    fb_model *m = mv;
    if (ensure_consistent(m) != FMU_OK) return FMU_ERROR;
    if (m->d.method == FB_METHOD_IDA && !fb_ida_start(m)) return FMU_ERROR;
    m->d.loads_hist = fb_applied_loads(&m->d);
    m->d.rk_h = 0.0;
    m->d.rk_steps = m->d.rk_evals = 0;
    m->d.initialized = 1;
    fmu_logf(m->env, FMU_OK, FMU_LOG_EVENTS,
             "initialized at t = %g: q = (%g, %g) rad, phi = (%g, %g) rad, kappa = %g, rtol = %g, atol = %g, %s",
             m->d.t, m->d.y[0], m->d.y[1], m->d.y[2], m->d.y[3], fb_kappa(m->d.y + 2), m->d.rtol, m->d.atol,
             m->d.method == FB_METHOD_IDA      ? "IDA (solver.method = 1)"
             : m->d.method == FB_METHOD_DOPRI5 ? "Dormand-Prince 5(4) (solver.method = 2)"
                                               : "RK4, fixed step (solver.method = 3)");
    return FMU_OK;
}

/* The reported state at tout: projected onto the constraints (the integrator's residual
 * before is kept for constraint.residualSolver). ERKStep's v' and lambda of it are computed
 * when an output needs them (derivatives_of_step), with the loads of this step. */
static void finish_step(fb_model *m, double tout)
{
    m->d.res_solver = fb_plant_project(&m->d.par, m->d.y, m->end_trig_valid ? &m->end_trig : NULL, &m->d.trig);
    m->end_trig_valid = 0;
    m->d.t = tout;
    if (m->d.method == FB_METHOD_IDA) return; /* yp, lambda: IDA's own */
    m->d.loads_step = fb_applied_loads(&m->d);
    m->d.derivs_pending = 1;
}

/* v' and lambda of the reported state under the loads of the step that reached it (a torque
 * set after that step does not change them). 0, or -1 after logging. */
static int derivatives_of_step(fb_model *m)
{
    if (!m->d.derivs_pending) return 0;
    double a[4], lam[2];
    if (fb_eq_accel(&m->d.par, &m->d.loads_step, &m->d.trig, m->d.y + 4, a, lam) != 0) {
        fmu_logf(m->env, FMU_ERROR, FMU_LOG_ERROR, "t = %.9g: singular KKT matrix (all links collinear?)",
                 m->d.t);
        return -1;
    }
    for (int i = 0; i < 4; i++) {
        m->d.yp[i] = m->d.y[4 + i];
        m->d.yp[4 + i] = a[i];
    }
    m->d.y[8] = lam[0];
    m->d.y[9] = lam[1];
    m->d.derivs_pending = 0;
    return 0;
}

static fmu_status fb_do_step(void *mv, double t, double h)
{
    fb_model *m = mv;
    const double tout = t + h;
    const fb_loads held = fb_applied_loads(&m->d); /* inputs cannot change during the step */
    /* ERKStep is one-step: it starts from the projected state, a load change needs nothing;
     * IDA restarts when the loads changed. IDA's interpolant at tout closes the loop only to
     * the local error (~1e-9 m at rtol 1e-8): the reported state (and a restart from it) is
     * projected back onto the constraints, IDA's own state is not touched. */
    const int rc = m->d.method == FB_METHOD_IDA ? fb_ida_advance(m, t, tout) : fb_erk_advance(m, t, tout);
    if (rc != 0) return FMU_ERROR;
    finish_step(m, tout);
    m->d.tau_acted[0] = held.tau[0];
    m->d.tau_acted[1] = held.tau[1];
    return FMU_OK;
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
    if (vr == FB_VR_TAU_1 || vr == FB_VR_TAU_2 || vr == FB_VR_FEXT_X || vr == FB_VR_FEXT_Y) {
        *p = value; /* saturation happens in the drive model, reported in tauApplied / saturated */
        if (!m->d.initialized) m->d.consistent = 0; /* the initial v', lambda depend on it */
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
        if (value != FB_METHOD_IDA && value != FB_METHOD_DOPRI5 && value != FB_METHOD_RK4) {
            fmu_logf(m->env, FMU_ERROR, FMU_LOG_ERROR,
                     "Set: solver.method = %d rejected (must be 1 = IDA, 2 = Dormand-Prince or 3 = RK4); "
                     "previous "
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

/* kappa = sin(phi2 - phi1) from the trig of the reported state (as fb_kappa) */
static double kappa(const fb_trig *t) { return t->s[3] * t->c[2] - t->c[3] * t->s[2]; }

/* A variable of the state (not a parameter) of a consistent instance */
static fmu_status state_value(fb_model *m, uint32_t vr, double *value)
{
    const fb_params *par = &m->d.par;
    const double *y = m->d.y, *p = y, *v = y + 4;
    const fb_trig *tr = &m->d.trig; /* of p */
    double B1[2], B2[2], Phi[2], E;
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
    case FB_VR_EE_X: *value = -0.5 * par->d + par->l1 * tr->c[0] + par->l2 * tr->c[2]; break;
    case FB_VR_EE_Y: *value = par->l1 * tr->s[0] + par->l2 * tr->s[2]; break;
    case FB_VR_EE_VX: *value = -par->l1 * tr->s[0] * v[0] - par->l2 * tr->s[2] * v[2]; break;
    case FB_VR_EE_VY: *value = par->l1 * tr->c[0] * v[0] + par->l2 * tr->c[2] * v[2]; break;
    case FB_VR_KAPPA: *value = kappa(tr); break;
    case FB_VR_CONSTRAINT_RESIDUAL:
        fb_eq_constraint(par, tr, Phi);
        *value = hypot(Phi[0], Phi[1]);
        break;
    case FB_VR_CONSTRAINT_RESIDUALSOLVER:
        if (m->d.initialized) {
            *value = m->d.res_solver;
        } else {
            fb_eq_constraint(par, tr, Phi);
            *value = hypot(Phi[0], Phi[1]);
        }
        break;
    case FB_VR_CONSTRAINT_VELOCITYRESIDUAL:
        fb_eq_velocity_residual(par, tr, v, Phi);
        *value = hypot(Phi[0], Phi[1]);
        break;
    case FB_VR_ENERGY_KINETIC: fb_eq_energy(par, tr, v, value, &E); break;
    case FB_VR_ENERGY_POTENTIAL: fb_eq_energy(par, tr, v, &E, value); break;
    case FB_VR_ENERGY_TOTAL: fb_eq_energy(par, tr, v, value, &E); *value += E; break;
    case FB_VR_ELBOW1_X: fb_elbows(par, p, B1, B2); *value = B1[0]; break;
    case FB_VR_ELBOW1_Y: fb_elbows(par, p, B1, B2); *value = B1[1]; break;
    case FB_VR_ELBOW2_X: fb_elbows(par, p, B1, B2); *value = B2[0]; break;
    case FB_VR_ELBOW2_Y: fb_elbows(par, p, B1, B2); *value = B2[1]; break;
    case FB_VR_LAMBDA_1:
    case FB_VR_LAMBDA_2:
        if (derivatives_of_step(m) != 0) return FMU_ERROR;
        *value = y[vr == FB_VR_LAMBDA_1 ? 8 : 9];
        break;
    case FB_VR_TAUAPPLIED_1: *value = fb_applied_loads(&m->d).tau[0]; break;
    case FB_VR_TAUAPPLIED_2: *value = fb_applied_loads(&m->d).tau[1]; break;
    case FB_VR_TAUACTED_1: *value = m->d.tau_acted[0]; break;
    case FB_VR_TAUACTED_2: *value = m->d.tau_acted[1]; break;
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

/* n values in one call (the bench reads its 9 outputs so): the consistency check once */
static fmu_status fb_get_reals(void *mv, const uint32_t vr[], size_t n, double values[])
{
    fb_model *m = mv;
    int consistent = 0;
    for (size_t i = 0; i < n; i++) {
        const double *pp = param_ptr(&m->d, vr[i]);
        if (pp) {
            values[i] = *pp;
            continue;
        }
        if (!consistent && ensure_consistent(m) != FMU_OK) return FMU_ERROR;
        consistent = 1;
        if (state_value(m, vr[i], &values[i]) != FMU_OK) return FMU_ERROR;
    }
    return FMU_OK;
}

static fmu_status fb_get_real(void *mv, uint32_t vr, double *value) { return fb_get_reals(mv, &vr, 1, value); }

static fmu_status fb_get_integer(void *mv, uint32_t vr, int32_t *value)
{
    fb_model *m = mv;
    switch (vr) {
    case FB_VR_ASSEMBLYMODE0: *value = m->d.amode0; return FMU_OK;
    case FB_VR_ENCODER_COUNTSPERREV: *value = m->d.cpr; return FMU_OK;
    case FB_VR_SOLVER_METHOD: *value = m->d.method; return FMU_OK;
    case FB_VR_ASSEMBLYMODE: {
        if (ensure_consistent(m) != FMU_OK) return FMU_ERROR;
        double k = kappa(&m->d.trig);
        *value = k > 0.0 ? 1 : (k < 0.0 ? -1 : 0);
        return FMU_OK;
    }
    case FB_VR_SOLVER_NSTEPS:
    case FB_VR_SOLVER_NRESIDUALEVALS:
    case FB_VR_SOLVER_NJACOBIANEVALS: {
        int64_t c[3];
        fb_ida_counts(m, c);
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
    if (derivatives_of_step(m) != 0) return FMU_ERROR;
    fb_data d = m->d;
    int64_t c[3];
    fb_ida_counts(m, c);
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
        if (!fb_ida_start(m)) return FMU_ERROR;
        m->d.steps_before = d.steps_before; /* fb_ida_start added the old run's counts */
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
    .get_reals = fb_get_reals,
    .set_real = fb_set_real,
    .get_integer = fb_get_integer,
    .set_integer = fb_set_integer,
    .get_boolean = fb_get_boolean,
    .set_boolean = NULL,
    .state_size = fb_state_size,
    .state_save = fb_state_save,
    .state_restore = fb_state_restore,
};
