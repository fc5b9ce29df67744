/* Fault-injection shim for the plant FMU (FMI 2.0 CS): a binary that stands in for
 * FiveBar.so inside a copy of FiveBar.fmu, loads the real plant from FiveBar_real.so next
 * to it and forwards every call the bench runtime makes, except that from a given time on
 * it injects one fault, chosen by the environment variable FIVEBAR_FAULT = KIND@TIME[:ARG]:
 *   torque@T:F  torques set after T are multiplied by F (a real solver failure in the plant
 *               when drive.tauMax is raised: its doStep then fails)
 *   nan@T       q[1] reads NaN after T                      (a broken encoder)
 *   stale@T     every output keeps its value of time T       (a frozen measurement)
 *   jump@T:D    q[1] reads D rad more after T               (an encoder slip: controller fault)
 *   lose@T      the first GetReal after T fails              (a lost sample)
 * Without FIVEBAR_FAULT it is a transparent proxy. Only what fivebar-bench looks up is
 * exported (fmpy would need every fmi2 function: this FMU is for the bench runtime). */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2FunctionTypes.h"

#define EXPORT __attribute__((visibility("default")))

enum { F_NONE, F_TORQUE, F_NAN, F_STALE, F_JUMP, F_LOSE };

static struct {
    int loaded, kind, lost;
    double at, arg, t;
    fmi2ValueReference vr_q1, vr_tau[2];
    double stale[256]; /* outputs at the injection time, by value reference */
    int have_stale[256];
    fmi2InstantiateTYPE *Instantiate;
    fmi2FreeInstanceTYPE *FreeInstance;
    fmi2SetupExperimentTYPE *SetupExperiment;
    fmi2EnterInitializationModeTYPE *EnterInitializationMode;
    fmi2ExitInitializationModeTYPE *ExitInitializationMode;
    fmi2TerminateTYPE *Terminate;
    fmi2SetRealTYPE *SetReal;
    fmi2GetRealTYPE *GetReal;
    fmi2SetIntegerTYPE *SetInteger;
    fmi2DoStepTYPE *DoStep;
} S;

/* The plant's value references of q[1], tau[1], tau[2] (plant_fmu/model/variables.toml order,
 * checked against the generated header when the shim is built). */
#include "fivebar_variables.h"

static int load(void)
{
    if (S.loaded) return S.loaded > 0;
    S.loaded = -1;
    Dl_info info;
    if (!dladdr((void *)load, &info) || !info.dli_fname) return 0;
    char path[4096];
    snprintf(path, sizeof path, "%s", info.dli_fname);
    char *slash = strrchr(path, '/');
    snprintf(slash ? slash + 1 : path, sizeof path - (size_t)(slash ? slash + 1 - path : 0), "FiveBar_real.so");
    void *so = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!so) {
        fprintf(stderr, "fault_shim: %s\n", dlerror());
        return 0;
    }
#define SYM(f) if (!(S.f = (fmi2##f##TYPE *)dlsym(so, "fmi2" #f))) return 0;
    SYM(Instantiate) SYM(FreeInstance) SYM(SetupExperiment) SYM(EnterInitializationMode)
    SYM(ExitInitializationMode) SYM(Terminate) SYM(SetReal) SYM(GetReal) SYM(SetInteger) SYM(DoStep)
#undef SYM
    S.vr_q1 = FB_VR_Q_1;
    S.vr_tau[0] = FB_VR_TAU_1;
    S.vr_tau[1] = FB_VR_TAU_2;
    const char *spec = getenv("FIVEBAR_FAULT");
    if (spec && *spec) {
        static const char *const names[] = {"", "torque", "nan", "stale", "jump", "lose"};
        char kind[16] = "";
        double at = 0, arg = 0;
        int n = sscanf(spec, "%15[a-z]@%lf:%lf", kind, &at, &arg);
        for (int k = 1; k <= F_LOSE && n >= 2; k++)
            if (strcmp(kind, names[k]) == 0) S.kind = k;
        if (!S.kind) {
            fprintf(stderr, "fault_shim: FIVEBAR_FAULT = \"%s\": expected KIND@TIME[:ARG] with KIND one of "
                            "torque, nan, stale, jump, lose\n", spec);
            return 0;
        }
        S.at = at;
        S.arg = arg;
        fprintf(stderr, "fault_shim: injecting %s at t = %g s (arg %g)\n", kind, at, arg);
    }
    S.loaded = 1;
    return 1;
}

static int active(void) { return S.kind != F_NONE && S.t >= S.at - 1e-12; }

EXPORT fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid, fmi2String res,
                                     const fmi2CallbackFunctions *cb, fmi2Boolean vis, fmi2Boolean log)
{
    return load() ? S.Instantiate(name, type, guid, res, cb, vis, log) : NULL;
}

EXPORT void fmi2FreeInstance(fmi2Component c)
{
    if (S.loaded > 0) S.FreeInstance(c);
}

EXPORT fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean td, fmi2Real tol, fmi2Real t0,
                                      fmi2Boolean sd, fmi2Real t1)
{
    S.t = t0;
    return S.SetupExperiment(c, td, tol, t0, sd, t1);
}

EXPORT fmi2Status fmi2EnterInitializationMode(fmi2Component c) { return S.EnterInitializationMode(c); }
EXPORT fmi2Status fmi2ExitInitializationMode(fmi2Component c) { return S.ExitInitializationMode(c); }
EXPORT fmi2Status fmi2Terminate(fmi2Component c) { return S.Terminate(c); }

EXPORT fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                 const fmi2Integer v[])
{
    return S.SetInteger(c, vr, n, v);
}

EXPORT fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real v[])
{
    if (S.kind != F_TORQUE || !active() || n > 64) return S.SetReal(c, vr, n, v);
    fmi2Real w[64];
    for (size_t i = 0; i < n; i++)
        w[i] = (vr[i] == S.vr_tau[0] || vr[i] == S.vr_tau[1]) ? v[i] * S.arg : v[i];
    return S.SetReal(c, vr, n, w);
}

EXPORT fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real v[])
{
    if (S.kind == F_LOSE && active() && !S.lost) {
        S.lost = 1;
        return fmi2Error; /* the sample never arrived */
    }
    fmi2Status st = S.GetReal(c, vr, n, v);
    if (!active() || st > fmi2Warning) return st;
    for (size_t i = 0; i < n; i++) {
        if (S.kind == F_NAN && vr[i] == S.vr_q1) v[i] = NAN;
        if (S.kind == F_JUMP && vr[i] == S.vr_q1) v[i] += S.arg;
        if (S.kind == F_STALE && vr[i] < 256) {
            if (!S.have_stale[vr[i]]) {
                S.have_stale[vr[i]] = 1;
                S.stale[vr[i]] = v[i];
            }
            v[i] = S.stale[vr[i]];
        }
    }
    return st;
}

EXPORT fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean nsp)
{
    fmi2Status st = S.DoStep(c, t, h, nsp);
    if (st <= fmi2Warning) S.t = t + h;
    return st;
}
