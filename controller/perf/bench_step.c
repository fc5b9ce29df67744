#define _POSIX_C_SOURCE 199309L /* clock_gettime */
/* Benchmark of fbc_step: median cost per step, by variant, along a trajectory through the
 * Type 2 singularity, and the blend law with the assembly-mode estimator on (fits 2 and 3).
 * The measured motion is the closed loop's: each variant first drives the library's own plant
 * model (RK4, 17-bit encoders, the command acting one step late) along the trajectory, its
 * samples recorded; then the recorded samples are replayed through fbc_step, timed in batches
 * (the same inputs give the same steps: the closed loop's work, no plant in the timing). A
 * crossing that faulted would time the cheap faulted path: the fault column shows it.
 * Usage: bench_controller_step [repeats [row [dump | rows]]]   (prints a Markdown table; row:
 * only that one, e.g. under callgrind --toggle-collect=fbc_step; dump: no timing, the closed
 * loop's fbc_output and estimator output bytes of every step to stdout, to compare two builds;
 * rows: the number of rows this build has, for compare_step.sh) */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "fivebar_controller.h"
#include "../tests/plant_rk4.h"

#define BATCH 100
/* the sequential decision's row only where the library has it (a baseline before API 8 does not) */
#if FBC_API_VERSION >= 8
#define ROWS 7
#else
#define ROWS 6
#endif

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

static int cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

int main(int argc, char **argv)
{
    const int repeats = argc > 1 ? atoi(argv[1]) : 20, only = argc > 2 ? atoi(argv[2]) : -1;
    const int dump = argc > 3 && strcmp(argv[3], "dump") == 0;
    if (argc > 3 && strcmp(argv[3], "rows") == 0) {
        printf("%d\n", ROWS);
        return 0;
    }
    const fb_params par = fb_params_default();
    /* rest-to-rest vertical crossing at x = 0, 0.6 s, 1 kHz */
    const size_t n = 601;
    const double h = 1e-3, res = 2 * 3.14159265358979323846 / 131072.0;
    double *rows = malloc(n * FBC_TRAJ_COLS * sizeof(double)), *meas = malloc(n * 4 * sizeof(double));
    for (size_t k = 0; k < n; k++) {
        const double T = 0.6, t = k * h, s = t / T, dy = 0.05 - 0.12;
        const double u = s * s * s * (10 - 15 * s + 6 * s * s);
        const double ud = (30 * s * s - 60 * s * s * s + 30 * s * s * s * s) / T;
        const double udd = (60 * s - 180 * s * s + 120 * s * s * s) / (T * T);
        const double C[2] = {0, 0.12 + u * dy}, Cd[2] = {0, ud * dy}, Cdd[2] = {0, udd * dy};
        double p[4], pd[4], pdd[4];
        fbc_state_from_cartesian(&par, C, Cd, Cdd, par.working_mode, p, pd, pdd);
        double *r = rows + k * FBC_TRAJ_COLS;
        const double v[FBC_TRAJ_COLS] = {t, C[0], C[1], Cd[0], Cd[1], Cdd[0], Cdd[1], p[0], p[1],
                                         pd[0], pd[1], pdd[0], pdd[1], sin(p[3] - p[2])};
        for (int c = 0; c < FBC_TRAJ_COLS; c++) r[c] = v[c];
    }
    char msg[FBC_MSG_LEN];
    fbc_trajectory *tr = fbc_trajectory_from_rows(rows, n, &par, 1e-6, msg, sizeof msg);
    if (!tr) { fprintf(stderr, "%s\n", msg); return 1; }
    const char *names[ROWS] = {"full", "simplified", "multimodel (hysteresis)", "multimodel (blend)",
                               "multimodel (blend) + mode estimator, fit 2 (default)",
                               "multimodel (blend) + mode estimator, fit 3",
#if FBC_API_VERSION >= 8
                               "multimodel (blend) + mode estimator, fit 3, sequential decision"
#endif
    };
    if (!dump)
        printf("| variant | median ns/step | p95 ns/step | steps | fault | crossed |\n|---|---|---|---|---|---|\n");
    double worst = 0;
    for (int v = 0; v < ROWS; v++) {
        if (only >= 0 && v != only) continue;
        fbc_config c = fbc_config_default();
        c.variant = v < 2 ? (fbc_variant)v : FBC_VARIANT_MULTIMODEL;
        c.blend = v >= 3;
        c.mode_estimator = v >= 4;
        c.mode.fit_extra = v >= 5 ? 3 : 2;
#if FBC_API_VERSION >= 8
        if (v == 6) c.mode.decision = FBC_DECIDE_SEQUENTIAL;
#endif
        fbc_controller *ctl = fbc_create(&c, tr, msg, sizeof msg);
        if (!ctl) { fprintf(stderr, "%s\n", msg); return 1; }
        /* the closed loop, recorded */
        double p[4] = {rows[7], rows[8], 0, 0}, pd[4] = {0}, C[2], cmd[2] = {0, 0};
        fb_dgm(&par, p, 1, C, p + 2);
        fbc_output o;
        for (size_t k = 0; k < n; k++) {
            double *m = meas + 4 * k;
            m[0] = round(p[0] / res) * res;
            m[1] = round(p[1] / res) * res;
            m[2] = pd[0];
            m[3] = pd[1];
            fbc_step(ctl, k * h, m, m + 2, &o);
            if (dump) {
                o.fault_message = NULL; /* a pointer: its text is compared at the end */
                fwrite(&o, sizeof o, 1, stdout);
                fwrite(&fbc_get_mode_estimator(ctl)->out, sizeof(fbc_mode_output), 1, stdout);
            }
            plant_step(&par, p, pd, cmd, h); /* the previous command acts */
            cmd[0] = o.tau[0];
            cmd[1] = o.tau[1];
        }
        const int fault = o.fault, crossed = fb_kappa(p + 2) < 0.0;
        if (dump) {
            fputs(fbc_fault_message(ctl), stdout);
            fbc_destroy(ctl);
            continue;
        }
        fbc_reset(ctl);
        const size_t nb = (n / BATCH) * repeats;
        double *per = malloc(nb * sizeof(double));
        volatile double sink = 0; /* keeps the steps from being optimized away */
        size_t b = 0;
        for (int rep = 0; rep < repeats; rep++) {
            for (size_t k0 = 0; k0 + BATCH <= n; k0 += BATCH) {
                const double t0 = now();
                for (size_t k = k0; k < k0 + BATCH; k++) {
                    const double *m = meas + 4 * k;
                    fbc_step(ctl, k * h, m, m + 2, &o);
                    sink += o.tau[0];
                }
                per[b++] = (now() - t0) / BATCH * 1e9;
            }
            fbc_reset(ctl);
        }
        qsort(per, b, sizeof(double), cmp);
        const double med = per[b / 2], p95 = per[(size_t)(0.95 * (b - 1))];
        if (v < 4) worst = fmax(worst, med); /* the budget is the laws'; the estimator is extra */
        printf("| %s | %.0f | %.0f | %zu | %d | %s |\n", names[v], med, p95, b * BATCH, fault,
               crossed ? "yes" : "no");
        free(per);
        fbc_destroy(ctl);
    }
    if (dump) return 0;
    printf("\nworst median of the laws: %.0f ns/step (budget 2000 ns; the mode estimator's rows "
           "are reported, not budgeted)\n", worst);
    fbc_trajectory_free(tr);
    free(rows);
    free(meas);
    return worst < 2000 ? 0 : 2;
}
