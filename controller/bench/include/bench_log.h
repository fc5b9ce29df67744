/* Control-rate log: the real-time thread pushes fixed records into a
 * preallocated single-producer/single-consumer lock-free ring; a writer thread
 * drains it into the CSV (co_sim's column contract, co_sim/log.py). Closing
 * drains everything, appends '#' trailer lines, flushes and syncs the file. */
#ifndef BENCH_LOG_H
#define BENCH_LOG_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/** One row of the log (the columns of co_sim/log.py COLUMNS, in order). */
typedef struct {
    double t, q[2], qd[2], q_ref[2], qd_ref[2];
    double x, y, x_ref, y_ref, kappa, kappa_ref;
    double tau_demand[2], tau[2], model_weight;
    int saturated, fault_code;
    int mode_est;        /* extra columns after the contract ones: the controller's assembly mode */
    double mode_conf;
    int mode_sensor;     /* mode read from the passive-joint sensor, 0 without one */
} bench_record;

/** The CSV header line (without newline). */
extern const char *const bench_log_header;

/** Opaque logger. */
typedef struct bench_logger bench_logger;

/** Open the log for writing: a regular (or new) file as path + ".partial", renamed to path by
 *  bench_log_close (a killed run leaves the .partial, the previous path untouched); a FIFO or
 *  device directly. Allocate 'capacity' records (a power of two) and start the
 *  writer thread; NULL with the reason in msg on error. */
bench_logger *bench_log_open(const char *path, size_t capacity, char *msg, size_t msg_len);

/** Push one record (lock-free, no allocation, never blocks); -1 when the ring is full
 *  (the record is dropped and counted). For the real-time loop. */
int bench_log_push(bench_logger *lg, const bench_record *r);

/** Push one record, waiting for the writer while the ring is full (sleeps of 50 us, no drop);
 *  -1 (dropped and counted) only when the writer made no progress for timeout_s. For the
 *  free-running loop, which has no deadline and may outrun the writer. */
int bench_log_push_wait(bench_logger *lg, const bench_record *r, double timeout_s);

/** Hand a short text line (<= 255 chars) to the writer thread, which prints it on stderr
 *  (the real-time thread never blocks on I/O); dropped when 8 are pending. */
void bench_log_note(bench_logger *lg, const char *text);

/** Nonzero (an errno) once a write to the log failed (e.g. EPIPE: a FIFO's reader went away);
 *  lock-free, for the real-time loop. */
int bench_log_failed(const bench_logger *lg);

/** Records dropped because the ring was full. */
uint64_t bench_log_dropped(const bench_logger *lg);

/** Stop the writer after it drained the ring, append the trailer (lines to be prefixed
 *  with "# ", may be NULL), flush, fsync, close and rename NAME.partial to NAME; frees lg.
 *  0, or -1 on an I/O error. */
int bench_log_close(bench_logger *lg, const char *trailer);

/** Format a record as one CSV line with newline (shortest round-trip exact doubles); returns
 *  the length, or -1 when buf is too short (512 bytes always suffice). */
int bench_log_format(const bench_record *r, char *buf, size_t len);

/** Write x at p as the shortest text that reads back as x (C++ std::to_chars); returns the end,
 *  or NULL when [p, end) is too short. */
char *bench_format_double(char *p, char *end, double x);

/** Write x at p in decimal (the text of "%d"); returns the end, or NULL when [p, end) is too short. */
char *bench_format_int(char *p, char *end, int x);

#ifdef __cplusplus
}
#endif
#endif
