/* Minimal FMI 2.0 co-simulation driver in C: dlopens an FMU binary (FiveBar.so), runs a
 * free or torque-driven motion at a fixed communication step and reports wall time,
 * real-time factor, solver steps, max constraint residual and energy drift.
 *
 * usage: fmu_driver SO_PATH [stop=2] [h=1e-3] [rtol=1e-8] [tau1=0] [tau2=0] [vary=0] [pd=0]
 *                   [qd1=1] [qd2=-1] [method=0] [repeat=5] [csv=FILE]
 * vary=A adds A sin(20 t), -A cos(30 t) to the torques: a command that changes at every
 * communication step, as a controller's does (IDA, method=1, restarts at each change).
 * pd=KP adds a PD law on the plant's own output, KP (q_start + 0.3 (sin(6 t + i) - sin i) - q)
 * - 0.05 KP qd (closed loop, changes at every step). method = solver.method (1 IDA, 2 DOPRI5, 3 RK4;
 * 0, the default: leave the FMU's default, e.g. for an older FiveBar.so as a baseline).
 * Friction is switched off so that energy must be conserved when tau = 0. */
#include <dlfcn.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "fmi2Functions.h"
#include "fivebar_variables.h"

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status st, fmi2String cat,
                   fmi2String msg, ...)
{
    (void)env;
    fprintf(stderr, "[%s %d %s] %s\n", name, (int)st, cat, msg);
}

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

#define LOAD(f) f##TYPE *f = (f##TYPE *)dlsym(so, #f); if (!f) { fprintf(stderr, "missing " #f "\n"); return 1; }

static double arg(int argc, char **argv, const char *key, double def)
{
    size_t n = strlen(key);
    for (int i = 2; i < argc; i++)
        if (strncmp(argv[i], key, n) == 0 && argv[i][n] == '=') return atof(argv[i] + n + 1);
    return def;
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        fprintf(stderr, "usage: %s FiveBar.so [stop=2] [h=1e-3] [rtol=1e-8] [tau1=0] [tau2=0] "
                        "[vary=0] [pd=0] [qd1=1] [qd2=-1] [method=0] [repeat=5] [csv=FILE]\n", argv[0]);
        return 2;
    }
    void *so = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
    if (!so) { fprintf(stderr, "dlopen: %s\n", dlerror()); return 1; }
    LOAD(fmi2Instantiate) LOAD(fmi2FreeInstance) LOAD(fmi2SetupExperiment)
    LOAD(fmi2EnterInitializationMode) LOAD(fmi2ExitInitializationMode) LOAD(fmi2DoStep)
    LOAD(fmi2SetReal) LOAD(fmi2SetInteger) LOAD(fmi2GetReal) LOAD(fmi2GetInteger) LOAD(fmi2Terminate)
    const double stop = arg(argc, argv, "stop", 2.0), h = arg(argc, argv, "h", 1e-3);
    const double rtol = arg(argc, argv, "rtol", 1e-8);
    const double tau0[2] = {arg(argc, argv, "tau1", 0.0), arg(argc, argv, "tau2", 0.0)};
    const double vary = arg(argc, argv, "vary", 0.0);
    const double pd = arg(argc, argv, "pd", 0.0); /* PD gain kp, N.m/rad (kd = 0.05 kp) */
    const int repeat = (int)arg(argc, argv, "repeat", 5);
    const char *csv = NULL;
    for (int i = 2; i < argc; i++)
        if (strncmp(argv[i], "csv=", 4) == 0) csv = argv[i] + 4;
    fmi2CallbackFunctions cb = {logger, calloc, free, NULL, NULL};
    double best = INFINITY, max_res = 0.0, E0 = 0.0, Emax_dev = 0.0, kmin = 1, kmax = -1;
    int nsteps = 0, stats[3] = {0, 0, 0};
    const long n = lround(stop / h);
    for (int rep = 0; rep < repeat; rep++) {
        fmi2Component c = fmi2Instantiate("bench", fmi2CoSimulation, FB_INSTANTIATION_TOKEN, NULL,
                                          &cb, fmi2False, fmi2False);
        if (!c) return 1;
        fmi2ValueReference pv[] = {FB_VR_QD0_1, FB_VR_QD0_2, FB_VR_FRICTION_FV, FB_VR_FRICTION_FC,
                                   FB_VR_SOLVER_RTOL, FB_VR_SOLVER_ATOL};
        fmi2Real pval[] = {arg(argc, argv, "qd1", 1.0), arg(argc, argv, "qd2", -1.0), 0.0, 0.0, rtol,
                           rtol * 1e-2};
        fmi2ValueReference tv[] = {FB_VR_TAU_1, FB_VR_TAU_2};
        fmi2ValueReference ov[] = {FB_VR_CONSTRAINT_RESIDUAL, FB_VR_ENERGY_TOTAL, FB_VR_KAPPA,
                                   FB_VR_Q_1, FB_VR_Q_2, FB_VR_QD_1, FB_VR_QD_2};
        fmi2Real out[7];
        FILE *f = (csv && rep == 0) ? fopen(csv, "w") : NULL;
        if (f) fprintf(f, "t,q1,q2,kappa,residual,energy\n");
        fmi2ValueReference mv[] = {FB_VR_SOLVER_METHOD};
        fmi2Integer method[] = {(fmi2Integer)arg(argc, argv, "method", 0)};
        if (fmi2SetReal(c, pv, 6, pval) || (method[0] != 0 && fmi2SetInteger(c, mv, 1, method)) ||
            fmi2SetupExperiment(c, fmi2False, 0, 0, fmi2False, 0) ||
            fmi2EnterInitializationMode(c) || fmi2ExitInitializationMode(c))
            return 1;
        fmi2GetReal(c, ov, 7, out);
        E0 = out[1];
        const double q_start[2] = {out[3], out[4]};
        double t0 = now();
        for (long k = 0; k < n; k++) {
            /* a real master sets inputs and reads outputs at every communication point */
            double tau[2] = {tau0[0] + vary * sin(20.0 * k * h), tau0[1] - vary * cos(30.0 * k * h)};
            for (int i = 0; i < 2 && pd > 0; i++) /* PD on the plant's own output, as a controller */
                tau[i] += pd * (q_start[i] + 0.3 * sin(6.0 * k * h + i) - 0.3 * sin(i) - out[3 + i]) -
                          0.05 * pd * out[5 + i];
            if (fmi2SetReal(c, tv, 2, tau) != fmi2OK) return 1;
            if (fmi2DoStep(c, k * h, h, fmi2True) != fmi2OK) return 1;
            if (fmi2GetReal(c, ov, 7, out) != fmi2OK) return 1;
            if (out[0] > max_res) max_res = out[0];
            if (fabs(out[1] - E0) > Emax_dev) Emax_dev = fabs(out[1] - E0);
            if (out[2] < kmin) kmin = out[2];
            if (out[2] > kmax) kmax = out[2];
            if (f) fprintf(f, "%.6f,%.17g,%.17g,%.17g,%.3e,%.17g\n", (k + 1) * h, out[3], out[4], out[2], out[0], out[1]);
        }
        double wall = now() - t0;
        if (f) fclose(f);
        if (wall < best) best = wall;
        fmi2ValueReference sv[] = {FB_VR_SOLVER_NSTEPS, FB_VR_SOLVER_NRESIDUALEVALS, FB_VR_SOLVER_NJACOBIANEVALS};
        fmi2GetInteger(c, sv, 3, stats);
        nsteps = stats[0];
        fmi2Terminate(c);
        fmi2FreeInstance(c);
    }
    printf("method=%d vary=%g pd=%g stop=%g h=%g rtol=%g wall=%.6f s realtime_factor=%.1f solver_steps=%d us_per_comm_step=%.3f "
           "residual_evals=%d jacobian_evals=%d max_residual=%.3e energy_rel_drift=%.3e kappa=[%.3f, %.3f]\n",
           (int)arg(argc, argv, "method", 0), vary, pd, stop, h, rtol, best, stop / best, nsteps, 1e6 * best / n, stats[1], stats[2], max_res,
           E0 != 0 ? Emax_dev / fabs(E0) : Emax_dev, kmin, kmax);
    dlclose(so);
    return 0;
}
