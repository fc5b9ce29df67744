/* CANopen CiA 402 master for two drives in cyclic synchronous torque mode
 * (mode 10): NMT, expedited SDO client, PDO mapping, SYNC-driven PDOs, the 402
 * state machine, heartbeat and EMCY supervision, unit scaling (NOTES.md). */
#ifndef BENCH_CIA402_H
#define BENCH_CIA402_H

#include <stddef.h>
#include <stdint.h>

#include "bench_bus.h"
#include "bench_can.h"
#include "bench_config.h"

#ifdef __cplusplus
extern "C" {
#endif

/** CiA 402 power states, decoded from the statusword. */
typedef enum {
    CIA402_NOT_READY = 0, CIA402_SWITCH_ON_DISABLED, CIA402_READY_TO_SWITCH_ON, CIA402_SWITCHED_ON,
    CIA402_OPERATION_ENABLED, CIA402_QUICK_STOP_ACTIVE, CIA402_FAULT_REACTION, CIA402_FAULT,
    CIA402_UNKNOWN
} cia402_state;

/** Controlwords. */
enum {
    CIA402_CW_DISABLE_VOLTAGE = 0x00, CIA402_CW_QUICK_STOP = 0x02, CIA402_CW_SHUTDOWN = 0x06,
    CIA402_CW_SWITCH_ON = 0x07, CIA402_CW_ENABLE_OPERATION = 0x0F, CIA402_CW_FAULT_RESET = 0x80
};

/** What the master knows of one drive. */
typedef struct {
    int node;
    uint16_t statusword;
    int8_t mode_display;        /* 0x6061 as the drive reports it (compact layout: with the statusword) */
    int status_seen;            /* a statusword arrived since the start-up */
    int32_t position, velocity; /* raw: position units, velocity units of 0x606C */
    int16_t torque;             /* per-mille of rated torque (full layout only) */
    int32_t additional_position; /* 0x60E4: the passive encoder, on the drive that reads it */
    bench_pdo_layout layout;    /* its PDOs (bench_bus.h) */
    unsigned fresh_need;        /* the fresh bits a complete cycle has (its layout's cyclic TPDOs) */
    unsigned fresh;             /* cyclic TPDOs received in this cycle's window (bit k: TPDO k+1) */
    uint8_t in_window[BENCH_MAX_TPDO]; /* frames of cyclic TPDO k+1 in this window (more than 1: one is old) */
    int late_pending;           /* cyclic TPDOs received while no window was open (discarded) */
    int late;                   /* of those, the ones drained at this cycle's SYNC */
    uint32_t late_cycle;        /* the window they came after */
    int recovering;             /* the last cycle was stale or late frames came: wait to the window's end */
    int missed;                 /* consecutive cycles without a valid set of this cycle's TPDOs */
    uint32_t cycle;             /* the SYNC cycle whose TPDOs the values are */
    int64_t last_heartbeat_ns;
    int heartbeat_seen, booted;
    uint8_t nmt_state;
    int emcy;                   /* an EMCY with a nonzero code arrived */
    uint16_t emcy_code;
    uint8_t emcy_register;
    uint32_t device_type, vendor_id, product_code, revision; /* 0x1000, 0x1018:1..3 */
    uint32_t encoder_increments, encoder_revolutions;       /* 0x608F:1/2, 0 when absent */
    uint32_t velocity_si_unit;  /* 0x60A9, 0 when absent */
    double rated_Nm;            /* motor side, what the per-mille refer to (0x6076 or the config) */
    uint16_t max_permille;      /* 0x6072 written at start-up */
    uint16_t controlword;       /* sent in the next RPDO */
    int reset_sent;             /* cycles a fault reset has been held (fault_reset = true) */
    int64_t reset_ns;           /* when the fault reset was first sent */
} cia402_drive;

/** The master. */
typedef struct {
    bench_can *bus;
    bench_cia402_config cfg;
    double period;
    cia402_drive d[2];
    uint32_t cycle;             /* SYNCs sent: cycle k's window opens with SYNC k */
    int window_open;            /* between a SYNC and the end of its collect: a cyclic TPDO is that cycle's */
    int64_t sync_ns;            /* when the last SYNC was sent */
    int64_t complete_ns;        /* when this cycle's last TPDO arrived, 0 until then */
    int64_t next_heartbeat_ns;  /* the master's own heartbeat (0x700 + master_node_id) */
} cia402_master;

/** The 0x60A9 code (SI unit velocity) of a velocity unit ("rpm" 0x00B44700, ...). */
uint32_t cia402_velocity_si_code(bench_velocity_unit u);

/** The 0x60C2 interpolation time period of a period: value (sub 1) and exponent of ten (sub 2),
 *  value <= 255; -1 when the period cannot be written so exactly. */
int cia402_interpolation_period(double period, uint8_t *value, int8_t *exponent);

/** Async-signal-safe: disable voltage at zero torque (RPDO), SYNC, NMT pre-operational to each
 *  drive, sent with the transport's raw send. For the fatal-signal handler. */
void cia402_emergency_stop(cia402_master *m);

/** Decode a statusword. */
cia402_state cia402_decode(uint16_t statusword);

/** Name of a state ("Operation Enabled", ...). */
const char *cia402_state_name(cia402_state s);

/** Controlword that moves a drive in state s one step towards Operation Enabled
 *  (fault reset only when allow_reset; from Fault otherwise: disable voltage). */
uint16_t cia402_controlword_towards_enabled(cia402_state s, int allow_reset);

/** Joint angle (rad) from position actual of axis i (offset + polarity x counts / (cpr x gear)). */
double cia402_position_rad(const bench_cia402_config *cfg, int i, int32_t counts);

/** Joint velocity (rad/s) from velocity actual of axis i in its velocity_unit. */
double cia402_velocity_rad_s(const bench_cia402_config *cfg, int i, int32_t raw);

/** Joint torque (N.m) from per-mille of the rated torque (motor side N.m, times gear and polarity). */
double cia402_torque_nm(const bench_cia402_config *cfg, int i, double rated_Nm, int16_t permille);

/** Per-mille target torque for a joint torque; clamped to +-max_permille (the drive's own limit). */
int16_t cia402_torque_permille(const bench_cia402_config *cfg, int i, double rated_Nm,
                               uint16_t max_permille, double tau);

/** Per node: NMT reset communication and its boot-up, identity check (0x1000, 0x1018), every
 *  default PDO disabled, the config's vendor SDO writes read back, the PDO layout, SYNC,
 *  0x1006/0x1007/0x60C2, heartbeats (0x1017, 0x1016 consuming the master's), 0x6007/0x605A,
 *  mode 10 confirmed on 0x6061, units (0x60A9) and torque scaling, NMT start. Drives stay disabled.
 *  0, or a BENCH_FAULT_* and msg naming node, object, expected and found. */
int cia402_start(cia402_master *m, bench_can *bus, const bench_cia402_config *cfg, double period,
                 char *msg, size_t msg_len);

/** The homing run (mode 6, 0x6098 = homing_method, 0x607C from home_position): 0x6060 = 6
 *  confirmed on 0x6061, the drives enabled at zero torque, homing started (controlword bit 4),
 *  homing attained (statusword bits 12 and 10, not 13) awaited within homing_timeout, the
 *  drives disabled, 0x6060 = 10 confirmed again. 0, or a BENCH_FAULT_* and msg. */
int cia402_home(cia402_master *m, int free_running, char *msg, size_t msg_len);

/** Drain what came since the last window (late cyclic TPDOs are counted and discarded), send
 *  SYNC and open the next cycle's window. 0, or BENCH_FAULT_BACKEND. */
int cia402_sync(cia402_master *m, char *msg, size_t msg_len);

/** Cycle k's window: receive frames until both drives sent their cyclic TPDOs or until
 *  deadline_ns (to deadline_ns when a drive is recovering from a stale or late cycle, so that
 *  a second frame in the window is seen), then check heartbeats, EMCY, drive states and lost
 *  PDOs. A drive's data is cycle k's (d->cycle = k) only when each cyclic TPDO arrived exactly
 *  once in the window; a frame after the window closed is late and discarded (never taken as
 *  the next cycle's). 0, or a BENCH_FAULT_* and msg. */
int cia402_collect(cia402_master *m, int64_t deadline_ns, int require_enabled, char *msg, size_t msg_len);

/** Why drive i has no valid data of this cycle ("node 1: cycle 812: TPDO1: nothing arrived in
 *  the window"); "" when it has. After cia402_collect. */
void cia402_stale_reason(const cia402_master *m, int i, char *buf, size_t len);

/** Send both RPDOs: the drives' controlwords and the target torques (N.m); then the master's
 *  heartbeat when due (after the RPDOs: outside the TPDO window, from the control loop). */
int cia402_send_rpdo(cia402_master *m, const double tau[2], char *msg, size_t msg_len);

/** Expedited SDO download of 'size' bytes (1, 2 or 4) to node; 0 or -1 with msg. */
int cia402_sdo_write(cia402_master *m, int node, uint16_t index, uint8_t sub, uint32_t value, int size,
                     char *msg, size_t msg_len);

/** Expedited SDO upload; 0 or -1 with msg. */
int cia402_sdo_read(cia402_master *m, int node, uint16_t index, uint8_t sub, uint32_t *value,
                    char *msg, size_t msg_len);

/** Send an NMT command (0x01 start, 0x02 stop, 0x80 pre-operational, 0x82 reset communication). */
int cia402_nmt(cia402_master *m, uint8_t command, uint8_t node);

#ifdef __cplusplus
}
#endif
#endif
