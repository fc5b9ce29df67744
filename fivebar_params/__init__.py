"""The robot's one parameter set, read from ``fivebar.toml`` beside this file.

Everything that needs robot parameters (the plant FMU build, the controller
binding, the planner, co_sim) goes through :func:`load` so that the values are
typed once. Standard library only: the build runs it before the venv exists.
"""
from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, fields, asdict, replace
from pathlib import Path

from userinput import InputFileError, read_text, suggest

DEFAULT_FILE = Path(__file__).with_name("fivebar.toml")

# (section, key) -> (attribute, lower bound, strictly greater?)
_SCHEMA: dict[tuple[str, str], tuple[str, float, bool]] = {
    ("geometry", "d"): ("d", 0.0, True),
    ("geometry", "l1"): ("l1", 0.0, True),
    ("geometry", "l2"): ("l2", 0.0, True),
    ("inertia", "I1"): ("I1", 0.0, True),
    ("inertia", "m1"): ("m1", 0.0, False),
    ("inertia", "s1"): ("s1", 0.0, False),
    ("inertia", "m2"): ("m2", 0.0, False),
    ("inertia", "s2"): ("s2", 0.0, False),
    ("inertia", "I2"): ("I2", 0.0, False),
    ("inertia", "mp"): ("mp", 0.0, False),
    ("friction", "fv"): ("fv", 0.0, False),
    ("friction", "fc"): ("fc", 0.0, False),
    ("friction", "v_smooth"): ("v_smooth", 0.0, True),
    ("drive", "tau_max"): ("tau_max", 0.0, True),
    ("gravity", "g"): ("g", 0.0, False),
    ("gravity", "tilt"): ("tilt", -math.inf, False),
}


class ParamsError(ValueError):
    """A parameter file or value that cannot describe a robot."""


@dataclass(frozen=True)
class Params:
    """Five-bar parameters in SI units (see fivebar.toml for meanings)."""

    d: float
    l1: float
    l2: float
    I1: float
    m1: float
    s1: float
    m2: float
    s2: float
    I2: float
    mp: float
    fv: float
    fc: float
    v_smooth: float
    tau_max: float
    g: float
    tilt: float
    working_mode: tuple[int, int]

    def with_changes(self, **changes: float) -> "Params":
        """A copy with some values replaced, validated."""
        p = replace(self, **changes)
        _validate(p, "with_changes()")
        return p

    def as_dict(self) -> dict:
        return asdict(self)


def _validate(p: Params, origin: str) -> None:
    for (section, key), (attr, low, strict) in _SCHEMA.items():
        v = getattr(p, attr)
        if not isinstance(v, (int, float)) or isinstance(v, bool) or not math.isfinite(v):
            raise ParamsError(f"{origin}: [{section}] {key} = {v!r} is not a finite number")
        if (strict and v <= low) or (not strict and v < low):
            rel = ">" if strict else ">="
            raise ParamsError(f"{origin}: [{section}] {key} = {v!r} must be {rel} {low}")
    if len(p.working_mode) != 2 or any(w not in (1, -1) for w in p.working_mode):
        raise ParamsError(f"{origin}: [modes] working_mode = {p.working_mode!r} must be two of +1/-1")
    if p.s2 > p.l2:
        raise ParamsError(f"{origin}: [inertia] s2 = {p.s2} exceeds l2 = {p.l2}")


def load(path: str | Path | None = None) -> Params:
    """Read and validate a parameter file (default: the reference set)."""
    path = Path(path) if path is not None else DEFAULT_FILE
    try:
        raw = tomllib.loads(read_text(path, "parameter file"))
    except InputFileError as e:
        raise ParamsError(str(e)) from None
    except tomllib.TOMLDecodeError as e:
        raise ParamsError(f"{path}: not valid TOML: {e}") from None
    known_sections = {s for s, _ in _SCHEMA} | {"modes"}
    for section, table in raw.items():
        if section not in known_sections or not isinstance(table, dict):
            raise ParamsError(f"{path}: unknown section [{section}]{suggest(section, known_sections)}")
        for key in table:
            if (section, key) not in _SCHEMA and (section, key) != ("modes", "working_mode"):
                known = [k for s_, k in _SCHEMA if s_ == section] + (["working_mode"] if section == "modes" else [])
                raise ParamsError(f"{path}: unknown key [{section}] {key}{suggest(key, known)}")
    values: dict = {}
    for (section, key), (attr, _, _) in _SCHEMA.items():
        try:
            values[attr] = raw[section][key]
        except KeyError:
            raise ParamsError(f"{path}: missing key [{section}] {key}") from None
    try:
        values["working_mode"] = tuple(raw["modes"]["working_mode"])
    except (KeyError, TypeError):
        raise ParamsError(f"{path}: missing key [modes] working_mode") from None
    p = Params(**values)
    _validate(p, str(path))
    return p


def c_header(p: Params, source: str) -> str:
    """The parameter set as a C header of #defines (generated, never edited)."""
    lines = [
        f"/* Generated from {source} by fivebar_params: do not edit. */",
        "#ifndef FIVEBAR_PARAMS_DEFAULT_H",
        "#define FIVEBAR_PARAMS_DEFAULT_H",
    ]
    for f in fields(Params):
        if f.name == "working_mode":
            continue
        lines.append(f"#define FB_DEFAULT_{f.name.upper()} ({getattr(p, f.name)!r})")
    lines.append(f"#define FB_DEFAULT_WORKING_MODE_1 ({p.working_mode[0]})")
    lines.append(f"#define FB_DEFAULT_WORKING_MODE_2 ({p.working_mode[1]})")
    lines.append("#endif")
    return "\n".join(lines) + "\n"
