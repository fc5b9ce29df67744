#include "test_util.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

int tu_failures = 0, tu_checks = 0;

double tu_urand(double lo, double hi) { return lo + (hi - lo) * (rand() / (double)RAND_MAX); }

void tu_expect_bad_config(const fbc_config *c, const char *needle)
{
    char msg[FBC_MSG_LEN];
    CHECK(fbc_config_check(c, msg, sizeof msg) == -1, "config with %s accepted", needle);
    CHECK(strstr(msg, needle) != NULL, "message '%s' lacks '%s'", msg, needle);
}

int tu_report(const char *name)
{
    printf("%s: %d checks, %d failures\n", name, tu_checks, tu_failures);
    return tu_failures ? 1 : 0;
}

void tu_random_pose(const fb_params *par, double kmin, double smin, double C[2])
{
    for (;;) {
        C[0] = tu_urand(-0.15, 0.15);
        C[1] = tu_urand(-0.05, 0.18);
        double q[2], phi[2];
        if (fb_igm(par, C, par->working_mode, q, phi) != FB_OK) continue;
        const double p[4] = {q[0], q[1], phi[0], phi[1]};
        if (fabs(fb_kappa(phi)) > kmin && fbc_type1_clearance(p) > smin &&
            fbc_b1b2_distance(par, q) > 0.01)
            return;
    }
}

static double kappa_at(const fb_params *par, double x, double y)
{
    const double C[2] = {x, y};
    double q[2], phi[2];
    if (fb_igm(par, C, par->working_mode, q, phi) != FB_OK) return NAN;
    return fb_kappa(phi);
}

int tu_singular_point(const fb_params *par, double x0, double lo, double hi, double C[2])
{
    double klo = kappa_at(par, x0, lo), khi = kappa_at(par, x0, hi);
    if (!(klo * khi < 0.0)) return -1;
    for (int it = 0; it < 200; it++) {
        double mid = 0.5 * (lo + hi), km = kappa_at(par, x0, mid);
        if (km * klo > 0.0) { lo = mid; klo = km; } else { hi = mid; }
    }
    C[0] = x0;
    C[1] = 0.5 * (lo + hi);
    return 0;
}

size_t tu_make_rows(const fb_params *par, const double Ca[2], const double Cb[2], double T,
                    double dt, double *rows, size_t max_rows)
{
    size_t n = (size_t)llround(T / dt) + 1;
    if (n > max_rows) n = max_rows;
    for (size_t k = 0; k < n; k++) {
        const double t = (double)k * dt, s = t / T;
        const double u = s * s * s * (10 - 15 * s + 6 * s * s);
        const double ud = (30 * s * s - 60 * s * s * s + 30 * s * s * s * s) / T;
        const double udd = (60 * s - 180 * s * s + 120 * s * s * s) / (T * T);
        double C[2], Cd[2], Cdd[2], p[4], pd[4], pdd[4];
        for (int i = 0; i < 2; i++) {
            C[i] = Ca[i] + u * (Cb[i] - Ca[i]);
            Cd[i] = ud * (Cb[i] - Ca[i]);
            Cdd[i] = udd * (Cb[i] - Ca[i]);
        }
        if (fbc_state_from_cartesian(par, C, Cd, Cdd, par->working_mode, p, pd, pdd) != FB_OK)
            return 0;
        double *r = rows + k * FBC_TRAJ_COLS;
        const double v[FBC_TRAJ_COLS] = {t, C[0], C[1], Cd[0], Cd[1], Cdd[0], Cdd[1], p[0], p[1],
                                         pd[0], pd[1], pdd[0], pdd[1], sin(p[3] - p[2])};
        for (int c = 0; c < FBC_TRAJ_COLS; c++) r[c] = v[c];
    }
    return n;
}
