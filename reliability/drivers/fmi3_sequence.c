/* FMI 3.0 call-sequence driver for the plant (FiveBar-fmi3): the FMI 3 counterpart of
 * fmi2_sequence.c: a full simulation interleaved with illegal calls, each status checked and
 * every error logged; Reset, a second simulation, Terminate, FreeInstance.
 *   fmi3_sequence SO [steps]
 * Exit status 0 when every check passed; "FAILED: ..." on stderr otherwise. */
#include <dlfcn.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi3FunctionTypes.h" /* the types only: the pointers below carry the function names */
#include "fivebar_variables.h"
#include "sequence_checks.h"

#define LOAD(f) static f##TYPE *f
LOAD(fmi3InstantiateCoSimulation); LOAD(fmi3InstantiateModelExchange); LOAD(fmi3FreeInstance);
LOAD(fmi3EnterInitializationMode); LOAD(fmi3ExitInitializationMode); LOAD(fmi3DoStep);
LOAD(fmi3SetFloat64); LOAD(fmi3GetFloat64); LOAD(fmi3SetInt32); LOAD(fmi3Terminate);
LOAD(fmi3Reset); LOAD(fmi3SetDebugLogging); LOAD(fmi3GetFMUState); LOAD(fmi3SetFMUState);
LOAD(fmi3FreeFMUState); LOAD(fmi3SerializedFMUStateSize); LOAD(fmi3SerializeFMUState);
LOAD(fmi3DeserializeFMUState); LOAD(fmi3GetInt32);
#undef LOAD

static int n_error_logs;

static void logger(fmi3InstanceEnvironment env, fmi3Status st, fmi3String cat, fmi3String msg)
{
    (void)env; (void)cat; (void)msg;
    if (st >= fmi3Error) n_error_logs++;
}

static fmi3Instance instantiate(const char *name, const char *token)
{
    return fmi3InstantiateCoSimulation(name, token, NULL, fmi3False, fmi3False, fmi3False, fmi3False,
                                       NULL, 0, NULL, logger, NULL);
}

static int init(fmi3Instance c)
{
    fmi3ValueReference vqd0[] = {FB_VR_QD0_1, FB_VR_QD0_2}, vfr[] = {FB_VR_FRICTION_FV, FB_VR_FRICTION_FC};
    const double qd0[] = {1.0, -1.0}, fr[] = {0.0, 0.0};
    EXPECT(fmi3SetFloat64(c, vqd0, 2, qd0, 2), fmi3OK, "set qd0");
    EXPECT(fmi3SetFloat64(c, vfr, 2, fr, 2), fmi3OK, "set friction");
    EXPECT(fmi3EnterInitializationMode(c, fmi3False, 0, 0.0, fmi3False, 0), fmi3OK, "EnterInitializationMode");
    EXPECT(fmi3ExitInitializationMode(c), fmi3OK, "ExitInitializationMode");
    return 0;
}

static int simulate(fmi3Instance c, int steps)
{
    const double h = 1e-3;
    fmi3ValueReference vtau[] = {FB_VR_TAU_1, FB_VR_TAU_2};
    fmi3ValueReference vout[] = {FB_VR_Q_1, FB_VR_Q_2, FB_VR_QD_1, FB_VR_QD_2, FB_VR_KAPPA,
                                 FB_VR_CONSTRAINT_RESIDUAL, FB_VR_ENERGY_KINETIC};
    double out[7];
    fmi3Boolean ev, term, early;
    double last;
    for (int k = 0; k < steps; k++) {
        double t = k * h, tau[2] = {0.01 * sin(20 * t), -0.01 * cos(30 * t)};
        EXPECT(fmi3SetFloat64(c, vtau, 2, tau, 2), fmi3OK, "set tau");
        EXPECT(fmi3DoStep(c, t, h, fmi3True, &ev, &term, &early, &last), fmi3OK, "DoStep");
        CHECK(fabs(last - (t + h)) < 1e-9, "lastSuccessfulTime");
        EXPECT(fmi3GetFloat64(c, vout, 7, out, 7), fmi3OK, "GetFloat64 outputs");
        for (int i = 0; i < 7; i++) CHECK(isfinite(out[i]), "finite outputs after OK");
        CHECK(out[5] < 1e-6, "constraint residual < 1e-6 m");
    }
    return 0;
}

static int run(int steps)
{
    const char *tok = FB_INSTANTIATION_TOKEN;
    CHECK(instantiate("x", "{wrong}") == NULL, "wrong token refused");
    CHECK(instantiate(NULL, tok) == NULL, "NULL name refused");
    CHECK(fmi3InstantiateModelExchange("x", tok, NULL, 0, 0, NULL, logger) == NULL, "Model Exchange refused");
    fmi3Instance ev_used = fmi3InstantiateCoSimulation("x", tok, NULL, 0, 0, fmi3True, 0, NULL, 0, NULL,
                                                       logger, NULL);
    CHECK(ev_used != NULL, "eventModeUsed tolerated (ignored, logged)");
    fmi3FreeInstance(ev_used);
    fmi3ValueReference vreq = FB_VR_Q_1;
    CHECK(fmi3InstantiateCoSimulation("x", tok, NULL, 0, 0, 0, 0, &vreq, 1, NULL, logger, NULL) == NULL,
          "required intermediate variables refused");
    fmi3Instance c = instantiate("plant", tok);
    CHECK(c != NULL, "instantiate");
    fmi3ValueReference vtau = FB_VR_TAU_1, vq = FB_VR_Q_1, unknown = 99999u, vl1 = FB_VR_GEOMETRY_L1;
    double v = 0.0, nan_ = NAN, inf_ = -INFINITY, neg = -0.09, l1 = 0.0;
    fmi3Boolean ev, term, early;
    double last;
    EXPECT(fmi3DoStep(c, 0, 1e-3, fmi3True, &ev, &term, &early, &last), fmi3Error, "DoStep before init");
    EXPECT(fmi3GetFloat64(c, &unknown, 1, &v, 1), fmi3Error, "unknown value reference");
    EXPECT(fmi3GetFloat64(c, &vq, 1, &v, 2), fmi3Error, "nValues != nvr");
    EXPECT(fmi3SetFloat64(c, &vq, 1, &v, 1), fmi3Error, "set an output");
    EXPECT(fmi3SetFloat64(c, &vtau, 1, &nan_, 1), fmi3Error, "set NaN");
    EXPECT(fmi3SetFloat64(c, &vtau, 1, &inf_, 1), fmi3Error, "set -inf");
    fmi3Int32 iv;
    EXPECT(fmi3GetInt32(c, &vtau, 1, &iv, 1), fmi3Error, "GetInt32 of a Float64");
    const char *bad[] = {"bogus"};
    EXPECT(fmi3SetDebugLogging(c, fmi3True, 1, bad), fmi3Error, "unknown log category");
    EXPECT(fmi3GetFloat64(c, &vl1, 1, &l1, 1), fmi3OK, "get l1");
    fmi3Status st = fmi3SetFloat64(c, &vl1, 1, &neg, 1);
    EXPECT(fmi3EnterInitializationMode(c, fmi3True, -1.0, 0.0, fmi3False, 0), fmi3Error, "negative tolerance");
    EXPECT(fmi3EnterInitializationMode(c, fmi3False, 0, 1.0, fmi3True, 0.5), fmi3Error, "stopTime < startTime");
    EXPECT(fmi3EnterInitializationMode(c, fmi3False, 0, 0.0, fmi3False, 0), fmi3OK, "EnterInitializationMode");
    if (st == fmi3OK) EXPECT(fmi3ExitInitializationMode(c), fmi3Error, "negative l1 refused at exit");
    EXPECT(fmi3SetFloat64(c, &vl1, 1, &l1, 1), fmi3OK, "l1 back");
    EXPECT(fmi3Reset(c), fmi3OK, "Reset in initialization mode");
    if (init(c)) return 1;
    EXPECT(fmi3SetFloat64(c, &vl1, 1, &l1, 1), fmi3Error, "fixed parameter after initialization");
    EXPECT(fmi3DoStep(c, 0, -1e-3, fmi3True, &ev, &term, &early, &last), fmi3Error, "negative step");
    EXPECT(fmi3DoStep(c, 5.0, 1e-3, fmi3True, &ev, &term, &early, &last), fmi3Error, "time mismatch");
    EXPECT(fmi3DoStep(c, 0, INFINITY, fmi3True, &ev, &term, &early, &last), fmi3Error, "infinite step");
    /* state round trip through serialization, and garbage */
    fmi3FMUState s = NULL, s2 = NULL;
    size_t n = 0;
    EXPECT(fmi3GetFMUState(c, &s), fmi3OK, "GetFMUState");
    EXPECT(fmi3SerializedFMUStateSize(c, s, &n), fmi3OK, "SerializedFMUStateSize");
    unsigned char *bytes = malloc(n);
    CHECK(bytes != NULL, "malloc");
    EXPECT(fmi3SerializeFMUState(c, s, bytes, n), fmi3OK, "SerializeFMUState");
    bytes[n / 2] ^= 0xff;
    bytes[0] ^= 0xff;
    EXPECT(fmi3DeserializeFMUState(c, bytes, n, &s2), fmi3Error, "deserialize corrupted");
    EXPECT(fmi3DeserializeFMUState(c, bytes, 7, &s2), fmi3Error, "deserialize 7 bytes");
    free(bytes);
    if (simulate(c, steps)) return 1;
    EXPECT(fmi3SetFMUState(c, s), fmi3OK, "SetFMUState back to t = 0");
    EXPECT(fmi3FreeFMUState(c, &s), fmi3OK, "FreeFMUState");
    if (simulate(c, steps / 4 + 1)) return 1;
    EXPECT(fmi3Reset(c), fmi3OK, "Reset in step mode");
    if (init(c) || simulate(c, steps / 4 + 1)) return 1;
    EXPECT(fmi3Terminate(c), fmi3OK, "Terminate");
    EXPECT(fmi3Terminate(c), fmi3Error, "Terminate twice");
    fmi3FreeInstance(c);
    fmi3FreeInstance(NULL);
    c = instantiate("plant2", tok);
    CHECK(c != NULL, "instantiate 2");
    fmi3FreeInstance(c); /* free without terminate */
    return 0;
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        fprintf(stderr, "usage: %s FiveBar.so [steps]\n", argv[0]);
        return 2;
    }
    void *so = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
    if (!so) {
        fprintf(stderr, "FAILED: dlopen: %s\n", dlerror());
        return 1;
    }
#define SYM(f)                                                   \
    if (!(f = (f##TYPE *)dlsym(so, #f))) {                       \
        fprintf(stderr, "FAILED: %s lacks " #f "\n", argv[1]);   \
        return 1;                                                \
    }
    SYM(fmi3InstantiateCoSimulation) SYM(fmi3InstantiateModelExchange) SYM(fmi3FreeInstance)
    SYM(fmi3EnterInitializationMode) SYM(fmi3ExitInitializationMode) SYM(fmi3DoStep)
    SYM(fmi3SetFloat64) SYM(fmi3GetFloat64) SYM(fmi3SetInt32) SYM(fmi3Terminate) SYM(fmi3Reset)
    SYM(fmi3SetDebugLogging) SYM(fmi3GetFMUState) SYM(fmi3SetFMUState) SYM(fmi3FreeFMUState)
    SYM(fmi3SerializedFMUStateSize) SYM(fmi3SerializeFMUState) SYM(fmi3DeserializeFMUState)
    SYM(fmi3GetInt32)
#undef SYM
    int steps = argc > 2 ? atoi(argv[2]) : 1000;
    int rc = run(steps > 0 ? steps : 1000);
    dlclose(so);
    if (rc == 0) fprintf(stderr, "fmi3_sequence: all checks passed\n");
    return rc;
}
