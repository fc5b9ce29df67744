/* The CAN bus budget of the cia402 backend's PDO layout: worst-case frame lengths with bit
 * stuffing, frames per cycle, bus load and the window from SYNC to the last TPDO. Checked
 * when the config is read, so an over-budget layout is refused before anything is opened. */
#ifndef BENCH_BUS_H
#define BENCH_BUS_H

#include <stddef.h>

#include "bench_config.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Worst-case bits on the wire of a classic CAN frame with an 11-bit id and n data bytes, with
 *  the most bit stuffing possible and the 3-bit intermission: 47 + 8n + floor((34 + 8n - 1) / 4)
 *  (Davis, Burns, Bril, Lukkien, "CAN schedulability analysis refuted, revisited and revised",
 *  2007, standard frames g = 34): 55 bits for SYNC, 135 for 8 data bytes. */
int bench_can_frame_bits(int data_bytes);

/** The budget of one configuration. */
typedef struct {
    int frames_per_cycle;     /* SYNC + cyclic TPDOs + RPDOs */
    double bits_per_cycle;    /* worst case, cyclic frames plus the share of event/heartbeat frames */
    double load;              /* bits_per_cycle / (bit_rate x period) */
    double window_s;          /* SYNC -> last cyclic TPDO, worst case (one frame of blocking) */
    double window_limit_s;    /* tpdo_window x period */
    double load_limit;        /* refused above this load */
} bench_bus_budget;

/** Compute the budget; 0 when it fits, -1 with the reason and the numbers in msg. */
int bench_bus_budget_compute(const bench_cia402_config *c, double period, bench_bus_budget *b,
                             char *msg, size_t msg_len);

/** One line of the numbers ("bus 1000 kbit/s: 4 frames ... load 54.5 % ..."). */
void bench_bus_budget_format(const bench_cia402_config *c, const bench_bus_budget *b, char *buf, size_t len);

#ifdef __cplusplus
}
#endif
#endif
