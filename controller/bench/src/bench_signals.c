/* Signal handling (see bench_signals.h). */
#define _GNU_SOURCE
#include "bench_signals.h"

#include <signal.h>
#include <stddef.h>
#include <string.h>
#include <unistd.h>

static volatile sig_atomic_t g_stop = 0;
static void (*volatile g_emergency)(void *) = NULL;
static void *volatile g_emergency_arg = NULL;

static void on_stop(int sig) { g_stop = sig; }

static void on_fatal(int sig) {
    /* SA_RESETHAND restored the default action: raise() below ends the process once we return */
    void (*fn)(void *) = g_emergency;
    g_emergency = NULL; /* a fault inside the routine must not loop */
    if (fn) fn(g_emergency_arg);
    static const char text[] = "fivebar-bench: fatal signal: drives sent disable frames, dying\n";
    ssize_t w = write(STDERR_FILENO, text, sizeof text - 1);
    (void)w;
    raise(sig);
}

void bench_signals_install(void) {
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sigemptyset(&sa.sa_mask);
    sa.sa_handler = on_stop;
    const int stop[] = {SIGINT, SIGTERM, SIGHUP, SIGQUIT};
    for (size_t i = 0; i < sizeof stop / sizeof stop[0]; ++i) sigaction(stop[i], &sa, NULL);
    sa.sa_handler = SIG_IGN;
    sigaction(SIGPIPE, &sa, NULL);
    sa.sa_handler = on_fatal;
    sa.sa_flags = SA_RESETHAND;
    const int fatal[] = {SIGSEGV, SIGBUS, SIGABRT, SIGFPE, SIGILL};
    for (size_t i = 0; i < sizeof fatal / sizeof fatal[0]; ++i) sigaction(fatal[i], &sa, NULL);
}

int bench_signals_stop_requested(void) { return (int)g_stop; }

void bench_signals_set_emergency(void (*fn)(void *arg), void *arg) {
    g_emergency = NULL;
    g_emergency_arg = arg;
    g_emergency = fn;
}

const char *bench_signal_name(int sig) {
    switch (sig) {
    case SIGINT: return "SIGINT";
    case SIGTERM: return "SIGTERM";
    case SIGHUP: return "SIGHUP";
    case SIGQUIT: return "SIGQUIT";
    case SIGPIPE: return "SIGPIPE";
    case SIGSEGV: return "SIGSEGV";
    case SIGBUS: return "SIGBUS";
    case SIGABRT: return "SIGABRT";
    default: return "signal";
    }
}
