#define _POSIX_C_SOURCE 199309L /* clock_gettime */
/* Benchmark of fbc_step: median cost per step, by variant, along a trajectory
 * through the Type 2 singularity (measured = reference + a small error), and the blend law
 * with the assembly-mode estimator on.
 * Usage: bench_controller_step [repeats]   (prints a Markdown table) */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "fivebar_controller.h"

#define BATCH 100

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
    const int repeats = argc > 1 ? atoi(argv[1]) : 20;
    const fb_params par = fb_params_default();
    /* rest-to-rest vertical crossing at x = 0, 0.6 s, 1 kHz */
    const size_t n = 601;
    double *rows = malloc(n * FBC_TRAJ_COLS * sizeof(double));
    for (size_t k = 0; k < n; k++) {
        const double T = 0.6, t = k * 1e-3, s = t / T, dy = 0.05 - 0.12;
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
    const char *names[] = {"full", "simplified", "multimodel (hysteresis)", "multimodel (blend)",
                           "multimodel (blend) + mode estimator"};
    printf("| variant | median ns/step | p95 ns/step | steps |\n|---|---|---|---|\n");
    double worst = 0;
    for (int v = 0; v < 5; v++) {
        fbc_config c = fbc_config_default();
        c.variant = v < 2 ? (fbc_variant)v : FBC_VARIANT_MULTIMODEL;
        c.blend = v >= 3;
        c.mode_estimator = v == 4;
        fbc_controller *ctl = fbc_create(&c, tr, msg, sizeof msg);
        if (!ctl) { fprintf(stderr, "%s\n", msg); return 1; }
        const size_t nb = (n / BATCH) * repeats;
        double *per = malloc(nb * sizeof(double));
        fbc_output o;
        volatile double sink = 0; /* keeps the steps from being optimized away */
        size_t b = 0;
        for (int rep = 0; rep < repeats; rep++) {
            for (size_t k0 = 0; k0 + BATCH <= n; k0 += BATCH) {
                const double t0 = now();
                for (size_t k = k0; k < k0 + BATCH; k++) {
                    const double *r = rows + k * FBC_TRAJ_COLS;
                    const double q[2] = {r[7] + 1e-4, r[8] - 1e-4}, qd[2] = {r[9], r[10]};
                    fbc_step(ctl, r[0], q, qd, &o);
                    sink += o.tau[0];
                }
                per[b++] = (now() - t0) / BATCH * 1e9;
            }
            fbc_reset(ctl);
        }
        qsort(per, b, sizeof(double), cmp);
        const double med = per[b / 2], p95 = per[(size_t)(0.95 * (b - 1))];
        if (v < 4) worst = fmax(worst, med); /* the budget is the laws'; the estimator is extra */
        printf("| %s | %.0f | %.0f | %zu |\n", names[v], med, p95, b * BATCH);
        free(per);
        fbc_destroy(ctl);
    }
    printf("\nworst median of the laws: %.0f ns/step (budget 2000 ns; the mode estimator's row "
           "is reported, not budgeted)\n", worst);
    fbc_trajectory_free(tr);
    free(rows);
    return worst < 2000 ? 0 : 2;
}
