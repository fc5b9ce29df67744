"""A python-can bus carrying classic CAN frames in UDP datagrams on 127.0.0.1.

Wire format (the bench's src/can_udp.c): 16 bytes per frame, the CAN id as a
little-endian uint32, the data length (0..8), three zero bytes, eight data bytes.
"""
from __future__ import annotations

import select
import socket
import struct
from typing import Any

import can

FRAME = struct.Struct("<IB3x8s")
LOOPBACK = "127.0.0.1"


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


class UdpCanBus(can.BusABC):
    """Point-to-point 'bus': receive on 127.0.0.1:port, send to 127.0.0.1:peer_port."""

    def __init__(self, port: int, peer_port: int, **kwargs: Any) -> None:
        self._sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self._sock.bind((LOOPBACK, port))
        self._peer = (LOOPBACK, peer_port)
        self.channel_info = f"udp {LOOPBACK}:{port} -> {peer_port}"
        self.sent = 0
        super().__init__(channel=port, **kwargs)

    def send(self, msg: can.Message, timeout: float | None = None) -> None:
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
        return can.Message(arbitration_id=can_id, data=data, is_extended_id=False,
                           dlc=len(data)), False

    def shutdown(self) -> None:
        super().shutdown()
        self._sock.close()
