/* SPSC ring-buffer logger (see bench_log.h). */
#define _GNU_SOURCE
#include "bench_log.h"

#include <errno.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

/* The one table of the log's columns (co_sim/log.py COLUMNS), in order: R a real column, I an
 * integer one; a new column is one line here plus its field in bench_record. The contract's
 * columns, then the controller's assembly mode (mode_est, mode_conf) and the mode read from the
 * passive-joint sensor (mode_sensor, 0 without one). */
#define BENCH_LOG_COLUMNS(R, I)                                                                   \
    R("t", t) R("q1", q[0]) R("q2", q[1]) R("qd1", qd[0]) R("qd2", qd[1]) R("q1_ref", q_ref[0])  \
    R("q2_ref", q_ref[1]) R("qd1_ref", qd_ref[0]) R("qd2_ref", qd_ref[1]) R("x", x) R("y", y)     \
    R("x_ref", x_ref) R("y_ref", y_ref) R("kappa", kappa) R("kappa_ref", kappa_ref)               \
    R("tau1_demand", tau_demand[0]) R("tau2_demand", tau_demand[1]) R("tau1", tau[0])             \
    R("tau2", tau[1]) R("model_weight", model_weight) I("saturated", saturated)                   \
    I("fault_code", fault_code) I("mode_est", mode_est) R("mode_conf", mode_conf)                 \
    I("mode_sensor", mode_sensor)
#define COMMA_NAME(name, field) "," name
const char *const bench_log_header = &BENCH_LOG_COLUMNS(COMMA_NAME, COMMA_NAME)[1]; /* no leading "," */
#undef COMMA_NAME

#define LOG_IOBUF (1 << 20)

struct bench_logger {
    bench_record *ring;
    size_t mask;
    _Atomic size_t head;  /* next slot the producer writes (producer-owned) */
    _Atomic size_t tail;  /* next slot the consumer reads (consumer-owned) */
    _Atomic uint64_t dropped;
    _Atomic int stop;
    char notes[8][256];        /* text lines for stderr, SPSC like the records */
    _Atomic size_t note_head, note_tail;
    _Atomic int io_error;
    FILE *f;
    char path[1024], partial[1040]; /* final name; written as NAME.partial, renamed at close */
    char *iobuf; /* stdio buffer of the log file (1 MiB: fewer write(2) calls) */
    pthread_t thread;
};

static char *put_real(char *p, char *end, double x) {
    if (p) p = bench_format_double(p, end, x);
    if (!p || p == end) return NULL;
    *p++ = ',';
    return p;
}

static char *put_int(char *p, char *end, int x) {
    if (p) p = bench_format_int(p, end, x);
    if (!p || p == end) return NULL;
    *p++ = ',';
    return p;
}

int bench_log_format(const bench_record *r, char *buf, size_t len) {
    char *p = buf, *end = buf + len;
#define PUT_R(name, field) p = put_real(p, end, r->field);
#define PUT_I(name, field) p = put_int(p, end, r->field);
    BENCH_LOG_COLUMNS(PUT_R, PUT_I)
#undef PUT_R
#undef PUT_I
    if (!p) return -1;
    p[-1] = '\n'; /* the last column's ',' */
    return (int)(p - buf);
}

/* Write every record available; returns how many. */
static size_t drain(bench_logger *lg) {
    size_t tail = atomic_load_explicit(&lg->tail, memory_order_relaxed);
    size_t head = atomic_load_explicit(&lg->head, memory_order_acquire);
    size_t n = head - tail;
    char line[1024];
    while (tail != head) {
        int len = bench_log_format(&lg->ring[tail & lg->mask], line, sizeof line);
        if (len < 0 || fwrite(line, 1, (size_t)len, lg->f) != (size_t)len)
            atomic_store(&lg->io_error, errno ? errno : EIO);
        ++tail;
        /* free the slots as we go: a producer waiting on a full ring resumes at once */
        if ((tail & 255u) == 0) atomic_store_explicit(&lg->tail, tail, memory_order_release);
    }
    atomic_store_explicit(&lg->tail, tail, memory_order_release);
    return n;
}

static void print_notes(bench_logger *lg) {
    size_t tail = atomic_load_explicit(&lg->note_tail, memory_order_relaxed);
    size_t head = atomic_load_explicit(&lg->note_head, memory_order_acquire);
    for (; tail != head; ++tail) fprintf(stderr, "%s\n", lg->notes[tail & 7]);
    atomic_store_explicit(&lg->note_tail, tail, memory_order_release);
}

void bench_log_note(bench_logger *lg, const char *text) {
    size_t head = atomic_load_explicit(&lg->note_head, memory_order_relaxed);
    size_t tail = atomic_load_explicit(&lg->note_tail, memory_order_acquire);
    if (head - tail >= 8) return;
    snprintf(lg->notes[head & 7], sizeof lg->notes[0], "%s", text);
    atomic_store_explicit(&lg->note_head, head + 1, memory_order_release);
}

static void *writer(void *arg) {
    bench_logger *lg = arg;
    const struct timespec nap = {.tv_sec = 0, .tv_nsec = 2000000};
    for (;;) {
        /* read stop first: a record pushed before stop was set is drained below */
        int stop = atomic_load_explicit(&lg->stop, memory_order_acquire);
        size_t n = drain(lg);
        print_notes(lg);
        if (stop) break;
        if (n == 0) { /* idle: hand the rows to the file now (the buffer is large) */
            if (fflush(lg->f) != 0) atomic_store(&lg->io_error, errno ? errno : EIO);
            nanosleep(&nap, NULL);
        }
    }
    return NULL;
}

bench_logger *bench_log_open(const char *path, size_t capacity, char *msg, size_t msg_len) {
    if (capacity == 0 || (capacity & (capacity - 1))) {
        snprintf(msg, msg_len, "log capacity %zu: not a power of two", capacity);
        return NULL;
    }
    bench_logger *lg = calloc(1, sizeof *lg);
    if (lg) lg->ring = calloc(capacity, sizeof *lg->ring);
    if (!lg || !lg->ring) {
        snprintf(msg, msg_len, "log %s: cannot allocate %zu records", path, capacity);
        if (lg) free(lg);
        return NULL;
    }
    lg->mask = capacity - 1;
    /* a regular file (or a new one) is written as NAME.partial and renamed at the end, so a
     * killed run leaves NAME.partial and never replaces the previous NAME; a FIFO or a device
     * (not renamable) is written directly */
    struct stat st;
    int direct = stat(path, &st) == 0 && !S_ISREG(st.st_mode);
    snprintf(lg->path, sizeof lg->path, "%s", path);
    snprintf(lg->partial, sizeof lg->partial, direct ? "%s" : "%s.partial", path);
    if (strlen(path) >= sizeof lg->path) {
        snprintf(msg, msg_len, "log %s: path longer than %zu characters", path, sizeof lg->path - 1);
        free(lg->ring);
        free(lg);
        return NULL;
    }
    lg->f = fopen(lg->partial, "w");
    if (!lg->f) {
        snprintf(msg, msg_len, "log %s: cannot open for writing: %s", lg->partial, strerror(errno));
        free(lg->ring);
        free(lg);
        return NULL;
    }
    lg->iobuf = malloc(LOG_IOBUF);
    if (lg->iobuf) setvbuf(lg->f, lg->iobuf, _IOFBF, LOG_IOBUF); /* else stdio's own buffer */
    fprintf(lg->f, "%s\n", bench_log_header);
    /* touch every page now so the real-time thread never page-faults on the ring */
    memset(lg->ring, 0, capacity * sizeof *lg->ring);
    int err = pthread_create(&lg->thread, NULL, writer, lg);
    if (err) {
        snprintf(msg, msg_len, "log %s: cannot start the writer thread: %s", path, strerror(err));
        fclose(lg->f);
        free(lg->iobuf);
        free(lg->ring);
        free(lg);
        return NULL;
    }
    return lg;
}

int bench_log_push_wait(bench_logger *lg, const bench_record *r, double timeout_s) {
    const struct timespec nap = {.tv_sec = 0, .tv_nsec = 50000};
    const long max_naps = (long)(timeout_s / 50e-6) + 1;
    size_t tail = atomic_load_explicit(&lg->tail, memory_order_acquire);
    long naps = 0;
    while (atomic_load_explicit(&lg->head, memory_order_relaxed) - tail > lg->mask) {
        if (naps++ >= max_naps) break; /* the writer is stuck: count the drop */
        nanosleep(&nap, NULL);
        size_t now = atomic_load_explicit(&lg->tail, memory_order_acquire);
        if (now != tail) naps = 0; /* progress: the bound is on a stalled writer only */
        tail = now;
    }
    return bench_log_push(lg, r);
}

int bench_log_push(bench_logger *lg, const bench_record *r) {
    size_t head = atomic_load_explicit(&lg->head, memory_order_relaxed);
    size_t tail = atomic_load_explicit(&lg->tail, memory_order_acquire);
    if (head - tail > lg->mask) {
        atomic_fetch_add_explicit(&lg->dropped, 1, memory_order_relaxed);
        return -1;
    }
    lg->ring[head & lg->mask] = *r;
    atomic_store_explicit(&lg->head, head + 1, memory_order_release);
    return 0;
}

int bench_log_failed(const bench_logger *lg) {
    return atomic_load_explicit(&lg->io_error, memory_order_relaxed);
}

uint64_t bench_log_dropped(const bench_logger *lg) {
    return atomic_load_explicit(&lg->dropped, memory_order_relaxed);
}

int bench_log_close(bench_logger *lg, const char *trailer) {
    atomic_store_explicit(&lg->stop, 1, memory_order_release);
    pthread_join(lg->thread, NULL);
    drain(lg); /* nothing left normally; harmless */
    if (trailer) {
        const char *p = trailer;
        while (*p) {
            const char *e = strchr(p, '\n');
            size_t n = e ? (size_t)(e - p) : strlen(p);
            fprintf(lg->f, "# %.*s\n", (int)n, p);
            p += n + (e ? 1 : 0);
        }
    }
    int rc = lg->io_error ? -1 : 0;
    if (fflush(lg->f) != 0) rc = -1;
    else if (fsync(fileno(lg->f)) != 0 && errno != EINVAL) rc = -1; /* EINVAL: a pipe, nothing to sync */
    if (fclose(lg->f) != 0) rc = -1;
    if (strcmp(lg->partial, lg->path) != 0 && rename(lg->partial, lg->path) != 0) rc = -1;
    free(lg->iobuf);
    free(lg->ring);
    free(lg);
    return rc;
}
