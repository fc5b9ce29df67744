/* Bench runtime configuration: the TOML file parsed into a plain C struct.
 *
 * Quantities are numbers in the key's SI unit or strings "<number> <unit>"
 * ("1 ms", "60 rad/s", "0.5 deg"), as in co_sim's scenarios. Unknown keys,
 * missing required keys (gains), units of the wrong kind and values out of
 * range are rejected with a message naming the file and the key, before
 * anything is opened or enabled.
 */
#ifndef BENCH_CONFIG_H
#define BENCH_CONFIG_H

#include <stddef.h>

#include "fivebar_controller.h"

#ifdef __cplusplus
extern "C" {
#endif

#define BENCH_PATH_LEN 1024

/** Which drive backend the runtime talks to. */
typedef enum { BENCH_BACKEND_FMU = 0, BENCH_BACKEND_CIA402 = 1 } bench_backend_kind;

/** Real-time (absolute deadlines) or free-running (no sleeping) cycle timing. */
typedef enum { BENCH_TIMING_REALTIME = 0, BENCH_TIMING_FREE = 1 } bench_timing;

/** Bus transport of the cia402 backend. */
typedef enum { BENCH_TRANSPORT_UDP = 0, BENCH_TRANSPORT_SOCKETCAN = 1 } bench_transport_kind;

/** [fmu] section: the plant FMU loaded in-process. */
typedef struct {
    char path[BENCH_PATH_LEN];  /* FMI 2.0 CS .fmu (relative paths: from the config's folder) */
    int delay_steps;            /* control periods between a torque's computation and its use */
    double encoder_counts;      /* quantization of q per revolution (0 = exact), as co_sim's encoder */
    int velocity_difference;    /* 1: qd by backward difference of the measured q; 0: the plant's */
    int has_q0;                 /* 1: start the plant at q0/assembly_mode0, not at the trajectory start */
    double q0[2];
    int assembly_mode0;         /* 0 = from the trajectory */
    int n_params;               /* extra real parameters set before initialization */
    char param_name[16][64];
    double param_value[16];
} bench_fmu_config;

/** [passive_sensor]: the encoder on distal joint 1 (absolute angle phi1 of that link), used
 *  when [estimator] passive_sensor = true (ctrl.passive_sensor): the mode is read, not inferred.
 *  fmu backend: the plant's phi[1] through this encoder; cia402 backend: a drive's auxiliary
 *  encoder input, 0x60E4 (cia402.passive_node, passive_sub), phi1 = offset + polarity x 2 pi x
 *  counts / counts_per_rev (+ q1 for an encoder on the elbow joint). */
typedef struct {
    double counts_per_rev;       /* its counts per revolution of the link (fmu: 0 = exact reading) */
    int polarity;                /* cia402: +1, or -1 when the encoder counts against phi1 */
    double offset;               /* cia402: phi1 (rad) at count 0 (elbow: phi1 - q1 at count 0) */
    int elbow;                   /* cia402: 1 = the encoder sits on the passive joint B1 and reads
                                    phi1 - q1 (distal link 1 against proximal link 1); 0 = phi1 */
} bench_passive_config;

/** Unit of velocity actual 0x606C as the drive reports it (checked against 0x60A9 where present). */
typedef enum {
    BENCH_VEL_COUNTS_PER_S = 0, BENCH_VEL_0_1_COUNTS_PER_S, BENCH_VEL_RPM, BENCH_VEL_0_1_RPM,
    BENCH_VEL_0_01_RPM, BENCH_VEL_0_001_RPM
} bench_velocity_unit;

/** Unit of motor rated torque 0x6076 (CiA 402: mN.m; some drives differ). */
typedef enum { BENCH_RATED_MNM = 0, BENCH_RATED_UNM = 1 } bench_rated_unit;

/** One vendor SDO write of the config ([[cia402.sdo]]), read back after writing. */
typedef struct {
    int node;           /* node id (one of node_ids) */
    int index, sub;
    int size;           /* bytes: 1, 2 or 4 */
    int is_signed;
    long long value;
} bench_sdo_write;

#define BENCH_MAX_SDO_WRITES 32

/** [cia402] section: two CiA 402 drives in cyclic synchronous torque mode. */
typedef struct {
    bench_transport_kind transport;
    char interface[32];          /* SocketCAN interface name */
    int udp_port, udp_peer_port; /* loopback transport: our port, the drives' port (127.0.0.1) */
    int node_id[2];
    double counts_per_rev[2];    /* encoder counts per motor revolution (position unit of 0x6064) */
    double gear_ratio[2];        /* motor revolutions per joint revolution */
    double position_offset[2];   /* joint angle (rad) at encoder count 0 */
    int polarity[2];             /* +1, or -1: the drive counts the other way round than the joint */
    int velocity_from_drive[2];  /* 1: velocity actual 0x606C; 0: differentiated position */
    bench_velocity_unit velocity_unit[2];
    double rated_torque[2];      /* motor side (N.m) the per-mille refer to; 0 = read 0x6076 */
    bench_rated_unit rated_torque_unit[2]; /* unit of 0x6076 when it is read */
    double max_torque[2];        /* joint-side torque limit written to 0x6072 (N.m) */
    int has_vendor_id, has_product_code, has_revision; /* identity 0x1018 checked before writing */
    unsigned long vendor_id[2], product_code[2], revision[2];
    int n_sdo;                   /* vendor SDO writes, in order */
    bench_sdo_write sdo[BENCH_MAX_SDO_WRITES];
    double bit_rate;             /* bus bit rate (bit/s), for the bus budget */
    int pdo_layout;              /* 0 compact (default: 1 TPDO/cycle per drive), 1 full (2 TPDOs) */
    double status_inhibit;       /* compact: inhibit time of the event-driven statusword TPDO (s) */
    double status_event_timer;   /* compact: the statusword TPDO at least this often (s) */
    int master_node_id;          /* the master's heartbeat COB-ID is 0x700 + this */
    double master_heartbeat_period; /* produced from the control loop (s) */
    double drive_heartbeat_timeout; /* 0x1016 consumer time on each drive (s); 0 = not configured */
    int abort_connection_option; /* 0x6007 (0 none, 1 fault, 2 disable voltage, 3 quick stop) */
    int quick_stop_option;       /* 0x605A */
    double sync_window;          /* 0x1007 (s); 0 = not written */
    double rpdo_timeout;         /* RPDO1 deadline monitoring, 0x1400:5 event timer (s); 0 = not written */
    int write_interpolation_period; /* 0x60C2 = the control period */
    double heartbeat_period;     /* producer time written to 0x1017 (s) */
    double heartbeat_timeout;    /* consumer: fault when no heartbeat for this long (s) */
    double boot_timeout;         /* waiting for the drives' boot-up after NMT reset (s) */
    double sdo_timeout;          /* per SDO transfer (s) */
    double enable_timeout;       /* reaching Operation Enabled (s) */
    double tpdo_timeout;         /* free-running: wait per cycle for the TPDOs (s) */
    double tpdo_window;          /* real-time: share of the period to wait for TPDOs, (0, 1) */
    int tpdo_max_missed;         /* consecutive cycles without fresh TPDOs before a fault */
    int fault_reset;             /* 1: a drive found in Fault at start-up is reset (0x80) once */
    int homing;                  /* 1: a CiA 402 homing run (mode 6) before the start check */
    int homing_method[2];        /* 0x6098 */
    double home_position[2];     /* joint angle (rad) at the home position, written as 0x607C */
    double homing_timeout;       /* s */
    int passive_node;            /* [passive_sensor] node: its TPDO3 carries 0x60E4:passive_sub on
                                    SYNC (the passive encoder); 0 = no passive sensor */
    int passive_sub;             /* the sub-index of 0x60E4 the encoder is (1 = the first additional) */
} bench_cia402_config;

/** The whole runtime configuration. */
typedef struct {
    char source[BENCH_PATH_LEN];   /* the config file, for messages */
    bench_backend_kind backend;
    bench_timing timing;
    double period;                 /* control period (s) */
    int rt_priority;               /* SCHED_FIFO priority when permitted (1..99) */
    int cpu;                       /* CPU the process is pinned to, -1 = none */
    double stats_interval;         /* cycle statistics printed every this (s) */
    double settle;                 /* hold the final pose this long after the trajectory (s) */
    double ramp_down;              /* torque ramp to zero on stop (s) */
    int log_capacity;              /* ring buffer records (power of two) */
    double start_position_tol;     /* |q_meas - q_traj(0)| allowed before enabling (rad) */
    int start_assembly_mode;       /* 0 = take it from the trajectory's first kappa */
    fbc_config ctrl;               /* control law + supervisor */
    bench_fmu_config fmu;
    bench_cia402_config cia402;
    bench_passive_config passive;  /* meaningful when ctrl.passive_sensor */
} bench_config;

/** Parse a TOML config file; 0, or -1 with "file: [section] key = value: reason" in msg.
 *  Plain ASCII only (tab, CR, LF, 0x20..0x7E): any other byte is "file:line: column N: byte ...". */
int bench_config_load(const char *path, bench_config *cfg, char *msg, size_t msg_len);

/** Parse TOML text ('origin' names it in messages, relative paths resolve from base_dir);
 *  same ASCII-only rule as bench_config_load. */
int bench_config_parse(const char *text, const char *origin, const char *base_dir,
                       bench_config *cfg, char *msg, size_t msg_len);

#ifdef __cplusplus
}
#endif
#endif
