/* Assembly-mode estimator (fivebar_controller.h, fbc_mode_*).
 *
 * Both assembly modes share q, so the encoders alone cannot tell them apart; their dynamics
 * differ: for the same q, qd and torque the two branches predict different joint
 * accelerations. Each hypothesis a = +-1 predicts the joint motion over a sliding window of
 * measured samples (forward dynamics on the DGM branch a, the torques that reached the plant);
 * the hypothesis whose double-integrated acceleration, plus a free offset and rate per axis,
 * fits the measured angles better wins. The log-likelihood ratio of the two fits (Gaussian
 * residuals, variance the larger of the encoder's and the better fit's own) is the evidence.
 *
 * The mode can only change where |kappa| (the same for both branches, known from q) is near
 * 0, so: outside that band the estimate is held (continuity); in it the estimate is 0
 * (undecided); after leaving it the window refills and the first decisive window (|LLR| >=
 * decide_llr) sets the new estimate, held until the next band passage.
 *
 * decision = sequential: after the band exit the fit does not wait for the full window: it
 * covers all the samples since the exit (the start angle and rate still free, the variance rule
 * the same), growing by one per sample until it is the window, so the evidence accumulates
 * from the exit as in a sequential test (co_sim/mode_detectability.py's ideal one); the same
 * confirm fits in a row decide.
 *
 * Certainty: the mode can change only where kappa passes through 0. While the measured |kappa|
 * stays above a bound (certain_kappa plus 3x the recent per-sample step of |kappa|, so a sign
 * change between two samples is not missed) since the mode was last known, the mode is known,
 * in the band too (out.certain = 1).
 *
 * fit_extra = 3: where the mode is known (held, outside the band) the motion that branch's
 * prediction leaves unexplained measures the model's torque offset per axis (friction,
 * payload): recursive least squares with forgetting (CALIB_GAIN per sample). It is
 * frozen from the band on and added, identical, to the torque of both hypotheses, whose fits
 * are then plain (no free parameter that could absorb the other branch's dynamics).
 *
 * applied_torque = 1: the torque is the drives' measured one over the interval ending at t, not
 * the delayed command: a torque lost or clipped on its way to the plant then misleads neither
 * hypothesis. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fivebar_controller.h"

fbc_mode_config fbc_mode_config_default(void)
{
    fbc_mode_config c;
    memset(&c, 0, sizeof c);
    c.window = 20;
    c.sigma_q = 2.0 * 3.14159265358979323846 / 131072.0 / sqrt(12.0); /* 17-bit quantization */
    c.decide_llr = 9.2; /* 1e4 : 1 */
    c.kappa_band = 0.15;
    c.delay_steps = 1;
    c.fit_extra = 2;
    c.confirm = 3;
    c.certain_kappa = 0.02;
    return c;
}

int fbc_mode_config_check(const fbc_mode_config *c, char *msg, size_t n)
{
    if (c->window < 4 || c->window > FBC_MODE_MAX_WINDOW) {
        snprintf(msg, n, "mode.window = %d: must be in [4, %d] samples", c->window,
                 FBC_MODE_MAX_WINDOW);
        return -1;
    }
    if (!isfinite(c->sigma_q) || !(c->sigma_q >= 0.0)) {
        snprintf(msg, n, "mode.sigma_q = %g: must be a finite number >= 0 (rad)", c->sigma_q);
        return -1;
    }
    if (!isfinite(c->decide_llr) || !(c->decide_llr > 0.0)) {
        snprintf(msg, n, "mode.decide_llr = %g: must be a finite number > 0", c->decide_llr);
        return -1;
    }
    if (!isfinite(c->kappa_band) || !(c->kappa_band > 0.0) || !(c->kappa_band < 1.0)) {
        snprintf(msg, n, "mode.kappa_band = %g: must be in (0, 1)", c->kappa_band);
        return -1;
    }
    if (c->delay_steps < 0 || c->delay_steps >= FBC_MODE_MAX_DELAY) {
        snprintf(msg, n, "mode.delay_steps = %d: must be in [0, %d]", c->delay_steps,
                 FBC_MODE_MAX_DELAY - 1);
        return -1;
    }
    if (c->confirm < 1 || c->confirm > FBC_MODE_MAX_WINDOW) {
        snprintf(msg, n, "mode.confirm = %d: must be in [1, %d] windows", c->confirm,
                 FBC_MODE_MAX_WINDOW);
        return -1;
    }
    if (c->fit_extra < 0 || c->fit_extra > 3) {
        snprintf(msg, n, "mode.fit_extra = %d: must be 0 (none), 1 (gain), 2 (acceleration) or 3 "
                 "(calibrated offset)", c->fit_extra);
        return -1;
    }
    if (c->applied_torque != 0 && c->applied_torque != 1) {
        snprintf(msg, n, "mode.applied_torque = %d: must be 0 (command history) or 1 (measured)",
                 c->applied_torque);
        return -1;
    }
    if (c->decision != FBC_DECIDE_WINDOW && c->decision != FBC_DECIDE_SEQUENTIAL) {
        snprintf(msg, n, "mode.decision = %d: must be 0 (window) or 1 (sequential)", c->decision);
        return -1;
    }
    if (!isfinite(c->certain_kappa) || !(c->certain_kappa > 0.0) ||
        !(c->certain_kappa < c->kappa_band)) {
        snprintf(msg, n, "mode.certain_kappa = %g: must be in (0, mode.kappa_band = %g)",
                 c->certain_kappa, c->kappa_band);
        return -1;
    }
    return 0;
}

void fbc_mode_init(fbc_mode_estimator *e, const fbc_mode_config *cfg, int mode0)
{
    memset(e, 0, sizeof *e);
    e->cfg = *cfg;
    e->held = mode0 >= 0 ? 1 : -1;
    e->start_mode = e->held;
    e->out.mode = e->held;
    e->out.confidence = 1.0; /* the start pose is known */
    e->out.state = FBC_CROSS_APPROACHING;
    e->out.certain = 1;
    e->kappa_prev = NAN;
    e->best_llr = INFINITY;
}

/* Forgetting of the torque-offset calibration (fit_extra = 3) per sample: a memory of ~33
 * samples. Measured (experiment 6 + its 200-sample Monte Carlo): 0.003 / 0.01 / 0.02 / 0.03 /
 * 0.05 gave 11 / 6 / 2 / 0 / 0 Monte Carlo false alarms and 0 / 0 / 1 / 1 / 1 on the 8
 * scenarios. */
#define CALIB_GAIN 0.03
/* Sequential decision: the growing fit starts once it has this many residual degrees of
 * freedom (both axes). */
#define SEQ_MIN_DOF 4
#define CALIB_RIDGE 1e-3

/* Joint accelerations of hypothesis a at (q, qd) under tau, phi the passive angles of branch
 * a at q (the DGM); with dq (non-NULL) also d qdd / d tau. 0 on success. */
static int predict(const fb_params *par, const double q[2], const double phi[2],
                   const double qd[2], const double tau[2], double qdd[2], double dq[2][2])
{
    double phid[2], pdd[4];
    const double p[4] = {q[0], q[1], phi[0], phi[1]};
    if (fb_passive_velocity(par, p, qd, phid) != FB_OK) return -1;
    const double pd[4] = {qd[0], qd[1], phid[0], phid[1]};
    if (fbc_forward_dynamics_sensitivity(par, p, pd, tau, pdd, NULL, dq) != FB_OK) return -1;
    if (!isfinite(pdd[0]) || !isfinite(pdd[1])) return -1;
    qdd[0] = pdd[0];
    qdd[1] = pdd[1];
    return 0;
}

/* Solve the n x n (n <= 3) system A x = b by Gaussian elimination; -1 if singular. */
static int solve_small(int n, double A[3][3], double b[3])
{
    for (int c = 0; c < n; c++) {
        int piv = c;
        for (int r = c + 1; r < n; r++)
            if (fabs(A[r][c]) > fabs(A[piv][c])) piv = r;
        if (!(fabs(A[piv][c]) > 1e-300)) return -1;
        for (int k = 0; k < n; k++) { double t = A[c][k]; A[c][k] = A[piv][k]; A[piv][k] = t; }
        double t = b[c]; b[c] = b[piv]; b[piv] = t;
        for (int r = c + 1; r < n; r++) {
            const double f = A[r][c] / A[c][c];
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

/* Free parameters per axis of the window fit: start angle and rate, plus the gain (fit 1) or
 * the constant acceleration (fit 2). */
static int fit_params(int fit) { return fit == 1 || fit == 2 ? 3 : 2; }

/* Residual sum of squares of the measured window against hypothesis h (0: a = +1, 1: a = -1):
 * per axis, q_j ~ c0 + c1 t_j + s_j (+ c2 t_j^2 / 2 with fit 2, or c2 s_j instead of s_j with
 * fit 1) by least squares, s the double integral of the predicted accelerations (plus the
 * torque offset's, fit 3) from the window's first sample (c0, c1: the unknown start angle and
 * rate). */
static double window_rss(const fbc_mode_estimator *e, int h)
{
    const int n = e->count, cap = FBC_MODE_RING, first = (e->head - n + cap) % cap;
    const int fit = e->cfg.fit_extra, m = fit_params(fit);
    const double *off = e->out.tau_offset;
    double rss = 0.0;
    for (int ax = 0; ax < 2; ax++) {
        double s = 0.0, u = 0.0, A[3][3] = {{0}}, b[3] = {0}, yy = 0.0;
        const double t0 = e->t[first];
        for (int k = 0; k < n; k++) {
            const int j = (first + k) % cap;
            const double tj = e->t[j] - t0;
            const int gain = fit == 1;
            const double x[3] = {1.0, tj, gain ? s : 0.5 * tj * tj};
            const double y = e->q[j][ax] - (gain ? 0.0 : s) - e->q[first][ax];
            for (int r = 0; r < m; r++) {
                for (int c = 0; c < m; c++) A[r][c] += x[r] * x[c];
                b[r] += x[r] * y;
            }
            yy += y * y;
            if (k + 1 < n) { /* advance to the next sample with the acceleration of interval j */
                const double dt = e->t[(j + 1) % cap] - e->t[j];
                const double acc = e->acc[h][j][ax] + (fit == 3 ? e->minv[h][j][ax][0] * off[0] +
                                                           e->minv[h][j][ax][1] * off[1] : 0.0);
                s += dt * u + 0.5 * dt * dt * acc;
                u += dt * acc;
            }
        }
        double bb[3] = {b[0], b[1], b[2]};
        if (solve_small(m, A, bb) == 0) {
            double expl = 0.0;
            for (int r = 0; r < m; r++) expl += bb[r] * b[r];
            rss += yy - expl;
        } else {
            rss += yy;
        }
    }
    return rss > 0.0 ? rss : 0.0;
}

static double sigmoid(double x) { return 1.0 / (1.0 + exp(-x)); }

/* Predictions of interval j (both hypotheses) at q_j with rate qd, phi[h] the passive angles
 * of q_j on branch h; with fit_extra = 3 also d qdd / d tau (qdd is affine in tau: the
 * reduced inverse inertia, from the forward dynamics' own factorisation). */
static int predict_interval(fbc_mode_estimator *e, const fb_params *model, int j,
                            const double phi[2][2], const double qd[2], const double tau[2])
{
    for (int h = 0; h < 2; h++)
        if (predict(model, e->q[j], phi[h], qd, tau, e->acc[h][j],
                    e->cfg.fit_extra == 3 ? e->minv[h][j] : NULL) != 0)
            return -1;
    return 0;
}

/* fit_extra = 3, mode known: recursive least squares with forgetting of a constant torque
 * offset per axis on the held branch: over the window, the motion a unit offset on each axis
 * would add (double integral of d qdd / d tau) against the motion the prediction leaves
 * unexplained, both with the free start angle and rate per axis projected out; the window's
 * normal equations are added to the running ones, forgotten by 1 - CALIB_GAIN per sample.
 * (Also tried, measured in experiment 6: a share of the model's friction and a gain on the
 * predicted acceleration as further parameters; they absorbed the other branch's dynamics.) */
static void calibrate(fbc_mode_estimator *e)
{
    const int h = e->held > 0 ? 0 : 1;
    const int n = e->count, cap = FBC_MODE_RING, first = (e->head - n + cap) % cap;
    enum { np = 2 };
    double S[FBC_MODE_RING][2][np], Y[FBC_MODE_RING][2], tt[FBC_MODE_RING];
    double s[2][np] = {{0}}, u[2][np] = {{0}}, sy[2] = {0}, uy[2] = {0};
    for (int k = 0; k < n; k++) {
        const int j = (first + k) % cap;
        tt[k] = e->t[j] - e->t[first];
        for (int ax = 0; ax < 2; ax++) {
            for (int p = 0; p < np; p++) S[k][ax][p] = s[ax][p];
            Y[k][ax] = e->q[j][ax] - e->q[first][ax] - sy[ax];
        }
        if (k + 1 == n) break;
        const double dt = e->t[(j + 1) % cap] - e->t[j];
        for (int ax = 0; ax < 2; ax++) {
            const double a = e->acc[h][j][ax];
            sy[ax] += dt * uy[ax] + 0.5 * dt * dt * a;
            uy[ax] += dt * a;
            for (int p = 0; p < np; p++) { /* p: the torque axis of the offset */
                const double ap = e->minv[h][j][ax][p];
                s[ax][p] += dt * u[ax][p] + 0.5 * dt * dt * ap;
                u[ax][p] += dt * ap;
            }
        }
    }
    /* project [1, t] out of every column, per axis */
    double T[2][2] = {{0}};
    T[0][0] = n;
    for (int k = 0; k < n; k++) { T[0][1] += tt[k]; T[1][1] += tt[k] * tt[k]; }
    T[1][0] = T[0][1];
    const double det = T[0][0] * T[1][1] - T[0][1] * T[1][0];
    if (!(fabs(det) > 1e-300)) return;
    double Aw[np][np] = {{0}}, bw[np] = {0};
    for (int ax = 0; ax < 2; ax++)
        for (int c = -1; c < np; c++) { /* c = -1: Y; else column c */
            double m0 = 0.0, m1 = 0.0;
            for (int k = 0; k < n; k++) {
                const double v = c < 0 ? Y[k][ax] : S[k][ax][c];
                m0 += v;
                m1 += v * tt[k];
            }
            const double a0 = (T[1][1] * m0 - T[0][1] * m1) / det, a1 = (T[0][0] * m1 - T[1][0] * m0) / det;
            for (int k = 0; k < n; k++) {
                double *v = c < 0 ? &Y[k][ax] : &S[k][ax][c];
                *v -= a0 + a1 * tt[k];
            }
        }
    for (int k = 0; k < n; k++)
        for (int ax = 0; ax < 2; ax++)
            for (int p = 0; p < np; p++) {
                bw[p] += S[k][ax][p] * Y[k][ax];
                for (int q = 0; q < np; q++) Aw[p][q] += S[k][ax][p] * S[k][ax][q];
            }
    double A[3][3], b[3];
    for (int p = 0; p < np; p++) {
        e->cal_b[p] = (1.0 - CALIB_GAIN) * e->cal_b[p] + bw[p];
        for (int q = 0; q < np; q++) e->cal_A[p][q] = (1.0 - CALIB_GAIN) * e->cal_A[p][q] + Aw[p][q];
    }
    /* a small ridge (relative to each diagonal): a direction the motion does not excite stays
     * near 0 */
    for (int p = 0; p < np; p++) {
        b[p] = e->cal_b[p];
        for (int q = 0; q < np; q++) A[p][q] = e->cal_A[p][q] + (p == q ? CALIB_RIDGE * e->cal_A[p][p] : 0.0);
    }
    if (solve_small(np, A, b) != 0) return;
    for (int p = 0; p < np; p++)
        if (!isfinite(b[p])) return;
    e->out.tau_offset[0] = b[0];
    e->out.tau_offset[1] = b[1];
}

/* Certainty: 0 once |kappa| comes within the bound of 0 (the mode may have changed there). */
static void update_certainty(fbc_mode_estimator *e, double akap)
{
    if (isfinite(e->kappa_prev)) {
        e->kappa_steps[2] = e->kappa_steps[1];
        e->kappa_steps[1] = e->kappa_steps[0];
        e->kappa_steps[0] = fabs(akap - e->kappa_prev);
    }
    e->kappa_prev = akap;
    const double step = fmax(e->kappa_steps[0], fmax(e->kappa_steps[1], e->kappa_steps[2]));
    if (akap <= e->cfg.certain_kappa + 3.0 * step) e->out.certain = 0;
}

const fbc_mode_output *fbc_mode_update(fbc_mode_estimator *e, const fb_params *model, double t,
                                       const double q[2], const double tau[2])
{
    fb_dgm_pair d;
    const fb_status st = fb_dgm_both(model, q, &d);
    return fbc_mode_update_dgm(e, model, t, q, tau, &d, st);
}

const fbc_mode_output *fbc_mode_update_dgm(fbc_mode_estimator *e, const fb_params *model,
                                           double t, const double q[2], const double tau[2],
                                           const fb_dgm_pair *dgm, fb_status dgm_status)
{
    const fbc_mode_config *g = &e->cfg;
    const int cap = FBC_MODE_RING;
    /* the torque that acted on the plant over the interval ending now: measured (applied_torque),
     * else the command of delay_steps samples before the previous one (the ring holds the last
     * delay_steps + 1) */
    memmove(e->cmd[1], e->cmd[0], sizeof e->cmd[0] * (size_t)g->delay_steps);
    e->cmd[0][0] = tau[0];
    e->cmd[0][1] = tau[1];
    const int d = g->applied_torque ? 0 : g->delay_steps;
    const double tau_applied[2] = {e->cmd[d][0], e->cmd[d][1]};

    /* fb_dgm's arithmetic: the angles of a branch from the one pair (of the other branch
     * only outside the band, below) */
    const int reach = dgm_status == FB_OK;
    double phi[2][2] = {{0}};
    if (reach) fb_dgm_angles(dgm, 1, phi[0]);
    const double akap = reach ? fabs(fb_kappa(phi[0])) : 0.0;
    e->out.abs_kappa = akap;
    update_certainty(e, akap);
    if (!reach || akap < g->kappa_band) {
        /* in the band: the hypotheses coincide; undecided until the window refills outside,
         * unless the mode is certain (|kappa| never near 0 since it was known) */
        e->count = 0;
        e->streak = 0;
        e->passages += !e->in_band;
        e->in_band = 1;
        if (!e->out.certain) e->held = 0;
        e->out.mode = e->held;
        e->out.confidence = e->held == 0 ? 0.0 : (isinf(e->best_llr) ? 1.0 : sigmoid(e->best_llr));
        e->out.llr = 0.0;
        e->out.state = FBC_CROSS_IN_BAND;
        return &e->out;
    }
    e->in_band = 0;
    fb_dgm_angles(dgm, -1, phi[1]);

    /* append sample k; complete sample k-1 (its acceleration needs the central rate) */
    const int k = e->head;
    e->t[k] = t;
    e->q[k][0] = q[0];
    e->q[k][1] = q[1];
    e->head = (k + 1) % cap;
    if (e->count < cap) e->count++;
    if (e->count >= 2) {
        /* central rate at sample k-1; the first interval has only the one-sided one */
        const int j = (k - 1 + cap) % cap, i = e->count >= 3 ? (k - 2 + cap) % cap : j;
        const double dt = e->t[k] - e->t[i];
        const double qd[2] = {(e->q[k][0] - e->q[i][0]) / dt, (e->q[k][1] - e->q[i][1]) / dt};
        /* sample k-1 was appended by the previous call, which kept its angles */
        if (predict_interval(e, model, j, e->phi_last, qd, tau_applied) != 0)
            e->count = 0; /* no prediction: start the window again */
    }
    memcpy(e->phi_last, phi, sizeof phi);
    /* the window holds count samples; the newest has no acceleration yet, so fit the first
     * count - 1 (they all have one): the full window, or (sequential, undecided) all the samples
     * since the band exit once they outnumber the free parameters */
    const int full = g->window + 1, have = e->count - 1 < full ? e->count - 1 : full;
    const int grow = g->decision == FBC_DECIDE_SEQUENTIAL && e->held == 0;
    if (have < full && !(grow && have >= fit_params(g->fit_extra) + SEQ_MIN_DOF / 2)) {
        e->out.llr = 0.0;
        if (e->held == 0) e->out.confidence = 0.0;
        goto done;
    }
    {
        const int saved_head = e->head, saved_count = e->count;
        e->head = k; /* fit the window ending at sample k-1 */
        e->count = have;
        /* the mode is known here: calibrate the torque offset first (fit_extra = 3) */
        if (g->fit_extra == 3 && e->held != 0) calibrate(e);
        const double rp = window_rss(e, 0), rm = window_rss(e, 1);
        e->head = saved_head;
        e->count = saved_count;
        const int dof = 2 * have - 2 * fit_params(g->fit_extra);
        const double var = fmax(g->sigma_q * g->sigma_q, fmin(rp, rm) / dof);
        const double llr = (rm - rp) / (2.0 * fmax(var, 1e-30));
        e->out.llr = llr;
        e->out.rss[0] = rp;
        e->out.rss[1] = rm;
        /* decisive windows of one sign, with no decisive window of the other sign between them
         * (the first windows after the band can be decisive and wrong when the exit is slow:
         * measured, experiment 6) */
        const int sgn = fabs(llr) >= g->decide_llr ? (llr > 0 ? 1 : -1) : 0;
        if (sgn != 0) e->streak = sgn * e->streak > 0 ? e->streak + sgn : sgn; /* opposite: restart */
        if (e->held == 0 && abs(e->streak) >= g->confirm) {
            e->held = sgn;
            e->best_llr = fabs(llr);
            e->out.certain = 1; /* the mode is known again: certain until |kappa| nears 0 */
        } else if (e->held != 0) {
            if (e->held * llr > e->best_llr) e->best_llr = e->held * llr;
            if (e->held * llr <= -g->decide_llr) e->contradictions++;
        }
    }
done:
    e->out.mode = e->held;
    e->out.confidence = e->held == 0 ? 0.0 : (isinf(e->best_llr) ? 1.0 : sigmoid(e->best_llr));
    if (e->held == 0) e->out.state = FBC_CROSS_IN_BAND; /* left the band, not yet decided */
    else if (e->passages == 0) e->out.state = FBC_CROSS_APPROACHING;
    else e->out.state = e->held == e->start_mode ? FBC_CROSS_RETURNED : FBC_CROSS_CROSSED;
    e->out.contradictions = e->contradictions;
    return &e->out;
}

size_t fbc_mode_estimator_size(void) { return sizeof(fbc_mode_estimator); }

const char *fbc_crossing_state_name(int state)
{
    switch (state) {
    case FBC_CROSS_APPROACHING: return "approaching";
    case FBC_CROSS_IN_BAND: return "in band";
    case FBC_CROSS_CROSSED: return "crossed";
    case FBC_CROSS_RETURNED: return "returned";
    }
    return "unknown";
}
