/* FiveBarController FMU model: the controller library behind the reusable FMI layer
 * (plant_fmu/fmi/fmu_model.h). Variables: controller/fmu/variables.toml.
 *
 * Sampling: the control step runs once per communication point, on the inputs set
 * at that point, when an output is first read or at doStep, whichever comes first;
 * outputs then hold (ZOH) until new inputs arrive. The trajectory is read at
 * exitInitializationMode from the String parameter trajectory.file (an absolute path, a
 * relative one resolved against the process's working directory, or a file: URI), or
 * from <resources>/trajectory.csv when that is empty. */
#include <math.h>
#include <stdio.h>
#ifdef _WIN32
#include <direct.h>
#define getcwd _getcwd
#else
#include <unistd.h>
#endif
#include <stdlib.h>
#include <string.h>

#include "controller_variables.h"
#include "fivebar_controller.h"

#define STATE_MAGIC 0x46424331u /* "FBC1" */

/* crossingState is the Enumeration CrossingState of variables.toml: its items must be the
 * library's fbc_crossing_state, value for value */
_Static_assert(FBC_ENUM_CROSSINGSTATE_APPROACHING == FBC_CROSS_APPROACHING, "CrossingState approaching");
_Static_assert(FBC_ENUM_CROSSINGSTATE_INBAND == FBC_CROSS_IN_BAND, "CrossingState inBand");
_Static_assert(FBC_ENUM_CROSSINGSTATE_CROSSED == FBC_CROSS_CROSSED, "CrossingState crossed");
_Static_assert(FBC_ENUM_CROSSINGSTATE_RETURNED == FBC_CROSS_RETURNED, "CrossingState returned");

typedef struct {
    fmu_env *env;
    char *resource_dir;
    const char *traj_file; /* trajectory.file: the FMI layer's copy (valid until set again) */
    fbc_config cfg;
    fbc_trajectory *traj;
    fbc_controller *ctrl;
    double t, q[2], qd[2];
    double phi1;      /* passiveAngle: the passive-joint sensor's reading */
    double tau_applied[2]; /* tauApplied: the measured torque of the last step */
    int pending;      /* inputs set since the last control step */
    int last_fault;   /* fault already logged */
    fbc_output out;
} model;

/* What an FMU state holds besides the controller's own state. */
typedef struct {
    unsigned magic;
    double t, q[2], qd[2], phi1, tau_applied[2];
    int pending, last_fault;
    fbc_output out;
} saved;

static double *real_ptr(model *m, uint32_t vr)
{
    fbc_config *c = &m->cfg;
    fb_params *p = &c->model;
    switch (vr) {
    case FBC_VR_Q_1: return &m->q[0];
    case FBC_VR_Q_2: return &m->q[1];
    case FBC_VR_QD_1: return &m->qd[0];
    case FBC_VR_QD_2: return &m->qd[1];
    case FBC_VR_PASSIVEANGLE: return &m->phi1;
    case FBC_VR_TAUAPPLIED_1: return &m->tau_applied[0];
    case FBC_VR_TAUAPPLIED_2: return &m->tau_applied[1];
    case FBC_VR_KP_1: return &c->kp[0];
    case FBC_VR_KP_2: return &c->kp[1];
    case FBC_VR_KD_1: return &c->kd[0];
    case FBC_VR_KD_2: return &c->kd[1];
    case FBC_VR_KAPPAON: return &c->kappa_on;
    case FBC_VR_KAPPAOFF: return &c->kappa_off;
    case FBC_VR_FFADVANCE: return &c->ff_advance;
    case FBC_VR_TAUMAX_1: return &c->tau_max[0];
    case FBC_VR_TAUMAX_2: return &c->tau_max[1];
    case FBC_VR_QMIN_1: return &c->q_min[0];
    case FBC_VR_QMIN_2: return &c->q_min[1];
    case FBC_VR_QMAX_1: return &c->q_max[0];
    case FBC_VR_QMAX_2: return &c->q_max[1];
    case FBC_VR_QDMAX_1: return &c->qd_max[0];
    case FBC_VR_QDMAX_2: return &c->qd_max[1];
    case FBC_VR_FOLLOWINGERRORMAX: return &c->following_error_max;
    case FBC_VR_TYPE1MIN: return &c->type1_min;
    case FBC_VR_B1B2MIN: return &c->b1b2_min;
    case FBC_VR_TRAJTOL: return &c->traj_tol;
    case FBC_VR_STALEQDREFMIN: return &c->stale_qd_ref_min;
    case FBC_VR_MODESIGMAQ: return &c->mode.sigma_q;
    case FBC_VR_MODEDECIDELLR: return &c->mode.decide_llr;
    case FBC_VR_MODEKAPPABAND: return &c->mode.kappa_band;
    case FBC_VR_MODEREFMARGIN: return &c->mode_ref_margin;
    case FBC_VR_MODECERTAINMARGIN: return &c->mode_certain_margin;
    case FBC_VR_MODECERTAINHORIZON: return &c->mode_certain_horizon;
    case FBC_VR_MODECERTAINKAPPA: return &c->mode.certain_kappa;
    case FBC_VR_PLANTMODEL_GEOMETRY_D: return &p->d;
    case FBC_VR_PLANTMODEL_GEOMETRY_L1: return &p->l1;
    case FBC_VR_PLANTMODEL_GEOMETRY_L2: return &p->l2;
    case FBC_VR_PLANTMODEL_INERTIA_I1: return &p->I1;
    case FBC_VR_PLANTMODEL_INERTIA_M1: return &p->m1;
    case FBC_VR_PLANTMODEL_INERTIA_S1: return &p->s1;
    case FBC_VR_PLANTMODEL_INERTIA_M2: return &p->m2;
    case FBC_VR_PLANTMODEL_INERTIA_S2: return &p->s2;
    case FBC_VR_PLANTMODEL_INERTIA_I2: return &p->I2;
    case FBC_VR_PLANTMODEL_PAYLOAD_MP: return &p->mp;
    case FBC_VR_PLANTMODEL_FRICTION_FV: return &p->fv;
    case FBC_VR_PLANTMODEL_FRICTION_FC: return &p->fc;
    case FBC_VR_PLANTMODEL_FRICTION_VSMOOTH: return &p->v_smooth;
    case FBC_VR_PLANTMODEL_GRAVITY_G: return &p->g;
    case FBC_VR_PLANTMODEL_GRAVITY_TILT: return &p->tilt;
    }
    return NULL;
}

static void control_step(model *m)
{
    if (!m->ctrl || !m->pending) return;
    m->pending = 0;
    if (m->cfg.passive_sensor) fbc_set_passive_angle(m->ctrl, m->phi1);
    if (m->cfg.mode.applied_torque) fbc_set_applied_torque(m->ctrl, m->tau_applied);
    fbc_step(m->ctrl, m->t, m->q, m->qd, &m->out);
    if (m->out.fault && !m->last_fault)
        fmu_logf(m->env, FMU_WARNING, FMU_LOG_WARNING, "t = %g: controller fault %d: %s", m->t,
                 m->out.fault, m->out.fault_message);
    m->last_fault = m->out.fault;
}

static fmu_status set_real(void *mv, uint32_t vr, double v)
{
    model *m = mv;
    double *p = real_ptr(m, vr);
    if (!p) {
        fmu_logf(m->env, FMU_ERROR, FMU_LOG_ERROR, "value reference %u is not settable", vr);
        return FMU_ERROR;
    }
    *p = v;
    if ((vr >= FBC_VR_Q_1 && vr <= FBC_VR_QD_2) || vr == FBC_VR_PASSIVEANGLE ||
        vr == FBC_VR_TAUAPPLIED_1 || vr == FBC_VR_TAUAPPLIED_2)
        m->pending = 1; /* an input */
    return FMU_OK;
}

static fmu_status set_integer(void *mv, uint32_t vr, int32_t v)
{
    model *m = mv;
    switch (vr) {
    case FBC_VR_VARIANT: m->cfg.variant = (fbc_variant)v; return FMU_OK;
    case FBC_VR_PLANTMODEL_WORKINGMODE_1: m->cfg.model.working_mode[0] = v; return FMU_OK;
    case FBC_VR_PLANTMODEL_WORKINGMODE_2: m->cfg.model.working_mode[1] = v; return FMU_OK;
    case FBC_VR_STALESTEPS: m->cfg.stale_steps = v; return FMU_OK;
    case FBC_VR_MODEWINDOW: m->cfg.mode.window = v; return FMU_OK;
    case FBC_VR_MODEDELAYSTEPS: m->cfg.mode.delay_steps = v; return FMU_OK;
    case FBC_VR_MODECONFIRM: m->cfg.mode.confirm = v; return FMU_OK;
    case FBC_VR_MODEFITEXTRA: m->cfg.mode.fit_extra = v; return FMU_OK;
    case FBC_VR_MODEDECISION: m->cfg.mode.decision = v; return FMU_OK;
    case FBC_VR_FAILEDCROSSINGREACTION: m->cfg.failed_crossing_reaction = v; return FMU_OK;
    }
    fmu_logf(m->env, FMU_ERROR, FMU_LOG_ERROR, "value reference %u is not a settable Integer", vr);
    return FMU_ERROR;
}

static fmu_status set_boolean(void *mv, uint32_t vr, int v)
{
    model *m = mv;
    if (vr == FBC_VR_BLEND) {
        m->cfg.blend = v ? 1 : 0;
        return FMU_OK;
    }
    if (vr == FBC_VR_MODEESTIMATOR) {
        m->cfg.mode_estimator = v ? 1 : 0;
        return FMU_OK;
    }
    if (vr == FBC_VR_PASSIVESENSOR) {
        m->cfg.passive_sensor = v ? 1 : 0;
        return FMU_OK;
    }
    if (vr == FBC_VR_MODEAPPLIEDTORQUE) {
        m->cfg.mode.applied_torque = v ? 1 : 0;
        return FMU_OK;
    }
    fmu_logf(m->env, FMU_ERROR, FMU_LOG_ERROR, "value reference %u is not a settable Boolean", vr);
    return FMU_ERROR;
}

static fmu_status set_string(void *mv, uint32_t vr, const char *v)
{
    model *m = mv;
    if (vr == FBC_VR_TRAJECTORY_FILE) {
        m->traj_file = v; /* checked and loaded at exitInitializationMode */
        return FMU_OK;
    }
    fmu_logf(m->env, FMU_ERROR, FMU_LOG_ERROR, "value reference %u is not a settable String", vr);
    return FMU_ERROR;
}

static fmu_status get_real(void *mv, uint32_t vr, double *v)
{
    model *m = mv;
    control_step(m);
    const fbc_output *o = &m->out;
    double *p;
    switch (vr) {
    case FBC_VR_TAU_1: *v = o->tau[0]; return FMU_OK;
    case FBC_VR_TAU_2: *v = o->tau[1]; return FMU_OK;
    case FBC_VR_TAUDEMAND_1: *v = o->tau_demand[0]; return FMU_OK;
    case FBC_VR_TAUDEMAND_2: *v = o->tau_demand[1]; return FMU_OK;
    case FBC_VR_BLENDWEIGHT: *v = o->blend_weight; return FMU_OK;
    case FBC_VR_QREF_1: *v = o->q_ref[0]; return FMU_OK;
    case FBC_VR_QREF_2: *v = o->q_ref[1]; return FMU_OK;
    case FBC_VR_QDREF_1: *v = o->qd_ref[0]; return FMU_OK;
    case FBC_VR_QDREF_2: *v = o->qd_ref[1]; return FMU_OK;
    case FBC_VR_EE_XREF: *v = o->x_ref; return FMU_OK;
    case FBC_VR_EE_YREF: *v = o->y_ref; return FMU_OK;
    case FBC_VR_KAPPAREF: *v = o->kappa_ref; return FMU_OK;
    /* measured pose: 0 until a step has run (never NaN through FMI) */
    case FBC_VR_KAPPA: *v = isfinite(o->kappa) ? o->kappa : 0.0; return FMU_OK;
    case FBC_VR_EE_X: *v = isfinite(o->x) ? o->x : 0.0; return FMU_OK;
    case FBC_VR_EE_Y: *v = isfinite(o->y) ? o->y : 0.0; return FMU_OK;
    case FBC_VR_ERROR_1: *v = o->error[0]; return FMU_OK;
    case FBC_VR_ERROR_2: *v = o->error[1]; return FMU_OK;
    case FBC_VR_MODECONFIDENCE: *v = o->mode_conf; return FMU_OK;
    }
    if ((p = real_ptr(m, vr))) { *v = *p; return FMU_OK; }
    fmu_logf(m->env, FMU_ERROR, FMU_LOG_ERROR, "value reference %u is not a Real", vr);
    return FMU_ERROR;
}

static fmu_status get_integer(void *mv, uint32_t vr, int32_t *v)
{
    model *m = mv;
    control_step(m);
    switch (vr) {
    case FBC_VR_ACTIVEMODEL: *v = m->ctrl ? m->out.active_model : FBC_MODEL_NONE; return FMU_OK;
    case FBC_VR_FAULTCODE: *v = m->out.fault; return FMU_OK;
    case FBC_VR_STEPS: *v = (int32_t)m->out.steps; return FMU_OK;
    case FBC_VR_VARIANT: *v = (int32_t)m->cfg.variant; return FMU_OK;
    case FBC_VR_PLANTMODEL_WORKINGMODE_1: *v = m->cfg.model.working_mode[0]; return FMU_OK;
    case FBC_VR_PLANTMODEL_WORKINGMODE_2: *v = m->cfg.model.working_mode[1]; return FMU_OK;
    case FBC_VR_STALESTEPS: *v = m->cfg.stale_steps; return FMU_OK;
    case FBC_VR_MODEESTIMATE: *v = m->out.mode_est; return FMU_OK;
    case FBC_VR_CROSSINGSTATE: *v = m->out.crossing_state; return FMU_OK;
    case FBC_VR_MODEWINDOW: *v = m->cfg.mode.window; return FMU_OK;
    case FBC_VR_MODEDELAYSTEPS: *v = m->cfg.mode.delay_steps; return FMU_OK;
    case FBC_VR_MODECONFIRM: *v = m->cfg.mode.confirm; return FMU_OK;
    case FBC_VR_MODEFITEXTRA: *v = m->cfg.mode.fit_extra; return FMU_OK;
    case FBC_VR_MODEDECISION: *v = m->cfg.mode.decision; return FMU_OK;
    case FBC_VR_FAILEDCROSSINGREACTION: *v = m->cfg.failed_crossing_reaction; return FMU_OK;
    }
    fmu_logf(m->env, FMU_ERROR, FMU_LOG_ERROR, "value reference %u is not an Integer", vr);
    return FMU_ERROR;
}

static fmu_status get_boolean(void *mv, uint32_t vr, int *v)
{
    model *m = mv;
    control_step(m);
    switch (vr) {
    case FBC_VR_SATURATED_1: *v = m->out.saturated[0]; return FMU_OK;
    case FBC_VR_SATURATED_2: *v = m->out.saturated[1]; return FMU_OK;
    case FBC_VR_BLEND: *v = m->cfg.blend; return FMU_OK;
    case FBC_VR_MODEESTIMATOR: *v = m->cfg.mode_estimator; return FMU_OK;
    case FBC_VR_PASSIVESENSOR: *v = m->cfg.passive_sensor; return FMU_OK;
    case FBC_VR_MODEAPPLIEDTORQUE: *v = m->cfg.mode.applied_torque; return FMU_OK;
    }
    fmu_logf(m->env, FMU_ERROR, FMU_LOG_ERROR, "value reference %u is not a Boolean", vr);
    return FMU_ERROR;
}

static void model_free(void *mv)
{
    model *m = mv;
    if (!m) return;
    fbc_destroy(m->ctrl);
    fbc_trajectory_free(m->traj);
    free(m->resource_dir);
    free(m);
}

static void *instantiate(fmu_env *env, const char *resource_dir)
{
    model *m = calloc(1, sizeof *m);
    if (!m) return NULL;
    m->env = env;
    m->cfg = fbc_config_default();
    if (resource_dir && !(m->resource_dir = malloc(strlen(resource_dir) + 1))) {
        free(m);
        return NULL;
    }
    if (resource_dir) strcpy(m->resource_dir, resource_dir);
    m->out.active_model = FBC_MODEL_NONE;
    m->out.fault_message = "";
    /* every start value from the generated table (never typed twice) */
    for (size_t i = 0; i < FBC_N_STARTS; i++) {
        const fmu_var_info *v = fmu_find_var(&FMU_MODEL, FBC_STARTS[i].vr);
        const double s = FBC_STARTS[i].start;
        fmu_status st = v->type == FMU_REAL      ? set_real(m, v->vr, s)
                      : v->type == FMU_INTEGER   ? set_integer(m, v->vr, (int32_t)s)
                                                 : set_boolean(m, v->vr, s != 0.0);
        if (st != FMU_OK) {
            model_free(m);
            return NULL;
        }
    }
    m->pending = 0;
    return m;
}

static fmu_status enter_init(void *mv, const fmu_experiment *exp)
{
    model *m = mv;
    m->t = exp->start_time;
    return FMU_OK;
}

/* The trajectory file to read: trajectory.file (a path or a file: URI) or the default
 * resources/trajectory.csv when it is empty. */
static fmu_status trajectory_path(model *m, char *path, size_t size)
{
    const char *f = m->traj_file ? m->traj_file : "";
    int n;
    if (!*f) {
        if (!m->resource_dir) {
            fmu_logf(m->env, FMU_ERROR, FMU_LOG_ERROR, "trajectory.file is empty and no resource "
                     "location was given: no trajectory (resources/trajectory.csv) to read");
            return FMU_ERROR;
        }
        n = snprintf(path, size, "%strajectory.csv", m->resource_dir);
    } else if (strncmp(f, "file:", 5) == 0) {
        char *p = fmu_file_uri_to_path(f);
        if (!p) {
            fmu_logf(m->env, FMU_ERROR, FMU_LOG_ERROR, "trajectory.file = \"%s\": not a local "
                     "file URI (expected file:///absolute/path, percent-encoded)", f);
            return FMU_ERROR;
        }
        n = snprintf(path, size, "%s", p);
        free(p);
    } else {
        n = snprintf(path, size, "%s", f);
    }
    if (n < 0 || (size_t)n >= size) {
        fmu_logf(m->env, FMU_ERROR, FMU_LOG_ERROR, "trajectory.file = \"%s\": path too long", f);
        return FMU_ERROR;
    }
    return FMU_OK;
}

static fmu_status exit_init(void *mv)
{
    model *m = mv;
    char msg[FBC_MSG_LEN], path[4096];
    if (fbc_config_check(&m->cfg, msg, sizeof msg) != 0) {
        fmu_logf(m->env, FMU_ERROR, FMU_LOG_ERROR, "parameter %s", msg);
        return FMU_ERROR;
    }
    if (trajectory_path(m, path, sizeof path) != FMU_OK) return FMU_ERROR;
    fbc_trajectory_free(m->traj);
    fbc_destroy(m->ctrl);
    m->ctrl = NULL;
    m->traj = fbc_trajectory_load(path, &m->cfg.model, m->cfg.traj_tol, msg, sizeof msg);
    /* a relative path is resolved against the process's working directory: say so, with it */
    char cwd[1024] = "";
    if (!fmu_path_is_absolute(path) && !getcwd(cwd, (int)sizeof cwd)) cwd[0] = '\0';
    const char *base = cwd[0] ? " (a relative path: resolved against the working directory " : "";
    if (!m->traj) {
        /* msg starts with "path:line:column:" */
        if (m->traj_file && *m->traj_file)
            fmu_logf(m->env, FMU_ERROR, FMU_LOG_ERROR, "trajectory.file = \"%s\"%s%s%s: %s",
                     m->traj_file, base, cwd, cwd[0] ? ")" : "", msg);
        else
            fmu_logf(m->env, FMU_ERROR, FMU_LOG_ERROR, "trajectory (default resources/trajectory.csv): %s",
                     msg);
        return FMU_ERROR;
    }
    m->ctrl = fbc_create(&m->cfg, m->traj, msg, sizeof msg);
    if (!m->ctrl) {
        fmu_logf(m->env, FMU_ERROR, FMU_LOG_ERROR, "controller: %s", msg);
        return FMU_ERROR;
    }
    fmu_logf(m->env, FMU_OK, FMU_LOG_EVENTS, "trajectory %s%s%s%s: %zu samples at %g s", path, base,
             cwd, cwd[0] ? ")" : "", fbc_trajectory_length(m->traj), fbc_trajectory_period(m->traj));
    m->pending = 1; /* the inputs set so far give the first step */
    return FMU_OK;
}

static fmu_status do_step(void *mv, double t, double h)
{
    model *m = mv;
    control_step(m); /* inputs at t not read out yet: the step still belongs to t */
    m->t = t + h;
    return FMU_OK;
}

static double get_time(void *mv) { return ((model *)mv)->t; }

static size_t state_size(void *mv)
{
    (void)mv;
    return sizeof(saved) + fbc_state_size();
}

static fmu_status state_save(void *mv, void *buf)
{
    model *m = mv;
    if (!m->ctrl) {
        fmu_logf(m->env, FMU_ERROR, FMU_LOG_ERROR, "no FMU state before exitInitializationMode");
        return FMU_ERROR;
    }
    saved s = {STATE_MAGIC, m->t, {m->q[0], m->q[1]}, {m->qd[0], m->qd[1]}, m->phi1,
               {m->tau_applied[0], m->tau_applied[1]}, m->pending, m->last_fault, m->out};
    s.out.fault_message = NULL;
    memcpy(buf, &s, sizeof s);
    fbc_state_save(m->ctrl, (char *)buf + sizeof s);
    return FMU_OK;
}

static fmu_status state_restore(void *mv, const void *buf)
{
    model *m = mv;
    saved s;
    memcpy(&s, buf, sizeof s);
    if (s.magic != STATE_MAGIC || !m->ctrl ||
        fbc_state_restore(m->ctrl, (const char *)buf + sizeof s) != 0) {
        fmu_logf(m->env, FMU_ERROR, FMU_LOG_ERROR, "FMU state is not a FiveBarController state "
                 "of an initialized instance");
        return FMU_ERROR;
    }
    m->t = s.t;
    memcpy(m->q, s.q, sizeof m->q);
    memcpy(m->qd, s.qd, sizeof m->qd);
    m->phi1 = s.phi1;
    memcpy(m->tau_applied, s.tau_applied, sizeof m->tau_applied);
    m->pending = s.pending;
    m->last_fault = s.last_fault;
    m->out = s.out;
    m->out.fault_message = fbc_fault_message(m->ctrl);
    m->cfg = *fbc_get_config(m->ctrl);
    return FMU_OK;
}

const fmu_model_desc FMU_MODEL = {
    .api_version = FMU_MODEL_API_VERSION,
    .model_identifier = FBC_MODEL_IDENTIFIER,
    .instantiation_token = FBC_INSTANTIATION_TOKEN,
    .vars = FBC_VARS,
    .n_vars = FBC_N_VARS,
    .instantiate = instantiate,
    .free_instance = model_free,
    .enter_init = enter_init,
    .exit_init = exit_init,
    .do_step = do_step,
    .get_time = get_time,
    .get_real = get_real,
    .set_real = set_real,
    .get_integer = get_integer,
    .set_integer = set_integer,
    .get_boolean = get_boolean,
    .set_boolean = set_boolean,
    .state_size = state_size,
    .state_save = state_save,
    .state_restore = state_restore,
    .set_string = set_string,
};
