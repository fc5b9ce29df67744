/* Stress tests of the FMI 2.0 binary, loaded with dlopen as an importer would:
 *   fmu_stress SO cycles N   N instantiate / initialize / step / state / free cycles, with
 *                            error paths (wrong GUID, unreachable pose, NaN input) in each;
 *                            run under valgrind by ctest to prove there is no leak.
 *   fmu_stress SO threads    two instances stepping concurrently in two threads must give
 *                            bit-identical results to the same runs done one after the other.
 * Exit status 0 on success; a message on stderr otherwise. */
#include <dlfcn.h>
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"
#include "fivebar_variables.h"

static struct {
    fmi2InstantiateTYPE *instantiate;
    fmi2FreeInstanceTYPE *free_instance;
    fmi2SetupExperimentTYPE *setup;
    fmi2EnterInitializationModeTYPE *enter;
    fmi2ExitInitializationModeTYPE *exit_init;
    fmi2DoStepTYPE *do_step;
    fmi2SetRealTYPE *set_real;
    fmi2GetRealTYPE *get_real;
    fmi2GetFMUstateTYPE *get_state;
    fmi2SetFMUstateTYPE *set_state;
    fmi2FreeFMUstateTYPE *free_state;
    fmi2SerializedFMUstateSizeTYPE *ser_size;
    fmi2TerminateTYPE *terminate;
} F;

static int quiet_errors; /* expected error messages are not printed */

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status st, fmi2String cat,
                   fmi2String msg, ...)
{
    (void)env;
    if (!quiet_errors) fprintf(stderr, "[%s %d %s] %s\n", name, (int)st, cat, msg);
}

static const fmi2CallbackFunctions CB = {logger, calloc, free, NULL, NULL};

#define CHECK(cond, what)                                     \
    do {                                                      \
        if (!(cond)) {                                        \
            fprintf(stderr, "FAILED: %s (line %d)\n", what, __LINE__); \
            return 1;                                         \
        }                                                     \
    } while (0)

static int one_cycle(void)
{
    quiet_errors = 1;
    CHECK(F.instantiate("bad", fmi2CoSimulation, "{wrong}", NULL, &CB, 0, 0) == NULL, "wrong GUID rejected");
    fmi2Component c = F.instantiate("cycle", fmi2CoSimulation, FB_INSTANTIATION_TOKEN, NULL, &CB, 0, 0);
    CHECK(c != NULL, "instantiate");
    fmi2ValueReference vq0[] = {FB_VR_Q0_1, FB_VR_Q0_2}, vtau[] = {FB_VR_TAU_1, FB_VR_TAU_2};
    fmi2Real bad_q0[] = {3.14159, 0.0}, good_q0[] = {1.8472594687358428, 1.2943331848539505};
    fmi2Real nan_tau[] = {NAN, 0.0}, tau[] = {0.02, -0.02};
    CHECK(F.set_real(c, vq0, 2, bad_q0) == fmi2OK, "set q0");
    CHECK(F.setup(c, 0, 0, 0.0, 0, 0) == fmi2OK && F.enter(c) == fmi2OK, "enter init");
    CHECK(F.exit_init(c) == fmi2Error, "unreachable q0 is an error");
    CHECK(F.set_real(c, vq0, 2, good_q0) == fmi2OK && F.exit_init(c) == fmi2OK, "exit init");
    CHECK(F.set_real(c, vtau, 2, nan_tau) == fmi2Error, "NaN torque rejected");
    CHECK(F.set_real(c, vtau, 2, tau) == fmi2OK, "set tau");
    for (int k = 0; k < 3; k++) CHECK(F.do_step(c, k * 1e-3, 1e-3, 1) == fmi2OK, "doStep");
    fmi2FMUstate s = NULL;
    size_t n = 0;
    CHECK(F.get_state(c, &s) == fmi2OK && F.get_state(c, &s) == fmi2OK, "get state (twice, reusing)");
    CHECK(F.ser_size(c, s, &n) == fmi2OK && n > 0, "serialized size");
    CHECK(F.do_step(c, 3e-3, 1e-3, 1) == fmi2OK && F.set_state(c, s) == fmi2OK, "set state");
    CHECK(F.do_step(c, 3e-3, 1e-3, 1) == fmi2OK, "doStep after restore");
    CHECK(F.free_state(c, &s) == fmi2OK && s == NULL, "free state");
    CHECK(F.terminate(c) == fmi2OK, "terminate");
    F.free_instance(c);
    /* freeing without terminate, right after instantiate, is legal too */
    c = F.instantiate("cycle2", fmi2CoSimulation, FB_INSTANTIATION_TOKEN, NULL, &CB, 0, 0);
    CHECK(c != NULL, "instantiate 2");
    F.free_instance(c);
    quiet_errors = 0;
    return 0;
}

typedef struct {
    double qd0[2];
    double result[4];
    int status;
} run_args;

/* 0.5 s free crossing; returns q1, q2, kappa, energy at the end */
static void *run_crossing(void *arg)
{
    run_args *a = arg;
    a->status = 1;
    fmi2Component c = F.instantiate("thread", fmi2CoSimulation, FB_INSTANTIATION_TOKEN, NULL, &CB, 0, 0);
    if (!c) return NULL;
    fmi2ValueReference vp[] = {FB_VR_QD0_1, FB_VR_QD0_2, FB_VR_FRICTION_FV, FB_VR_FRICTION_FC};
    fmi2Real pv[] = {a->qd0[0], a->qd0[1], 0.0, 0.0};
    fmi2ValueReference vo[] = {FB_VR_QTRUE_1, FB_VR_QTRUE_2, FB_VR_KAPPA, FB_VR_ENERGY_TOTAL};
    fmi2ValueReference vtau[] = {FB_VR_TAU_1, FB_VR_TAU_2};
    if (F.set_real(c, vp, 4, pv) || F.setup(c, 0, 0, 0.0, 0, 0) || F.enter(c) || F.exit_init(c)) goto out;
    for (int k = 0; k < 500; k++) {
        fmi2Real tau[] = {0.01 * sin(0.02 * k), -0.01 * cos(0.03 * k)};
        if (F.set_real(c, vtau, 2, tau) || F.do_step(c, k * 1e-3, 1e-3, 1)) goto out;
    }
    if (F.get_real(c, vo, 4, a->result) == fmi2OK) a->status = 0;
out:
    F.free_instance(c);
    return NULL;
}

int main(int argc, char **argv)
{
    if (argc < 3) {
        fprintf(stderr, "usage: %s FiveBar.so cycles N | threads\n", argv[0]);
        return 2;
    }
    void *so = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
    if (!so) {
        fprintf(stderr, "dlopen: %s\n", dlerror());
        return 1;
    }
#define LOAD(field, name) if (!(*(void **)&F.field = dlsym(so, name))) { fprintf(stderr, "missing %s\n", name); return 1; }
    LOAD(instantiate, "fmi2Instantiate") LOAD(free_instance, "fmi2FreeInstance")
    LOAD(setup, "fmi2SetupExperiment") LOAD(enter, "fmi2EnterInitializationMode")
    LOAD(exit_init, "fmi2ExitInitializationMode") LOAD(do_step, "fmi2DoStep")
    LOAD(set_real, "fmi2SetReal") LOAD(get_real, "fmi2GetReal") LOAD(get_state, "fmi2GetFMUstate")
    LOAD(set_state, "fmi2SetFMUstate") LOAD(free_state, "fmi2FreeFMUstate")
    LOAD(ser_size, "fmi2SerializedFMUstateSize") LOAD(terminate, "fmi2Terminate")
    int rc = 0;
    if (strcmp(argv[2], "cycles") == 0) {
        int n = argc > 3 ? atoi(argv[3]) : 1000;
        for (int i = 0; i < n && rc == 0; i++) rc = one_cycle();
        if (rc == 0) printf("%d instantiate/free cycles passed\n", n);
    } else if (strcmp(argv[2], "threads") == 0) {
        run_args seq[2] = {{{1.0, -1.0}, {0}, 1}, {{0.5, -1.2}, {0}, 1}};
        run_args par[2];
        memcpy(par, seq, sizeof par);
        run_crossing(&seq[0]);
        run_crossing(&seq[1]);
        pthread_t th[2];
        for (int i = 0; i < 2; i++) pthread_create(&th[i], NULL, run_crossing, &par[i]);
        for (int i = 0; i < 2; i++) pthread_join(th[i], NULL);
        for (int i = 0; i < 2; i++) {
            if (seq[i].status || par[i].status) {
                fprintf(stderr, "FAILED: run %d did not complete\n", i);
                rc = 1;
            } else if (memcmp(seq[i].result, par[i].result, sizeof seq[i].result) != 0) {
                fprintf(stderr, "FAILED: run %d differs between sequential and threaded execution\n", i);
                rc = 1;
            }
        }
        if (memcmp(seq[0].result, seq[1].result, sizeof seq[0].result) == 0) {
            fprintf(stderr, "FAILED: the two scenarios must differ (else the test proves nothing)\n");
            rc = 1;
        }
        if (rc == 0) printf("two instances in two threads: bit-identical to sequential runs\n");
    } else {
        fprintf(stderr, "unknown mode %s\n", argv[2]);
        rc = 2;
    }
    dlclose(so);
    return rc;
}
