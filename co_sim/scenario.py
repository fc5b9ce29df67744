"""Scenario files (TOML): what one co-simulation run is made of.

A scenario names the trajectory, the controller variant and its gains, the
controller's model errors, the sensor/actuator models and the success bounds.
Everything is validated here, before any simulation: an unknown key, a missing
trajectory, a wrong unit or an out-of-range value raises ScenarioError naming
the key and the file.

Quantities may be written as plain numbers in the key's SI unit, or as a
string "<number> <unit>" (e.g. period = "1 ms", noise = "0.01 deg",
inertia = "20 %"); a unit of the wrong kind is an error.
"""
from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from userinput import InputFileError, read_text, suggest

REPO_ROOT = Path(__file__).resolve().parent.parent
TRAJECTORY_DIR = REPO_ROOT / "build" / "trajectories"

# unit text -> factor to SI, per kind of quantity
UNITS: dict[str, dict[str, float]] = {
    "time": {"s": 1.0, "ms": 1e-3, "us": 1e-6},
    "angle": {"rad": 1.0, "mrad": 1e-3, "urad": 1e-6, "deg": math.pi / 180},
    "rate": {"rad/s": 1.0, "1/s": 1.0, "Hz": 2 * math.pi},
    "torque": {"N.m": 1.0, "Nm": 1.0, "N m": 1.0, "mN.m": 1e-3},
    "length_mm": {"mm": 1.0, "m": 1e3, "um": 1e-3},
    "ratio": {"": 1.0, "%": 1e-2},
}


class ScenarioError(ValueError):
    """A scenario file that cannot describe a run; the message names the key."""


@dataclass(frozen=True)
class Field:
    kind: str                 # "float", "int", "str", "bool"
    default: Any = None       # None: required (unless optional)
    unit: str = "ratio"       # key of UNITS for floats
    lo: float = -math.inf
    hi: float = math.inf
    lo_open: bool = False     # lo excluded
    choices: tuple = ()
    optional: bool = False    # may be absent with no default


F = Field
# section -> key -> Field. Top-level keys "name" and "description" are free text.
SCHEMA: dict[str, dict[str, Field]] = {
    "trajectory": {
        "variant": F("str", optional=True, choices=("naive", "criterion", "robust")),
        "file": F("str", optional=True),
    },
    "controller": {
        "variant": F("str", choices=("full", "multimodel", "simplified")),
        "implementation": F("str", "binding", choices=("binding", "fmu")),
        "wn": F("float", 60.0, "rate", 0.0, 1e4, lo_open=True),
        "zeta": F("float", 1.0, "ratio", 0.0, 10.0, lo_open=True),
        "kappa_on": F("float", 0.25, "ratio", 0.0, 1.0),
        "kappa_off": F("float", 0.2, "ratio", 0.0, 1.0),
        "blend": F("bool", True),  # smooth blend of the models between the thresholds
        "ff_advance": F("float", 0.0, "time", 0.0, 0.1),  # feedforward read at t + ff_advance
        "following_error_max": F("float", 0.1, "angle", 0.0, 10.0, lo_open=True),  # fault 5
    },
    "plant": {
        "fmi_version": F("int", 2, choices=(2, 3)),
        "params": F("str", optional=True),
        "rtol": F("float", optional=True, lo=1e-14, hi=1e-2),  # IDA tolerances (default: the FMU's)
        "atol": F("float", optional=True, lo=1e-16, hi=1e-2),
    },
    "model_error": {  # signed relative errors of the controller's model vs the plant
        "inertia": F("float", 0.0, "ratio", -0.9, 10.0),
        "payload": F("float", 0.0, "ratio", -1.0, 10.0),
        "friction": F("float", 0.0, "ratio", -1.0, 10.0),
    },
    "sensor": {
        "encoder_counts": F("int", 0, lo=0, hi=2**32),   # per revolution; 0 = ideal
        "delay_steps": F("int", 1, lo=0, hi=100),        # samples between measure and torque
        "noise_std": F("float", 0.0, "angle", 0.0, 0.1),  # on q, rad
        "seed": F("int", 0, lo=0, hi=2**63),
        "velocity": F("str", "difference", choices=("plant", "difference")),
    },
    "actuator": {
        "tau_max": F("float", optional=True, unit="torque", lo=0.0, hi=1e3, lo_open=True),
    },
    "simulation": {
        "period": F("float", 1e-3, "time", 1e-6, 0.1),
        "settle_time": F("float", 0.2, "time", 0.0, 100.0),
    },
    "bounds": {
        "max_tracking_error_mm": F("float", 2.0, "length_mm", 0.0, 1e3, lo_open=True),
        "final_error_mm": F("float", 1.0, "length_mm", 0.0, 1e3, lo_open=True),
    },
    "estimator": {  # assembly-mode estimator and failed-crossing supervision (controller)
        "enabled": F("bool", False),
        "window": F("int", 20, lo=4, hi=200),                  # samples
        "decide_llr": F("float", 9.2, "ratio", 0.0, 1e6, lo_open=True),
        "kappa_band": F("float", 0.15, "ratio", 0.0, 1.0, lo_open=True),
        "ref_margin": F("float", 0.05, "ratio", 0.0, 1.0),
        "reaction": F("str", "stop", choices=("stop", "hold")),
        "passive_sensor": F("bool", False),  # phi1 measured: the mode is read, not inferred
        "applied_torque": F("bool", False),  # the drives' measured torque (plant tauActed) feeds the estimator
        "fit_extra": F("int", 2, choices=(0, 1, 2, 3)),  # 1 gain, 2 constant accel., 3 calibrated offset
        "certain_kappa": F("float", 0.02, "ratio", 0.0, 1.0, lo_open=True),  # certainty bound floor
        "certain_margin": F("float", 0.05, "ratio", 0.0, 1.0),  # ref past 0, mode certain: fault 12
        "certain_horizon": F("float", 0.05, "time", 0.0, 10.0),  # ... unless |kappa| gets to 0 within
        "confirm": F("int", 3, lo=1, hi=200),  # decisive windows of one sign that decide
        "decision": F("str", "window", choices=("window", "sequential")),  # fit grows from the band exit
    },
    "montecarlo": {  # half-widths of the uniform draws of model_error
        "samples": F("int", 200, lo=1, hi=10**6),
        "seed": F("int", 1, lo=0, hi=2**63),
        "inertia": F("float", 0.3, "ratio", 0.0, 0.9),
        "payload": F("float", 0.3, "ratio", 0.0, 1.0),
        "friction": F("float", 0.5, "ratio", 0.0, 1.0),
    },
}


@dataclass(frozen=True)
class ModelError:
    inertia: float = 0.0
    payload: float = 0.0
    friction: float = 0.0


@dataclass(frozen=True)
class Scenario:
    """A validated scenario. Sections are plain dicts of SI values."""

    name: str
    source: str
    trajectory_file: Path
    trajectory_name: str
    controller: dict[str, Any]
    plant: dict[str, Any]
    model_error: ModelError
    sensor: dict[str, Any]
    actuator: dict[str, Any]
    simulation: dict[str, Any]
    bounds: dict[str, Any]
    montecarlo: dict[str, Any]
    description: str = ""
    raw: dict = field(default_factory=dict, compare=False, repr=False)
    estimator: dict[str, Any] = field(default_factory=lambda: {
        k: f.default for k, f in SCHEMA["estimator"].items()})
    disturbances: tuple["Disturbance", ...] = ()

    def with_model_error(self, err: ModelError) -> "Scenario":
        """The same scenario with other model errors (Monte Carlo samples)."""
        return replace(self, model_error=err)

    def with_changes(self, section: str, **values: Any) -> "Scenario":
        """The same scenario with some keys of one section replaced, validated."""
        where = f"{self.source} (override)"
        new = dict(getattr(self, section))
        for key, v in values.items():
            if key not in SCHEMA[section]:
                raise ScenarioError(f"{where}: unknown key [{section}] {key}")
            new[key] = _convert(v, SCHEMA[section][key], f"[{section}] {key}", where)
        s = replace(self, **{section: new})
        _check_consistency(s, where)
        return s


def _convert(v: Any, f: Field, name: str, where: str) -> Any:
    if f.kind == "str":
        if not isinstance(v, str):
            raise ScenarioError(f"{where}: {name} = {v!r} must be a string")
        if f.choices and v not in f.choices:
            raise ScenarioError(f"{where}: {name} = {v!r} must be one of {', '.join(f.choices)}")
        return v
    if f.kind == "bool":
        if not isinstance(v, bool):
            raise ScenarioError(f"{where}: {name} = {v!r} must be true or false")
        return v
    if isinstance(v, bool):
        raise ScenarioError(f"{where}: {name} = {v!r} must be a number")
    if f.kind == "int":
        if not isinstance(v, int):
            raise ScenarioError(f"{where}: {name} = {v!r} must be an integer")
        x: float = v
    else:
        x = _quantity(v, f.unit, name, where)
    if f.choices and x not in f.choices:
        raise ScenarioError(f"{where}: {name} = {v!r} must be one of {f.choices}")
    if not math.isfinite(x) or x < f.lo or x > f.hi or (f.lo_open and x == f.lo):
        lo = "(" if f.lo_open else "["
        raise ScenarioError(f"{where}: {name} = {v!r} is out of range {lo}{f.lo}, {f.hi}]")
    return x


def _quantity(v: Any, unit_kind: str, name: str, where: str) -> float:
    units = UNITS[unit_kind]
    if isinstance(v, (int, float)):
        return float(v)
    if not isinstance(v, str):
        raise ScenarioError(f"{where}: {name} = {v!r} must be a number or '<number> <unit>'")
    text = v.strip()
    num, _, unit = text.partition(" ")
    if unit == "" and text.endswith("%"):
        num, unit = text[:-1], "%"
    try:
        x = float(num)
    except ValueError:
        raise ScenarioError(f"{where}: {name} = {v!r} is not '<number> <unit>'") from None
    unit = unit.strip()
    if unit not in units:
        allowed = ", ".join(repr(u) for u in units if u)
        raise ScenarioError(f"{where}: {name} = {v!r}: unit {unit!r} is wrong here, use one of {allowed}")
    return x * units[unit]


# Plant inputs a scenario can script over time ([[disturbance]] tables): the plant FMU's
# external force at C, and a factor on the torque that reaches one drive (0 = it loses torque).
DISTURBANCE_INPUTS = ("fext.x", "fext.y", "torque_scale[1]", "torque_scale[2]")
DISTURBANCE_SCHEMA: dict[str, Field] = {
    "input": F("str", choices=DISTURBANCE_INPUTS),
    "value": F("float", unit="ratio", lo=-1e4, hi=1e4),        # N for fext, factor for torque_scale
    "start": F("float", unit="time", lo=-100.0, hi=100.0),     # s, from 'relative_to'
    "duration": F("float", unit="time", lo=0.0, hi=100.0, lo_open=True),
    "relative_to": F("str", "start", choices=("start", "crossing")),  # crossing: the planned instant
}


@dataclass(frozen=True)
class Disturbance:
    """One scripted plant input: input = value over [start, start + duration), else neutral."""

    input: str
    value: float
    start: float
    duration: float
    relative_to: str = "start"


def _disturbances(raw: Any, where: str) -> tuple[Disturbance, ...]:
    if not isinstance(raw, list) or not all(isinstance(d, dict) for d in raw):
        raise ScenarioError(f"{where}: disturbance must be an array of tables [[disturbance]]")
    out = []
    for i, d in enumerate(raw, start=1):
        name = f"[[disturbance]] #{i}"
        for key in d:
            if key not in DISTURBANCE_SCHEMA:
                raise ScenarioError(f"{where}: unknown key {name} {key} "
                                    f"(known: {', '.join(DISTURBANCE_SCHEMA)})")
        vals = {}
        for key, f in DISTURBANCE_SCHEMA.items():
            if key in d:
                vals[key] = _convert(d[key], f, f"{name} {key}", where)
            elif f.default is not None:
                vals[key] = f.default
            else:
                raise ScenarioError(f"{where}: missing key {name} {key}")
        out.append(Disturbance(**vals))
    return tuple(out)


def _check_consistency(s: Scenario, where: str) -> None:
    c = s.controller
    if c["kappa_off"] > c["kappa_on"]:
        raise ScenarioError(f"{where}: [controller] kappa_off = {c['kappa_off']} must not exceed "
                            f"kappa_on = {c['kappa_on']} (hysteresis band)")


def parse(raw: dict, where: str, base_dir: Path | None = None, check_files: bool = True) -> Scenario:
    """Validate a scenario given as a dict (as read from TOML)."""
    base_dir = base_dir or REPO_ROOT
    for key, value in raw.items():
        if key in ("name", "description"):
            if not isinstance(value, str):
                raise ScenarioError(f"{where}: {key} = {value!r} must be a string")
        elif key == "disturbance":
            continue  # an array of tables, checked by _disturbances
        elif key not in SCHEMA:
            raise ScenarioError(f"{where}: unknown key {key!r}{suggest(key, SCHEMA)} "
                                f"(sections: {', '.join(SCHEMA)})")
        elif not isinstance(value, dict):
            raise ScenarioError(f"{where}: {key} must be a table [{key}]")
    sections: dict[str, dict[str, Any]] = {}
    for section, fields_ in SCHEMA.items():
        table = raw.get(section, {})
        for key in table:
            if key not in fields_:
                raise ScenarioError(f"{where}: unknown key [{section}] {key}{suggest(key, fields_)} "
                                    f"(known: {', '.join(fields_)})")
        out: dict[str, Any] = {}
        for key, f in fields_.items():
            if key in table:
                out[key] = _convert(table[key], f, f"[{section}] {key}", where)
            elif f.default is not None:
                out[key] = f.default
            elif f.optional:
                out[key] = None
            else:
                raise ScenarioError(f"{where}: missing key [{section}] {key}")
        sections[section] = out

    traj = sections.pop("trajectory")
    if (traj["variant"] is None) == (traj["file"] is None):
        raise ScenarioError(f"{where}: [trajectory] needs exactly one of 'variant' (planner output "
                            f"in build/trajectories/) or 'file'")
    if traj["file"] is not None:
        tfile = Path(traj["file"])
        tfile = tfile if tfile.is_absolute() else (base_dir / tfile)
        tname = tfile.stem
    else:
        tfile = TRAJECTORY_DIR / f"{traj['variant']}.csv"
        tname = traj["variant"]
    if check_files and not tfile.is_file():
        hint = " (run `make trajectories-default`)" if traj["variant"] else ""
        why = "is not a regular file" if tfile.exists() else f"does not exist{hint}"
        raise ScenarioError(f"{where}: [trajectory] file {str(tfile)!r} {why}")
    if sections["plant"]["params"] is not None:
        pfile = Path(sections["plant"]["params"])
        pfile = pfile if pfile.is_absolute() else base_dir / pfile
        if check_files and not pfile.is_file():
            why = "is not a regular file" if pfile.exists() else "does not exist"
            raise ScenarioError(f"{where}: [plant] params file {str(pfile)!r} {why}")
        sections["plant"]["params"] = str(pfile)
    me = sections.pop("model_error")
    s = Scenario(name=raw.get("name", Path(where).stem), source=where, trajectory_file=tfile,
                 trajectory_name=tname, model_error=ModelError(**me),
                 description=raw.get("description", ""), raw=raw,
                 disturbances=_disturbances(raw.get("disturbance", []), where), **sections)
    _check_consistency(s, where)
    return s


def load(path: str | Path, check_files: bool = True) -> Scenario:
    """Read and validate a scenario file; ScenarioError names the bad key."""
    path = Path(path)
    try:
        raw = tomllib.loads(read_text(path, "scenario file"))
    except InputFileError as e:
        raise ScenarioError(str(e)) from None
    except tomllib.TOMLDecodeError as e:
        raise ScenarioError(f"{path}: not valid TOML: {e}") from None
    return parse(raw, str(path), base_dir=path.resolve().parent, check_files=check_files)
