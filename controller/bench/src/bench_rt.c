/* Real-time cycle support (see bench_rt.h). */
#define _GNU_SOURCE
#include "bench_rt.h"

#include <errno.h>
#include <math.h>
#include <sched.h>
#include <stdio.h>
#include <string.h>
#include <sys/mman.h>
#include <time.h>

int64_t bench_now_ns(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (int64_t)ts.tv_sec * 1000000000LL + ts.tv_nsec;
}

void bench_sleep_until(int64_t t_ns) {
    struct timespec ts = {.tv_sec = t_ns / 1000000000LL, .tv_nsec = t_ns % 1000000000LL};
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, NULL) == EINTR) {
        /* a signal: the handler only sets a flag; sleep on to the deadline */
    }
}

int bench_rt_setup(int priority, char *warn, size_t warn_len) {
    int warned = 0;
    warn[0] = '\0';
    if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
        snprintf(warn, warn_len, "mlockall: %s", strerror(errno));
        warned = 1;
    }
    struct sched_param sp = {.sched_priority = priority};
    if (sched_setscheduler(0, SCHED_FIFO, &sp) != 0) {
        size_t n = strlen(warn);
        snprintf(warn + n, warn_len - n, "%sSCHED_FIFO priority %d: %s", warned ? "; " : "", priority,
                 strerror(errno));
        warned = 1;
    }
    return warned;
}

void bench_stat_reset(bench_stat *s) {
    memset(s, 0, sizeof *s);
    s->min = INFINITY;
    s->max = -INFINITY;
}

void bench_stat_add(bench_stat *s, double v) {
    s->n++;
    s->sum += v;
    if (v < s->min) s->min = v;
    if (v > s->max) s->max = v;
    double us = v * 1e6;
    size_t bin = us <= 0 ? 0 : (us >= BENCH_HIST_BINS ? BENCH_HIST_BINS : (size_t)us);
    s->hist[bin]++;
}

double bench_stat_mean(const bench_stat *s) { return s->n ? s->sum / (double)s->n : 0.0; }

static double quantile(const bench_stat *s, double q) {
    if (s->n == 0) return 0.0;
    uint64_t need = (uint64_t)ceil(q * (double)s->n), acc = 0;
    for (size_t b = 0; b < BENCH_HIST_BINS; ++b) {
        acc += s->hist[b];
        if (acc >= need) return fmin((double)(b + 1) * 1e-6, s->max);
    }
    return s->max;
}

double bench_stat_p99(const bench_stat *s) { return quantile(s, 0.99); }

double bench_stat_p50(const bench_stat *s) { return quantile(s, 0.50); }

int bench_rt_set_affinity(int cpu, char *msg, size_t msg_len) {
    cpu_set_t set;
    CPU_ZERO(&set);
    if (cpu < 0 || cpu >= CPU_SETSIZE) {
        snprintf(msg, msg_len, "CPU %d out of range", cpu);
        return -1;
    }
    CPU_SET(cpu, &set);
    if (sched_setaffinity(0, sizeof set, &set) != 0) {
        snprintf(msg, msg_len, "sched_setaffinity(CPU %d): %s", cpu, strerror(errno));
        return -1;
    }
    return 0;
}

void bench_cycle_stats_reset(bench_cycle_stats *c) {
    bench_stat_reset(&c->period);
    bench_stat_reset(&c->latency);
    bench_stat_reset(&c->exec);
    bench_stat_reset(&c->bus);
    c->cycles = c->overruns = c->skipped = c->stale = 0;
}

int64_t bench_next_deadline(bench_cycle_stats *c, int64_t deadline, int64_t period_ns, int64_t now,
                            int64_t *next) {
    int64_t nd = deadline + period_ns, skip = 0;
    if (now > nd) {
        c->overruns++;
        skip = (now - nd) / period_ns + 1;  /* periods whose deadline has already passed */
        c->skipped += (uint64_t)skip;
        nd += skip * period_ns;
    }
    *next = nd;
    return skip;
}

static int fmt_stat(char *buf, size_t len, const char *name, const bench_stat *s) {
    if (s->n == 0) return snprintf(buf, len, "%s -", name);
    return snprintf(buf, len, "%s %.1f/%.1f/%.1f/%.1f/%.1f", name, s->min * 1e6, bench_stat_mean(s) * 1e6,
                    bench_stat_p50(s) * 1e6, bench_stat_p99(s) * 1e6, s->max * 1e6);
}

void bench_cycle_stats_format(const bench_cycle_stats *c, char *buf, size_t len) {
    size_t n = 0;
    n += (size_t)snprintf(buf + n, len - n, "cycles %llu us(min/mean/p50/p99/max): ",
                          (unsigned long long)c->cycles);
    if (n < len) n += (size_t)fmt_stat(buf + n, len - n, "period", &c->period);
    if (n < len) n += (size_t)fmt_stat(buf + n, len - n, " latency", &c->latency);
    if (n < len) n += (size_t)fmt_stat(buf + n, len - n, " exec", &c->exec);
    if (n < len)
        n += (size_t)snprintf(buf + n, len - n, " overruns %llu skipped %llu",
                              (unsigned long long)c->overruns, (unsigned long long)c->skipped);
    if (n < len && c->bus.n > 0)
        snprintf(buf + n, len - n, " stale %llu sync_to_tpdo us(p50/p99/max): %.1f/%.1f/%.1f", (unsigned long long)c->stale,
                 bench_stat_p50(&c->bus) * 1e6,
                 bench_stat_p99(&c->bus) * 1e6, c->bus.max * 1e6);
}
