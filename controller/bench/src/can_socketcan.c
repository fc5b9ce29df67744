/* SocketCAN transport: a raw CAN socket (compiled everywhere, runs only where
 * AF_CAN exists; not on the test machine). Error frames are enabled: bus-off and
 * error-passive are errors naming the state; sends never block (bounded wait of
 * SEND_WAIT_NS for room in the queue, then an error). */
#define _GNU_SOURCE
#include "bench_can.h"

#include <errno.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <poll.h>
#include <time.h>
#include <net/if.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#define SEND_WAIT_NS 200000 /* at most 0.2 ms for room in the transmit queue */

static int sc_send_raw(bench_can *b, const bench_can_frame *f) {
    struct can_frame cf;
    memset(&cf, 0, sizeof cf);
    cf.can_id = f->id & CAN_SFF_MASK;
    cf.len = f->len <= 8 ? f->len : 8;
    memcpy(cf.data, f->data, cf.len);
    return send(b->fd, &cf, sizeof cf, MSG_DONTWAIT) == (ssize_t)sizeof cf ? 0 : -1;
}

static int sc_send(bench_can *b, const bench_can_frame *f) {
    if (sc_send_raw(b, f) == 0) return 0;
    if (errno == EAGAIN || errno == ENOBUFS) { /* queue full: wait once, bounded */
        struct pollfd p = {.fd = b->fd, .events = POLLOUT};
        struct timespec ts = {.tv_sec = 0, .tv_nsec = SEND_WAIT_NS};
        if (ppoll(&p, 1, &ts, NULL) == 1 && sc_send_raw(b, f) == 0) return 0;
        snprintf(b->error, sizeof b->error, "socketcan send 0x%03X: transmit queue full for %d us (bus "
                 "saturated or no ACK)", (unsigned)f->id, SEND_WAIT_NS / 1000);
        return -1;
    }
    snprintf(b->error, sizeof b->error, "socketcan send 0x%03X: %s", (unsigned)f->id, strerror(errno));
    return -1;
}

static int sc_recv(bench_can *b, bench_can_frame *f, int64_t timeout_ns) {
    for (;;) {
        struct can_frame cf;
        ssize_t n = recv(b->fd, &cf, sizeof cf, MSG_DONTWAIT);
        if (n == (ssize_t)sizeof cf) {
            const int kind = bench_can_classify(b, cf.can_id, cf.data);
            if (kind < 0) return -1;
            if (kind == 0) continue;
            f->id = cf.can_id & CAN_SFF_MASK;
            f->len = cf.len > 8 ? 8 : cf.len;
            memcpy(f->data, cf.data, 8);
            return 1;
        }
        if (n >= 0) continue; /* not a classic frame (a CAN FD frame, a short read): not ours */
        int w = bench_can_wait_readable(b, &timeout_ns, "socketcan");
        if (w <= 0) return w;
    }
}

static void sc_close(bench_can *b) {
    close(b->fd);
    free(b);
}

bench_can *bench_can_socketcan_adopt(int fd, char *msg, size_t msg_len) {
    bench_can *b = calloc(1, sizeof *b);
    if (!b) {
        snprintf(msg, msg_len, "socketcan: out of memory");
        return NULL;
    }
    b->fd = fd;
    b->send = sc_send;
    b->send_raw = sc_send_raw;
    b->recv = sc_recv;
    b->close = sc_close;
    return b;
}

bench_can *bench_can_socketcan_open(const char *ifname, char *msg, size_t msg_len) {
    int fd = socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW);
    if (fd < 0) {
        snprintf(msg, msg_len, "socketcan %s: socket(PF_CAN): %s", ifname, strerror(errno));
        return NULL;
    }
    struct ifreq ifr;
    memset(&ifr, 0, sizeof ifr);
    snprintf(ifr.ifr_name, sizeof ifr.ifr_name, "%s", ifname);
    struct sockaddr_can addr = {.can_family = AF_CAN};
    if (ioctl(fd, SIOCGIFINDEX, &ifr) != 0) {
        snprintf(msg, msg_len, "socketcan %s: no such interface: %s", ifname, strerror(errno));
        close(fd);
        return NULL;
    }
    addr.can_ifindex = ifr.ifr_ifindex;
    can_err_mask_t err_mask = CAN_ERR_TX_TIMEOUT | CAN_ERR_CRTL | CAN_ERR_BUSOFF | CAN_ERR_RESTARTED;
    if (setsockopt(fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof err_mask) != 0) {
        snprintf(msg, msg_len, "socketcan %s: CAN_RAW_ERR_FILTER: %s", ifname, strerror(errno));
        close(fd);
        return NULL;
    }
    if (bind(fd, (struct sockaddr *)&addr, sizeof addr) != 0) {
        snprintf(msg, msg_len, "socketcan %s: bind: %s", ifname, strerror(errno));
        close(fd);
        return NULL;
    }
    bench_can *b = bench_can_socketcan_adopt(fd, msg, msg_len);
    if (!b) close(fd);
    return b;
}
