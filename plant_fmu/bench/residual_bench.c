/* Cost of one DAE residual evaluation (fb_plant_residual) and one consistent-derivative
 * (closed-form accelerations) and one iteration matrix, in ns, on the reference parameters at the default pose.
 * usage: residual_bench [N=2000000] */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "fivebar_model.h"

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

int main(int argc, char **argv)
{
    long n = argc > 1 ? atol(argv[1]) : 2000000;
    fb_params par = fb_params_default();
    double q0[2] = {1.8472594687358428, 1.2943331848539505}, qd0[2] = {1.0, -1.0};
    const fb_loads ta = {{0.01, -0.02}, {0.0, 0.0}};
    double y[12], yp[12], r[12];
    char msg[256];
    if (fb_plant_consistent_state(&par, q0, qd0, 1, &ta, y, yp, msg, sizeof msg) != 0) {
        fprintf(stderr, "%s\n", msg);
        return 1;
    }
    volatile double sink = 0.0;
    double t_res = 1e9, t_kkt = 1e9, t_jac = 1e9, J[12][12];
    for (int rep = 0; rep < 5; rep++) { /* best of 5 batches: the machine is shared */
        double t0 = now();
        for (long i = 0; i < n / 5; i++) {
            y[0] += 1e-12; /* defeat hoisting */
            fb_plant_residual(&par, &ta, y, yp, r);
            sink += r[5];
        }
        t_res = fmin(t_res, (now() - t0) / (n / 5));
        t0 = now();
        for (long i = 0; i < n / 20; i++) {
            y[4] += 1e-12;
            fb_plant_consistent_derivatives(&par, &ta, y, yp);
            sink += yp[5];
        }
        t_kkt = fmin(t_kkt, (now() - t0) / (n / 20));
        t0 = now();
        for (long i = 0; i < n / 20; i++) {
            y[4] += 1e-12;
            fb_plant_jacobian(&par, &ta, y, yp, 1e3, J);
            sink += J[5][5];
        }
        t_jac = fmin(t_jac, (now() - t0) / (n / 20));
    }
    printf("residual_ns=%.1f kkt_ns=%.1f jacobian_ns=%.1f (n=%ld)\n", 1e9 * t_res, 1e9 * t_kkt,
           1e9 * t_jac, n);
    return sink == 12345.0;
}
