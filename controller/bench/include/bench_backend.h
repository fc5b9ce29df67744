/* Drive backends of the bench runtime: the same calls drive the plant FMU
 * (software in the loop) and CiA 402 drives on a CAN bus. The runtime's cycle:
 * measure (at the cycle's deadline) -> control law -> apply (torque until the
 * next measurement). */
#ifndef BENCH_BACKEND_H
#define BENCH_BACKEND_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "bench_config.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Bench fault codes, latched in the log's fault_code column next to the
 *  controller's own (fbc_fault, 1..99). */
enum {
    BENCH_FAULT_START_MISMATCH = 101, /* measured pose is not the trajectory start: never enabled */
    BENCH_FAULT_DRIVE_FAULT = 102,    /* a drive reports Fault (statusword) */
    BENCH_FAULT_PDO_LOST = 103,       /* TPDOs missing or late for tpdo_max_missed cycles */
    BENCH_FAULT_HEARTBEAT = 104,      /* heartbeat lost or NMT state not operational */
    BENCH_FAULT_BAD_MEASUREMENT = 105,/* NaN / invalid marker from a drive or the FMU */
    BENCH_FAULT_EMCY = 106,           /* an emergency message from a drive */
    BENCH_FAULT_SIGNAL = 107,         /* SIGINT / SIGTERM */
    BENCH_FAULT_BACKEND = 108,        /* FMU call failed, bus error */
    BENCH_FAULT_LOG = 109,            /* log ring overflow (the log would be incomplete) */
    BENCH_FAULT_DRIVE_STATE = 110,    /* a drive left Operation Enabled on its own */
    BENCH_FAULT_ENABLE = 111          /* drives did not reach Operation Enabled in time */
};

/** Short name of a bench or controller fault code. */
const char *bench_fault_name(int code);

/** One measurement. */
typedef struct {
    double q[2], qd[2];   /* actuated joints (rad, rad/s) */
    double tau_actual[2]; /* torque that acted over the last period, as the drive reports it
                             (N.m; cia402 0x6077, fmu the plant's tauActed), NAN when unknown */
    int has_pose;         /* 1: the backend measures the passive side too (FMU) */
    double bus_latency;   /* SYNC sent -> last TPDO of this cycle received (s); -1 when no bus */
    unsigned stale;       /* bit i: axis i has no data of this cycle (its TPDO missed the window):
                             q, qd are then those of the last cycle complete on both axes */
    char stale_why[192];  /* when stale: node, cycle and what arrived (the first stale axis) */
    double x, y, kappa, phi[2];
    int has_passive_angle; /* 1: passive_angle is the passive-joint sensor's reading of this cycle */
    double passive_angle;  /* phi1 (rad) as the passive encoder reads it (its own quantization) */
} bench_meas;

typedef struct bench_backend bench_backend;

/** A backend. Every call returns 0, or a BENCH_FAULT_* with the reason in msg. */
struct bench_backend {
    const char *name;
    /* pose with the drives disabled (the start check) */
    int (*read_initial)(bench_backend *b, bench_meas *m, char *msg, size_t msg_len);
    /* drives to torque-enabled at zero torque; only after the start check passed */
    int (*enable)(bench_backend *b, char *msg, size_t msg_len);
    /* the measurement of the cycle whose deadline is deadline_ns (free-running: 0) */
    int (*measure)(bench_backend *b, int64_t deadline_ns, bench_meas *m, char *msg, size_t msg_len);
    /* torque (N.m) from now until the next measurement, dt seconds later */
    int (*apply)(bench_backend *b, const double tau[2], double dt, char *msg, size_t msg_len);
    /* zero torque and drives disabled; safe in any state, idempotent */
    void (*disable)(bench_backend *b);
    /* release everything (frees b) */
    void (*close)(bench_backend *b);
};

/** The plant FMU backend; the plant starts at q0 / assembly_mode (the trajectory's start unless
 *  the config overrides them). NULL with the reason in msg on error. */
bench_backend *bench_fmu_backend_open(const bench_config *cfg, const double q0[2], int assembly_mode,
                                      char *msg, size_t msg_len);

/** The dry run of --check: start-up as for a run (identity, PDOs, units, limits), then a table of
 *  what the drives report on out (identity, rated/max torque, encoder resolution, positions);
 *  never enables a drive (every controlword sent is 0x0000). 0, or -1 with msg. */
int bench_cia402_check(const bench_config *cfg, FILE *out, char *msg, size_t msg_len);

/** The CiA 402 backend (NMT start-up and SDO configuration happen here, drives stay disabled). */
bench_backend *bench_cia402_backend_open(const bench_config *cfg, char *msg, size_t msg_len);

#ifdef __cplusplus
}
#endif
#endif
