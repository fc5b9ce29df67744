/* Unit test of the FMI layers' String variables (fmu_model.h set_string, fmi2/fmi3
 * Get/SetString) on a tiny in-process model, plus fmu_file_uri_to_path. Both layers are
 * linked: their fmi2* and fmi3* functions share one fmu_layer.c. */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"
#include "fmi3Functions.h"
#include "fmu_model.h"

enum { VR_FILE = 1, VR_X = 2, VR_LEN = 3, VR_TAG = 4 };
#define TOKEN "{strings-test}"

static const fmu_var_info VARS[] = {
    {0u, "time", FMU_REAL, FMU_INDEPENDENT, FMU_CONTINUOUS, NULL},
    {1u, "file", FMU_STRING, FMU_PARAMETER, FMU_FIXED, "default.csv"},
    {2u, "x", FMU_REAL, FMU_PARAMETER, FMU_FIXED, NULL},
    {3u, "len", FMU_INTEGER, FMU_OUTPUT, FMU_DISCRETE, NULL},
    {4u, "tag", FMU_STRING, FMU_PARAMETER, FMU_FIXED, ""},
};

typedef struct {
    fmu_env *env;
    const char *file, *tag; /* the layer's copies */
    double x, t;
} model;

static void *instantiate(fmu_env *env, const char *res)
{
    (void)res;
    model *m = calloc(1, sizeof *m);
    if (m) m->env = env;
    return m;
}
static void free_instance(void *m) { free(m); }
static fmu_status enter_init(void *m, const fmu_experiment *e)
{
    ((model *)m)->t = e->start_time;
    return FMU_OK;
}
static fmu_status exit_init(void *m) { (void)m; return FMU_OK; }
static fmu_status do_step(void *m, double t, double h)
{
    ((model *)m)->t = t + h;
    return FMU_OK;
}
static double get_time(void *m) { return ((model *)m)->t; }
static fmu_status get_real(void *m, uint32_t vr, double *v)
{
    (void)vr;
    *v = ((model *)m)->x;
    return FMU_OK;
}
static fmu_status set_real(void *m, uint32_t vr, double v)
{
    (void)vr;
    ((model *)m)->x = v;
    return FMU_OK;
}
static fmu_status get_integer(void *m, uint32_t vr, int32_t *v)
{
    (void)vr;
    *v = (int32_t)strlen(((model *)m)->file); /* what the MODEL sees */
    return FMU_OK;
}
static fmu_status set_string(void *mv, uint32_t vr, const char *v)
{
    model *m = mv;
    if (strcmp(v, "reject-me") == 0) {
        fmu_logf(m->env, FMU_ERROR, FMU_LOG_ERROR, "model rejects %s", v);
        return FMU_ERROR;
    }
    if (vr == VR_FILE) m->file = v;
    else m->tag = v;
    return FMU_OK;
}
static size_t state_size(void *m) { (void)m; return sizeof(double); }
static fmu_status state_save(void *m, void *b)
{
    memcpy(b, &((model *)m)->t, sizeof(double));
    return FMU_OK;
}
static fmu_status state_restore(void *m, const void *b)
{
    memcpy(&((model *)m)->t, b, sizeof(double));
    return FMU_OK;
}

const fmu_model_desc FMU_MODEL = {
    .api_version = FMU_MODEL_API_VERSION, .model_identifier = "Strings",
    .instantiation_token = TOKEN, .vars = VARS, .n_vars = sizeof VARS / sizeof VARS[0],
    .instantiate = instantiate, .free_instance = free_instance, .enter_init = enter_init,
    .exit_init = exit_init, .do_step = do_step, .get_time = get_time, .get_real = get_real,
    .set_real = set_real, .get_integer = get_integer, .state_size = state_size,
    .state_save = state_save, .state_restore = state_restore, .set_string = set_string,
};

/* ---- checks ---- */
static int failures;
static char last_msg[2048];
#define CHECK(c)                                                                    \
    do {                                                                            \
        if (!(c)) {                                                                 \
            fprintf(stderr, "%s:%d: FAILED: %s (last log: %s)\n", __FILE__, __LINE__, #c, \
                    last_msg);                                                      \
            failures++;                                                             \
        }                                                                           \
    } while (0)

static void logger3(fmi3InstanceEnvironment env, fmi3Status st, fmi3String cat, fmi3String msg)
{
    (void)env; (void)st; (void)cat;
    snprintf(last_msg, sizeof last_msg, "%s", msg);
}

static void logger2(fmi2ComponentEnvironment env, fmi2String name, fmi2Status st, fmi2String cat,
                 fmi2String fmt, ...)
{
    (void)env; (void)name; (void)st; (void)cat;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(last_msg, sizeof last_msg, fmt, ap);
    va_end(ap);
}

static int logged(const char *a, const char *b)
{
    return strstr(last_msg, a) && (!b || strstr(last_msg, b));
}

/* The same scenario through either API: get/set/len/reset/enter/exit as function pointers. */
typedef struct {
    void *(*make)(void);
    int (*get)(void *c, uint32_t vr, const char **v);
    int (*set)(void *c, const uint32_t *vr, size_t n, const char *const *v);
    int (*len)(void *c);
    int (*reset)(void *c);
    int (*enter)(void *c);
    int (*exit)(void *c);
    void (*free)(void *c);
    const char *name;
} api;

static void *make3(void)
{
    return fmi3InstantiateCoSimulation("s3", TOKEN, NULL, 0, 0, 0, 0, NULL, 0, NULL, logger3, NULL);
}
static int get3(void *c, uint32_t vr, const char **v) { return fmi3GetString(c, &vr, 1, v, 1); }
static int set3(void *c, const uint32_t *vr, size_t n, const char *const *v)
{
    return fmi3SetString(c, vr, n, v, n);
}
static int len3(void *c)
{
    uint32_t vr = VR_LEN;
    int32_t v = -1;
    return fmi3GetInt32(c, &vr, 1, &v, 1) == fmi3OK ? v : -1;
}
static int reset3(void *c) { return fmi3Reset(c); }
static int enter3(void *c) { return fmi3EnterInitializationMode(c, 0, 0.0, 0.0, 0, 0.0); }
static int exit3(void *c) { return fmi3ExitInitializationMode(c); }
static void free3(void *c) { fmi3FreeInstance(c); }

static fmi2CallbackFunctions cb2 = {logger2, calloc, free, NULL, NULL};
static void *make2(void)
{
    return fmi2Instantiate("s2", fmi2CoSimulation, TOKEN, NULL, &cb2, 0, 0);
}
static int get2(void *c, uint32_t vr, const char **v) { return fmi2GetString(c, &vr, 1, v); }
static int set2(void *c, const uint32_t *vr, size_t n, const char *const *v)
{
    return fmi2SetString(c, vr, n, v);
}
static int len2(void *c)
{
    uint32_t vr = VR_LEN;
    int v = -1;
    return fmi2GetInteger(c, &vr, 1, &v) == fmi2OK ? v : -1;
}
static int reset2(void *c) { return fmi2Reset(c); }
static int enter2(void *c) { return fmi2EnterInitializationMode(c); }
static int exit2(void *c) { return fmi2ExitInitializationMode(c); }
static void free2(void *c) { fmi2FreeInstance(c); }

static void scenario(const api *a)
{
    fprintf(stderr, "-- %s\n", a->name);
    void *c = a->make();
    CHECK(c != NULL);
    if (!c) return;
    const char *v = NULL;
    const uint32_t file = VR_FILE, both[2] = {VR_FILE, VR_TAG};
    CHECK(a->get(c, VR_FILE, &v) == 0 && v && strcmp(v, "default.csv") == 0);
    CHECK(a->get(c, VR_TAG, &v) == 0 && v && strcmp(v, "") == 0);
    CHECK(a->len(c) == 11);

    /* the layer copies: changing the caller's buffer afterwards changes nothing */
    char buf[64] = "other/path.csv";
    const char *pv = buf;
    CHECK(a->set(c, &file, 1, &pv) == 0);
    strcpy(buf, "XXXX");
    CHECK(a->get(c, VR_FILE, &v) == 0 && strcmp(v, "other/path.csv") == 0 && v != buf);
    CHECK(a->len(c) == 14);
    const char *utf8 = "caf\xc3\xa9/\xe2\x82\xac.csv"; /* valid UTF-8 is accepted */
    CHECK(a->set(c, &file, 1, &utf8) == 0);
    CHECK(a->set(c, &file, 1, (const char *const[]){"other/path.csv"}) == 0);

    /* rejected values name the variable and the value, and keep the previous one */
    const char *null = NULL;
    CHECK(a->set(c, &file, 1, &null) != 0 && logged("file", "NULL"));
    char *longs = malloc(FMU_STRING_MAX + 10);
    memset(longs, 'a', FMU_STRING_MAX + 9);
    longs[FMU_STRING_MAX + 9] = '\0';
    const char *lp = longs;
    CHECK(a->set(c, &file, 1, &lp) != 0 && logged("file", "too long") && logged("\"aaaa", NULL));
    longs[FMU_STRING_MAX - 1] = '\0'; /* the longest accepted value */
    CHECK(a->set(c, &file, 1, &lp) == 0 && a->len(c) == FMU_STRING_MAX - 1);
    free(longs);
    CHECK(a->set(c, &file, 1, (const char *const[]){"other/path.csv"}) == 0);
    const char *bad[] = {"bad\xff.csv", "bad\xc0\xaf", "a\nb", "\xed\xa0\x80", "trunc\xe2\x82"};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++)
        CHECK(a->set(c, &file, 1, &bad[i]) != 0 && logged("file", "\\x"));
    CHECK(a->get(c, VR_FILE, &v) == 0 && strcmp(v, "other/path.csv") == 0);
    /* one bad value in a multi-set: nothing changes */
    CHECK(a->set(c, both, 2, (const char *const[]){"new.csv", NULL}) != 0 && logged("tag", "NULL"));
    CHECK(a->get(c, VR_FILE, &v) == 0 && strcmp(v, "other/path.csv") == 0);
    /* the model's own refusal keeps the previous value too */
    CHECK(a->set(c, &file, 1, (const char *const[]){"reject-me"}) != 0 && logged("reject-me", NULL));
    CHECK(a->get(c, VR_FILE, &v) == 0 && strcmp(v, "other/path.csv") == 0 && a->len(c) == 14);
    /* wrong type / unknown vr */
    CHECK(a->get(c, VR_X, &v) != 0 && logged("x", "Real"));
    CHECK(a->get(c, 99, &v) != 0 && logged("99", NULL));
    CHECK(a->set(c, both, 2, (const char *const[]){"f.csv", "t"}) == 0);
    CHECK(a->get(c, VR_TAG, &v) == 0 && strcmp(v, "t") == 0);

    /* state rules: a fixed parameter is settable in initialization mode, not after it */
    CHECK(a->enter(c) == 0);
    CHECK(a->set(c, &file, 1, (const char *const[]){"init.csv"}) == 0);
    CHECK(a->exit(c) == 0);
    CHECK(a->set(c, &file, 1, (const char *const[]){"late.csv"}) != 0 && logged("file", "step mode"));
    CHECK(a->get(c, VR_FILE, &v) == 0 && strcmp(v, "init.csv") == 0);

    /* reset: start values again */
    CHECK(a->reset(c) == 0);
    CHECK(a->get(c, VR_FILE, &v) == 0 && strcmp(v, "default.csv") == 0 && a->len(c) == 11);
    CHECK(a->get(c, VR_TAG, &v) == 0 && strcmp(v, "") == 0);
    a->free(c);
}

static void uri_tests(void)
{
    struct { const char *uri, *path; } cases[] = {
        {"file:///tmp/a%20b.csv", "/tmp/a b.csv"}, {"file://localhost/x.csv", "/x.csv"},
        {"file:/abs/y.csv", "/abs/y.csv"}, {"file://remote/x.csv", NULL}, {"http://x/y", NULL},
        {"file:///a%00b", NULL}, {"file:", NULL}, {"/plain/path", NULL},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        char *p = fmu_file_uri_to_path(cases[i].uri);
        int ok = cases[i].path ? p && strcmp(p, cases[i].path) == 0 : p == NULL;
        if (!ok) fprintf(stderr, "uri %s -> %s\n", cases[i].uri, p ? p : "NULL");
        CHECK(ok);
        free(p);
    }
}

int main(void)
{
    const api a3 = {make3, get3, set3, len3, reset3, enter3, exit3, free3, "FMI 3"};
    const api a2 = {make2, get2, set2, len2, reset2, enter2, exit2, free2, "FMI 2"};
    scenario(&a3);
    scenario(&a2);
    /* FMI 3 only: nValues must match */
    fmi3Instance c = make3();
    const char *vals[2];
    uint32_t vr = VR_FILE;
    CHECK(fmi3GetString(c, &vr, 1, vals, 2) != fmi3OK && logged("nValues", NULL));
    fmi3FreeInstance(c);
    uri_tests();
    if (failures) fprintf(stderr, "%d check(s) failed\n", failures);
    else fprintf(stderr, "all String layer checks passed\n");
    return failures != 0;
}
