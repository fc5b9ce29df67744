/* FMI 2.0 call-sequence driver: dlopens an FMU binary as an importer would and runs a full
 * simulation interleaved with illegal calls (wrong state, unknown value references, NaN/inf,
 * bad steps, bad parameters, garbage FMU states), checking each status and that every error
 * was logged; ends with Reset, a second simulation, Terminate and FreeInstance.
 * Run by ctest under ASan+UBSan (build/asan) and under valgrind (leaks, invalid accesses).
 *
 *   fmi2_sequence plant SO [steps]
 *   fmi2_sequence controller SO RESOURCE_DIR [steps]
 * Exit status 0 when every check passed; "FAILED: ..." on stderr otherwise. */
#include <dlfcn.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2FunctionTypes.h" /* the types only: the pointers below carry the function names */
#include "fivebar_variables.h"
#include "controller_variables.h"
#include "sequence_checks.h"

#define LOAD(f) static f##TYPE *f
LOAD(fmi2Instantiate); LOAD(fmi2FreeInstance); LOAD(fmi2SetupExperiment);
LOAD(fmi2EnterInitializationMode); LOAD(fmi2ExitInitializationMode); LOAD(fmi2DoStep);
LOAD(fmi2SetReal); LOAD(fmi2GetReal); LOAD(fmi2SetInteger); LOAD(fmi2GetInteger);
LOAD(fmi2GetBoolean); LOAD(fmi2SetBoolean); LOAD(fmi2Terminate); LOAD(fmi2Reset);
LOAD(fmi2SetDebugLogging); LOAD(fmi2GetFMUstate); LOAD(fmi2SetFMUstate); LOAD(fmi2FreeFMUstate);
LOAD(fmi2SerializedFMUstateSize); LOAD(fmi2SerializeFMUstate); LOAD(fmi2DeSerializeFMUstate);
LOAD(fmi2GetString); LOAD(fmi2SetTime);
#undef LOAD

static int n_error_logs; /* log messages with status >= fmi2Error */

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status st, fmi2String cat,
                   fmi2String fmt, ...)
{
    (void)env; (void)name; (void)cat; (void)fmt;
    if (st >= fmi2Error) n_error_logs++;
}

static const fmi2CallbackFunctions CB = {logger, calloc, free, NULL, NULL};

static const double NaN = NAN, Inf = INFINITY;

/* calls that are illegal whatever the model: common to the plant and the controller */
static int common_abuse(fmi2Component c, fmi2ValueReference an_output, fmi2ValueReference a_real_input)
{
    fmi2ValueReference unknown = 99999u;
    double v = 0.0;
    fmi2Integer iv = 0;
    EXPECT(fmi2GetReal(c, &unknown, 1, &v), fmi2Error, "GetReal of an unknown value reference");
    EXPECT(fmi2SetReal(c, &unknown, 1, &v), fmi2Error, "SetReal of an unknown value reference");
    EXPECT(fmi2GetInteger(c, &a_real_input, 1, &iv), fmi2Error, "GetInteger of a Real");
    EXPECT(fmi2SetReal(c, &an_output, 1, &v), fmi2Error, "SetReal of an output");
    EXPECT(fmi2SetReal(c, &a_real_input, 1, &NaN), fmi2Error, "SetReal NaN");
    EXPECT(fmi2SetReal(c, &a_real_input, 1, &Inf), fmi2Error, "SetReal inf");
    EXPECT(fmi2GetReal(c, NULL, 1, &v), fmi2Error, "GetReal with a NULL vr array");
    EXPECT(fmi2GetString(c, &a_real_input, 1, NULL), fmi2Error, "GetString (no String variables)");
    EXPECT(fmi2SetTime(c, 1.0), fmi2Error, "SetTime (Model Exchange only)");
    const char *bad_cat[] = {"noSuchCategory"};
    EXPECT(fmi2SetDebugLogging(c, fmi2True, 1, bad_cat), fmi2Error, "unknown log category");
    const char *good_cat[] = {"logEvents"};
    EXPECT(fmi2SetDebugLogging(c, fmi2True, 1, good_cat), fmi2OK, "known log category");
    /* garbage FMU states */
    fmi2FMUstate s = NULL;
    char junk[64];
    memset(junk, 0x5a, sizeof junk);
    EXPECT(fmi2DeSerializeFMUstate(c, (const fmi2Byte *)junk, sizeof junk, &s), fmi2Error,
           "DeSerializeFMUstate of garbage");
    EXPECT(fmi2DeSerializeFMUstate(c, (const fmi2Byte *)junk, 3, &s), fmi2Error,
           "DeSerializeFMUstate of 3 bytes");
    CHECK(s == NULL, "no state made from garbage");
    EXPECT(fmi2SetFMUstate(c, (fmi2FMUstate)junk), fmi2Error, "SetFMUstate of garbage");
    return 0;
}

/* a step-mode instance: bad steps, state round trip */
static int step_abuse(fmi2Component c, double t, double h)
{
    EXPECT(fmi2DoStep(c, t, -h, fmi2True), fmi2Error, "negative step");
    EXPECT(fmi2DoStep(c, t, 0.0, fmi2True), fmi2Error, "zero step");
    EXPECT(fmi2DoStep(c, t, NaN, fmi2True), fmi2Error, "NaN step");
    EXPECT(fmi2DoStep(c, t + 1.0, h, fmi2True), fmi2Error, "currentCommunicationPoint mismatch");
    EXPECT(fmi2DoStep(c, NaN, h, fmi2True), fmi2Error, "NaN currentCommunicationPoint");
    EXPECT(fmi2SetupExperiment(c, 0, 0, 0, 0, 0), fmi2Error, "SetupExperiment in step mode");
    EXPECT(fmi2EnterInitializationMode(c), fmi2Error, "EnterInitializationMode in step mode");
    fmi2FMUstate s = NULL, s2 = NULL;
    size_t n = 0;
    EXPECT(fmi2GetFMUstate(c, &s), fmi2OK, "GetFMUstate");
    EXPECT(fmi2SerializedFMUstateSize(c, s, &n), fmi2OK, "SerializedFMUstateSize");
    char *bytes = malloc(n);
    CHECK(bytes != NULL, "malloc");
    EXPECT(fmi2SerializeFMUstate(c, s, (fmi2Byte *)bytes, n - 1), fmi2Error, "Serialize into a short buffer");
    EXPECT(fmi2SerializeFMUstate(c, s, (fmi2Byte *)bytes, n), fmi2OK, "SerializeFMUstate");
    EXPECT(fmi2DeSerializeFMUstate(c, (const fmi2Byte *)bytes, n - 1, &s2), fmi2Error, "DeSerialize truncated");
    bytes[0] ^= 0x01; /* corrupt the magic */
    EXPECT(fmi2DeSerializeFMUstate(c, (const fmi2Byte *)bytes, n, &s2), fmi2Error, "DeSerialize corrupted");
    bytes[0] ^= 0x01;
    EXPECT(fmi2DeSerializeFMUstate(c, (const fmi2Byte *)bytes, n, &s2), fmi2OK, "DeSerializeFMUstate");
    EXPECT(fmi2SetFMUstate(c, s2), fmi2OK, "SetFMUstate (deserialized)");
    EXPECT(fmi2FreeFMUstate(c, &s2), fmi2OK, "FreeFMUstate");
    EXPECT(fmi2SetFMUstate(c, s), fmi2OK, "SetFMUstate");
    EXPECT(fmi2FreeFMUstate(c, &s), fmi2OK, "FreeFMUstate");
    free(bytes);
    return 0;
}

static int instantiate_abuse(const char *guid, const char *uri)
{
    CHECK(fmi2Instantiate("x", fmi2ModelExchange, guid, uri, &CB, 0, 0) == NULL, "Model Exchange refused");
    CHECK(fmi2Instantiate("x", fmi2CoSimulation, "{not-the-guid}", uri, &CB, 0, 0) == NULL, "wrong GUID refused");
    CHECK(fmi2Instantiate("x", fmi2CoSimulation, NULL, uri, &CB, 0, 0) == NULL, "NULL GUID refused");
    CHECK(fmi2Instantiate(NULL, fmi2CoSimulation, guid, uri, &CB, 0, 0) == NULL, "NULL name refused");
    CHECK(fmi2Instantiate("", fmi2CoSimulation, guid, uri, &CB, 0, 0) == NULL, "empty name refused");
    /* no callbacks at all: must not crash (nowhere to log) */
    fmi2Component c = fmi2Instantiate("nocb", fmi2CoSimulation, guid, uri, NULL, 0, 0);
    if (c) {
        fmi2ValueReference unknown = 99999u;
        double v;
        CHECK(fmi2GetReal(c, &unknown, 1, &v) == fmi2Error, "GetReal unknown without a logger");
        fmi2FreeInstance(c);
    }
    /* NULL instance everywhere */
    double v = 0;
    fmi2ValueReference vr = 1;
    CHECK(fmi2DoStep(NULL, 0, 1e-3, 1) == fmi2Error, "DoStep(NULL)");
    CHECK(fmi2GetReal(NULL, &vr, 1, &v) == fmi2Error, "GetReal(NULL)");
    CHECK(fmi2Reset(NULL) == fmi2Error, "Reset(NULL)");
    fmi2FreeInstance(NULL);
    return 0;
}

/* ---- plant --------------------------------------------------------------------------- */

static int plant_init(fmi2Component c)
{
    fmi2ValueReference vqd0[] = {FB_VR_QD0_1, FB_VR_QD0_2}, vfr[] = {FB_VR_FRICTION_FV, FB_VR_FRICTION_FC};
    const double qd0[] = {1.0, -1.0}, fr[] = {0.0, 0.0};
    EXPECT(fmi2SetReal(c, vqd0, 2, qd0), fmi2OK, "set qd0");
    EXPECT(fmi2SetReal(c, vfr, 2, fr), fmi2OK, "set friction");
    EXPECT(fmi2SetupExperiment(c, fmi2False, 0, 0.0, fmi2False, 0), fmi2OK, "SetupExperiment");
    EXPECT(fmi2EnterInitializationMode(c), fmi2OK, "EnterInitializationMode");
    EXPECT(fmi2ExitInitializationMode(c), fmi2OK, "ExitInitializationMode");
    return 0;
}

/* free motion (no friction) with a small varying torque: outputs finite, constraint held */
static int plant_simulate(fmi2Component c, int steps, double *kmin, double *kmax)
{
    const double h = 1e-3;
    fmi2ValueReference vtau[] = {FB_VR_TAU_1, FB_VR_TAU_2};
    fmi2ValueReference vout[] = {FB_VR_Q_1, FB_VR_Q_2, FB_VR_QD_1, FB_VR_QD_2, FB_VR_KAPPA,
                                 FB_VR_CONSTRAINT_RESIDUAL, FB_VR_ENERGY_KINETIC, FB_VR_EE_X, FB_VR_EE_Y};
    double out[9];
    *kmin = 1.0;
    *kmax = -1.0;
    for (int k = 0; k < steps; k++) {
        double t = k * h, tau[2] = {0.01 * sin(20 * t), -0.01 * cos(30 * t)};
        EXPECT(fmi2SetReal(c, vtau, 2, tau), fmi2OK, "set tau");
        EXPECT(fmi2DoStep(c, t, h, fmi2True), fmi2OK, "DoStep");
        EXPECT(fmi2GetReal(c, vout, 9, out), fmi2OK, "GetReal outputs");
        for (int i = 0; i < 9; i++) CHECK(isfinite(out[i]), "finite outputs after OK");
        if (out[5] > 1e-6) {
            fprintf(stderr, "FAILED: constraint residual %g m at t = %g s\n", out[5], t + h);
            return 1;
        }
        if (out[4] < *kmin) *kmin = out[4];
        if (out[4] > *kmax) *kmax = out[4];
    }
    return 0;
}

static int run_plant(int steps)
{
    const char *guid = FB_INSTANTIATION_TOKEN;
    if (instantiate_abuse(guid, NULL)) return 1;
    fmi2Component c = fmi2Instantiate("plant", fmi2CoSimulation, guid, NULL, &CB, fmi2False, fmi2False);
    CHECK(c != NULL, "instantiate");
    fmi2ValueReference vtau = FB_VR_TAU_1, vq = FB_VR_Q_1, vl1 = FB_VR_GEOMETRY_L1, vam = FB_VR_ASSEMBLYMODE0;
    double t = 0.0;
    EXPECT(fmi2DoStep(c, 0.0, 1e-3, fmi2True), fmi2Error, "DoStep before initialization");
    EXPECT(fmi2Terminate(c), fmi2Error, "Terminate before initialization");
    EXPECT(fmi2ExitInitializationMode(c), fmi2Error, "ExitInitializationMode before Enter");
    if (common_abuse(c, vq, vtau)) return 1;
    /* out-of-range parameters: refused at set or at exitInitializationMode, never accepted */
    const double neg = -0.09;
    double good_l1 = 0.0;
    const fmi2Integer am5 = 5, am1 = 1;
    EXPECT(fmi2GetReal(c, &vl1, 1, &good_l1), fmi2OK, "GetReal l1 start value");
    fmi2Status st = fmi2SetReal(c, &vl1, 1, &neg);
    EXPECT(fmi2SetupExperiment(c, fmi2False, 0, 0.0, fmi2False, 0), fmi2OK, "SetupExperiment");
    EXPECT(fmi2EnterInitializationMode(c), fmi2OK, "EnterInitializationMode");
    if (st == fmi2OK) EXPECT(fmi2ExitInitializationMode(c), fmi2Error, "negative l1 refused at exit");
    EXPECT(fmi2SetReal(c, &vl1, 1, &good_l1), fmi2OK, "l1 back to its default");
    st = fmi2SetInteger(c, &vam, 1, &am5);
    if (st == fmi2OK) EXPECT(fmi2ExitInitializationMode(c), fmi2Error, "assemblyMode0 = 5 refused at exit");
    EXPECT(fmi2SetInteger(c, &vam, 1, &am1), fmi2OK, "assemblyMode0 back to 1");
    EXPECT(fmi2Reset(c), fmi2OK, "Reset in initialization mode");
    if (plant_init(c)) return 1;
    EXPECT(fmi2SetReal(c, &vl1, 1, &good_l1), fmi2Error, "fixed parameter after initialization");
    if (common_abuse(c, vq, vtau)) return 1;
    if (step_abuse(c, t, 1e-3)) return 1;
    double kmin, kmax;
    if (plant_simulate(c, steps, &kmin, &kmax)) return 1;
    fprintf(stderr, "plant: %d steps, kappa in [%.4f, %.4f]\n", steps, kmin, kmax);
    /* after a Reset the instance starts again from scratch */
    EXPECT(fmi2Reset(c), fmi2OK, "Reset in step mode");
    EXPECT(fmi2DoStep(c, 0.0, 1e-3, fmi2True), fmi2Error, "DoStep after Reset, before initialization");
    if (plant_init(c)) return 1;
    double kmin2, kmax2;
    if (plant_simulate(c, steps / 4 + 1, &kmin2, &kmax2)) return 1;
    EXPECT(fmi2Terminate(c), fmi2OK, "Terminate");
    EXPECT(fmi2DoStep(c, 0.0, 1e-3, fmi2True), fmi2Error, "DoStep after Terminate");
    fmi2FreeInstance(c);
    /* free right after instantiate, and in initialization mode */
    c = fmi2Instantiate("plant2", fmi2CoSimulation, guid, NULL, &CB, fmi2True, fmi2True);
    CHECK(c != NULL, "instantiate 2");
    fmi2FreeInstance(c);
    c = fmi2Instantiate("plant3", fmi2CoSimulation, guid, NULL, &CB, fmi2False, fmi2True);
    CHECK(c != NULL, "instantiate 3");
    EXPECT(fmi2EnterInitializationMode(c), fmi2OK, "EnterInitializationMode 3");
    fmi2FreeInstance(c);
    return 0;
}

/* ---- controller ---------------------------------------------------------------------- */

static int controller_init(fmi2Component c)
{
    EXPECT(fmi2SetupExperiment(c, fmi2False, 0, 0.0, fmi2False, 0), fmi2OK, "SetupExperiment");
    EXPECT(fmi2EnterInitializationMode(c), fmi2OK, "EnterInitializationMode");
    EXPECT(fmi2ExitInitializationMode(c), fmi2OK, "ExitInitializationMode");
    return 0;
}

static double q_start[2]; /* first row of the trajectory (rest) */

/* q1, q2 of the first data row of dir/trajectory.csv: the pose the "plant" starts in */
static int read_start(const char *dir)
{
    char path[2048], line[4096];
    snprintf(path, sizeof path, "%strajectory.csv", dir);
    FILE *f = fopen(path, "r");
    CHECK(f != NULL, "open the controller's trajectory.csv");
    int header = 0, ok = 0;
    while (!ok && fgets(line, sizeof line, f)) {
        if (line[0] == '#') continue;
        if (!header) {
            header = 1;
            continue;
        }
        double r[9];
        ok = sscanf(line, "%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf", &r[0], &r[1], &r[2], &r[3], &r[4],
                    &r[5], &r[6], &r[7], &r[8]) == 9;
        q_start[0] = r[7];
        q_start[1] = r[8];
    }
    fclose(f);
    CHECK(ok, "first data row of trajectory.csv");
    return 0;
}

/* the measured input follows the controller's own reference (an ideal plant, one step late) */
static int controller_simulate(fmi2Component c, int steps)
{
    const double h = 1e-3;
    fmi2ValueReference vin[] = {FBC_VR_Q_1, FBC_VR_Q_2, FBC_VR_QD_1, FBC_VR_QD_2};
    fmi2ValueReference vref[] = {FBC_VR_QREF_1, FBC_VR_QREF_2, FBC_VR_QDREF_1, FBC_VR_QDREF_2};
    fmi2ValueReference vtau[] = {FBC_VR_TAU_1, FBC_VR_TAU_2}, vfault = FBC_VR_FAULTCODE;
    double ref[4] = {q_start[0], q_start[1], 0.0, 0.0}, tau[2];
    fmi2Integer fault = 0;
    for (int k = 0; k < steps; k++) {
        EXPECT(fmi2SetReal(c, vin, 4, ref), fmi2OK, "set measurement");
        EXPECT(fmi2DoStep(c, k * h, h, fmi2True), fmi2OK, "DoStep");
        EXPECT(fmi2GetReal(c, vtau, 2, tau), fmi2OK, "GetReal tau");
        EXPECT(fmi2GetReal(c, vref, 4, ref), fmi2OK, "GetReal reference");
        EXPECT(fmi2GetInteger(c, &vfault, 1, &fault), fmi2OK, "GetInteger faultCode");
        CHECK(isfinite(tau[0]) && isfinite(tau[1]), "finite torque after OK");
        for (int i = 0; i < 4; i++) CHECK(isfinite(ref[i]), "finite reference after OK");
        CHECK(fault == 0, "no fault while following the reference exactly");
    }
    return 0;
}

static int run_controller(const char *res_arg, int steps)
{
    const char *guid = FBC_INSTANTIATION_TOKEN;
    char resources[1800], uri[2048];
    size_t n = strlen(res_arg);
    snprintf(resources, sizeof resources, "%s%s", res_arg, n && res_arg[n - 1] == '/' ? "" : "/");
    snprintf(uri, sizeof uri, "file://%s", resources);
    if (read_start(resources) || instantiate_abuse(guid, uri)) return 1;
    /* no resources: the trajectory cannot be read, initialization must fail with a message */
    fmi2Component c = fmi2Instantiate("nores", fmi2CoSimulation, guid, "file:///nonexistent/", &CB, 0, 0);
    if (c) {
        EXPECT(fmi2SetupExperiment(c, fmi2False, 0, 0.0, fmi2False, 0), fmi2OK, "SetupExperiment");
        EXPECT(fmi2EnterInitializationMode(c), fmi2OK, "EnterInitializationMode");
        EXPECT(fmi2ExitInitializationMode(c), fmi2Error, "ExitInitializationMode without a trajectory");
        fmi2FreeInstance(c);
    }
    c = fmi2Instantiate("ctrl", fmi2CoSimulation, guid, uri, &CB, fmi2False, fmi2False);
    CHECK(c != NULL, "instantiate");
    fmi2ValueReference vq = FBC_VR_Q_1, vtau = FBC_VR_TAU_1, vkp = FBC_VR_KP_1;
    EXPECT(fmi2DoStep(c, 0.0, 1e-3, fmi2True), fmi2Error, "DoStep before initialization");
    if (common_abuse(c, vtau, vq)) return 1;
    /* a negative gain is refused (at set or at exitInitializationMode) */
    const double neg = -1.0, good = 3600.0;
    fmi2Status st = fmi2SetReal(c, &vkp, 1, &neg);
    EXPECT(fmi2SetupExperiment(c, fmi2False, 0, 0.0, fmi2False, 0), fmi2OK, "SetupExperiment");
    EXPECT(fmi2EnterInitializationMode(c), fmi2OK, "EnterInitializationMode");
    if (st == fmi2OK) EXPECT(fmi2ExitInitializationMode(c), fmi2Error, "negative kp refused at exit");
    EXPECT(fmi2SetReal(c, &vkp, 1, &good), fmi2OK, "kp back");
    EXPECT(fmi2ExitInitializationMode(c), fmi2OK, "ExitInitializationMode");
    EXPECT(fmi2SetReal(c, &vkp, 1, &good), fmi2Error, "fixed parameter after initialization");
    if (common_abuse(c, vtau, vq)) return 1;
    if (step_abuse(c, 0.0, 1e-3)) return 1;
    if (controller_simulate(c, steps)) return 1;
    EXPECT(fmi2Reset(c), fmi2OK, "Reset");
    if (controller_init(c) || controller_simulate(c, steps / 4 + 1)) return 1;
    EXPECT(fmi2Terminate(c), fmi2OK, "Terminate");
    fmi2FreeInstance(c);
    fprintf(stderr, "controller: %d steps\n", steps);
    return 0;
}

int main(int argc, char **argv)
{
    int is_ctrl = argc >= 4 && strcmp(argv[1], "controller") == 0;
    if (argc < 3 || (!is_ctrl && strcmp(argv[1], "plant") != 0)) {
        fprintf(stderr, "usage: %s plant SO [steps] | controller SO RESOURCE_DIR/ [steps]\n", argv[0]);
        return 2;
    }
    void *so = dlopen(argv[2], RTLD_NOW | RTLD_LOCAL);
    if (!so) {
        fprintf(stderr, "FAILED: dlopen: %s\n", dlerror());
        return 1;
    }
#define SYM(f)                                                   \
    if (!(f = (f##TYPE *)dlsym(so, #f))) {                       \
        fprintf(stderr, "FAILED: %s lacks " #f "\n", argv[2]);   \
        return 1;                                                \
    }
    SYM(fmi2Instantiate) SYM(fmi2FreeInstance) SYM(fmi2SetupExperiment)
    SYM(fmi2EnterInitializationMode) SYM(fmi2ExitInitializationMode) SYM(fmi2DoStep)
    SYM(fmi2SetReal) SYM(fmi2GetReal) SYM(fmi2SetInteger) SYM(fmi2GetInteger)
    SYM(fmi2GetBoolean) SYM(fmi2SetBoolean) SYM(fmi2Terminate) SYM(fmi2Reset)
    SYM(fmi2SetDebugLogging) SYM(fmi2GetFMUstate) SYM(fmi2SetFMUstate) SYM(fmi2FreeFMUstate)
    SYM(fmi2SerializedFMUstateSize) SYM(fmi2SerializeFMUstate) SYM(fmi2DeSerializeFMUstate)
    SYM(fmi2GetString) SYM(fmi2SetTime)
#undef SYM
    int steps = atoi(argv[is_ctrl ? 4 : 3] ? argv[is_ctrl ? 4 : 3] : "1000");
    if (steps <= 0) steps = 1000;
    int rc = is_ctrl ? run_controller(argv[3], steps) : run_plant(steps);
    dlclose(so);
    if (rc == 0) fprintf(stderr, "fmi2_sequence %s: all checks passed\n", argv[1]);
    return rc;
}
