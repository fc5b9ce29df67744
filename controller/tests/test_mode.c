/* Assembly-mode estimator and failed-crossing supervision: settings checks, the estimator on
 * data of the library's own forward dynamics (quantized, delayed), the passive-joint sensor,
 * the stop and hold reactions. (Plant-FMU data: controller/tests/test_mode_estimator.py.) */
#include <math.h>
#ifndef M_PI
#define M_PI 3.14159265358979323846 /* not in strict C11 */
#endif
#include <string.h>

#include "plant_rk4.h"
#include "test_util.h"

#define MAXR 2000
static double rows[MAXR * FBC_TRAJ_COLS];
static char msg[FBC_MSG_LEN];

static void test_settings(void)
{
    fbc_config c = fbc_config_default(), b;
    CHECK(fbc_config_check(&c, msg, sizeof msg) == 0, "default rejected: %s", msg);
    CHECK(c.mode_estimator == 0 && c.failed_crossing_reaction == FBC_REACT_STOP, "defaults");
    b = c; b.mode_estimator = 2; tu_expect_bad_config(&b, "mode_estimator = 2");
    b = c; b.passive_sensor = -1; tu_expect_bad_config(&b, "passive_sensor = -1");
    b = c; b.failed_crossing_reaction = 5; tu_expect_bad_config(&b, "failed_crossing_reaction = 5");
    b = c; b.mode_ref_margin = NAN; tu_expect_bad_config(&b, "mode_ref_margin = nan");
    b = c; b.mode.window = 2; tu_expect_bad_config(&b, "mode.window = 2");
    b = c; b.mode.kappa_band = 0; tu_expect_bad_config(&b, "mode.kappa_band = 0");
    b = c; b.mode.delay_steps = 99; tu_expect_bad_config(&b, "mode.delay_steps = 99");
    b = c; b.mode.confirm = 0; tu_expect_bad_config(&b, "mode.confirm = 0");
    b = c; b.mode.sigma_q = -1; tu_expect_bad_config(&b, "mode.sigma_q = -1");
    b = c; b.mode.decide_llr = 0; tu_expect_bad_config(&b, "mode.decide_llr = 0");
    b = c; b.mode.fit_extra = 4; tu_expect_bad_config(&b, "mode.fit_extra = 4");
    b = c; b.mode.applied_torque = 2; tu_expect_bad_config(&b, "mode.applied_torque = 2");
    b = c; b.mode.decision = 2; tu_expect_bad_config(&b, "mode.decision = 2");
    CHECK(c.mode.decision == FBC_DECIDE_WINDOW, "default decision");
    b = c; b.mode.certain_kappa = 0; tu_expect_bad_config(&b, "mode.certain_kappa = 0");
    b = c; b.mode.certain_kappa = 0.15; tu_expect_bad_config(&b, "mode.certain_kappa = 0.15");
    b = c; b.mode_certain_margin = -1; tu_expect_bad_config(&b, "mode_certain_margin = -1");
    b = c; b.mode_certain_horizon = NAN; tu_expect_bad_config(&b, "mode_certain_horizon = nan");
    CHECK(strcmp(fbc_crossing_state_name(FBC_CROSS_RETURNED), "returned") == 0, "state name");
    CHECK(strcmp(fbc_fault_name(FBC_FAULT_FAILED_CROSSING), "failed crossing") == 0, "fault name");
}

static double quantize(double q, double res) { return res > 0 ? round(q / res) * res : q; }

static double offset_at_band[2], offset_end[2]; /* calibrated offset at band entry, at the end */
static int first_decided; /* first sample decided after an undecided one (-1: none) */

/* The library's own plant model under a constant command received `delay` samples late (plus
 * `unknown`, a torque the command does not contain), RK4 at 0.1 ms, sampled at 1 kHz with a
 * 17-bit encoder; the estimator beside it, given the command (applied = 0) or the torque that
 * acted over the last interval (applied = 1, mode.applied_torque). Returns the number of
 * samples whose decided estimate differed from the true mode; *final the last estimate,
 * *crossed whether the true mode changed. */
static int run_plant_offset(const fb_params *par, int mode0, const double tau[2],
                            const double unknown[2], int delay, int n, int fit_extra, int applied,
                            int decision, int *final, int *crossed, int *max_state)
{
    const double res = 2 * M_PI / 131072.0, h = 1e-3;
    const double C0[2] = {0.0, 0.12};
    double q[2], phi[2];
    int w[2] = {par->working_mode[0], par->working_mode[1]};
    fb_igm(par, C0, w, q, phi);
    double p[4] = {q[0], q[1], phi[0], phi[1]}, pd[4] = {0};
    if (mode0 < 0) { /* the other assembly of the same q */
        double C[2];
        fb_dgm(par, q, -1, C, phi);
        p[2] = phi[0]; p[3] = phi[1];
    }
    fbc_mode_config mc = fbc_mode_config_default();
    mc.delay_steps = delay;
    mc.fit_extra = fit_extra;
    mc.applied_torque = applied;
    mc.decision = decision;
    fbc_mode_estimator e;
    fbc_mode_init(&e, &mc, mode0);
    double line[8][2] = {{0}}, acted[2] = {0, 0}; /* acted: over the last interval */
    int wrong = 0;
    *max_state = 0;
    int was_in_band = 0;
    first_decided = -1;
    int undecided = 0;
    for (int k = 0; k < n; k++) {
        const double qm[2] = {quantize(p[0], res), quantize(p[1], res)};
        const double prev[2] = {k ? tau[0] : 0.0, k ? tau[1] : 0.0};
        const fbc_mode_output *o = fbc_mode_update(&e, par, k * h, qm, applied ? acted : prev);
        if (o->state == FBC_CROSS_IN_BAND && !was_in_band)
            memcpy(offset_at_band, o->tau_offset, sizeof offset_at_band);
        was_in_band |= o->state == FBC_CROSS_IN_BAND;
        /* frozen from the band on until a decision */
        if (was_in_band && o->mode == 0)
            CHECK(o->tau_offset[0] == offset_at_band[0] && o->tau_offset[1] == offset_at_band[1],
                  "offset moved while undecided at sample %d", k);
        const int truth = fb_kappa(p + 2) > 0 ? 1 : -1;
        wrong += o->mode != 0 && o->mode != truth;
        undecided |= o->mode == 0;
        if (undecided && o->mode != 0 && first_decided < 0) first_decided = k;
        if (o->state > *max_state) *max_state = o->state;
        *final = o->mode;
        /* the command of this sample enters the delay line */
        for (int i = delay; i > 0; i--) { line[i][0] = line[i - 1][0]; line[i][1] = line[i - 1][1]; }
        line[0][0] = tau[0] + unknown[0]; line[0][1] = tau[1] + unknown[1];
        const double ta[2] = {line[delay][0], line[delay][1]};
        acted[0] = ta[0];
        acted[1] = ta[1];
        plant_step(par, p, pd, ta, h);
    }
    *crossed = (fb_kappa(p + 2) > 0 ? 1 : -1) != mode0;
    memcpy(offset_end, e.out.tau_offset, sizeof offset_end);
    return wrong;
}

static int run_plant(const fb_params *par, int mode0, const double tau[2], int delay, int n,
                     int fit_extra, int *final, int *crossed, int *max_state)
{
    const double none[2] = {0, 0};
    return run_plant_offset(par, mode0, tau, none, delay, n, fit_extra, 0, FBC_DECIDE_WINDOW, final,
                            crossed, max_state);
}

/* fit_extra = 3: a torque offset the estimator is not told of (friction of the plant) is
 * measured on the approach, where the mode is known, frozen in the band and used in both
 * hypotheses; the plain fit without it is fooled. */
static void test_calibrated_offset(const fb_params *par)
{
    int final, crossed, st;
    const double tq[2] = {0.1, -0.1}, unknown[2] = {0.01, 0.01};
    for (int m = -1; m <= 1; m += 2) {
        int wrong = run_plant_offset(par, m, tq, unknown, 1, 400, 3, 0, FBC_DECIDE_WINDOW, &final, &crossed, &st);
        CHECK(crossed, "mode %d: the torques must cross", m);
        /* measured: within 17 % at the band (the estimator's discretization and the 17-bit
         * quantization against the RK4 plant) */
        for (int i = 0; i < 2; i++)
            CHECK(fabs(offset_at_band[i] - unknown[i]) < 0.25 * fabs(unknown[i]),
                  "mode %d: offset %d at the band %g, true %g", m, i + 1, offset_at_band[i], unknown[i]);
        CHECK(wrong == 0 && final == -m && st == FBC_CROSS_CROSSED,
              "calibrated, mode %d: %d wrong samples, final %d, state %d", m, wrong, final, st);
        /* without calibration it has nothing: the offset stays 0 */
        wrong = run_plant_offset(par, m, tq, unknown, 1, 400, 0, 0, FBC_DECIDE_WINDOW, &final, &crossed, &st);
        CHECK(offset_end[0] == 0.0 && offset_end[1] == 0.0, "fit_extra 0 calibrates nothing");
        /* measured: the plain fit is fooled by the offset from mode -1 (217 wrong samples) */
        if (m < 0) CHECK(wrong > 0, "plain fit with the unknown offset, mode -1: never wrong?");
    }
}

/* mode.applied_torque: where the command is not what acted (the same unknown torque that fools
 * the plain fit from the command history above), the measured applied torque decides right,
 * both modes, plain and calibrated fits, whatever the delay of the command (not used). */
static fbc_trajectory *rest_reference(const fb_params *par);

static void test_applied_torque(const fb_params *par)
{
    int final, crossed, st;
    const double tq[2] = {0.1, -0.1}, unknown[2] = {0.01, 0.01};
    for (int m = -1; m <= 1; m += 2) {
        for (int fit = 0; fit <= 3; fit += 3)
            for (int d = 0; d <= 2; d += 2) {
                const int wrong = run_plant_offset(par, m, tq, unknown, d, 400, fit, 1,
                                                   FBC_DECIDE_WINDOW, &final, &crossed, &st);
                CHECK(crossed, "mode %d: the torques must cross", m);
                CHECK(wrong == 0 && final == -m && st == FBC_CROSS_CROSSED, "applied torque, "
                      "mode %d fit %d delay %d: %d wrong samples, final %d, state %d", m, fit, d,
                      wrong, final, st);
            }
        /* the same data with the command history: fooled (measured 217 wrong samples from -1) */
        if (m < 0)
            CHECK(run_plant_offset(par, m, tq, unknown, 1, 400, 0, 0, FBC_DECIDE_WINDOW, &final, &crossed, &st) > 0,
                  "command history with the unknown torque, mode -1: never wrong?");
    }
    /* in the controller: a missing reading is a named measurement fault */
    fbc_trajectory *tr = rest_reference(par);
    fbc_config c = fbc_config_default();
    c.mode_estimator = 1;
    c.mode.applied_torque = 1;
    fbc_controller *ctl = fbc_create(&c, tr, msg, sizeof msg);
    CHECK(ctl != NULL, "create: %s", msg);
    double r[FBC_TRAJ_COLS];
    fbc_trajectory_row(tr, 0, r);
    const double q[2] = {r[7], r[8]}, qd[2] = {0, 0}, zero[2] = {0, 0}, bad[2] = {0, NAN};
    fbc_output o;
    CHECK(fbc_step(ctl, 0.0, q, qd, &o) == FBC_FAULT_NONFINITE_MEAS &&
          strstr(o.fault_message, "mode.applied_torque"), "missing reading: %d %s", o.fault,
          o.fault_message);
    fbc_reset(ctl);
    fbc_set_applied_torque(ctl, zero);
    CHECK(fbc_step(ctl, 0.0, q, qd, &o) == 0, "reading given: fault %d %s", o.fault, o.fault_message);
    /* one reading per step: the next step without one trips */
    CHECK(fbc_step(ctl, 1e-3, q, qd, &o) == FBC_FAULT_NONFINITE_MEAS, "reading reused");
    fbc_reset(ctl);
    fbc_set_applied_torque(ctl, bad);
    CHECK(fbc_step(ctl, 0.0, q, qd, &o) == FBC_FAULT_NONFINITE_MEAS &&
          strstr(o.fault_message, "nan"), "non-finite reading: %d %s", o.fault, o.fault_message);
    fbc_destroy(ctl);
    fbc_trajectory_free(tr);
}

static void test_estimator_on_model_data(const fb_params *par)
{
    int final, crossed, st;
    /* at rest, no torque: no evidence, none needed; the start mode stays */
    const double zero[2] = {0, 0};
    for (int m = -1; m <= 1; m += 2) {
        CHECK(run_plant(par, m, zero, 1, 100, 2, &final, &crossed, &st) == 0 && final == m && st == 0,
              "at rest in mode %d: final %d state %d", m, final, st);
    }
    /* constant torques drive it through kappa = 0, both directions, delays 0..2: decided
     * right with the plain fit; with the default free constant acceleration (fit_extra 2) a
     * constant torque leaves almost nothing to tell the modes apart: never wrong, undecided */
    const double tq[2] = {0.1, -0.1};
    for (int m = -1; m <= 1; m += 2)
        for (int d = 0; d <= 2; d++) {
            int wrong = run_plant(par, m, tq, d, 300, 0, &final, &crossed, &st);
            CHECK(crossed, "mode %d: the torques must cross", m);
            CHECK(wrong == 0 && final == -m && st == FBC_CROSS_CROSSED,
                  "mode %d delay %d: %d wrong samples, final %d, state %d", m, d, wrong, final, st);
            wrong = run_plant(par, m, tq, d, 300, 2, &final, &crossed, &st);
            CHECK(wrong == 0, "fit_extra 2, mode %d delay %d: %d wrong samples", m, d, wrong);
        }
}

/* mode.decision = sequential: the fit grows from the band exit, so the same crossing is decided
 * earlier than with the full window, and right: both modes (both directions through kappa = 0),
 * plain and calibrated fits, with an unknown torque offset; at rest it never decides. */
static void test_sequential_decision(const fb_params *par)
{
    int final, crossed, st;
    const double zero[2] = {0, 0}, tq[2] = {0.1, -0.1}, unknown[2] = {0.01, 0.01};
    for (int m = -1; m <= 1; m += 2) {
        CHECK(run_plant_offset(par, m, zero, zero, 1, 200, 3, 1, FBC_DECIDE_SEQUENTIAL, &final,
                               &crossed, &st) == 0 && final == m && st == FBC_CROSS_APPROACHING,
              "sequential at rest in mode %d: final %d state %d", m, final, st);
        for (int fit = 0; fit <= 3; fit += 3) {
            int wrong = run_plant_offset(par, m, tq, unknown, 1, 400, fit, 1, FBC_DECIDE_WINDOW,
                                         &final, &crossed, &st);
            const int window_at = first_decided;
            CHECK(crossed && wrong == 0 && window_at > 0, "window, mode %d fit %d: %d wrong, "
                  "decided at %d", m, fit, wrong, window_at);
            wrong = run_plant_offset(par, m, tq, unknown, 1, 400, fit, 1, FBC_DECIDE_SEQUENTIAL,
                                     &final, &crossed, &st);
            CHECK(wrong == 0 && final == -m && st == FBC_CROSS_CROSSED, "sequential, mode %d fit "
                  "%d: %d wrong samples, final %d, state %d", m, fit, wrong, final, st);
            CHECK(first_decided > 0 && first_decided < window_at, "sequential, mode %d fit %d: "
                  "decided at sample %d, the window at %d", m, fit, first_decided, window_at);
        }
    }
}

/* A reference at rest at C = (0, 0.12) (kappa = 0.69, mode +1). */
static fbc_trajectory *rest_reference(const fb_params *par)
{
    const double Ca[2] = {0.0, 0.12}, Cb[2] = {0.0, 0.12};
    size_t n = tu_make_rows(par, Ca, Cb, 0.2, 1e-3, rows, MAXR);
    fbc_trajectory *tr = fbc_trajectory_from_rows(rows, n, par, 1e-6, msg, sizeof msg);
    CHECK(tr != NULL, "trajectory: %s", msg);
    return tr;
}

static void test_passive_sensor_and_reactions(const fb_params *par)
{
    fbc_trajectory *tr = rest_reference(par);
    fbc_config c = fbc_config_default();
    c.passive_sensor = 1;
    fbc_controller *ctl = fbc_create(&c, tr, msg, sizeof msg);
    CHECK(ctl != NULL, "create: %s", msg);
    double r[FBC_TRAJ_COLS];
    fbc_trajectory_row(tr, 0, r);
    const double q[2] = {r[7], r[8]}, qd[2] = {0, 0};
    double C[2], php[2], phm[2];
    fb_dgm(par, q, 1, C, php);
    fb_dgm(par, q, -1, C, phm);
    fbc_output o;
    /* no reading given: a named measurement fault */
    CHECK(fbc_step(ctl, 0.0, q, qd, &o) == FBC_FAULT_NONFINITE_MEAS && strstr(o.fault_message, "passive_sensor"),
          "missing reading: %d %s", o.fault, o.fault_message);
    /* the reading of the +1 branch: read, agrees with the reference, no fault */
    fbc_reset(ctl);
    fbc_set_passive_angle(ctl, php[0]);
    CHECK(fbc_step(ctl, 0.0, q, qd, &o) == 0 && o.mode_est == 1 && o.mode_sensor == 1 &&
          o.mode_conf == 1.0, "sensor +1: fault %d mode %d", o.fault, o.mode_est);
    /* the reading of the -1 branch: the robot is not where the reference is; stop */
    fbc_set_passive_angle(ctl, phm[0]);
    CHECK(fbc_step(ctl, 1e-3, q, qd, &o) == FBC_FAULT_FAILED_CROSSING && o.tau[0] == 0.0 &&
          o.tau[1] == 0.0 && !o.holding, "stop reaction: fault %d tau %g", o.fault, o.tau[0]);
    CHECK(strstr(o.fault_message, "mode -1") && strstr(o.fault_message, "passive-joint sensor") &&
          strstr(o.fault_message, "t = 0.001") && strstr(o.fault_message, "confidence 1.000"),
          "fault names time, estimate and confidence: %s", o.fault_message);
    fbc_destroy(ctl);

    /* hold, the reference never in mode -1 (no hold target): the pose of the fault instant held
     * in the true mode with its model */
    c.failed_crossing_reaction = FBC_REACT_HOLD;
    ctl = fbc_create(&c, tr, msg, sizeof msg);
    const double qoff[2] = {q[0] + 0.01, q[1] - 0.01};
    fb_dgm(par, qoff, -1, C, phm);
    fbc_set_passive_angle(ctl, phm[0]);
    CHECK(fbc_step(ctl, 0.0, qoff, qd, &o) == FBC_FAULT_FAILED_CROSSING && o.holding,
          "hold: fault %d holding %d", o.fault, o.holding);
    CHECK(fabs(o.q_ref[0] - qoff[0]) < 1e-15 && o.qd_ref[0] == 0.0 && fabs(o.kappa - fb_kappa(phm)) < 1e-12,
          "hold reference = the fault pose in mode -1 (q_ref %g, kappa %g)", o.q_ref[0], o.kappa);
    /* pushed away from the held pose: a restoring torque, from the mode -1 model */
    const double qpush[2] = {qoff[0] + 0.002, qoff[1]};
    fb_dgm(par, qpush, -1, C, phm);
    fbc_set_passive_angle(ctl, phm[0]);
    fbc_step(ctl, 1e-3, qpush, qd, &o);
    CHECK(o.holding && o.fault == FBC_FAULT_FAILED_CROSSING && o.tau[0] != 0.0 &&
          o.active_model != FBC_MODEL_NONE && o.kappa < 0, "hold drives: tau %g model %d kappa %g",
          o.tau[0], o.active_model, o.kappa);
    /* any other fault then stops */
    const double bad[2] = {NAN, 0};
    fbc_set_passive_angle(ctl, phm[0]);
    fbc_step(ctl, 2e-3, bad, qd, &o);
    CHECK(o.fault == FBC_FAULT_NONFINITE_MEAS && o.tau[0] == 0.0 && !o.holding, "then stop: %d", o.fault);
    fbc_destroy(ctl);
    fbc_trajectory_free(tr);
}

/* The hold target after a failed crossing (the reference from C = (0, 0.12) in mode +1 through
 * the Type 2 locus to (0, 0.03)): on along the joint path to the first row with |kappa| >=
 * kappa_min, never across kappa = 0; then the controller's hold move to it in the robot's mode
 * when the joints kept tracking the reference (the passive-joint sensor reads +1 past kappa = 0),
 * from the measured velocity to rest at that pose, away from kappa = 0 all the way. */
static void test_hold_target(const fb_params *par)
{
    const double Ca[2] = {0.0, 0.12}, Cb[2] = {0.0, 0.03};
    const size_t n = tu_make_rows(par, Ca, Cb, 0.4, 1e-3, rows, MAXR);
    fbc_trajectory *tr = fbc_trajectory_from_rows(rows, n, par, 1e-6, msg, sizeof msg);
    CHECK(tr != NULL, "trajectory: %s", msg);
    double r[FBC_TRAJ_COLS], rp[FBC_TRAJ_COLS];
    size_t kz = 0; /* first row past kappa = 0 */
    for (; fbc_trajectory_row(tr, kz, r) == 0 && r[13] >= 0.0; kz++) {}
    CHECK(kz > 0 && kz < n, "crossing at row %zu of %zu", kz, n);
    const double kmin = 0.3;
    double q[2] = {NAN, NAN};
    const long k = fbc_hold_target(tr, (double)kz * 1e-3, kmin, q);
    CHECK(k > (long)kz, "target after the crossing: row %ld", k);
    fbc_trajectory_row(tr, (size_t)k, r);
    fbc_trajectory_row(tr, (size_t)k - 1, rp);
    CHECK(fabs(r[13]) >= kmin && fabs(rp[13]) < kmin && q[0] == r[7] && q[1] == r[8],
          "the first row with |kappa| >= %g: kappa %g (before %g), q (%g, %g)", kmin, r[13], rp[13],
          q[0], q[1]);
    double q2[2] = {7.0, 7.0};
    CHECK(fbc_hold_target(tr, (double)(kz - 1) * 1e-3, kmin, q2) == -1 && q2[0] == 7.0,
          "before the crossing: never across kappa = 0 (q unchanged)");
    CHECK(fbc_hold_target(tr, (double)kz * 1e-3, 2.0, q2) == -1 && q2[0] == 7.0,
          "|kappa| never that high: none");

    /* the controller: the robot tracks the reference bit for bit but stays in mode +1 */
    fbc_config c = fbc_config_default();
    c.passive_sensor = 1;
    c.failed_crossing_reaction = FBC_REACT_HOLD;
    fbc_controller *ctl = fbc_create(&c, tr, msg, sizeof msg);
    CHECK(ctl != NULL, "create: %s", msg);
    fbc_output o;
    size_t s = 0;
    double qf[2] = {0, 0}, qdf[2] = {0, 0}, C[2], ph[2];
    for (; s < n; s++) {
        fbc_trajectory_row(tr, s, r);
        qf[0] = r[7]; qf[1] = r[8]; qdf[0] = r[9]; qdf[1] = r[10];
        fb_dgm(par, qf, 1, C, ph);
        fbc_set_passive_angle(ctl, ph[0]);
        if (fbc_step(ctl, (double)s * 1e-3, qf, qdf, &o)) break;
    }
    CHECK(o.fault == FBC_FAULT_FAILED_CROSSING && o.holding && fabs(o.kappa) < kmin,
          "fault %d holding %d at |kappa| %g < %g", o.fault, o.holding, fabs(o.kappa), kmin);
    CHECK(o.q_ref[0] == qf[0] && o.qd_ref[0] == qdf[0] && o.qd_ref[1] == qdf[1],
          "the move starts at the measured pose and velocity (qd_ref %g, qd %g)", o.qd_ref[0], qdf[0]);
    const double kf = fabs(o.kappa);
    fbc_hold_target(tr, (double)s * 1e-3, c.kappa_on + c.mode_ref_margin, q);
    int away = 1;
    for (size_t j = s + 1; j < s + 2000; j++) { /* the robot follows the hold reference */
        const double qh[2] = {o.q_ref[0], o.q_ref[1]}, qdh[2] = {o.qd_ref[0], o.qd_ref[1]};
        fb_dgm(par, qh, 1, C, ph);
        fbc_set_passive_angle(ctl, ph[0]);
        fbc_step(ctl, (double)j * 1e-3, qh, qdh, &o);
        away = away && o.kappa_ref > 0.0 && o.kappa_ref >= kf;
    }
    CHECK(o.holding && away && o.q_ref[0] == q[0] && o.q_ref[1] == q[1] && o.qd_ref[0] == 0.0 &&
          o.kappa_ref >= c.kappa_on + c.mode_ref_margin,
          "held at the target in mode +1, at rest, |kappa| never below the fault's: holding %d "
          "away %d q_ref (%g, %g) target (%g, %g) kappa_ref %g", o.holding, away, o.q_ref[0],
          o.q_ref[1], q[0], q[1], o.kappa_ref);
    fbc_destroy(ctl);
    fbc_trajectory_free(tr);
}

static void test_estimator_in_controller(const fb_params *par)
{
    /* at rest in the reference's mode with the estimator on: +1, confident, no fault; the
     * full model is used (the mode is known) */
    fbc_trajectory *tr = rest_reference(par);
    fbc_config c = fbc_config_default();
    c.mode_estimator = 1;
    fbc_controller *ctl = fbc_create(&c, tr, msg, sizeof msg);
    double r[FBC_TRAJ_COLS];
    fbc_trajectory_row(tr, 0, r);
    const double q[2] = {r[7], r[8]}, qd[2] = {0, 0};
    fbc_output o;
    for (int k = 0; k < 50; k++) fbc_step(ctl, k * 1e-3, q, qd, &o);
    CHECK(o.fault == 0 && o.mode_est == 1 && o.mode_conf == 1.0 && o.crossing_state == 0 &&
          o.active_model == FBC_MODEL_FULL, "at rest: fault %d mode %d conf %g model %d", o.fault,
          o.mode_est, o.mode_conf, o.active_model);
    CHECK(fbc_get_mode_estimator(ctl)->out.mode == 1, "estimator state visible");
    /* saved state carries the estimator */
    static unsigned char buf[1 << 17];
    CHECK(fbc_state_size() <= sizeof buf, "state size %zu", fbc_state_size());
    fbc_state_save(ctl, buf);
    fbc_reset(ctl);
    CHECK(fbc_state_restore(ctl, buf) == 0 && fbc_get_mode_estimator(ctl)->out.mode == 1 &&
          fbc_get_mode_estimator(ctl)->count > 0, "restore");
    fbc_destroy(ctl);
    fbc_trajectory_free(tr);
}

/* Step a controller for cfg along tr with the robot standing still at q (the passive-joint
 * sensor, when on, reads q's +1 branch) until the first fault: its step (o holds it, its
 * message copied to fault_text: the controller that owned it is gone), or -1. */
static char fault_text[512];
static int run_until_fault(const fbc_config *cfg, const fbc_trajectory *tr, size_t n,
                           const double q[2], fbc_output *o)
{
    const double qd[2] = {0, 0};
    double C[2], ph[2];
    fb_dgm(&cfg->model, q, 1, C, ph);
    fbc_controller *k = fbc_create(cfg, tr, msg, sizeof msg);
    CHECK(k != NULL, "create: %s", msg);
    if (!k) return -1;
    int at = -1;
    for (size_t s = 0; s < n && at < 0; s++) {
        if (cfg->passive_sensor) fbc_set_passive_angle(k, ph[0]);
        if (fbc_step(k, (double)s * 1e-3, q, qd, o)) at = (int)s;
    }
    snprintf(fault_text, sizeof fault_text, "%s", o->fault_message ? o->fault_message : "");
    o->fault_message = fault_text;
    fbc_destroy(k);
    return at;
}

/* A reference from C = (0, 0.12) (mode +1) to (0, 0.03) through the Type 2 locus (y ~ 0.0845)
 * and the robot standing still at its start pose: in mode +1 with certainty (|kappa| never
 * near 0), so the crossing has failed once the reference is past kappa = 0. */
static void test_certain_rule_and_precedence(const fb_params *par)
{
    const double Ca[2] = {0.0, 0.12}, Cb[2] = {0.0, 0.03};
    const size_t n = tu_make_rows(par, Ca, Cb, 0.4, 1e-3, rows, MAXR);
    fbc_trajectory *tr = fbc_trajectory_from_rows(rows, n, par, 1e-6, msg, sizeof msg);
    CHECK(tr != NULL, "trajectory: %s", msg);
    double r0[FBC_TRAJ_COLS], rk[FBC_TRAJ_COLS];
    fbc_trajectory_row(tr, 0, r0);
    const double q[2] = {r0[7], r0[8]};
    fbc_config c = fbc_config_default();
    c.stale_steps = 0;              /* the robot stands still on purpose */
    c.following_error_max = 10.0;
    fbc_output o;
    for (int sensor = 0; sensor <= 1; sensor++) {
        fbc_config g = c;
        g.mode_estimator = !sensor;
        g.passive_sensor = sensor;
        const int at = run_until_fault(&g, tr, n, q, &o);
        CHECK(at > 0 && o.fault == FBC_FAULT_FAILED_CROSSING && strstr(o.fault_message, "certain"),
              "sensor %d: fault %d at %d: %s", sensor, o.fault, at, o.fault_message);
        double rp[FBC_TRAJ_COLS];
        fbc_trajectory_row(tr, (size_t)at, rk);
        fbc_trajectory_row(tr, (size_t)at - 1, rp);
        CHECK(rk[13] < -c.mode_certain_margin && rp[13] >= -c.mode_certain_margin,
              "sensor %d: caught at the first step past -%g (kappa_ref %g, before %g)", sensor,
              c.mode_certain_margin, rk[13], rp[13]);
    }
    /* without the certain rule (margin 1) only the band rule, later */
    fbc_config late = c;
    late.mode_estimator = 1;
    late.mode_certain_margin = 1.0;
    int at_late = run_until_fault(&late, tr, n, q, &o);
    fbc_trajectory_row(tr, (size_t)at_late, rk);
    CHECK(o.fault == FBC_FAULT_FAILED_CROSSING && rk[13] < -(c.mode.kappa_band + c.mode_ref_margin),
          "band rule: fault %d kappa_ref %g", o.fault, rk[13]);
    /* precedence: the following error limit set just above the largest error before the
     * reference's kappa = 0 (and no margin rule): it is first exceeded with the reference in
     * mode -1, the robot certainly in +1: that step names the failed crossing */
    double e = 0.0;
    size_t kz = 0;
    for (; kz < n; kz++) {
        fbc_trajectory_row(tr, kz, rk);
        if (rk[13] < 0.0) break;
        e = fmax(e, fmax(fabs(rk[7] - q[0]), fabs(rk[8] - q[1])));
    }
    fbc_config pre = late;
    pre.mode_ref_margin = 0.8; /* no band rule either: only the following error can trip */
    pre.following_error_max = 1.0001 * e;
    int at = run_until_fault(&pre, tr, n, q, &o);
    fbc_trajectory_row(tr, (size_t)at, rk);
    CHECK(at >= (int)kz && rk[13] < 0.0,
          "precedence set-up: fault at %d (crossing at %zu), kappa_ref %g", at, kz, rk[13]);
    CHECK(o.fault == FBC_FAULT_FAILED_CROSSING && strstr(o.fault_message, "following error"),
          "precedence: fault %d: %s", o.fault, o.fault_message);
    pre.mode_estimator = 0; /* without the estimator the same step is a following error */
    CHECK(run_until_fault(&pre, tr, n, q, &o) == at && o.fault == FBC_FAULT_FOLLOWING_ERROR, "estimator off: fault %d", o.fault);
    /* a following error before the reference's crossing stays a following error */
    pre.mode_estimator = 1;
    pre.following_error_max = 0.5 * e;
    at = run_until_fault(&pre, tr, n, q, &o);
    fbc_trajectory_row(tr, (size_t)at, rk);
    CHECK(o.fault == FBC_FAULT_FOLLOWING_ERROR && rk[13] > 0.0, "early error: fault %d kappa_ref %g",
          o.fault, rk[13]);
    fbc_trajectory_free(tr);
}

/* The controller hands the estimator the DGM pair its step computes (fbc_mode_update_dgm); the
 * standalone fbc_mode_update computes its own. Closed loop through kappa = 0 on the library's
 * plant model (17-bit encoders, the torque acting one sample late, a torque the command does
 * not contain): beside the controller a standalone estimator fed the same samples and torques
 * must hold the same bytes after every step; all fits, command history and applied torque. */
static void test_dgm_pair_bit_identical(const fb_params *par)
{
    const double Ca[2] = {0.0, 0.12}, Cb[2] = {0.0, 0.05}, res = 2 * M_PI / 131072.0, h = 1e-3;
    const size_t n = tu_make_rows(par, Ca, Cb, 0.6, h, rows, MAXR);
    fbc_trajectory *tr = fbc_trajectory_from_rows(rows, n, par, 1e-6, msg, sizeof msg);
    CHECK(tr != NULL, "trajectory: %s", msg);
    for (int fit = 0; fit <= 3; fit++)
        for (int applied = 0; applied <= 1; applied++) {
            fbc_config c = fbc_config_default();
            c.mode_estimator = 1;
            c.mode.fit_extra = fit;
            c.mode.applied_torque = applied;
            fbc_controller *ctl = fbc_create(&c, tr, msg, sizeof msg);
            CHECK(ctl != NULL, "create: %s", msg);
            fbc_mode_estimator e;
            fbc_mode_init(&e, &c.mode, 1);
            const fbc_mode_estimator *ce = fbc_get_mode_estimator(ctl);
            CHECK(memcmp(&e, ce, sizeof e) == 0, "fit %d applied %d: initial states differ", fit,
                  applied);
            double r[FBC_TRAJ_COLS], C[2], phi[2];
            fbc_trajectory_row(tr, 0, r);
            fb_dgm(par, r + 7, 1, C, phi);
            double p[4] = {r[7], r[8], phi[0], phi[1]}, pd[4] = {0};
            double cmd[2] = {0, 0}, acted[2] = {0, 0};
            size_t same = 0, fitted = 0, decisive = 0;
            for (size_t k = 0; k < n && fbc_fault_code(ctl) == 0; k++) {
                const double q[2] = {quantize(p[0], res), quantize(p[1], res)}, qd[2] = {pd[0], pd[1]};
                if (applied) fbc_set_applied_torque(ctl, acted);
                fbc_output o;
                fbc_step(ctl, k * h, q, qd, &o);
                fbc_mode_update(&e, par, k * h, q, applied ? acted : cmd);
                if (memcmp(&e, ce, sizeof e) != 0) {
                    CHECK(0, "fit %d applied %d: estimator states differ at step %zu", fit,
                          applied, k);
                    break;
                }
                /* and the path before the pair: the newest interval's predictions are the
                 * forward dynamics at fb_dgm's angles of its own sample */
                if (e.count >= 2) {
                    const int cap = FBC_MODE_RING, kn = (e.head - 1 + cap) % cap;
                    const int j = (kn - 1 + cap) % cap, i = e.count >= 3 ? (kn - 2 + cap) % cap : j;
                    const double dt = e.t[kn] - e.t[i];
                    const double *ta = e.cmd[applied ? 0 : c.mode.delay_steps];
                    for (int hh = 0; hh < 2; hh++) {
                        double Cj[2], ph[2], phd[2], pdd[4];
                        const double rq[2] = {(e.q[kn][0] - e.q[i][0]) / dt, (e.q[kn][1] - e.q[i][1]) / dt};
                        fb_dgm(par, e.q[j], hh == 0 ? 1 : -1, Cj, ph);
                        const double pj[4] = {e.q[j][0], e.q[j][1], ph[0], ph[1]};
                        fb_passive_velocity(par, pj, rq, phd);
                        const double pdj[4] = {rq[0], rq[1], phd[0], phd[1]};
                        fbc_forward_dynamics(par, pj, pdj, ta, pdd, NULL);
                        CHECK(memcmp(pdd, e.acc[hh][j], sizeof e.acc[hh][j]) == 0, "fit %d applied "
                              "%d step %zu: prediction of mode %d not at its sample's DGM", fit,
                              applied, k, hh == 0 ? 1 : -1);
                    }
                }
                same++;
                fitted += e.out.llr != 0.0;
                decisive += fabs(e.out.llr) >= c.mode.decide_llr;
                acted[0] = cmd[0] + 0.002; /* last step's command, plus an unknown torque */
                acted[1] = cmd[1] - 0.002;
                cmd[0] = o.tau[0];
                cmd[1] = o.tau[1];
                plant_step(par, p, pd, acted, h);
            }
            /* not vacuous: the whole run compared, through the band, windows fitted and (but
             * fit 2, which this smooth crossing leaves undecided: measured) decisive */
            CHECK(same == n && fitted > 100 && (decisive > 0 || fit == 2) && fb_kappa(p + 2) < 0,
                  "fit %d applied %d: %zu of %zu steps compared (fault %d: %s), %zu fitted and %zu "
                  "decisive windows, final kappa %g", fit, applied, same, n, fbc_fault_code(ctl),
                  fbc_fault_message(ctl), fitted, decisive, fb_kappa(p + 2));
            if (fit == 3)
                CHECK(e.out.tau_offset[0] != 0.0 && e.out.tau_offset[1] != 0.0, "applied %d: no "
                      "offset calibrated", applied);
            fbc_destroy(ctl);
        }
    fbc_trajectory_free(tr);
}

int main(void)
{
    const fb_params par = fb_params_default();
    test_settings();
    test_estimator_on_model_data(&par);
    test_calibrated_offset(&par);
    test_applied_torque(&par);
    test_sequential_decision(&par);
    test_certain_rule_and_precedence(&par);
    test_passive_sensor_and_reactions(&par);
    test_hold_target(&par);
    test_estimator_in_controller(&par);
    test_dgm_pair_bit_identical(&par);
    return tu_report("test_mode");
}
