/* Real-time cycle support: clock helpers, process set-up (SCHED_FIFO, mlockall)
 * and cycle statistics with a fixed histogram (no allocation in the cycle). */
#ifndef BENCH_RT_H
#define BENCH_RT_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/** Histogram resolution of the statistics: 1 us bins up to 50 ms, then one overflow bin. */
#define BENCH_HIST_BINS 50000

/** Running statistics of one quantity (seconds). */
typedef struct {
    uint64_t n;
    double min, max, sum;
    uint32_t hist[BENCH_HIST_BINS + 1];
} bench_stat;

/** The cycle statistics: period between wake-ups, wake-up latency, execution time, and on a
 *  bus the time from sending SYNC to the last TPDO of the cycle (empty for the fmu backend). */
typedef struct {
    bench_stat period, latency, exec, bus;
    uint64_t cycles;     /* cycles run */
    uint64_t overruns;   /* cycles that ended after the next deadline */
    uint64_t skipped;    /* whole periods skipped because of overruns */
    uint64_t stale;      /* cycles without fresh data of every axis: the law held the last torque */
} bench_cycle_stats;

/** Pin the calling thread (and the threads it creates later) to one CPU; 0, or -1 with msg. */
int bench_rt_set_affinity(int cpu, char *msg, size_t msg_len);

/** Median of the histogram (s), 0 when empty. */
double bench_stat_p50(const bench_stat *s);

/** CLOCK_MONOTONIC now, in nanoseconds. */
int64_t bench_now_ns(void);

/** Sleep until the absolute CLOCK_MONOTONIC time t_ns (clock_nanosleep, TIMER_ABSTIME, EINTR-safe). */
void bench_sleep_until(int64_t t_ns);

/** Lock memory and switch to SCHED_FIFO at 'priority'; returns 0, or 1 with the reason
 *  written to warn when not permitted (the caller warns and goes on). */
int bench_rt_setup(int priority, char *warn, size_t warn_len);

/** Empty a statistic. */
void bench_stat_reset(bench_stat *s);

/** Add one sample (seconds). */
void bench_stat_add(bench_stat *s, double v);

/** Mean of the samples (0 when empty). */
double bench_stat_mean(const bench_stat *s);

/** 99th percentile from the histogram, to 1 us (max when in the overflow bin). */
double bench_stat_p99(const bench_stat *s);

/** Empty all cycle statistics. */
void bench_cycle_stats_reset(bench_cycle_stats *c);

/** Next deadline after a cycle that started at 'deadline' and ended at 'now':
 *  deadline + period, or, after an overrun, the first whole period still ahead
 *  (no burst of late cycles). Counts overruns and skipped periods in c; returns
 *  the number of periods skipped (0 normally). */
int64_t bench_next_deadline(bench_cycle_stats *c, int64_t deadline, int64_t period_ns, int64_t now,
                            int64_t *next);

/** One line "period min/mean/p50/p99/max ... latency ... exec ... overruns N" (microseconds). */
void bench_cycle_stats_format(const bench_cycle_stats *c, char *buf, size_t len);

#ifdef __cplusplus
}
#endif
#endif
