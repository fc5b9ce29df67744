/* Assembly-mode estimator and failed-crossing supervision: settings checks, the estimator on
 * data of the library's own forward dynamics (quantized, delayed), the passive-joint sensor,
 * the stop and hold reactions. (Plant-FMU data: controller/tests/test_mode_estimator.py.) */
#include <math.h>
#ifndef M_PI
#define M_PI 3.14159265358979323846 /* not in strict C11 */
#endif
#include <string.h>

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
    CHECK(strcmp(fbc_crossing_state_name(FBC_CROSS_RETURNED), "returned") == 0, "state name");
    CHECK(strcmp(fbc_fault_name(FBC_FAULT_FAILED_CROSSING), "failed crossing") == 0, "fault name");
}

static double quantize(double q, double res) { return res > 0 ? round(q / res) * res : q; }

/* The library's own plant model under a constant command received `delay` samples late,
 * RK4 at 0.1 ms, sampled at 1 kHz with a 17-bit encoder; the estimator beside it. Returns the
 * number of samples whose decided estimate differed from the true mode; *final the last
 * estimate, *crossed whether the true mode changed. */
static int run_plant(const fb_params *par, int mode0, const double tau[2], int delay, int n,
                     int fit_extra, int *final, int *crossed, int *max_state)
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
    fbc_mode_estimator e;
    fbc_mode_init(&e, &mc, mode0);
    double line[8][2] = {{0}};
    int wrong = 0;
    *max_state = 0;
    for (int k = 0; k < n; k++) {
        const double qm[2] = {quantize(p[0], res), quantize(p[1], res)};
        const double prev[2] = {k ? tau[0] : 0.0, k ? tau[1] : 0.0};
        const fbc_mode_output *o = fbc_mode_update(&e, par, k * h, qm, prev);
        const int truth = fb_kappa(p + 2) > 0 ? 1 : -1;
        wrong += o->mode != 0 && o->mode != truth;
        if (o->state > *max_state) *max_state = o->state;
        *final = o->mode;
        /* the command of this sample enters the delay line */
        for (int i = delay; i > 0; i--) { line[i][0] = line[i - 1][0]; line[i][1] = line[i - 1][1]; }
        line[0][0] = tau[0]; line[0][1] = tau[1];
        const double ta[2] = {line[delay][0], line[delay][1]};
        for (int s = 0; s < 10; s++) { /* RK4 on (p, pd) */
            double k1[8], k2[8], k3[8], k4[8], x[8], a[4];
            const double dt = h / 10;
            double *ks[4] = {k1, k2, k3, k4};
            for (int st = 0; st < 4; st++) {
                const double c = st == 0 ? 0 : (st == 3 ? 1 : 0.5);
                for (int i = 0; i < 8; i++)
                    x[i] = (i < 4 ? p[i] : pd[i - 4]) + (st ? c * dt * ks[st - 1][i] : 0.0);
                fbc_forward_dynamics(par, x, x + 4, ta, a, NULL);
                for (int i = 0; i < 4; i++) { ks[st][i] = x[4 + i]; ks[st][4 + i] = a[i]; }
            }
            for (int i = 0; i < 4; i++) {
                p[i] += dt / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
                pd[i] += dt / 6 * (k1[4 + i] + 2 * k2[4 + i] + 2 * k3[4 + i] + k4[4 + i]);
            }
        }
    }
    *crossed = (fb_kappa(p + 2) > 0 ? 1 : -1) != mode0;
    return wrong;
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

    /* hold: the pose of the fault instant held in the true mode with its model */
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

int main(void)
{
    const fb_params par = fb_params_default();
    test_settings();
    test_estimator_on_model_data(&par);
    test_passive_sensor_and_reactions(&par);
    test_estimator_in_controller(&par);
    return tu_report("test_mode");
}
