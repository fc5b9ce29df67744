"""A python-can bus carrying classic CAN frames in UDP datagrams on 127.0.0.1.

Wire format (the bench's src/can_udp.c): 16 bytes per frame, the CAN id as a
little-endian uint32, the data length (0..8), three zero bytes, eight data bytes.

With a bit rate, the bus takes time as a real one does: every frame occupies it for its
worst-case length with bit stuffing (the bench's bench_can_frame_bits), a frame the
master sent from its arrival on, and the drives' frames queue behind each other and
behind the master's, so a layout over budget misses its window.

With bus_clock, the bus keeps its own clock instead of the wall clock: SYNC number k is
put at t0 + k x period (the master's SYNC timer; t0 = when the first SYNC finds the bus
free after the start-up's SDO traffic), every frame begins when the bus is free and
lasts its bit time, and nothing sleeps. The drives' Python compute time then costs no bus
time (a real drive answers a SYNC in microseconds), so a master running in lockstep (free
timing) gets a 1 kHz bus judged exactly. Each cycle's TPDO window is judged in bus time: a
TPDO whose last bit is later than window_s after its cycle's start is not delivered (the
real-time master has closed its window by then and drains such a frame as stale), and is
recorded in late_frames.

The bus model also stands for the master's CAN controller: it reports the controller's
error-passive and bus-off states to the master as SocketCAN error frames (linux/can/error.h)
in the same wire format, and after bus-off carries no frame from or to the master.
"""
from __future__ import annotations

import select
import socket
import struct
import threading
import time
from typing import Any, Callable

import can

FRAME = struct.Struct("<IB3x8s")
LOOPBACK = "127.0.0.1"
# linux/can/error.h: the error frame's id flags and the controller-state byte data[1]
CAN_ERR_FLAG, CAN_ERR_CRTL, CAN_ERR_BUSOFF = 0x20000000, 0x00000004, 0x00000040
CAN_ERR_CRTL_TX_PASSIVE = 0x20


def encode(arbitration_id: int, data: bytes) -> bytes:
    """One frame in the wire format."""
    if len(data) > 8:
        raise ValueError(f"CAN frame 0x{arbitration_id:X}: {len(data)} data bytes, at most 8")
    return FRAME.pack(arbitration_id, len(data), bytes(data).ljust(8, b"\0"))


def decode(datagram: bytes) -> tuple[int, bytes]:
    """(id, data) of a datagram; ValueError if it is not a frame."""
    if len(datagram) != FRAME.size:
        raise ValueError(f"datagram of {len(datagram)} bytes, a frame has {FRAME.size}")
    can_id, n, data = FRAME.unpack(datagram)
    if n > 8:
        raise ValueError(f"frame length {n} > 8")
    return can_id, data[:n]


def frame_bits(n: int) -> int:
    """Worst-case bits of a standard CAN frame with n data bytes (stuffing, intermission)."""
    return 47 + 8 * n + (34 + 8 * n - 1) // 4


class UdpCanBus(can.BusABC):
    """Point-to-point 'bus': receive on 127.0.0.1:port, send to 127.0.0.1:peer_port."""

    def __init__(self, port: int, peer_port: int, bit_rate: float = 0.0, **kwargs: Any) -> None:
        self._sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self._sock.bind((LOOPBACK, port))
        self._peer = (LOOPBACK, peer_port)
        self.channel_info = f"udp {LOOPBACK}:{port} -> {peer_port}"
        self.sent = 0
        self.bit_rate = bit_rate
        self._free_at = 0.0  # time.monotonic() when the bus is idle again
        self._bus_lock = threading.RLock()
        self.on_receive: Callable[[int], None] | None = None
        self.bus_clock = False
        self.period = 1e-3            # bus clock: the SYNC period (s)
        self.window_s = 0.0           # bus clock: the TPDO window judged (s after the cycle's start), 0 = none
        self.syncs = 0                # bus clock: SYNCs seen (cycle k starts at t0 + (k - 1) x period)
        self._t0 = 0.0
        self._cycle_start = 0.0
        self.first_judged = 0         # bus clock: the first cycle whose window was judged
        self._last_tpdo = -1.0        # this cycle's last TPDO end (bus s after the start), -1 = none
        self.windows_us: list[float] = []   # per judged cycle: cycle start to its last TPDO (us)
        self.late_frames: list[dict[str, float]] = []
        self.master_off_bus = False   # bus-off: nothing from or to the master any more
        super().__init__(channel=port, **kwargs)

    def report_error_passive(self, tx_errors: int = 136) -> None:
        """The master's controller went error-passive on transmit (its counter past 127)."""
        data = bytes([0, CAN_ERR_CRTL_TX_PASSIVE, 0, 0, 0, 0, tx_errors, 0])
        self._sock.sendto(encode(CAN_ERR_FLAG | CAN_ERR_CRTL, data), self._peer)

    def report_bus_off(self) -> None:
        """The master's controller went bus-off: it is told, then takes no part in the bus."""
        self._sock.sendto(encode(CAN_ERR_FLAG | CAN_ERR_BUSOFF, bytes(8)), self._peer)
        self.master_off_bus = True

    def _occupy(self, n: int, start: float) -> float:
        """Reserve the bus for one frame from start (or when it is free); its end time."""
        with self._bus_lock:
            begin = max(start, self._free_at)
            self._free_at = begin + frame_bits(n) / self.bit_rate
            return self._free_at

    def _close_cycle(self) -> None:
        """Bus clock: record the window of the cycle that ends (if it was judged)."""
        if self.window_s > 0 and self._last_tpdo >= 0:
            self.windows_us.append(self._last_tpdo * 1e6)
        self._last_tpdo = -1.0

    def _on_master_frame(self, can_id: int, n: int) -> None:
        """Bus clock: the master's frame on the bus (a SYNC opens the next cycle)."""
        with self._bus_lock:
            self._master_frame_locked(can_id, n)

    def _master_frame_locked(self, can_id: int, n: int) -> None:
        if can_id == 0x080:
            self._close_cycle()
            self.syncs += 1
            if self.syncs == 1:
                self._t0 = self._free_at
            self._cycle_start = self._t0 + (self.syncs - 1) * self.period
            self._occupy(n, self._cycle_start)
        else:
            self._occupy(n, self._free_at)

    def _send_on_bus_clock(self, msg: can.Message) -> bool:
        """Bus clock: occupy the bus; False if the frame is a TPDO that misses its window."""
        with self._bus_lock:
            return self._send_locked(msg)

    def _send_locked(self, msg: can.Message) -> bool:
        end = self._occupy(len(msg.data), self._free_at) - self._cycle_start
        if not 0x180 <= msg.arbitration_id <= 0x4FF:  # not a TPDO (SDO answers, heartbeats)
            return True
        if self.window_s > 0 and not self.first_judged:
            self.first_judged = self.syncs
        if self.window_s > 0 and end > self.window_s:
            self.late_frames.append({"cycle": self.syncs, "cob_id": msg.arbitration_id,
                                     "end_us": end * 1e6, "window_us": self.window_s * 1e6})
            return False
        self._last_tpdo = max(self._last_tpdo, end)
        return True

    def send(self, msg: can.Message, timeout: float | None = None) -> None:
        if self.master_off_bus:  # a bus-off controller receives nothing
            self.sent += 1
            return
        if self.bit_rate > 0 and self.bus_clock:
            if not self._send_on_bus_clock(msg):
                return
        elif self.bit_rate > 0:  # the frame is on the wire until its last bit: then it arrives
            end = self._occupy(len(msg.data), time.monotonic())
            while (left := end - time.monotonic()) > 0:
                if left > 3e-4:
                    time.sleep(left - 2e-4)
        try:
            self._sock.sendto(encode(msg.arbitration_id, bytes(msg.data)), self._peer)
        except ConnectionRefusedError:
            pass  # the master is not listening (yet / any more): a lost frame, as on a bus
        self.sent += 1

    def _recv_internal(self, timeout: float | None) -> tuple[can.Message | None, bool]:
        try:
            ready, _, _ = select.select([self._sock], [], [], timeout)
        except (OSError, ValueError):  # closed during shutdown
            return None, False
        if not ready:
            return None, False
        try:
            datagram = self._sock.recv(64)
        except (ConnectionRefusedError, OSError):
            return None, False
        try:
            can_id, data = decode(datagram)
        except ValueError:
            return None, False
        if self.master_off_bus:  # a bus-off controller sends nothing onto the bus
            return None, False
        if self.bit_rate > 0 and self.bus_clock:
            self._on_master_frame(can_id, len(data))
        elif self.bit_rate > 0:
            self._occupy(len(data), time.monotonic())
        if self.on_receive is not None:
            self.on_receive(can_id)
        return can.Message(arbitration_id=can_id, data=data, is_extended_id=False,
                           dlc=len(data)), False

    def shutdown(self) -> None:
        self._close_cycle()
        super().shutdown()
        self._sock.close()
