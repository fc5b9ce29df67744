/* Signal handling of the bench runtime: every signal that can end the process is handled.
 * SIGINT, SIGTERM, SIGHUP, SIGQUIT request a stop (torque ramp, drives disabled, log closed);
 * SIGPIPE is ignored (a write to a closed FIFO fails with EPIPE instead of killing us);
 * SIGSEGV, SIGBUS, SIGABRT, SIGFPE, SIGILL run the registered emergency routine (which must be
 * async-signal-safe: it sends precomputed disable frames) and then die by the same signal.
 * SIGKILL cannot be handled: that is what the drives' heartbeat consumer (0x1016) is for. */
#ifndef BENCH_SIGNALS_H
#define BENCH_SIGNALS_H

#ifdef __cplusplus
extern "C" {
#endif

/** Install all handlers (once, before the backend is opened). */
void bench_signals_install(void);

/** The stop signal received (SIGINT, SIGTERM, SIGHUP, SIGQUIT), 0 when none. */
int bench_signals_stop_requested(void);

/** The routine a fatal signal runs before the process dies (NULL: none). Async-signal-safe only. */
void bench_signals_set_emergency(void (*fn)(void *arg), void *arg);

/** "SIGTERM", "SIGHUP", ... ("signal N" for others; a static string). */
const char *bench_signal_name(int sig);

#ifdef __cplusplus
}
#endif
#endif
