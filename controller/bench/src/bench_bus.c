/* CAN bus budget (see bench_bus.h). */
#include "bench_bus.h"

#include <math.h>
#include <stdio.h>

/* Above this worst-case load a cycle has no room for SDO answers, EMCYs or a retransmission. */
#define BUS_LOAD_LIMIT 0.8

int bench_can_frame_bits(int n) { return 47 + 8 * n + (34 + 8 * n - 1) / 4; }

int bench_bus_budget_compute(const bench_cia402_config *c, double period, bench_bus_budget *b,
                             char *msg, size_t msg_len) {
    const int sync = bench_can_frame_bits(0), rpdo = bench_can_frame_bits(4), hb = bench_can_frame_bits(1);
    int tpdo_bits, n_tpdo, largest;
    double event_bits = 0;
    if (c->pdo_layout == 0) { /* compact: position + velocity on SYNC, statusword + mode on change */
        tpdo_bits = 2 * bench_can_frame_bits(8);
        n_tpdo = 2;
        largest = bench_can_frame_bits(8);
        double every = fmax(period, c->status_inhibit); /* at most one per inhibit time */
        event_bits = 2 * bench_can_frame_bits(3) * period / every;
    } else { /* full: statusword + position + mode, velocity + torque, both on SYNC */
        tpdo_bits = 2 * bench_can_frame_bits(7) + 2 * bench_can_frame_bits(6);
        n_tpdo = 4;
        largest = bench_can_frame_bits(7);
    }
    const double heartbeat_bits = hb * period / c->master_heartbeat_period + 2.0 * hb * period / c->heartbeat_period;
    b->frames_per_cycle = 1 + n_tpdo + 2;
    b->bits_per_cycle = sync + tpdo_bits + 2 * rpdo + event_bits + heartbeat_bits;
    b->load = b->bits_per_cycle / (c->bit_rate * period);
    /* the SYNC waits for at most one frame already on the wire; the TPDOs follow it */
    b->window_s = (largest + sync + tpdo_bits) / c->bit_rate;
    b->window_limit_s = c->tpdo_window * period;
    b->load_limit = BUS_LOAD_LIMIT;
    if (b->window_s > b->window_limit_s) {
        snprintf(msg, msg_len, "SYNC to the last TPDO takes up to %.0f us at %.0f kbit/s (%d TPDOs of the %s "
                 "layout), more than tpdo_window x period = %.0f us", b->window_s * 1e6, c->bit_rate * 1e-3,
                 n_tpdo, c->pdo_layout ? "full" : "compact", b->window_limit_s * 1e6);
        return -1;
    }
    if (b->load > b->load_limit) {
        snprintf(msg, msg_len, "worst-case bus load %.1f %% (%.0f bits per %.0f us cycle at %.0f kbit/s) is "
                 "above %.0f %%", b->load * 100, b->bits_per_cycle, period * 1e6, c->bit_rate * 1e-3,
                 b->load_limit * 100);
        return -1;
    }
    return 0;
}

void bench_bus_budget_format(const bench_cia402_config *c, const bench_bus_budget *b, char *buf, size_t len) {
    snprintf(buf, len, "bus %.0f kbit/s, %s layout: %d frames per cycle, %.0f bits worst case, load %.1f %% "
             "(limit %.0f %%), SYNC to last TPDO %.0f us (limit %.0f us)", c->bit_rate * 1e-3,
             c->pdo_layout ? "full" : "compact", b->frames_per_cycle, b->bits_per_cycle, b->load * 100,
             b->load_limit * 100, b->window_s * 1e6, b->window_limit_s * 1e6);
}
