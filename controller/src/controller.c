/* Multi-model computed-torque control law and safety supervisor (fivebar_controller.h). */
#include <math.h>
#ifndef M_PI
#define M_PI 3.14159265358979323846 /* not in strict C11 */
#endif
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fivebar_controller.h"

#define KAPPA_HIST 5 /* samples of measured |kappa| behind its rate (the certain rule) */

struct fbc_controller {
    fbc_config cfg;
    const fbc_trajectory *traj;
    int fault;
    char fault_msg[FBC_MSG_LEN];
    int use_full;      /* hysteresis state of the switching law; -1 = not yet decided */
    unsigned long sat_count[2], steps;
    double prev_q[2];  /* last measured q, for the stale-measurement check */
    int repeats[2];    /* consecutive steps q_i repeated bit for bit while |qd_ref_i| is high */
    int start_mode;    /* sign of the reference's kappa at its first sample */
    fbc_mode_estimator est;
    double last_tau[2]; /* torque output of the previous step (the estimator's input) */
    double phi1_meas;  /* passive-joint sensor reading for the next step (NaN: none given) */
    double tau_meas[2]; /* applied torque for the next step (mode.applied_torque; NaN: none) */
    unsigned long disagreements;
    int holding;       /* hold reaction active */
    int hold_mode;
    /* hold move: quintic from (hold_q0, hold_qd0) at hold_t0 to hold_q at rest at + hold_T */
    double hold_t0, hold_T, hold_q0[2], hold_qd0[2], hold_q[2];
    double qdd_peak[2]; /* peak |qdd_ref| of the reference: the hold move's acceleration bound */
    double akap[KAPPA_HIST], akap_t[KAPPA_HIST]; /* measured |kappa|, newest first (its rate) */
};

fbc_config fbc_config_default(void)
{
    fbc_config c;
    memset(&c, 0, sizeof c);
    c.model = fb_params_default();
    c.variant = FBC_VARIANT_MULTIMODEL;
    fbc_config_set_gains(&c, 60.0, 1.0, NULL, 0);
    c.kappa_off = 0.2;
    c.kappa_on = 0.25;
    c.blend = 1;
    for (int i = 0; i < 2; i++) {
        c.tau_max[i] = c.model.tau_max;
        c.q_min[i] = -2.0 * M_PI;
        c.q_max[i] = 2.0 * M_PI;
        c.qd_max[i] = 50.0;
    }
    c.following_error_max = 0.1;
    c.type1_min = 0.02;
    c.b1b2_min = 0.005;
    c.traj_tol = 1e-6;
    c.ff_advance = 0.0; /* textbook CTC; 1.5e-3 centres it for 1 kHz + one sample of delay */
    /* on: 20 steps at > 0.05 rad/s is ~1 mrad of reference motion, ~20 counts of a 17-bit
     * encoder at 1 kHz (5 at 4 kHz); a reference at rest (qd_ref = 0) never trips it */
    c.stale_steps = 20;
    c.stale_qd_ref_min = 0.05;
    c.mode_estimator = 0;
    c.mode = fbc_mode_config_default();
    c.mode_ref_margin = 0.05;
    c.failed_crossing_reaction = FBC_REACT_STOP;
    c.passive_sensor = 0;
    c.mode_certain_margin = 0.05;
    c.mode_certain_horizon = 0.05;
    return c;
}

int fbc_config_set_gains(fbc_config *cfg, double wn, double zeta, char *msg, size_t n)
{
    if (!(wn > 0.0) || !(zeta > 0.0) || !isfinite(wn) || !isfinite(zeta)) {
        if (msg) snprintf(msg, n, "gains: wn = %g, zeta = %g: both must be finite and > 0", wn, zeta);
        return -1;
    }
    for (int i = 0; i < 2; i++) {
        cfg->kp[i] = wn * wn;
        cfg->kd[i] = 2.0 * zeta * wn;
    }
    return 0;
}

/* v must be finite and > 0 (strict) or >= 0. */
static int check_pos(const char *name, double v, int strict, char *msg, size_t n)
{
    if (!isfinite(v) || (strict ? !(v > 0.0) : !(v >= 0.0))) {
        snprintf(msg, n, "%s = %g: must be a finite number %s 0", name, v, strict ? ">" : ">=");
        return -1;
    }
    return 0;
}

int fbc_config_check(const fbc_config *c, char *msg, size_t n)
{
    char name[32];
    if (fb_params_check(&c->model, msg, n) != 0) {
        char inner[FBC_MSG_LEN];
        snprintf(inner, sizeof inner, "%s", msg);
        snprintf(msg, n, "model.%s", inner);
        return -1;
    }
    if (c->variant != FBC_VARIANT_FULL && c->variant != FBC_VARIANT_SIMPLIFIED &&
        c->variant != FBC_VARIANT_MULTIMODEL) {
        snprintf(msg, n, "variant = %d: must be 0 (full), 1 (simplified) or 2 (multimodel)",
                 (int)c->variant);
        return -1;
    }
    for (int i = 0; i < 2; i++) {
        struct { const char *f; double v; int strict; } a[] = {
            {"kp", c->kp[i], 1}, {"kd", c->kd[i], 1}, {"tau_max", c->tau_max[i], 1},
            {"qd_max", c->qd_max[i], 1}};
        for (size_t j = 0; j < sizeof a / sizeof a[0]; j++) {
            snprintf(name, sizeof name, "%s[%d]", a[j].f, i + 1);
            if (check_pos(name, a[j].v, a[j].strict, msg, n) != 0) return -1;
        }
        if (!isfinite(c->q_min[i]) || !isfinite(c->q_max[i]) || !(c->q_min[i] < c->q_max[i])) {
            snprintf(msg, n, "q_min[%d] = %g, q_max[%d] = %g: must be finite with q_min < q_max",
                     i + 1, c->q_min[i], i + 1, c->q_max[i]);
            return -1;
        }
    }
    if (check_pos("following_error_max", c->following_error_max, 1, msg, n) ||
        check_pos("type1_min", c->type1_min, 0, msg, n) ||
        check_pos("b1b2_min", c->b1b2_min, 0, msg, n) ||
        check_pos("traj_tol", c->traj_tol, 1, msg, n) ||
        check_pos("ff_advance", c->ff_advance, 0, msg, n) ||
        check_pos("stale_qd_ref_min", c->stale_qd_ref_min, 0, msg, n) ||
        check_pos("kappa_off", c->kappa_off, 0, msg, n))
        return -1;
    if (!isfinite(c->kappa_on) || !(c->kappa_on > c->kappa_off) || !(c->kappa_on < 1.0)) {
        snprintf(msg, n, "kappa_on = %g: must be finite with kappa_off = %g < kappa_on < 1",
                 c->kappa_on, c->kappa_off);
        return -1;
    }
    if (c->stale_steps < 0) {
        snprintf(msg, n, "stale_steps = %d: must be >= 0 (0 = off)", c->stale_steps);
        return -1;
    }
    if (c->blend != 0 && c->blend != 1) {
        snprintf(msg, n, "blend = %d: must be 0 or 1", c->blend);
        return -1;
    }
    if (c->mode_estimator != 0 && c->mode_estimator != 1) {
        snprintf(msg, n, "mode_estimator = %d: must be 0 or 1", c->mode_estimator);
        return -1;
    }
    if (c->passive_sensor != 0 && c->passive_sensor != 1) {
        snprintf(msg, n, "passive_sensor = %d: must be 0 or 1", c->passive_sensor);
        return -1;
    }
    if (c->failed_crossing_reaction != FBC_REACT_STOP && c->failed_crossing_reaction != FBC_REACT_HOLD) {
        snprintf(msg, n, "failed_crossing_reaction = %d: must be 0 (stop) or 1 (hold)",
                 c->failed_crossing_reaction);
        return -1;
    }
    if (check_pos("mode_ref_margin", c->mode_ref_margin, 0, msg, n) ||
        check_pos("mode_certain_margin", c->mode_certain_margin, 0, msg, n) ||
        check_pos("mode_certain_horizon", c->mode_certain_horizon, 0, msg, n) ||
        fbc_mode_config_check(&c->mode, msg, n))
        return -1;
    if (c->type1_min >= 1.0) {
        snprintf(msg, n, "type1_min = %g: must be < 1 (it bounds |sin(phi_i - q_i)|)", c->type1_min);
        return -1;
    }
    return 0;
}

/* Check the whole reference against the supervisor limits, once, at creation. */
static int check_reference(const fbc_config *c, const fbc_trajectory *tr, char *msg, size_t n)
{
    double r[FBC_TRAJ_COLS];
    for (size_t k = 0; fbc_trajectory_row(tr, k, r) == 0; k++) {
        const double C[2] = {r[1], r[2]}, q[2] = {r[7], r[8]}, qd[2] = {r[9], r[10]};
        double qi[2], phi[2];
        if (fb_igm(&c->model, C, c->model.working_mode, qi, phi) != FB_OK) {
            snprintf(msg, n, "reference row %zu (t = %g): C = (%g, %g) outside the workspace of the "
                     "controller's model", k + 1, r[0], C[0], C[1]);
            return -1;
        }
        const double p[4] = {qi[0], qi[1], phi[0], phi[1]};
        for (int i = 0; i < 2; i++) {
            if (q[i] < c->q_min[i] || q[i] > c->q_max[i]) {
                snprintf(msg, n, "reference row %zu (t = %g): q%d = %g outside [q_min, q_max] = "
                         "[%g, %g]", k + 1, r[0], i + 1, q[i], c->q_min[i], c->q_max[i]);
                return -1;
            }
            if (fabs(qd[i]) > c->qd_max[i]) {
                snprintf(msg, n, "reference row %zu (t = %g): qd%d = %g exceeds qd_max = %g", k + 1,
                         r[0], i + 1, qd[i], c->qd_max[i]);
                return -1;
            }
        }
        if (fbc_type1_clearance(p) < c->type1_min) {
            snprintf(msg, n, "reference row %zu (t = %g): Type 1 clearance %g below type1_min = %g",
                     k + 1, r[0], fbc_type1_clearance(p), c->type1_min);
            return -1;
        }
        if (fbc_b1b2_distance(&c->model, q) < c->b1b2_min) {
            snprintf(msg, n, "reference row %zu (t = %g): |B1B2| = %g m below b1b2_min = %g", k + 1,
                     r[0], fbc_b1b2_distance(&c->model, q), c->b1b2_min);
            return -1;
        }
    }
    return 0;
}

fbc_controller *fbc_create(const fbc_config *cfg, const fbc_trajectory *traj, char *msg,
                           size_t msg_len)
{
    if (!cfg || !traj) {
        snprintf(msg, msg_len, "fbc_create: %s is NULL", cfg ? "trajectory" : "config");
        return NULL;
    }
    if (fbc_config_check(cfg, msg, msg_len) != 0) return NULL;
    if (check_reference(cfg, traj, msg, msg_len) != 0) return NULL;
    fbc_controller *c = calloc(1, sizeof *c);
    if (!c) {
        snprintf(msg, msg_len, "fbc_create: out of memory");
        return NULL;
    }
    c->cfg = *cfg;
    c->traj = traj;
    double t0, t1;
    fbc_reference r0;
    fbc_trajectory_span(traj, &t0, &t1);
    fbc_trajectory_eval(traj, t0, &r0);
    c->start_mode = r0.kappa >= 0.0 ? 1 : -1;
    double row[FBC_TRAJ_COLS];
    for (size_t k = 0; fbc_trajectory_row(traj, k, row) == 0; k++)
        for (int i = 0; i < 2; i++) c->qdd_peak[i] = fmax(c->qdd_peak[i], fabs(row[11 + i]));
    fbc_reset(c);
    return c;
}

void fbc_destroy(fbc_controller *c) { free(c); }

void fbc_reset(fbc_controller *c)
{
    c->fault = FBC_FAULT_NONE;
    c->fault_msg[0] = '\0';
    c->use_full = -1;
    c->sat_count[0] = c->sat_count[1] = 0;
    c->steps = 0;
    c->prev_q[0] = c->prev_q[1] = NAN; /* never equal */
    c->repeats[0] = c->repeats[1] = 0;
    fbc_mode_init(&c->est, &c->cfg.mode, c->start_mode);
    c->last_tau[0] = c->last_tau[1] = 0.0;
    c->phi1_meas = NAN;
    c->tau_meas[0] = c->tau_meas[1] = NAN;
    c->disagreements = 0;
    c->holding = 0;
    for (int i = 0; i < KAPPA_HIST; i++) c->akap[i] = c->akap_t[i] = NAN;
}

void fbc_set_passive_angle(fbc_controller *c, double phi1) { c->phi1_meas = phi1; }

void fbc_set_applied_torque(fbc_controller *c, const double tau[2])
{
    c->tau_meas[0] = tau[0];
    c->tau_meas[1] = tau[1];
}

/* The mode whose branch of the pair puts distal link 1 nearest the measured phi1 (0: no
 * branch, the pair's status not FB_OK); the control step gives its own pair. */
static int passive_mode_of_pair(const fb_dgm_pair *d, fb_status st, double phi1, double *abs_kappa)
{
    if (st != FB_OK) return 0;
    double php[2], phm[2];
    fb_dgm_angles(d, 1, php);
    fb_dgm_angles(d, -1, phm);
    if (abs_kappa) *abs_kappa = fabs(fb_kappa(php));
    const double ep = fabs(remainder(phi1 - php[0], 2.0 * M_PI));
    const double em = fabs(remainder(phi1 - phm[0], 2.0 * M_PI));
    return ep <= em ? 1 : -1;
}

int fbc_passive_mode(const fb_params *par, const double q[2], double phi1, double *abs_kappa)
{
    fb_dgm_pair d; /* both branches from one elbow computation */
    const fb_status st = fb_dgm_both(par, q, &d);
    return passive_mode_of_pair(&d, st, phi1, abs_kappa);
}

const fbc_mode_estimator *fbc_get_mode_estimator(const fbc_controller *c) { return &c->est; }

/* The failed-crossing fault with the hold reaction keeps driving the robot. */
static int hold_active(const fbc_controller *c)
{
    return c->holding && c->fault == FBC_FAULT_FAILED_CROSSING;
}

int fbc_fault_code(const fbc_controller *c) { return c->fault; }

const char *fbc_fault_message(const fbc_controller *c) { return c->fault_msg; }

const fbc_config *fbc_get_config(const fbc_controller *c) { return &c->cfg; }

size_t fbc_state_size(void) { return sizeof(fbc_controller); }

void fbc_state_save(const fbc_controller *c, void *buf) { memcpy(buf, c, sizeof *c); }

int fbc_state_restore(fbc_controller *c, const void *buf)
{
    const fbc_controller *s = buf;
    char msg[FBC_MSG_LEN];
    if (fbc_config_check(&s->cfg, msg, sizeof msg) != 0) return -1;
    const fbc_trajectory *tr = c->traj; /* the trajectory stays this controller's own */
    memcpy(c, s, sizeof *c);
    c->traj = tr;
    return 0;
}

const char *fbc_fault_name(int code)
{
    switch (code) {
    case FBC_FAULT_NONE: return "none";
    case FBC_FAULT_NONFINITE_MEAS: return "non-finite measurement";
    case FBC_FAULT_NONFINITE_REF: return "non-finite reference";
    case FBC_FAULT_POSITION_LIMIT: return "position limit";
    case FBC_FAULT_VELOCITY_LIMIT: return "velocity limit";
    case FBC_FAULT_FOLLOWING_ERROR: return "following error";
    case FBC_FAULT_UNREACHABLE: return "measured pose unreachable";
    case FBC_FAULT_TYPE1: return "Type 1 proximity";
    case FBC_FAULT_B1B2: return "B1 = B2 proximity";
    case FBC_FAULT_MODEL: return "model failure";
    case FBC_FAULT_NOT_STARTED: return "not started";
    case FBC_FAULT_STALE_MEASUREMENT: return "stale measurement";
    case FBC_FAULT_FAILED_CROSSING: return "failed crossing";
    }
    return "unknown fault";
}

/* Latch a fault (the first one wins) with "name: detail". */
#define TRIP(c, code, ...) do { \
    (c)->fault = (code); \
    int k_ = snprintf((c)->fault_msg, FBC_MSG_LEN, "%s: ", fbc_fault_name(code)); \
    snprintf((c)->fault_msg + k_, FBC_MSG_LEN - (size_t)k_, __VA_ARGS__); \
} while (0)

/* Weight of the full model for the multi-model law: hysteresis switch, or a C1
 * smoothstep of |kappa| between kappa_off and kappa_on when blending. */
static double full_weight(fbc_controller *c, double akap)
{
    const fbc_config *g = &c->cfg;
    if (g->variant == FBC_VARIANT_FULL) return 1.0;
    if (g->variant == FBC_VARIANT_SIMPLIFIED) return 0.0;
    if (g->blend) {
        double s = (akap - g->kappa_off) / (g->kappa_on - g->kappa_off);
        s = s < 0.0 ? 0.0 : (s > 1.0 ? 1.0 : s);
        return s * s * (3.0 - 2.0 * s);
    }
    if (c->use_full < 0) c->use_full = akap >= g->kappa_on;
    else if (c->use_full && akap < g->kappa_off) c->use_full = 0;
    else if (!c->use_full && akap > g->kappa_on) c->use_full = 1;
    return c->use_full ? 1.0 : 0.0;
}

static void zero_torque(fbc_output *o)
{
    o->tau[0] = o->tau[1] = 0.0;
    o->tau_demand[0] = o->tau_demand[1] = 0.0;
    o->saturated[0] = o->saturated[1] = 0;
    o->active_model = FBC_MODEL_NONE;
}

static int finish(fbc_controller *c, fbc_output *o)
{
    if (c->fault && !hold_active(c)) zero_torque(o);
    c->last_tau[0] = o->tau[0];
    c->last_tau[1] = o->tau[1];
    o->holding = hold_active(c);
    o->mode_disagreements = c->disagreements;
    o->saturation_count[0] = c->sat_count[0];
    o->saturation_count[1] = c->sat_count[1];
    o->steps = c->steps;
    o->fault = c->fault;
    o->fault_message = c->fault_msg;
    return c->fault;
}

long fbc_hold_target(const fbc_trajectory *traj, double t, double kappa_min, double q[2])
{
    double r[FBC_TRAJ_COLS];
    double sign = 0.0;
    for (size_t k = 0; fbc_trajectory_row(traj, k, r) == 0; k++) {
        if (r[0] < t) continue;
        if (sign == 0.0) sign = r[13] >= 0.0 ? 1.0 : -1.0;
        if (r[13] * sign < 0.0) return -1; /* the reference passes kappa = 0 again first */
        if (fabs(r[13]) >= kappa_min) {
            q[0] = r[7];
            q[1] = r[8];
            return (long)k;
        }
    }
    return -1;
}

/* Quintic from position 0 at velocity v0 (acceleration 0) to D at rest in T, at s = tau/T in
 * [0, 1]: position, velocity and acceleration. */
static void quintic(double D, double v0, double T, double s, double *p, double *v, double *a)
{
    if (s >= 1.0) { /* at rest at the target, exactly */
        *p = D;
        *v = *a = 0.0;
        return;
    }
    const double c = v0 * T, a3 = 10.0 * D - 6.0 * c, a4 = -15.0 * D + 8.0 * c,
                 a5 = 6.0 * D - 3.0 * c;
    *p = c * s + s * s * s * (a3 + s * (a4 + s * a5));
    *v = (c + s * s * (3.0 * a3 + s * (4.0 * a4 + s * 5.0 * a5))) / T;
    *a = s * (6.0 * a3 + s * (12.0 * a4 + s * 20.0 * a5)) / (T * T);
}

/* Duration of the hold move: the shortest (in 5 % steps from 10 ms) whose peak acceleration on
 * each axis stays within the reference's own peak, which the drives were planned for. */
static double hold_duration(const fbc_controller *c)
{
    double T = 0.01;
    for (int it = 0; it < 200; it++, T *= 1.05) {
        int ok = 1;
        for (int i = 0; i < 2 && ok; i++)
            for (int k = 0; k <= 50 && ok; k++) {
                double p, v, a;
                quintic(c->hold_q[i] - c->hold_q0[i], c->hold_qd0[i], T, k / 50.0, &p, &v, &a);
                ok = fabs(a) <= c->qdd_peak[i];
            }
        if (ok) break;
    }
    return T;
}

/* 1 when |kappa| along the hold move never falls below its value at the start (the move
 * does not approach the Type 2 locus; sampled like hold_duration). */
static int move_away_from_singularity(const fbc_controller *c)
{
    double k0 = NAN;
    for (int k = 0; k <= 50; k++) {
        double q[2], C[2], phi[2], v, a;
        for (int i = 0; i < 2; i++) {
            quintic(c->hold_q[i] - c->hold_q0[i], c->hold_qd0[i], c->hold_T, k / 50.0, &q[i], &v, &a);
            q[i] += c->hold_q0[i];
        }
        if (fb_dgm(&c->cfg.model, q, c->hold_mode, C, phi) != FB_OK) return 0;
        const double ak = fabs(fb_kappa(phi));
        if (k == 0) k0 = ak;
        else if (ak < k0) return 0;
    }
    return 1;
}

/* The reference of the hold reaction at time t: the hold move, then its target at rest; the
 * Cartesian pose and kappa of q_ref on the held mode's branch (NaN if unreachable: a fault). */
static void hold_reference(const fbc_controller *c, double t, fbc_reference *r, fbc_output *o)
{
    memset(r, 0, sizeof *r);
    const double s = fmin(fmax((t - c->hold_t0) / c->hold_T, 0.0), 1.0);
    for (int i = 0; i < 2; i++) {
        double p, v, a;
        quintic(c->hold_q[i] - c->hold_q0[i], c->hold_qd0[i], c->hold_T, s, &p, &v, &a);
        r->q[i] = s >= 1.0 ? c->hold_q[i] : c->hold_q0[i] + p;
        r->qd[i] = v;
        r->qdd[i] = a;
    }
    double C[2] = {NAN, NAN}, phi[2] = {NAN, NAN};
    if (fb_dgm(&c->cfg.model, r->q, c->hold_mode, C, phi) != FB_OK) C[0] = C[1] = NAN;
    r->x = C[0];
    r->y = C[1];
    r->kappa = isfinite(C[0]) ? fb_kappa(phi) : NAN;
    for (int i = 0; i < 2; i++) {
        o->q_ref[i] = r->q[i];
        o->qd_ref[i] = r->qd[i];
        o->qdd_ref[i] = r->qdd[i];
    }
    o->x_ref = r->x; o->y_ref = r->y; o->kappa_ref = r->kappa;
}

/* The mode the supervisor takes for the robot this step: read from the passive-joint sensor,
 * else estimated; 0 when unknown. Writes the mode outputs; *sure: the mode is certain and the
 * measured |kappa| above mode.certain_kappa (the early failed-crossing rule applies). -1 on a
 * sensor fault. */
static int robot_mode(fbc_controller *c, double t, const double q[2], const fb_dgm_pair *dgm,
                      fb_status dgm_status, fbc_output *o, int *sure)
{
    const fbc_config *g = &c->cfg;
    int mode = 0;
    *sure = 0;
    double akap = NAN; /* measured |kappa| (the same on both branches) */
    if (g->mode_estimator) {
        const double *tau = c->last_tau;
        if (g->mode.applied_torque) {
            tau = c->tau_meas;
            const int ok = isfinite(tau[0]) && isfinite(tau[1]);
            if (!ok) {
                TRIP(c, FBC_FAULT_NONFINITE_MEAS, "t = %g: mode.applied_torque = 1 but the applied "
                     "torque = (%g, %g) (no finite reading given with fbc_set_applied_torque)", t,
                     tau[0], tau[1]);
                c->tau_meas[0] = c->tau_meas[1] = NAN;
                return -1;
            }
        }
        const fbc_mode_output *m = fbc_mode_update_dgm(&c->est, &g->model, t, q, tau, dgm,
                                                       dgm_status);
        c->tau_meas[0] = c->tau_meas[1] = NAN; /* one reading per step */
        akap = m->abs_kappa;
        mode = m->mode;
        *sure = mode != 0 && m->certain;
        o->mode_est = m->mode;
        o->mode_conf = m->confidence;
        o->crossing_state = m->state;
        o->mode_llr = m->llr;
    }
    if (g->passive_sensor) {
        const double phi1 = c->phi1_meas;
        c->phi1_meas = NAN; /* one reading per step */
        if (!isfinite(phi1)) {
            TRIP(c, FBC_FAULT_NONFINITE_MEAS, "t = %g: passive_sensor = 1 but phi1 = %g (no finite "
                 "reading given with fbc_set_passive_angle)", t, phi1);
            return -1;
        }
        double k = 0.0;
        o->mode_sensor = passive_mode_of_pair(dgm, dgm_status, phi1, &k); /* the step's pair */
        if (o->mode_sensor != 0) {
            akap = k;
            *sure = akap > g->mode.certain_kappa; /* read: certain off the singularity */
        }
        if (g->mode_estimator && mode != 0 && o->mode_sensor != 0 && mode != o->mode_sensor)
            c->disagreements++;
        mode = o->mode_sensor;
        o->mode_est = mode;
        o->mode_conf = mode != 0 ? 1.0 : 0.0;
    }
    /* still on its way to kappa = 0 (it would get there within mode_certain_horizon at its
     * |kappa| rate): a late crossing, not yet a failed one */
    memmove(c->akap + 1, c->akap, sizeof c->akap[0] * (KAPPA_HIST - 1));
    memmove(c->akap_t + 1, c->akap_t, sizeof c->akap_t[0] * (KAPPA_HIST - 1));
    c->akap[0] = akap;
    c->akap_t[0] = t;
    const double rate = (c->akap[0] - c->akap[KAPPA_HIST - 1]) /
                        (c->akap_t[0] - c->akap_t[KAPPA_HIST - 1]);
    if (isfinite(rate) && rate < 0.0 && c->akap[0] < -rate * g->mode_certain_horizon) *sure = 0;
    return mode;
}

/* Trip the failed-crossing fault (why: appended to the message); with the hold reaction
 * start holding the pose in the robot's mode. 1 when the step must stop (reaction stop, or no
 * hold possible), 0 when holding. */
static int failed_crossing(fbc_controller *c, double t, const double q[2], const double qd[2],
                           int mode, int sure, const char *why, fbc_reference *r, fbc_output *o)
{
    const fbc_config *g = &c->cfg;
    TRIP(c, FBC_FAULT_FAILED_CROSSING, "t = %g: robot in mode %+d (confidence %.3f, %s%s), "
         "reference in mode %+d (kappa_ref = %.3f)%s; reaction: %s", t, mode, o->mode_conf,
         g->passive_sensor ? "passive-joint sensor" : "estimated",
         sure ? ", certain: |kappa| never near 0 since known" : "", r->kappa > 0.0 ? 1 : -1,
         r->kappa, why, g->failed_crossing_reaction == FBC_REACT_HOLD ? "hold" : "stop");
    if (g->failed_crossing_reaction != FBC_REACT_HOLD) return 1;
    double C[2], phi[2];
    if (fb_dgm(&g->model, q, mode, C, phi) != FB_OK) return 1; /* cannot hold: stop */
    c->holding = 1;
    c->hold_mode = mode;
    c->hold_t0 = t;
    for (int i = 0; i < 2; i++) {
        c->hold_q0[i] = c->hold_q[i] = q[i];
        c->hold_qd0[i] = qd[i];
    }
    /* not the fault pose itself: close to kappa = 0 (an early detection, on the simplified
     * model) the robot held there can fall through into the other mode. The joints kept
     * tracking: on along the reference's joint path, away from kappa = 0 (|kappa| depends on q
     * only), to past kappa_on by a margin (the full model of this mode); the fault pose when the
     * move would come closer to kappa = 0 than the fault pose (e.g. the robot far from q_ref) */
    const int ahead = fbc_hold_target(c->traj, t, g->kappa_on + g->mode_ref_margin, c->hold_q) >= 0;
    c->hold_T = hold_duration(c);
    if (ahead && !move_away_from_singularity(c)) { /* back to the fault pose, and its duration */
        memcpy(c->hold_q, c->hold_q0, sizeof c->hold_q);
        c->hold_T = hold_duration(c);
    }
    hold_reference(c, t, r, o);
    return 0;
}

static int all_finite(const double *v, int n)
{
    for (int i = 0; i < n; i++)
        if (!isfinite(v[i])) return 0;
    return 1;
}

int fbc_step(fbc_controller *c, double t, const double q[2], const double qd[2], fbc_output *o)
{
    const fbc_config *g = &c->cfg;
    const fb_params *par = &g->model;
    memset(o, 0, sizeof *o);
    o->x = o->y = o->kappa = NAN; /* not measured until the DGM has run */
    c->steps++;
    zero_torque(o);

    fbc_reference r;
    if (fbc_trajectory_eval(c->traj, t, &r) == 0) {
        for (int i = 0; i < 2; i++) {
            o->q_ref[i] = r.q[i]; o->qd_ref[i] = r.qd[i]; o->qdd_ref[i] = r.qdd[i];
        }
        o->x_ref = r.x; o->y_ref = r.y; o->kappa_ref = r.kappa;
        if (g->ff_advance > 0.0) {
            fbc_reference ra;
            fbc_trajectory_eval(c->traj, t + g->ff_advance, &ra);
            r.qdd[0] = o->qdd_ref[0] = ra.qdd[0];
            r.qdd[1] = o->qdd_ref[1] = ra.qdd[1];
        }
    }
    if (hold_active(c)) hold_reference(c, t, &r, o);
    o->mode_est = c->cfg.mode_estimator ? c->est.out.mode : 0;
    o->mode_conf = c->cfg.mode_estimator ? c->est.out.confidence : 0.0;
    o->crossing_state = c->est.out.state;
    if (c->fault && !hold_active(c)) return finish(c, o);

    /* --- supervisor: measurements and reference -------------------------------------- */
    if (!isfinite(t) || !all_finite(q, 2) || !all_finite(qd, 2)) {
        TRIP(c, FBC_FAULT_NONFINITE_MEAS, "t = %g, q = (%g, %g), qd = (%g, %g)", t, q[0], q[1],
             qd[0], qd[1]);
        return finish(c, o);
    }
    const double rv[] = {r.q[0], r.q[1], r.qd[0], r.qd[1], r.qdd[0], r.qdd[1], r.x, r.y};
    if (!all_finite(rv, 8)) {
        TRIP(c, FBC_FAULT_NONFINITE_REF, "at t = %g: q_ref = (%g, %g), qd_ref = (%g, %g), "
             "qdd_ref = (%g, %g)", t, r.q[0], r.q[1], r.qd[0], r.qd[1], r.qdd[0], r.qdd[1]);
        return finish(c, o);
    }
    /* both DGM branches from one elbow computation, which also gives |B1B2|
     * (fbc_b1b2_distance's value); the estimator takes them too. Checked further down. */
    fb_dgm_pair d;
    const fb_status sd = fb_dgm_both(par, q, &d);
    const int known = g->mode_estimator || g->passive_sensor;
    int sure = 0;
    const int mode = known ? robot_mode(c, t, q, &d, sd, o, &sure) : 0;
    if (c->fault && !hold_active(c)) return finish(c, o);
    /* failed crossing: the reference beyond the band by a margin in the other mode, or, with the
     * mode certain, already past kappa = 0 by mode_certain_margin. Checked before the
     * following error: a failed crossing is the cause of that error, named as such. */
    const double band_margin = g->mode.kappa_band + g->mode_ref_margin;
    const double margin = sure ? fmin(g->mode_certain_margin, band_margin) : band_margin;
    const int other = known && mode != 0 && !c->holding && mode != (r.kappa > 0.0 ? 1 : -1);
    if (other && fabs(r.kappa) > margin && failed_crossing(c, t, q, qd, mode, sure, "", &r, o))
        return finish(c, o);
    if (g->stale_steps > 0) {
        /* A joint whose reference moves faster than stale_qd_ref_min cannot keep the same
         * reading (not one count) for stale_steps steps: its sensor is frozen. On the
         * reference, not on the measured qd: a frozen encoder with difference velocity reads
         * qd = 0. A reference at rest never trips it. */
        for (int i = 0; i < 2; i++) {
            const int moving = fabs(r.qd[i]) > g->stale_qd_ref_min;
            c->repeats[i] = q[i] == c->prev_q[i] && moving ? c->repeats[i] + 1 : 0;
            c->prev_q[i] = q[i];
        }
        for (int i = 0; i < 2; i++)
            if (c->repeats[i] >= g->stale_steps) {
                TRIP(c, FBC_FAULT_STALE_MEASUREMENT, "t = %g: q%d = %.17g the same in %d readings in a "
                     "row while |qd%d_ref| = %g > %g", t, i + 1, q[i], c->repeats[i] + 1, i + 1,
                     fabs(r.qd[i]), g->stale_qd_ref_min);
                return finish(c, o);
            }
    }
    for (int i = 0; i < 2; i++) {
        o->error[i] = r.q[i] - q[i];
        if (q[i] < g->q_min[i] || q[i] > g->q_max[i]) {
            TRIP(c, FBC_FAULT_POSITION_LIMIT, "t = %g: q%d = %g outside [%g, %g]", t, i + 1, q[i],
                 g->q_min[i], g->q_max[i]);
            return finish(c, o);
        }
        if (fabs(qd[i]) > g->qd_max[i]) {
            TRIP(c, FBC_FAULT_VELOCITY_LIMIT, "t = %g: |qd%d| = %g exceeds %g", t, i + 1,
                 fabs(qd[i]), g->qd_max[i]);
            return finish(c, o);
        }
        if (fabs(o->error[i]) > g->following_error_max) {
            /* the robot certainly in the other mode than the reference: that is the cause */
            if (other && sure && !c->holding) {
                char why[80];
                snprintf(why, sizeof why, "; following error |q%d_ref - q%d| = %.3g", i + 1, i + 1,
                         fabs(o->error[i]));
                if (failed_crossing(c, t, q, qd, mode, sure, why, &r, o)) return finish(c, o);
                i = -1; /* holding: check again against the hold reference */
                continue;
            }
            TRIP(c, FBC_FAULT_FOLLOWING_ERROR, "t = %g: |q%d_ref - q%d| = %g exceeds %g", t, i + 1,
                 i + 1, fabs(o->error[i]), g->following_error_max);
            return finish(c, o);
        }
    }
    if (d.s < g->b1b2_min) {
        TRIP(c, FBC_FAULT_B1B2, "t = %g: |B1B2| = %g m below %g m", t, d.s, g->b1b2_min);
        return finish(c, o);
    }
    /* Measured pose: the DGM branch closest to the reference C (q alone cannot
     * tell the assembly mode; both branches have the same |kappa|). */
    if (sd != FB_OK) {
        TRIP(c, sd == FB_ERR_DEGENERATE ? FBC_FAULT_B1B2 : FBC_FAULT_UNREACHABLE,
             "t = %g: DGM of q = (%g, %g): %s", t, q[0], q[1], fb_status_text(sd));
        return finish(c, o);
    }
    const double *Cp = d.C[0], *Cm = d.C[1];
    const double dp = hypot(Cp[0] - r.x, Cp[1] - r.y), dm = hypot(Cm[0] - r.x, Cm[1] - r.y);
    /* the robot's mode when known (hold: the mode of the fault), else the closest branch */
    const int branch = c->holding ? c->hold_mode : (mode != 0 ? mode : (dp <= dm ? 1 : -1));
    const double *Cmeas = branch > 0 ? Cp : Cm;
    double phi[2];
    fb_dgm_angles(&d, branch, phi);
    if (!known) o->mode_est = branch;
    const double p[4] = {q[0], q[1], phi[0], phi[1]};
    o->x = Cmeas[0]; o->y = Cmeas[1]; o->kappa = fb_kappa(phi);
    if (fbc_type1_clearance(p) < g->type1_min) {
        TRIP(c, FBC_FAULT_TYPE1, "t = %g: min |sin(phi_i - q_i)| = %g below %g", t,
             fbc_type1_clearance(p), g->type1_min);
        return finish(c, o);
    }

    /* --- control law: CTC on the weighted models ------------------------------------- */
    double v[2];
    for (int i = 0; i < 2; i++)
        v[i] = r.qdd[i] + g->kd[i] * (r.qd[i] - qd[i]) + g->kp[i] * o->error[i];
    /* mode unknown (undecided estimate): the simplified model only, never the full model of
     * a branch that may be the wrong one */
    const double w = known && mode == 0 && !c->holding ? 0.0 : full_weight(c, fabs(o->kappa));
    double tf[2] = {0.0, 0.0}, ts[2] = {0.0, 0.0};
    if (w > 0.0) {
        double pd[4], pdd[4]; /* passive rates and the torque from one constraint Jacobian */
        const fb_status st = fb_inverse_dynamics_joints(par, p, qd, v, pd, pdd, tf);
        if (st != FB_OK) {
            TRIP(c, FBC_FAULT_MODEL, "t = %g: full model at kappa = %g: %s", t, o->kappa,
                 fb_status_text(st));
            return finish(c, o);
        }
    }
    if (w < 1.0) fbc_tau_simplified(par, q, qd, v, ts);
    o->blend_weight = w;
    o->active_model = w >= 1.0 ? FBC_MODEL_FULL : (w <= 0.0 ? FBC_MODEL_SIMPLIFIED : FBC_MODEL_BLEND);
    for (int i = 0; i < 2; i++) {
        const double td = w * tf[i] + (1.0 - w) * ts[i];
        if (!isfinite(td)) {
            TRIP(c, FBC_FAULT_MODEL, "t = %g: non-finite torque demand on axis %d (kappa = %g)", t,
                 i + 1, o->kappa);
            return finish(c, o);
        }
        o->tau_demand[i] = td;
        o->saturated[i] = fabs(td) > g->tau_max[i];
        o->tau[i] = o->saturated[i] ? copysign(g->tau_max[i], td) : td;
        c->sat_count[i] += (unsigned long)o->saturated[i];
    }
    return finish(c, o);
}
