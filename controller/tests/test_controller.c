/* Controller: configuration checks, the law against the models, model switching
 * (hysteresis and blend), every supervisor fault, and a fuzz of the step. */
#include <math.h>
#ifndef M_PI
#define M_PI 3.14159265358979323846 /* not in strict C11 */
#endif
#include <stdlib.h>
#include <string.h>

#include "test_util.h"

#define MAXR 2000
static double rows[MAXR * FBC_TRAJ_COLS];
static char msg[FBC_MSG_LEN];

static void test_config(void)
{
    fbc_config c = fbc_config_default(), b;
    CHECK(fbc_config_check(&c, msg, sizeof msg) == 0, "default config rejected: %s", msg);
    CHECK(fabs(c.kp[0] - 3600) < 1e-12 && fabs(c.kd[1] - 120) < 1e-12, "default gains");
    b = c; b.kp[1] = -5; tu_expect_bad_config(&b, "kp[2] = -5");
    b = c; b.kd[0] = 0; tu_expect_bad_config(&b, "kd[1] = 0");
    b = c; b.kd[0] = NAN; tu_expect_bad_config(&b, "kd[1] = nan");
    b = c; b.kappa_on = 0.1; b.kappa_off = 0.2; tu_expect_bad_config(&b, "kappa_on = 0.1");
    b = c; b.kappa_off = -0.1; tu_expect_bad_config(&b, "kappa_off = -0.1");
    b = c; b.tau_max[0] = INFINITY; tu_expect_bad_config(&b, "tau_max[1] = inf");
    b = c; b.q_min[1] = 1; b.q_max[1] = 0; tu_expect_bad_config(&b, "q_min[2] = 1");
    b = c; b.variant = (fbc_variant)7; tu_expect_bad_config(&b, "variant = 7");
    b = c; b.blend = 2; tu_expect_bad_config(&b, "blend = 2");
    b = c; b.model.I1 = -1; tu_expect_bad_config(&b, "model.I1 = -1");
    b = c; b.following_error_max = 0; tu_expect_bad_config(&b, "following_error_max = 0");
    b = c; b.stale_steps = -1; tu_expect_bad_config(&b, "stale_steps = -1");
    b = c; b.stale_qd_ref_min = -1; tu_expect_bad_config(&b, "stale_qd_ref_min = -1");
    b = c; CHECK(fbc_config_set_gains(&b, -60, 1, msg, sizeof msg) == -1 && strstr(msg, "wn = -60"),
                 "negative wn: %s", msg);
    CHECK(fbc_config_set_gains(&b, 50, 0.7, msg, sizeof msg) == 0 && fabs(b.kp[0] - 2500) < 1e-12 &&
          fabs(b.kd[1] - 70) < 1e-12, "set_gains");
}

/* Rest-to-rest vertical motion at x = 0 from y0 to y1 (crosses Type 2 near y = 0.0845). */
static fbc_trajectory *vertical(const fb_params *par, double y0, double y1, double T, size_t *n)
{
    const double Ca[2] = {0.0, y0}, Cb[2] = {0.0, y1};
    *n = tu_make_rows(par, Ca, Cb, T, 1e-3, rows, MAXR);
    fbc_trajectory *tr = fbc_trajectory_from_rows(rows, *n, par, 1e-6, msg, sizeof msg);
    CHECK(tr != NULL, "trajectory: %s", msg);
    return tr;
}

static void test_law_matches_models(const fb_params *par)
{
    size_t n;
    fbc_trajectory *tr = vertical(par, 0.13, 0.10, 0.4, &n);
    fbc_config c = fbc_config_default();
    c.ff_advance = 0.0;
    fbc_output o;
    for (int variant = 0; variant < 3; variant++) {
        c.variant = (fbc_variant)variant;
        fbc_controller *ctl = fbc_create(&c, tr, msg, sizeof msg);
        CHECK(ctl != NULL, "create: %s", msg);
        for (size_t k = 0; k < n; k += 13) {
            const double *r = rows + k * FBC_TRAJ_COLS;
            /* measured = reference plus a small error, so the feedback terms count too */
            const double q[2] = {r[7] + 1e-3, r[8] - 2e-3}, qd[2] = {r[9] - 0.01, r[10] + 0.02};
            CHECK(fbc_step(ctl, r[0], q, qd, &o) == 0, "fault %d: %s", o.fault, o.fault_message);
            double v[2], p[4], pd[4], pdd[4], tf[2], ts[2];
            for (int i = 0; i < 2; i++)
                v[i] = r[11 + i] + c.kd[i] * (r[9 + i] - qd[i]) + c.kp[i] * (r[7 + i] - q[i]);
            fbc_state_from_joints(par, q, qd, v, r[13] > 0 ? 1 : -1, p, pd, pdd);
            fbc_tau_full(par, p, pd, pdd, tf);
            fbc_tau_simplified(par, q, qd, v, ts);
            double w = variant == 0 ? 1.0 : variant == 1 ? 0.0 : o.blend_weight;
            if (variant == 2) {
                double s = (fabs(fb_kappa(p + 2)) - c.kappa_off) / (c.kappa_on - c.kappa_off);
                s = fmin(1, fmax(0, s));
                CHECK(fabs(w - s * s * (3 - 2 * s)) < 1e-12, "blend weight %g at kappa %g", w,
                      fb_kappa(p + 2));
            }
            for (int i = 0; i < 2; i++) {
                const double td = w * tf[i] + (1 - w) * ts[i];
                CHECK(fabs(o.tau_demand[i] - td) < 1e-12 * (1 + fabs(td)),
                      "variant %d: tau_demand %g vs %g", variant, o.tau_demand[i], td);
                CHECK(fabs(o.error[i] - (r[7 + i] - q[i])) < 1e-12, "error output");
            }
            CHECK(fabs(o.kappa - fb_kappa(p + 2)) < 1e-12 && fabs(o.x - r[1]) < 1e-3, "measured pose");
            CHECK(fabs(o.q_ref[0] - r[7]) < 1e-12 && fabs(o.qdd_ref[1] - r[12]) < 1e-9 &&
                  fabs(o.kappa_ref - r[13]) < 1e-12, "reference output");
        }
        fbc_destroy(ctl);
    }
    /* the feedforward acceleration is read ff_advance later; q_ref, qd_ref are not */
    c.ff_advance = 2.5e-3;
    fbc_controller *ctl = fbc_create(&c, tr, msg, sizeof msg);
    const double *r = rows + 100 * FBC_TRAJ_COLS;
    fbc_reference ref;
    fbc_trajectory_eval(tr, r[0] + 2.5e-3, &ref);
    const double q[2] = {r[7], r[8]}, qd[2] = {r[9], r[10]};
    fbc_step(ctl, r[0], q, qd, &o);
    CHECK(fabs(o.qdd_ref[0] - ref.qdd[0]) < 1e-12 && fabs(o.qdd_ref[1] - ref.qdd[1]) < 1e-12 &&
          fabs(o.q_ref[0] - r[7]) < 1e-12 && fabs(ref.qdd[0] - r[11]) > 1e-3,
          "feedforward advance: %g vs %g (at t: %g)", o.qdd_ref[0], ref.qdd[0], r[11]);
    fbc_destroy(ctl);
    c.ff_advance = -1e-3;
    CHECK(fbc_create(&c, tr, msg, sizeof msg) == NULL && strstr(msg, "ff_advance = -0.001"),
          "negative ff_advance: %s", msg);
    fbc_trajectory_free(tr);
}

/* Exact tracking through the crossing with the multi-model law; returns the largest
 * torque step between samples and checks the switch points when not blending. */
static double run_switching(const fb_params *par, const fbc_trajectory *tr, size_t n, int blend)
{
    (void)par;
    fbc_config c = fbc_config_default();
    c.variant = FBC_VARIANT_MULTIMODEL;
    c.kappa_off = 0.2; c.kappa_on = 0.3;
    c.blend = blend;
    fbc_output o;
    fbc_controller *ctl = fbc_create(&c, tr, msg, sizeof msg);
    CHECK(ctl != NULL, "create: %s", msg);
    int state = -1, switches = 0, sign_ok = 1;
    double max_jump = 0, prev_tau = NAN;
    for (size_t k = 0; k < n; k++) {
        const double *r = rows + k * FBC_TRAJ_COLS, q[2] = {r[7], r[8]}, qd[2] = {r[9], r[10]};
        fbc_step(ctl, r[0], q, qd, &o);
        CHECK(o.fault == 0, "fault at row %zu: %s", k, o.fault_message);
        const double ak = fabs(r[13]);
        sign_ok &= (o.kappa > 0) == (r[13] > 0) || ak < 1e-9;
        if (!blend) {
            const int full = o.active_model == FBC_MODEL_FULL;
            const int expect = state < 0 ? ak >= c.kappa_on : state ? !(ak < c.kappa_off)
                                                                     : ak > c.kappa_on;
            CHECK(full == expect, "row %zu |kappa| = %g: model %d (previous %d)", k, ak,
                  o.active_model, state);
            switches += state >= 0 && full != state;
            state = full;
        } else {
            const int m = o.blend_weight >= 1 ? FBC_MODEL_FULL
                        : o.blend_weight <= 0 ? FBC_MODEL_SIMPLIFIED : FBC_MODEL_BLEND;
            CHECK(o.active_model == m, "active model %d vs weight %g", o.active_model, o.blend_weight);
        }
        if (k > 0) max_jump = fmax(max_jump, fabs(o.tau_demand[0] - prev_tau));
        prev_tau = o.tau_demand[0];
    }
    CHECK(sign_ok, "measured kappa does not follow the reference's sign through the crossing");
    if (!blend) CHECK(switches == 2, "%d switches for one crossing", switches);
    fbc_destroy(ctl);
    return max_jump;
}

static void test_switching(const fb_params *par)
{
    size_t n;
    fbc_trajectory *tr = vertical(par, 0.12, 0.05, 0.6, &n);
    const double jh = run_switching(par, tr, n, 0), jb = run_switching(par, tr, n, 1);
    printf("largest torque step between samples: hysteresis switch %.4g N.m, blend %.4g N.m\n", jh, jb);
    CHECK(jb < 0.5 * jh, "blend step %g not below the switch step %g", jb, jh);
    fbc_trajectory_free(tr);
}

static int step_fault(fbc_controller *ctl, double t, double q0, double q1, double qd0, double qd1,
                      fbc_output *o)
{
    const double q[2] = {q0, q1}, qd[2] = {qd0, qd1};
    return fbc_step(ctl, t, q, qd, o);
}

static void expect_fault(fbc_controller *ctl, const fbc_output *o, int code, const char *needle)
{
    CHECK(o->fault == code, "fault %d (%s), expected %d", o->fault, o->fault_message, code);
    CHECK(strstr(o->fault_message, needle) != NULL, "message '%s' lacks '%s'", o->fault_message, needle);
    CHECK(o->tau[0] == 0.0 && o->tau[1] == 0.0, "nonzero torque on a fault");
    /* latched: a good measurement does not clear it */
    fbc_output o2;
    const double *r = rows;
    CHECK(step_fault(ctl, r[0], r[7], r[8], 0, 0, &o2) == code && o2.tau[0] == 0.0, "not latched");
    fbc_reset(ctl);
    CHECK(step_fault(ctl, r[0], r[7], r[8], 0, 0, &o2) == 0, "reset did not clear: %s",
          o2.fault_message);
    fbc_reset(ctl);
}

static void test_faults(const fb_params *par)
{
    size_t n;
    fbc_trajectory *tr = vertical(par, 0.13, 0.10, 0.4, &n);
    fbc_config c = fbc_config_default();
    fbc_output o;
    fbc_controller *ctl = fbc_create(&c, tr, msg, sizeof msg);
    const double *r = rows;
    step_fault(ctl, 0, NAN, r[8], 0, 0, &o);
    expect_fault(ctl, &o, FBC_FAULT_NONFINITE_MEAS, "q = (nan");
    step_fault(ctl, 0, r[7], r[8], 0, -INFINITY, &o);
    expect_fault(ctl, &o, FBC_FAULT_NONFINITE_MEAS, "qd = (0, -inf)");
    step_fault(ctl, NAN, r[7], r[8], 0, 0, &o);
    expect_fault(ctl, &o, FBC_FAULT_NONFINITE_MEAS, "t = nan");
    step_fault(ctl, 0, r[7], r[8], 60, 0, &o);
    expect_fault(ctl, &o, FBC_FAULT_VELOCITY_LIMIT, "|qd1| = 60 exceeds 50");
    step_fault(ctl, 0, r[7] + 0.2, r[8], 0, 0, &o);
    expect_fault(ctl, &o, FBC_FAULT_FOLLOWING_ERROR, "|q1_ref - q1| = 0.2");
    step_fault(ctl, 0, r[7], 7.0, 0, 0, &o);
    expect_fault(ctl, &o, FBC_FAULT_POSITION_LIMIT, "q2 = 7 outside");
    fbc_destroy(ctl);

    /* geometric faults need a loose following-error trip to be reached */
    c.following_error_max = 100.0;
    ctl = fbc_create(&c, tr, msg, sizeof msg);
    step_fault(ctl, 0, M_PI, 0.0, 0, 0, &o); /* elbows d + 2 l1 = 0.298 m apart > 2 l2 */
    expect_fault(ctl, &o, FBC_FAULT_UNREACHABLE, "legs cannot close");
    const double q1 = acos(par->d / (2 * par->l1)); /* B1 = B2 */
    step_fault(ctl, 0, q1, M_PI - q1 + 1e-4, 0, 0, &o);
    expect_fault(ctl, &o, FBC_FAULT_B1B2, "|B1B2| = ");
    /* leg 1 almost stretched: C at 0.99999 (l1 + l2) from A1 */
    const double ang = 0.6, rr = 0.99999 * (par->l1 + par->l2);
    const double C[2] = {-0.5 * par->d + rr * cos(ang), rr * sin(ang)};
    double q[2], phi[2];
    CHECK(fb_igm(par, C, par->working_mode, q, phi) == FB_OK, "stretched pose unreachable");
    step_fault(ctl, 0, q[0], q[1], 0, 0, &o);
    expect_fault(ctl, &o, FBC_FAULT_TYPE1, "min |sin(phi_i - q_i)| = ");
    fbc_destroy(ctl);

    /* a reference outside the limits is refused at creation, naming the row */
    c = fbc_config_default();
    c.q_max[0] = rows[7] - 0.01;
    CHECK(fbc_create(&c, tr, msg, sizeof msg) == NULL && strstr(msg, "reference row 1 (t = 0): q1 = "),
          "reference outside q limits: %s", msg);
    c = fbc_config_default();
    c.type1_min = 0.99;
    CHECK(fbc_create(&c, tr, msg, sizeof msg) == NULL && strstr(msg, "Type 1 clearance"),
          "reference near Type 1: %s", msg);
    c = fbc_config_default();
    c.kp[0] = -1;
    CHECK(fbc_create(&c, tr, msg, sizeof msg) == NULL && strstr(msg, "kp[1] = -1"), "negative gain: %s",
          msg);
    fbc_trajectory_free(tr);
}

/* A frozen sensor: q_i repeated bit for bit while its reference moves trips after
 * stale_steps repeats, also with qd = 0 (difference velocity of a frozen encoder) and with
 * one joint only; on by default; a reference at rest, fresh (17-bit quantized) measurements of
 * a slow motion and stale_steps = 0 never trip. */
static double quantize17(double q) { const double c = 2.0 * M_PI / 131072; return round(q / c) * c; }

static void test_stale_measurement(const fb_params *par)
{
    size_t n;
    fbc_trajectory *tr = vertical(par, 0.13, 0.10, 0.4, &n);
    fbc_config c = fbc_config_default();
    CHECK(c.stale_steps == 20 && c.stale_qd_ref_min == 0.05, "stale check default: %d, %g",
          c.stale_steps, c.stale_qd_ref_min);
    fbc_output o;
    const size_t k0 = 100;
    for (size_t k = k0; k < k0 + 40; k++) /* the window moves fast enough to count */
        CHECK(fabs(rows[k * FBC_TRAJ_COLS + 9]) > 0.05, "row %zu: |qd1_ref| too small", k);
    const double *r = rows + k0 * FBC_TRAJ_COLS;
    for (int mode = 0; mode < 3; mode++) { /* 0: both frozen, qd = 0; 1: q1 only; 2: off */
        c.stale_steps = mode == 2 ? 0 : 20;
        fbc_controller *ctl = fbc_create(&c, tr, msg, sizeof msg);
        int tripped_at = -1;
        for (int k = 0; k < 40 && tripped_at < 0; k++) {
            const double *rk = r + k * FBC_TRAJ_COLS;
            const double q2 = mode == 1 ? rk[8] : r[8];
            if (step_fault(ctl, rk[0], r[7], q2, 0.0, mode == 1 ? rk[10] : 0.0, &o))
                tripped_at = k;
        }
        CHECK(mode < 2 ? tripped_at == 20 : tripped_at == -1, "mode %d: tripped at step %d (%s)",
              mode, tripped_at, o.fault_message);
        if (mode < 2)
            expect_fault(ctl, &o, FBC_FAULT_STALE_MEASUREMENT,
                         "the same in 21 readings in a row while |qd1_ref| = ");
        fbc_destroy(ctl);
    }
    /* at rest a repeated measurement is normal (qd_ref = 0 before the start) */
    c.stale_steps = 1;
    fbc_controller *ctl = fbc_create(&c, tr, msg, sizeof msg);
    for (int k = 0; k < 100; k++)
        CHECK(step_fault(ctl, rows[0] - 1.0 + k * 1e-3, rows[7], rows[8], 0.0, 0.0, &o) == 0,
              "rest tripped: %s", o.fault_message);
    fbc_destroy(ctl);
    fbc_trajectory_free(tr);
    /* a slow motion (|qd_ref| up to ~0.1 rad/s) read by 17-bit encoders: the default never trips */
    c = fbc_config_default();
    tr = vertical(par, 0.13, 0.11, 1.9, &n);
    ctl = fbc_create(&c, tr, msg, sizeof msg);
    double qd_max = 0.0;
    for (size_t k = 0; k < n; k++) {
        const double *rk = rows + k * FBC_TRAJ_COLS;
        qd_max = fmax(qd_max, fmax(fabs(rk[9]), fabs(rk[10])));
        CHECK(step_fault(ctl, rk[0], quantize17(rk[7]), quantize17(rk[8]), rk[9], rk[10], &o) == 0,
              "slow quantized motion tripped: %s", o.fault_message);
    }
    CHECK(qd_max > 0.05, "slow motion: max |qd_ref| = %g does not exercise the check", qd_max);
    fbc_destroy(ctl);
    fbc_trajectory_free(tr);
}

/* Whatever comes in, the torque is finite and within the limits. */
static void test_fuzz(const fb_params *par)
{
    size_t n;
    fbc_trajectory *tr = vertical(par, 0.12, 0.05, 0.6, &n);
    fbc_config c = fbc_config_default();
    c.following_error_max = 100.0;
    const double specials[] = {NAN, INFINITY, -INFINITY, 1e300, -1e300, 0.0, 1e-300};
    fbc_output o;
    int faults = 0, saturations = 0;
    for (int variant = 0; variant < 3; variant++) {
        c.variant = (fbc_variant)variant;
        fbc_controller *ctl = fbc_create(&c, tr, msg, sizeof msg);
        for (int k = 0; k < 30000; k++) {
            const double *r = rows + (size_t)(rand() % (int)n) * FBC_TRAJ_COLS;
            double q[2] = {r[7] + tu_urand(-0.3, 0.3), r[8] + tu_urand(-0.3, 0.3)};
            double qd[2] = {tu_urand(-40, 40), tu_urand(-40, 40)}, t = r[0];
            if (rand() % 10 == 0) q[rand() % 2] = specials[rand() % 7];
            if (rand() % 10 == 0) qd[rand() % 2] = specials[rand() % 7];
            if (rand() % 50 == 0) t = specials[rand() % 7];
            const int f = fbc_step(ctl, t, q, qd, &o);
            for (int i = 0; i < 2; i++) {
                CHECK(isfinite(o.tau[i]) && fabs(o.tau[i]) <= c.tau_max[i], "tau[%d] = %g", i, o.tau[i]);
                saturations += o.saturated[i];
            }
            CHECK(f == o.fault && (f == 0 || (o.tau[0] == 0 && o.tau[1] == 0)), "fault torque");
            CHECK(f == 0 || strlen(o.fault_message) > 0, "fault %d without message", f);
            if (f) { faults++; fbc_reset(ctl); }
        }
        fbc_destroy(ctl);
    }
    printf("fuzz: 90000 steps, %d faults, %d saturated axis-steps, all torques finite\n", faults,
           saturations);
    CHECK(faults > 1000 && saturations > 100, "fuzz did not exercise faults/saturation");
    fbc_trajectory_free(tr);
}

/* Saturation is counted and reported; the demand is kept. */
static void test_saturation(const fb_params *par)
{
    size_t n;
    fbc_trajectory *tr = vertical(par, 0.13, 0.10, 0.4, &n);
    fbc_config c = fbc_config_default();
    fbc_output o;
    fbc_controller *ctl = fbc_create(&c, tr, msg, sizeof msg);
    const double *r = rows + 100 * FBC_TRAJ_COLS;
    for (int k = 0; k < 3; k++) step_fault(ctl, r[0], r[7] - 0.09, r[8] + 0.09, r[9] - 5, r[10] + 5, &o);
    CHECK(o.fault == 0, "fault %s", o.fault_message);
    CHECK(o.saturated[0] && o.saturated[1] && o.saturation_count[0] == 3 && o.steps == 3,
          "saturation flags/counts %d %d %lu %lu", o.saturated[0], o.saturated[1],
          o.saturation_count[0], o.steps);
    CHECK(fabs(o.tau[0]) == c.tau_max[0] && fabs(o.tau_demand[0]) > c.tau_max[0] &&
          (o.tau[0] > 0) == (o.tau_demand[0] > 0), "saturated torque %g, demand %g", o.tau[0],
          o.tau_demand[0]);
    fbc_destroy(ctl);
    fbc_trajectory_free(tr);
}

int main(void)
{
    srand(777);
    const fb_params par = fb_params_default();
    test_config();
    test_law_matches_models(&par);
    test_switching(&par);
    test_faults(&par);
    test_saturation(&par);
    test_stale_measurement(&par);
    test_fuzz(&par);
    return tu_report("test_controller");
}
