"""Two virtual CiA 402 drives in cyclic synchronous torque mode moving the plant FMU.

On each SYNC (one plant for both drives): run each drive's 402 state machine
on the controlword received, send the TPDOs the master mapped (synchronous ones
every SYNC, event-driven ones on change within their inhibit time) of the plant
at this SYNC's time, latch the target torques received and advance the plant
one communication cycle with them (a synchronous RPDO acts on the SYNC after it
arrived, so the torque the master computes from the TPDOs of cycle k acts from
SYNC k+1 on: one period of bus delay). Faults can be injected at a plant time.

Like real drives they boot with their default PDOs valid (asynchronous), answer
with an identity and report in the units of their vendor profile (profiles.py);
reset communication restores the defaults. A silent master: without a heartbeat
consumer (0x1016) configured they keep the last torque; with one, after its
timeout they react as 0x6007 says (default: quick stop, torque zero) and log it.
"""
from __future__ import annotations

import json
import math
import shutil
import struct
import threading
import time
from dataclasses import dataclass
from pathlib import Path
from typing import IO, Any

import canopen
from canopen.sdo.exceptions import SdoAbortedError
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

from .od import drive_dictionary
from .profiles import Profile
from .udp_bus import UdpCanBus

# CiA 402 power states and their statuswords (bit 9 "remote" set, as drives do)
NOT_READY, SWITCH_ON_DISABLED, READY, SWITCHED_ON, ENABLED, QUICK_STOP, FAULT = range(7)
STATE_NAMES = ("Not Ready to Switch On", "Switch On Disabled", "Ready to Switch On", "Switched On",
               "Operation Enabled", "Quick Stop Active", "Fault")
STATUSWORD = {NOT_READY: 0x0000, SWITCH_ON_DISABLED: 0x0240, READY: 0x0221, SWITCHED_ON: 0x0223,
              ENABLED: 0x0237, QUICK_STOP: 0x0217, FAULT: 0x0208}
INVALID = -(2**31)  # reported for a non-finite sensor value (the master treats it as invalid)
FAULT_KINDS = ("fault", "emcy", "tpdo-loss", "tpdo-late", "tpdo-lag", "heartbeat-loss", "nan",
               "mode-change", "error-passive", "bus-off")
BUS_KINDS = ("error-passive", "bus-off")  # the master's CAN controller, not a drive
TRACE_BEFORE, TRACE_AFTER = 0.01, 0.03  # tpdo-loss / tpdo-lag: the TPDOs sent around them (s)


@dataclass
class Injection:
    kind: str       # one of FAULT_KINDS
    t: float        # plant time (s) from which it acts
    node: int       # the drive it hits
    cycles: int = 0  # tpdo-late, tpdo-lag: how many cycles; tpdo-loss: how many (0 = for good)
    used: int = 0    # cycles it acted on so far

    @classmethod
    def parse(cls, text: str, nodes: tuple[int, int]) -> "Injection":
        """'KIND@T[:NODE][xCYCLES]', e.g. 'fault@0.25:2', 'tpdo-late@0.2x5', 'tpdo-loss@0.2:1x1'
        (one SYNC skipped), 'tpdo-lag@0.2:1' (one SYNC's TPDO sent after the next SYNC),
        'bus-off@0.3' (the master's controller: no node)."""
        kind, sep, rest = text.partition("@")
        if kind not in FAULT_KINDS or not sep:
            raise ValueError(f"--fault {text!r}: must be KIND@TIME[:NODE] with KIND in {FAULT_KINDS}")
        rest, _, cyc = rest.partition("x")
        t_text, _, node_text = rest.partition(":")
        if kind in BUS_KINDS and (node_text or cyc):
            raise ValueError(f"--fault {text!r}: {kind} is the master's CAN controller: KIND@TIME, "
                             "no node, no cycle count")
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
        self.passive = [self.vars[n].valueReference for n in ("phi[1]", "kappa")]
        self.tau = [self.vars[n].valueReference for n in ("tau[1]", "tau[2]")]
        self.applied = [self.vars[n].valueReference for n in ("tauApplied[1]", "tauApplied[2]")]

    def state(self) -> list[float]:
        """q1, q2, qd1, qd2."""
        return list(self.fmu.getReal(self.out))

    def passive_side(self) -> tuple[float, float]:
        """phi1 (distal link 1, what a passive-joint encoder reads) and kappa (the true mode)."""
        phi1, kappa = self.fmu.getReal(self.passive)
        return phi1, kappa

    def acted(self) -> list[float]:
        """The torque the plant took over the last step (the drives' latched torque after the
        plant's own saturation at drive.tauMax): what 0x6077 reports."""
        return list(self.fmu.getReal(self.applied))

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

    def __init__(self, network: canopen.Network, node_id: int, profile: Profile, gear: float,
                 offset: float, polarity: int, events: "EventLog", locked_pdo: int = 0,
                 aux: "AuxEncoder | None" = None) -> None:
        self.id = node_id
        self.profile = profile
        self.network = network
        self.aux = aux  # the passive-joint encoder on its auxiliary input (0x60E4:1), if any
        self.node = canopen.LocalNode(node_id, drive_dictionary(node_id, profile, aux is not None))
        network.add_node(self.node)
        self.counts_per_rad = profile.counts * gear / (2 * math.pi)
        self.gear = gear
        self.offset = offset
        self.polarity = polarity
        self.events = events
        self.locked_pdo = locked_pdo  # a COB-ID index (0x1800..) whose PDO cannot be disabled
        self.state = NOT_READY
        self.mode = 0
        self.prev_cw = 0
        self.logged_cw: int | None = None
        self.tau = 0.0
        self.tau_acted = 0.0  # what reached the plant over the last cycle: 0x6077 (set at SYNC)
        self.tpdos: list[dict[str, Any]] = []
        self.held: tuple[float, float, int, float] | None = None  # tpdo-lag: q, qd, SYNC, phi1
        self.homing_bits = 0                 # statusword bits 10/12/13 of the homing run (mode 6)
        self.consumer_fired = False          # the heartbeat consumer reacted (once per boot)
        self.last_rpdo: float | None = None  # time.monotonic() of the last RPDO1 (deadline monitor)
        self.rpdo_fired = False              # the RPDO deadline monitor reacted (once per boot)
        self.quick_stopped_by_drive = False  # the quick stop was the drive's own (lost master)
        self.node.add_write_callback(self._on_write)
        self.node.add_read_callback(self._on_read)

    def _on_write(self, index: int, subindex: int, od: Any, data: bytes) -> None:
        if index == self.locked_pdo and subindex == 1 and struct.unpack("<I", data)[0] & 0x80000000:
            self.events.write("refused", node=self.id, object=f"0x{index:04X}:01", why="PDO locked")
            raise SdoAbortedError(0x08000020)  # cannot be stored: the default PDO stays valid
        if 0x1A00 <= index <= 0x1A03 and 1 <= subindex <= 8:
            entry = struct.unpack("<I", data)[0]
            if entry and self.node.object_dictionary.get_variable(entry >> 16, (entry >> 8) & 0xFF) is None:
                # CiA 301: object cannot be mapped to the PDO (here: the drive has no such object)
                self.events.write("refused", node=self.id, object=f"0x{index:04X}:{subindex:02X}",
                                  why=f"0x{entry:08X} not mappable")
                raise SdoAbortedError(0x06040041)
        if 0x1800 <= index <= 0x1803 and subindex == 1 and not struct.unpack("<I", data)[0] & 0x40000000:
            # as some drives insist: a TPDO without bit 30 (no RTR) is refused
            self.events.write("refused", node=self.id, object=f"0x{index:04X}:01", why="RTR not disabled")
            raise SdoAbortedError(0x06090030)  # value range of parameter exceeded
        if index == 0x6060:
            self.mode = struct.unpack("<b", data)[0]
            self.events.write("sdo", node=self.id, object="0x6060", value=self.mode)

    def _on_read(self, index: int, subindex: int, od: Any) -> int | None:
        if index == 0x6061:
            return self.mode
        if index == 0x6041:
            return self.statusword()
        return None

    def statusword(self) -> int:
        return STATUSWORD[self.state] | (self.homing_bits if self.mode == 6 else 0)

    def sdo_value(self, index: int, fmt: str, sub: int = 0) -> int:
        return struct.unpack(fmt, self.node.get_data(index, sub))[0]

    def reset_communication(self) -> None:
        """NMT reset communication: 0x1000..0x1FFF back to their defaults (default PDOs valid)."""
        for index in [i for i in self.node.data_store if 0x1000 <= i <= 0x1FFF]:
            del self.node.data_store[index]
        self.tpdos = []

    def set_state(self, new: int, t: float, why: str) -> None:
        if new != self.state:
            self.events.write("state", t=t, node=self.id, old=STATE_NAMES[self.state],
                              new=STATE_NAMES[new], why=why)
            self.state = new

    def home(self, q: float) -> None:
        """Homing methods 35/37 (CiA 402): the current position is the home position, reading
        the home offset 0x607C from now on. Other methods would move the axis: not modelled,
        reported as a homing error (statusword bit 13)."""
        method = self.sdo_value(0x6098, "<b")
        if method in (35, 37):
            home = self.sdo_value(0x607C, "<i")
            self.offset = q - self.polarity * home / self.counts_per_rad
            self.homing_bits = 0x1400  # homing attained, target reached
        else:
            self.homing_bits = 0x2000
        self.events.write("homing", node=self.id, method=method, ok=self.homing_bits == 0x1400)

    def on_sync(self, t: float, q: float = math.nan) -> None:
        """Apply the controlword that arrived since the last SYNC (synchronous RPDO)."""
        rpdo = self.node.rpdo[1]
        if not rpdo.is_received:
            return
        cw = int(rpdo["Controlword"].raw)
        if cw != self.logged_cw:  # every controlword the master sends, once per change
            self.events.write("controlword", t=t, node=self.id, value=cw)
            self.logged_cw = cw
        if self.state == QUICK_STOP and cw & 0x04 and self.quick_stopped_by_drive:
            return  # the drive's own quick stop (lost master) holds until disable voltage
        new = next_state(self.state, cw, self.prev_cw)
        if new == ENABLED and self.mode not in (6, 10):
            new = self.state  # cyclic synchronous torque and homing only
        if new == ENABLED and self.mode == 6 and cw & 0x10 and not self.prev_cw & 0x10:
            self.home(q)
        self.set_state(new, t, f"controlword 0x{cw:04X}")
        self.prev_cw = cw

    def latch_torque(self) -> None:
        """Target torque of the last RPDO, applied until the next SYNC (0 unless enabled)."""
        rpdo = self.node.rpdo[1]
        if self.state != ENABLED or self.mode != 10 or not rpdo.is_received:
            self.tau = 0.0
            return
        limit = self.sdo_value(0x6072, "<H")
        permille = max(-limit, min(limit, int(rpdo["Target torque"].raw)))
        self.tau = self.polarity * permille * self.profile.rated_Nm * 1e-3 * self.gear

    def values(self, q: float, qd: float, phi1: float = math.nan) -> dict[int, int]:
        """The mappable objects in the profile's units, by index (0x60E4: phi1 through the
        auxiliary encoder, when the drive has one)."""
        if math.isfinite(q) and math.isfinite(qd):
            pos = int(round(self.polarity * (q - self.offset) * self.counts_per_rad))
            vel = int(round(self.polarity * qd * self.gear * self.profile.velocity_per_rad_s))
        else:
            pos = vel = INVALID
        torque = int(round(self.polarity * self.tau_acted / self.gear * 1e3 / self.profile.rated_Nm))
        v = {0x6041: self.statusword(), 0x6061: self.mode, 0x6064: pos, 0x606C: vel, 0x6077: torque}
        if self.aux is not None:
            v[0x60E4] = self.aux.counts(phi1)
        return v

    def start_pdos(self) -> None:
        """NMT start: the TPDO configuration as it is in the dictionary now (the master's, or the
        defaults when the master left them)."""
        self.node.rpdo.read()
        self.tpdos = []
        for k in range(4):
            cob = self.sdo_value(0x1800 + k, "<I", 1)
            if cob & 0x80000000:
                continue
            n = self.sdo_value(0x1A00 + k, "<B", 0)
            entries = [self.sdo_value(0x1A00 + k, "<I", i) for i in range(1, n + 1)]
            self.tpdos.append({"cob": cob & 0x7FF, "type": self.sdo_value(0x1800 + k, "<B", 2),
                               "inhibit": self.sdo_value(0x1800 + k, "<H", 3) * 1e-4,
                               "timer": self.sdo_value(0x1800 + k, "<H", 5) * 1e-3,
                               "map": entries, "last": None, "sent_at": -1e9})
        self.events.write("pdos", node=self.id, tpdos=[hex(p["cob"]) for p in self.tpdos])

    def send_tpdos(self, q: float, qd: float, now: float, cyclic: bool = True, event: bool = True,
                   phi1: float = math.nan) -> None:
        """Synchronous TPDOs (cyclic) and the event-driven ones whose data changed (or whose
        event timer ran out), each within its inhibit time."""
        v = self.values(q, qd, phi1)
        for p in self.tpdos:
            data = b"".join(
                (v.get(e >> 16, 0) & ((1 << (e & 0xFF)) - 1)).to_bytes((e & 0xFF) // 8, "little")
                for e in p["map"])
            sync = 1 <= p["type"] <= 240
            if sync and not cyclic:
                continue
            if not sync:
                if not event or now - p["sent_at"] < p["inhibit"]:
                    continue
                if data == p["last"] and not (p["timer"] > 0 and now - p["sent_at"] >= p["timer"]):
                    continue
            p["last"], p["sent_at"] = data, now
            self.network.send_message(p["cob"], data)

@dataclass
class AuxEncoder:
    """A passive-joint encoder on a drive's auxiliary input, in counts of 0x60E4:1: the angle
    it reads is phi1, or phi1 - q1 on the elbow joint B1 (angle = offset + polarity x 2 pi x
    counts / counts_per_rev, as the master converts it)."""
    counts_per_rev: int
    polarity: int = 1
    offset: float = 0.0
    elbow: bool = False

    def angle(self, phi1: float, q1: float) -> float:
        return phi1 - q1 if self.elbow else phi1

    def counts(self, angle: float) -> int:
        if not math.isfinite(angle):
            return INVALID
        return int(round(self.polarity * (angle - self.offset) * self.counts_per_rev / (2 * math.pi)))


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
                 assembly_mode: int, node_ids: tuple[int, int] = (1, 2),
                 profile: Profile | None = None, gear: float = 1.0,
                 offsets: tuple[float, float] = (0.0, 0.0), polarity: tuple[int, int] = (1, 1),
                 period: float = 1e-3, injections: list[Injection] | None = None,
                 events: IO[str] | None = None, late_delay: float = 0.3, bit_rate: float = 0.0,
                 locked_pdo: int = 0, bus_clock: bool = False, tpdo_window: float = 0.5,
                 aux_node: int = 0, aux: AuxEncoder | None = None) -> None:
        from .profiles import PROFILES
        self.events = EventLog(events)
        self.plant = Plant(fmu, q0, assembly_mode)
        self.default_period = period
        self.late_delay = late_delay
        self.injections = injections or []
        self.active: set[str] = set()
        self.late: list[threading.Timer] = []
        self.syncs = 0
        self.lock = threading.RLock()
        self.bus = UdpCanBus(port, peer_port, bit_rate=bit_rate)
        self.bus.bus_clock = bus_clock
        self.tpdo_window = tpdo_window  # bus clock: judged once both drives are enabled
        self.network = canopen.Network(self.bus)
        prof = profile or PROFILES["generic"]
        self.drives = [Drive(self.network, n, prof, gear, off, pol, self.events, locked_pdo,
                             aux if n == aux_node else None)
                       for n, off, pol in zip(node_ids, offsets, polarity)]
        self.last_master_frame = 0.0   # time.monotonic() of the master's last frame
        self.master_heartbeat: dict[int, float] = {}  # producer id -> last heartbeat time
        self.stopping = threading.Event()
        self.network.subscribe(0x000, self._on_nmt)
        self.network.subscribe(0x080, self._on_sync)
        self.network.connect()
        self.bus.on_receive = self._on_any_frame
        self.watchdog = threading.Thread(target=self._watch_master, daemon=True)
        self.watchdog.start()

    # --- the master's frames and heartbeat, watched as a drive's heartbeat consumer does ---
    def _on_any_frame(self, can_id: int) -> None:
        now = time.monotonic()
        self.last_master_frame = now
        if 0x701 <= can_id <= 0x77F:
            self.master_heartbeat[can_id - 0x700] = now
        for d in self.drives:
            if can_id == 0x200 + d.id:
                d.last_rpdo = now

    def _consumer(self, d: Drive) -> tuple[int, float] | None:
        """0x1016:1 as configured: (producer id, timeout s), None when not configured."""
        v = d.sdo_value(0x1016, "<I", 1)
        ms = v & 0xFFFF
        return ((v >> 16) & 0x7F, ms * 1e-3) if ms and (v >> 16) & 0x7F else None

    def _watch_master(self) -> None:
        """Each drive's heartbeat consumer: monitoring starts with the first heartbeat received;
        after the timeout the drive reacts as 0x6007 says (CiA 301 / 402)."""
        while not self.stopping.wait(0.0005):
            now = time.monotonic()
            with self.lock:
                for d in self.drives:
                    c = self._consumer(d)
                    if c is None or d.node.nmt.state != "OPERATIONAL":
                        continue
                    last = self.master_heartbeat.get(c[0])
                    if last is None or now - last <= c[1] or d.consumer_fired:
                        continue
                    d.consumer_fired = True
                    self._abort_connection(d, last, now, c[1])
                for d in self.drives:
                    self._watch_rpdo(d, now)

    def _watch_rpdo(self, d: Drive, now: float) -> None:
        """RPDO1 deadline monitoring (CiA 301: an RPDO's event timer, 0x1400:5 in ms): armed by
        the first RPDO after it is set; when no RPDO1 comes for that long while enabled, the
        drive sends EMCY 0x8250 (RPDO timeout) and reacts as 0x6007 says."""
        ms = d.sdo_value(0x1400, "<H", 5)
        if (not ms or d.last_rpdo is None or d.rpdo_fired or d.state != ENABLED
                or now - d.last_rpdo <= ms * 1e-3):
            return
        d.rpdo_fired = True
        d.node.emcy.send(0x8250, 0x10)  # RPDO timeout, communication error
        self._abort_connection(d, d.last_rpdo, now, ms * 1e-3, "RPDO timeout", "rpdo-timeout")

    def _abort_connection(self, d: Drive, last_hb: float, now: float, timeout: float,
                          why: str = "heartbeat consumer timeout", event: str = "master-lost") -> None:
        option = d.sdo_value(0x6007, "<h")
        before = d.tau
        t = self.plant.t
        if option == 1:
            d.set_state(FAULT, t, f"{why} (0x6007 = 1: fault)")
            if event == "master-lost":
                d.node.emcy.send(0x8130, 0x11)  # life guard / heartbeat error
        elif option == 2:
            d.set_state(SWITCH_ON_DISABLED, t, f"{why} (0x6007 = 2: disable voltage)")
        elif option == 3 and d.state == ENABLED:
            d.quick_stopped_by_drive = True
            qs = d.sdo_value(0x605A, "<h")  # 1..4: then Switch On Disabled; 5..8: stay in Quick Stop
            d.set_state(QUICK_STOP if qs >= 5 else SWITCH_ON_DISABLED, t,
                        f"{why} (0x6007 = 3: quick stop, 0x605A = {qs})")
        if option in (1, 2, 3):
            d.tau = 0.0
        last_key = "t_last_master_heartbeat" if event == "master-lost" else "t_last_rpdo"
        self.events.write(event, node=d.id, **{last_key: last_hb},
                          t_last_master_frame=self.last_master_frame, t_reaction=now,
                          timeout=timeout, option=option, torque_before=before, torque_after=d.tau,
                          state=STATE_NAMES[d.state])
        q = self.plant.state()
        i = self.drives.index(d)
        d.send_tpdos(q[i], q[2 + i], now, cyclic=False)  # the statusword change, as on change

    # --- NMT: the stack keeps the state; boot-up and PDO set-up are the application's ---
    def _on_nmt(self, can_id: int, data: bytes, timestamp: float) -> None:
        cmd, target = data[0], data[1]
        with self.lock:
            for d in self.drives:
                if target not in (0, d.id):
                    continue
                self.events.write("nmt", node=d.id, command=cmd, target=target)
                if cmd in (0x81, 0x82):      # reset: defaults back, boot-up, pre-operational
                    d.reset_communication()
                    d.consumer_fired = False
                    d.rpdo_fired = False
                    d.last_rpdo = None
                    d.quick_stopped_by_drive = False
                    d.node.nmt.send_command(0x82)
                    d.node.nmt.send_command(0x80)
                    d.set_state(SWITCH_ON_DISABLED, self.plant.t, "boot")
                elif cmd == 0x01:            # start: PDO configuration as it is now
                    d.start_pdos()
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
            if inj.kind in BUS_KINDS:
                self.events.write("inject", t=t, kind=inj.kind, sync=self.syncs)
                if inj.kind == "error-passive":
                    self.bus.report_error_passive()
                else:
                    self.bus.report_bus_off()
                continue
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
            elif inj.kind == "mode-change":  # the drive leaves CST on its own (e.g. a local HMI)
                d.mode = 9
                d.events.write("sdo", node=d.id, object="0x6060", value=d.mode)

    def _on_sync(self, can_id: int, data: bytes, timestamp: float) -> None:
        with self.lock:
            # the plant is already at this SYNC's time (stepped after the previous one):
            # the TPDOs leave at once, the plant integration follows them
            self.syncs += 1
            t = self.plant.t
            now = time.monotonic()
            self._inject(t)
            q1, q2, v1, v2 = self.plant.state()
            phi1, kappa = self.plant.passive_side()
            for d, tau in zip(self.drives, self.plant.acted()):
                d.tau_acted = tau  # latched at the last SYNC, saturated: not the command echoed
            if self.bus.bus_clock:  # the window applies in the master's loop: drives enabled
                self.bus.period = self._period()
                enabled = all(d.state == ENABLED for d in self.drives)
                self.bus.window_s = self.tpdo_window * self.bus.period if enabled else 0.0
            for d, q, qd in zip(self.drives, (q1, q2), (v1, v2)):
                d.on_sync(t, q)
                if d.node.nmt.state != "OPERATIONAL":
                    continue
                aux = d.aux.angle(phi1, q1) if d.aux is not None else math.nan
                if f"nan:{d.id}" in self.active:
                    q = qd = aux = math.nan
                if d.aux is not None:  # the ground truth next to what the encoder sends
                    self.events.write("passive", sync=self.syncs, t=t, kappa=kappa, phi1=phi1,
                                      angle=aux, counts=d.aux.counts(aux),
                                      position=[x.values(qq, 0.0)[0x6064] for x, qq in zip(self.drives, (q1, q2))])
                # a state change (injected fault, controlword) is an event: its TPDO leaves
                # when it happens, before this SYNC's synchronous TPDOs
                d.send_tpdos(q, qd, now, cyclic=False, phi1=aux)
                self._cyclic_tpdos(d, q, qd, now, t, aux)
            for d in self.drives:
                if d.state != FAULT:
                    d.latch_torque()
            self.plant.step((self.drives[0].tau, self.drives[1].tau), self._period())

    def _acting(self, d: Drive, kind: str) -> Injection | None:
        """The injection of this kind on drive d if it acts on this cycle (and count it)."""
        for inj in self.injections:
            if inj.kind == kind and inj.node == d.id and f"{kind}:{d.id}" in self.active:
                if kind == "tpdo-loss" and inj.cycles == 0:
                    return inj  # for good
                if inj.used < max(inj.cycles, 1 if kind == "tpdo-lag" else 0):
                    inj.used += 1
                    return inj
        return None

    def _cyclic_tpdos(self, d: Drive, q: float, qd: float, now: float, t: float,
                      phi1: float = math.nan) -> None:
        """This SYNC's synchronous TPDOs, as the injections say: lost, late, or (tpdo-lag) sent
        after the next SYNC, just before that SYNC's own (a drive one cycle behind, once)."""
        if d.held is not None:  # the lagging answer of the previous SYNC leaves first
            hq, hqd, hsync, hphi = d.held
            d.held = None
            self._trace(d, hq, hqd, t, hsync)
            d.send_tpdos(hq, hqd, now, event=False, phi1=hphi)
        if self._acting(d, "tpdo-loss") is not None:
            return
        if self._acting(d, "tpdo-lag") is not None:
            d.held = (q, qd, self.syncs, phi1)
            return
        if self._late(d, q, qd, phi1):
            return
        self._trace(d, q, qd, t, self.syncs)
        d.send_tpdos(q, qd, now, event=False, phi1=phi1)

    def _trace(self, d: Drive, q: float, qd: float, t: float, sampled: int) -> None:
        """Around a tpdo-loss / tpdo-lag injection: which SYNC's position each TPDO carried, and
        its torque actual value 0x6077 (per mille; what the drive reports as it sends)."""
        if any(i.kind in ("tpdo-loss", "tpdo-lag") and i.t - TRACE_BEFORE <= t <= i.t + TRACE_AFTER
               for i in self.injections):
            v = d.values(q, qd)
            self.events.write("tpdo", node=d.id, sync=self.syncs, sampled=sampled,
                              position=v[0x6064], torque=v[0x6077])

    def _late(self, d: Drive, q: float, qd: float, phi1: float = math.nan) -> bool:
        """tpdo-late: send this cycle's TPDOs late_delay seconds late, for the injected cycles."""
        inj = self._acting(d, "tpdo-late")
        if inj is None:
            return False
        timer = threading.Timer(self.late_delay, self._send_late, args=(d, q, qd, phi1))
        timer.start()
        self.late.append(timer)
        return True

    def _send_late(self, d: Drive, q: float, qd: float, phi1: float) -> None:
        with self.lock:
            d.send_tpdos(q, qd, time.monotonic(), event=False, phi1=phi1)

    def _bus_clock_summary(self) -> dict[str, Any]:
        """Bus clock: each judged cycle's start-to-last-TPDO time (us), the late TPDOs."""
        if not self.bus.bus_clock:
            return {}
        return {"bus_windows_us": self.bus.windows_us, "bus_late": self.bus.late_frames[:20],
                "bus_late_count": len(self.bus.late_frames),
                "bus_first_judged_cycle": self.bus.first_judged, "bus_syncs": self.bus.syncs}

    def close(self) -> None:
        """Stop, record the final drive states and torques, free the plant."""
        self.stopping.set()
        self.watchdog.join(timeout=5)
        for timer in self.late:
            timer.cancel()
        for d in self.drives:
            d.node.nmt.stop_heartbeat()
        self.network.disconnect()  # no frame is handled after this: 'exit' is the last event
        with self.lock:
            self.events.write("exit", syncs=self.syncs, t=self.plant.t,
                              states=[STATE_NAMES[d.state] for d in self.drives],
                              torque=[d.tau for d in self.drives], frames_sent=self.bus.sent,
                              t_last_master_frame=self.last_master_frame, t_exit=time.monotonic(),
                              **self._bus_clock_summary())
        self.plant.close()
