/* CANopen CiA 402 master for two drives in cyclic synchronous torque mode
 * (mode 10): NMT, expedited SDO client, PDO mapping, SYNC-driven PDOs, the 402
 * state machine, heartbeat and EMCY supervision, unit scaling (NOTES.md). */
#ifndef BENCH_CIA402_H
#define BENCH_CIA402_H

#include <stddef.h>
#include <stdint.h>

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
    int32_t position, velocity; /* counts, counts/s */
    int16_t torque;             /* per-mille of rated torque */
    unsigned fresh;             /* bit 0: TPDO1, bit 1: TPDO2 received since the last SYNC */
    int missed;                 /* consecutive cycles without both TPDOs */
    int64_t last_heartbeat_ns;
    int heartbeat_seen, booted;
    uint8_t nmt_state;
    int emcy;                   /* an EMCY with a nonzero code arrived */
    uint16_t emcy_code;
    uint8_t emcy_register;
    uint32_t rated_mNm;         /* 0x6076 read at start-up */
    uint16_t max_permille;      /* 0x6072 written at start-up */
    uint16_t controlword;       /* sent in the next RPDO */
    int reset_sent;             /* cycles a fault reset has been held (fault_reset = true) */
} cia402_drive;

/** The master. */
typedef struct {
    bench_can *bus;
    bench_cia402_config cfg;
    double period;
    cia402_drive d[2];
} cia402_master;

/** Decode a statusword. */
cia402_state cia402_decode(uint16_t statusword);

/** Name of a state ("Operation Enabled", ...). */
const char *cia402_state_name(cia402_state s);

/** Controlword that moves a drive in state s one step towards Operation Enabled
 *  (fault reset only when allow_reset; from Fault otherwise: disable voltage). */
uint16_t cia402_controlword_towards_enabled(cia402_state s, int allow_reset);

/** Joint angle (rad) from encoder counts of axis i. */
double cia402_position_rad(const bench_cia402_config *cfg, int i, int32_t counts);

/** Joint velocity (rad/s) from counts/s of axis i. */
double cia402_velocity_rad_s(const bench_cia402_config *cfg, int i, int32_t counts_per_s);

/** Joint torque (N.m) from per-mille of the rated torque (motor side, times the gear). */
double cia402_torque_nm(const bench_cia402_config *cfg, int i, uint32_t rated_mNm, int16_t permille);

/** Per-mille target torque for a joint torque; clamped to +-max_permille (the drive's own limit). */
int16_t cia402_torque_permille(const bench_cia402_config *cfg, int i, uint32_t rated_mNm,
                               uint16_t max_permille, double tau);

/** NMT reset, boot-ups, SDO configuration (PDO mapping, mode 10, torque scaling, SYNC,
 *  heartbeat), NMT start. Drives stay disabled. 0, or a BENCH_FAULT_* and msg. */
int cia402_start(cia402_master *m, bench_can *bus, const bench_cia402_config *cfg, double period,
                 char *msg, size_t msg_len);

/** Send SYNC and clear the fresh flags. 0, or BENCH_FAULT_BACKEND. */
int cia402_sync(cia402_master *m, char *msg, size_t msg_len);

/** Receive frames until both drives sent both TPDOs or until deadline_ns, then check
 *  heartbeats, EMCY, drive states and lost PDOs. 0, or a BENCH_FAULT_* and msg. */
int cia402_collect(cia402_master *m, int64_t deadline_ns, int require_enabled, char *msg, size_t msg_len);

/** Send both RPDOs: the drives' controlwords and the target torques (N.m). */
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
