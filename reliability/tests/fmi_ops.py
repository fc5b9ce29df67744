"""Run a sequence of FMI calls on a fresh FMU instance in a forked child and judge each answer.

A crash (signal), a hang or an exception outside the FMI calls in the child is reported to the
caller as a failure that names the call sequence: the test process itself never goes down.

The oracle is a small model of the FMI state machine (the per-function allowed states of the
Reference-FMUs, which plant_fmu/fmi implements) plus the input checks every FMU of the project
promises: unknown value references, wrong causality, non-finite reals, bad step sizes and a
wrong communication point are errors; every error status comes with an error log message; an
OK answer never carries a non-finite output; after Reset the FMU simulates normally again.
"""
from __future__ import annotations

import json
import math
import os
import select
import signal
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from fmpy import read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (FMU2Slave, calloc, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                       fmi2CallbackFunctions, fmi2CallbackLoggerTYPE, free)
from fmpy.fmi3 import FMU3Slave

OK, WARNING, DISCARD, ERROR, FATAL = range(5)
SKIPPED = -1  # setstate / roundtrip before any state was saved: not called
UNKNOWN_VR = 987654
SETTERS = {2: {"Real": "setReal", "Integer": "setInteger", "Boolean": "setBoolean", "String": "setString"},
           3: {"Real": "setFloat64", "Integer": "setInt32", "Boolean": "setBoolean", "String": "setString",
               "Enumeration": "setInt64"}}
GETTERS = {2: {"Real": "getReal", "Integer": "getInteger", "Boolean": "getBoolean", "String": "getString"},
           3: {"Real": "getFloat64", "Integer": "getInt32", "Boolean": "getBoolean", "String": "getString",
               "Enumeration": "getInt64"}}
LOG_CATEGORIES = ["logStatusError", "logStatusWarning", "logCalls", "logEvents"]


@dataclass
class Var:
    name: str
    vr: int
    type: str  # Real, Integer, Boolean, String; Enumeration (FMI 3 only: FMI 2 accesses it as Integer)
    causality: str
    variability: str


@dataclass
class FmuInfo:
    """What the oracle needs to know of an FMU (read from its model description)."""
    fmi: int
    unzipdir: str
    guid: str
    model_identifier: str
    variables: list[Var]
    start_inputs: dict[str, float] = field(default_factory=dict)  # recovery run inputs

    def by_name(self, name: str) -> Var:
        return next(v for v in self.variables if v.name == name)


def fmu_info(unzipdir: str | Path, start_inputs: dict[str, float] | None = None) -> FmuInfo:
    """Read the model description of an extracted FMU."""
    md = read_model_description(str(unzipdir))
    variables = []
    for v in md.modelVariables:
        t = {"Float64": "Real", "Int32": "Integer"}.get(v.type, v.type)
        if t == "Enumeration" and md.fmiVersion.startswith("2"):
            t = "Integer"  # FMI 2 reads and writes an Enumeration with Get/SetInteger
        variables.append(Var(v.name, v.valueReference, t, v.causality, v.variability or ""))
    return FmuInfo(int(md.fmiVersion[0]), str(unzipdir), md.guid,
                   md.coSimulation.modelIdentifier, variables, dict(start_inputs or {}))


# --------------------------------------------------------------------------------------------
# the child: execute the calls


class _Runner:
    """Executes operations on one instance, collecting (status, n_error_logs, values)."""

    def __init__(self, info: FmuInfo):
        self.info = info
        self.errors_logged = 0
        self.states: list[Any] = []
        if info.fmi == 2:
            self.fmu = FMU2Slave(guid=info.guid, unzipDirectory=info.unzipdir,
                                 modelIdentifier=info.model_identifier, instanceName="fuzz")

            def logger(env, name, status, category, message):  # message is the "%s" format
                if status >= ERROR:
                    self.errors_logged += 1

            self._cb = fmi2CallbackFunctions()
            self._cb.logger = fmi2CallbackLoggerTYPE(logger)
            self._cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
            self._cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
            self.fmu.instantiate(callbacks=self._cb, loggingOn=False)
        else:
            self.fmu = FMU3Slave(guid=info.guid, unzipDirectory=info.unzipdir,
                                 modelIdentifier=info.model_identifier, instanceName="fuzz")

            def log3(env, status, category, message):
                if status >= ERROR:
                    self.errors_logged += 1

            self.fmu.instantiate(loggingOn=False, logMessage=log3)

    def _call(self, fn, *args) -> tuple[int, Any]:
        try:
            return OK, fn(*args)
        except FMICallException as e:
            return e.status, None

    def do(self, op: list) -> dict:
        f, kind = self.fmu, op[0]
        before = self.errors_logged
        values = None
        if kind == "set":
            _, typ, vr, value = op
            fn = getattr(f, SETTERS[self.info.fmi][typ])
            if typ == "Real":
                value = float(value)
            elif typ == "Boolean":
                value = bool(value)
            elif typ == "String":
                value = str(value)
            st, _ = self._call(fn, [vr], [value])
        elif kind == "get":
            _, typ, vrs = op
            fn = getattr(f, GETTERS[self.info.fmi][typ])
            st, values = self._call(fn, list(vrs))
            if values is not None:  # strings as text, numbers as floats (JSON for the parent)
                # fmpy gives FMI 2 strings as bytes, FMI 3 strings as str
                values = [v.decode("utf-8", "replace") if isinstance(v, bytes) else
                          v if isinstance(v, str) else
                          (None if v is None else float(v)) for v in values]
        elif kind == "setup":  # FMI 2 SetupExperiment
            _, tol, start, stop = op
            st, _ = self._call(f.setupExperiment, tol, start, stop)
        elif kind == "enter":
            if self.info.fmi == 2:
                st, _ = self._call(f.enterInitializationMode)
            else:
                _, tol, start, stop = op
                st, _ = self._call(f.enterInitializationMode, tol, start, stop)
        elif kind == "exit":
            st, _ = self._call(f.exitInitializationMode)
        elif kind == "step":  # t: a number, or "now" / "later" relative to the FMU's own time
            _, t, h = op
            if isinstance(t, str):
                tnow = self._call(f.getReal if self.info.fmi == 2 else f.getFloat64, [0])[1]
                t = (tnow[0] if tnow else 0.0) + (0.5 if t == "later" else 0.0)
            values = [t]
            st, _ = self._call(f.doStep, t, h)
        elif kind == "terminate":
            st, _ = self._call(f.terminate)
        elif kind == "reset":
            st, _ = self._call(f.reset)
        elif kind == "logging":
            st, _ = self._call(f.setDebugLogging, True, list(op[1]))
        elif kind == "getstate":
            st, s = self._call(f.getFMUState)
            if st == OK:
                self.states.append(s)
            values = [len(self.states) - 1]
        elif kind in ("setstate", "roundtrip") and not self.states:
            st = SKIPPED
        elif kind == "setstate":
            st, _ = self._call(f.setFMUState, self.states[op[1] % len(self.states)])
        elif kind == "roundtrip":  # serialize a saved state, deserialize it, restore it
            st, raw = self._call(f.serializeFMUState, self.states[op[1] % len(self.states)])
            if st == OK:
                fn = f.deSerializeFMUstate if self.info.fmi == 2 else f.deserializeFMUState
                st, s = self._call(fn, raw)
                if st == OK:
                    st, _ = self._call(f.setFMUState, s)
        elif kind == "garbage":  # deserialize random bytes
            fn = f.deSerializeFMUstate if self.info.fmi == 2 else f.deserializeFMUState
            st, _ = self._call(fn, bytes.fromhex(op[1]))
        else:
            raise ValueError(f"unknown operation {op!r}")
        return {"status": int(st), "logged": self.errors_logged - before, "values": values}


def _child(info: FmuInfo, ops: list[list], wfd: int) -> None:
    r = _Runner(info)
    out = []
    for op in ops:
        out.append(r.do(op))
        os.write(wfd, (json.dumps(out[-1]) + "\n").encode())
    r.fmu.freeInstance()


@dataclass
class Outcome:
    results: list[dict]
    crashed: str | None  # None, or why the child did not finish


def run_forked(info: FmuInfo, ops: list[list], timeout: float = 60.0) -> Outcome:
    """Run ops in a forked child; results of the calls that completed, and why it died if it did."""
    rfd, wfd = os.pipe()
    pid = os.fork()
    if pid == 0:  # child: never return into the test runner
        code = 0
        try:
            os.close(rfd)
            _child(info, ops, wfd)
        except BaseException as e:  # noqa: BLE001 - reported to the parent through the exit code
            os.write(wfd, (json.dumps({"exception": repr(e)}) + "\n").encode())
            code = 3
        finally:
            os._exit(code)
    os.close(wfd)
    buf, deadline, crashed = b"", time.monotonic() + timeout, None
    while True:
        left = deadline - time.monotonic()
        if left <= 0:
            os.kill(pid, signal.SIGKILL)
            crashed = f"hang: no answer within {timeout} s"
            break
        ready, _, _ = select.select([rfd], [], [], left)
        if ready:
            chunk = os.read(rfd, 65536)
            if not chunk:
                break
            buf += chunk
    os.close(rfd)
    _, status = os.waitpid(pid, 0)
    results = [json.loads(line) for line in buf.decode().splitlines() if line]
    if results and "exception" in results[-1]:
        crashed = f"exception in the child: {results.pop()['exception']}"
    if crashed is None and os.WIFSIGNALED(status):
        crashed = f"killed by signal {os.WTERMSIG(status)} ({signal.Signals(os.WTERMSIG(status)).name})"
    elif crashed is None and os.WEXITSTATUS(status) != 0:
        crashed = f"exit status {os.WEXITSTATUS(status)}"
    return Outcome(results, crashed)


# --------------------------------------------------------------------------------------------
# the oracle


def recovery_ops(info: FmuInfo, steps: int = 20, h: float = 1e-3) -> list[list]:
    """Reset, then a normal initialization and `steps` steps (outputs read after each)."""
    ops: list[list] = [["reset"]]
    for name, value in info.start_inputs.items():
        ops.append(["set", "Real", info.by_name(name).vr, value])
    ops += [["setup", None, 0.0, None]] if info.fmi == 2 else []
    ops += [["enter", None, 0.0, None], ["exit"]]
    outs = [v.vr for v in info.variables if v.causality == "output" and v.type == "Real"]
    for k in range(steps):
        for name, value in info.start_inputs.items():
            ops.append(["set", "Real", info.by_name(name).vr, value])
        ops += [["step", k * h, h], ["get", "Real", outs]]
    return ops


class Oracle:
    """Tracks the expected FMI state and judges each answer; `check` returns a list of faults."""

    def __init__(self, info: FmuInfo):
        self.info = info
        self.state = "instantiated"
        self.t = 0.0
        self.saved: list[tuple[str, float]] = []
        self.vars = {v.vr: v for v in info.variables}

    def judge(self, op: list, res: dict) -> list[str]:
        """Faults of one answer; updates the expected state."""
        st, logged, faults = res["status"], res["logged"], []
        if st == SKIPPED:
            return []
        if op[0] == "step" and isinstance(op[1], str):
            op = ["step", res["values"][0], op[2]]  # the communication point actually passed
        must_fail = self._illegal(op)
        if st >= ERROR and logged == 0:
            faults.append(f"{op!r}: status {st} without an error log message")
        if st == FATAL:
            faults.append(f"{op!r}: fatal status")
        if must_fail and st < ERROR:
            faults.append(f"{op!r}: status {st}, expected an error ({must_fail})")
        if op[0] == "get" and op[1] == "Real" and st <= WARNING and res["values"] is not None:
            bad = [(self.vars[vr].name if vr in self.vars else vr, x) for vr, x in zip(op[2], res["values"]) if not math.isfinite(x)]
            if bad:
                faults.append(f"{op!r}: status {st} with non-finite values {bad} in state {self.state}")
        self._advance(op, st, must_fail)
        return faults

    def _illegal(self, op: list) -> str | None:
        """Why op must be refused in the current state (None: it may succeed)."""
        s, kind = self.state, op[0]
        if kind == "set":
            _, typ, vr, value = op
            if s in ("terminated", "error"):
                return f"set in state {s}"
            v = self.vars.get(vr)
            if v is None:
                return "unknown value reference"
            if v.type != typ:
                return f"{v.name} is a {v.type}"
            if v.causality not in ("input", "parameter"):
                return f"{v.name} has causality {v.causality}"
            if v.causality == "parameter" and v.variability != "tunable" and s == "step":
                return f"fixed parameter {v.name} after initialization"
            if typ == "Real" and not math.isfinite(float(value)):
                return f"non-finite value {value}"
            return None
        if kind == "get":
            for vr in op[2]:
                v = self.vars.get(vr)
                if v is None:
                    return "unknown value reference"
                if v.type != op[1]:
                    return f"{v.name} is a {v.type}"
            return None
        if kind == "setup":
            return None if s == "instantiated" else f"SetupExperiment in state {s}"
        if kind == "enter":
            if s != "instantiated":
                return f"EnterInitializationMode in state {s}"
            _, tol, start, stop = op
            if self.info.fmi == 3 and not _valid_experiment(tol, start, stop):
                return f"invalid experiment {op[1:]}"
            if self.info.fmi == 2 and not _valid_experiment(*self._setup):
                return f"invalid experiment {self._setup}"
            return None
        if kind == "exit":
            return None if s == "init" else f"ExitInitializationMode in state {s}"
        if kind == "step":
            if s != "step":
                return f"DoStep in state {s}"
            _, t, h = op
            if not (math.isfinite(h) and h > 0):
                return f"step size {h}"
            if not math.isfinite(t) or abs(t - self.t) > 1e-9 * (1 + abs(self.t)):
                return f"communication point {t} != FMU time {self.t}"
            if self._stop is not None and self.t + h > self._stop + 1e-9 * (1 + abs(self._stop)):
                return f"step to {self.t + h} past the stopTime {self._stop}"
            return None
        if kind == "terminate":
            return None if s in ("step", "error") else f"Terminate in state {s}"
        if kind == "logging":
            unknown = [c for c in op[1] if c not in LOG_CATEGORIES]
            return f"unknown log categories {unknown}" if unknown else None
        if kind == "garbage":
            return "random bytes are not an FMU state"
        return None

    _setup: tuple = (None, 0.0, None)
    _stop: float | None = None  # the defined stopTime of the experiment (None: undefined)

    def _advance(self, op: list, st: int, must_fail: str | None) -> None:
        kind, ok = op[0], st <= WARNING
        if kind == "setup" and ok:
            self._setup = tuple(op[1:])
        elif kind == "enter" and ok:
            self.state = "init"
            self.t = op[2] if self.info.fmi == 3 else self._setup[1]
            self._stop = op[3] if self.info.fmi == 3 else self._setup[2]
        elif kind == "exit" and ok:
            self.state = "step"
        elif kind == "step" and not must_fail:
            if ok:
                self.t += op[2]
            elif st >= ERROR:
                self.state = "error"
        elif kind == "terminate" and ok:
            self.state = "terminated"
        elif kind == "reset" and ok:
            self.state, self.t, self._setup = "instantiated", 0.0, (None, 0.0, None)
            self._stop = None
        elif kind == "getstate" and ok:
            self.saved.append((self.state, self.t))
        elif kind in ("setstate", "roundtrip") and ok:
            self.state, self.t = self.saved[op[1] % len(self.saved)]


def _valid_experiment(tol: float | None, start: float, stop: float | None) -> bool:
    return (math.isfinite(start) and (stop is None or stop >= start)
            and (tol is None or tol > 0))


def check_sequence(info: FmuInfo, ops: list[list], timeout: float = 60.0) -> list[str]:
    """Run ops then the recovery sequence in a child; every fault found (empty = all good)."""
    full = ops + recovery_ops(info)
    out = run_forked(info, full, timeout)
    oracle, faults = Oracle(info), []
    for i, (op, res) in enumerate(zip(full, out.results)):
        for f in oracle.judge(op, res):
            faults.append(f"call {i}: {f}")
        if i >= len(ops) and res["status"] > WARNING:
            faults.append(f"call {i}: after Reset the normal sequence failed at {op!r} "
                          f"(status {res['status']})")
    if out.crashed:
        done = len(out.results)
        faults.append(f"the FMU process died at call {done} "
                      f"({full[done] if done < len(full) else 'freeInstance'!r}): {out.crashed}")
    return faults
