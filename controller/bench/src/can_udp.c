/* Loopback CAN transport over UDP on 127.0.0.1 (see bench_can.h). */
#define _GNU_SOURCE
#include "bench_can.h"

#include <arpa/inet.h>
#include <errno.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

typedef struct {
    bench_can base;
    struct sockaddr_in peer;
} udp_bus;

void bench_can_encode(const bench_can_frame *f, uint8_t out[16]) {
    memset(out, 0, 16);
    for (int i = 0; i < 4; ++i) out[i] = (uint8_t)(f->id >> (8 * i));
    out[4] = f->len;
    memcpy(out + 8, f->data, f->len <= 8 ? f->len : 8);
}

int bench_can_decode(const uint8_t *in, size_t n, bench_can_frame *f) {
    if (n != 16 || in[4] > 8) return -1;
    f->id = (uint32_t)in[0] | (uint32_t)in[1] << 8 | (uint32_t)in[2] << 16 | (uint32_t)in[3] << 24;
    f->len = in[4];
    memcpy(f->data, in + 8, 8);
    return 0;
}

int bench_can_wait_readable(bench_can *b, int64_t *timeout_ns, const char *who) {
    if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) {
        snprintf(b->error, sizeof b->error, "%s receive: %s", who, strerror(errno));
        return -1;
    }
    if (*timeout_ns <= 0) return 0;
    struct pollfd p = {.fd = b->fd, .events = POLLIN};
    struct timespec ts = {.tv_sec = *timeout_ns / 1000000000LL, .tv_nsec = *timeout_ns % 1000000000LL};
    int r = ppoll(&p, 1, &ts, NULL);
    if (r == 0) return 0;
    if (r < 0 && errno != EINTR) {
        snprintf(b->error, sizeof b->error, "%s poll: %s", who, strerror(errno));
        return -1;
    }
    *timeout_ns = 0;
    return 1;
}

/* sendto on a non-blocking socket: never blocks the cycle (a full buffer is an error, EAGAIN) */
static int udp_send_raw(bench_can *b, const bench_can_frame *f) {
    udp_bus *u = (udp_bus *)b;
    uint8_t buf[16];
    bench_can_encode(f, buf);
    return sendto(b->fd, buf, sizeof buf, MSG_DONTWAIT, (struct sockaddr *)&u->peer, sizeof u->peer) == 16 ? 0 : -1;
}

static int udp_send(bench_can *b, const bench_can_frame *f) {
    if (udp_send_raw(b, f) != 0) {
        snprintf(b->error, sizeof b->error, "udp send: %s", strerror(errno));
        return -1;
    }
    return 0;
}

static int udp_recv(bench_can *b, bench_can_frame *f, int64_t timeout_ns) {
    for (;;) {
        uint8_t buf[32];
        ssize_t n = recv(b->fd, buf, sizeof buf, MSG_DONTWAIT);
        if (n >= 0) {
            if (bench_can_decode(buf, (size_t)n, f) != 0) continue; /* not a frame: ignore it */
            const int kind = bench_can_classify(b, f->id, f->data); /* as on SocketCAN */
            if (kind != 0) return kind;
            continue;
        }
        if (errno == ECONNREFUSED) continue; /* peer not up yet (ICMP from an earlier send) */
        int w = bench_can_wait_readable(b, &timeout_ns, "udp");
        if (w <= 0) return w;
    }
}

static void udp_close(bench_can *b) {
    close(b->fd);
    free(b);
}

bench_can *bench_can_udp_open(int port, int peer_port, char *msg, size_t msg_len) {
    udp_bus *u = calloc(1, sizeof *u);
    if (!u) {
        snprintf(msg, msg_len, "udp transport: out of memory");
        return NULL;
    }
    int fd = socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    struct sockaddr_in me = {.sin_family = AF_INET, .sin_port = htons((uint16_t)port)};
    me.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (fd < 0 || bind(fd, (struct sockaddr *)&me, sizeof me) != 0) {
        snprintf(msg, msg_len, "udp transport: bind 127.0.0.1:%d: %s", port, strerror(errno));
        if (fd >= 0) close(fd);
        free(u);
        return NULL;
    }
    u->peer.sin_family = AF_INET;
    u->peer.sin_port = htons((uint16_t)peer_port);
    u->peer.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    u->base.fd = fd;
    u->base.send = udp_send;
    u->base.send_raw = udp_send_raw;
    u->base.recv = udp_recv;
    u->base.close = udp_close;
    return &u->base;
}
