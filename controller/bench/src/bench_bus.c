/* CAN bus budget and the PDO layout (see bench_bus.h). */
#include "bench_bus.h"

#include <math.h>
#include <stdio.h>

/* Above this worst-case load a cycle has no room for SDO answers, EMCYs or a retransmission. */
#define BUS_LOAD_LIMIT 0.8

int bench_can_frame_bits(int n) { return 47 + 8 * n + (34 + 8 * n - 1) / 4; }

/* mapping entries: index, subindex, bits */
#define OBJ(index, sub, bits) ((uint32_t)(index) << 16 | (uint32_t)(sub) << 8 | (uint32_t)(bits))
#define STATUSWORD OBJ(0x6041, 0, 16)
#define MODE_DISPLAY OBJ(0x6061, 0, 8)
#define POSITION OBJ(0x6064, 0, 32)
#define VELOCITY OBJ(0x606C, 0, 32)
#define TORQUE OBJ(0x6077, 0, 16)

void bench_pdo_layout_of(const bench_cia402_config *c, int axis, bench_pdo_layout *l) {
    static const bench_pdo_layout compact = {
        /* position + velocity on SYNC (8 bytes, full: no room for a counter); the statusword
         * and the mode display on change */
        .n_tpdo = 2,
        .tpdo = {{1, 2, {POSITION, VELOCITY}}, {0, 2, {STATUSWORD, MODE_DISPLAY}}},
        .rpdo = {1, 2, {OBJ(0x6040, 0, 16), OBJ(0x6071, 0, 16)}},
    };
    static const bench_pdo_layout full = {
        .n_tpdo = 2,
        .tpdo = {{1, 3, {STATUSWORD, POSITION, MODE_DISPLAY}}, {1, 2, {VELOCITY, TORQUE}}},
        .rpdo = {1, 2, {OBJ(0x6040, 0, 16), OBJ(0x6071, 0, 16)}},
    };
    *l = c->pdo_layout == 0 ? compact : full;
    /* the passive-joint encoder on this drive's auxiliary input (CiA 402 0x60E4, additional
     * position actual value): TPDO3 on SYNC, a cyclic TPDO like the others (cycle tags) */
    if (c->passive_node && c->passive_node == c->node_id[axis])
        l->tpdo[l->n_tpdo++] = (bench_pdo){1, 1, {OBJ(0x60E4, c->passive_sub, 32)}};
}

/* ", passive encoder 0x60E4:01 in TPDO3 of node 1" when there is one, for the messages */
static const char *passive_note(const bench_cia402_config *c, char *buf, size_t len) {
    if (!c->passive_node) return "";
    snprintf(buf, len, ", passive encoder 0x60E4:%02X in TPDO3 of node %d", c->passive_sub, c->passive_node);
    return buf;
}

unsigned bench_pdo_cyclic_mask(const bench_pdo_layout *l) {
    unsigned mask = 0;
    for (int k = 0; k < l->n_tpdo; ++k)
        if (l->tpdo[k].on_sync) mask |= 1u << k;
    return mask;
}

int bench_pdo_bytes(const bench_pdo *p) {
    int bits = 0;
    for (int k = 0; k < p->n; ++k) bits += (int)(p->map[k] & 0xFFu);
    return bits / 8;
}

/* How many frames sent at most once per `every` seconds can fall into a window of w seconds. */
static int at_most(double w, double every) { return 1 + (int)floor(w / every); }

int bench_bus_budget_compute(const bench_cia402_config *c, double period, bench_bus_budget *b,
                             char *msg, size_t msg_len) {
    const int sync = bench_can_frame_bits(0), hb = bench_can_frame_bits(1);
    const double W = c->tpdo_window * period;
    double cyclic_bits = 0, event_window_bits = 0, event_share_bits = 0, rpdo_bits = 0;
    int n_cyclic = 0, n_event = 0, has_event = 0;
    for (int i = 0; i < 2; ++i) {
        bench_pdo_layout l;
        bench_pdo_layout_of(c, i, &l);
        rpdo_bits += bench_can_frame_bits(bench_pdo_bytes(&l.rpdo));
        for (int k = 0; k < l.n_tpdo; ++k) {
            const int bits = bench_can_frame_bits(bench_pdo_bytes(&l.tpdo[k]));
            if (l.tpdo[k].on_sync) {
                cyclic_bits += bits;
                n_cyclic++;
                continue;
            }
            has_event = 1;
            if (c->status_inhibit <= 0) continue; /* refused below */
            const int n = at_most(W, c->status_inhibit);
            event_window_bits += n * bits;
            n_event += n;
            event_share_bits += bits * period / fmax(period, c->status_inhibit);
        }
    }
    const int n_hb = 2 * at_most(W, c->heartbeat_period); /* the drives' heartbeats */
    const double heartbeat_share = hb * period / c->master_heartbeat_period + 2.0 * hb * period / c->heartbeat_period;
    b->n_cyclic = n_cyclic;
    b->n_event = n_event;
    b->n_heartbeat = n_hb;
    b->frames_per_cycle = 1 + n_cyclic + 2;
    b->bits_per_cycle = sync + cyclic_bits + rpdo_bits + event_share_bits + heartbeat_share;
    b->load = b->bits_per_cycle / (c->bit_rate * period);
    /* Every drive frame that can come in one window ends before the last cyclic TPDO in the
     * worst case: a drive needs time after the SYNC to queue its TPDOs, so even frames of lower
     * priority (higher COB-ID: on-change TPDOs, heartbeats) win the bus meanwhile. The master
     * sends nothing in the window (its heartbeat follows the RPDOs), so no other frame is on
     * the wire when the SYNC is due: the RPDOs and the heartbeat end before it (checked). */
    b->window_s = (sync + cyclic_bits + event_window_bits + n_hb * hb) / c->bit_rate;
    b->window_limit_s = W;
    b->after_s = (rpdo_bits + hb) / c->bit_rate;
    b->after_limit_s = period - W;
    b->load_limit = BUS_LOAD_LIMIT;
    if (has_event && c->status_inhibit <= 0) {
        snprintf(msg, msg_len, "status_inhibit = 0: the on-change statusword TPDO has no bound per cycle (a "
                 "statusword bit such as 11, internal limit active, may toggle every cycle): give an inhibit "
                 "time of at least the period");
        return -1;
    }
    char note[64], fix[128];
    /* what would fit: the window must hold the TPDOs, the rest of the period the RPDOs */
    const double w_min = b->window_s / period, w_max = 1.0 - b->after_s / period;
    if (w_min <= w_max)
        snprintf(fix, sizeof fix, "; it fits with tpdo_window in [%.3f, %.3f]", w_min, w_max);
    else
        snprintf(fix, sizeof fix, "; no tpdo_window fits this layout at this rate and bit rate");
    if (b->window_s > b->window_limit_s) {
        snprintf(msg, msg_len, "SYNC to the last TPDO takes up to %.0f us at %.0f kbit/s (SYNC, %d TPDOs on SYNC, "
                 "%d on change, %d drive heartbeats in one window, %s layout%s), more than tpdo_window x period = "
                 "%.0f us%s", b->window_s * 1e6, c->bit_rate * 1e-3, n_cyclic, n_event, n_hb,
                 c->pdo_layout ? "full" : "compact", passive_note(c, note, sizeof note), b->window_limit_s * 1e6,
                 fix);
        return -1;
    }
    if (b->after_s > b->after_limit_s) {
        snprintf(msg, msg_len, "the RPDOs and the master heartbeat take %.0f us at %.0f kbit/s after the TPDO "
                 "window, more than the %.0f us between the window's end (tpdo_window = %g) and the next SYNC%s",
                 b->after_s * 1e6, c->bit_rate * 1e-3, b->after_limit_s * 1e6, c->tpdo_window, fix);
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
    char note[64];
    snprintf(buf, len, "bus %.0f kbit/s, %s layout%s: %d frames per cycle, %.0f bits worst case, load %.1f %% "
             "(limit %.0f %%), SYNC to last TPDO %.0f us worst case (SYNC + %d TPDOs on SYNC + %d on change + "
             "%d heartbeats; limit %.0f us), RPDOs + master heartbeat %.0f us after it (limit %.0f us)",
             c->bit_rate * 1e-3, c->pdo_layout ? "full" : "compact", passive_note(c, note, sizeof note),
             b->frames_per_cycle, b->bits_per_cycle,
             b->load * 100, b->load_limit * 100, b->window_s * 1e6, b->n_cyclic, b->n_event, b->n_heartbeat,
             b->window_limit_s * 1e6, b->after_s * 1e6, b->after_limit_s * 1e6);
}
