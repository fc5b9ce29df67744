/* CiA 402 master (see bench_cia402.h). */
#define _GNU_SOURCE
#include "bench_cia402.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "bench_backend.h"
#include "bench_rt.h"

#define COB_SYNC 0x080u
#define COB_EMCY 0x080u
#define COB_TPDO1 0x180u
#define COB_RPDO1 0x200u
#define COB_TPDO2 0x280u
#define COB_SDO_TX 0x580u /* server -> client */
#define COB_SDO_RX 0x600u /* client -> server */
#define COB_HEARTBEAT 0x700u
#define NMT_OPERATIONAL 0x05

cia402_state cia402_decode(uint16_t sw) {
    if ((sw & 0x4F) == 0x00) return CIA402_NOT_READY;
    if ((sw & 0x4F) == 0x40) return CIA402_SWITCH_ON_DISABLED;
    if ((sw & 0x6F) == 0x21) return CIA402_READY_TO_SWITCH_ON;
    if ((sw & 0x6F) == 0x23) return CIA402_SWITCHED_ON;
    if ((sw & 0x6F) == 0x27) return CIA402_OPERATION_ENABLED;
    if ((sw & 0x6F) == 0x07) return CIA402_QUICK_STOP_ACTIVE;
    if ((sw & 0x4F) == 0x0F) return CIA402_FAULT_REACTION;
    if ((sw & 0x4F) == 0x08) return CIA402_FAULT;
    return CIA402_UNKNOWN;
}

const char *cia402_state_name(cia402_state s) {
    static const char *const names[] = {"Not Ready to Switch On", "Switch On Disabled",
                                        "Ready to Switch On", "Switched On", "Operation Enabled",
                                        "Quick Stop Active", "Fault Reaction Active", "Fault",
                                        "unknown"};
    return names[s <= CIA402_UNKNOWN ? s : CIA402_UNKNOWN];
}

uint16_t cia402_controlword_towards_enabled(cia402_state s, int allow_reset) {
    switch (s) {
    case CIA402_SWITCH_ON_DISABLED: return CIA402_CW_SHUTDOWN;
    case CIA402_READY_TO_SWITCH_ON: return CIA402_CW_SWITCH_ON;
    case CIA402_SWITCHED_ON:
    case CIA402_OPERATION_ENABLED: return CIA402_CW_ENABLE_OPERATION;
    case CIA402_FAULT: return allow_reset ? CIA402_CW_FAULT_RESET : CIA402_CW_DISABLE_VOLTAGE;
    default: return CIA402_CW_DISABLE_VOLTAGE;
    }
}

static double counts_to_rad(const bench_cia402_config *cfg, int i) {
    return 2.0 * M_PI / (cfg->counts_per_rev[i] * cfg->gear_ratio[i]);
}

double cia402_position_rad(const bench_cia402_config *cfg, int i, int32_t counts) {
    return cfg->position_offset[i] + (double)counts * counts_to_rad(cfg, i);
}

double cia402_velocity_rad_s(const bench_cia402_config *cfg, int i, int32_t counts_per_s) {
    return (double)counts_per_s * counts_to_rad(cfg, i);
}

double cia402_torque_nm(const bench_cia402_config *cfg, int i, uint32_t rated_mNm, int16_t permille) {
    return (double)permille * (double)rated_mNm * 1e-6 * cfg->gear_ratio[i];
}

int16_t cia402_torque_permille(const bench_cia402_config *cfg, int i, uint32_t rated_mNm,
                               uint16_t max_permille, double tau) {
    double raw = round(tau / cfg->gear_ratio[i] * 1e6 / (double)rated_mNm);
    if (!(raw == raw)) raw = 0; /* never reached: the controller's torque is always finite */
    if (raw > max_permille) raw = max_permille;
    if (raw < -(double)max_permille) raw = -(double)max_permille;
    return (int16_t)raw;
}

static cia402_drive *drive_of(cia402_master *m, unsigned node) {
    for (int i = 0; i < 2; ++i)
        if ((unsigned)m->d[i].node == node) return &m->d[i];
    return NULL;
}

static int32_t rd_i32(const uint8_t *p) {
    return (int32_t)((uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24);
}
static uint16_t rd_u16(const uint8_t *p) { return (uint16_t)(p[0] | p[1] << 8); }

/* Bookkeeping of one received frame (PDOs, heartbeat, EMCY). */
static void handle(cia402_master *m, const bench_can_frame *f) {
    unsigned fn = f->id & 0x780u, node = f->id & 0x7Fu;
    cia402_drive *d = drive_of(m, node);
    if (!d || node == 0) return;
    if (fn == COB_TPDO1 && f->len >= 6) {
        d->statusword = rd_u16(f->data);
        d->position = rd_i32(f->data + 2);
        d->fresh |= 1u;
    } else if (fn == COB_TPDO2 && f->len >= 6) {
        d->velocity = rd_i32(f->data);
        d->torque = (int16_t)rd_u16(f->data + 4);
        d->fresh |= 2u;
    } else if (fn == COB_HEARTBEAT && f->len >= 1) {
        d->nmt_state = f->data[0] & 0x7F;
        d->last_heartbeat_ns = bench_now_ns();
        d->heartbeat_seen = 1;
        if (d->nmt_state == 0) d->booted = 1;
    } else if (fn == COB_EMCY && f->len >= 3) {
        uint16_t code = rd_u16(f->data);
        if (code != 0 && !d->emcy) { /* keep the first one: it names the cause */
            d->emcy = 1;
            d->emcy_code = code;
            d->emcy_register = f->data[2];
        }
    }
}

int cia402_nmt(cia402_master *m, uint8_t command, uint8_t node) {
    bench_can_frame f = {.id = 0, .len = 2, .data = {command, node}};
    return m->bus->send(m->bus, &f);
}

/* One SDO request/response; other frames are handled on the way. */
static int sdo_transfer(cia402_master *m, int node, const bench_can_frame *req, bench_can_frame *resp,
                        const char *what, char *msg, size_t msg_len) {
    uint16_t index = rd_u16(req->data + 1);
    uint8_t sub = req->data[3];
    if (m->bus->send(m->bus, req) != 0) {
        snprintf(msg, msg_len, "node %d: SDO %s 0x%04X:%02X: %s", node, what, index, sub, m->bus->error);
        return -1;
    }
    int64_t deadline = bench_now_ns() + (int64_t)(m->cfg.sdo_timeout * 1e9);
    for (;;) {
        int64_t left = deadline - bench_now_ns();
        if (left <= 0) {
            snprintf(msg, msg_len, "node %d: SDO %s 0x%04X:%02X: no answer within %g s", node, what,
                     index, sub, m->cfg.sdo_timeout);
            return -1;
        }
        bench_can_frame f;
        int r = m->bus->recv(m->bus, &f, left);
        if (r < 0) {
            snprintf(msg, msg_len, "node %d: SDO %s: %s", node, what, m->bus->error);
            return -1;
        }
        if (r == 0) continue;
        if (f.id == COB_SDO_TX + (unsigned)node && f.len == 8 && rd_u16(f.data + 1) == index &&
            f.data[3] == sub) {
            if (f.data[0] == 0x80) {
                snprintf(msg, msg_len, "node %d: SDO %s 0x%04X:%02X aborted, abort code 0x%08X", node,
                         what, index, sub, (unsigned)rd_i32(f.data + 4));
                return -1;
            }
            *resp = f;
            return 0;
        }
        handle(m, &f);
    }
}

int cia402_sdo_write(cia402_master *m, int node, uint16_t index, uint8_t sub, uint32_t value, int size,
                     char *msg, size_t msg_len) {
    static const uint8_t cmd[5] = {0, 0x2F, 0x2B, 0x27, 0x23};
    if (size < 1 || size > 4) {
        snprintf(msg, msg_len, "node %d: SDO write 0x%04X:%02X: size %d not 1..4", node, index, sub, size);
        return -1;
    }
    bench_can_frame req = {.id = COB_SDO_RX + (unsigned)node, .len = 8};
    req.data[0] = cmd[size];
    req.data[1] = (uint8_t)index;
    req.data[2] = (uint8_t)(index >> 8);
    req.data[3] = sub;
    for (int i = 0; i < size && i < 4; ++i) req.data[4 + i] = (uint8_t)(value >> (8 * i));
    bench_can_frame resp;
    if (sdo_transfer(m, node, &req, &resp, "write", msg, msg_len) != 0) return -1;
    if (resp.data[0] != 0x60) {
        snprintf(msg, msg_len, "node %d: SDO write 0x%04X:%02X: unexpected answer 0x%02X", node, index,
                 sub, resp.data[0]);
        return -1;
    }
    return 0;
}

int cia402_sdo_read(cia402_master *m, int node, uint16_t index, uint8_t sub, uint32_t *value,
                    char *msg, size_t msg_len) {
    bench_can_frame req = {.id = COB_SDO_RX + (unsigned)node, .len = 8};
    req.data[0] = 0x40;
    req.data[1] = (uint8_t)index;
    req.data[2] = (uint8_t)(index >> 8);
    req.data[3] = sub;
    bench_can_frame resp;
    if (sdo_transfer(m, node, &req, &resp, "read", msg, msg_len) != 0) return -1;
    uint8_t c = resp.data[0];
    if ((c & 0xE2) != 0x42) { /* expedited upload response only (numbers fit in 4 bytes) */
        snprintf(msg, msg_len, "node %d: SDO read 0x%04X:%02X: not an expedited answer (0x%02X)", node,
                 index, sub, c);
        return -1;
    }
    int n = (c & 0x01) ? 4 - ((c >> 2) & 3) : 4;
    uint32_t v = 0;
    for (int i = 0; i < n; ++i) v |= (uint32_t)resp.data[4 + i] << (8 * i);
    *value = v;
    return 0;
}

/* The SDO configuration of one drive; -1 with msg naming the object on failure. */
static int configure(cia402_master *m, cia402_drive *d, int axis, char *msg, size_t msg_len) {
    const int n = d->node;
    const uint32_t off = 0x80000000u; /* COB-ID bit 31: PDO not valid (while mapping) */
    struct { uint16_t idx; uint8_t sub; uint32_t val; int size; } w[] = {
        /* RPDO1: controlword + target torque, applied on SYNC (transmission type 1) */
        {0x1400, 1, off | (COB_RPDO1 + (unsigned)n), 4}, {0x1400, 2, 1, 1}, {0x1600, 0, 0, 1},
        {0x1600, 1, 0x60400010, 4}, {0x1600, 2, 0x60710010, 4}, {0x1600, 0, 2, 1},
        {0x1400, 1, COB_RPDO1 + (unsigned)n, 4},
        /* TPDO1: statusword + position actual; TPDO2: velocity actual + torque actual; on SYNC */
        {0x1800, 1, off | (COB_TPDO1 + (unsigned)n), 4}, {0x1800, 2, 1, 1}, {0x1A00, 0, 0, 1},
        {0x1A00, 1, 0x60410010, 4}, {0x1A00, 2, 0x60640020, 4}, {0x1A00, 0, 2, 1},
        {0x1800, 1, COB_TPDO1 + (unsigned)n, 4},
        {0x1801, 1, off | (COB_TPDO2 + (unsigned)n), 4}, {0x1801, 2, 1, 1}, {0x1A01, 0, 0, 1},
        {0x1A01, 1, 0x606C0020, 4}, {0x1A01, 2, 0x60770010, 4}, {0x1A01, 0, 2, 1},
        {0x1801, 1, COB_TPDO2 + (unsigned)n, 4},
        /* SYNC consumer and its period, heartbeat producer time */
        {0x1005, 0, COB_SYNC, 4}, {0x1006, 0, (uint32_t)lround(m->period * 1e6), 4},
        {0x1017, 0, (uint32_t)lround(m->cfg.heartbeat_period * 1e3), 2},
        /* zero torque, then cyclic synchronous torque mode */
        {0x6071, 0, 0, 2}, {0x6060, 0, 10, 1},
    };
    for (size_t i = 0; i < sizeof w / sizeof w[0]; ++i)
        if (cia402_sdo_write(m, n, w[i].idx, w[i].sub, w[i].val, w[i].size, msg, msg_len) != 0) return -1;
    uint32_t mode = 0;
    if (cia402_sdo_read(m, n, 0x6061, 0, &mode, msg, msg_len) != 0) return -1;
    if ((int8_t)mode != 10) {
        snprintf(msg, msg_len, "node %d: modes of operation display 0x6061 = %d after writing 0x6060 = 10 "
                               "(cyclic synchronous torque): the drive refused CST", n, (int8_t)mode);
        return -1;
    }
    if (cia402_sdo_read(m, n, 0x6076, 0, &d->rated_mNm, msg, msg_len) != 0) return -1;
    if (d->rated_mNm == 0) {
        snprintf(msg, msg_len, "node %d: rated torque 0x6076 = 0 mN.m: cannot scale torques", n);
        return -1;
    }
    double permille = m->cfg.max_torque[axis] / m->cfg.gear_ratio[axis] * 1e6 / (double)d->rated_mNm;
    if (permille < 1 || permille > 32767) {
        snprintf(msg, msg_len, "node %d: [cia402] max_torque = %g N.m is %g per-mille of the rated "
                 "torque 0x6076 = %u mN.m (gear %g): outside 1..32767", n, m->cfg.max_torque[axis],
                 permille, (unsigned)d->rated_mNm, m->cfg.gear_ratio[axis]);
        return -1;
    }
    d->max_permille = (uint16_t)floor(permille);
    if (cia402_sdo_write(m, n, 0x6072, 0, d->max_permille, 2, msg, msg_len) != 0) return -1;
    return 0;
}

int cia402_start(cia402_master *m, bench_can *bus, const bench_cia402_config *cfg, double period,
                 char *msg, size_t msg_len) {
    memset(m, 0, sizeof *m);
    m->bus = bus;
    m->cfg = *cfg;
    m->period = period;
    for (int i = 0; i < 2; ++i) {
        m->d[i].node = cfg->node_id[i];
        m->d[i].controlword = CIA402_CW_DISABLE_VOLTAGE;
    }
    /* Reset communication until both drives announce their boot-up (they may start late). */
    int64_t t0 = bench_now_ns(), boot_deadline = t0 + (int64_t)(cfg->boot_timeout * 1e9);
    int64_t next_reset = t0;
    while (!(m->d[0].booted && m->d[1].booted)) {
        int64_t now = bench_now_ns();
        if (now >= boot_deadline) {
            for (int i = 0; i < 2; ++i)
                if (!m->d[i].booted) {
                    snprintf(msg, msg_len, "node %d: no boot-up message within boot_timeout = %g s "
                             "after NMT reset communication", m->d[i].node, cfg->boot_timeout);
                    break;
                }
            return BENCH_FAULT_HEARTBEAT;
        }
        if (now >= next_reset) {
            if (cia402_nmt(m, 0x82, 0) != 0) {
                snprintf(msg, msg_len, "NMT reset communication: %s", bus->error);
                return BENCH_FAULT_BACKEND;
            }
            next_reset = now + 200000000LL;
        }
        bench_can_frame f;
        int r = bus->recv(bus, &f, next_reset - now);
        if (r < 0) {
            snprintf(msg, msg_len, "waiting for boot-up: %s", bus->error);
            return BENCH_FAULT_BACKEND;
        }
        if (r == 1) handle(m, &f);
    }
    for (int i = 0; i < 2; ++i)
        if (configure(m, &m->d[i], i, msg, msg_len) != 0) return BENCH_FAULT_BACKEND;
    for (int i = 0; i < 2; ++i) {
        m->d[i].emcy = 0;                      /* EMCYs of the boot are history */
        m->d[i].last_heartbeat_ns = bench_now_ns();
    }
    for (int i = 0; i < 2; ++i) m->d[i].nmt_state = 0xFF; /* unknown until a heartbeat after the start */
    if (cia402_nmt(m, 0x01, 0) != 0) {
        snprintf(msg, msg_len, "NMT start: %s", bus->error);
        return BENCH_FAULT_BACKEND;
    }
    /* both heartbeats must report Operational before any PDO is trusted */
    int64_t hb_deadline = bench_now_ns() + (int64_t)(cfg->heartbeat_timeout * 1e9);
    while (m->d[0].nmt_state != NMT_OPERATIONAL || m->d[1].nmt_state != NMT_OPERATIONAL) {
        int64_t left = hb_deadline - bench_now_ns();
        if (left <= 0) {
            int i = m->d[0].nmt_state != NMT_OPERATIONAL ? 0 : 1;
            snprintf(msg, msg_len, "node %d: no heartbeat reporting Operational within heartbeat_timeout "
                     "= %g s after NMT start (last state 0x%02X)", m->d[i].node, cfg->heartbeat_timeout,
                     m->d[i].nmt_state);
            return BENCH_FAULT_HEARTBEAT;
        }
        bench_can_frame f;
        int r = bus->recv(bus, &f, left);
        if (r < 0) {
            snprintf(msg, msg_len, "waiting for heartbeats: %s", bus->error);
            return BENCH_FAULT_BACKEND;
        }
        if (r == 1) handle(m, &f);
    }
    return 0;
}

int cia402_sync(cia402_master *m, char *msg, size_t msg_len) {
    /* frames already queued answer earlier SYNCs: heartbeats and EMCYs count, TPDOs are stale */
    bench_can_frame f0;
    int r;
    while ((r = m->bus->recv(m->bus, &f0, 0)) == 1) handle(m, &f0);
    if (r < 0) {
        snprintf(msg, msg_len, "bus: %s", m->bus->error);
        return BENCH_FAULT_BACKEND;
    }
    m->d[0].fresh = m->d[1].fresh = 0;
    bench_can_frame f = {.id = COB_SYNC, .len = 0};
    if (m->bus->send(m->bus, &f) != 0) {
        snprintf(msg, msg_len, "SYNC: %s", m->bus->error);
        return BENCH_FAULT_BACKEND;
    }
    return 0;
}

int cia402_collect(cia402_master *m, int64_t deadline_ns, int require_enabled, char *msg, size_t msg_len) {
    for (;;) {
        if ((m->d[0].fresh & m->d[1].fresh) == 3u) break;
        int64_t left = deadline_ns - bench_now_ns();
        bench_can_frame f;
        int r = m->bus->recv(m->bus, &f, left > 0 ? left : 0);
        if (r < 0) {
            snprintf(msg, msg_len, "bus: %s", m->bus->error);
            return BENCH_FAULT_BACKEND;
        }
        if (r == 1) handle(m, &f);
        else if (left <= 0) break;
    }
    int64_t now = bench_now_ns();
    for (int i = 0; i < 2; ++i) {
        cia402_drive *d = &m->d[i];
        cia402_state s = cia402_decode(d->statusword);
        if (d->fresh == 3u) {
            d->missed = 0;
        } else if (++d->missed >= m->cfg.tpdo_max_missed) {
            snprintf(msg, msg_len, "node %d: TPDO%s missing or late for %d consecutive cycles", d->node,
                     (d->fresh & 1u) ? "2" : "1", d->missed);
            return BENCH_FAULT_PDO_LOST;
        }
        if (require_enabled && (s == CIA402_FAULT || s == CIA402_FAULT_REACTION)) {
            if (d->emcy)
                snprintf(msg, msg_len, "node %d: drive in %s (statusword 0x%04X), EMCY 0x%04X error "
                         "register 0x%02X", d->node, cia402_state_name(s), d->statusword, d->emcy_code,
                         d->emcy_register);
            else
                snprintf(msg, msg_len, "node %d: drive in %s (statusword 0x%04X)", d->node,
                         cia402_state_name(s), d->statusword);
            return BENCH_FAULT_DRIVE_FAULT;
        }
        if (require_enabled && d->emcy) { /* before: the enable sequence handles Fault */
            snprintf(msg, msg_len, "node %d: EMCY 0x%04X error register 0x%02X", d->node, d->emcy_code,
                     d->emcy_register);
            return BENCH_FAULT_EMCY;
        }
        if (now - d->last_heartbeat_ns > (int64_t)(m->cfg.heartbeat_timeout * 1e9)) {
            snprintf(msg, msg_len, "node %d: heartbeat lost (none for %.1f ms, heartbeat_timeout = %g ms)",
                     d->node, (double)(now - d->last_heartbeat_ns) * 1e-6, m->cfg.heartbeat_timeout * 1e3);
            return BENCH_FAULT_HEARTBEAT;
        }
        if (require_enabled && d->nmt_state != NMT_OPERATIONAL) {
            snprintf(msg, msg_len, "node %d: NMT state 0x%02X in its heartbeat, not operational", d->node,
                     d->nmt_state);
            return BENCH_FAULT_HEARTBEAT;
        }
        if (require_enabled && d->fresh == 3u && s != CIA402_OPERATION_ENABLED) {
            snprintf(msg, msg_len, "node %d: drive left Operation Enabled, now %s (statusword 0x%04X)",
                     d->node, cia402_state_name(s), d->statusword);
            return BENCH_FAULT_DRIVE_STATE;
        }
    }
    return 0;
}

int cia402_send_rpdo(cia402_master *m, const double tau[2], char *msg, size_t msg_len) {
    for (int i = 0; i < 2; ++i) {
        cia402_drive *d = &m->d[i];
        int16_t raw = cia402_torque_permille(&m->cfg, i, d->rated_mNm, d->max_permille, tau[i]);
        bench_can_frame f = {.id = COB_RPDO1 + (unsigned)d->node, .len = 4};
        f.data[0] = (uint8_t)d->controlword;
        f.data[1] = (uint8_t)(d->controlword >> 8);
        f.data[2] = (uint8_t)((uint16_t)raw);
        f.data[3] = (uint8_t)((uint16_t)raw >> 8);
        if (m->bus->send(m->bus, &f) != 0) {
            snprintf(msg, msg_len, "node %d: RPDO: %s", d->node, m->bus->error);
            return BENCH_FAULT_BACKEND;
        }
    }
    return 0;
}
