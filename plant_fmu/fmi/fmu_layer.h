/* fmu_layer.h: the version-independent part of the FMI layers (internal to plant_fmu/fmi/).
 * fmi2.c and fmi3.c translate the FMI calls into these; models never include this. */
#ifndef FMU_LAYER_H
#define FMU_LAYER_H

#include "fmu_model.h"

/** Instance states, as bits for the per-function allowed-state masks. */
enum {
    FMU_ST_INSTANTIATED = 1 << 0,
    FMU_ST_INIT = 1 << 1,        /* initialization mode */
    FMU_ST_STEP = 1 << 2,        /* step mode (after exitInitializationMode) */
    FMU_ST_TERMINATED = 1 << 3,
    FMU_ST_ERROR = 1 << 4,       /* a step failed: get, state restore, reset and free only */
    FMU_ST_ANY = 0x1f
};

/** Where log messages go: the importer's callback, wrapped by fmi2.c / fmi3.c. */
typedef void (*fmu_sink)(void *sink_ctx, const char *instance_name, fmu_status status,
                         const char *category, const char *message);

struct fmu_env {
    char *instance_name;
    fmu_sink sink;
    void *sink_ctx;
    int logging_on;
    int category_on[FMU_LOG_N_CATEGORIES];
};

/** One FMU instance (what fmi2Component / fmi3Instance point to). */
typedef struct {
    fmu_env env;
    const fmu_model_desc *md;
    void *model;
    int state;
    char *resource_dir;
    fmu_experiment exp;
    char **strings;      /* n_vars slots: the layer's copy of each String variable, else NULL */
    int enums_as_integer; /* FMI 2: Get/SetInteger (FMU_INTEGER) also reach Enumerations */
} fmu_instance;

/** Check token and create an instance with its model; NULL (after logging to sink) on failure. */
fmu_instance *fmu_layer_new(const char *instance_name, const char *token, const char *resource_dir,
                            fmu_sink sink, void *sink_ctx, int logging_on);
/** Free an instance and its model (NULL is fine). */
void fmu_layer_free(fmu_instance *in);
/** Log and return 0 if the instance is NULL or its state is not in mask; 1 if allowed. */
int fmu_layer_allowed(fmu_instance *in, int mask, const char *function);
/** fmiXSetDebugLogging: enable categories by name (n = 0: all). Unknown name: error. */
fmu_status fmu_layer_set_debug_logging(fmu_instance *in, int on, size_t n, const char *const cats[]);
/** Enter initialization mode with these experiment settings. */
fmu_status fmu_layer_enter_init(fmu_instance *in, const fmu_experiment *exp);
/** Exit initialization mode (model computes its consistent state). */
fmu_status fmu_layer_exit_init(fmu_instance *in);
/** One communication step, with t and h checked. */
fmu_status fmu_layer_do_step(fmu_instance *in, double t, double h, const char *function);
/** Free the model and instantiate it again (state: instantiated). */
fmu_status fmu_layer_reset(fmu_instance *in);
/** Get/set by value references with all checks (type, causality, state, finiteness; Strings:
 *  NULL, length, UTF-8). FMU_INTEGER and FMU_ENUMERATION values are int32_t[] (fmi3.c
 *  converts its Int64 for Enumerations). For FMU_STRING, values is const char *[]; got pointers stay valid
 *  until the variable is set again or the instance is reset/freed. */
fmu_status fmu_layer_get(fmu_instance *in, fmu_type type, const uint32_t vr[], size_t n, void *values);
fmu_status fmu_layer_set(fmu_instance *in, fmu_type type, const uint32_t vr[], size_t n,
                         const void *values);
/** FMU state: a malloc'ed blob (header + model buffer); NULL on failure. */
void *fmu_layer_state_get(fmu_instance *in);
/** Restore a blob made by fmu_layer_state_get or fmu_layer_state_deserialize. */
fmu_status fmu_layer_state_set(fmu_instance *in, const void *blob);
/** Size in bytes of a blob (serialized form = the blob itself). */
size_t fmu_layer_state_size(const void *blob);
/** Make a blob from serialized bytes, checking size and magic; NULL (logged) if invalid. */
void *fmu_layer_state_deserialize(fmu_instance *in, const void *bytes, size_t size);
/** Turn an FMI 2 resourceLocation URI (file:///..., file:/..., percent-encoded) into a path
 *  ending in '/'; malloc'ed, NULL if not a file URI. */
char *fmu_uri_to_path(const char *uri);

#endif
