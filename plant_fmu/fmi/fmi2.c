/* FMI 2.0 Co-Simulation layer over fmu_model.h: every fmi2* function, stubs included. */
#include "fmu_platform.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"
#include "fmu_layer.h"

#define EXPORT FMU_EXPORT
#define IN ((fmu_instance *)c)

/* the importer's logger is variadic: pass the message as a "%s" argument (no format injection);
 * sink_ctx is a private copy of the callbacks (the importer's struct may not outlive the call) */
static void sink2(void *ctx, const char *name, fmu_status st, const char *cat, const char *msg)
{
    const fmi2CallbackFunctions *cb = ctx;
    if (cb && cb->logger) cb->logger(cb->componentEnvironment, name, (fmi2Status)st, cat, "%s", msg);
}

EXPORT const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
EXPORT const char *fmi2GetVersion(void) { return fmi2Version; }

EXPORT fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String guid,
                                     fmi2String resourceLocation,
                                     const fmi2CallbackFunctions *functions, fmi2Boolean visible,
                                     fmi2Boolean loggingOn)
{
    (void)visible;
    fmi2CallbackFunctions *cb = calloc(1, sizeof *cb);
    if (!cb) return NULL;
    if (functions) *cb = *functions;
    if (fmuType != fmi2CoSimulation) {
        sink2(cb, instanceName ? instanceName : "?", FMU_ERROR, "logStatusError",
              "fmi2Instantiate: fmuType must be fmi2CoSimulation (this FMU has no Model Exchange)");
        free(cb);
        return NULL;
    }
    char *res = fmu_uri_to_path(resourceLocation);
    fmu_instance *in = fmu_layer_new(instanceName, guid, res, sink2, cb, loggingOn);
    if (in) in->enums_as_integer = 1; /* FMI 2: enumerations are read and written as Integers */
    free(res);
    if (!in) free(cb);
    return in;
}

EXPORT void fmi2FreeInstance(fmi2Component c)
{
    if (!c) return;
    void *cb = IN->env.sink_ctx;
    fmu_layer_free(IN);
    free(cb);
}

EXPORT fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t n,
                                      const fmi2String categories[])
{
    if (!fmu_layer_allowed(IN, FMU_ST_ANY, "fmi2SetDebugLogging")) return fmi2Error;
    return (fmi2Status)fmu_layer_set_debug_logging(IN, loggingOn, n, categories);
}

EXPORT fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined,
                                      fmi2Real tolerance, fmi2Real startTime,
                                      fmi2Boolean stopTimeDefined, fmi2Real stopTime)
{
    if (!fmu_layer_allowed(IN, FMU_ST_INSTANTIATED, "fmi2SetupExperiment")) return fmi2Error;
    IN->exp = (fmu_experiment){startTime, toleranceDefined, tolerance, stopTimeDefined, stopTime};
    return fmi2OK;
}

EXPORT fmi2Status fmi2EnterInitializationMode(fmi2Component c)
{
    if (!fmu_layer_allowed(IN, FMU_ST_INSTANTIATED, "fmi2EnterInitializationMode")) return fmi2Error;
    fmu_experiment exp = IN->exp;
    return (fmi2Status)fmu_layer_enter_init(IN, &exp);
}

EXPORT fmi2Status fmi2ExitInitializationMode(fmi2Component c)
{
    if (!fmu_layer_allowed(IN, FMU_ST_INIT, "fmi2ExitInitializationMode")) return fmi2Error;
    return (fmi2Status)fmu_layer_exit_init(IN);
}

EXPORT fmi2Status fmi2Terminate(fmi2Component c)
{
    if (!fmu_layer_allowed(IN, FMU_ST_STEP | FMU_ST_ERROR, "fmi2Terminate")) return fmi2Error;
    IN->state = FMU_ST_TERMINATED;
    return fmi2OK;
}

EXPORT fmi2Status fmi2Reset(fmi2Component c)
{
    if (!fmu_layer_allowed(IN, FMU_ST_ANY, "fmi2Reset")) return fmi2Error;
    return (fmi2Status)fmu_layer_reset(IN);
}

#define GET_MASK FMU_ST_ANY
#define SET_MASK (FMU_ST_INSTANTIATED | FMU_ST_INIT | FMU_ST_STEP)

EXPORT fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real v[])
{
    if (!fmu_layer_allowed(IN, GET_MASK, "fmi2GetReal")) return fmi2Error;
    return (fmi2Status)fmu_layer_get(IN, FMU_REAL, vr, n, v);
}

EXPORT fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                 fmi2Integer v[])
{
    if (!fmu_layer_allowed(IN, GET_MASK, "fmi2GetInteger")) return fmi2Error;
    return (fmi2Status)fmu_layer_get(IN, FMU_INTEGER, vr, n, v);
}

EXPORT fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                 fmi2Boolean v[])
{
    if (!fmu_layer_allowed(IN, GET_MASK, "fmi2GetBoolean")) return fmi2Error;
    return (fmi2Status)fmu_layer_get(IN, FMU_BOOLEAN, vr, n, v);
}

EXPORT fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                fmi2String v[])
{
    if (!fmu_layer_allowed(IN, GET_MASK, "fmi2GetString")) return fmi2Error;
    return (fmi2Status)fmu_layer_get(IN, FMU_STRING, vr, n, v);
}

EXPORT fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                              const fmi2Real v[])
{
    if (!fmu_layer_allowed(IN, SET_MASK, "fmi2SetReal")) return fmi2Error;
    return (fmi2Status)fmu_layer_set(IN, FMU_REAL, vr, n, v);
}

EXPORT fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                 const fmi2Integer v[])
{
    if (!fmu_layer_allowed(IN, SET_MASK, "fmi2SetInteger")) return fmi2Error;
    return (fmi2Status)fmu_layer_set(IN, FMU_INTEGER, vr, n, v);
}

EXPORT fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                 const fmi2Boolean v[])
{
    if (!fmu_layer_allowed(IN, SET_MASK, "fmi2SetBoolean")) return fmi2Error;
    return (fmi2Status)fmu_layer_set(IN, FMU_BOOLEAN, vr, n, v);
}

EXPORT fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                const fmi2String v[])
{
    if (!fmu_layer_allowed(IN, SET_MASK, "fmi2SetString")) return fmi2Error;
    return (fmi2Status)fmu_layer_set(IN, FMU_STRING, vr, n, v);
}

#define STATE_MASK (FMU_ST_INSTANTIATED | FMU_ST_INIT | FMU_ST_STEP | FMU_ST_TERMINATED | FMU_ST_ERROR)

EXPORT fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *s)
{
    if (!fmu_layer_allowed(IN, STATE_MASK, "fmi2GetFMUstate")) return fmi2Error;
    if (!s) return fmi2Error;
    void *b = fmu_layer_state_get(IN);
    if (!b) return fmi2Error;
    if (*s) free(*s); /* re-use of an earlier state: overwrite it */
    *s = b;
    return fmi2OK;
}

EXPORT fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate s)
{
    if (!fmu_layer_allowed(IN, STATE_MASK, "fmi2SetFMUstate")) return fmi2Error;
    return (fmi2Status)fmu_layer_state_set(IN, s);
}

EXPORT fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *s)
{
    if (!fmu_layer_allowed(IN, STATE_MASK, "fmi2FreeFMUstate")) return fmi2Error;
    if (s) {
        free(*s);
        *s = NULL;
    }
    return fmi2OK;
}

EXPORT fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate s, size_t *size)
{
    if (!fmu_layer_allowed(IN, STATE_MASK, "fmi2SerializedFMUstateSize")) return fmi2Error;
    if (!s || !size) return fmi2Error;
    *size = fmu_layer_state_size(s);
    return fmi2OK;
}

EXPORT fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate s, fmi2Byte bytes[], size_t size)
{
    if (!fmu_layer_allowed(IN, STATE_MASK, "fmi2SerializeFMUstate")) return fmi2Error;
    if (!s || !bytes || size != fmu_layer_state_size(s)) {
        fmu_logf(&IN->env, FMU_ERROR, FMU_LOG_ERROR, "fmi2SerializeFMUstate: size = %zu, expected %zu",
                 size, fmu_layer_state_size(s));
        return fmi2Error;
    }
    memcpy(bytes, s, size);
    return fmi2OK;
}

EXPORT fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte bytes[], size_t size,
                                          fmi2FMUstate *s)
{
    if (!fmu_layer_allowed(IN, STATE_MASK, "fmi2DeSerializeFMUstate")) return fmi2Error;
    if (!s) return fmi2Error;
    void *b = fmu_layer_state_deserialize(IN, bytes, size);
    if (!b) return fmi2Error;
    *s = b;
    return fmi2OK;
}

static fmi2Status unsupported(fmi2Component c, const char *f)
{
    if (c) fmu_logf(&IN->env, FMU_ERROR, FMU_LOG_ERROR, "%s: not supported by this FMU", f);
    return fmi2Error;
}

EXPORT fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference u[], size_t nu,
                                               const fmi2ValueReference z[], size_t nz,
                                               const fmi2Real dv[], fmi2Real dz[])
{
    (void)u; (void)nu; (void)z; (void)nz; (void)dv; (void)dz;
    return unsupported(c, "fmi2GetDirectionalDerivative");
}

/* Model Exchange: not provided (CS only) */
EXPORT fmi2Status fmi2EnterEventMode(fmi2Component c) { return unsupported(c, "fmi2EnterEventMode"); }
EXPORT fmi2Status fmi2NewDiscreteStates(fmi2Component c, fmi2EventInfo *e)
{
    (void)e;
    return unsupported(c, "fmi2NewDiscreteStates");
}
EXPORT fmi2Status fmi2EnterContinuousTimeMode(fmi2Component c)
{
    return unsupported(c, "fmi2EnterContinuousTimeMode");
}
EXPORT fmi2Status fmi2CompletedIntegratorStep(fmi2Component c, fmi2Boolean a, fmi2Boolean *b, fmi2Boolean *d)
{
    (void)a; (void)b; (void)d;
    return unsupported(c, "fmi2CompletedIntegratorStep");
}
EXPORT fmi2Status fmi2SetTime(fmi2Component c, fmi2Real t)
{
    (void)t;
    return unsupported(c, "fmi2SetTime");
}
EXPORT fmi2Status fmi2SetContinuousStates(fmi2Component c, const fmi2Real x[], size_t nx)
{
    (void)x; (void)nx;
    return unsupported(c, "fmi2SetContinuousStates");
}
EXPORT fmi2Status fmi2GetDerivatives(fmi2Component c, fmi2Real d[], size_t nx)
{
    (void)d; (void)nx;
    return unsupported(c, "fmi2GetDerivatives");
}
EXPORT fmi2Status fmi2GetEventIndicators(fmi2Component c, fmi2Real e[], size_t ni)
{
    (void)e; (void)ni;
    return unsupported(c, "fmi2GetEventIndicators");
}
EXPORT fmi2Status fmi2GetContinuousStates(fmi2Component c, fmi2Real x[], size_t nx)
{
    (void)x; (void)nx;
    return unsupported(c, "fmi2GetContinuousStates");
}
EXPORT fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component c, fmi2Real x[], size_t nx)
{
    (void)x; (void)nx;
    return unsupported(c, "fmi2GetNominalsOfContinuousStates");
}

/* Co-Simulation */
EXPORT fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                              const fmi2Integer order[], const fmi2Real v[])
{
    (void)vr; (void)n; (void)order; (void)v;
    return unsupported(c, "fmi2SetRealInputDerivatives");
}
EXPORT fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                               const fmi2Integer order[], fmi2Real v[])
{
    (void)vr; (void)n; (void)order; (void)v;
    return unsupported(c, "fmi2GetRealOutputDerivatives");
}

EXPORT fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean noSetPrior)
{
    (void)noSetPrior;
    if (!fmu_layer_allowed(IN, FMU_ST_STEP, "fmi2DoStep")) return fmi2Error;
    return (fmi2Status)fmu_layer_do_step(IN, t, h, "fmi2DoStep");
}

EXPORT fmi2Status fmi2CancelStep(fmi2Component c) { return unsupported(c, "fmi2CancelStep"); }

EXPORT fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *v)
{
    (void)s; (void)v;
    return unsupported(c, "fmi2GetStatus");
}
EXPORT fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *v)
{
    if (!fmu_layer_allowed(IN, FMU_ST_ANY, "fmi2GetRealStatus")) return fmi2Error;
    if (s == fmi2LastSuccessfulTime && v) {
        *v = IN->md->get_time(IN->model);
        return fmi2OK;
    }
    return unsupported(c, "fmi2GetRealStatus (other than fmi2LastSuccessfulTime)");
}
EXPORT fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *v)
{
    (void)s; (void)v;
    return unsupported(c, "fmi2GetIntegerStatus");
}
EXPORT fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *v)
{
    if (!fmu_layer_allowed(IN, FMU_ST_ANY, "fmi2GetBooleanStatus")) return fmi2Error;
    if (s == fmi2Terminated && v) {
        *v = fmi2False;
        return fmi2OK;
    }
    return unsupported(c, "fmi2GetBooleanStatus (other than fmi2Terminated)");
}
EXPORT fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *v)
{
    (void)s; (void)v;
    return unsupported(c, "fmi2GetStringStatus");
}
