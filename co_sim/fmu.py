"""Thin, fast wrappers of fmpy's low-level FMU2Slave / FMU3Slave for the master loop.

Value references and ctypes buffers are prepared once; each step is one
set, one doStep and one get through fmpy's checked function wrappers (a
status above warning raises fmpy's FMICallException).
"""
from __future__ import annotations

import atexit
import ctypes
import shutil
from pathlib import Path
from typing import Any, Sequence

from fmpy import extract, read_model_description
from fmpy import fmi2
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave
from fmpy.fmi3 import FMU3Slave
from fmpy.logging import addLoggerProxy


class FmuError(RuntimeError):
    """An FMU that cannot be used as asked (missing file or variable, wrong type)."""


_UNZIPPED: dict[tuple, tuple[str, Any]] = {}


def _unzip(path: Path, resources: dict[str, Path] | None = None) -> tuple[str, Any]:
    """Extract an FMU once per process, with some files of resources/ replaced (cached on
    the paths and modification times of the FMU and of those files)."""
    if not path.is_file():
        raise FmuError(f"FMU {path} does not exist (run `make build`)")
    resources = resources or {}
    for name, src in resources.items():
        if not Path(src).is_file():
            raise FmuError(f"resource {name} for {path}: {src} does not exist")
    key = (str(path.resolve()), path.stat().st_mtime_ns,
           tuple((n, str(Path(r).resolve()), Path(r).stat().st_mtime_ns) for n, r in sorted(resources.items())))
    if key not in _UNZIPPED:
        md = read_model_description(str(path), validate=False)
        if md.coSimulation is None:
            raise FmuError(f"FMU {path} has no co-simulation interface")
        d = extract(str(path))
        for name, src in resources.items():
            dst = Path(d) / "resources" / name
            dst.parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(src, dst)
        _UNZIPPED[key] = (d, md)
    return _UNZIPPED[key]


# Loaded FMU binaries kept per process for the next instance of the same extracted FMU:
# fmpy's slave object (the dlopen'ed library and its wrapped functions; building one costs
# ~4 ms, a tenth of a Monte Carlo sample). Freeing an Fmu frees its component only and puts
# the slave here; an instance never shares a component.
_IDLE_SLAVES: dict[tuple[str, str], list[Any]] = {}


def _slave(cls: type, kw: dict[str, Any]) -> Any:
    """An idle loaded slave of this extracted FMU, else a new one."""
    idle = _IDLE_SLAVES.get((kw["unzipDirectory"], cls.__name__))
    if idle:
        slave = idle.pop()
        slave.instanceName = kw["instanceName"]
        return slave
    return cls(**kw)


def _release(slave: Any, fmi3: bool) -> None:
    """Free the slave's component and keep its library loaded for the next instance."""
    (slave.fmi3FreeInstance if fmi3 else slave.fmi2FreeInstance)(slave.component)
    slave.component = None
    _IDLE_SLAVES.setdefault((slave.unzipDirectory, type(slave).__name__), []).append(slave)


@atexit.register
def _cleanup() -> None:
    for d, _ in _UNZIPPED.values():
        shutil.rmtree(d, ignore_errors=True)


class Fmu:
    """One co-simulation instance: parameters at start, then step(inputs) -> outputs."""

    def __init__(self, path: str | Path, inputs: Sequence[str], outputs: Sequence[str],
                 start: dict[str, Any], instance_name: str, start_time: float = 0.0,
                 resources: dict[str, Path] | None = None) -> None:
        self.path = Path(path)
        unzipdir, md = _unzip(self.path, resources)
        self.version = md.fmiVersion
        self.vars = {v.name: v for v in md.modelVariables}
        for name in (*inputs, *outputs, *start):
            if name not in self.vars:
                raise FmuError(f"FMU {self.path}: no variable {name!r}")
        for name in inputs:
            if self.vars[name].type not in ("Real", "Float64"):
                raise FmuError(f"FMU {self.path}: input {name!r} is a {self.vars[name].type}, not a Real")
        self.fmi3 = self.version.startswith("3")
        # Integer and Enumeration outputs are read into the same double list (exact for int32);
        # FMI 2 reads an Enumeration with GetInteger, FMI 3 with GetInt64 only
        int_types = ("Integer", "Int32") if self.fmi3 else ("Integer", "Enumeration")
        kind = {n: "r" if self.vars[n].type in ("Real", "Float64") else
                "i" if self.vars[n].type in int_types else
                "e" if self.vars[n].type == "Enumeration" else None for n in outputs}
        bad = [n for n in outputs if kind[n] is None]
        if bad:
            raise FmuError(f"FMU {self.path}: outputs {bad} are neither Real, Integer nor Enumeration")
        kw = dict(guid=md.guid, unzipDirectory=unzipdir,
                  modelIdentifier=md.coSimulation.modelIdentifier, instanceName=instance_name)
        self.messages: list[str] = []  # the FMU's log, kept (not printed) for error reports
        if self.fmi3:
            self.slave: Any = _slave(FMU3Slave, kw)
            self.slave.instantiate(logMessage=self._log3)
        else:
            self.slave = _slave(FMU2Slave, kw)
            cb = fmi2.fmi2CallbackFunctions()
            cb.logger = fmi2.fmi2CallbackLoggerTYPE(self._log2)
            cb.allocateMemory = fmi2.defaultCallbacks.allocateMemory
            cb.freeMemory = fmi2.defaultCallbacks.freeMemory
            addLoggerProxy(ctypes.byref(cb))  # formats the variadic message
            self._callbacks = cb  # kept alive for the instance's lifetime
            self.slave.instantiate(callbacks=cb)
        try:
            if self.fmi3:
                self._set_start(start)
                self.slave.enterInitializationMode(startTime=start_time)
            else:
                self.slave.setupExperiment(startTime=start_time)
                self._set_start(start)
                self.slave.enterInitializationMode()
            self.slave.exitInitializationMode()
        except FMICallException as e:
            _release(self.slave, self.fmi3)
            raise FmuError(f"FMU {self.path}: initialization failed ({e}): {self.last_messages()}") from None
        real = ctypes.c_double
        vr_t = ctypes.c_uint32 if self.fmi3 else ctypes.c_uint
        groups = {k: [n for n in outputs if kind[n] == k] for k in "rie"}
        self.out_order = [(kind[n], groups[kind[n]].index(n)) for n in outputs]
        real_out, int_out, enum_out = groups["r"], groups["i"], groups["e"]
        outputs = real_out
        self.n_in, self.n_out = len(inputs), len(outputs)
        self.vr_in = (vr_t * self.n_in)(*[self.vars[n].valueReference for n in inputs])
        self.vr_out = (vr_t * self.n_out)(*[self.vars[n].valueReference for n in outputs])
        self.buf_in = (real * self.n_in)()
        self.buf_out = (real * self.n_out)()
        self.n_int = len(int_out)
        self.vr_int = (vr_t * self.n_int)(*[self.vars[n].valueReference for n in int_out])
        self.buf_int = (ctypes.c_int32 * self.n_int)()
        self.n_enum = len(enum_out)  # FMI 3 only
        self.vr_enum = (vr_t * self.n_enum)(*[self.vars[n].valueReference for n in enum_out])
        self.buf_enum = (ctypes.c_int64 * self.n_enum)()
        s = self.slave
        self.component = s.component
        if self.fmi3:
            self._set, self._get, self._step = s.fmi3SetFloat64, s.fmi3GetFloat64, s.fmi3DoStep
            self._get_int, self._get_enum = s.fmi3GetInt32, s.fmi3GetInt64
            self._flags = [ctypes.c_bool() for _ in range(3)] + [ctypes.c_double()]
            self._flag_refs = [ctypes.byref(f) for f in self._flags]
        else:
            self._set, self._get, self._step = s.fmi2SetReal, s.fmi2GetReal, s.fmi2DoStep
            self._get_int = s.fmi2GetInteger
        self.terminated = False

    def _log2(self, env: Any, name: bytes, status: int, category: bytes, message: bytes) -> None:
        self._keep(status, message)

    def _log3(self, env: Any, status: int, category: bytes, message: bytes) -> None:
        self._keep(status, message)

    def _keep(self, status: int, message: bytes) -> None:
        label = ("OK", "WARNING", "DISCARD", "ERROR", "FATAL", "PENDING")[min(status, 5)]
        self.messages.append(f"[{label}] {message.decode('utf-8', 'replace')}")
        del self.messages[:-20]

    def last_messages(self) -> str:
        """The FMU's last log lines (for error reports)."""
        return " | ".join(self.messages[-3:])

    def _set_start(self, start: dict[str, Any]) -> None:
        s = self.slave
        for name, value in start.items():
            v = self.vars[name]
            vr = [v.valueReference]
            if v.type in ("Real", "Float64"):
                (s.setFloat64 if self.fmi3 else s.setReal)(vr, [float(value)])
            elif v.type == "Enumeration" and self.fmi3:
                s.setInt64(vr, [int(value)])
            elif v.type in ("Integer", "Int32", "Enumeration"):
                (s.setInt32 if self.fmi3 else s.setInteger)(vr, [int(value)])
            elif v.type == "Boolean":
                s.setBoolean(vr, [bool(value)])
            elif v.type == "String":
                s.setString(vr, [str(value)])
            else:
                raise FmuError(f"FMU {self.path}: cannot set {name!r} of type {v.type}")

    def outputs(self) -> list[float]:
        """Current values of the outputs, in the order given at construction."""
        if self.fmi3:
            self._get(self.component, self.vr_out, self.n_out, self.buf_out, self.n_out)
        else:
            self._get(self.component, self.vr_out, self.n_out, self.buf_out)
        if not self.n_int and not self.n_enum:
            return self.buf_out[:]
        if self.n_int and self.fmi3:
            self._get_int(self.component, self.vr_int, self.n_int, self.buf_int, self.n_int)
        elif self.n_int:
            self._get_int(self.component, self.vr_int, self.n_int, self.buf_int)
        if self.n_enum:
            self._get_enum(self.component, self.vr_enum, self.n_enum, self.buf_enum, self.n_enum)
        bufs = {"r": self.buf_out, "i": self.buf_int, "e": self.buf_enum}
        return [float(bufs[kind][k]) for kind, k in self.out_order]

    def get(self, names: Sequence[str]) -> list[float]:
        """Values of some Real variables by name (slow path)."""
        vr = [self.vars[n].valueReference for n in names]
        return list(self.slave.getFloat64(vr) if self.fmi3 else self.slave.getReal(vr))

    def set_inputs(self, values: Sequence[float]) -> None:
        """Set all inputs (in the order given at construction)."""
        b = self.buf_in
        for i, v in enumerate(values):
            b[i] = v
        if self.fmi3:
            self._set(self.component, self.vr_in, self.n_in, b, self.n_in)
        else:
            self._set(self.component, self.vr_in, self.n_in, b)

    def step(self, t: float, h: float, values: Sequence[float]) -> list[float]:
        """Set the inputs, advance from t to t + h, return the outputs."""
        self.set_inputs(values)
        if self.fmi3:
            self._step(self.component, t, h, True, *self._flag_refs)
            if self._flags[1].value:
                raise FmuError(f"FMU {self.path}: terminateSimulation requested at t = {t}")
        else:
            self._step(self.component, t, h, 1)
        return self.outputs()

    def free(self) -> None:
        """Terminate and free the instance (safe to call twice); the loaded library stays for
        the process's next instance of this FMU."""
        if self.terminated:
            return
        self.terminated = True
        try:
            self.slave.terminate()
        except Exception:  # an instance in error state may refuse terminate; free anyway
            pass
        _release(self.slave, self.fmi3)
