/* The version-independent FMI layer: state machine, value-reference checks, logging,
 * FMU state blobs. No globals except constant tables. */
#include "fmu_platform.h"

#include "fmu_layer.h"

#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

const char *const fmu_log_category_names[FMU_LOG_N_CATEGORIES] = {
    "logStatusError", "logStatusWarning", "logCalls", "logEvents"};


void fmu_logf(fmu_env *env, fmu_status status, fmu_log_category cat, const char *fmt, ...)
{
    if (!env || !env->sink) return;
    int always = status >= FMU_ERROR || cat == FMU_LOG_ERROR;
    if (!always && !(env->logging_on && env->category_on[cat])) return;
    char msg[1024];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    env->sink(env->sink_ctx, env->instance_name, status, fmu_log_category_names[cat], msg);
}

const char *fmu_instance_name(const fmu_env *env) { return env ? env->instance_name : ""; }

const fmu_var_info *fmu_find_var(const fmu_model_desc *md, uint32_t vr)
{
    /* the table is sorted by vr and dense from 0 (generated), but do not rely on density */
    if (vr < md->n_vars && md->vars[vr].vr == vr) return &md->vars[vr];
    for (size_t i = 0; i < md->n_vars; i++)
        if (md->vars[i].vr == vr) return &md->vars[i];
    return NULL;
}

static char *dup_str(const char *s)
{
    if (!s) return NULL;
    size_t n = strlen(s) + 1;
    char *d = malloc(n);
    if (d) memcpy(d, s, n);
    return d;
}

/* ---- String variables: the layer's copies ---- */

/* Why s is not an acceptable String value (NULL if it is): NULL, too long, control
 * characters or invalid UTF-8 (overlong forms, surrogates and > U+10FFFF included). */
static const char *string_problem(const char *s)
{
    if (!s) return "NULL is not a String value";
    const unsigned char *p = (const unsigned char *)s;
    for (size_t n = 0; p[n];) {
        if (n >= FMU_STRING_MAX - 1) return "too long (limit: FMU_STRING_MAX - 1 = 4095 bytes)";
        unsigned c = p[n];
        if (c < 0x20 || c == 0x7f) return "contains a control character";
        int k = c < 0x80 ? 0 : c >= 0xc2 && c <= 0xdf ? 1 : (c & 0xf0) == 0xe0 ? 2
              : c >= 0xf0 && c <= 0xf4 ? 3 : -1;
        if (k < 0) return "not valid UTF-8";
        for (int j = 1; j <= k; j++) /* stops at the NUL: 0 is no continuation byte */
            if ((p[n + j] & 0xc0) != 0x80) return "not valid UTF-8";
        unsigned c1 = p[n + (k > 0)];
        if ((c == 0xe0 && c1 < 0xa0) || (c == 0xed && c1 >= 0xa0) || (c == 0xf0 && c1 < 0x90) ||
            (c == 0xf4 && c1 >= 0x90))
            return "not valid UTF-8";
        n += (size_t)k + 1;
    }
    return NULL;
}

/* s quoted for a log message: printable ASCII as is, other bytes as \xNN, cut at ~120 chars */
static void quote_string(char *dst, size_t size, const char *s)
{
    if (!s) {
        snprintf(dst, size, "NULL");
        return;
    }
    size_t k = 0;
    dst[k++] = '"';
    for (const unsigned char *p = (const unsigned char *)s; *p && k + 8 < size; p++) {
        if (k > 120) {
            k += (size_t)snprintf(dst + k, size - k, "...");
            break;
        }
        if (*p >= 0x20 && *p < 0x7f && *p != '"' && *p != '\\') dst[k++] = (char)*p;
        else k += (size_t)snprintf(dst + k, size - k, "\\x%02x", *p);
    }
    dst[k++] = '"';
    dst[k] = '\0';
}

/* Copy every String start value and hand it to the model; 0 (logged) on failure. */
static int strings_init(fmu_instance *in)
{
    const fmu_model_desc *md = in->md;
    for (size_t i = 0; i < md->n_vars; i++) {
        const fmu_var_info *v = &md->vars[i];
        if (v->type != FMU_STRING) continue;
        const char *start = v->string_start ? v->string_start : "";
        const char *why = string_problem(start);
        if (!md->set_string || why) {
            fmu_logf(&in->env, FMU_ERROR, FMU_LOG_ERROR, "instantiate: String variable %s: %s",
                     v->name, why ? why : "the model has no set_string callback");
            return 0;
        }
        if (!in->strings && !(in->strings = calloc(md->n_vars, sizeof *in->strings))) return 0;
        if (!(in->strings[i] = dup_str(start))) return 0;
        if (md->set_string(in->model, v->vr, in->strings[i]) >= FMU_ERROR) return 0;
    }
    return 1;
}

static void strings_free(fmu_instance *in)
{
    if (!in->strings) return;
    for (size_t i = 0; i < in->md->n_vars; i++) free(in->strings[i]);
    free(in->strings);
    in->strings = NULL;
}

/* Store a copy of an already checked value once the model accepted it. */
static fmu_status set_string(fmu_instance *in, const fmu_var_info *v, const char *value)
{
    size_t i = (size_t)(v - in->md->vars);
    char *copy = dup_str(value);
    if (!copy) {
        fmu_logf(&in->env, FMU_ERROR, FMU_LOG_ERROR, "Set: %s: out of memory", v->name);
        return FMU_ERROR;
    }
    fmu_status st = in->md->set_string(in->model, v->vr, copy);
    if (st >= FMU_ERROR) {
        free(copy);
        return st;
    }
    free(in->strings[i]);
    in->strings[i] = copy;
    return st;
}

fmu_instance *fmu_layer_new(const char *name, const char *token, const char *resource_dir,
                            fmu_sink sink, void *sink_ctx, int logging_on)
{
    const fmu_model_desc *md = &FMU_MODEL;
    fmu_env tmp = {.instance_name = (char *)(name ? name : "?"), .sink = sink,
                   .sink_ctx = sink_ctx, .logging_on = logging_on};
    if (md->api_version != FMU_MODEL_API_VERSION) {
        fmu_logf(&tmp, FMU_ERROR, FMU_LOG_ERROR, "model built for fmu_model.h version %d, layer is %d",
                 md->api_version, FMU_MODEL_API_VERSION);
        return NULL;
    }
    if (!name || !*name) {
        fmu_logf(&tmp, FMU_ERROR, FMU_LOG_ERROR, "instantiate: instanceName is NULL or empty");
        return NULL;
    }
    if (!token || strcmp(token, md->instantiation_token) != 0) {
        fmu_logf(&tmp, FMU_ERROR, FMU_LOG_ERROR,
                 "instantiate: GUID/instantiationToken \"%s\" does not match this FMU's \"%s\"",
                 token ? token : "(null)", md->instantiation_token);
        return NULL;
    }
    fmu_instance *in = calloc(1, sizeof *in);
    if (!in) return NULL;
    in->env = tmp;
    in->env.instance_name = dup_str(name);
    in->resource_dir = dup_str(resource_dir);
    for (int c = 0; c < FMU_LOG_N_CATEGORIES; c++) in->env.category_on[c] = 1;
    in->md = md;
    in->exp.start_time = 0.0;
    in->model = md->instantiate(&in->env, in->resource_dir);
    if (!in->model || !in->env.instance_name) {
        fmu_logf(&in->env, FMU_ERROR, FMU_LOG_ERROR, "instantiate: model could not be created");
        fmu_layer_free(in);
        return NULL;
    }
    if (!strings_init(in)) {
        fmu_layer_free(in);
        return NULL;
    }
    in->state = FMU_ST_INSTANTIATED;
    fmu_logf(&in->env, FMU_OK, FMU_LOG_CALLS, "instantiated %s", md->model_identifier);
    return in;
}

void fmu_layer_free(fmu_instance *in)
{
    if (!in) return;
    if (in->model) in->md->free_instance(in->model);
    strings_free(in);
    free(in->env.instance_name);
    free(in->resource_dir);
    free(in);
}

static const char *state_name(int st)
{
    switch (st) {
    case FMU_ST_INSTANTIATED: return "instantiated";
    case FMU_ST_INIT: return "initialization mode";
    case FMU_ST_STEP: return "step mode";
    case FMU_ST_TERMINATED: return "terminated";
    case FMU_ST_ERROR: return "error (after a failed step)";
    }
    return "unknown";
}

int fmu_layer_allowed(fmu_instance *in, int mask, const char *function)
{
    if (!in) return 0;
    if (!(in->state & mask)) {
        fmu_logf(&in->env, FMU_ERROR, FMU_LOG_ERROR, "%s: not allowed in state %s", function,
                 state_name(in->state));
        return 0;
    }
    /* tested here: a varargs call that returns at once still costs ~30 instructions, 3 per step */
    if (in->env.logging_on && in->env.category_on[FMU_LOG_CALLS])
        fmu_logf(&in->env, FMU_OK, FMU_LOG_CALLS, "%s", function);
    return 1;
}

fmu_status fmu_layer_set_debug_logging(fmu_instance *in, int on, size_t n, const char *const cats[])
{
    if (n == 0) {
        in->env.logging_on = on;
        for (int c = 0; c < FMU_LOG_N_CATEGORIES; c++) in->env.category_on[c] = 1;
        return FMU_OK;
    }
    if (!cats) {
        fmu_logf(&in->env, FMU_ERROR, FMU_LOG_ERROR, "SetDebugLogging: nCategories = %zu but categories is NULL", n);
        return FMU_ERROR;
    }
    int sel[FMU_LOG_N_CATEGORIES] = {0};
    for (size_t i = 0; i < n; i++) {
        int found = -1;
        for (int c = 0; c < FMU_LOG_N_CATEGORIES; c++)
            if (cats[i] && strcmp(cats[i], fmu_log_category_names[c]) == 0) found = c;
        if (found < 0) {
            fmu_logf(&in->env, FMU_ERROR, FMU_LOG_ERROR,
                     "SetDebugLogging: unknown log category \"%s\" (declared: logStatusError, "
                     "logStatusWarning, logCalls, logEvents)", cats[i] ? cats[i] : "(null)");
            return FMU_ERROR;
        }
        sel[found] = 1;
    }
    in->env.logging_on = on || in->env.logging_on;
    for (int c = 0; c < FMU_LOG_N_CATEGORIES; c++)
        if (sel[c]) in->env.category_on[c] = on;
    return FMU_OK;
}

fmu_status fmu_layer_enter_init(fmu_instance *in, const fmu_experiment *exp)
{
    if (!isfinite(exp->start_time) || (exp->stop_time_defined && !(exp->stop_time >= exp->start_time))
        || (exp->tolerance_defined && !(exp->tolerance > 0.0))) {
        fmu_logf(&in->env, FMU_ERROR, FMU_LOG_ERROR,
                 "EnterInitializationMode: invalid experiment startTime = %g, stopTime = %g, tolerance = %g",
                 exp->start_time, exp->stop_time, exp->tolerance);
        return FMU_ERROR;
    }
    in->exp = *exp;
    fmu_status st = in->md->enter_init(in->model, exp);
    if (st <= FMU_WARNING) in->state = FMU_ST_INIT;
    return st;
}

fmu_status fmu_layer_exit_init(fmu_instance *in)
{
    fmu_status st = in->md->exit_init(in->model);
    if (st <= FMU_WARNING) in->state = FMU_ST_STEP;
    return st;
}

fmu_status fmu_layer_do_step(fmu_instance *in, double t, double h, const char *function)
{
    if (!isfinite(h) || h <= 0.0) {
        fmu_logf(&in->env, FMU_ERROR, FMU_LOG_ERROR,
                 "%s: communicationStepSize = %g must be a finite number > 0", function, h);
        return FMU_ERROR;
    }
    double now = in->md->get_time(in->model);
    if (!isfinite(t) || fabs(t - now) > 1e-9 * (1.0 + fabs(now))) {
        fmu_logf(&in->env, FMU_ERROR, FMU_LOG_ERROR,
                 "%s: currentCommunicationPoint = %.17g differs from the FMU's time %.17g", function,
                 t, now);
        return FMU_ERROR;
    }
    /* FMI 2 (fmi2SetupExperiment) and FMI 3 (fmi3EnterInitializationMode): computing past a
     * defined stopTime must return an error; a rounding excess of the step sum is tolerated */
    const double stop = in->exp.stop_time;
    if (in->exp.stop_time_defined && now + h > stop + 1e-9 * (1.0 + fabs(stop))) {
        fmu_logf(&in->env, FMU_ERROR, FMU_LOG_ERROR,
                 "%s: currentCommunicationPoint + communicationStepSize = %.17g passes the stopTime "
                 "%.17g the importer defined; the step is not taken", function, now + h, stop);
        return FMU_ERROR;
    }
    fmu_status st = in->md->do_step(in->model, now, h);
    if (st >= FMU_ERROR) in->state = FMU_ST_ERROR;
    return st;
}

fmu_status fmu_layer_reset(fmu_instance *in)
{
    in->md->free_instance(in->model);
    strings_free(in);
    in->model = in->md->instantiate(&in->env, in->resource_dir);
    if (!in->model || !strings_init(in)) {
        fmu_logf(&in->env, FMU_FATAL, FMU_LOG_ERROR, "Reset: model could not be re-created");
        in->state = FMU_ST_ERROR;
        return FMU_FATAL;
    }
    in->state = FMU_ST_INSTANTIATED;
    in->exp = (fmu_experiment){.start_time = 0.0}; /* as after instantiate: no SetupExperiment yet */
    return FMU_OK;
}

static const char *const type_names[] = {"Real/Float64", "Integer/Int32", "Boolean", "String",
                                         "Enumeration"};

static const fmu_var_info *check_var(fmu_instance *in, fmu_type type, uint32_t vr, const char *what)
{
    const fmu_var_info *v = fmu_find_var(in->md, vr);
    if (!v) {
        fmu_logf(&in->env, FMU_ERROR, FMU_LOG_ERROR, "%s %s: unknown value reference %u", what,
                 type_names[type], vr);
        return NULL;
    }
    if (v->type != type && !(type == FMU_INTEGER && v->type == FMU_ENUMERATION && in->enums_as_integer)) {
        fmu_logf(&in->env, FMU_ERROR, FMU_LOG_ERROR, "%s %s: value reference %u (%s) is of type %s",
                 what, type_names[type], vr, v->name, type_names[v->type]);
        return NULL;
    }
    return v;
}

/* 1 if every vr is a known Real variable other than the independent one: the model's get_reals
 * may take the whole call (otherwise the value-by-value loop runs and names any bad vr). */
static int reals_in_one_call(const fmu_instance *in, const uint32_t vr[], size_t n)
{
    for (size_t i = 0; i < n; i++) {
        const fmu_var_info *v = fmu_find_var(in->md, vr[i]);
        if (!v || v->type != FMU_REAL || v->causality == FMU_INDEPENDENT) return 0;
    }
    return 1;
}

fmu_status fmu_layer_get(fmu_instance *in, fmu_type type, const uint32_t vr[], size_t n, void *values)
{
    if (n > 0 && (!vr || !values)) {
        fmu_logf(&in->env, FMU_ERROR, FMU_LOG_ERROR, "Get%s: NULL array with nvr = %zu",
                 type_names[type], n);
        return FMU_ERROR;
    }
    if (type == FMU_REAL && in->md->get_reals && reals_in_one_call(in, vr, n))
        return in->md->get_reals(in->model, vr, n, values);
    fmu_status worst = FMU_OK;
    for (size_t i = 0; i < n; i++) {
        const fmu_var_info *v = check_var(in, type, vr[i], "Get");
        if (!v) return FMU_ERROR;
        fmu_status st = FMU_ERROR;
        if (v->causality == FMU_INDEPENDENT) {
            ((double *)values)[i] = in->md->get_time(in->model);
            st = FMU_OK;
        } else if (type == FMU_REAL && in->md->get_real) {
            st = in->md->get_real(in->model, vr[i], &((double *)values)[i]);
        } else if ((type == FMU_INTEGER || type == FMU_ENUMERATION) && in->md->get_integer) {
            st = in->md->get_integer(in->model, vr[i], &((int32_t *)values)[i]);
        } else if (type == FMU_BOOLEAN && in->md->get_boolean) {
            st = in->md->get_boolean(in->model, vr[i], &((int *)values)[i]);
        } else if (type == FMU_STRING) {
            const char **out = &((const char **)values)[i];
            if (in->md->get_string) {
                st = in->md->get_string(in->model, vr[i], out);
            } else {
                *out = in->strings ? in->strings[v - in->md->vars] : ""; /* NULL after a failed reset */
                st = FMU_OK;
            }
        } else {
            fmu_logf(&in->env, FMU_ERROR, FMU_LOG_ERROR, "Get %s: the model has no getter for vr %u",
                     type_names[type], vr[i]);
        }
        if (st > worst) worst = st;
        if (st >= FMU_ERROR) return st;
    }
    return worst;
}

fmu_status fmu_layer_set(fmu_instance *in, fmu_type type, const uint32_t vr[], size_t n,
                         const void *values)
{
    if (n > 0 && (!vr || !values)) {
        fmu_logf(&in->env, FMU_ERROR, FMU_LOG_ERROR, "Set%s: NULL array with nvr = %zu",
                 type_names[type], n);
        return FMU_ERROR;
    }
    /* check everything first, so that a rejected call changes nothing */
    for (size_t i = 0; i < n; i++) {
        const fmu_var_info *v = check_var(in, type, vr[i], "Set");
        if (!v) return FMU_ERROR;
        int ok;
        if (v->causality == FMU_INPUT) ok = 1;
        else if (v->causality == FMU_PARAMETER && v->variability == FMU_TUNABLE) ok = 1;
        else if (v->causality == FMU_PARAMETER && v->variability == FMU_FIXED)
            ok = in->state & (FMU_ST_INSTANTIATED | FMU_ST_INIT);
        else ok = 0;
        if (!ok) {
            fmu_logf(&in->env, FMU_ERROR, FMU_LOG_ERROR,
                     "Set: variable %s (vr %u) cannot be set in state %s (only inputs, and fixed "
                     "parameters before exitInitializationMode)", v->name, vr[i], state_name(in->state));
            return FMU_ERROR;
        }
        if (type == FMU_REAL && !isfinite(((const double *)values)[i])) {
            fmu_logf(&in->env, FMU_ERROR, FMU_LOG_ERROR, "Set: %s = %g is not a finite number; "
                     "value rejected, previous value kept", v->name, ((const double *)values)[i]);
            return FMU_ERROR;
        }
        const char *why;
        if (type == FMU_STRING && (why = string_problem(((const char *const *)values)[i]))) {
            char q[160];
            quote_string(q, sizeof q, ((const char *const *)values)[i]);
            fmu_logf(&in->env, FMU_ERROR, FMU_LOG_ERROR, "Set: %s (vr %u) = %s: %s; value "
                     "rejected, previous value kept", v->name, vr[i], q, why);
            return FMU_ERROR;
        }
    }
    fmu_status worst = FMU_OK;
    for (size_t i = 0; i < n; i++) {
        fmu_status st = FMU_ERROR;
        if (type == FMU_STRING)
            st = set_string(in, fmu_find_var(in->md, vr[i]), ((const char *const *)values)[i]);
        else if (type == FMU_REAL && in->md->set_real)
            st = in->md->set_real(in->model, vr[i], ((const double *)values)[i]);
        else if ((type == FMU_INTEGER || type == FMU_ENUMERATION) && in->md->set_integer)
            st = in->md->set_integer(in->model, vr[i], ((const int32_t *)values)[i]);
        else if (type == FMU_BOOLEAN && in->md->set_boolean)
            st = in->md->set_boolean(in->model, vr[i], ((const int *)values)[i]);
        else
            fmu_logf(&in->env, FMU_ERROR, FMU_LOG_ERROR, "Set %s: the model has no setter for vr %u",
                     type_names[type], vr[i]);
        if (st > worst) worst = st;
        if (st >= FMU_ERROR) return st;
    }
    return worst;
}

/* A state blob: this header, then the model's buffer. */
typedef struct {
    uint64_t magic;
    uint64_t size;       /* whole blob, bytes */
    int64_t layer_state; /* instance state when saved */
    uint64_t reserved;
} blob_header;
#define BLOB_MAGIC 0x46425354415445ull /* "FBSTATE" */

void *fmu_layer_state_get(fmu_instance *in)
{
    size_t ms = in->md->state_size(in->model);
    blob_header *b = malloc(sizeof *b + ms);
    if (!b) {
        fmu_logf(&in->env, FMU_ERROR, FMU_LOG_ERROR, "GetFMUstate: out of memory (%zu bytes)", ms);
        return NULL;
    }
    b->magic = BLOB_MAGIC;
    b->size = sizeof *b + ms;
    b->layer_state = in->state;
    b->reserved = 0;
    if (in->md->state_save(in->model, b + 1) != FMU_OK) {
        free(b);
        return NULL;
    }
    return b;
}

fmu_status fmu_layer_state_set(fmu_instance *in, const void *blob)
{
    const blob_header *b = blob;
    size_t ms = in->md->state_size(in->model);
    if (!b || b->magic != BLOB_MAGIC || b->size != sizeof *b + ms) {
        fmu_logf(&in->env, FMU_ERROR, FMU_LOG_ERROR, "SetFMUstate: not a state of this FMU");
        return FMU_ERROR;
    }
    fmu_status st = in->md->state_restore(in->model, b + 1);
    if (st <= FMU_WARNING) in->state = (int)b->layer_state;
    return st;
}

size_t fmu_layer_state_size(const void *blob) { return blob ? ((const blob_header *)blob)->size : 0; }

void *fmu_layer_state_deserialize(fmu_instance *in, const void *bytes, size_t size)
{
    blob_header h;
    size_t ms = in->md->state_size(in->model);
    if (!bytes || size < sizeof h) {
        fmu_logf(&in->env, FMU_ERROR, FMU_LOG_ERROR, "DeSerializeFMUstate: size = %zu is too small", size);
        return NULL;
    }
    memcpy(&h, bytes, sizeof h);
    int st_ok = h.layer_state == FMU_ST_INSTANTIATED || h.layer_state == FMU_ST_INIT ||
                h.layer_state == FMU_ST_STEP || h.layer_state == FMU_ST_TERMINATED;
    if (h.magic != BLOB_MAGIC || h.size != size || size != sizeof h + ms || !st_ok) {
        fmu_logf(&in->env, FMU_ERROR, FMU_LOG_ERROR,
                 "DeSerializeFMUstate: %zu bytes are not a serialized state of this FMU "
                 "(expected %zu bytes with the FiveBar state header)", size, sizeof h + ms);
        return NULL;
    }
    void *b = malloc(size);
    if (b) memcpy(b, bytes, size);
    return b;
}

static int hexval(char c)
{
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
}

/* file URI -> path; as_dir: the resources folder (always ends in '/'), else a file */
static char *uri_decode(const char *uri, int as_dir)
{
    if (!uri || strncmp(uri, "file:", 5) != 0) return NULL;
    const char *p = uri + 5;
    if (strncmp(p, "///", 3) == 0) p += 2;          /* file:///path */
    else if (strncmp(p, "//localhost/", 12) == 0) p += 11;
    else if (strncmp(p, "//", 2) == 0) return NULL;  /* remote host */
    size_t n = strlen(p);
    char *out = malloc(n + 2);
    if (!out) return NULL;
    size_t k = 0;
    int nul = 0;
    for (size_t i = 0; i < n; i++) {
        int a, b;
        if (p[i] == '%' && i + 2 <= n && (a = hexval(p[i + 1])) >= 0 && (b = hexval(p[i + 2])) >= 0) {
            out[k++] = (char)(a * 16 + b);
            nul |= a == 0 && b == 0;
            i += 2;
        } else {
            out[k++] = p[i];
        }
    }
    if (!as_dir && (k == 0 || nul)) {
        free(out);
        return NULL;
    }
#ifdef _WIN32
    /* file:///C:/dir -> C:/dir (the drive letter follows the URI's root slash) */
    if (k >= 3 && out[0] == '/' && isalpha((unsigned char)out[1]) && out[2] == ':') {
        memmove(out, out + 1, k - 1);
        k--;
    }
    if (as_dir && (k == 0 || (out[k - 1] != '/' && out[k - 1] != '\\'))) out[k++] = '/';
#else
    if (as_dir && (k == 0 || out[k - 1] != '/')) out[k++] = '/';
#endif
    out[k] = '\0';
    return out;
}

int fmu_path_is_absolute(const char *path)
{
    if (!path || !*path) return 0;
#ifdef _WIN32
    /* C:\x, C:/x, \\server\share, //server/share; \x and /x (root of the current drive) too */
    if (isalpha((unsigned char)path[0]) && path[1] == ':' && (path[2] == '\\' || path[2] == '/'))
        return 1;
    return path[0] == '\\' || path[0] == '/';
#else
    return path[0] == '/';
#endif
}

char *fmu_uri_to_path(const char *uri) { return uri_decode(uri, 1); }

char *fmu_file_uri_to_path(const char *uri) { return uri_decode(uri, 0); }
