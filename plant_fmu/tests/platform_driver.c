/* Runs one FiveBar scenario through an FMU binary and prints the trajectory: the same C file is
 * built for every platform we ship (native, win64 under wine, aarch64 under qemu-user), so that
 * plant_fmu/tests/test_platforms.py compares each platform's binary with the native one.
 *
 * usage: platform_driver 2|3 BINARY SCENARIO [STOP]
 *        platform_driver 2|3 BINARY loop CONTROLLER_BINARY CONTROLLER_RESOURCES Q01 Q02 [STOP]
 *   SCENARIO free:   no torque, no friction, qd0 = (1, -1) rad/s: coasts through kappa = 0
 *   SCENARIO torque: from rest, tau = (0.02, -0.02) N.m, reference friction (the demo's crossing)
 *   SCENARIO loop:   the controller FMU (same FMI version and platform, its default trajectory
 *                    from CONTROLLER_RESOURCES: FMI 2 a file: URI, FMI 3 a path, percent-encoded
 *                    here and decoded by the driver, so that UTF-8 survives any argv code page)
 *                    drives the plant, started at q0 = (Q01, Q02), the trajectory's start
 * output: one line per communication point (h = 1 ms): t q1 q2 qd1 qd2 kappa [tau1 tau2] (%.17g) */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#ifdef _WIN32
#include <windows.h>
#else
#include <dlfcn.h>
#endif

#include "fmi2Functions.h"
#include "fmi3Functions.h"
#include "controller_variables.h"
#include "fivebar_variables.h"

static void *lib, *plant_lib, *ctrl_lib;

static void *load(const char *path)
{
#ifdef _WIN32
    void *l = (void *)LoadLibraryA(path);
#else
    void *l = dlopen(path, RTLD_NOW | RTLD_LOCAL);
#endif
    if (!l) fprintf(stderr, "platform_driver: cannot load %s\n", path);
    return l;
}

/* a function of the current library (lib: the plant's or the controller's) */
static void *sym(const char *name)
{
#ifdef _WIN32
    void *f = (void *)GetProcAddress((HMODULE)lib, name);
#else
    void *f = dlsym(lib, name);
#endif
    if (!f) {
        fprintf(stderr, "platform_driver: %s not exported by the binary\n", name);
        exit(1);
    }
    return f;
}

static void log2_(fmi2ComponentEnvironment env, fmi2String name, fmi2Status st, fmi2String cat,
                  fmi2String msg, ...)
{
    (void)env;
    fprintf(stderr, "[%s %d %s] %s\n", name, (int)st, cat, msg);
}

static void log3_(fmi3InstanceEnvironment env, fmi3Status st, fmi3String cat, fmi3String msg)
{
    (void)env;
    fprintf(stderr, "[%d %s] %s\n", (int)st, cat, msg);
}

#define CHECK(call)                                                                                \
    do {                                                                                           \
        if ((call) != 0) {                                                                         \
            fprintf(stderr, "platform_driver: %s failed\n", #call);                                \
            return 1;                                                                              \
        }                                                                                          \
    } while (0)

static const unsigned PV[] = {FB_VR_QD0_1, FB_VR_QD0_2, FB_VR_FRICTION_FV, FB_VR_FRICTION_FC};
static const unsigned TV[] = {FB_VR_TAU_1, FB_VR_TAU_2};
static const unsigned OV[] = {FB_VR_Q_1, FB_VR_Q_2, FB_VR_QD_1, FB_VR_QD_2, FB_VR_KAPPA};

static void print_row(double t, const double *o)
{
    printf("%.17g %.17g %.17g %.17g %.17g %.17g\n", t, o[0], o[1], o[2], o[3], o[4]);
}

static const unsigned CIN[] = {FBC_VR_Q_1, FBC_VR_Q_2, FBC_VR_QD_1, FBC_VR_QD_2};
static const unsigned COUT[] = {FBC_VR_TAU_1, FBC_VR_TAU_2};

/* plant + controller, both FMI 2: the controller's torque of q(t_k), qd(t_k) over [t_k, t_k+h] */
static const unsigned Q0V[] = {FB_VR_Q0_1, FB_VR_Q0_2};

static int loop2(const char *resources, const double *q0, long n, double h)
{
    fmi2CallbackFunctions cb = {log2_, calloc, free, NULL, NULL};
    fmi2Component c[2];
    const char *tok[2] = {FB_INSTANTIATION_TOKEN, FBC_INSTANTIATION_TOKEN};
    void *libs[2] = {plant_lib, ctrl_lib};
    for (int i = 0; i < 2; i++) {
        lib = libs[i];
        c[i] = ((fmi2InstantiateTYPE *)sym("fmi2Instantiate"))(i ? "controller" : "plant",
            fmi2CoSimulation, tok[i], i ? resources : NULL, &cb, fmi2False, fmi2False);
        if (!c[i]) return 1;
        if (i == 0) CHECK(((fmi2SetRealTYPE *)sym("fmi2SetReal"))(c[0], Q0V, 2, q0));
        CHECK(((fmi2SetupExperimentTYPE *)sym("fmi2SetupExperiment"))(c[i], fmi2False, 0, 0, fmi2False, 0));
        CHECK(((fmi2EnterInitializationModeTYPE *)sym("fmi2EnterInitializationMode"))(c[i]));
        CHECK(((fmi2ExitInitializationModeTYPE *)sym("fmi2ExitInitializationMode"))(c[i]));
    }
    double out[5], tau[2];
    for (long k = 0; k <= n; k++) {
        lib = plant_lib;
        CHECK(((fmi2GetRealTYPE *)sym("fmi2GetReal"))(c[0], OV, 5, out));
        lib = ctrl_lib;
        CHECK(((fmi2SetRealTYPE *)sym("fmi2SetReal"))(c[1], CIN, 4, out));
        CHECK(((fmi2GetRealTYPE *)sym("fmi2GetReal"))(c[1], COUT, 2, tau));
        printf("%.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g\n", k * h, out[0], out[1], out[2],
               out[3], out[4], tau[0], tau[1]);
        if (k == n) break;
        CHECK(((fmi2DoStepTYPE *)sym("fmi2DoStep"))(c[1], k * h, h, fmi2True));
        lib = plant_lib;
        CHECK(((fmi2SetRealTYPE *)sym("fmi2SetReal"))(c[0], TV, 2, tau));
        CHECK(((fmi2DoStepTYPE *)sym("fmi2DoStep"))(c[0], k * h, h, fmi2True));
    }
    for (int i = 0; i < 2; i++) {
        lib = libs[i];
        ((fmi2FreeInstanceTYPE *)sym("fmi2FreeInstance"))(c[i]);
    }
    return 0;
}

/* the same with FMI 3 (resources: a path) */
static int loop3(const char *resources, const double *q0, long n, double h)
{
    fmi3Instance c[2];
    const char *tok[2] = {FB_INSTANTIATION_TOKEN, FBC_INSTANTIATION_TOKEN};
    void *libs[2] = {plant_lib, ctrl_lib};
    fmi3Boolean ev, term, early;
    fmi3Float64 last;
    for (int i = 0; i < 2; i++) {
        lib = libs[i];
        c[i] = ((fmi3InstantiateCoSimulationTYPE *)sym("fmi3InstantiateCoSimulation"))(
            i ? "controller" : "plant", tok[i], i ? resources : NULL, fmi3False, fmi3False,
            fmi3False, fmi3False, NULL, 0, NULL, log3_, NULL);
        if (!c[i]) return 1;
        if (i == 0) CHECK(((fmi3SetFloat64TYPE *)sym("fmi3SetFloat64"))(c[0], Q0V, 2, q0, 2));
        CHECK(((fmi3EnterInitializationModeTYPE *)sym("fmi3EnterInitializationMode"))(
            c[i], fmi3False, 0, 0, fmi3False, 0));
        CHECK(((fmi3ExitInitializationModeTYPE *)sym("fmi3ExitInitializationMode"))(c[i]));
    }
    double out[5], tau[2];
    for (long k = 0; k <= n; k++) {
        lib = plant_lib;
        CHECK(((fmi3GetFloat64TYPE *)sym("fmi3GetFloat64"))(c[0], OV, 5, out, 5));
        lib = ctrl_lib;
        CHECK(((fmi3SetFloat64TYPE *)sym("fmi3SetFloat64"))(c[1], CIN, 4, out, 4));
        CHECK(((fmi3GetFloat64TYPE *)sym("fmi3GetFloat64"))(c[1], COUT, 2, tau, 2));
        printf("%.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g\n", k * h, out[0], out[1], out[2],
               out[3], out[4], tau[0], tau[1]);
        if (k == n) break;
        CHECK(((fmi3DoStepTYPE *)sym("fmi3DoStep"))(c[1], k * h, h, fmi3True, &ev, &term, &early, &last));
        lib = plant_lib;
        CHECK(((fmi3SetFloat64TYPE *)sym("fmi3SetFloat64"))(c[0], TV, 2, tau, 2));
        CHECK(((fmi3DoStepTYPE *)sym("fmi3DoStep"))(c[0], k * h, h, fmi3True, &ev, &term, &early, &last));
    }
    for (int i = 0; i < 2; i++) {
        lib = libs[i];
        ((fmi3FreeInstanceTYPE *)sym("fmi3FreeInstance"))(c[i]);
    }
    return 0;
}

static int run2(int free_, const double *tau, long n, double h)
{
    fmi2CallbackFunctions cb = {log2_, calloc, free, NULL, NULL};
    fmi2Component c = ((fmi2InstantiateTYPE *)sym("fmi2Instantiate"))(
        "driver", fmi2CoSimulation, FB_INSTANTIATION_TOKEN, NULL, &cb, fmi2False, fmi2False);
    if (!c) return 1;
    fmi2SetRealTYPE *set = (fmi2SetRealTYPE *)sym("fmi2SetReal");
    fmi2GetRealTYPE *get = (fmi2GetRealTYPE *)sym("fmi2GetReal");
    fmi2DoStepTYPE *step = (fmi2DoStepTYPE *)sym("fmi2DoStep");
    const double pval[] = {1.0, -1.0, 0.0, 0.0};
    double out[5];
    if (free_) CHECK(set(c, PV, 4, pval));
    CHECK(((fmi2SetupExperimentTYPE *)sym("fmi2SetupExperiment"))(c, fmi2False, 0, 0, fmi2False, 0));
    CHECK(((fmi2EnterInitializationModeTYPE *)sym("fmi2EnterInitializationMode"))(c));
    CHECK(((fmi2ExitInitializationModeTYPE *)sym("fmi2ExitInitializationMode"))(c));
    CHECK(get(c, OV, 5, out));
    print_row(0.0, out);
    for (long k = 0; k < n; k++) {
        CHECK(set(c, TV, 2, tau));
        CHECK(step(c, k * h, h, fmi2True));
        CHECK(get(c, OV, 5, out));
        print_row((k + 1) * h, out);
    }
    ((fmi2FreeInstanceTYPE *)sym("fmi2FreeInstance"))(c);
    return 0;
}

static int run3(int free_, const double *tau, long n, double h)
{
    fmi3Instance c = ((fmi3InstantiateCoSimulationTYPE *)sym("fmi3InstantiateCoSimulation"))(
        "driver", FB_INSTANTIATION_TOKEN, NULL, fmi3False, fmi3False, fmi3False, fmi3False, NULL, 0,
        NULL, log3_, NULL);
    if (!c) return 1;
    fmi3SetFloat64TYPE *set = (fmi3SetFloat64TYPE *)sym("fmi3SetFloat64");
    fmi3GetFloat64TYPE *get = (fmi3GetFloat64TYPE *)sym("fmi3GetFloat64");
    fmi3DoStepTYPE *step = (fmi3DoStepTYPE *)sym("fmi3DoStep");
    const double pval[] = {1.0, -1.0, 0.0, 0.0};
    double out[5];
    fmi3Boolean ev, term, early;
    fmi3Float64 last;
    if (free_) CHECK(set(c, PV, 4, pval, 4));
    CHECK(((fmi3EnterInitializationModeTYPE *)sym("fmi3EnterInitializationMode"))(
        c, fmi3False, 0, 0, fmi3False, 0));
    CHECK(((fmi3ExitInitializationModeTYPE *)sym("fmi3ExitInitializationMode"))(c));
    CHECK(get(c, OV, 5, out, 5));
    print_row(0.0, out);
    for (long k = 0; k < n; k++) {
        CHECK(set(c, TV, 2, tau, 2));
        CHECK(step(c, k * h, h, fmi3True, &ev, &term, &early, &last));
        CHECK(get(c, OV, 5, out, 5));
        print_row((k + 1) * h, out);
    }
    ((fmi3FreeInstanceTYPE *)sym("fmi3FreeInstance"))(c);
    return 0;
}

/* %XX -> byte, in place */
static char *percent_decode(char *s)
{
    char *o = s;
    for (const char *p = s; *p; p++) {
        unsigned v;
        if (p[0] == '%' && p[1] && p[2] && sscanf(p + 1, "%2x", &v) == 1) {
            *o++ = (char)v;
            p += 2;
        } else {
            *o++ = *p;
        }
    }
    *o = '\0';
    return s;
}

int main(int argc, char **argv)
{
    const int loop = argc >= 8 && strcmp(argv[3], "loop") == 0;
    if (argc < 4 || (strcmp(argv[1], "2") && strcmp(argv[1], "3")) ||
        (strcmp(argv[3], "free") && strcmp(argv[3], "torque") && !loop)) {
        fprintf(stderr, "usage: %s 2|3 BINARY free|torque [STOP]\n"
                        "       %s 2|3 BINARY loop CONTROLLER_BINARY CONTROLLER_RESOURCES Q01 Q02 [STOP]\n",
                argv[0], argv[0]);
        return 2;
    }
    if (!(lib = plant_lib = load(argv[2]))) return 1;
    if (loop && !(ctrl_lib = load(argv[4]))) return 1;
    const int free_ = strcmp(argv[3], "free") == 0, stop_arg = loop ? 8 : 4;
    const double stop = argc > stop_arg ? atof(argv[stop_arg]) : (free_ ? 2.0 : 1.0), h = 1e-3;
    const double tau[2] = {free_ ? 0.0 : 0.02, free_ ? 0.0 : -0.02};
    const long n = lround(stop / h);
    const double q0[2] = {loop ? atof(argv[6]) : 0.0, loop ? atof(argv[7]) : 0.0};
    if (loop) return argv[1][0] == '2' ? loop2(argv[5], q0, n, h) : loop3(percent_decode(argv[5]), q0, n, h);
    return argv[1][0] == '2' ? run2(free_, tau, n, h) : run3(free_, tau, n, h);
}
