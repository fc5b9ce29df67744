/* The CiA 402 backend: two drives, SYNC-driven cyclic synchronous torque (see bench_backend.h). */
#define _GNU_SOURCE
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bench_backend.h"
#include "bench_bus.h"
#include "bench_cia402.h"
#include "bench_rt.h"
#include "bench_signals.h"

typedef struct {
    bench_backend base;
    cia402_master m;
    bench_can *bus;
    int free_running;
    int64_t period_ns;
    int enabled;
    double prev_q[2], prev_qd[2]; /* velocity_source = "difference": the last sample, its cycle */
    uint32_t prev_cycle[2];
    int have_prev[2];
    /* the last cycle whose TPDOs came in time from both drives: what the law sees when an axis
     * misses the window, so it never mixes values of different cycles */
    int32_t snap_pos[2], snap_vel[2], snap_passive;
    int16_t snap_torque[2];       /* 0x6077 (full layout): the torque that acted up to that SYNC */
    uint32_t snap_cycle;
    int have_snap;
    int passive_axis;             /* the drive reading the passive encoder (0x60E4), -1 = none */
    bench_passive_config passive; /* its scaling */
} cia_backend;

/* The passive encoder's angle (rad) from its 0x60E4 counts: phi1, or phi1 - q1 on the elbow. */
static double passive_rad(const cia_backend *c, int32_t counts) {
    return c->passive.offset + c->passive.polarity * 2.0 * M_PI * (double)counts / c->passive.counts_per_rev;
}

/* Convert the last TPDOs; a drive's invalid marker (INT32_MIN) is a bad measurement. */
static int convert(cia_backend *c, bench_meas *me, char *msg, size_t msg_len) {
    memset(me, 0, sizeof *me);
    me->bus_latency = c->m.complete_ns ? (double)(c->m.complete_ns - c->m.sync_ns) * 1e-9 : -1.0;
    for (int i = 0; i < 2; ++i) /* values are tagged with the SYNC cycle whose window they came in */
        if (c->m.d[i].cycle != c->m.cycle) {
            if (!me->stale) cia402_stale_reason(&c->m, i, me->stale_why, sizeof me->stale_why);
            me->stale |= 1u << i;
        }
    if (!me->stale || !c->have_snap) {
        for (int i = 0; i < 2; ++i) {
            c->snap_pos[i] = c->m.d[i].position;
            c->snap_vel[i] = c->m.d[i].velocity;
            c->snap_torque[i] = c->m.d[i].torque;
        }
        if (c->passive_axis >= 0) c->snap_passive = c->m.d[c->passive_axis].additional_position;
        c->snap_cycle = c->m.cycle;
        c->have_snap = 1;
    }
    for (int i = 0; i < 2; ++i) {
        const cia402_drive *d = &c->m.d[i];
        const int32_t position = c->snap_pos[i], velocity = c->snap_vel[i];
        if (position == INT32_MIN || velocity == INT32_MIN) {
            snprintf(msg, msg_len, "node %d: %s = %d is the drive's invalid-value marker (sensor NaN)",
                     d->node, position == INT32_MIN ? "position actual 0x6064" : "velocity actual 0x606C",
                     (int)INT32_MIN);
            return BENCH_FAULT_BAD_MEASUREMENT;
        }
        me->q[i] = cia402_position_rad(&c->m.cfg, i, position);
        if (c->m.cfg.velocity_from_drive[i]) {
            me->qd[i] = cia402_velocity_rad_s(&c->m.cfg, i, velocity);
        } else { /* backward difference over the cycles between the two samples */
            const uint32_t dk = c->snap_cycle - c->prev_cycle[i];
            me->qd[i] = c->have_prev[i] && dk > 0 ? (me->q[i] - c->prev_q[i]) / (dk * c->m.period)
                                                  : c->have_prev[i] ? c->prev_qd[i] : 0.0;
            if (!c->have_prev[i] || dk > 0) {
                c->prev_q[i] = me->q[i];
                c->prev_qd[i] = me->qd[i];
                c->prev_cycle[i] = c->snap_cycle;
                c->have_prev[i] = 1;
            }
        }
        me->tau_actual[i] =
            c->m.cfg.pdo_layout ? cia402_torque_nm(&c->m.cfg, i, d->rated_Nm, c->snap_torque[i]) : NAN;
    }
    if (c->passive_axis >= 0) { /* of the same cycle as q (the snapshot) */
        if (c->snap_passive == INT32_MIN) {
            snprintf(msg, msg_len, "node %d: additional position actual value 0x60E4:%02X (the passive encoder) = %d "
                     "is the drive's invalid-value marker", c->m.d[c->passive_axis].node, c->m.cfg.passive_sub,
                     (int)INT32_MIN);
            return BENCH_FAULT_BAD_MEASUREMENT;
        }
        me->has_passive_angle = 1;
        me->passive_angle = passive_rad(c, c->snap_passive) + (c->passive.elbow ? me->q[0] : 0.0);
    }
    me->has_pose = 0;
    me->x = me->y = me->kappa = me->phi[0] = me->phi[1] = NAN;
    return 0;
}

/* One bus cycle: SYNC now, TPDOs until the deadline: in the real-time loop a share of the
 * period (tpdo_window), else (free-running, and the start-up before the loop) tpdo_timeout. */
static int cycle(cia_backend *c, int64_t deadline_ns, int require_enabled, char *msg, size_t msg_len) {
    int rc = cia402_sync(&c->m, msg, msg_len);
    if (rc) return rc;
    int in_rt_loop = !c->free_running && c->enabled;
    int64_t start = deadline_ns && in_rt_loop ? deadline_ns : bench_now_ns();
    int64_t wait = in_rt_loop ? (int64_t)(c->m.cfg.tpdo_window * (double)c->period_ns)
                              : (int64_t)(c->m.cfg.tpdo_timeout * 1e9);
    return cia402_collect(&c->m, start + wait, require_enabled, msg, msg_len);
}

static int cia_read_initial(bench_backend *b, bench_meas *me, char *msg, size_t msg_len) {
    cia_backend *c = (cia_backend *)b;
    const double zero[2] = {0, 0};
    if (c->m.cfg.homing) { /* the position is defined by the homing run, then checked */
        int rc = cia402_home(&c->m, c->free_running, msg, msg_len);
        if (rc) return rc;
    }
    /* a few cycles at zero torque, disabled: until both drives answered */
    for (int k = 0; k < 10 * c->m.cfg.tpdo_max_missed; ++k) {
        int64_t t = bench_now_ns();
        int rc = cycle(c, 0, 0, msg, msg_len);
        if (rc) return rc;
        if (c->m.d[0].cycle == c->m.cycle && c->m.d[1].cycle == c->m.cycle) {
            rc = convert(c, me, msg, msg_len);
            c->have_prev[0] = c->have_prev[1] = 0; /* not a sample: the difference starts in the loop */
            return rc;
        }
        if ((rc = cia402_send_rpdo(&c->m, zero, msg, msg_len))) return rc;
        if (!c->free_running) bench_sleep_until(t + c->period_ns);
    }
    snprintf(msg, msg_len, "no TPDOs from the drives after start-up");
    return BENCH_FAULT_PDO_LOST;
}

static int cia_enable(bench_backend *b, char *msg, size_t msg_len) {
    cia_backend *c = (cia_backend *)b;
    const double zero[2] = {0, 0};
    int64_t t0 = bench_now_ns(), deadline = t0 + (int64_t)(c->m.cfg.enable_timeout * 1e9);
    int64_t next = t0;
    /* Operation Enabled counts only from a statusword sent after this started: an on-change one
     * may still say what a drive was before (e.g. enabled for the homing run, the disable after
     * it held back by the inhibit time) */
    c->m.d[0].status_seen = c->m.d[1].status_seen = 0;
    for (;;) {
        if (!c->free_running) bench_sleep_until(next);
        int rc = cycle(c, c->free_running ? 0 : next, 0, msg, msg_len);
        if (rc) return rc;
        int ready = 1;
        for (int i = 0; i < 2; ++i) {
            cia402_drive *d = &c->m.d[i];
            cia402_state s = cia402_decode(d->statusword);
            if (s == CIA402_FAULT) {
                /* one reset only, on request: a rising edge of bit 7 (0x00 was sent before),
                 * held for up to 10 cycles for the drive to leave Fault, and at least twice the
                 * statusword TPDO's inhibit time (the new state may be held back that long) */
                const int64_t now = bench_now_ns();
                if (d->reset_sent == 0) d->reset_ns = now;
                const int64_t hold = (int64_t)(2e9 * c->m.cfg.status_inhibit);
                if (!c->m.cfg.fault_reset || (d->reset_sent > 10 && now - d->reset_ns > hold)) {
                    snprintf(msg, msg_len, "node %d: drive in Fault (statusword 0x%04X)%s", d->node,
                             d->statusword, c->m.cfg.fault_reset ? " after a fault reset"
                                                                 : "; fault_reset = false: not resetting");
                    return BENCH_FAULT_DRIVE_FAULT;
                }
                d->controlword = CIA402_CW_FAULT_RESET;
                d->reset_sent++;
            } else {
                d->controlword = cia402_controlword_towards_enabled(s, 0);
            }
            ready &= s == CIA402_OPERATION_ENABLED && d->status_seen;
        }
        if (ready) {
            c->m.d[0].emcy = c->m.d[1].emcy = 0; /* start-up EMCYs were answered by the reset */
            c->enabled = 1;
            return 0;
        }
        if ((rc = cia402_send_rpdo(&c->m, zero, msg, msg_len))) return rc;
        if (bench_now_ns() > deadline) {
            int i = cia402_decode(c->m.d[0].statusword) == CIA402_OPERATION_ENABLED ? 1 : 0;
            snprintf(msg, msg_len, "node %d: not Operation Enabled within enable_timeout = %g s (%s, "
                     "statusword 0x%04X)", c->m.d[i].node, c->m.cfg.enable_timeout,
                     cia402_state_name(cia402_decode(c->m.d[i].statusword)), c->m.d[i].statusword);
            return BENCH_FAULT_ENABLE;
        }
        next += c->period_ns;
    }
}

static int cia_measure(bench_backend *b, int64_t deadline_ns, bench_meas *me, char *msg, size_t msg_len) {
    cia_backend *c = (cia_backend *)b;
    int rc = cycle(c, deadline_ns, c->enabled, msg, msg_len);
    if (rc) return rc;
    return convert(c, me, msg, msg_len);
}

static int cia_apply(bench_backend *b, const double tau[2], double dt, char *msg, size_t msg_len) {
    (void)dt; /* the drives hold the torque until the next RPDO */
    cia_backend *c = (cia_backend *)b;
    return cia402_send_rpdo(&c->m, tau, msg, msg_len);
}

static void cia_disable(bench_backend *b) {
    cia_backend *c = (cia_backend *)b;
    const double zero[2] = {0, 0};
    char msg[256];
    /* zero torque with voltage disabled, repeated over a few SYNC cycles (a lost frame is survivable) */
    for (int i = 0; i < 2; ++i) c->m.d[i].controlword = CIA402_CW_DISABLE_VOLTAGE;
    for (int k = 0; k < 5; ++k) {
        int64_t t = bench_now_ns();
        cia402_send_rpdo(&c->m, zero, msg, sizeof msg);
        cia402_sync(&c->m, msg, sizeof msg);
        cia402_collect(&c->m, t + (c->free_running ? (int64_t)(c->m.cfg.tpdo_timeout * 1e9) : c->period_ns),
                       0, msg, sizeof msg);
        if (!c->free_running) bench_sleep_until(t + c->period_ns);
    }
    c->enabled = 0;
}

static void cia_close(bench_backend *b) {
    cia_backend *c = (cia_backend *)b;
    bench_signals_set_emergency(NULL, NULL);
    for (int i = 0; i < 2; ++i) /* back to pre-operational: PDOs stop */
        cia402_nmt(&c->m, 0x80, (uint8_t)c->m.d[i].node);
    c->bus->close(c->bus);
    free(c);
}

static void emergency(void *arg) { cia402_emergency_stop(&((cia_backend *)arg)->m); }

bench_backend *bench_cia402_backend_open(const bench_config *cfg, char *msg, size_t msg_len) {
    const bench_cia402_config *cc = &cfg->cia402;
    bench_can *bus = cc->transport == BENCH_TRANSPORT_UDP
                         ? bench_can_udp_open(cc->udp_port, cc->udp_peer_port, msg, msg_len)
                         : bench_can_socketcan_open(cc->interface, msg, msg_len);
    if (!bus) return NULL;
    cia_backend *c = calloc(1, sizeof *c);
    if (!c) {
        bus->close(bus);
        snprintf(msg, msg_len, "cia402 backend: out of memory");
        return NULL;
    }
    c->bus = bus;
    c->passive_axis = !cc->passive_node ? -1 : cc->passive_node == cc->node_id[0] ? 0 : 1;
    c->passive = cfg->passive;
    c->free_running = cfg->timing == BENCH_TIMING_FREE;
    c->period_ns = (int64_t)llround(cfg->period * 1e9);
    c->m.bus = bus; /* the emergency routine may run during the start-up */
    bench_signals_set_emergency(emergency, c);
    if (cia402_start(&c->m, bus, cc, cfg->period, msg, msg_len) != 0) {
        bench_signals_set_emergency(NULL, NULL);
        for (int i = 0; i < 2; ++i) cia402_nmt(&c->m, 0x80, (uint8_t)cc->node_id[i]);
        bus->close(bus);
        free(c);
        return NULL;
    }
    c->base = (bench_backend){.name = "cia402", .read_initial = cia_read_initial, .enable = cia_enable,
                              .measure = cia_measure, .apply = cia_apply, .disable = cia_disable,
                              .close = cia_close};
    return &c->base;
}

int bench_cia402_check(const bench_config *cfg_in, FILE *out, char *msg, size_t msg_len) {
    static bench_config dry;
    dry = *cfg_in;
    dry.cia402.homing = 0; /* a homing run enables the drives: never in the dry run */
    const bench_config *cfg = &dry;
    const bench_cia402_config *cc = &cfg->cia402;
    bench_bus_budget bb;
    char line[512], why[512];
    int fits = bench_bus_budget_compute(cc, cfg->period, &bb, why, sizeof why) == 0;
    bench_bus_budget_format(cc, &bb, line, sizeof line);
    fprintf(out, "%s%s%s\n", line, fits ? "" : ": DOES NOT FIT: ", fits ? "" : why);
    bench_backend *b = bench_cia402_backend_open(cfg, msg, msg_len);
    if (!b) return -1;
    cia_backend *c = (cia_backend *)b;
    bench_meas me;
    int rc = b->read_initial(b, &me, msg, msg_len);
    if (rc == 0) {
        fprintf(out, "%-28s %18s %18s\n", "", "axis 1", "axis 2");
        const cia402_drive *d = c->m.d;
#define ROW(name, fmt, ...)                                                                      \
    do {                                                                                         \
        char v0[64], v1[64];                                                                     \
        for (int i = 0; i < 2; ++i) snprintf(i ? v1 : v0, sizeof v0, fmt, __VA_ARGS__);          \
        fprintf(out, "%-28s %18s %18s\n", name, v0, v1);                                         \
    } while (0)
        ROW("node id", "%d", d[i].node);
        ROW("device type 0x1000", "0x%08X", (unsigned)d[i].device_type);
        ROW("vendor id 0x1018:1", "0x%08X", (unsigned)d[i].vendor_id);
        ROW("product code 0x1018:2", "0x%08X", (unsigned)d[i].product_code);
        ROW("revision 0x1018:3", "0x%08X", (unsigned)d[i].revision);
        ROW("state", "%s", cia402_state_name(cia402_decode(d[i].statusword)));
        ROW("mode display 0x6061", "%d", d[i].mode_display);
        ROW("rated torque (N.m, motor)", "%.6g", d[i].rated_Nm);
        ROW("max torque 0x6072 (per-mille)", "%u", (unsigned)d[i].max_permille);
        ROW("max torque (N.m, joint)", "%.6g", d[i].max_permille * d[i].rated_Nm * 1e-3 * cc->gear_ratio[i]);
        ROW("encoder 0x608F inc/rev", d[i].encoder_revolutions ? "%u/%u" : "absent%.0u%.0u",
            (unsigned)d[i].encoder_increments, (unsigned)d[i].encoder_revolutions);
        ROW("config counts/rev x gear", "%.6g x %.6g", cc->counts_per_rev[i], cc->gear_ratio[i]);
        ROW("SI unit velocity 0x60A9", d[i].velocity_si_unit ? "0x%08X" : "absent%.0u", (unsigned)d[i].velocity_si_unit);
        ROW("velocity source", "%s", cc->velocity_from_drive[i] ? "0x606C" : "difference");
        ROW("polarity", "%+d", cc->polarity[i]);
        ROW("position actual 0x6064", "%d", (int)d[i].position);
        ROW("joint angle (rad)", "%.6f", me.q[i]);
        ROW("joint angle (deg)", "%.4f", me.q[i] * 180.0 / M_PI);
        ROW("velocity (rad/s)", "%.6f", me.qd[i]);
#undef ROW
        if (c->passive_axis >= 0)
            fprintf(out, "passive encoder (distal joint 1): node %d, 0x60E4:%02X in TPDO3 (COB-ID 0x%03X), %d counts "
                    "of %.0f/rev, polarity %+d, offset %g rad, measures %s: phi1 = %.6f rad (%.4f deg)\n",
                    cc->passive_node, cc->passive_sub, 0x380 + cc->passive_node,
                    (int)c->m.d[c->passive_axis].additional_position, cfg->passive.counts_per_rev,
                    cfg->passive.polarity, cfg->passive.offset, cfg->passive.elbow ? "phi1 - q1 (elbow)" : "phi1",
                    me.passive_angle,
                    me.passive_angle * 180.0 / M_PI);
        fprintf(out, "master heartbeat 0x%03X every %g ms; drive consumer 0x1016 %s; 0x6007 = %d, 0x605A = %d\n",
                0x700 + cc->master_node_id, cc->master_heartbeat_period * 1e3,
                cc->drive_heartbeat_timeout > 0 ? "configured" : "NOT configured (the drives keep the torque "
                                                                  "when the master dies)",
                cc->abort_connection_option, cc->quick_stop_option);
        if (cc->drive_heartbeat_timeout > 0) fprintf(out, "drive heartbeat consumer timeout %g ms\n",
                                                     cc->drive_heartbeat_timeout * 1e3);
        if (cc->rpdo_timeout > 0) fprintf(out, "RPDO deadline monitoring 0x1400:5 = %g ms\n", cc->rpdo_timeout * 1e3);
        if (cfg_in->cia402.homing)
            fprintf(out, "homing (methods %d, %d) is configured: not run by --check (it enables the drives)\n",
                    cfg_in->cia402.homing_method[0], cfg_in->cia402.homing_method[1]);
    }
    b->disable(b);
    b->close(b);
    return rc ? -1 : 0;
}
