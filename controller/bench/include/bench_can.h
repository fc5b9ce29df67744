/* CAN frame transport: a small interface with two implementations,
 * SocketCAN (raw CAN socket, for real buses) and a loopback transport that
 * carries each frame in one UDP datagram on 127.0.0.1 (for tests: no vcan here).
 * UDP wire format, 16 bytes: CAN id (uint32 little-endian, 11-bit ids), length
 * (uint8, 0..8), 3 zero bytes, 8 data bytes. An id with SocketCAN's CAN_ERR_FLAG is an error
 * frame as linux/can/error.h lays it out: the bus model reports the master's controller state
 * (error-passive, bus-off) with it, as the kernel does on a raw CAN socket. */
#ifndef BENCH_CAN_H
#define BENCH_CAN_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/** One classic CAN frame. */
typedef struct {
    uint32_t id;
    uint8_t len;
    uint8_t data[8];
} bench_can_frame;

typedef struct bench_can bench_can;

/** A transport: send, receive with a timeout, close. */
struct bench_can {
    int (*send)(bench_can *bus, const bench_can_frame *f);                 /* 0, or -1 */
    int (*send_raw)(bench_can *bus, const bench_can_frame *f);  /* async-signal-safe: no error text */
    int (*recv)(bench_can *bus, bench_can_frame *f, int64_t timeout_ns);  /* 1 frame, 0 timeout, -1 error */
    void (*close)(bench_can *bus);                                         /* frees bus */
    int fd;
    char error[128];   /* last error text */
};

/** Loopback transport: bind 127.0.0.1:port, send to 127.0.0.1:peer_port. NULL + msg on error. */
bench_can *bench_can_udp_open(int port, int peer_port, char *msg, size_t msg_len);

/** SocketCAN raw socket on interface ifname (e.g. "can0"). NULL + msg on error. */
bench_can *bench_can_socketcan_open(const char *ifname, char *msg, size_t msg_len);

/** Transport over an open raw CAN socket fd (bench_can_socketcan_open's second half; tests
 *  give it one end of a datagram socketpair carrying struct can_frame). Takes fd. */
bench_can *bench_can_socketcan_adopt(int fd, char *msg, size_t msg_len);

/** A received frame's id (SocketCAN's flags) and data: 1 for a standard data frame (the
 *  master's), 0 to pass over (extended or remote frames; error frames of what the bus survives:
 *  warnings, lost arbitration, restart), -1 for an error frame the master must stop on
 *  (bus-off, error-passive, a transmit timeout; the state named in bus->error; data as
 *  linux/can/error.h). */
int bench_can_classify(bench_can *bus, uint32_t can_id, const uint8_t data[8]);

/** Encode a frame to the 16-byte UDP wire format. */
void bench_can_encode(const bench_can_frame *f, uint8_t out[16]);

/** Decode the UDP wire format; 0, or -1 when n != 16 or the length is above 8. */
int bench_can_decode(const uint8_t *in, size_t n, bench_can_frame *f);

/** For a transport's recv after a non-blocking read failed with errno: -1 for a real error
 *  (text "<who> receive/poll: ..." in bus->error), 0 when *timeout_ns is used up, 1 to read
 *  again. Waits at most once (sets *timeout_ns = 0): the caller loops to its own deadline. */
int bench_can_wait_readable(bench_can *bus, int64_t *timeout_ns, const char *who);

#ifdef __cplusplus
}
#endif
#endif
