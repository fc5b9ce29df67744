"""Planner settings: one TOML file (default ``planner.toml`` beside this file).

Every key is checked: an unknown key, a missing one, or a value out of range is
an error naming the key, the value and the file.
"""
from __future__ import annotations

import math
import tomllib
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import Any

from userinput import InputFileError, read_text, suggest

DEFAULT_FILE = Path(__file__).with_name("planner.toml")


class ConfigError(ValueError):
    """A planner configuration that cannot be used."""


@dataclass(frozen=True)
class PlannerConfig:
    """Planner settings in SI units (meanings in planner.toml)."""

    start: tuple[float, float]
    end: tuple[float, float]
    via: tuple[tuple[float, float, float], ...]   # (s, x, y): pass through (x, y) at s = t/T
    crossings: tuple[float, ...]                  # s = t_c/T of each kappa = 0 crossing
    duration: float
    free_duration: bool
    duration_min: float
    duration_max: float
    objective: str                                # "effort" or "time"
    degree: int
    n_ctrl: int
    n_samples: int
    tau_max: float                                # 0 = the robot's drive limit (fivebar.toml)
    qd_max: float
    type1_min: float
    elbow_gap_min: float
    cross_speed_min: float
    kappa_rate_min: float
    kappa_band: float
    tau_deg_max: float
    band_criterion_tol: float
    band_weight: float
    max_iter: int
    tol: float
    max_band_rounds: int
    kappa_margin: float                           # workspace map: |kappa| kept by a non-crossing robot

    def __post_init__(self) -> None:
        # sequences as tuples: the config is hashable (the planner caches its NLP on it)
        for name in ("start", "end", "crossings"):
            object.__setattr__(self, name, tuple(getattr(self, name)))
        object.__setattr__(self, "via", tuple(tuple(v) for v in self.via))

    def with_changes(self, **changes: Any) -> "PlannerConfig":
        """A copy with some values replaced, validated."""
        c = replace(self, **changes)
        _validate(c, "with_changes()")
        return c

    def as_dict(self) -> dict:
        return asdict(self)


# (section, key) -> attribute
_KEYS: dict[tuple[str, str], str] = {
    ("endpoints", "start"): "start",
    ("endpoints", "end"): "end",
    ("endpoints", "via"): "via",
    ("timing", "crossings"): "crossings",
    ("timing", "duration"): "duration",
    ("timing", "free_duration"): "free_duration",
    ("timing", "duration_min"): "duration_min",
    ("timing", "duration_max"): "duration_max",
    ("objective", "kind"): "objective",
    ("spline", "degree"): "degree",
    ("spline", "n_ctrl"): "n_ctrl",
    ("spline", "n_samples"): "n_samples",
    ("limits", "tau_max"): "tau_max",
    ("limits", "qd_max"): "qd_max",
    ("limits", "type1_min"): "type1_min",
    ("limits", "elbow_gap_min"): "elbow_gap_min",
    ("limits", "cross_speed_min"): "cross_speed_min",
    ("limits", "kappa_rate_min"): "kappa_rate_min",
    ("robust", "kappa_band"): "kappa_band",
    ("robust", "tau_deg_max"): "tau_deg_max",
    ("robust", "band_criterion_tol"): "band_criterion_tol",
    ("robust", "band_weight"): "band_weight",
    ("solver", "max_iter"): "max_iter",
    ("solver", "tol"): "tol",
    ("solver", "max_band_rounds"): "max_band_rounds",
    ("workspace", "kappa_margin"): "kappa_margin",
}


def _num(v: Any, name: str, origin: str, low: float = -math.inf, strict: bool = False) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise ConfigError(f"{origin}: {name} = {v!r} is not a finite number")
    if v < low or (strict and v == low):
        raise ConfigError(f"{origin}: {name} = {v!r} must be {'>' if strict else '>='} {low}")
    return float(v)


def _validate(c: PlannerConfig, origin: str) -> None:
    for name in ("start", "end"):
        pt = getattr(c, name)
        if len(pt) != 2:
            raise ConfigError(f"{origin}: endpoints.{name} = {pt!r} must be [x, y]")
        for v in pt:
            _num(v, f"endpoints.{name}", origin)
    for v in c.via:
        if len(v) != 3:
            raise ConfigError(f"{origin}: endpoints.via entry {v!r} must be [s, x, y]")
        for x in v:
            _num(x, "endpoints.via", origin)
        if not 0.0 < v[0] < 1.0:
            raise ConfigError(f"{origin}: endpoints.via s = {v[0]!r} must be in (0, 1)")
    if not c.crossings:
        raise ConfigError(f"{origin}: timing.crossings is empty: at least one crossing")
    prev = 0.0
    for s in c.crossings:
        _num(s, "timing.crossings", origin)
        if not prev < s < 1.0:
            raise ConfigError(f"{origin}: timing.crossings = {list(c.crossings)!r} must be "
                              "increasing and inside (0, 1)")
        prev = s
    _num(c.duration, "timing.duration", origin, 0.0, True)
    _num(c.duration_min, "timing.duration_min", origin, 0.0, True)
    _num(c.duration_max, "timing.duration_max", origin, c.duration_min, True)
    if not isinstance(c.free_duration, bool):
        raise ConfigError(f"{origin}: timing.free_duration = {c.free_duration!r} must be true/false")
    if c.free_duration and not c.duration_min <= c.duration <= c.duration_max:
        raise ConfigError(f"{origin}: timing.duration = {c.duration} (initial guess) must lie in "
                          f"[duration_min, duration_max] = [{c.duration_min}, {c.duration_max}]")
    if c.objective not in ("effort", "time"):
        raise ConfigError(f"{origin}: objective.kind = {c.objective!r} must be 'effort' or 'time'")
    if c.objective == "time" and not c.free_duration:
        raise ConfigError(f"{origin}: objective.kind = 'time' needs timing.free_duration = true")
    for name, low in (("degree", 3), ("n_ctrl", 8), ("n_samples", 20), ("max_iter", 1),
                      ("max_band_rounds", 1)):
        v = getattr(c, name)
        if isinstance(v, bool) or not isinstance(v, int) or v < low:
            raise ConfigError(f"{origin}: {name} = {v!r} must be an integer >= {low}")
    if c.n_ctrl < c.degree + 7:
        raise ConfigError(f"{origin}: spline.n_ctrl = {c.n_ctrl} must be >= degree + 7 = "
                          f"{c.degree + 7} (6 control points are fixed by rest-to-rest)")
    _num(c.tau_max, "limits.tau_max", origin, 0.0)
    for name in ("qd_max", "tol"):
        _num(getattr(c, name), name, origin, 0.0, True)
    for name in ("type1_min", "elbow_gap_min", "cross_speed_min", "kappa_rate_min",
                 "tau_deg_max", "band_criterion_tol", "band_weight"):
        _num(getattr(c, name), name, origin, 0.0)
    _num(c.kappa_band, "robust.kappa_band", origin, 0.0, True)
    if c.kappa_band >= 1.0:
        raise ConfigError(f"{origin}: robust.kappa_band = {c.kappa_band} must be < 1")
    _num(c.kappa_margin, "workspace.kappa_margin", origin, 0.0)
    if c.kappa_margin >= 1.0:
        raise ConfigError(f"{origin}: workspace.kappa_margin = {c.kappa_margin} must be < 1")
    if c.type1_min >= 1.0:
        raise ConfigError(f"{origin}: limits.type1_min = {c.type1_min} must be < 1")


def load(path: str | Path | None = None, **overrides: Any) -> PlannerConfig:
    """Read and validate a planner config (default: the shipped planner.toml)."""
    path = Path(path) if path is not None else DEFAULT_FILE
    try:
        raw = tomllib.loads(read_text(path, "planner config"))
    except InputFileError as e:
        raise ConfigError(str(e)) from None
    except tomllib.TOMLDecodeError as e:
        raise ConfigError(f"{path}: not valid TOML: {e}") from None
    sections = {s for s, _ in _KEYS}
    for section, table in raw.items():
        if section not in sections or not isinstance(table, dict):
            raise ConfigError(f"{path}: unknown section [{section}]{suggest(section, sections)}")
        for key in table:
            if (section, key) not in _KEYS:
                raise ConfigError(f"{path}: unknown key [{section}] {key}"
                                  f"{suggest(key, [k for s_, k in _KEYS if s_ == section])}")
    values: dict[str, Any] = {}
    for (section, key), attr in _KEYS.items():
        try:
            values[attr] = raw[section][key]
        except KeyError:
            raise ConfigError(f"{path}: missing key [{section}] {key}") from None
    try:
        values["start"] = tuple(values["start"])
        values["end"] = tuple(values["end"])
        values["via"] = tuple(tuple(v) for v in values["via"])
        values["crossings"] = tuple(values["crossings"])
    except TypeError as e:
        raise ConfigError(f"{path}: endpoints/crossings must be arrays: {e}") from None
    values.update(overrides)
    c = PlannerConfig(**values)
    _validate(c, str(path))
    return c
