/* What a received frame is, the same for either transport: a standard frame for the master,
 * one to pass over, or the CAN controller's error frame (SocketCAN's format, linux/can/error.h): a raw CAN socket delivers them with CAN_RAW_ERR_FILTER set, the
 * loopback bus model sends them in the UDP wire format to report the master's controller state. */
#include "bench_can.h"

#include <linux/can.h>
#include <linux/can/error.h>
#include <stdio.h>

int bench_can_classify(bench_can *b, uint32_t can_id, const uint8_t data[8]) {
    if (!(can_id & CAN_ERR_FLAG)) return (can_id & (CAN_EFF_FLAG | CAN_RTR_FLAG)) ? 0 : 1; /* 0: not ours */
    if (can_id & CAN_ERR_BUSOFF) {
        snprintf(b->error, sizeof b->error, "controller bus-off (error frame 0x%08X): the master "
                 "cannot send; only the drives' watchdogs stop them", (unsigned)can_id);
        return -1;
    }
    if ((can_id & CAN_ERR_CRTL) && (data[1] & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE))) {
        /* data[6], data[7]: the transmit and receive error counters, where the driver gives them */
        snprintf(b->error, sizeof b->error, "controller error-passive (%s, data[1] 0x%02X, tx/rx error "
                 "counters %u/%u)", (data[1] & CAN_ERR_CRTL_TX_PASSIVE) ? "transmit" : "receive", data[1],
                 data[6], data[7]);
        return -1;
    }
    if (can_id & CAN_ERR_TX_TIMEOUT) {
        snprintf(b->error, sizeof b->error, "transmit timeout (no node acknowledges)");
        return -1;
    }
    return 0; /* warnings, a lost arbitration, a controller restart: the bus still carries frames */
}
