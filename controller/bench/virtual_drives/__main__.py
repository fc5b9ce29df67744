"""python -m controller.bench.virtual_drives: two CiA 402 drives on the UDP loopback bus.

Prints 'ready' once listening; runs until SIGTERM/SIGINT or --max-time seconds.
"""
from __future__ import annotations

import argparse
import math
import os
import select
import signal
import sys
import threading
import time
from dataclasses import replace
from pathlib import Path

from .drives import AuxEncoder, Injection, VirtualDrives
from .profiles import PROFILES


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m controller.bench.virtual_drives")
    ap.add_argument("--port", type=int, required=True, help="our UDP port on 127.0.0.1")
    ap.add_argument("--peer-port", type=int, required=True, help="the master's UDP port")
    ap.add_argument("--fmu", type=Path, required=True, help="plant FMU (FMI 2.0 CS)")
    ap.add_argument("--q0", type=float, nargs=2, required=True, help="initial joint angles (rad)")
    ap.add_argument("--assembly-mode", type=int, choices=(-1, 1), required=True)
    ap.add_argument("--node-ids", type=int, nargs=2, default=(1, 2))
    ap.add_argument("--profile", choices=sorted(PROFILES), default="generic",
                    help="vendor-unit profile: identity, units (profiles.py)")
    ap.add_argument("--rated-torque-mNm", type=int, default=1500, help="generic profile: 0x6076")
    ap.add_argument("--counts", type=int, default=131072,
                    help="generic profile: encoder counts per motor revolution")
    ap.add_argument("--polarity", type=int, nargs=2, default=(1, 1), choices=(-1, 1),
                    help="+1/-1: the drive counts the other way round than the joint")
    ap.add_argument("--bit-rate", type=float, default=0.0,
                    help="bus model: frames take their bit time at this rate (0 = instant)")
    ap.add_argument("--bus-clock", action="store_true",
                    help="bus model on its own clock (udp_bus.py): TPDO windows judged in bus time")
    ap.add_argument("--tpdo-window", type=float, default=0.5,
                    help="bus clock: the TPDO window as a share of the period")
    ap.add_argument("--locked-pdo", type=lambda s: int(s, 0), default=0,
                    help="a PDO communication index (e.g. 0x1802) whose default cannot be disabled")
    ap.add_argument("--gear", type=float, default=1.0, help="motor revolutions per joint revolution")
    ap.add_argument("--offsets", type=float, nargs=2, default=(0.0, 0.0),
                    help="joint angle (rad) at encoder count 0")
    ap.add_argument("--passive-node", type=int, default=0,
                    help="this drive reads the plant's phi[1] on its auxiliary encoder input (0x60E4:1)")
    ap.add_argument("--passive-counts", type=int, default=131072,
                    help="the passive encoder's counts per revolution of distal link 1")
    ap.add_argument("--passive-polarity", type=int, default=1, choices=(-1, 1))
    ap.add_argument("--passive-offset", type=float, default=0.0, help="phi1 (rad) at count 0")
    ap.add_argument("--passive-elbow", action="store_true",
                    help="the encoder sits on the elbow joint B1: it reads phi1 - q1")
    ap.add_argument("--period", type=float, default=1e-3, help="cycle if 0x1006 is not written (s)")
    ap.add_argument("--fault", action="append", default=[],
                    help="inject KIND@TIME[:NODE][xCYCLES] (fault, emcy, tpdo-loss, tpdo-late, tpdo-lag, "
                         "heartbeat-loss, nan, mode-change; error-passive, bus-off: the master's CAN controller)")
    ap.add_argument("--late-delay", type=float, default=0.3, help="tpdo-late: delay (s)")
    ap.add_argument("--events", type=Path, help="write JSON lines of drive events here")
    ap.add_argument("--max-time", type=float, default=60.0, help="exit after this long (s)")
    a = ap.parse_args(argv)
    nodes = (a.node_ids[0], a.node_ids[1])
    if a.passive_node and a.passive_node not in nodes:
        ap.error(f"--passive-node {a.passive_node}: not one of {nodes}")
    try:
        injections = [Injection.parse(f, nodes) for f in a.fault]
    except ValueError as e:
        ap.error(str(e))
    stop = threading.Event()
    signal.signal(signal.SIGTERM, lambda *_: stop.set())
    signal.signal(signal.SIGINT, lambda *_: stop.set())
    events = open(a.events, "w") if a.events else None
    profile = PROFILES[a.profile]
    if a.profile == "generic":
        profile = replace(profile, counts=a.counts, velocity_per_rad_s=a.counts / (2 * math.pi),
                          rated_Nm=a.rated_torque_mNm * 1e-3, rated_raw=a.rated_torque_mNm)
    vd = VirtualDrives(a.port, a.peer_port, a.fmu, (a.q0[0], a.q0[1]), a.assembly_mode, nodes,
                       profile, a.gear, (a.offsets[0], a.offsets[1]),
                       (a.polarity[0], a.polarity[1]), a.period, injections, events, a.late_delay,
                       a.bit_rate, a.locked_pdo, a.bus_clock, a.tpdo_window, a.passive_node,
                       AuxEncoder(a.passive_counts, a.passive_polarity, a.passive_offset,
                                  a.passive_elbow))
    print("ready", flush=True)
    # The kernel may hand SIGTERM to any thread (the bus's, numpy's); the handler then waits for
    # the main thread to wake up, which a plain stop.wait() does not, until --max-time. The
    # wakeup fd is written from whichever thread got it, and the main thread waits on it.
    wake_r, wake_w = os.pipe()
    os.set_blocking(wake_w, False)
    signal.set_wakeup_fd(wake_w)
    try:
        deadline = time.monotonic() + a.max_time
        while not stop.is_set() and (left := deadline - time.monotonic()) > 0:
            if select.select([wake_r], [], [], left)[0]:
                os.read(wake_r, 64)  # the handler (stop.set) runs in this thread right after
    finally:
        vd.close()
        if events:
            events.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
