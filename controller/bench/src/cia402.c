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

uint32_t cia402_velocity_si_code(bench_velocity_unit u) {
    /* CiA 402 0x60A9: prefix (power of ten) in bits 24..31, unit in 16..23 (0xB4 revolution,
     * 0xB5 increment), time in 8..15 (0x03 second, 0x47 minute) */
    switch (u) {
    case BENCH_VEL_COUNTS_PER_S: return 0x00B50300u;
    case BENCH_VEL_0_1_COUNTS_PER_S: return 0xFFB50300u;
    case BENCH_VEL_RPM: return 0x00B44700u;
    case BENCH_VEL_0_1_RPM: return 0xFFB44700u;
    case BENCH_VEL_0_01_RPM: return 0xFEB44700u;
    case BENCH_VEL_0_001_RPM: return 0xFDB44700u;
    }
    return 0;
}

/* motor rad/s per unit of velocity actual */
static double velocity_unit_rad_s(const bench_cia402_config *cfg, int i) {
    switch (cfg->velocity_unit[i]) {
    case BENCH_VEL_COUNTS_PER_S: return 2.0 * M_PI / cfg->counts_per_rev[i];
    case BENCH_VEL_0_1_COUNTS_PER_S: return 0.1 * 2.0 * M_PI / cfg->counts_per_rev[i];
    case BENCH_VEL_RPM: return 2.0 * M_PI / 60.0;
    case BENCH_VEL_0_1_RPM: return 0.1 * 2.0 * M_PI / 60.0;
    case BENCH_VEL_0_01_RPM: return 0.01 * 2.0 * M_PI / 60.0;
    case BENCH_VEL_0_001_RPM: return 0.001 * 2.0 * M_PI / 60.0;
    }
    return NAN;
}

double cia402_position_rad(const bench_cia402_config *cfg, int i, int32_t counts) {
    return cfg->position_offset[i] + cfg->polarity[i] * (double)counts * counts_to_rad(cfg, i);
}

double cia402_velocity_rad_s(const bench_cia402_config *cfg, int i, int32_t raw) {
    return cfg->polarity[i] * (double)raw * velocity_unit_rad_s(cfg, i) / cfg->gear_ratio[i];
}

double cia402_torque_nm(const bench_cia402_config *cfg, int i, double rated_Nm, int16_t permille) {
    return cfg->polarity[i] * (double)permille * rated_Nm * 1e-3 * cfg->gear_ratio[i];
}

int16_t cia402_torque_permille(const bench_cia402_config *cfg, int i, double rated_Nm,
                               uint16_t max_permille, double tau) {
    double raw = round(cfg->polarity[i] * tau / cfg->gear_ratio[i] * 1e3 / rated_Nm);
    if (!(raw == raw)) raw = 0; /* never reached: the controller's torque is always finite */
    if (raw > max_permille) raw = max_permille;
    if (raw < -(double)max_permille) raw = -(double)max_permille;
    return (int16_t)raw;
}

int cia402_interpolation_period(double period, uint8_t *value, int8_t *exponent) {
    for (int e = -3; e >= -6; --e) {
        double v = period / pow(10.0, e);
        if (fabs(v - round(v)) < 1e-6 * v && round(v) <= 255 && round(v) >= 1) {
            *value = (uint8_t)round(v);
            *exponent = (int8_t)e;
            return 0;
        }
    }
    return -1;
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

/* A cyclic TPDO (TPDO k+1, fresh bit 1 << k) belongs to the window it arrives in: counted there, its
 * data stored when it is the window's first; with no window open it is late (it answers a SYNC
 * whose window has closed) and discarded, never taken as the next cycle's. */
static int take_cyclic(cia402_master *m, cia402_drive *d, int k) {
    if (!m->window_open) {
        d->late_pending++;
        return 0;
    }
    uint8_t *n = &d->in_window[k];
    if (*n < 255) ++*n;
    if (*n > 1) return 0; /* a second one: the axis is stale this cycle (cia402_collect) */
    d->fresh |= 1u << k;
    return 1;
}

/* Bookkeeping of one received frame (PDOs by the drive's layout, heartbeat, EMCY). Compact
 * layout: TPDO1 = position + velocity (on SYNC), TPDO2 = statusword + mode display (on change);
 * full layout: TPDO1 = statusword + position + mode display, TPDO2 = velocity + torque; the
 * drive reading the passive encoder: TPDO3 = 0x60E4 (on SYNC). */
static void handle(cia402_master *m, const bench_can_frame *f) {
    unsigned fn = f->id & 0x780u, node = f->id & 0x7Fu;
    cia402_drive *d = drive_of(m, node);
    if (!d || node == 0) return;
    /* TPDO k+1 of this node: COB-ID 0x180 + 0x100 k (0x200, 0x300, 0x400 are RPDOs) */
    const int is_tpdo = fn >= COB_TPDO1 && fn <= 0x480u && ((fn - COB_TPDO1) & 0xFFu) == 0;
    const int k = is_tpdo ? (int)((fn - COB_TPDO1) >> 8) : -1;
    if (k >= 0 && k < d->layout.n_tpdo) {
        const bench_pdo *p = &d->layout.tpdo[k];
        if (f->len < bench_pdo_bytes(p)) return;
        if (p->on_sync && !take_cyclic(m, d, k)) return;
        /* each mapped object from its place in the frame (the layout of bench_bus.c) */
        const uint8_t *at = f->data;
        for (int e = 0; e < p->n; ++e) {
            const uint16_t index = (uint16_t)(p->map[e] >> 16);
            switch (index) {
            case 0x6041: d->statusword = rd_u16(at); d->status_seen = 1; break;
            case 0x6061: d->mode_display = (int8_t)at[0]; break;
            case 0x6064: d->position = rd_i32(at); break;
            case 0x606C: d->velocity = rd_i32(at); break;
            case 0x6077: d->torque = (int16_t)rd_u16(at); break;
            case 0x60E4: d->additional_position = rd_i32(at); break;
            default: break;
            }
            at += (p->map[e] & 0xFFu) / 8;
        }
    } else if (fn == COB_HEARTBEAT && f->len >= 1) {
        d->nmt_state = f->data[0] & 0x7F;
        d->last_heartbeat_ns = bench_now_ns();
        d->heartbeat_seen = 1;
        if (d->nmt_state == 0) d->booted = 1;
        return;
    } else if (fn == COB_EMCY && f->len >= 3) {
        uint16_t code = rd_u16(f->data);
        if (code != 0 && !d->emcy) { /* keep the first one: it names the cause */
            d->emcy = 1;
            d->emcy_code = code;
            d->emcy_register = f->data[2];
        }
        return;
    } else {
        return;
    }
    if (m->window_open && m->d[0].fresh == m->d[0].fresh_need && m->d[1].fresh == m->d[1].fresh_need &&
        !m->complete_ns)
        m->complete_ns = bench_now_ns();
}

int cia402_nmt(cia402_master *m, uint8_t command, uint8_t node) {
    bench_can_frame f = {.id = 0, .len = 2, .data = {command, node}};
    return m->bus->send(m->bus, &f);
}

#define SDO_ABORT_NO_OBJECT 0x06020000u

/* One SDO request/response; other frames are handled on the way. *abort: the abort code (0 none). */
static int sdo_transfer(cia402_master *m, int node, const bench_can_frame *req, bench_can_frame *resp,
                        const char *what, uint32_t *abort, char *msg, size_t msg_len) {
    *abort = 0;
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
                *abort = (uint32_t)rd_i32(f.data + 4);
                snprintf(msg, msg_len, "node %d: SDO %s 0x%04X:%02X aborted, abort code 0x%08X%s", node,
                         what, index, sub, (unsigned)*abort,
                         *abort == SDO_ABORT_NO_OBJECT ? " (object does not exist)" : "");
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
    uint32_t abort;
    if (sdo_transfer(m, node, &req, &resp, "write", &abort, msg, msg_len) != 0) return -1;
    if (resp.data[0] != 0x60) {
        snprintf(msg, msg_len, "node %d: SDO write 0x%04X:%02X: unexpected answer 0x%02X", node, index,
                 sub, resp.data[0]);
        return -1;
    }
    return 0;
}

/* Upload; *missing = 1 (and 0 returned) when the object does not exist and missing != NULL. */
static int sdo_read_opt(cia402_master *m, int node, uint16_t index, uint8_t sub, uint32_t *value,
                        int *missing, char *msg, size_t msg_len) {
    bench_can_frame req = {.id = COB_SDO_RX + (unsigned)node, .len = 8};
    req.data[0] = 0x40;
    req.data[1] = (uint8_t)index;
    req.data[2] = (uint8_t)(index >> 8);
    req.data[3] = sub;
    bench_can_frame resp;
    uint32_t abort;
    if (missing) *missing = 0;
    if (sdo_transfer(m, node, &req, &resp, "read", &abort, msg, msg_len) != 0) {
        if (missing && (abort == SDO_ABORT_NO_OBJECT || abort == 0x06090011u)) {
            *missing = 1;
            *value = 0;
            return 0;
        }
        return -1;
    }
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

int cia402_sdo_read(cia402_master *m, int node, uint16_t index, uint8_t sub, uint32_t *value,
                    char *msg, size_t msg_len) {
    return sdo_read_opt(m, node, index, sub, value, NULL, msg, msg_len);
}

typedef struct {
    uint16_t idx;
    uint8_t sub;
    uint32_t val;
    int size;
} sdo_item;

static int write_all(cia402_master *m, int n, const sdo_item *w, size_t count, char *msg, size_t msg_len) {
    for (size_t i = 0; i < count; ++i)
        if (cia402_sdo_write(m, n, w[i].idx, w[i].sub, w[i].val, w[i].size, msg, msg_len) != 0) return -1;
    return 0;
}

/* Identity before anything is written: the 402 profile, vendor and product (and revision). */
static int check_identity(cia402_master *m, cia402_drive *d, int axis, char *msg, size_t msg_len) {
    const int n = d->node;
    const bench_cia402_config *c = &m->cfg;
    if (cia402_sdo_read(m, n, 0x1000, 0, &d->device_type, msg, msg_len) != 0) return -1;
    if ((d->device_type & 0xFFFFu) != 402) {
        snprintf(msg, msg_len, "node %d: device type 0x1000 = 0x%08X: profile %u, expected 402 (a CiA 402 "
                 "drive): refusing to configure it", n, (unsigned)d->device_type,
                 (unsigned)(d->device_type & 0xFFFFu));
        return -1;
    }
    const struct { int has; unsigned long want; uint32_t *got; uint8_t sub; const char *name, *key; } id[] = {
        {c->has_vendor_id, c->vendor_id[axis], &d->vendor_id, 1, "vendor id", "vendor_id"},
        {c->has_product_code, c->product_code[axis], &d->product_code, 2, "product code", "product_code"},
        {c->has_revision, c->revision[axis], &d->revision, 3, "revision number", "revision"},
    };
    for (size_t k = 0; k < 3; ++k) {
        int missing = 0;
        if (sdo_read_opt(m, n, 0x1018, id[k].sub, id[k].got, &missing, msg, msg_len) != 0) return -1;
        if (id[k].has && (missing || *id[k].got != id[k].want)) {
            snprintf(msg, msg_len, "node %d: identity mismatch: %s 0x1018:%02X = %s0x%08X, the config's "
                     "[cia402] %s expects 0x%08lX: wrong drive or wrong config, refusing to configure it",
                     n, id[k].name, id[k].sub, missing ? "absent, " : "", (unsigned)*id[k].got, id[k].key,
                     id[k].want);
            return -1;
        }
    }
    return 0;
}

/* Every PDO the drive ships with is switched off before the mapping: COB-ID bit 31 (not valid),
 * on TPDOs also bit 30 (no RTR); read back, a PDO still valid is refused. */
static int disable_default_pdos(cia402_master *m, int n, char *msg, size_t msg_len) {
    for (int k = 0; k < 8; ++k) {
        const int tpdo = k >= 4;
        const uint16_t idx = (uint16_t)((tpdo ? 0x1800 : 0x1400) + (k & 3));
        uint32_t cob = 0;
        int missing = 0;
        if (sdo_read_opt(m, n, idx, 1, &cob, &missing, msg, msg_len) != 0) return -1;
        if (missing) continue; /* fewer than 4 PDOs on this drive */
        uint32_t off = cob | 0x80000000u | (tpdo ? 0x40000000u : 0);
        if (cia402_sdo_write(m, n, idx, 1, off, 4, msg, msg_len) != 0) {
            size_t len = strlen(msg);
            snprintf(msg + len, msg_len - len, ": the drive's default %cPDO%d cannot be disabled",
                     tpdo ? 'T' : 'R', (k & 3) + 1);
            return -1;
        }
        uint32_t back = 0;
        if (cia402_sdo_read(m, n, idx, 1, &back, msg, msg_len) != 0) return -1;
        if (!(back & 0x80000000u)) {
            snprintf(msg, msg_len, "node %d: %cPDO%d COB-ID 0x%04X:01 = 0x%08X after writing 0x%08X: the drive's "
                     "default PDO cannot be disabled", n, tpdo ? 'T' : 'R', (k & 3) + 1, idx, (unsigned)back,
                     (unsigned)off);
            return -1;
        }
    }
    return 0;
}

/* One PDO's mapping (CiA 301 order): transmission type and, for an on-change TPDO, inhibit time
 * and event timer, with the PDO still disabled; mapping count 0, the entries, the count; then
 * the COB-ID with bit 31 clear (valid), on a TPDO with bit 30 set (no RTR). */
static int map_pdo(cia402_master *m, int n, uint16_t comm, const bench_pdo *p, uint32_t cob, int tpdo,
                   char *msg, size_t msg_len) {
    const uint16_t map = (uint16_t)(comm + 0x200);
    const uint8_t type = p->on_sync ? 1 : 255;
    if (cia402_sdo_write(m, n, comm, 2, type, 1, msg, msg_len) != 0) return -1;
    if (!p->on_sync) {
        const sdo_item ev[] = {{comm, 3, (uint16_t)lround(m->cfg.status_inhibit * 1e4), 2},   /* 100 us */
                               {comm, 5, (uint16_t)lround(m->cfg.status_event_timer * 1e3), 2}}; /* ms */
        if (write_all(m, n, ev, 2, msg, msg_len) != 0) return -1;
    }
    if (cia402_sdo_write(m, n, map, 0, 0, 1, msg, msg_len) != 0) return -1;
    for (int e = 0; e < p->n; ++e)
        if (cia402_sdo_write(m, n, map, (uint8_t)(e + 1), p->map[e], 4, msg, msg_len) != 0) return -1;
    if (cia402_sdo_write(m, n, map, 0, (uint32_t)p->n, 1, msg, msg_len) != 0) return -1;
    if (!tpdo && m->cfg.rpdo_timeout > 0 && /* RPDO deadline monitoring (CiA 301: its event timer),
                                              only when configured: a drive without it would abort */
        cia402_sdo_write(m, n, comm, 5, (uint32_t)lround(m->cfg.rpdo_timeout * 1e3), 2, msg, msg_len) != 0)
        return -1;
    return cia402_sdo_write(m, n, comm, 1, (tpdo ? 0x40000000u : 0) | cob, 4, msg, msg_len);
}

/* The PDO layout (bench_bus.h): each mapping written with the PDO disabled, enabled last. */
static int map_pdos(cia402_master *m, const cia402_drive *d, char *msg, size_t msg_len) {
    const int n = d->node;
    if (map_pdo(m, n, 0x1400, &d->layout.rpdo, COB_RPDO1 + (unsigned)n, 0, msg, msg_len) != 0) return -1;
    for (int k = 0; k < d->layout.n_tpdo; ++k)
        if (map_pdo(m, n, (uint16_t)(0x1800 + k), &d->layout.tpdo[k], COB_TPDO1 + 0x100u * (unsigned)k + (unsigned)n,
                    1, msg, msg_len) != 0) {
            if (d->layout.tpdo[k].map[0] >> 16 == 0x60E4) { /* the passive encoder's TPDO */
                size_t len = strlen(msg);
                snprintf(msg + len, msg_len - len, ": the drive cannot send the passive encoder (additional position "
                         "actual value 0x60E4:%02X in TPDO%d, [passive_sensor] node = %d)", m->cfg.passive_sub, k + 1, n);
            }
            return -1;
        }
    return 0;
}

/* The config's vendor writes for node n, each read back. */
static int vendor_writes(cia402_master *m, int n, char *msg, size_t msg_len) {
    for (int k = 0; k < m->cfg.n_sdo; ++k) {
        const bench_sdo_write *w = &m->cfg.sdo[k];
        if (w->node != n) continue;
        const uint32_t mask = w->size == 4 ? 0xFFFFFFFFu : (1u << (8 * w->size)) - 1u;
        const uint32_t raw = (uint32_t)w->value & mask;
        if (cia402_sdo_write(m, n, (uint16_t)w->index, (uint8_t)w->sub, raw, w->size, msg, msg_len) != 0) {
            size_t len = strlen(msg);
            snprintf(msg + len, msg_len - len, " (the config's [[cia402.sdo]] value %lld)", w->value);
            return -1;
        }
        uint32_t back = 0;
        if (cia402_sdo_read(m, n, (uint16_t)w->index, (uint8_t)w->sub, &back, msg, msg_len) != 0) return -1;
        if ((back & mask) != raw) {
            snprintf(msg, msg_len, "node %d: SDO 0x%04X:%02X reads back 0x%X after writing %lld (0x%X): the "
                     "drive did not take the config's [[cia402.sdo]] value", n, w->index, w->sub,
                     (unsigned)(back & mask), w->value, (unsigned)raw);
            return -1;
        }
    }
    return 0;
}

/* The SDO configuration of one drive; -1 with msg naming the object on failure. */
static int configure(cia402_master *m, cia402_drive *d, int axis, char *msg, size_t msg_len) {
    const int n = d->node;
    const bench_cia402_config *c = &m->cfg;
    if (check_identity(m, d, axis, msg, msg_len) != 0) return -1;
    if (disable_default_pdos(m, n, msg, msg_len) != 0) return -1;
    /* vendor objects (motor data, units, limits) before what depends on them is read */
    if (vendor_writes(m, n, msg, msg_len) != 0) return -1;
    if (map_pdos(m, d, msg, msg_len) != 0) return -1;
    const uint32_t consumer = c->drive_heartbeat_timeout > 0
                                  ? ((uint32_t)c->master_node_id << 16) | (uint32_t)lround(c->drive_heartbeat_timeout * 1e3)
                                  : 0;
    const sdo_item w[] = {
        /* SYNC consumer and its period, heartbeat producer time, the master's heartbeat consumed */
        {0x1005, 0, COB_SYNC, 4}, {0x1006, 0, (uint32_t)lround(m->period * 1e6), 4},
        {0x1017, 0, (uint32_t)lround(c->heartbeat_period * 1e3), 2}, {0x1016, 1, consumer, 4},
        /* what the drive does when the master is gone, and on a quick stop */
        {0x6007, 0, (uint16_t)(int16_t)c->abort_connection_option, 2},
        {0x605A, 0, (uint16_t)(int16_t)c->quick_stop_option, 2},
        /* zero torque, then cyclic synchronous torque mode */
        {0x6071, 0, 0, 2}, {0x6060, 0, 10, 1},
    };
    if (write_all(m, n, w, sizeof w / sizeof w[0], msg, msg_len) != 0) return -1;
    if (c->sync_window > 0 &&
        cia402_sdo_write(m, n, 0x1007, 0, (uint32_t)lround(c->sync_window * 1e6), 4, msg, msg_len) != 0)
        return -1;
    if (c->write_interpolation_period) {
        uint8_t v;
        int8_t e;
        if (cia402_interpolation_period(m->period, &v, &e) != 0) {
            snprintf(msg, msg_len, "node %d: 0x60C2: the period %g s is not a value 1..255 times 10^-3..10^-6 s "
                     "(interpolation_period = false leaves 0x60C2 alone)", n, m->period);
            return -1;
        }
        if (cia402_sdo_write(m, n, 0x60C2, 1, v, 1, msg, msg_len) != 0 ||
            cia402_sdo_write(m, n, 0x60C2, 2, (uint8_t)e, 1, msg, msg_len) != 0)
            return -1;
    }
    uint32_t mode = 0;
    if (cia402_sdo_read(m, n, 0x6061, 0, &mode, msg, msg_len) != 0) return -1;
    if ((int8_t)mode != 10) {
        snprintf(msg, msg_len, "node %d: modes of operation display 0x6061 = %d after writing 0x6060 = 10 "
                               "(cyclic synchronous torque): the drive refused CST", n, (int8_t)mode);
        return -1;
    }
    d->mode_display = 10;
    /* units: the drive's own statement of its velocity unit, where it makes one */
    int missing = 0;
    if (sdo_read_opt(m, n, 0x60A9, 0, &d->velocity_si_unit, &missing, msg, msg_len) != 0) return -1;
    const uint32_t want = cia402_velocity_si_code(c->velocity_unit[axis]);
    if (!missing && c->velocity_from_drive[axis] && d->velocity_si_unit != want) {
        snprintf(msg, msg_len, "node %d: unit mismatch: SI unit velocity 0x60A9 = 0x%08X, the config's [cia402] "
                 "velocity_unit means 0x%08X: velocity actual 0x606C would be misread", n,
                 (unsigned)d->velocity_si_unit, (unsigned)want);
        return -1;
    }
    if (sdo_read_opt(m, n, 0x608F, 1, &d->encoder_increments, &missing, msg, msg_len) != 0) return -1;
    if (!missing && sdo_read_opt(m, n, 0x608F, 2, &d->encoder_revolutions, &missing, msg, msg_len) != 0) return -1;
    if (c->rated_torque[axis] > 0) {
        d->rated_Nm = c->rated_torque[axis];
    } else {
        uint32_t rated = 0;
        if (cia402_sdo_read(m, n, 0x6076, 0, &rated, msg, msg_len) != 0) return -1;
        if (rated == 0) {
            snprintf(msg, msg_len, "node %d: rated torque 0x6076 = 0: cannot scale torques (write the motor data "
                     "with [[cia402.sdo]] or give [cia402] rated_torque)", n);
            return -1;
        }
        d->rated_Nm = rated * (c->rated_torque_unit[axis] == BENCH_RATED_UNM ? 1e-6 : 1e-3);
    }
    double permille = c->max_torque[axis] / c->gear_ratio[axis] * 1e3 / d->rated_Nm;
    if (permille < 1 || permille > 32767) {
        snprintf(msg, msg_len, "node %d: [cia402] max_torque = %g N.m is %g per-mille of the rated "
                 "torque %g N.m (gear %g): outside 1..32767", n, c->max_torque[axis], permille, d->rated_Nm,
                 c->gear_ratio[axis]);
        return -1;
    }
    d->max_permille = (uint16_t)floor(permille);
    return cia402_sdo_write(m, n, 0x6072, 0, d->max_permille, 2, msg, msg_len);
}

/* NMT reset communication addressed to one node, until its boot-up message (it may start late). */
static int boot_node(cia402_master *m, cia402_drive *d, char *msg, size_t msg_len) {
    int64_t t0 = bench_now_ns(), deadline = t0 + (int64_t)(m->cfg.boot_timeout * 1e9), next_reset = t0;
    d->booted = 0;
    while (!d->booted) {
        int64_t now = bench_now_ns();
        if (now >= deadline) {
            snprintf(msg, msg_len, "node %d: no boot-up message within boot_timeout = %g s after NMT reset "
                     "communication", d->node, m->cfg.boot_timeout);
            return BENCH_FAULT_HEARTBEAT;
        }
        if (now >= next_reset) {
            if (cia402_nmt(m, 0x82, (uint8_t)d->node) != 0) {
                snprintf(msg, msg_len, "node %d: NMT reset communication: %s", d->node, m->bus->error);
                return BENCH_FAULT_BACKEND;
            }
            next_reset = now + 200000000LL;
        }
        bench_can_frame f;
        int r = m->bus->recv(m->bus, &f, (next_reset < deadline ? next_reset : deadline) - now);
        if (r < 0) {
            snprintf(msg, msg_len, "node %d: waiting for boot-up: %s", d->node, m->bus->error);
            return BENCH_FAULT_BACKEND;
        }
        if (r == 1) handle(m, &f);
    }
    return 0;
}

int cia402_start(cia402_master *m, bench_can *bus, const bench_cia402_config *cfg, double period,
                 char *msg, size_t msg_len) {
    memset(m, 0, sizeof *m);
    m->bus = bus;
    m->cfg = *cfg;
    m->period = period;
    for (int i = 0; i < 2; ++i) {
        bench_pdo_layout_of(cfg, i, &m->d[i].layout);
        m->d[i].fresh_need = bench_pdo_cyclic_mask(&m->d[i].layout);
        m->d[i].node = cfg->node_id[i];
        m->d[i].controlword = CIA402_CW_DISABLE_VOLTAGE;
    }
    for (int i = 0; i < 2; ++i) {
        int rc = boot_node(m, &m->d[i], msg, msg_len);
        if (rc) return rc;
    }
    for (int i = 0; i < 2; ++i)
        if (configure(m, &m->d[i], i, msg, msg_len) != 0) return BENCH_FAULT_BACKEND;
    for (int i = 0; i < 2; ++i) {
        m->d[i].emcy = 0;                      /* EMCYs of the boot are history */
        m->d[i].last_heartbeat_ns = bench_now_ns();
        m->d[i].nmt_state = 0xFF;              /* unknown until a heartbeat after the start */
        m->d[i].status_seen = 0;
    }
    for (int i = 0; i < 2; ++i)
        if (cia402_nmt(m, 0x01, (uint8_t)m->d[i].node) != 0) {
            snprintf(msg, msg_len, "node %d: NMT start: %s", m->d[i].node, bus->error);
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

void cia402_emergency_stop(cia402_master *m) {
    /* only stack frames and the transport's raw send: safe in a signal handler */
    if (!m->bus || !m->bus->send_raw || m->d[0].node == 0 || m->d[1].node == 0) return; /* not started */
    for (int i = 0; i < 2; ++i) {
        bench_can_frame f = {.id = COB_RPDO1 + (unsigned)m->d[i].node, .len = 4, .data = {0, 0, 0, 0}};
        m->bus->send_raw(m->bus, &f);
    }
    bench_can_frame sync = {.id = COB_SYNC, .len = 0};
    m->bus->send_raw(m->bus, &sync); /* the synchronous RPDOs act on this SYNC */
    for (int i = 0; i < 2; ++i) {
        bench_can_frame nmt = {.id = 0, .len = 2, .data = {0x80, (uint8_t)m->d[i].node}};
        m->bus->send_raw(m->bus, &nmt);
    }
}

/* Handle every frame already received, without waiting. */
static int drain(cia402_master *m, char *msg, size_t msg_len) {
    bench_can_frame f;
    int r;
    while ((r = m->bus->recv(m->bus, &f, 0)) == 1) handle(m, &f);
    if (r < 0) {
        m->window_open = 0;
        snprintf(msg, msg_len, "bus: %s", m->bus->error);
        return -1;
    }
    return 0;
}

int cia402_sync(cia402_master *m, char *msg, size_t msg_len) {
    /* frames already queued answer earlier SYNCs: heartbeats and EMCYs count, TPDOs are late */
    if (drain(m, msg, msg_len) != 0) return BENCH_FAULT_BACKEND;
    for (int i = 0; i < 2; ++i) {
        cia402_drive *d = &m->d[i];
        d->late = d->late_pending;
        d->late_cycle = m->cycle;
        d->late_pending = 0;
        /* after a stale cycle or a late frame, a second frame may come in this window: wait for
         * the window's end before trusting the axis */
        d->recovering = d->late > 0 || d->cycle != m->cycle;
        d->fresh = 0;
        memset(d->in_window, 0, sizeof d->in_window);
    }
    m->complete_ns = 0;
    bench_can_frame f = {.id = COB_SYNC, .len = 0};
    m->cycle++; /* from the send on, a cyclic TPDO is this cycle's */
    m->window_open = 1;
    m->sync_ns = bench_now_ns();
    if (m->bus->send(m->bus, &f) != 0) {
        m->window_open = 0;
        snprintf(msg, msg_len, "SYNC: %s", m->bus->error);
        return BENCH_FAULT_BACKEND;
    }
    return 0;
}

/* Drive d has each cyclic TPDO exactly once in this window. */
static int window_valid(const cia402_drive *d) {
    for (int k = 0; k < BENCH_MAX_TPDO; ++k)
        if (d->in_window[k] > 1) return 0;
    return d->fresh == d->fresh_need;
}

void cia402_stale_reason(const cia402_master *m, int i, char *buf, size_t len) {
    const cia402_drive *d = &m->d[i];
    if (len) buf[0] = 0;
    if (d->cycle == m->cycle) return;
    int k = 0; /* the first cyclic TPDO not right */
    while (k + 1 < d->layout.n_tpdo && (!d->layout.tpdo[k].on_sync || d->in_window[k] == 1)) ++k;
    char what[96], late[128] = "";
    if (d->in_window[k] == 0)
        snprintf(what, sizeof what, "TPDO%d: nothing arrived in the window", k + 1);
    else
        snprintf(what, sizeof what, "TPDO%d: %u frames in one window (one answers an earlier SYNC)", k + 1,
                 (unsigned)d->in_window[k]);
    if (d->late)
        snprintf(late, sizeof late, "; %d late frame%s after cycle %u's window closed, discarded", d->late,
                 d->late > 1 ? "s" : "", (unsigned)d->late_cycle);
    snprintf(buf, len, "node %d: cycle %u: %s%s", d->node, (unsigned)m->cycle, what, late);
}

int cia402_collect(cia402_master *m, int64_t deadline_ns, int require_enabled, char *msg, size_t msg_len) {
    for (;;) {
        const int wait_all = m->d[0].recovering || m->d[1].recovering;
        if (!wait_all && m->d[0].fresh == m->d[0].fresh_need && m->d[1].fresh == m->d[1].fresh_need) break;
        int64_t left = deadline_ns - bench_now_ns();
        if (left <= 0) break;
        bench_can_frame f;
        int r = m->bus->recv(m->bus, &f, left);
        if (r < 0) {
            m->window_open = 0;
            snprintf(msg, msg_len, "bus: %s", m->bus->error);
            return BENCH_FAULT_BACKEND;
        }
        if (r == 1) handle(m, &f);
    }
    /* Whatever is queued already is read before anything is judged: a master held up itself
     * (descheduled past heartbeat_timeout) must not call a drive's heartbeat lost while it waits
     * in the queue. Before the deadline (the set was complete early) it is this window's: a
     * second cyclic TPDO makes the axis stale; after it, late. */
    if (bench_now_ns() >= deadline_ns) m->window_open = 0;
    if (drain(m, msg, msg_len) != 0) return BENCH_FAULT_BACKEND;
    m->window_open = 0; /* what comes now is late (drained at the next SYNC, discarded) */
    int64_t now = bench_now_ns();
    for (int i = 0; i < 2; ++i) {
        cia402_drive *d = &m->d[i];
        cia402_state s = cia402_decode(d->statusword);
        const int valid = window_valid(d);
        if (valid) {
            d->missed = 0;
            d->cycle = m->cycle;
        } else if (++d->missed >= m->cfg.tpdo_max_missed) {
            char why[256];
            cia402_stale_reason(m, i, why, sizeof why);
            snprintf(msg, msg_len, "%s: missing or late for %d consecutive cycles", why, d->missed);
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
        if (require_enabled && d->status_seen && d->mode_display != 10) {
            snprintf(msg, msg_len, "node %d: modes of operation display 0x6061 = %d, not 10 (cyclic synchronous "
                     "torque): the drive changed its mode", d->node, d->mode_display);
            return BENCH_FAULT_DRIVE_STATE;
        }
        if (require_enabled && valid && s != CIA402_OPERATION_ENABLED) {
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
        int16_t raw = cia402_torque_permille(&m->cfg, i, d->rated_Nm, d->max_permille, tau[i]);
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
    /* the master's heartbeat comes from the control loop (it stops when the loop stops), after
     * the RPDOs: never in the TPDO window the bus budget reserves for the drives */
    const int64_t now = bench_now_ns();
    if (now >= m->next_heartbeat_ns) {
        bench_can_frame hb = {.id = COB_HEARTBEAT + (unsigned)m->cfg.master_node_id, .len = 1,
                              .data = {NMT_OPERATIONAL}};
        if (m->bus->send(m->bus, &hb) != 0) {
            snprintf(msg, msg_len, "master heartbeat: %s", m->bus->error);
            return BENCH_FAULT_BACKEND;
        }
        const int64_t hp = (int64_t)llround(m->cfg.master_heartbeat_period * 1e9);
        m->next_heartbeat_ns = m->next_heartbeat_ns + hp > now ? m->next_heartbeat_ns + hp : now + hp;
    }
    return 0;
}

static int set_mode(cia402_master *m, int n, int8_t mode, char *msg, size_t msg_len) {
    if (cia402_sdo_write(m, n, 0x6060, 0, (uint8_t)mode, 1, msg, msg_len) != 0) return -1;
    uint32_t got = 0;
    if (cia402_sdo_read(m, n, 0x6061, 0, &got, msg, msg_len) != 0) return -1;
    if ((int8_t)got != mode) {
        snprintf(msg, msg_len, "node %d: modes of operation display 0x6061 = %d after writing 0x6060 = %d",
                 n, (int8_t)got, mode);
        return -1;
    }
    /* the newest word on the mode: a statusword TPDO sent before the change came in before this
     * answer, the one after it may wait for its inhibit time */
    drive_of(m, (unsigned)n)->mode_display = mode;
    return 0;
}

int cia402_home(cia402_master *m, int free_running, char *msg, size_t msg_len) {
    const bench_cia402_config *c = &m->cfg;
    for (int i = 0; i < 2; ++i) {
        const int n = m->d[i].node;
        /* the position the drive shall read at home, in its own counts */
        const double counts = c->polarity[i] * (c->home_position[i] - c->position_offset[i]) *
                              c->counts_per_rev[i] * c->gear_ratio[i] / (2.0 * M_PI);
        if (set_mode(m, n, 6, msg, msg_len) != 0 ||
            cia402_sdo_write(m, n, 0x6098, 0, (uint8_t)(int8_t)c->homing_method[i], 1, msg, msg_len) != 0 ||
            cia402_sdo_write(m, n, 0x607C, 0, (uint32_t)(int32_t)lround(counts), 4, msg, msg_len) != 0)
            return BENCH_FAULT_BACKEND;
    }
    const double zero[2] = {0, 0};
    const int64_t period_ns = (int64_t)llround(m->period * 1e9);
    const int64_t deadline = bench_now_ns() + (int64_t)(c->homing_timeout * 1e9);
    int done = 0, rc = 0, started[2] = {0, 0}; /* cycles since bit 4 was sent */
    while (!done) {
        int64_t t = bench_now_ns();
        if (t > deadline) {
            snprintf(msg, msg_len, "homing not attained within homing_timeout = %g s (statuswords 0x%04X, 0x%04X)",
                     c->homing_timeout, m->d[0].statusword, m->d[1].statusword);
            rc = BENCH_FAULT_ENABLE;
            break;
        }
        if ((rc = cia402_sync(m, msg, msg_len)) != 0) break;
        if ((rc = cia402_collect(m, t + (int64_t)(c->tpdo_timeout * 1e9), 0, msg, msg_len)) != 0) break;
        done = 1;
        for (int i = 0; i < 2; ++i) {
            cia402_drive *d = &m->d[i];
            cia402_state s = cia402_decode(d->statusword);
            if (s == CIA402_FAULT || (d->statusword & 0x2000)) {
                snprintf(msg, msg_len, "node %d: homing method %d failed (statusword 0x%04X%s)", d->node,
                         c->homing_method[i], d->statusword, (d->statusword & 0x2000) ? ": homing error" : "");
                rc = BENCH_FAULT_DRIVE_FAULT;
                break;
            }
            if (s == CIA402_OPERATION_ENABLED) {
                d->controlword = CIA402_CW_ENABLE_OPERATION | 0x10; /* bit 4: start homing */
                /* bits 12 + 10 count only once the drive has seen bit 4 (a statusword of an
                 * earlier homing or of another mode may still carry them) */
                done &= started[i]++ >= 2 && (d->statusword & 0x1400) == 0x1400;
            } else {
                d->controlword = cia402_controlword_towards_enabled(s, 0);
                done = 0;
            }
        }
        if (rc) break;
        if ((rc = cia402_send_rpdo(m, zero, msg, msg_len)) != 0) break;
        if (!free_running) bench_sleep_until(t + period_ns);
    }
    /* disabled again, back to cyclic synchronous torque */
    for (int i = 0; i < 2; ++i) m->d[i].controlword = CIA402_CW_DISABLE_VOLTAGE;
    for (int k = 0; k < 3; ++k) {
        char tmp[256];
        int64_t t = bench_now_ns();
        cia402_send_rpdo(m, zero, tmp, sizeof tmp);
        cia402_sync(m, tmp, sizeof tmp);
        cia402_collect(m, t + (int64_t)(c->tpdo_timeout * 1e9), 0, tmp, sizeof tmp);
    }
    if (rc) return rc;
    for (int i = 0; i < 2; ++i)
        if (set_mode(m, m->d[i].node, 10, msg, msg_len) != 0) return BENCH_FAULT_BACKEND;
    return 0;
}
