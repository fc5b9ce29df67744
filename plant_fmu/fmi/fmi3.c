/* FMI 3.0 Co-Simulation layer over fmu_model.h: every fmi3* function, stubs included
 * (Model Exchange and Scheduled Execution instantiate return NULL). */
#include "fmu_platform.h"

#include <stdlib.h>
#include <string.h>

#include "fmi3Functions.h"
#include "fmu_layer.h"

#define EXPORT FMU_EXPORT
#define IN ((fmu_instance *)instance)

/* per instance: the importer's logger, and the Event Mode an eventModeUsed importer steers */
typedef struct {
    fmi3InstanceEnvironment env;
    fmi3LogMessageCallback log;
    int event_mode_used; /* fmi3InstantiateCoSimulation's eventModeUsed */
    int in_event_mode;   /* after ExitInitializationMode / EnterEventMode, until EnterStepMode */
} sink3_ctx;

#define CTX ((sink3_ctx *)IN->env.sink_ctx)

static void sink3(void *ctx, const char *name, fmu_status st, const char *cat, const char *msg)
{
    (void)name;
    const sink3_ctx *s = ctx;
    if (s && s->log) s->log(s->env, (fmi3Status)st, cat, msg);
}

static fmi3Status unsupported(fmi3Instance instance, const char *f)
{
    if (instance) fmu_logf(&IN->env, FMU_ERROR, FMU_LOG_ERROR, "%s: not supported by this FMU", f);
    return fmi3Error;
}

EXPORT const char *fmi3GetVersion(void) { return fmi3Version; }

EXPORT fmi3Status fmi3SetDebugLogging(fmi3Instance instance, fmi3Boolean loggingOn, size_t n,
                                      const fmi3String categories[])
{
    if (!fmu_layer_allowed(IN, FMU_ST_ANY, "fmi3SetDebugLogging")) return fmi3Error;
    return (fmi3Status)fmu_layer_set_debug_logging(IN, loggingOn, n, categories);
}

EXPORT fmi3Instance fmi3InstantiateModelExchange(fmi3String instanceName, fmi3String token,
                                                 fmi3String resourcePath, fmi3Boolean visible,
                                                 fmi3Boolean loggingOn, fmi3InstanceEnvironment env,
                                                 fmi3LogMessageCallback logMessage)
{
    (void)token; (void)resourcePath; (void)visible; (void)loggingOn;
    if (logMessage) logMessage(env, fmi3Error, "logStatusError",
                               "fmi3InstantiateModelExchange: this FMU supports Co-Simulation only");
    (void)instanceName;
    return NULL;
}

EXPORT fmi3Instance fmi3InstantiateCoSimulation(
    fmi3String instanceName, fmi3String token, fmi3String resourcePath, fmi3Boolean visible,
    fmi3Boolean loggingOn, fmi3Boolean eventModeUsed, fmi3Boolean earlyReturnAllowed,
    const fmi3ValueReference requiredIntermediateVariables[], size_t nRequired,
    fmi3InstanceEnvironment env, fmi3LogMessageCallback logMessage,
    fmi3IntermediateUpdateCallback intermediateUpdate)
{
    (void)visible; (void)earlyReturnAllowed; (void)requiredIntermediateVariables;
    (void)intermediateUpdate;
    sink3_ctx *s = calloc(1, sizeof *s);
    if (!s) return NULL;
    s->env = env;
    s->log = logMessage;
    s->event_mode_used = eventModeUsed != 0;
    if (nRequired > 0) {
        sink3(s, instanceName, FMU_ERROR, "logStatusError",
              "fmi3InstantiateCoSimulation: intermediate variables are not supported "
              "(providesIntermediateUpdate = false)");
        free(s);
        return NULL;
    }
    /* FMI 3 says the path ends in a separator; an importer that leaves it off still works:
     * models append file names to it, as they do to the FMI 2 layer's decoded URI. */
    char *res = NULL;
    if (resourcePath && *resourcePath) {
        size_t n = strlen(resourcePath);
        if (!(res = malloc(n + 2))) {
            free(s);
            return NULL;
        }
        memcpy(res, resourcePath, n + 1);
#ifdef _WIN32
        if (res[n - 1] != '/' && res[n - 1] != '\\') strcpy(res + n, "/");
#else
        if (res[n - 1] != '/') strcpy(res + n, "/");
#endif
    }
    fmu_instance *in = fmu_layer_new(instanceName, token, res, sink3, s, loggingOn);
    free(res);
    if (!in) free(s);
    /* FMI 3.0.2 (2.3.1) wants an error here when hasEventMode = false; the FMU has no events
     * at all, so it is tolerated instead (issue 12): the Event Mode calls such an importer
     * makes (UpdateDiscreteStates, EnterStepMode, EnterEventMode) are accepted and do nothing */
    if (in && eventModeUsed)
        fmu_logf(&in->env, FMU_WARNING, FMU_LOG_WARNING,
                 "fmi3InstantiateCoSimulation: eventModeUsed = true ignored: this FMU has no events "
                 "(hasEventMode = false); its Event Mode is empty: fmi3UpdateDiscreteStates reports "
                 "nothing, fmi3EnterStepMode returns to stepping");
    return in;
}

EXPORT fmi3Instance fmi3InstantiateScheduledExecution(
    fmi3String instanceName, fmi3String token, fmi3String resourcePath, fmi3Boolean visible,
    fmi3Boolean loggingOn, fmi3InstanceEnvironment env, fmi3LogMessageCallback logMessage,
    fmi3ClockUpdateCallback clockUpdate, fmi3LockPreemptionCallback lockPreemption,
    fmi3UnlockPreemptionCallback unlockPreemption)
{
    (void)instanceName; (void)token; (void)resourcePath; (void)visible; (void)loggingOn;
    (void)clockUpdate; (void)lockPreemption; (void)unlockPreemption;
    if (logMessage) logMessage(env, fmi3Error, "logStatusError",
                               "fmi3InstantiateScheduledExecution: this FMU supports Co-Simulation only");
    return NULL;
}

EXPORT void fmi3FreeInstance(fmi3Instance instance)
{
    if (!instance) return;
    void *s = IN->env.sink_ctx;
    fmu_layer_free(IN);
    free(s);
}

EXPORT fmi3Status fmi3EnterInitializationMode(fmi3Instance instance, fmi3Boolean toleranceDefined,
                                              fmi3Float64 tolerance, fmi3Float64 startTime,
                                              fmi3Boolean stopTimeDefined, fmi3Float64 stopTime)
{
    if (!fmu_layer_allowed(IN, FMU_ST_INSTANTIATED, "fmi3EnterInitializationMode")) return fmi3Error;
    fmu_experiment exp = {startTime, toleranceDefined, tolerance, stopTimeDefined, stopTime};
    return (fmi3Status)fmu_layer_enter_init(IN, &exp);
}

EXPORT fmi3Status fmi3ExitInitializationMode(fmi3Instance instance)
{
    if (!fmu_layer_allowed(IN, FMU_ST_INIT, "fmi3ExitInitializationMode")) return fmi3Error;
    fmi3Status st = (fmi3Status)fmu_layer_exit_init(IN);
    if (st <= fmi3Warning && CTX->event_mode_used) CTX->in_event_mode = 1; /* FMI 3: Event Mode next */
    return st;
}

/* The empty Event Mode of an eventModeUsed instance: nothing to update, no events */
static int event_mode_call(fmi3Instance instance, int want_in_event, const char *f)
{
    if (!fmu_layer_allowed(IN, FMU_ST_STEP, f)) return 0;
    if (!CTX->event_mode_used || CTX->in_event_mode != want_in_event) {
        fmu_logf(&IN->env, FMU_ERROR, FMU_LOG_ERROR, "%s: %s", f,
                 !CTX->event_mode_used ? "the instance was made with eventModeUsed = false (no Event Mode)"
                 : want_in_event ? "not in Event Mode" : "already in Event Mode");
        return 0;
    }
    return 1;
}

EXPORT fmi3Status fmi3EnterEventMode(fmi3Instance instance)
{
    if (!event_mode_call(instance, 0, "fmi3EnterEventMode")) return fmi3Error;
    CTX->in_event_mode = 1;
    return fmi3OK;
}

EXPORT fmi3Status fmi3Terminate(fmi3Instance instance)
{
    if (!fmu_layer_allowed(IN, FMU_ST_STEP | FMU_ST_ERROR, "fmi3Terminate")) return fmi3Error;
    IN->state = FMU_ST_TERMINATED;
    return fmi3OK;
}

EXPORT fmi3Status fmi3Reset(fmi3Instance instance)
{
    if (!fmu_layer_allowed(IN, FMU_ST_ANY, "fmi3Reset")) return fmi3Error;
    CTX->in_event_mode = 0;
    return (fmi3Status)fmu_layer_reset(IN);
}

#define GET_MASK FMU_ST_ANY
#define SET_MASK (FMU_ST_INSTANTIATED | FMU_ST_INIT | FMU_ST_STEP)

static int check_n(fmi3Instance instance, size_t nvr, size_t nv, const char *f)
{
    if (nvr == nv) return 1;
    fmu_logf(&IN->env, FMU_ERROR, FMU_LOG_ERROR, "%s: nValues = %zu differs from nValueReferences = %zu "
             "(all variables are scalars)", f, nv, nvr);
    return 0;
}

EXPORT fmi3Status fmi3GetFloat64(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                 fmi3Float64 v[], size_t nv)
{
    if (!fmu_layer_allowed(IN, GET_MASK, "fmi3GetFloat64") || !check_n(instance, nvr, nv, "fmi3GetFloat64"))
        return fmi3Error;
    return (fmi3Status)fmu_layer_get(IN, FMU_REAL, vr, nvr, v);
}

EXPORT fmi3Status fmi3SetFloat64(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                 const fmi3Float64 v[], size_t nv)
{
    if (!fmu_layer_allowed(IN, SET_MASK, "fmi3SetFloat64") || !check_n(instance, nvr, nv, "fmi3SetFloat64"))
        return fmi3Error;
    return (fmi3Status)fmu_layer_set(IN, FMU_REAL, vr, nvr, v);
}

EXPORT fmi3Status fmi3GetInt32(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                               fmi3Int32 v[], size_t nv)
{
    if (!fmu_layer_allowed(IN, GET_MASK, "fmi3GetInt32") || !check_n(instance, nvr, nv, "fmi3GetInt32"))
        return fmi3Error;
    return (fmi3Status)fmu_layer_get(IN, FMU_INTEGER, vr, nvr, v);
}

EXPORT fmi3Status fmi3SetInt32(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                               const fmi3Int32 v[], size_t nv)
{
    if (!fmu_layer_allowed(IN, SET_MASK, "fmi3SetInt32") || !check_n(instance, nvr, nv, "fmi3SetInt32"))
        return fmi3Error;
    return (fmi3Status)fmu_layer_set(IN, FMU_INTEGER, vr, nvr, v);
}

EXPORT fmi3Status fmi3GetBoolean(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                 fmi3Boolean v[], size_t nv)
{
    if (!fmu_layer_allowed(IN, GET_MASK, "fmi3GetBoolean") || !check_n(instance, nvr, nv, "fmi3GetBoolean"))
        return fmi3Error;
    for (size_t i = 0; i < nvr; i++) { /* the layer's booleans are int */
        int b = 0;
        fmu_status st = fmu_layer_get(IN, FMU_BOOLEAN, &vr[i], 1, &b);
        if (st >= FMU_ERROR) return (fmi3Status)st;
        v[i] = b != 0;
    }
    return fmi3OK;
}

EXPORT fmi3Status fmi3SetBoolean(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                 const fmi3Boolean v[], size_t nv)
{
    if (!fmu_layer_allowed(IN, SET_MASK, "fmi3SetBoolean") || !check_n(instance, nvr, nv, "fmi3SetBoolean"))
        return fmi3Error;
    for (size_t i = 0; i < nvr; i++) {
        int b = v[i];
        fmu_status st = fmu_layer_set(IN, FMU_BOOLEAN, &vr[i], 1, &b);
        if (st >= FMU_ERROR) return (fmi3Status)st;
    }
    return fmi3OK;
}

EXPORT fmi3Status fmi3GetString(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                fmi3String v[], size_t nv)
{
    if (!fmu_layer_allowed(IN, GET_MASK, "fmi3GetString") || !check_n(instance, nvr, nv, "fmi3GetString"))
        return fmi3Error;
    return (fmi3Status)fmu_layer_get(IN, FMU_STRING, vr, nvr, v);
}

EXPORT fmi3Status fmi3SetString(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                const fmi3String v[], size_t nv)
{
    if (!fmu_layer_allowed(IN, SET_MASK, "fmi3SetString") || !check_n(instance, nvr, nv, "fmi3SetString"))
        return fmi3Error;
    return (fmi3Status)fmu_layer_set(IN, FMU_STRING, vr, nvr, v);
}

/* Int64 = the Enumerations (FMI 3 has no other accessor for them; an Int64 variable would be
 * refused by the type check); the model's values are int32, converted here for the whole call
 * so that a rejected set changes nothing */
static int32_t *int32_buffer(fmi3Instance instance, size_t nvr, const char *f)
{
    int32_t *buf = malloc(nvr * sizeof *buf);
    if (!buf) fmu_logf(&IN->env, FMU_ERROR, FMU_LOG_ERROR, "%s: out of memory (nvr = %zu)", f, nvr);
    return buf;
}

EXPORT fmi3Status fmi3GetInt64(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                               fmi3Int64 v[], size_t nv)
{
    if (!fmu_layer_allowed(IN, GET_MASK, "fmi3GetInt64") || !check_n(instance, nvr, nv, "fmi3GetInt64"))
        return fmi3Error;
    if (nvr == 0) return fmi3OK;
    if (!vr || !v) return (fmi3Status)fmu_layer_get(IN, FMU_ENUMERATION, vr, nvr, NULL); /* logs it */
    int32_t *buf = int32_buffer(instance, nvr, "fmi3GetInt64");
    if (!buf) return fmi3Error;
    fmu_status st = fmu_layer_get(IN, FMU_ENUMERATION, vr, nvr, buf);
    if (st < FMU_ERROR)
        for (size_t i = 0; i < nvr; i++) v[i] = buf[i];
    free(buf);
    return (fmi3Status)st;
}

EXPORT fmi3Status fmi3SetInt64(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                               const fmi3Int64 v[], size_t nv)
{
    if (!fmu_layer_allowed(IN, SET_MASK, "fmi3SetInt64") || !check_n(instance, nvr, nv, "fmi3SetInt64"))
        return fmi3Error;
    if (nvr == 0) return fmi3OK;
    if (!vr || !v) return (fmi3Status)fmu_layer_set(IN, FMU_ENUMERATION, vr, nvr, NULL); /* logs it */
    int32_t *buf = int32_buffer(instance, nvr, "fmi3SetInt64");
    if (!buf) return fmi3Error;
    for (size_t i = 0; i < nvr; i++) {
        if (v[i] < INT32_MIN || v[i] > INT32_MAX) {
            fmu_logf(&IN->env, FMU_ERROR, FMU_LOG_ERROR, "fmi3SetInt64: value reference %u = %lld "
                     "is no enumeration item of this FMU (outside int32); value rejected",
                     vr[i], (long long)v[i]);
            free(buf);
            return fmi3Error;
        }
        buf[i] = (int32_t)v[i];
    }
    fmu_status st = fmu_layer_set(IN, FMU_ENUMERATION, vr, nvr, buf);
    free(buf);
    return (fmi3Status)st;
}

/* types this FMU has no variables of: any non-empty request names the first value reference */
#define NO_TYPE(fn, ctype, constness)                                                             \
    EXPORT fmi3Status fn(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,         \
                         constness ctype v[], size_t nv)                                            \
    {                                                                                              \
        (void)v; (void)nv;                                                                         \
        if (!fmu_layer_allowed(IN, FMU_ST_ANY, #fn)) return fmi3Error;                             \
        if (nvr == 0) return fmi3OK;                                                               \
        fmu_logf(&IN->env, FMU_ERROR, FMU_LOG_ERROR,                                               \
                 #fn ": value reference %u: this FMU has no variables of this type", vr ? vr[0] : 0u); \
        return fmi3Error;                                                                          \
    }
NO_TYPE(fmi3GetFloat32, fmi3Float32, )
NO_TYPE(fmi3GetInt8, fmi3Int8, )
NO_TYPE(fmi3GetUInt8, fmi3UInt8, )
NO_TYPE(fmi3GetInt16, fmi3Int16, )
NO_TYPE(fmi3GetUInt16, fmi3UInt16, )
NO_TYPE(fmi3GetUInt32, fmi3UInt32, )
NO_TYPE(fmi3GetUInt64, fmi3UInt64, )
NO_TYPE(fmi3SetFloat32, fmi3Float32, const)
NO_TYPE(fmi3SetInt8, fmi3Int8, const)
NO_TYPE(fmi3SetUInt8, fmi3UInt8, const)
NO_TYPE(fmi3SetInt16, fmi3Int16, const)
NO_TYPE(fmi3SetUInt16, fmi3UInt16, const)
NO_TYPE(fmi3SetUInt32, fmi3UInt32, const)
NO_TYPE(fmi3SetUInt64, fmi3UInt64, const)

EXPORT fmi3Status fmi3GetBinary(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                size_t sizes[], fmi3Binary v[], size_t nv)
{
    (void)vr; (void)nvr; (void)sizes; (void)v; (void)nv;
    return unsupported(instance, "fmi3GetBinary (no Binary variables)");
}
EXPORT fmi3Status fmi3SetBinary(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                const size_t sizes[], const fmi3Binary v[], size_t nv)
{
    (void)vr; (void)nvr; (void)sizes; (void)v; (void)nv;
    return unsupported(instance, "fmi3SetBinary (no Binary variables)");
}
EXPORT fmi3Status fmi3GetClock(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                               fmi3Clock v[])
{
    (void)vr; (void)nvr; (void)v;
    return unsupported(instance, "fmi3GetClock (no clocks)");
}
EXPORT fmi3Status fmi3SetClock(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                               const fmi3Clock v[])
{
    (void)vr; (void)nvr; (void)v;
    return unsupported(instance, "fmi3SetClock (no clocks)");
}

EXPORT fmi3Status fmi3GetNumberOfVariableDependencies(fmi3Instance instance, fmi3ValueReference vr,
                                                      size_t *n)
{
    (void)vr; (void)n;
    return unsupported(instance, "fmi3GetNumberOfVariableDependencies");
}
EXPORT fmi3Status fmi3GetVariableDependencies(fmi3Instance instance, fmi3ValueReference dependent,
                                              size_t eiDep[], fmi3ValueReference indep[],
                                              size_t eiIndep[], fmi3DependencyKind kinds[], size_t n)
{
    (void)dependent; (void)eiDep; (void)indep; (void)eiIndep; (void)kinds; (void)n;
    return unsupported(instance, "fmi3GetVariableDependencies");
}

#define STATE_MASK FMU_ST_ANY

EXPORT fmi3Status fmi3GetFMUState(fmi3Instance instance, fmi3FMUState *s)
{
    if (!fmu_layer_allowed(IN, STATE_MASK, "fmi3GetFMUState") || !s) return fmi3Error;
    void *b = fmu_layer_state_get(IN);
    if (!b) return fmi3Error;
    free(*s); /* re-use of an earlier state: overwrite it */
    *s = b;
    return fmi3OK;
}

EXPORT fmi3Status fmi3SetFMUState(fmi3Instance instance, fmi3FMUState s)
{
    if (!fmu_layer_allowed(IN, STATE_MASK, "fmi3SetFMUState")) return fmi3Error;
    return (fmi3Status)fmu_layer_state_set(IN, s);
}

EXPORT fmi3Status fmi3FreeFMUState(fmi3Instance instance, fmi3FMUState *s)
{
    if (!fmu_layer_allowed(IN, STATE_MASK, "fmi3FreeFMUState")) return fmi3Error;
    if (s) {
        free(*s);
        *s = NULL;
    }
    return fmi3OK;
}

EXPORT fmi3Status fmi3SerializedFMUStateSize(fmi3Instance instance, fmi3FMUState s, size_t *size)
{
    if (!fmu_layer_allowed(IN, STATE_MASK, "fmi3SerializedFMUStateSize") || !s || !size) return fmi3Error;
    *size = fmu_layer_state_size(s);
    return fmi3OK;
}

EXPORT fmi3Status fmi3SerializeFMUState(fmi3Instance instance, fmi3FMUState s, fmi3Byte bytes[],
                                        size_t size)
{
    if (!fmu_layer_allowed(IN, STATE_MASK, "fmi3SerializeFMUState")) return fmi3Error;
    if (!s || !bytes || size != fmu_layer_state_size(s)) {
        fmu_logf(&IN->env, FMU_ERROR, FMU_LOG_ERROR, "fmi3SerializeFMUState: size = %zu, expected %zu",
                 size, fmu_layer_state_size(s));
        return fmi3Error;
    }
    memcpy(bytes, s, size);
    return fmi3OK;
}

EXPORT fmi3Status fmi3DeserializeFMUState(fmi3Instance instance, const fmi3Byte bytes[], size_t size,
                                          fmi3FMUState *s)
{
    if (!fmu_layer_allowed(IN, STATE_MASK, "fmi3DeserializeFMUState") || !s) return fmi3Error;
    void *b = fmu_layer_state_deserialize(IN, bytes, size);
    if (!b) return fmi3Error;
    *s = b;
    return fmi3OK;
}

EXPORT fmi3Status fmi3GetDirectionalDerivative(fmi3Instance instance, const fmi3ValueReference u[],
                                               size_t nu, const fmi3ValueReference k[], size_t nk,
                                               const fmi3Float64 seed[], size_t ns,
                                               fmi3Float64 sens[], size_t nsens)
{
    (void)u; (void)nu; (void)k; (void)nk; (void)seed; (void)ns; (void)sens; (void)nsens;
    return unsupported(instance, "fmi3GetDirectionalDerivative");
}
EXPORT fmi3Status fmi3GetAdjointDerivative(fmi3Instance instance, const fmi3ValueReference u[],
                                           size_t nu, const fmi3ValueReference k[], size_t nk,
                                           const fmi3Float64 seed[], size_t ns, fmi3Float64 sens[],
                                           size_t nsens)
{
    (void)u; (void)nu; (void)k; (void)nk; (void)seed; (void)ns; (void)sens; (void)nsens;
    return unsupported(instance, "fmi3GetAdjointDerivative");
}

EXPORT fmi3Status fmi3EnterConfigurationMode(fmi3Instance instance)
{
    return unsupported(instance, "fmi3EnterConfigurationMode");
}
EXPORT fmi3Status fmi3ExitConfigurationMode(fmi3Instance instance)
{
    return unsupported(instance, "fmi3ExitConfigurationMode");
}

/* clocks: none */
EXPORT fmi3Status fmi3GetIntervalDecimal(fmi3Instance instance, const fmi3ValueReference vr[], size_t n,
                                         fmi3Float64 iv[], fmi3IntervalQualifier q[])
{
    (void)vr; (void)n; (void)iv; (void)q;
    return unsupported(instance, "fmi3GetIntervalDecimal");
}
EXPORT fmi3Status fmi3GetIntervalFraction(fmi3Instance instance, const fmi3ValueReference vr[], size_t n,
                                          fmi3UInt64 c[], fmi3UInt64 r[], fmi3IntervalQualifier q[])
{
    (void)vr; (void)n; (void)c; (void)r; (void)q;
    return unsupported(instance, "fmi3GetIntervalFraction");
}
EXPORT fmi3Status fmi3GetShiftDecimal(fmi3Instance instance, const fmi3ValueReference vr[], size_t n,
                                      fmi3Float64 s[])
{
    (void)vr; (void)n; (void)s;
    return unsupported(instance, "fmi3GetShiftDecimal");
}
EXPORT fmi3Status fmi3GetShiftFraction(fmi3Instance instance, const fmi3ValueReference vr[], size_t n,
                                       fmi3UInt64 c[], fmi3UInt64 r[])
{
    (void)vr; (void)n; (void)c; (void)r;
    return unsupported(instance, "fmi3GetShiftFraction");
}
EXPORT fmi3Status fmi3SetIntervalDecimal(fmi3Instance instance, const fmi3ValueReference vr[], size_t n,
                                         const fmi3Float64 iv[])
{
    (void)vr; (void)n; (void)iv;
    return unsupported(instance, "fmi3SetIntervalDecimal");
}
EXPORT fmi3Status fmi3SetIntervalFraction(fmi3Instance instance, const fmi3ValueReference vr[], size_t n,
                                          const fmi3UInt64 c[], const fmi3UInt64 r[])
{
    (void)vr; (void)n; (void)c; (void)r;
    return unsupported(instance, "fmi3SetIntervalFraction");
}
EXPORT fmi3Status fmi3SetShiftDecimal(fmi3Instance instance, const fmi3ValueReference vr[], size_t n,
                                      const fmi3Float64 s[])
{
    (void)vr; (void)n; (void)s;
    return unsupported(instance, "fmi3SetShiftDecimal");
}
EXPORT fmi3Status fmi3SetShiftFraction(fmi3Instance instance, const fmi3ValueReference vr[], size_t n,
                                       const fmi3UInt64 c[], const fmi3UInt64 r[])
{
    (void)vr; (void)n; (void)c; (void)r;
    return unsupported(instance, "fmi3SetShiftFraction");
}
EXPORT fmi3Status fmi3EvaluateDiscreteStates(fmi3Instance instance)
{
    return unsupported(instance, "fmi3EvaluateDiscreteStates");
}
EXPORT fmi3Status fmi3UpdateDiscreteStates(fmi3Instance instance, fmi3Boolean *a, fmi3Boolean *b,
                                           fmi3Boolean *c, fmi3Boolean *d, fmi3Boolean *e, fmi3Float64 *f)
{
    if (!event_mode_call(instance, 1, "fmi3UpdateDiscreteStates")) return fmi3Error;
    fmi3Boolean *flags[] = {a, b, c, d, e}; /* nothing changed, no next event */
    for (int i = 0; i < 5; i++)
        if (flags[i]) *flags[i] = fmi3False;
    if (f) *f = 0.0;
    return fmi3OK;
}

/* Model Exchange: not provided */
EXPORT fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance instance)
{
    return unsupported(instance, "fmi3EnterContinuousTimeMode");
}
EXPORT fmi3Status fmi3CompletedIntegratorStep(fmi3Instance instance, fmi3Boolean a, fmi3Boolean *b,
                                              fmi3Boolean *c)
{
    (void)a; (void)b; (void)c;
    return unsupported(instance, "fmi3CompletedIntegratorStep");
}
EXPORT fmi3Status fmi3SetTime(fmi3Instance instance, fmi3Float64 t)
{
    (void)t;
    return unsupported(instance, "fmi3SetTime");
}
EXPORT fmi3Status fmi3SetContinuousStates(fmi3Instance instance, const fmi3Float64 x[], size_t n)
{
    (void)x; (void)n;
    return unsupported(instance, "fmi3SetContinuousStates");
}
EXPORT fmi3Status fmi3GetContinuousStateDerivatives(fmi3Instance instance, fmi3Float64 d[], size_t n)
{
    (void)d; (void)n;
    return unsupported(instance, "fmi3GetContinuousStateDerivatives");
}
EXPORT fmi3Status fmi3GetEventIndicators(fmi3Instance instance, fmi3Float64 e[], size_t n)
{
    (void)e; (void)n;
    return unsupported(instance, "fmi3GetEventIndicators");
}
EXPORT fmi3Status fmi3GetContinuousStates(fmi3Instance instance, fmi3Float64 x[], size_t n)
{
    (void)x; (void)n;
    return unsupported(instance, "fmi3GetContinuousStates");
}
EXPORT fmi3Status fmi3GetNominalsOfContinuousStates(fmi3Instance instance, fmi3Float64 x[], size_t n)
{
    (void)x; (void)n;
    return unsupported(instance, "fmi3GetNominalsOfContinuousStates");
}
EXPORT fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance instance, size_t *n)
{
    (void)n;
    return unsupported(instance, "fmi3GetNumberOfEventIndicators");
}
EXPORT fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance instance, size_t *n)
{
    (void)n;
    return unsupported(instance, "fmi3GetNumberOfContinuousStates");
}

/* Co-Simulation */
EXPORT fmi3Status fmi3EnterStepMode(fmi3Instance instance)
{
    if (!event_mode_call(instance, 1, "fmi3EnterStepMode")) return fmi3Error;
    CTX->in_event_mode = 0;
    return fmi3OK;
}
EXPORT fmi3Status fmi3GetOutputDerivatives(fmi3Instance instance, const fmi3ValueReference vr[], size_t n,
                                           const fmi3Int32 orders[], fmi3Float64 v[], size_t nv)
{
    (void)vr; (void)n; (void)orders; (void)v; (void)nv;
    return unsupported(instance, "fmi3GetOutputDerivatives");
}

EXPORT fmi3Status fmi3DoStep(fmi3Instance instance, fmi3Float64 t, fmi3Float64 h,
                             fmi3Boolean noSetPrior, fmi3Boolean *eventHandlingNeeded,
                             fmi3Boolean *terminateSimulation, fmi3Boolean *earlyReturn,
                             fmi3Float64 *lastSuccessfulTime)
{
    (void)noSetPrior;
    if (!fmu_layer_allowed(IN, FMU_ST_STEP, "fmi3DoStep")) return fmi3Error;
    if (CTX->in_event_mode) {
        fmu_logf(&IN->env, FMU_ERROR, FMU_LOG_ERROR, "fmi3DoStep: in Event Mode: call fmi3EnterStepMode first");
        return fmi3Error;
    }
    fmu_status st = fmu_layer_do_step(IN, t, h, "fmi3DoStep");
    if (eventHandlingNeeded) *eventHandlingNeeded = false;
    if (terminateSimulation) *terminateSimulation = false;
    if (earlyReturn) *earlyReturn = false;
    if (lastSuccessfulTime) *lastSuccessfulTime = IN->md->get_time(IN->model);
    return (fmi3Status)st;
}

EXPORT fmi3Status fmi3ActivateModelPartition(fmi3Instance instance, fmi3ValueReference clock,
                                             fmi3Float64 t)
{
    (void)clock; (void)t;
    return unsupported(instance, "fmi3ActivateModelPartition");
}
