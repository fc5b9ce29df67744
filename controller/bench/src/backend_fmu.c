/* The plant FMU backend (FMI 2.0 Co-Simulation) loaded in-process: unzip with
 * libzip, model description with libxml2, dlopen (see bench_backend.h). */
#define _GNU_SOURCE
#include <ctype.h>
#include <dlfcn.h>
#include <errno.h>
#include <ftw.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <libxml/parser.h>
#include <libxml/tree.h>
#include <zip.h>

#include "fmi2Functions.h"

#include "bench_backend.h"

#define MAX_DELAY 101

/* Contract variables (ARCHITECTURE.md) read every cycle, in this order; tauActed: the torque
 * that acted over the step just taken (no dependency on the next input). */
enum { V_Q1, V_Q2, V_QD1, V_QD2, V_PHI1, V_PHI2, V_X, V_Y, V_KAPPA, V_TA1, V_TA2, N_OUT };
static const char *const out_names[N_OUT] = {"q[1]", "q[2]", "qd[1]", "qd[2]", "phi[1]",
                                             "phi[2]", "ee.x", "ee.y", "kappa", "tauActed[1]",
                                             "tauActed[2]"};

typedef struct {
    bench_backend base;
    char dir[64];
    void *so;
    fmi2Component c;
    fmi2CallbackFunctions cb;
    fmi2SetRealTYPE *setReal;
    fmi2GetRealTYPE *getReal;
    fmi2SetIntegerTYPE *setInteger;
    fmi2DoStepTYPE *doStep;
    fmi2TerminateTYPE *terminate;
    fmi2FreeInstanceTYPE *freeInstance;
    fmi2ValueReference out_vr[N_OUT], tau_vr[2];
    double t;
    int delay;                  /* torque FIFO of 'delay' entries: the bus/drive delay model */
    double fifo[MAX_DELAY][2];
    int fifo_pos;
    int terminated;
    double res;                 /* encoder resolution (rad), 0 = exact */
    int passive;                /* the passive-joint sensor: phi[1] read with its own encoder */
    double passive_res;         /* its resolution (rad), 0 = exact */
    int vel_diff, have_prev;
    double prev_q[2], period;
} fmu_backend;

static void fmu_logger(fmi2ComponentEnvironment env, fmi2String instance, fmi2Status status,
                       fmi2String category, fmi2String message, ...) {
    (void)env;
    if (status == fmi2OK) return; /* only warnings and errors reach the bench's stderr */
    va_list ap;
    va_start(ap, message);
    fprintf(stderr, "fivebar-bench: FMU %s [%s]: ", instance ? instance : "?", category ? category : "");
    vfprintf(stderr, message, ap);
    fputc('\n', stderr);
    va_end(ap);
}

static int rm_entry(const char *path, const struct stat *sb, int flag, struct FTW *ftw) {
    (void)sb; (void)flag; (void)ftw;
    return remove(path);
}

/* Unzip every entry of the FMU into dir. */
static int unzip_to(const char *fmu, const char *dir, char *msg, size_t msg_len) {
    int err = 0;
    zip_t *z = zip_open(fmu, ZIP_RDONLY, &err);
    if (!z) {
        zip_error_t ze;
        zip_error_init_with_code(&ze, err);
        snprintf(msg, msg_len, "[fmu] path = %s: cannot open as a zip: %s", fmu, zip_error_strerror(&ze));
        zip_error_fini(&ze);
        return -1;
    }
    zip_int64_t n = zip_get_num_entries(z, 0);
    char path[2048], buf[65536];
    int rc = 0;
    for (zip_int64_t i = 0; i < n && rc == 0; ++i) {
        const char *name = zip_get_name(z, (zip_uint64_t)i, 0);
        if (!name || !name[0] || strstr(name, "..")) continue; /* never write outside dir; "" has no name[-1] */
        snprintf(path, sizeof path, "%s/%s", dir, name);
        for (char *p = path + strlen(dir) + 1; *p; ++p) /* parent folders */
            if (*p == '/') {
                *p = '\0';
                mkdir(path, 0700);
                *p = '/';
            }
        if (name[strlen(name) - 1] == '/') continue;
        zip_file_t *zf = zip_fopen_index(z, (zip_uint64_t)i, 0);
        FILE *f = zf ? fopen(path, "wb") : NULL;
        if (!f) {
            snprintf(msg, msg_len, "[fmu] path = %s: cannot extract %s", fmu, name);
            rc = -1;
        }
        zip_int64_t got;
        while (rc == 0 && (got = zip_fread(zf, buf, sizeof buf)) > 0)
            if (fwrite(buf, 1, (size_t)got, f) != (size_t)got) {
                snprintf(msg, msg_len, "extracting %s: %s", name, strerror(errno));
                rc = -1;
            }
        if (f) fclose(f);
        if (zf) zip_fclose(zf);
    }
    zip_close(z);
    return rc;
}

typedef struct {
    char guid[128], id[128];
    int n;
    char (*names)[64];
    fmi2ValueReference *vr;
    char (*type)[8];
} model_desc;

static int find_var(const model_desc *md, const char *name) {
    for (int i = 0; i < md->n; ++i)
        if (strcmp(md->names[i], name) == 0) return i;
    return -1;
}

static int read_model_description(const char *dir, model_desc *md, char *msg, size_t msg_len) {
    char path[1024];
    snprintf(path, sizeof path, "%s/modelDescription.xml", dir);
    xmlDocPtr doc = xmlReadFile(path, NULL, XML_PARSE_NONET | XML_PARSE_NOERROR | XML_PARSE_NOWARNING);
    if (!doc) {
        snprintf(msg, msg_len, "FMU modelDescription.xml: not readable XML");
        return -1;
    }
    xmlNodePtr root = xmlDocGetRootElement(doc);
    int rc = -1;
    xmlChar *guid = root ? xmlGetProp(root, BAD_CAST "guid") : NULL;
    xmlChar *ver = root ? xmlGetProp(root, BAD_CAST "fmiVersion") : NULL;
    if (!guid || !ver || strcmp((const char *)ver, "2.0") != 0) {
        snprintf(msg, msg_len, "FMU modelDescription.xml: fmiVersion = %s: the fmu backend needs FMI 2.0",
                 ver ? (const char *)ver : "(none)");
        goto out;
    }
    snprintf(md->guid, sizeof md->guid, "%s", (const char *)guid);
    md->id[0] = '\0';
    int cap = 0;
    for (xmlNodePtr e = root->children; e; e = e->next) {
        if (e->type != XML_ELEMENT_NODE) continue;
        if (xmlStrcmp(e->name, BAD_CAST "CoSimulation") == 0) {
            xmlChar *id = xmlGetProp(e, BAD_CAST "modelIdentifier");
            if (id) snprintf(md->id, sizeof md->id, "%s", (const char *)id);
            xmlFree(id);
        } else if (xmlStrcmp(e->name, BAD_CAST "ModelVariables") == 0) {
            for (xmlNodePtr v = e->children; v; v = v->next) {
                if (v->type != XML_ELEMENT_NODE || xmlStrcmp(v->name, BAD_CAST "ScalarVariable")) continue;
                if (md->n == cap) {
                    cap = cap ? 2 * cap : 64;
                    md->names = realloc(md->names, (size_t)cap * sizeof *md->names);
                    md->vr = realloc(md->vr, (size_t)cap * sizeof *md->vr);
                    md->type = realloc(md->type, (size_t)cap * sizeof *md->type);
                }
                xmlChar *name = xmlGetProp(v, BAD_CAST "name"), *vr = xmlGetProp(v, BAD_CAST "valueReference");
                const char *type = "";
                for (xmlNodePtr t = v->children; t; t = t->next)
                    if (t->type == XML_ELEMENT_NODE) {
                        type = (const char *)t->name;
                        break;
                    }
                if (name && vr) {
                    snprintf(md->names[md->n], 64, "%s", (const char *)name);
                    md->vr[md->n] = (fmi2ValueReference)strtoul((const char *)vr, NULL, 10);
                    snprintf(md->type[md->n], 8, "%s", type);
                    md->n++;
                }
                xmlFree(name);
                xmlFree(vr);
            }
        }
    }
    if (!md->id[0]) {
        snprintf(msg, msg_len, "FMU modelDescription.xml: no <CoSimulation modelIdentifier=...>");
        goto out;
    }
    for (const char *c = md->id; *c; ++c) /* it names binaries/linux64/<id>.so: no '/', no ".." */
        if (!(isalnum((unsigned char)*c) || *c == '_') || (c == md->id && isdigit((unsigned char)*c))) {
            snprintf(msg, msg_len, "FMU modelDescription.xml: modelIdentifier = \"%s\" is not a C identifier",
                     md->id);
            goto out;
        }
    rc = 0;
out:
    xmlFree(guid);
    xmlFree(ver);
    xmlFreeDoc(doc);
    return rc;
}

static void md_free(model_desc *md) {
    free(md->names);
    free(md->vr);
    free(md->type);
}

/* Set one named Real or Integer variable. */
static int set_named(fmu_backend *f, const model_desc *md, const char *name, double value, char *msg,
                     size_t msg_len) {
    int i = find_var(md, name);
    if (i < 0) {
        snprintf(msg, msg_len, "FMU has no variable '%s'", name);
        return -1;
    }
    fmi2Status st;
    if (strcmp(md->type[i], "Real") == 0) {
        fmi2Real v = value;
        st = f->setReal(f->c, &md->vr[i], 1, &v);
    } else if (strcmp(md->type[i], "Integer") == 0 && value == floor(value)) {
        fmi2Integer v = (fmi2Integer)value;
        st = f->setInteger(f->c, &md->vr[i], 1, &v);
    } else {
        snprintf(msg, msg_len, "FMU variable '%s' (%s) cannot take %g", name, md->type[i], value);
        return -1;
    }
    if (st > fmi2Warning) {
        snprintf(msg, msg_len, "FMU rejected %s = %g (status %d)", name, value, (int)st);
        return -1;
    }
    return 0;
}

/* An encoder's reading of angle x: the nearest multiple of its resolution (0 = exact). */
static double quantize(double x, double res) { return res > 0 ? round(x / res) * res : x; }

static int fmu_get(fmu_backend *f, bench_meas *m, char *msg, size_t msg_len) {
    fmi2Real v[N_OUT];
    if (f->getReal(f->c, f->out_vr, N_OUT, v) > fmi2Warning) {
        snprintf(msg, msg_len, "FMU fmi2GetReal failed at t = %.6f s", f->t);
        return BENCH_FAULT_BACKEND;
    }
    for (int i = 0; i < N_OUT; ++i)
        if (!isfinite(v[i])) {
            snprintf(msg, msg_len, "FMU output %s = %g at t = %.6f s", out_names[i], v[i], f->t);
            return BENCH_FAULT_BAD_MEASUREMENT;
        }
    /* the sensor model of co_sim/sensors.py: quantized angles, plant or difference velocity */
    for (int i = 0; i < 2; ++i) {
        double q = v[V_Q1 + i];
        m->q[i] = quantize(q, f->res);
        m->qd[i] = f->vel_diff && f->have_prev ? (m->q[i] - f->prev_q[i]) / f->period : v[V_QD1 + i];
    }
    m->has_passive_angle = f->passive;
    m->passive_angle = quantize(v[V_PHI1], f->passive_res);
    m->phi[0] = v[V_PHI1];
    m->phi[1] = v[V_PHI2];
    m->x = v[V_X];
    m->y = v[V_Y];
    m->kappa = v[V_KAPPA];
    m->has_pose = 1;
    m->bus_latency = -1.0; /* no bus */
    m->stale = 0;
    /* the plant's input over the step just done (after its saturation): the command of
     * delay_steps cycles before, the torque that acted over (t_{k-1}, t_k] as a drive's 0x6077 */
    m->tau_actual[0] = v[V_TA1];
    m->tau_actual[1] = v[V_TA2];
    return 0;
}

static int fmu_read_initial(bench_backend *b, bench_meas *m, char *msg, size_t msg_len) {
    return fmu_get((fmu_backend *)b, m, msg, msg_len); /* not a sample: the difference starts later */
}

static int fmu_enable(bench_backend *b, char *msg, size_t msg_len) {
    (void)b; (void)msg; (void)msg_len;
    return 0; /* a simulated plant has no power stage */
}

static int fmu_measure(bench_backend *b, int64_t deadline_ns, bench_meas *m, char *msg, size_t msg_len) {
    (void)deadline_ns;
    fmu_backend *f = (fmu_backend *)b;
    int rc = fmu_get(f, m, msg, msg_len);
    if (rc == 0) {
        f->prev_q[0] = m->q[0];
        f->prev_q[1] = m->q[1];
        f->have_prev = 1;
    }
    return rc;
}

static int fmu_apply(bench_backend *b, const double tau[2], double dt, char *msg, size_t msg_len) {
    fmu_backend *f = (fmu_backend *)b;
    /* FIFO: the torque computed now acts 'delay' periods later */
    f->fifo[(f->fifo_pos + f->delay) % (f->delay + 1)][0] = tau[0];
    f->fifo[(f->fifo_pos + f->delay) % (f->delay + 1)][1] = tau[1];
    const fmi2Real *now = f->fifo[f->fifo_pos];
    if (f->setReal(f->c, f->tau_vr, 2, now) > fmi2Warning) {
        snprintf(msg, msg_len, "FMU rejected tau = (%g, %g) at t = %.6f s", now[0], now[1], f->t);
        return BENCH_FAULT_BACKEND;
    }
    fmi2Status st = f->doStep(f->c, f->t, dt, fmi2True);
    if (st > fmi2Warning) {
        snprintf(msg, msg_len, "FMU fmi2DoStep(t = %.6f s, h = %g s) failed (status %d)", f->t, dt, (int)st);
        return BENCH_FAULT_BACKEND;
    }
    f->t += dt;
    f->fifo_pos = (f->fifo_pos + 1) % (f->delay + 1);
    return 0;
}

static void fmu_disable(bench_backend *b) {
    fmu_backend *f = (fmu_backend *)b;
    memset(f->fifo, 0, sizeof f->fifo);
    const fmi2Real zero[2] = {0, 0};
    if (f->c) f->setReal(f->c, f->tau_vr, 2, zero);
}

static void fmu_close(bench_backend *b) {
    fmu_backend *f = (fmu_backend *)b;
    if (f->c) {
        if (!f->terminated) f->terminate(f->c);
        f->freeInstance(f->c);
    }
    if (f->so) dlclose(f->so);
    if (f->dir[0]) nftw(f->dir, rm_entry, 16, FTW_DEPTH | FTW_PHYS);
    free(f);
}

#define LOAD(field, sym)                                                                        \
    do {                                                                                        \
        f->field = (fmi2##sym##TYPE *)dlsym(f->so, "fmi2" #sym);                                \
        if (!f->field) {                                                                        \
            snprintf(msg, msg_len, "FMU %s: binary lacks fmi2" #sym, cfg->fmu.path);            \
            goto fail;                                                                          \
        }                                                                                       \
    } while (0)

bench_backend *bench_fmu_backend_open(const bench_config *cfg, const double q0[2], int assembly_mode,
                                      char *msg, size_t msg_len) {
    fmu_backend *f = calloc(1, sizeof *f);
    model_desc md = {0};
    if (!f) {
        snprintf(msg, msg_len, "fmu backend: out of memory");
        return NULL;
    }
    f->delay = cfg->fmu.delay_steps;
    f->res = cfg->fmu.encoder_counts > 0 ? 2.0 * M_PI / cfg->fmu.encoder_counts : 0.0;
    f->vel_diff = cfg->fmu.velocity_difference;
    f->passive = cfg->ctrl.passive_sensor;
    f->passive_res = cfg->passive.counts_per_rev > 0 ? 2.0 * M_PI / cfg->passive.counts_per_rev : 0.0;
    f->period = cfg->period;
    snprintf(f->dir, sizeof f->dir, "/tmp/fivebar-bench-XXXXXX");
    if (!mkdtemp(f->dir)) {
        snprintf(msg, msg_len, "fmu backend: mkdtemp: %s", strerror(errno));
        f->dir[0] = '\0';
        goto fail;
    }
    if (unzip_to(cfg->fmu.path, f->dir, msg, msg_len) != 0) goto fail;
    if (read_model_description(f->dir, &md, msg, msg_len) != 0) goto fail;
    for (int i = 0; i < N_OUT; ++i) {
        int k = find_var(&md, out_names[i]);
        if (k < 0) {
            snprintf(msg, msg_len, "FMU %s lacks the contract output %s", cfg->fmu.path, out_names[i]);
            goto fail;
        }
        f->out_vr[i] = md.vr[k];
    }
    for (int i = 0; i < 2; ++i) {
        int k = find_var(&md, i == 0 ? "tau[1]" : "tau[2]");
        if (k < 0) {
            snprintf(msg, msg_len, "FMU %s lacks the contract input tau[%d]", cfg->fmu.path, i + 1);
            goto fail;
        }
        f->tau_vr[i] = md.vr[k];
    }
    char so[1200];
    snprintf(so, sizeof so, "%s/binaries/linux64/%s.so", f->dir, md.id);
    f->so = dlopen(so, RTLD_NOW | RTLD_LOCAL);
    if (!f->so) {
        snprintf(msg, msg_len, "FMU %s: dlopen: %s", cfg->fmu.path, dlerror());
        goto fail;
    }
    fmi2InstantiateTYPE *instantiate;
    fmi2SetupExperimentTYPE *setup;
    fmi2EnterInitializationModeTYPE *enter;
    fmi2ExitInitializationModeTYPE *exit_init;
    LOAD(setReal, SetReal);
    LOAD(getReal, GetReal);
    LOAD(setInteger, SetInteger);
    LOAD(doStep, DoStep);
    LOAD(terminate, Terminate);
    LOAD(freeInstance, FreeInstance);
#define LOADL(var, sym)                                                                         \
    do {                                                                                        \
        var = (fmi2##sym##TYPE *)dlsym(f->so, "fmi2" #sym);                                     \
        if (!var) {                                                                             \
            snprintf(msg, msg_len, "FMU %s: binary lacks fmi2" #sym, cfg->fmu.path);            \
            goto fail;                                                                          \
        }                                                                                       \
    } while (0)
    LOADL(instantiate, Instantiate);
    LOADL(setup, SetupExperiment);
    LOADL(enter, EnterInitializationMode);
    LOADL(exit_init, ExitInitializationMode);
    char uri[1200];
    snprintf(uri, sizeof uri, "file://%s/resources", f->dir);
    f->cb = (fmi2CallbackFunctions){.logger = fmu_logger, .allocateMemory = calloc, .freeMemory = free};
    f->c = instantiate("plant", fmi2CoSimulation, md.guid, uri, &f->cb, fmi2False, fmi2False);
    if (!f->c) {
        snprintf(msg, msg_len, "FMU %s: fmi2Instantiate failed", cfg->fmu.path);
        goto fail;
    }
    double q_start[2] = {q0[0], q0[1]};
    int am = assembly_mode;
    if (cfg->fmu.has_q0) memcpy(q_start, cfg->fmu.q0, sizeof q_start);
    if (cfg->fmu.assembly_mode0) am = cfg->fmu.assembly_mode0;
    if (set_named(f, &md, "q0[1]", q_start[0], msg, msg_len) || set_named(f, &md, "q0[2]", q_start[1], msg, msg_len) ||
        set_named(f, &md, "qd0[1]", 0.0, msg, msg_len) || set_named(f, &md, "qd0[2]", 0.0, msg, msg_len) ||
        set_named(f, &md, "assemblyMode0", am, msg, msg_len))
        goto fail;
    for (int i = 0; i < cfg->fmu.n_params; ++i)
        if (set_named(f, &md, cfg->fmu.param_name[i], cfg->fmu.param_value[i], msg, msg_len)) {
            size_t n = strlen(msg);
            snprintf(msg + n, msg_len - n, " ([fmu.parameters] in %s)", cfg->source);
            goto fail;
        }
    if (setup(f->c, fmi2False, 0.0, 0.0, fmi2False, 0.0) > fmi2Warning || enter(f->c) > fmi2Warning ||
        exit_init(f->c) > fmi2Warning) {
        snprintf(msg, msg_len, "FMU %s: initialization failed (q0 = %g, %g rad, assembly mode %d)",
                 cfg->fmu.path, q_start[0], q_start[1], am);
        goto fail;
    }
    md_free(&md);
    f->base = (bench_backend){.name = "fmu", .read_initial = fmu_read_initial, .enable = fmu_enable,
                              .measure = fmu_measure, .apply = fmu_apply, .disable = fmu_disable,
                              .close = fmu_close};
    return &f->base;
fail:
    md_free(&md);
    if (f->c) f->terminated = 1; /* never initialized: free only */
    fmu_close(&f->base);
    return NULL;
}
