"""Two virtual CiA 402 drives in cyclic synchronous torque mode moving the plant FMU.

On each SYNC (one plant for both drives): run each drive's 402 state machine
on the controlword received, send the TPDOs (statusword, position, velocity,
torque actual) of the plant at this SYNC's time, latch the target torques
received and advance the plant one communication cycle with them (a synchronous RPDO acts on the SYNC after it arrived, so the torque the
master computes from the TPDOs of cycle k acts from SYNC k+1 on: one period of
bus delay). Faults can be injected at a plant time to test the master.
"""
from __future__ import annotations

import json
import math
import shutil
import struct
import threading
from dataclasses import dataclass
from pathlib import Path
from typing import IO, Any

import canopen
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

from .od import drive_dictionary
from .udp_bus import UdpCanBus

# CiA 402 power states and their statuswords (bit 9 "remote" set, as drives do)
NOT_READY, SWITCH_ON_DISABLED, READY, SWITCHED_ON, ENABLED, QUICK_STOP, FAULT = range(7)
STATE_NAMES = ("Not Ready to Switch On", "Switch On Disabled", "Ready to Switch On", "Switched On",
               "Operation Enabled", "Quick Stop Active", "Fault")
STATUSWORD = {NOT_READY: 0x0000, SWITCH_ON_DISABLED: 0x0240, READY: 0x0221, SWITCHED_ON: 0x0223,
              ENABLED: 0x0237, QUICK_STOP: 0x0217, FAULT: 0x0208}
INVALID = -(2**31)  # reported for a non-finite sensor value (the master treats it as invalid)
FAULT_KINDS = ("fault", "emcy", "tpdo-loss", "tpdo-late", "heartbeat-loss", "nan")


@dataclass
class Injection:
    kind: str       # one of FAULT_KINDS
    t: float        # plant time (s) from which it acts
    node: int       # the drive it hits
    cycles: int = 0  # tpdo-late: how many cycles

    @classmethod
    def parse(cls, text: str, nodes: tuple[int, int]) -> "Injection":
        """'KIND@T[:NODE][xCYCLES]', e.g. 'fault@0.25:2', 'tpdo-late@0.2x5'."""
        kind, sep, rest = text.partition("@")
        if kind not in FAULT_KINDS or not sep:
            raise ValueError(f"--fault {text!r}: must be KIND@TIME[:NODE] with KIND in {FAULT_KINDS}")
        rest, _, cyc = rest.partition("x")
        t_text, _, node_text = rest.partition(":")
        node = int(node_text) if node_text else nodes[0]
        if node not in nodes:
            raise ValueError(f"--fault {text!r}: node {node} is not one of {nodes}")
        return cls(kind, float(t_text), node, int(cyc) if cyc else 0)


def next_state(state: int, cw: int, prev_cw: int) -> int:
    """The CiA 402 state machine: the state after controlword cw (prev_cw for the reset edge)."""
    if state == FAULT:  # only a rising edge of bit 7 leaves Fault
        return SWITCH_ON_DISABLED if (cw & 0x80) and not (prev_cw & 0x80) else FAULT
    if state in (NOT_READY, QUICK_STOP):
        return SWITCH_ON_DISABLED
    if cw & 0x82 == 0x00:                   # disable voltage
        return SWITCH_ON_DISABLED
    if cw & 0x86 == 0x02:                   # quick stop
        return QUICK_STOP if state == ENABLED else SWITCH_ON_DISABLED
    if cw & 0x87 == 0x06:                   # shutdown
        return READY
    if state == SWITCH_ON_DISABLED:         # nothing else leaves it
        return state
    if cw & 0x8F == 0x07:                   # switch on / disable operation
        return SWITCHED_ON
    if cw & 0x8F == 0x0F:                   # enable operation (one step at a time)
        return ENABLED if state in (SWITCHED_ON, ENABLED) else SWITCHED_ON
    return state


class Plant:
    """The plant FMU (FMI 2.0 CS) through fmpy."""

    def __init__(self, path: Path, q0: tuple[float, float], assembly_mode: int) -> None:
        md = read_model_description(str(path))
        self.dir = extract(str(path))
        self.vars = {v.name: v for v in md.modelVariables}
        self.fmu = FMU2Slave(guid=md.guid, unzipDirectory=self.dir,
                             modelIdentifier=md.coSimulation.modelIdentifier, instanceName="plant")
        self.fmu.instantiate()
        start: dict[str, float] = {"q0[1]": q0[0], "q0[2]": q0[1], "qd0[1]": 0.0, "qd0[2]": 0.0,
                                   "assemblyMode0": assembly_mode}
        if "encoder.countsPerRev" in self.vars:
            start["encoder.countsPerRev"] = 0  # the drives' encoders quantize, not the plant
        for name, value in start.items():
            v = self.vars[name]
            if v.type == "Real":
                self.fmu.setReal([v.valueReference], [float(value)])
            else:
                self.fmu.setInteger([v.valueReference], [int(value)])
        self.fmu.setupExperiment(startTime=0.0)
        self.fmu.enterInitializationMode()
        self.fmu.exitInitializationMode()
        self.t = 0.0
        self.out = [self.vars[n].valueReference for n in ("q[1]", "q[2]", "qd[1]", "qd[2]")]
        self.tau = [self.vars[n].valueReference for n in ("tau[1]", "tau[2]")]

    def state(self) -> list[float]:
        """q1, q2, qd1, qd2."""
        return list(self.fmu.getReal(self.out))

    def step(self, tau: tuple[float, float], h: float) -> None:
        self.fmu.setReal(self.tau, list(tau))
        self.fmu.doStep(currentCommunicationPoint=self.t, communicationStepSize=h)
        self.t += h

    def close(self) -> None:
        try:
            self.fmu.terminate()
            self.fmu.freeInstance()
        finally:
            shutil.rmtree(self.dir, ignore_errors=True)


class Drive:
    """One CiA 402 drive: a canopen LocalNode plus its power stage and encoder."""

    def __init__(self, network: canopen.Network, node_id: int, rated_mNm: int, counts: int,
                 gear: float, offset: float, events: "EventLog") -> None:
        self.id = node_id
        self.node = canopen.LocalNode(node_id, drive_dictionary(node_id, rated_mNm))
        network.add_node(self.node)
        self.rated = rated_mNm
        self.counts_per_rad = counts * gear / (2 * math.pi)
        self.gear = gear
        self.offset = offset
        self.events = events
        self.state = NOT_READY
        self.mode = 0
        self.prev_cw = 0
        self.tau = 0.0
        self.node.add_write_callback(self._on_write)
        self.node.add_read_callback(self._on_read)

    def _on_write(self, index: int, subindex: int, od: Any, data: bytes) -> None:
        if index == 0x6060:
            self.mode = struct.unpack("<b", data)[0]
            self.events.write("sdo", node=self.id, object="0x6060", value=self.mode)

    def _on_read(self, index: int, subindex: int, od: Any) -> int | None:
        if index == 0x6061:
            return self.mode
        if index == 0x6041:
            return STATUSWORD[self.state]
        return None

    def sdo_value(self, index: int, fmt: str) -> int:
        return struct.unpack(fmt, self.node.get_data(index, 0))[0]

    def set_state(self, new: int, t: float, why: str) -> None:
        if new != self.state:
            self.events.write("state", t=t, node=self.id, old=STATE_NAMES[self.state],
                              new=STATE_NAMES[new], why=why)
            self.state = new

    def on_sync(self, t: float) -> None:
        """Apply the controlword that arrived since the last SYNC (synchronous RPDO)."""
        rpdo = self.node.rpdo[1]
        if not rpdo.is_received:
            return
        cw = int(rpdo["Controlword"].raw)
        new = next_state(self.state, cw, self.prev_cw)
        if new == ENABLED and self.mode != 10:
            new = self.state  # only cyclic synchronous torque is implemented
        self.set_state(new, t, f"controlword 0x{cw:04X}")
        self.prev_cw = cw

    def latch_torque(self) -> None:
        """Target torque of the last RPDO, applied until the next SYNC (0 unless enabled)."""
        rpdo = self.node.rpdo[1]
        if self.state != ENABLED or not rpdo.is_received:
            self.tau = 0.0
            return
        limit = self.sdo_value(0x6072, "<H")
        permille = max(-limit, min(limit, int(rpdo["Target torque"].raw)))
        self.tau = permille * self.rated * 1e-6 * self.gear

    def tpdo_values(self, q: float, qd: float) -> tuple[int, int, int, int]:
        """statusword, position (counts), velocity (counts/s), torque actual (per-mille)."""
        if math.isfinite(q) and math.isfinite(qd):
            pos = int(round((q - self.offset) * self.counts_per_rad))
            vel = int(round(qd * self.counts_per_rad))
        else:
            pos = vel = INVALID
        torque = int(round(self.tau / self.gear * 1e6 / self.rated))
        return STATUSWORD[self.state], pos, vel, torque

    def send_tpdos(self, q: float, qd: float) -> None:
        sw, pos, vel, torque = self.tpdo_values(q, qd)
        t1, t2 = self.node.tpdo[1], self.node.tpdo[2]
        if t1.enabled:
            t1["Statusword"].raw = sw
            t1["Position actual value"].raw = pos
            t1.transmit()
        if t2.enabled:
            t2["Velocity actual value"].raw = vel
            t2["Torque actual value"].raw = torque
            t2.transmit()


class EventLog:
    """JSON lines of what the drives did (state changes, NMT, faults), for the tests."""

    def __init__(self, stream: IO[str] | None) -> None:
        self.stream = stream
        self.lock = threading.Lock()

    def write(self, event: str, **fields: Any) -> None:
        if self.stream is None:
            return
        with self.lock:
            self.stream.write(json.dumps({"event": event, **fields}) + "\n")
            self.stream.flush()


class VirtualDrives:
    """Two drives on one loopback bus, one plant, driven by the master's SYNC."""

    def __init__(self, port: int, peer_port: int, fmu: Path, q0: tuple[float, float],
                 assembly_mode: int, node_ids: tuple[int, int] = (1, 2), rated_mNm: int = 1500,
                 counts: int = 131072, gear: float = 1.0, offsets: tuple[float, float] = (0.0, 0.0),
                 period: float = 1e-3, injections: list[Injection] | None = None,
                 events: IO[str] | None = None, late_delay: float = 0.3) -> None:
        self.events = EventLog(events)
        self.plant = Plant(fmu, q0, assembly_mode)
        self.default_period = period
        self.late_delay = late_delay
        self.injections = injections or []
        self.active: set[str] = set()
        self.late: list[threading.Timer] = []
        self.syncs = 0
        self.lock = threading.Lock()
        self.bus = UdpCanBus(port, peer_port)
        self.network = canopen.Network(self.bus)
        self.drives = [Drive(self.network, n, rated_mNm, counts, gear, off, self.events)
                       for n, off in zip(node_ids, offsets)]
        self.network.subscribe(0x000, self._on_nmt)
        self.network.subscribe(0x080, self._on_sync)
        self.network.connect()

    # --- NMT: the stack keeps the state; boot-up and PDO set-up are the application's ---
    def _on_nmt(self, can_id: int, data: bytes, timestamp: float) -> None:
        cmd, target = data[0], data[1]
        for d in self.drives:
            if target not in (0, d.id):
                continue
            self.events.write("nmt", node=d.id, command=cmd)
            if cmd in (0x81, 0x82):      # reset: boot-up message, then pre-operational + heartbeat
                d.node.nmt.send_command(0x82)
                d.node.nmt.send_command(0x80)
                d.set_state(SWITCH_ON_DISABLED, self.plant.t, "boot")
            elif cmd == 0x01:            # start: PDO configuration as the master wrote it
                d.node.rpdo.read()
                d.node.tpdo.read()
            elif cmd in (0x02, 0x80):    # stop / pre-operational: power stage off
                d.set_state(SWITCH_ON_DISABLED if d.state != FAULT else FAULT, self.plant.t,
                            f"NMT 0x{cmd:02X}")
                d.tau = 0.0

    def _period(self) -> float:
        us = self.drives[0].sdo_value(0x1006, "<I")
        return us * 1e-6 if us else self.default_period

    def _inject(self, t: float) -> None:
        for inj in self.injections:
            key = f"{inj.kind}:{inj.node}"
            if t + 1e-12 < inj.t or key in self.active:
                continue
            self.active.add(key)
            d = next(x for x in self.drives if x.id == inj.node)
            self.events.write("inject", t=t, node=d.id, kind=inj.kind)
            if inj.kind == "fault":
                d.set_state(FAULT, t, "injected fault")
                d.tau = 0.0
                d.node.emcy.send(0x2310, 0x01)  # current, device output side
            elif inj.kind == "emcy":  # an emergency while the drive stays enabled
                d.node.emcy.send(0x4210, 0x08)  # excess temperature, device
            elif inj.kind == "heartbeat-loss":
                d.node.nmt.stop_heartbeat()

    def _on_sync(self, can_id: int, data: bytes, timestamp: float) -> None:
        with self.lock:
            # the plant is already at this SYNC's time (stepped after the previous one):
            # the TPDOs leave at once, the plant integration follows them
            self.syncs += 1
            t = self.plant.t
            self._inject(t)
            q1, q2, v1, v2 = self.plant.state()
            for d, q, qd in zip(self.drives, (q1, q2), (v1, v2)):
                d.on_sync(t)
                if d.node.nmt.state != "OPERATIONAL":
                    continue
                if f"tpdo-loss:{d.id}" in self.active:
                    continue
                if f"nan:{d.id}" in self.active:
                    q = qd = math.nan
                if self._late(d, t, q, qd):
                    continue
                d.send_tpdos(q, qd)
            for d in self.drives:
                if d.state != FAULT:
                    d.latch_torque()
            self.plant.step((self.drives[0].tau, self.drives[1].tau), self._period())

    def _late(self, d: Drive, t: float, q: float, qd: float) -> bool:
        """tpdo-late: send this cycle's TPDOs late_delay seconds late, for the injected cycles."""
        for inj in self.injections:
            if inj.kind == "tpdo-late" and inj.node == d.id and f"tpdo-late:{d.id}" in self.active:
                if inj.cycles <= 0:
                    return False
                inj.cycles -= 1
                timer = threading.Timer(self.late_delay, d.send_tpdos, args=(q, qd))
                timer.start()
                self.late.append(timer)
                return True
        return False

    def close(self) -> None:
        """Stop, record the final drive states and torques, free the plant."""
        for timer in self.late:
            timer.cancel()
        with self.lock:
            self.events.write("exit", syncs=self.syncs, t=self.plant.t,
                              states=[STATE_NAMES[d.state] for d in self.drives],
                              torque=[d.tau for d in self.drives], frames_sent=self.bus.sent)
        for d in self.drives:
            d.node.nmt.stop_heartbeat()
        self.network.disconnect()
        self.plant.close()
