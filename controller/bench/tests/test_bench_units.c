/* Unit tests of the bench runtime's parts: config parsing, cycle statistics and deadlines,
 * the log ring, CAN frame codec and UDP loopback, the SocketCAN transport over a socketpair,
 * CiA 402 decoding and scaling. */
#define _GNU_SOURCE
#include <math.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <sys/socket.h>
#include <time.h>

#include "bench_can.h"
#include "bench_bus.h"
#include "bench_cia402.h"
#include "bench_config.h"
#include "bench_log.h"
#include "bench_rt.h"

static int checks, failures;
#define CHECK(cond, ...)                                                   \
    do {                                                                   \
        checks++;                                                          \
        if (!(cond)) {                                                     \
            failures++;                                                    \
            fprintf(stderr, "%s:%d: FAILED %s: ", __FILE__, __LINE__, #cond); \
            fprintf(stderr, __VA_ARGS__);                                  \
            fputc('\n', stderr);                                           \
        }                                                                  \
    } while (0)

static const char *GOOD =
    "[run]\nbackend = \"cia402\"\nperiod = \"250 us\"\n"
    "[controller]\nvariant = \"full\"\nwn = \"10 Hz\"\nzeta = 0.7\ntau_max = [\"1 N.m\", \"1200 mN.m\"]\n"
    "[controller.model]\nmp = \"150 g\"\n"
    "[cia402]\ntransport = \"udp\"\nudp_port = 40000\nudp_peer_port = 40001\nnode_ids = [3, 4]\n"
    "counts_per_rev = 4096\ngear_ratio = [2.0, 3.0]\nmax_torque = \"1.5 N.m\"\n"
    "bus_check = \"warn\"\n"; /* 4 kHz is above what 1 Mbit/s carries: warned, not refused */
/* 4000 counts per joint revolution at 4 kHz: the default stale check (20 periods at 0.05 rad/s =
 * 0.25 mrad) spans less than one count (1.5 mrad), refused; 200 periods span 2.5 mrad */
static const char *STALE_GOOD = "stale_steps = 200\nstale_qd_ref_min = \"0.05 rad/s\"\n";

static void test_config(void) {
    bench_config c;
    char msg[512];
    char good[2048];
    const char *ins = strstr(GOOD, "[controller.model]");
    snprintf(good, sizeof good, "%.*s%s%s", (int)(ins - GOOD), GOOD, STALE_GOOD, ins);
    int rc = bench_config_parse(GOOD, "good.toml", "/base", &c, msg, sizeof msg);
    CHECK(rc != 0 && strstr(msg, "good.toml: [controller] stale_steps = 20: ") &&
              strstr(msg, "not more than one encoder count of joint 1"), "default stale check: '%s'", msg);
    rc = bench_config_parse(good, "good.toml", "/base", &c, msg, sizeof msg);
    CHECK(rc == 0, "good config rejected: %s", msg);
    CHECK(c.ctrl.stale_steps == 200 && c.ctrl.stale_qd_ref_min == 0.05, "stale keys %d %g",
          c.ctrl.stale_steps, c.ctrl.stale_qd_ref_min);
    CHECK(c.backend == BENCH_BACKEND_CIA402 && c.timing == BENCH_TIMING_REALTIME, "backend/timing");
    CHECK(fabs(c.period - 250e-6) < 1e-15, "period %g", c.period);
    const double wn = 2 * M_PI * 10;
    CHECK(fabs(c.ctrl.kp[0] - wn * wn) < 1e-9 && fabs(c.ctrl.kd[1] - 2 * 0.7 * wn) < 1e-12, "gains");
    CHECK(c.ctrl.tau_max[0] == 1.0 && fabs(c.ctrl.tau_max[1] - 1.2) < 1e-15, "tau_max pair");
    CHECK(fabs(c.ctrl.model.mp - 0.15) < 1e-15, "model override mp = %g", c.ctrl.model.mp);
    CHECK(c.cia402.node_id[0] == 3 && c.cia402.gear_ratio[1] == 3.0 && c.cia402.counts_per_rev[0] == 4096,
          "cia402 values");
    CHECK(fabs(c.cia402.heartbeat_timeout - 3 * c.cia402.heartbeat_period) < 1e-15, "heartbeat default");

    struct { const char *edit, *with, *expect; } bad[] = {
        {"zeta = 0.7", "zeta = 0.7\nzetta = 1", "good.toml:8: [controller] zetta: unknown key"},
        {"wn = \"10 Hz\"\n", "", "[controller] wn: missing (required)"},
        {"\"250 us\"", "\"250 kg\"", "[run] period = \"250 kg\": unit 'kg' is wrong here"},
        {"\"250 us\"", "\"2 s\"", "[run] period = \"2 s\": out of range"},
        {"node_ids = [3, 4]", "node_ids = [3, 300]", "[cia402] node_ids = 300: out of range [1, 127]"},
        {"mp = \"150 g\"", "mp = \"150 m\"", "[controller.model] mp = \"150 m\": unit 'm'"},
        {"[run]", "[runn]\n[run]", "unknown section [runn]"},
        {"zeta = 0.7", "zeta = 0.7\nkd = 5.0", "not both"},
        {"stale_steps = 200", "stale_steps = -1", "good.toml:9: [controller] stale_steps = -1: out of range"},
        {"stale_steps = 200", "stale_steps = 2.5", "[controller] stale_steps = 2.5: must be an integer"},
        {"\"0.05 rad/s\"", "\"0.05 m\"", "[controller] stale_qd_ref_min = \"0.05 m\": unit 'm'"},
        {"\"0.05 rad/s\"", "-1", "[controller] stale_qd_ref_min = -1: out of range"},
        /* not ASCII or a control character: refused before toml++ sees it (tomlplusplus#295) */
        {"zeta = 0.7", "zeta = 0.7 # \xC2\xB0", "good.toml:7: column 14: byte 0xC2: not ASCII"},
        {"[run]", "\xEF\xBB\xBF[run]", "good.toml:1: column 1: byte 0xEF: not ASCII"},
        {"zeta = 0.7", "zeta\xC2\xA0= 0.7", "good.toml:7: column 5: byte 0xC2"},
        {"zeta = 0.7", "zeta = \x01.7", "good.toml:7: column 8: byte 0x01: a control character"},
        {"zeta = 0.7", "zeta = 0.7\x7F", "good.toml:7: column 11: byte 0x7F"},
        /* the cia402 units, identity, fail-safe, homing and vendor writes */
        {"bus_check", "home_position = [0.1, 0.2]\nbus_check", "[cia402] home_position: only with homing_method"},
        {"bus_check", "homing_method = [37, 37]\nbus_check", "[cia402] home_position: missing (required)"},
        {"bus_check", "polarity = [1, 0]\nbus_check", "[cia402] polarity: 0 is not a polarity"},
        {"bus_check", "velocity_unit = \"rad/s\"\nbus_check", "[cia402] velocity_unit = \"rad/s\": must be one of"},
        {"bus_check", "vendor_id = 7\nbus_check", "[cia402] vendor_id: needs an array of 2 integers"},
        {"bus_check", "master_node_id = 4\nbus_check", "[cia402] master_node_id = 4: a drive has this node id"},
        {"bus_check", "drive_heartbeat_timeout = \"15 ms\"\nbus_check",
         "[cia402] drive_heartbeat_timeout: below 2 x master_heartbeat_period"},
        {"bus_check", "abort_connection_option = 4\nbus_check", "[cia402] abort_connection_option = 4: out of range"},
        {"bus_check", "rpdo_timeout = \"0.5 ms\"\nbus_check", "[cia402] rpdo_timeout: below 3 x period"},
        {"bus_check = \"warn\"\n", "bus_check = \"warn\"\n[[cia402.sdo]]\nnode = 5\nindex = 0x2000\nsub = 0\n"
         "type = \"u8\"\nvalue = 1\n", "[cia402.sdo[0]] node = 5: not one of node_ids"},
        {"bus_check = \"warn\"\n", "bus_check = \"warn\"\n[[cia402.sdo]]\nnode = 3\nindex = 0x2000\nsub = 0\n"
         "type = \"u8\"\nvalue = 256\n", "[cia402.sdo[0]] value = 256: out of range [0, 255]"},
        {"bus_check = \"warn\"\n", "bus_check = \"warn\"\n[[cia402.sdo]]\nnode = 3\nindex = 0x1A00\nsub = 0\n"
         "type = \"u8\"\nvalue = 1\n", "[cia402.sdo[0]] index: PDO parameters are the master's"},
        {"bus_check = \"warn\"\n", "bus_check = \"warn\"\n[[cia402.sdo]]\nnode = 3\nindex = 0x2000\nsub = 0\n"
         "type = \"f32\"\nvalue = 1\n", "[cia402.sdo[0]] type = \"f32\": must be one of"},
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; ++i) {
        char text[2048];
        const char *p = strstr(good, bad[i].edit);
        CHECK(p != NULL, "case %zu: edit not found", i);
        if (!p) continue;
        snprintf(text, sizeof text, "%.*s%s%s", (int)(p - good), good, bad[i].with, p + strlen(bad[i].edit));
        rc = bench_config_parse(text, "good.toml", "/base", &c, msg, sizeof msg);
        CHECK(rc != 0 && strstr(msg, bad[i].expect), "case %zu: rc %d, message '%s', expected '%s'", i, rc,
              msg, bad[i].expect);
    }
}

static void test_shipped_configs(void) {
    static bench_config c;
    char msg[512];
    CHECK(bench_config_load(BENCH_SOURCE_DIR "/sil.toml", &c, msg, sizeof msg) == 0, "sil.toml: %s", msg);
    CHECK(c.backend == BENCH_BACKEND_FMU && strstr(c.fmu.path, "/../../build/fmu/FiveBar.fmu"),
          "sil.toml: backend %d, path %s", c.backend, c.fmu.path);
    CHECK(bench_config_load(BENCH_SOURCE_DIR "/cia402.toml", &c, msg, sizeof msg) == 0, "cia402.toml: %s", msg);
    CHECK(c.backend == BENCH_BACKEND_CIA402 && c.cia402.udp_port == 47000, "cia402.toml values");
    /* the example configs of real drive families load, with the units their manuals give */
    CHECK(bench_config_load(BENCH_SOURCE_DIR "/cia402_elmo.toml", &c, msg, sizeof msg) == 0, "elmo: %s", msg);
    CHECK(c.cia402.transport == BENCH_TRANSPORT_SOCKETCAN && c.cia402.vendor_id[0] == 0x9A &&
          c.cia402.n_sdo == 2 && c.cia402.sdo[0].index == 0x6076 && c.cia402.sdo[0].value == 1270,
          "elmo values");
    CHECK(bench_config_load(BENCH_SOURCE_DIR "/cia402_nanotec.toml", &c, msg, sizeof msg) == 0, "nanotec: %s", msg);
    CHECK(c.cia402.velocity_unit[1] == BENCH_VEL_0_001_RPM && c.cia402.rated_torque[0] == 0.5 &&
          c.cia402.sdo[1].value == 0xFDB44700LL && c.cia402.sdo[1].size == 4, "nanotec values");
    CHECK(bench_config_load("/nonexistent.toml", &c, msg, sizeof msg) != 0 && strstr(msg, "/nonexistent.toml"),
          "missing file: %s", msg);
    /* a file with a NUL byte (which a C string would hide) and one with UTF-8 */
    const struct { const char *bytes; size_t n; const char *expect; } files[] = {
        {"[run]\nbackend = \"fmu\"\0\n", 23, ":2: column 16: byte 0x00: a NUL byte"},
        {"[run]\r\nbackend = \"fm\xC3\xBC\"\n", 24, ":2: column 14: byte 0xC3: not ASCII"},
    };
    for (size_t i = 0; i < sizeof files / sizeof files[0]; ++i) {
        char path[] = "/tmp/bench_units_XXXXXX";
        int fd = mkstemp(path);
        CHECK(fd >= 0 && write(fd, files[i].bytes, files[i].n) == (ssize_t)files[i].n, "temp file");
        close(fd);
        int rc = bench_config_load(path, &c, msg, sizeof msg);
        CHECK(rc != 0 && strncmp(msg, path, strlen(path)) == 0 && strstr(msg, files[i].expect),
              "file %zu: rc %d, '%s', expected '%s'", i, rc, msg, files[i].expect);
        unlink(path);
    }
}

static void test_rt(void) {
    bench_cycle_stats *c = calloc(1, sizeof *c);
    bench_cycle_stats_reset(c);
    int64_t next;
    /* on time: next deadline one period on */
    CHECK(bench_next_deadline(c, 1000, 100, 1050, &next) == 0 && next == 1100, "on time: %lld", (long long)next);
    /* ended at 1350: deadlines 1100, 1200, 1300 passed -> skip 3, next 1400, one overrun */
    CHECK(bench_next_deadline(c, 1000, 100, 1350, &next) == 3 && next == 1400, "overrun: %lld", (long long)next);
    CHECK(c->overruns == 1 && c->skipped == 3, "counts %llu %llu", (unsigned long long)c->overruns,
          (unsigned long long)c->skipped);
    for (int i = 1; i <= 1000; ++i) bench_stat_add(&c->exec, i * 1e-6); /* 1..1000 us */
    CHECK(fabs(bench_stat_p99(&c->exec) - 991e-6) < 1.5e-6, "p99 %g", bench_stat_p99(&c->exec));
    CHECK(fabs(bench_stat_p50(&c->exec) - 500e-6) < 1.5e-6, "p50 %g", bench_stat_p50(&c->exec));
    CHECK(fabs(bench_stat_mean(&c->exec) - 500.5e-6) < 1e-9 && c->exec.max == 1000e-6, "mean/max");
    /* the stats line gives each figure in the order its header names */
    char line[512];
    bench_cycle_stats_format(c, line, sizeof line);
    double mn, mean, p50, p99, mx;
    const char *e = strstr(line, " exec ");
    CHECK(strstr(line, "us(min/mean/p50/p99/max): ") && e &&
          sscanf(e, " exec %lf/%lf/%lf/%lf/%lf", &mn, &mean, &p50, &p99, &mx) == 5 &&
          fabs(mn - 1.0) < 0.05 && fabs(mean - 500.5) < 0.05 && fabs(p50 - bench_stat_p50(&c->exec) * 1e6) < 0.05 &&
          fabs(p99 - bench_stat_p99(&c->exec) * 1e6) < 0.05 && fabs(mx - 1000.0) < 0.05, "stats line '%s'", line);
    free(c);
}

static void test_log(void) {
    char path[] = "/tmp/bench-log-XXXXXX";
    int fd = mkstemp(path);
    close(fd);
    char msg[256];
    bench_logger *lg = bench_log_open(path, 1024, msg, sizeof msg);
    CHECK(lg != NULL, "open: %s", msg);
    if (!lg) return;
    bench_record r;
    memset(&r, 0, sizeof r);
    int pushed = 0;
    for (int i = 0; i < 3000; ++i) { /* more than the ring: the writer drains meanwhile */
        r.t = i * 1e-3;
        r.fault_code = i % 7;
        while (bench_log_push(lg, &r) != 0) usleep(100);
        pushed++;
    }
    /* 40x the ring as fast as the producer can: bench_log_push_wait waits, never drops */
    const uint64_t dropped0 = bench_log_dropped(lg); /* the refused pushes above count */
    for (int i = 3000; i < 3000 + 40 * 1024; ++i) {
        r.t = i * 1e-3;
        CHECK(bench_log_push_wait(lg, &r, 10.0) == 0, "push_wait dropped record %d", i);
        pushed++;
    }
    CHECK(bench_log_dropped(lg) == dropped0, "dropped %llu", (unsigned long long)(bench_log_dropped(lg) - dropped0));
    CHECK(bench_log_close(lg, "line one\nline two") == 0, "close");
    FILE *f = fopen(path, "r");
    char line[1024];
    int rows = 0, comments = 0, header = 0, ordered = 1;
    double last = -1;
    while (fgets(line, sizeof line, f)) {
        if (line[0] == '#') comments++;
        else if (!header) header = strncmp(line, bench_log_header, strlen(bench_log_header)) == 0;
        else {
            double t = atof(line);
            ordered &= t > last;
            last = t;
            rows++;
        }
    }
    fclose(f);
    unlink(path);
    CHECK(header && rows == pushed && comments == 2 && ordered, "rows %d/%d comments %d ordered %d", rows,
          pushed, comments, ordered);
    /* a round trip of the CSV text keeps every double exactly */
    r.q[0] = 0.1 + 0.2;
    r.tau[1] = -1.0 / 3.0;
    bench_log_format(&r, line, sizeof line);
    double v[22];
    char *p = line;
    for (int i = 0; i < 22; ++i) {
        v[i] = strtod(p, &p);
        p++;
    }
    CHECK(v[1] == 0.1 + 0.2 && v[18] == -1.0 / 3.0, "round trip %.17g %.17g", v[1], v[18]);
    /* shortest round-trip text: extremes come back bit for bit, too short a buffer is -1 */
    const double x[] = {5e-324, -1.7976931348623157e308, 2.2250738585072014e-308, -0.0, 1e23, 123456.789};
    for (size_t i = 0; i < sizeof x / sizeof x[0]; ++i) {
        r.q[1] = x[i];
        CHECK(bench_log_format(&r, line, sizeof line) > 0, "format %g", x[i]);
        p = line;
        for (int j = 0; j < 3; ++j) {
            v[j] = strtod(p, &p);
            p++;
        }
        CHECK(memcmp(&v[2], &x[i], sizeof(double)) == 0, "round trip of %.17g: %.17g", x[i], v[2]);
    }
    CHECK(bench_log_format(&r, line, 40) == -1, "short buffer not refused");
    /* the integer columns: the text of "%d" (negative and extreme codes too) */
    const int iv[][3] = {{0, 0, 0}, {1, 12, -1}, {INT_MIN, INT_MAX, -7}};
    for (size_t i = 0; i < sizeof iv / sizeof iv[0]; ++i) {
        r.saturated = iv[i][0];
        r.fault_code = iv[i][1];
        r.mode_est = iv[i][2];
        CHECK(bench_log_format(&r, line, sizeof line) > 0, "format ints %zu", i);
        p = line;
        for (int j = 0; j < 20; ++j) p = strchr(p, ',') + 1;
        char want[64];
        snprintf(want, sizeof want, "%d,%d,%d,", iv[i][0], iv[i][1], iv[i][2]);
        CHECK(strncmp(p, want, strlen(want)) == 0, "integer columns '%.40s', want '%s'", p, want);
    }
}

static void test_can(void) {
    bench_can_frame f = {.id = 0x281, .len = 6, .data = {1, 2, 3, 4, 5, 6, 0, 0}}, g;
    uint8_t w[16];
    bench_can_encode(&f, w);
    CHECK(w[0] == 0x81 && w[1] == 0x02 && w[4] == 6 && w[8] == 1 && w[13] == 6, "wire layout");
    CHECK(bench_can_decode(w, 16, &g) == 0 && g.id == f.id && g.len == 6 && memcmp(g.data, f.data, 6) == 0,
          "decode");
    w[4] = 9;
    CHECK(bench_can_decode(w, 16, &g) != 0 && bench_can_decode(w, 15, &g) != 0, "bad datagrams accepted");
    /* two endpoints on 127.0.0.1 (ports chosen high; a clash only skips this part) */
    char msg[256];
    bench_can *a = bench_can_udp_open(46913, 46914, msg, sizeof msg);
    bench_can *b = a ? bench_can_udp_open(46914, 46913, msg, sizeof msg) : NULL;
    if (!a || !b) {
        fprintf(stderr, "udp loopback part skipped: %s\n", msg);
        if (a) a->close(a);
        return;
    }
    CHECK(b->recv(b, &g, 0) == 0, "nothing sent yet");
    CHECK(a->send(a, &f) == 0, "send: %s", a->error);
    CHECK(b->recv(b, &g, 1000000000LL) == 1 && g.id == 0x281 && g.data[5] == 6, "loopback frame");
    a->close(a);
    b->close(b);
    /* SocketCAN: no AF_CAN / no such interface here -> NULL and a message naming it */
    bench_can *s = bench_can_socketcan_open("vcan7", msg, sizeof msg);
    CHECK(s == NULL && strstr(msg, "socketcan vcan7"), "socketcan: %s", msg);
    if (s) s->close(s);
}

/* The peer end of a socketpair standing for the kernel's raw CAN socket: one struct can_frame
 * per datagram, as AF_CAN delivers them. */
static void peer_put(int fd, uint32_t id, uint8_t len, const uint8_t data[8]) {
    struct can_frame cf;
    memset(&cf, 0, sizeof cf);
    cf.can_id = id;
    cf.len = len;
    if (data) memcpy(cf.data, data, 8);
    CHECK(send(fd, &cf, sizeof cf, 0) == (ssize_t)sizeof cf, "peer send");
}

static double now_s(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + ts.tv_nsec * 1e-9;
}

/* The SocketCAN transport's receive, error-frame and send paths (no AF_CAN here: the same code
 * on a datagram socketpair). Each error state the master must stop on is -1 naming it; what the
 * bus survives is passed over; a full transmit queue is an error after a bounded wait. */
static void test_socketcan_transport(void) {
    int sv[2];
    CHECK(socketpair(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0, sv) == 0, "socketpair");
    char msg[256];
    bench_can *b = bench_can_socketcan_adopt(sv[0], msg, sizeof msg);
    CHECK(b != NULL, "adopt: %s", msg);
    if (!b) return;
    bench_can_frame f;
    const uint8_t d8[8] = {1, 2, 3, 4, 5, 6, 7, 8}, zero[8] = {0};
    CHECK(b->recv(b, &f, 0) == 0, "nothing sent yet");
    peer_put(sv[1], 0x181, 8, d8);
    CHECK(b->recv(b, &f, 1000000000LL) == 1 && f.id == 0x181 && f.len == 8 && f.data[7] == 8, "frame");
    /* not ours (extended id, remote request), then survivable error frames: passed over */
    peer_put(sv[1], CAN_EFF_FLAG | 0x181, 8, d8);
    peer_put(sv[1], CAN_RTR_FLAG | 0x181, 0, NULL);
    uint8_t warn[8] = {0};
    warn[1] = CAN_ERR_CRTL_TX_WARNING | CAN_ERR_CRTL_RX_WARNING;
    peer_put(sv[1], CAN_ERR_FLAG | CAN_ERR_CRTL, 8, warn);
    peer_put(sv[1], CAN_ERR_FLAG | CAN_ERR_LOSTARB, 8, zero);
    peer_put(sv[1], CAN_ERR_FLAG | CAN_ERR_RESTARTED, 8, zero);
    peer_put(sv[1], 0x282, 2, d8);
    CHECK(b->recv(b, &f, 1000000000LL) == 1 && f.id == 0x282 && f.len == 2,
          "survivable frames not passed over: id 0x%X, '%s'", (unsigned)f.id, b->error);
    /* the states the master stops on */
    struct { uint32_t id; uint8_t d1, tec, rec; const char *expect; } bad[] = {
        {CAN_ERR_FLAG | CAN_ERR_BUSOFF, 0, 0, 0, "controller bus-off"},
        {CAN_ERR_FLAG | CAN_ERR_CRTL, CAN_ERR_CRTL_TX_PASSIVE, 136, 0, "error-passive (transmit, data[1] 0x20, tx/rx error counters 136/0)"},
        {CAN_ERR_FLAG | CAN_ERR_CRTL, CAN_ERR_CRTL_RX_PASSIVE, 0, 128, "error-passive (receive, data[1] 0x10, tx/rx error counters 0/128)"},
        {CAN_ERR_FLAG | CAN_ERR_TX_TIMEOUT, 0, 0, 0, "transmit timeout"},
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; ++i) {
        uint8_t d[8] = {0};
        d[1] = bad[i].d1;
        d[6] = bad[i].tec;
        d[7] = bad[i].rec;
        peer_put(sv[1], bad[i].id, 8, d);
        b->error[0] = 0;
        int r = b->recv(b, &f, 1000000000LL);
        CHECK(r == -1 && strstr(b->error, bad[i].expect), "error frame %zu: %d '%s', expected '%s'", i, r,
              b->error, bad[i].expect);
    }
    /* the UDP loopback reads the same error frames from its wire format */
    bench_can *u = bench_can_udp_open(46915, 46916, msg, sizeof msg);
    bench_can *v = u ? bench_can_udp_open(46916, 46915, msg, sizeof msg) : NULL;
    if (u && v) {
        bench_can_frame e = {.id = CAN_ERR_FLAG | CAN_ERR_CRTL, .len = 8, .data = {0, CAN_ERR_CRTL_TX_PASSIVE}};
        CHECK(u->send(u, &e) == 0 && v->recv(v, &f, 1000000000LL) == -1 &&
              strstr(v->error, "error-passive (transmit"), "udp error frame: '%s'", v->error);
    } else {
        fprintf(stderr, "udp error-frame part skipped: %s\n", msg);
    }
    if (u) u->close(u);
    if (v) v->close(v);
    /* sends: to the peer; with its queue full (the peer reads nothing) the send waits a bounded
     * time and fails naming the frame, never blocks the cycle */
    bench_can_frame out = {.id = 0x201, .len = 4, .data = {9, 8, 7, 6}};
    struct can_frame got;
    CHECK(b->send(b, &out) == 0 && recv(sv[1], &got, sizeof got, 0) == (ssize_t)sizeof got &&
          got.can_id == 0x201 && got.len == 4 && got.data[3] == 6, "send");
    int sent = 0;
    while (b->send_raw(b, &out) == 0 && sent < 1000000) ++sent;
    double t0 = now_s();
    int r = b->send(b, &out);
    double waited = now_s() - t0;
    CHECK(sent < 1000000 && r == -1 && strstr(b->error, "send 0x201: transmit queue full"),
          "full queue: %d after %d frames, '%s'", r, sent, b->error);
    CHECK(waited < 1.0, "a send on a full queue waited %.3f s", waited); /* bounded: 0.2 ms nominal */
    close(sv[1]);
    b->close(b);
}

static void test_cia402(void) {
    CHECK(cia402_decode(0x0240) == CIA402_SWITCH_ON_DISABLED, "SOD");
    CHECK(cia402_decode(0x0221) == CIA402_READY_TO_SWITCH_ON, "RTSO");
    CHECK(cia402_decode(0x0233) == CIA402_SWITCHED_ON, "SO");
    CHECK(cia402_decode(0x1637) == CIA402_OPERATION_ENABLED, "OE with other bits");
    CHECK(cia402_decode(0x0217) == CIA402_QUICK_STOP_ACTIVE, "QS");
    CHECK(cia402_decode(0x0208) == CIA402_FAULT && cia402_decode(0x021F) == CIA402_FAULT_REACTION, "fault");
    CHECK(cia402_controlword_towards_enabled(CIA402_SWITCH_ON_DISABLED, 0) == 0x06, "shutdown");
    CHECK(cia402_controlword_towards_enabled(CIA402_READY_TO_SWITCH_ON, 0) == 0x07, "switch on");
    CHECK(cia402_controlword_towards_enabled(CIA402_SWITCHED_ON, 0) == 0x0F, "enable");
    CHECK(cia402_controlword_towards_enabled(CIA402_FAULT, 0) == 0x00, "no reset unless asked");
    CHECK(cia402_controlword_towards_enabled(CIA402_FAULT, 1) == 0x80, "reset when asked");
    bench_cia402_config cc;
    memset(&cc, 0, sizeof cc);
    cc.counts_per_rev[0] = 4096;
    cc.gear_ratio[0] = 2.0;
    cc.position_offset[0] = 0.5;
    cc.polarity[0] = 1;
    cc.velocity_from_drive[0] = 1;
    cc.velocity_unit[0] = BENCH_VEL_COUNTS_PER_S;
    /* 8192 counts = one motor turn x 2 = one joint turn... at gear 2: half a joint turn */
    CHECK(fabs(cia402_position_rad(&cc, 0, 4096) - (0.5 + M_PI)) < 1e-12, "position scaling");
    CHECK(fabs(cia402_velocity_rad_s(&cc, 0, -8192) + 2 * M_PI) < 1e-12, "velocity scaling");
    /* 0.3 N.m at the joint = 0.15 N.m at the motor = 100 per-mille of 1500 mN.m */
    CHECK(cia402_torque_permille(&cc, 0, 1.5, 1000, 0.3) == 100, "torque per-mille");
    CHECK(fabs(cia402_torque_nm(&cc, 0, 1.5, 100) - 0.3) < 1e-12, "torque back");
    CHECK(cia402_torque_permille(&cc, 0, 1.5, 500, 10.0) == 500 &&
          cia402_torque_permille(&cc, 0, 1.5, 500, -10.0) == -500, "clamped at 0x6072");
    /* polarity -1: the drive counts the other way, and its torque acts the other way */
    cc.polarity[0] = -1;
    CHECK(fabs(cia402_position_rad(&cc, 0, 4096) - (0.5 - M_PI)) < 1e-12, "position polarity");
    CHECK(cia402_torque_permille(&cc, 0, 1.5, 1000, 0.3) == -100, "torque polarity");
    CHECK(fabs(cia402_torque_nm(&cc, 0, 1.5, -100) - 0.3) < 1e-12, "torque polarity back");
    /* velocity in 0.001 rpm of the motor: 60000 = 1 motor rev/s = half a joint rev/s at gear 2 */
    cc.polarity[0] = 1;
    cc.velocity_unit[0] = BENCH_VEL_0_001_RPM;
    CHECK(fabs(cia402_velocity_rad_s(&cc, 0, 60000) - M_PI) < 1e-12, "velocity in 0.001 rpm");
    cc.velocity_unit[0] = BENCH_VEL_RPM;
    CHECK(fabs(cia402_velocity_rad_s(&cc, 0, 60) - M_PI) < 1e-12, "velocity in rpm");
    CHECK(cia402_velocity_si_code(BENCH_VEL_RPM) == 0x00B44700u &&
          cia402_velocity_si_code(BENCH_VEL_0_001_RPM) == 0xFDB44700u, "0x60A9 codes");
    uint8_t v;
    int8_t e;
    CHECK(cia402_interpolation_period(1e-3, &v, &e) == 0 && v == 1 && e == -3, "0x60C2 of 1 ms");
    CHECK(cia402_interpolation_period(250e-6, &v, &e) == 0 && v == 25 && e == -5, "0x60C2 of 250 us");
    CHECK(cia402_interpolation_period(4e-3, &v, &e) == 0 && v == 4 && e == -3, "0x60C2 of 4 ms");
}

static void test_bus_budget(void) {
    /* worst-case frame bits (Davis et al. 2007): SYNC 55, 8 bytes 135, 4 bytes 95 */
    CHECK(bench_can_frame_bits(0) == 55 && bench_can_frame_bits(8) == 135 && bench_can_frame_bits(4) == 95,
          "frame bits %d %d %d", bench_can_frame_bits(0), bench_can_frame_bits(8), bench_can_frame_bits(4));
    bench_config c;
    char msg[512];
    CHECK(bench_config_load(BENCH_SOURCE_DIR "/cia402.toml", &c, msg, sizeof msg) == 0, "cia402.toml: %s", msg);
    bench_bus_budget b;
    /* the shipped layout at 1 kHz, 1 Mbit/s, tpdo_window 0.7: the worst-case window is the SYNC
     * (55 bits), both 8-byte TPDOs (2 x 135), both on-change statusword TPDOs (3 bytes, 2 x 85:
     * once per 10 ms inhibit each, here in the same cycle) and both drive heartbeats (2 x 65)
     * = 625 us of 700 us; after it the RPDOs (2 x 95) and the master heartbeat (65) = 255 us of
     * the 300 us before the next SYNC */
    CHECK(bench_bus_budget_compute(&c.cia402, 1e-3, &b, msg, sizeof msg) == 0, "default layout: %s", msg);
    CHECK(fabs(b.window_s - 625e-6) < 1e-12 && fabs(b.window_limit_s - 700e-6) < 1e-12, "window %g of %g",
          b.window_s, b.window_limit_s);
    CHECK(b.n_cyclic == 2 && b.n_event == 2 && b.n_heartbeat == 2, "frames %d %d %d", b.n_cyclic, b.n_event,
          b.n_heartbeat);
    CHECK(fabs(b.after_s - 255e-6) < 1e-12 && fabs(b.after_limit_s - 300e-6) < 1e-12, "after %g of %g",
          b.after_s, b.after_limit_s);
    CHECK(b.load < 0.6 && b.load > 0.5, "load %g", b.load);
    bench_cia402_config k = c.cia402;
    k.status_inhibit = 0.2e-3; /* an inhibit below the window: 4 statusword TPDOs per drive fit in it */
    CHECK(bench_bus_budget_compute(&k, 1e-3, &b, msg, sizeof msg) != 0 && strstr(msg, "1135 us") &&
          strstr(msg, "8 on change"), "inhibit 0.2 ms: %s", msg);
    k.status_inhibit = 0; /* no bound at all */
    CHECK(bench_bus_budget_compute(&k, 1e-3, &b, msg, sizeof msg) != 0 && strstr(msg, "status_inhibit = 0"),
          "inhibit 0: %s", msg);
    k = c.cia402;
    k.tpdo_window = 0.8; /* the RPDOs and the heartbeat no longer fit before the next SYNC */
    CHECK(bench_bus_budget_compute(&k, 1e-3, &b, msg, sizeof msg) != 0 && strstr(msg, "255 us") &&
          strstr(msg, "200 us"), "tpdo_window 0.8: %s", msg);
    c.cia402.bit_rate = 500e3; /* the same layout at 500 kbit/s does not fit 1 kHz */
    CHECK(bench_bus_budget_compute(&c.cia402, 1e-3, &b, msg, sizeof msg) != 0 && strstr(msg, "1250 us"),
          "500 kbit/s: %s", msg);
    c.cia402.bit_rate = 1e6;
    c.cia402.pdo_layout = 1; /* two TPDOs per drive (7 + 6 bytes), no on-change one: 665 us of 700 us */
    CHECK(bench_bus_budget_compute(&c.cia402, 1e-3, &b, msg, sizeof msg) == 0 && fabs(b.window_s - 665e-6) < 1e-12,
          "full layout: %s %g", msg, b.window_s);
    c.cia402.tpdo_window = 0.5;
    CHECK(bench_bus_budget_compute(&c.cia402, 1e-3, &b, msg, sizeof msg) != 0 && strstr(msg, "665 us") &&
          strstr(msg, "500 us"), "full layout, window 0.5: %s", msg);
    /* the passive encoder on node 1 (0x60E4:1, 4 bytes in TPDO3 on SYNC, 95 bits): the compact
     * window becomes 625 + 95 = 720 us, over the default 700 us; tpdo_window 0.73 fits it (720
     * of 730 us; the RPDOs and the heartbeat, 255 us, before the next SYNC in 270 us) */
    CHECK(bench_config_load(BENCH_SOURCE_DIR "/cia402.toml", &c, msg, sizeof msg) == 0, "cia402.toml: %s", msg);
    c.cia402.passive_node = c.cia402.node_id[0];
    c.cia402.passive_sub = 1;
    bench_pdo_layout l;
    bench_pdo_layout_of(&c.cia402, 0, &l);
    CHECK(l.n_tpdo == 3 && l.tpdo[2].on_sync && l.tpdo[2].n == 1 && l.tpdo[2].map[0] == 0x60E40120u,
          "node 1 layout: %d TPDOs, TPDO3 0x%08X", l.n_tpdo, (unsigned)l.tpdo[2].map[0]);
    bench_pdo_layout_of(&c.cia402, 1, &l);
    CHECK(l.n_tpdo == 2, "node 2 layout: %d TPDOs", l.n_tpdo);
    CHECK(bench_bus_budget_compute(&c.cia402, 1e-3, &b, msg, sizeof msg) != 0 && strstr(msg, "720 us") &&
          strstr(msg, "3 TPDOs on SYNC") && strstr(msg, "passive encoder 0x60E4:01 in TPDO3 of node 1") &&
          strstr(msg, "700 us"), "passive, window 0.7: %s", msg);
    c.cia402.tpdo_window = 0.73;
    CHECK(bench_bus_budget_compute(&c.cia402, 1e-3, &b, msg, sizeof msg) == 0 && fabs(b.window_s - 720e-6) < 1e-12 &&
          b.n_cyclic == 3 && b.frames_per_cycle == 6 && b.load < 0.7 && b.load > 0.6,
          "passive, window 0.73: %s %g %g", msg, b.window_s, b.load);
    c.cia402.pdo_layout = 1; /* full + passive: 760 us of window, no room for the RPDOs after it at 1 kHz */
    CHECK(bench_bus_budget_compute(&c.cia402, 1e-3, &b, msg, sizeof msg) != 0 && strstr(msg, "760 us"),
          "full + passive: %s", msg);
}

/* An in-memory bus for the cycle-tag logic: frames pushed by the test are received in order. */
typedef struct {
    bench_can base;
    bench_can_frame q[16];
    int head, tail;
} fake_bus;

static int fake_send(bench_can *b, const bench_can_frame *f) { (void)b; (void)f; return 0; }
static int fake_recv(bench_can *b, bench_can_frame *f, int64_t timeout_ns) {
    (void)timeout_ns; /* nothing more will come: collect spins to its deadline */
    fake_bus *u = (fake_bus *)b;
    if (u->head == u->tail) return 0;
    *f = u->q[u->head++ % 16];
    return 1;
}
/* A master on the fake bus u for the config cfg (file cia402.toml, the test's changes made):
 * both drives with the layout and the fresh bits of their cyclic TPDOs, as cia402_start sets them. */
static void fake_master(cia402_master *m, fake_bus *u, const bench_cia402_config *cfg) {
    memset(u, 0, sizeof *u);
    memset(m, 0, sizeof *m);
    u->base.send = fake_send;
    u->base.recv = fake_recv;
    m->bus = &u->base;
    m->cfg = *cfg;
    m->period = 1e-3;
    for (int i = 0; i < 2; ++i) {
        m->d[i].node = i + 1;
        bench_pdo_layout_of(&m->cfg, i, &m->d[i].layout);
        m->d[i].fresh_need = bench_pdo_cyclic_mask(&m->d[i].layout);
        m->d[i].last_heartbeat_ns = bench_now_ns();
    }
}

static void push_tpdo1(fake_bus *u, int node, int32_t position) {
    bench_can_frame f = {.id = 0x180u + (unsigned)node, .len = 8};
    for (int i = 0; i < 4; ++i) f.data[i] = (uint8_t)((uint32_t)position >> (8 * i));
    u->q[u->tail++ % 16] = f;
}

/* A cyclic TPDO is the cycle's whose window it arrives in; late ones are discarded, a second
 * one in a window makes the axis stale, and after a stale cycle the window is read to its end. */
static void test_cycle_tags(void) {
    bench_config c;
    char msg[512], why[256];
    CHECK(bench_config_load(BENCH_SOURCE_DIR "/cia402.toml", &c, msg, sizeof msg) == 0, "cia402.toml: %s", msg);
    static fake_bus u;
    static cia402_master m;
    fake_master(&m, &u, &c.cia402);
    CHECK(m.d[0].fresh_need == 1 && m.d[1].fresh_need == 1, "fresh bits %u %u", m.d[0].fresh_need,
          m.d[1].fresh_need);
    const int64_t win = 200000; /* 200 us */
    /* cycle 1: both in the window */
    CHECK(cia402_sync(&m, msg, sizeof msg) == 0, "sync: %s", msg);
    push_tpdo1(&u, 1, 100);
    push_tpdo1(&u, 2, 200);
    CHECK(cia402_collect(&m, bench_now_ns() + win, 0, msg, sizeof msg) == 0, "collect 1: %s", msg);
    CHECK(m.d[0].cycle == 1 && m.d[1].cycle == 1 && m.d[1].position == 200, "cycle 1 complete");
    /* cycle 2: node 2 misses its window; its frame comes after the window closed */
    cia402_sync(&m, msg, sizeof msg);
    push_tpdo1(&u, 1, 101);
    CHECK(cia402_collect(&m, bench_now_ns() + win, 0, msg, sizeof msg) == 0, "collect 2: %s", msg);
    cia402_stale_reason(&m, 1, why, sizeof why);
    CHECK(m.d[0].cycle == 2 && m.d[1].cycle == 1 &&
          strcmp(why, "node 2: cycle 2: TPDO1: nothing arrived in the window") == 0, "cycle 2: %s", why);
    push_tpdo1(&u, 2, 201); /* late: drained at the next SYNC, never cycle 3's */
    /* cycle 3: node 2 recovering, one frame in the window: trusted again */
    cia402_sync(&m, msg, sizeof msg);
    CHECK(m.d[1].late == 1 && m.d[1].recovering && m.d[1].position == 200, "late frame discarded (%d, %d)",
          m.d[1].late, (int)m.d[1].position);
    push_tpdo1(&u, 1, 102);
    push_tpdo1(&u, 2, 202);
    const int64_t t3 = bench_now_ns();
    CHECK(cia402_collect(&m, t3 + win, 0, msg, sizeof msg) == 0, "collect 3: %s", msg);
    CHECK(bench_now_ns() - t3 >= win, "recovering: the window was read to its end");
    CHECK(m.d[1].cycle == 3 && m.d[1].position == 202, "cycle 3 node 2 (%d)", (int)m.d[1].position);
    /* cycle 4: node 1 sends twice in one window (one answers an earlier SYNC): stale */
    cia402_sync(&m, msg, sizeof msg);
    push_tpdo1(&u, 1, 102);
    push_tpdo1(&u, 1, 103);
    push_tpdo1(&u, 2, 203);
    CHECK(cia402_collect(&m, bench_now_ns() + win, 0, msg, sizeof msg) == 0, "collect 4: %s", msg);
    cia402_stale_reason(&m, 0, why, sizeof why);
    CHECK(m.d[0].cycle == 3 && m.d[1].cycle == 4 &&
          strcmp(why, "node 1: cycle 4: TPDO1: 2 frames in one window (one answers an earlier SYNC)") == 0,
          "cycle 4: %s", why);
    /* tpdo_max_missed stale cycles in a row: fault 103 naming node, cycle and what arrived */
    m.cfg.tpdo_max_missed = 2;
    cia402_sync(&m, msg, sizeof msg);
    push_tpdo1(&u, 2, 204);
    CHECK(cia402_collect(&m, bench_now_ns() + win, 0, msg, sizeof msg) == 103 &&
          strstr(msg, "node 1: cycle 5: TPDO1: nothing arrived in the window: missing or late for 2"),
          "fault: %s", msg);
}

/* The passive encoder's TPDO3 on node 1 is a cyclic TPDO like TPDO1: node 1's cycle counts only
 * when both came exactly once in the window; 0x60E4 is decoded from it. */
static void test_cycle_tags_passive(void) {
    bench_config c;
    char msg[512], why[256];
    CHECK(bench_config_load(BENCH_SOURCE_DIR "/cia402.toml", &c, msg, sizeof msg) == 0, "cia402.toml: %s", msg);
    static fake_bus u;
    static cia402_master m;
    c.cia402.node_id[0] = 1;
    c.cia402.node_id[1] = 2;
    c.cia402.passive_node = 1;
    c.cia402.passive_sub = 1;
    fake_master(&m, &u, &c.cia402);
    CHECK(m.d[0].fresh_need == 5 && m.d[1].fresh_need == 1, "fresh bits %u %u", m.d[0].fresh_need, m.d[1].fresh_need);
    const int64_t win = 200000;
    bench_can_frame tpdo3 = {.id = 0x381, .len = 4, .data = {0x39, 0x30, 0, 0}}; /* 12345 */
    /* cycle 1: TPDO1 of both, TPDO3 of node 1 missing: node 1 stale, naming TPDO3 */
    cia402_sync(&m, msg, sizeof msg);
    push_tpdo1(&u, 1, 100);
    push_tpdo1(&u, 2, 200);
    CHECK(cia402_collect(&m, bench_now_ns() + win, 0, msg, sizeof msg) == 0, "collect 1: %s", msg);
    cia402_stale_reason(&m, 0, why, sizeof why);
    CHECK(m.d[0].cycle == 0 && m.d[1].cycle == 1 &&
          strcmp(why, "node 1: cycle 1: TPDO3: nothing arrived in the window") == 0, "cycle 1: %s", why);
    /* cycle 2: all three: complete, 0x60E4 decoded */
    cia402_sync(&m, msg, sizeof msg);
    push_tpdo1(&u, 1, 101);
    u.q[u.tail++ % 16] = tpdo3;
    push_tpdo1(&u, 2, 201);
    CHECK(cia402_collect(&m, bench_now_ns() + win, 0, msg, sizeof msg) == 0, "collect 2: %s", msg);
    CHECK(m.d[0].cycle == 2 && m.d[0].additional_position == 12345, "cycle 2: %u %d", (unsigned)m.d[0].cycle,
          (int)m.d[0].additional_position);
    /* cycle 3: TPDO3 twice in the window (one answers an earlier SYNC): stale */
    cia402_sync(&m, msg, sizeof msg);
    push_tpdo1(&u, 1, 102);
    u.q[u.tail++ % 16] = tpdo3;
    u.q[u.tail++ % 16] = tpdo3;
    push_tpdo1(&u, 2, 202);
    CHECK(cia402_collect(&m, bench_now_ns() + win, 0, msg, sizeof msg) == 0, "collect 3: %s", msg);
    cia402_stale_reason(&m, 0, why, sizeof why);
    CHECK(m.d[0].cycle == 2 && strstr(why, "TPDO3: 2 frames in one window"), "cycle 3: %s", why);
}

int main(void) {
    test_config();
    test_shipped_configs();
    test_rt();
    test_log();
    test_can();
    test_socketcan_transport();
    test_cia402();
    test_bus_budget();
    test_cycle_tags_passive();
    test_cycle_tags();
    printf("bench units: %d checks, %d failed\n", checks, failures);
    return failures ? 1 : 0;
}
