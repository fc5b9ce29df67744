/* The CAN bus budget of the cia402 backend's PDO layout: worst-case frame lengths with bit
 * stuffing, frames per cycle, bus load and the window from SYNC to the last TPDO. Checked
 * when the config is read, so an over-budget layout is refused before anything is opened. */
#ifndef BENCH_BUS_H
#define BENCH_BUS_H

#include <stddef.h>
#include <stdint.h>

#include "bench_config.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Worst-case bits on the wire of a classic CAN frame with an 11-bit id and n data bytes, with
 *  the most bit stuffing possible and the 3-bit intermission: 47 + 8n + floor((34 + 8n - 1) / 4)
 *  (Davis, Burns, Bril, Lukkien, "CAN schedulability analysis refuted, revisited and revised",
 *  2007, standard frames g = 34): 55 bits for SYNC, 135 for 8 data bytes. */
int bench_can_frame_bits(int data_bytes);

/** One PDO of the layout: its mapping entries and when it is sent. */
typedef struct {
    int on_sync;          /* 1: transmission type 1 (each SYNC); 0: type 255, on change (inhibit time) */
    int n;                /* mapped objects */
    uint32_t map[8];      /* CiA 301 mapping entries: index << 16 | subindex << 8 | bits */
} bench_pdo;

#define BENCH_MAX_TPDO 4

/** The PDOs of one drive: TPDO1.. (COB-ID 0x180 + 0x100 k + node) and RPDO1. The one place the
 *  layout is written down: cia402.c maps and decodes it, the budget counts it. */
typedef struct {
    int n_tpdo;
    bench_pdo tpdo[BENCH_MAX_TPDO];
    bench_pdo rpdo;
} bench_pdo_layout;

/** The layout of axis i (0, 1) under the config's pdo_layout. */
void bench_pdo_layout_of(const bench_cia402_config *c, int axis, bench_pdo_layout *l);

/** Data bytes of a PDO (the sum of its mapped objects). */
int bench_pdo_bytes(const bench_pdo *p);

/** The bits (1 << k: TPDO k+1) of a layout's TPDOs sent on SYNC: what a complete cycle has. */
unsigned bench_pdo_cyclic_mask(const bench_pdo_layout *l);

/** The budget of one configuration. */
typedef struct {
    int frames_per_cycle;     /* SYNC + cyclic TPDOs + RPDOs */
    double bits_per_cycle;    /* worst case, cyclic frames plus the share of event/heartbeat frames */
    double load;              /* bits_per_cycle / (bit_rate x period) */
    int n_cyclic, n_event, n_heartbeat; /* frames counted in the window, besides the SYNC */
    double window_s;          /* SYNC -> last cyclic TPDO, worst case: the SYNC, then every drive
                                 frame that can come in one window (cyclic TPDOs, on-change TPDOs at
                                 most once per inhibit time, heartbeats), all in the same cycle */
    double window_limit_s;    /* tpdo_window x period */
    double after_s;           /* the RPDOs and the master's heartbeat, sent after the window */
    double after_limit_s;     /* period - window_limit_s: they must end before the next SYNC */
    double load_limit;        /* refused above this load */
} bench_bus_budget;

/** Compute the budget; 0 when it fits, -1 with the reason and the numbers in msg. */
int bench_bus_budget_compute(const bench_cia402_config *c, double period, bench_bus_budget *b,
                             char *msg, size_t msg_len);

/** One line of the numbers ("bus 1000 kbit/s, compact layout: 5 frames ... load 54.5 % ..."). */
void bench_bus_budget_format(const bench_cia402_config *c, const bench_bus_budget *b, char *buf, size_t len);

#ifdef __cplusplus
}
#endif
#endif
