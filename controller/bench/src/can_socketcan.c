/* SocketCAN transport: a raw CAN socket (compiled everywhere, runs only where
 * AF_CAN exists; not on the test machine). */
#define _GNU_SOURCE
#include "bench_can.h"

#include <errno.h>
#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

static int sc_send(bench_can *b, const bench_can_frame *f) {
    struct can_frame cf;
    memset(&cf, 0, sizeof cf);
    cf.can_id = f->id & CAN_SFF_MASK;
    cf.len = f->len;
    memcpy(cf.data, f->data, f->len);
    if (write(b->fd, &cf, sizeof cf) != (ssize_t)sizeof cf) {
        snprintf(b->error, sizeof b->error, "socketcan write: %s", strerror(errno));
        return -1;
    }
    return 0;
}

static int sc_recv(bench_can *b, bench_can_frame *f, int64_t timeout_ns) {
    for (;;) {
        struct can_frame cf;
        ssize_t n = recv(b->fd, &cf, sizeof cf, MSG_DONTWAIT);
        if (n == (ssize_t)sizeof cf) {
            if (cf.can_id & (CAN_EFF_FLAG | CAN_RTR_FLAG | CAN_ERR_FLAG)) continue; /* not ours */
            f->id = cf.can_id & CAN_SFF_MASK;
            f->len = cf.len > 8 ? 8 : cf.len;
            memcpy(f->data, cf.data, 8);
            return 1;
        }
        if (n >= 0) continue;
        int w = bench_can_wait_readable(b, &timeout_ns, "socketcan");
        if (w <= 0) return w;
    }
}

static void sc_close(bench_can *b) {
    close(b->fd);
    free(b);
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
    if (bind(fd, (struct sockaddr *)&addr, sizeof addr) != 0) {
        snprintf(msg, msg_len, "socketcan %s: bind: %s", ifname, strerror(errno));
        close(fd);
        return NULL;
    }
    bench_can *b = calloc(1, sizeof *b);
    if (!b) {
        close(fd);
        snprintf(msg, msg_len, "socketcan %s: out of memory", ifname);
        return NULL;
    }
    b->fd = fd;
    b->send = sc_send;
    b->recv = sc_recv;
    b->close = sc_close;
    return b;
}
