/* Benchmark of the log writer (make bench-runtime): rows/s the writer thread sustains through
 * bench_log_push_wait, and the cost of formatting one row (std::to_chars vs "%.17g"). */
#define _GNU_SOURCE
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
#include <math.h>
#include "bench_log.h"
static double now(void) { struct timespec t; clock_gettime(CLOCK_MONOTONIC, &t); return t.tv_sec + 1e-9 * t.tv_nsec; }
int main(int argc, char **argv) {
    if (argc != 2) {
        fprintf(stderr, "usage: bench_log_writer OUT.csv\n");
        return 2;
    }
    const int N = 400000;
    bench_record r = {0};
    char msg[256];
    /* writer throughput: push as fast as possible, wait for the writer */
    bench_logger *lg = bench_log_open(argv[1], 1 << 16, msg, sizeof msg);
    if (!lg) {
        fprintf(stderr, "bench_log_writer: %s\n", msg);
        return 1;
    }
    double t0 = now();
    for (int i = 0; i < N; i++) {
        r.t = i * 1e-3; r.q[0] = sin(i * 1e-3) + 1.2345; r.q[1] = cos(i * 1e-3) - 0.3; r.qd[0] = 0.01 * i / 7.0;
        r.qd[1] = -r.qd[0]; r.q_ref[0] = r.q[0] + 1e-7; r.q_ref[1] = r.q[1] - 3e-8; r.qd_ref[0] = r.qd[0] * 1.0001;
        r.qd_ref[1] = r.qd[1] / 3; r.x = 0.01 * r.q[0]; r.y = 0.084 + 1e-3 * r.q[1]; r.x_ref = r.x + 1e-9; r.y_ref = r.y;
        r.kappa = 0.5 * sin(i * 3e-3); r.kappa_ref = r.kappa * 0.999; r.tau_demand[0] = 0.0123 * r.q[1]; r.tau_demand[1] = -0.02 * r.q[0];
        r.tau[0] = r.tau_demand[0]; r.tau[1] = r.tau_demand[1]; r.model_weight = 0.5 + 0.5 * sin(i * 1e-4);
        bench_log_push_wait(lg, &r, 10.0);
    }
    if (bench_log_close(lg, NULL) != 0) return 1;
    double t1 = now();
    printf("writer: %d rows in %.3f s = %.0f rows/s\n", N, t1 - t0, N / (t1 - t0));
    /* formatting alone: new vs %.17g */
    char line[1024]; volatile int sink = 0;
    t0 = now();
    for (int i = 0; i < N; i++) { r.t = i * 1e-3; sink += bench_log_format(&r, line, sizeof line); }
    t1 = now();
    for (int i = 0; i < N; i++) { r.t = i * 1e-3;
        sink += snprintf(line, sizeof line, "%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,"
                    "%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%d,%d\n",
                    r.t, r.q[0], r.q[1], r.qd[0], r.qd[1], r.q_ref[0], r.q_ref[1], r.qd_ref[0],
                    r.qd_ref[1], r.x, r.y, r.x_ref, r.y_ref, r.kappa, r.kappa_ref,
                    r.tau_demand[0], r.tau_demand[1], r.tau[0], r.tau[1], r.model_weight, r.saturated, r.fault_code); }
    double t2 = now();
    printf("format: to_chars %.0f rows/s, %%.17g %.0f rows/s\n", N / (t1 - t0), N / (t2 - t1));
    remove(argv[1]);
    return sink == 42;
}
