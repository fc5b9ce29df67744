"""ctypes binding of the controller library (build/lib/libfivebar_controller.so).

Mirrors controller/include/fivebar_controller.h: the models (kinematics, full
and simplified inverse dynamics, crossing criterion), the trajectory object
and the controller step. Errors from C come back as :class:`ControllerError`
carrying the library's message. The library path can be overridden with the
environment variable ``FIVEBAR_CONTROLLER_LIB``.

Typical use::

    from controller.binding import Config, Trajectory, Controller
    cfg = Config.default().with_gains(wn=60.0, zeta=1.0)
    traj = Trajectory.load("traj.csv", cfg.model)
    ctrl = Controller(cfg, traj)
    out = ctrl.step(t, q_meas, qd_meas)   # out.tau, out.tau_demand, out.fault, ...
"""
from __future__ import annotations

import ctypes as C
import os
from dataclasses import dataclass, fields, replace
from pathlib import Path
from typing import Sequence

import numpy as np

import fivebar_params
from fivebar_params import Params

REPO = Path(__file__).resolve().parent.parent
LIB_PATH = Path(os.environ.get("FIVEBAR_CONTROLLER_LIB",
                               REPO / "build" / "lib" / "libfivebar_controller.so"))
TRAJ_COLUMNS = ("t", "x", "y", "xd", "yd", "xdd", "ydd", "q1", "q2", "qd1", "qd2",
                "qdd1", "qdd2", "kappa")
MSG_LEN = 256

VARIANTS = {"full": 0, "simplified": 1, "multimodel": 2}
MODELS = {-1: "none", 0: "full", 1: "simplified", 2: "blend"}  # fbc_model


class ControllerError(RuntimeError):
    """An error reported by the controller library (message from C)."""


# --- C structures (must match the header field by field) -----------------------
D2 = C.c_double * 2
I2 = C.c_int * 2
D4 = C.c_double * 4


class FbParams(C.Structure):
    _fields_ = [(n, C.c_double) for n in ("d", "l1", "l2", "I1", "m1", "s1", "m2", "s2", "I2",
                                         "mp", "fv", "fc", "v_smooth", "tau_max", "g", "tilt")]
    _fields_ += [("working_mode", I2)]


class FbcModeConfig(C.Structure):
    _fields_ = [("window", C.c_int), ("sigma_q", C.c_double), ("decide_llr", C.c_double),
                ("kappa_band", C.c_double), ("delay_steps", C.c_int), ("fit_extra", C.c_int),
                ("confirm", C.c_int), ("certain_kappa", C.c_double),
                ("applied_torque", C.c_int), ("decision", C.c_int)]


class FbcModeOutput(C.Structure):
    _fields_ = [("mode", C.c_int), ("confidence", C.c_double), ("state", C.c_int),
                ("llr", C.c_double), ("rss", D2), ("abs_kappa", C.c_double),
                ("contradictions", C.c_ulong), ("certain", C.c_int), ("tau_offset", D2)]


REACTIONS = {"stop": 0, "hold": 1}           # fbc_reaction
DECISIONS = {"window": 0, "sequential": 1}   # fbc_mode_decision (mode.decision: a name or its code)
CROSSING_STATES = {0: "approaching", 1: "in band", 2: "crossed", 3: "returned"}
MODE_FIELDS = ("window", "sigma_q", "decide_llr", "kappa_band", "delay_steps", "fit_extra",
               "confirm", "certain_kappa", "applied_torque", "decision")


class FbcConfig(C.Structure):
    _fields_ = [("model", FbParams), ("variant", C.c_int), ("kp", D2), ("kd", D2),
                ("kappa_on", C.c_double), ("kappa_off", C.c_double), ("blend", C.c_int),
                ("tau_max", D2), ("q_min", D2), ("q_max", D2), ("qd_max", D2),
                ("following_error_max", C.c_double), ("type1_min", C.c_double),
                ("b1b2_min", C.c_double), ("traj_tol", C.c_double), ("ff_advance", C.c_double),
                ("stale_steps", C.c_int), ("stale_qd_ref_min", C.c_double),
                ("mode_estimator", C.c_int), ("mode", FbcModeConfig),
                ("mode_ref_margin", C.c_double), ("failed_crossing_reaction", C.c_int),
                ("passive_sensor", C.c_int), ("mode_certain_margin", C.c_double),
                ("mode_certain_horizon", C.c_double)]


class FbcOutput(C.Structure):
    _fields_ = [("tau", D2), ("tau_demand", D2), ("q_ref", D2), ("qd_ref", D2),
                ("qdd_ref", D2), ("x_ref", C.c_double), ("y_ref", C.c_double),
                ("kappa_ref", C.c_double), ("x", C.c_double), ("y", C.c_double),
                ("kappa", C.c_double), ("error", D2), ("active_model", C.c_int),
                ("blend_weight", C.c_double), ("saturated", I2),
                ("saturation_count", C.c_ulong * 2), ("steps", C.c_ulong),
                ("fault", C.c_int), ("fault_message", C.c_char_p),
                ("mode_est", C.c_int), ("mode_conf", C.c_double), ("crossing_state", C.c_int),
                ("mode_sensor", C.c_int), ("mode_disagreements", C.c_ulong),
                ("holding", C.c_int), ("mode_llr", C.c_double)]


class FbcReference(C.Structure):
    _fields_ = [("q", D2), ("qd", D2), ("qdd", D2)] + [
        (n, C.c_double) for n in ("x", "y", "xd", "yd", "xdd", "ydd", "kappa")]


_lib: C.CDLL | None = None


def lib() -> C.CDLL:
    """The loaded library, with argument types declared (loaded on first use)."""
    global _lib
    if _lib is not None:
        return _lib
    if not LIB_PATH.exists():
        raise ControllerError(f"controller library {LIB_PATH} not found: run `make build`")
    L = C.CDLL(str(LIB_PATH))
    P, cp, sz = C.POINTER, C.c_char_p, C.c_size_t
    dp = P(C.c_double)
    sig = {
        "fb_dgm": (C.c_int, [P(FbParams), dp, C.c_int, dp, dp]),
        "fb_igm": (C.c_int, [P(FbParams), dp, P(C.c_int), dp, dp]),
        "fb_params_check": (C.c_int, [P(FbParams), cp, sz]),
        "fb_status_text": (cp, [C.c_int]),
        "fbc_state_from_joints": (C.c_int, [P(FbParams), dp, dp, dp, C.c_int, dp, dp, dp]),
        "fbc_state_from_cartesian": (C.c_int, [P(FbParams), dp, dp, dp, P(C.c_int), dp, dp, dp]),
        "fbc_first_order": (None, [P(FbParams), dp, dp, dp]),
        "fbc_singular_direction": (None, [dp, dp]),
        "fbc_type1_clearance": (C.c_double, [dp]),
        "fbc_b1b2_distance": (C.c_double, [P(FbParams), dp]),
        "fbc_null_vector": (None, [P(FbParams), dp, dp]),
        "fbc_criterion": (C.c_double, [P(FbParams), dp, dp, dp]),
        "fbc_tau_full": (C.c_int, [P(FbParams), dp, dp, dp, dp]),
        "fbc_tau_simplified": (None, [P(FbParams), dp, dp, dp, dp]),
        "fbc_forward_dynamics": (C.c_int, [P(FbParams), dp, dp, dp, dp, dp]),
        "fbc_trajectory_load": (C.c_void_p, [cp, P(FbParams), C.c_double, cp, sz]),
        "fbc_trajectory_parse": (C.c_void_p, [cp, cp, P(FbParams), C.c_double, cp, sz]),
        "fbc_trajectory_from_rows": (C.c_void_p, [dp, sz, P(FbParams), C.c_double, cp, sz]),
        "fbc_trajectory_free": (None, [C.c_void_p]),
        "fbc_trajectory_length": (sz, [C.c_void_p]),
        "fbc_trajectory_period": (C.c_double, [C.c_void_p]),
        "fbc_trajectory_span": (None, [C.c_void_p, dp, dp]),
        "fbc_trajectory_row": (C.c_int, [C.c_void_p, sz, dp]),
        "fbc_trajectory_meta": (cp, [C.c_void_p, cp]),
        "fbc_trajectory_eval": (C.c_int, [C.c_void_p, C.c_double, P(FbcReference)]),
        "fbc_config_default": (FbcConfig, []),
        "fbc_config_set_gains": (C.c_int, [P(FbcConfig), C.c_double, C.c_double, cp, sz]),
        "fbc_config_check": (C.c_int, [P(FbcConfig), cp, sz]),
        "fbc_create": (C.c_void_p, [P(FbcConfig), C.c_void_p, cp, sz]),
        "fbc_destroy": (None, [C.c_void_p]),
        "fbc_reset": (None, [C.c_void_p]),
        "fbc_step": (C.c_int, [C.c_void_p, C.c_double, dp, dp, P(FbcOutput)]),
        "fbc_fault_code": (C.c_int, [C.c_void_p]),
        "fbc_fault_message": (cp, [C.c_void_p]),
        "fbc_fault_name": (cp, [C.c_int]),
        "fbc_set_passive_angle": (None, [C.c_void_p, C.c_double]),
        "fbc_set_applied_torque": (None, [C.c_void_p, D2]),
        "fbc_mode_config_default": (FbcModeConfig, []),
        "fbc_mode_config_check": (C.c_int, [P(FbcModeConfig), cp, sz]),
        "fbc_mode_estimator_size": (sz, []),
        "fbc_mode_init": (None, [C.c_void_p, P(FbcModeConfig), C.c_int]),
        "fbc_mode_update": (P(FbcModeOutput), [C.c_void_p, P(FbParams), C.c_double, dp, dp]),
        "fbc_crossing_state_name": (cp, [C.c_int]),
    }
    for name, (res, args) in sig.items():
        f = getattr(L, name)
        f.restype, f.argtypes = res, args
    _lib = L
    return L


def _msg() -> C.Array:
    return C.create_string_buffer(MSG_LEN)


def _d(v: Sequence[float], n: int, what: str) -> C.Array:
    a = list(v)
    if len(a) != n:
        raise ValueError(f"{what} = {v!r}: expected {n} numbers")
    return (C.c_double * n)(*[float(x) for x in a])


def _check(status: int, what: str) -> None:
    if status != 0:
        raise ControllerError(f"{what}: {lib().fb_status_text(status).decode()}")


# --- parameters -------------------------------------------------------------------
def params_to_c(p: Params) -> FbParams:
    """A fivebar_params.Params as the C fb_params (validated by the C check too)."""
    s = FbParams()
    for f in fields(Params):
        if f.name == "working_mode":
            s.working_mode = I2(*p.working_mode)
        else:
            setattr(s, f.name, float(getattr(p, f.name)))
    m = _msg()
    if lib().fb_params_check(C.byref(s), m, MSG_LEN) != 0:
        raise ControllerError(f"robot parameters: {m.value.decode()}")
    return s


def params_from_c(s: FbParams) -> Params:
    """The C fb_params as a fivebar_params.Params."""
    vals = {f.name: getattr(s, f.name) for f in fields(Params) if f.name != "working_mode"}
    return Params(**vals, working_mode=(int(s.working_mode[0]), int(s.working_mode[1])))


def _par(p: Params | None) -> FbParams:
    return params_to_c(p if p is not None else fivebar_params.load())


# --- models -------------------------------------------------------------------------
def igm(xy: Sequence[float], params: Params | None = None,
        working_mode: Sequence[int] | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Inverse geometric model: (q, phi) of C = xy (working modes default to the params')."""
    par = _par(params)
    w = I2(*(working_mode if working_mode is not None else par.working_mode))
    q, phi = D2(), D2()
    _check(lib().fb_igm(C.byref(par), _d(xy, 2, "xy"), w, q, phi), f"IGM of C = {tuple(xy)}")
    return np.array(q), np.array(phi)


def dgm(q: Sequence[float], assembly_mode: int,
        params: Params | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Direct geometric model: (C, phi) of q with assembly mode +-1."""
    par = _par(params)
    c, phi = D2(), D2()
    _check(lib().fb_dgm(C.byref(par), _d(q, 2, "q"), int(assembly_mode), c, phi),
           f"DGM of q = {tuple(q)}, assembly mode {assembly_mode}")
    return np.array(c), np.array(phi)


def state_from_cartesian(xy: Sequence[float], xyd: Sequence[float], xydd: Sequence[float],
                         params: Params | None = None, working_mode: Sequence[int] | None = None
                         ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(p, pd, pdd) of a motion of C through the IGM (regular at Type 2)."""
    par = _par(params)
    w = I2(*(working_mode if working_mode is not None else par.working_mode))
    p, pd, pdd = D4(), D4(), D4()
    _check(lib().fbc_state_from_cartesian(C.byref(par), _d(xy, 2, "xy"), _d(xyd, 2, "xyd"),
                                          _d(xydd, 2, "xydd"), w, p, pd, pdd),
           f"C-space state at C = {tuple(xy)}")
    return np.array(p), np.array(pd), np.array(pdd)


def state_from_joints(q: Sequence[float], qd: Sequence[float], qdd: Sequence[float],
                      assembly_mode: int, params: Params | None = None
                      ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(p, pd, pdd) of a joint motion (DGM + loop closure; fails at Type 2)."""
    par = _par(params)
    p, pd, pdd = D4(), D4(), D4()
    _check(lib().fbc_state_from_joints(C.byref(par), _d(q, 2, "q"), _d(qd, 2, "qd"),
                                       _d(qdd, 2, "qdd"), int(assembly_mode), p, pd, pdd),
           f"joint state at q = {tuple(q)}")
    return np.array(p), np.array(pd), np.array(pdd)


def first_order(p: Sequence[float], params: Params | None = None) -> tuple[np.ndarray, np.ndarray]:
    """(A, B) of A t = B qd at full coordinates p (B diagonal, returned as a 2x2 matrix)."""
    par = _par(params)
    A, b = (C.c_double * 4)(), D2()
    lib().fbc_first_order(C.byref(par), _d(p, 4, "p"), A, b)
    return np.array(A).reshape(2, 2), np.diag(np.array(b))


def singular_direction(p: Sequence[float]) -> np.ndarray:
    """Unit t_s = ez x u1."""
    ts = D2()
    lib().fbc_singular_direction(_d(p, 4, "p"), ts)
    return np.array(ts)


def type1_clearance(p: Sequence[float]) -> float:
    """min_i |sin(phi_i - q_i)|."""
    return float(lib().fbc_type1_clearance(_d(p, 4, "p")))


def b1b2_distance(q: Sequence[float], params: Params | None = None) -> float:
    """|B2 - B1| (m)."""
    par = _par(params)
    return float(lib().fbc_b1b2_distance(C.byref(par), _d(q, 2, "q")))


def null_vector(p: Sequence[float], params: Params | None = None) -> np.ndarray:
    """Smallest right singular vector z of Phi_phi."""
    par = _par(params)
    z = D2()
    lib().fbc_null_vector(C.byref(par), _d(p, 4, "p"), z)
    return np.array(z)


def criterion(p: Sequence[float], pd: Sequence[float], pdd: Sequence[float],
              params: Params | None = None) -> float:
    """z^T (W_phi - Q_phi) of the motion (p, pd, pdd), N.m (0 = criterion met)."""
    par = _par(params)
    return float(lib().fbc_criterion(C.byref(par), _d(p, 4, "p"), _d(pd, 4, "pd"),
                                     _d(pdd, 4, "pdd")))


def tau_full(p: Sequence[float], pd: Sequence[float], pdd: Sequence[float],
             params: Params | None = None) -> np.ndarray:
    """Full reduced inverse dynamic model (friction included)."""
    par = _par(params)
    tau = D2()
    _check(lib().fbc_tau_full(C.byref(par), _d(p, 4, "p"), _d(pd, 4, "pd"), _d(pdd, 4, "pdd"),
                              tau), f"full model at p = {tuple(p)}")
    return np.array(tau)


def tau_simplified(q: Sequence[float], qd: Sequence[float], qdd: Sequence[float],
                   params: Params | None = None) -> np.ndarray:
    """Simplified (never degenerate) inverse dynamic model."""
    par = _par(params)
    tau = D2()
    lib().fbc_tau_simplified(C.byref(par), _d(q, 2, "q"), _d(qd, 2, "qd"), _d(qdd, 2, "qdd"), tau)
    return np.array(tau)


def forward_dynamics(p: Sequence[float], pd: Sequence[float], tau: Sequence[float],
                     params: Params | None = None) -> tuple[np.ndarray, np.ndarray]:
    """(pdd, lambda) of the plant model under motor torques tau (regular at Type 2)."""
    par = _par(params)
    pdd, lam = D4(), D2()
    _check(lib().fbc_forward_dynamics(C.byref(par), _d(p, 4, "p"), _d(pd, 4, "pd"),
                                      _d(tau, 2, "tau"), pdd, lam), f"forward dynamics at p = {tuple(p)}")
    return np.array(pdd), np.array(lam)


# --- configuration --------------------------------------------------------------------
@dataclass(frozen=True)
class Config:
    """Controller configuration (mirrors fbc_config); build with Config.default()."""

    model: Params
    variant: str
    kp: tuple[float, float]
    kd: tuple[float, float]
    kappa_on: float
    kappa_off: float
    blend: bool
    tau_max: tuple[float, float]
    q_min: tuple[float, float]
    q_max: tuple[float, float]
    qd_max: tuple[float, float]
    following_error_max: float
    type1_min: float
    b1b2_min: float
    traj_tol: float
    ff_advance: float
    stale_steps: int
    stale_qd_ref_min: float
    mode_estimator: bool
    mode: dict  # fbc_mode_config: window, sigma_q, decide_llr, kappa_band, delay_steps
    mode_ref_margin: float
    failed_crossing_reaction: str  # "stop" or "hold"
    passive_sensor: bool
    mode_certain_margin: float
    mode_certain_horizon: float

    @classmethod
    def default(cls, model: Params | None = None) -> "Config":
        """The C library's defaults (fbc_config_default) for the model params (default: the
        file's); the saturation is the model's tau_max."""
        model = model if model is not None else fivebar_params.load()
        c = lib().fbc_config_default()
        c.tau_max = D2(model.tau_max, model.tau_max)
        return cls._from_c(c, model)

    @classmethod
    def _from_c(cls, c: FbcConfig, model: Params) -> "Config":
        inv = {v: k for k, v in VARIANTS.items()}
        t2 = lambda a: (float(a[0]), float(a[1]))  # noqa: E731
        return cls(model=model, variant=inv[c.variant], kp=t2(c.kp), kd=t2(c.kd),
                   kappa_on=c.kappa_on, kappa_off=c.kappa_off, blend=bool(c.blend),
                   tau_max=t2(c.tau_max), q_min=t2(c.q_min), q_max=t2(c.q_max),
                   qd_max=t2(c.qd_max), following_error_max=c.following_error_max,
                   type1_min=c.type1_min, b1b2_min=c.b1b2_min, traj_tol=c.traj_tol,
                   ff_advance=c.ff_advance, stale_steps=int(c.stale_steps),
                   stale_qd_ref_min=c.stale_qd_ref_min, mode_estimator=bool(c.mode_estimator),
                   mode={k: getattr(c.mode, k) for k in MODE_FIELDS},
                   mode_ref_margin=c.mode_ref_margin,
                   failed_crossing_reaction={v: k for k, v in REACTIONS.items()}.get(
                       c.failed_crossing_reaction, str(c.failed_crossing_reaction)),
                   passive_sensor=bool(c.passive_sensor),
                   mode_certain_margin=c.mode_certain_margin,
                   mode_certain_horizon=c.mode_certain_horizon)

    def with_changes(self, **changes) -> "Config":
        """A copy with some fields replaced (validated when used)."""
        return replace(self, **changes)

    def with_gains(self, wn: float, zeta: float = 1.0) -> "Config":
        """Kp = wn^2, Kd = 2 zeta wn on both axes (fbc_config_set_gains)."""
        c, m = FbcConfig(), _msg()
        if lib().fbc_config_set_gains(C.byref(c), float(wn), float(zeta), m, MSG_LEN) != 0:
            raise ControllerError(m.value.decode())
        return replace(self, kp=tuple(c.kp), kd=tuple(c.kd))

    def to_c(self) -> FbcConfig:
        """The C struct, validated by fbc_config_check (ControllerError on bad values)."""
        if self.variant not in VARIANTS:
            raise ControllerError(f"config: variant = {self.variant!r}: must be one of "
                                  f"{sorted(VARIANTS)}")
        c = FbcConfig()
        c.model = params_to_c(self.model)
        c.variant = VARIANTS[self.variant]
        for name in ("kp", "kd", "tau_max", "q_min", "q_max", "qd_max"):
            setattr(c, name, _d(getattr(self, name), 2, name))
        for name in ("kappa_on", "kappa_off", "following_error_max", "type1_min", "b1b2_min",
                     "traj_tol", "ff_advance", "stale_qd_ref_min"):
            setattr(c, name, float(getattr(self, name)))
        c.stale_steps = int(self.stale_steps)
        c.blend = 1 if self.blend else 0
        c.mode_estimator = 1 if self.mode_estimator else 0
        c.mode = mode_config_to_c(self.mode)
        c.mode_ref_margin = float(self.mode_ref_margin)
        c.mode_certain_margin = float(self.mode_certain_margin)
        c.mode_certain_horizon = float(self.mode_certain_horizon)
        if self.failed_crossing_reaction not in REACTIONS:
            raise ControllerError(f"config: failed_crossing_reaction = "
                                  f"{self.failed_crossing_reaction!r}: must be one of {sorted(REACTIONS)}")
        c.failed_crossing_reaction = REACTIONS[self.failed_crossing_reaction]
        c.passive_sensor = 1 if self.passive_sensor else 0
        m = _msg()
        if lib().fbc_config_check(C.byref(c), m, MSG_LEN) != 0:
            raise ControllerError(f"config: {m.value.decode()}")
        return c


def mode_config_to_c(mode: dict) -> FbcModeConfig:
    """Estimator settings (any subset of MODE_FIELDS over the C defaults) as the C struct."""
    unknown = set(mode) - set(MODE_FIELDS)
    if unknown:
        raise ControllerError(f"config: mode.{sorted(unknown)[0]}: unknown estimator setting "
                              f"(known: {', '.join(MODE_FIELDS)})")
    c = lib().fbc_mode_config_default()
    for k, v in mode.items():
        if k == "decision" and isinstance(v, str):
            if v not in DECISIONS:
                raise ControllerError(f"config: mode.decision = {v!r}: must be one of "
                                      f"{sorted(DECISIONS)}")
            v = DECISIONS[v]
        setattr(c, k, int(v) if k in ("window", "delay_steps", "fit_extra", "confirm",
                                      "applied_torque", "decision") else float(v))
    return c


# --- trajectory ------------------------------------------------------------------------
class Trajectory:
    """A validated trajectory (CSV contract); owns the C object."""

    def __init__(self, handle: int, params: Params):
        self._h = handle
        self.params = params

    @classmethod
    def load(cls, path: str | os.PathLike, params: Params | None = None,
             tol: float = 1e-6) -> "Trajectory":
        """Read and validate a trajectory CSV (ControllerError names line and column)."""
        p = params if params is not None else fivebar_params.load()
        m = _msg()
        h = lib().fbc_trajectory_load(os.fsencode(path), C.byref(params_to_c(p)), tol, m, MSG_LEN)
        if not h:
            raise ControllerError(m.value.decode())
        return cls(h, p)

    @classmethod
    def parse(cls, text: str, origin: str = "<string>", params: Params | None = None,
              tol: float = 1e-6) -> "Trajectory":
        """Validate CSV text held in memory."""
        p = params if params is not None else fivebar_params.load()
        m = _msg()
        h = lib().fbc_trajectory_parse(text.encode(), origin.encode(), C.byref(params_to_c(p)),
                                       tol, m, MSG_LEN)
        if not h:
            raise ControllerError(m.value.decode())
        return cls(h, p)

    @classmethod
    def from_array(cls, rows: np.ndarray, params: Params | None = None,
                   tol: float = 1e-6) -> "Trajectory":
        """From an (n, 14) array in the column order TRAJ_COLUMNS."""
        p = params if params is not None else fivebar_params.load()
        a = np.ascontiguousarray(rows, dtype=float)
        if a.ndim != 2 or a.shape[1] != len(TRAJ_COLUMNS):
            raise ControllerError(f"trajectory array of shape {a.shape}: expected (n, 14)")
        m = _msg()
        h = lib().fbc_trajectory_from_rows(a.ctypes.data_as(C.POINTER(C.c_double)), a.shape[0],
                                           C.byref(params_to_c(p)), tol, m, MSG_LEN)
        if not h:
            raise ControllerError(m.value.decode())
        return cls(h, p)

    def __del__(self) -> None:
        if getattr(self, "_h", None) and _lib is not None:
            _lib.fbc_trajectory_free(self._h)
            self._h = None

    @property
    def handle(self) -> int:
        return self._h

    def __len__(self) -> int:
        return int(lib().fbc_trajectory_length(self._h))

    @property
    def period(self) -> float:
        return float(lib().fbc_trajectory_period(self._h))

    @property
    def span(self) -> tuple[float, float]:
        a, b = C.c_double(), C.c_double()
        lib().fbc_trajectory_span(self._h, C.byref(a), C.byref(b))
        return a.value, b.value

    def rows(self) -> np.ndarray:
        """All samples as an (n, 14) array."""
        n = len(self)
        out = np.empty((n, len(TRAJ_COLUMNS)))
        row = (C.c_double * len(TRAJ_COLUMNS))()
        for i in range(n):
            lib().fbc_trajectory_row(self._h, i, row)
            out[i] = row
        return out

    def meta(self, key: str) -> str | None:
        """Value of a '# key = value' metadata line, or None."""
        v = lib().fbc_trajectory_meta(self._h, key.encode())
        return v.decode() if v is not None else None

    def eval(self, t: float) -> FbcReference:
        """Interpolated reference at t."""
        r = FbcReference()
        if lib().fbc_trajectory_eval(self._h, float(t), C.byref(r)) != 0:
            raise ControllerError(f"trajectory eval: t = {t} is not finite")
        return r


# --- controller --------------------------------------------------------------------------
@dataclass
class StepOutput:
    """One step's output (a copy of fbc_output)."""

    tau: np.ndarray
    tau_demand: np.ndarray
    q_ref: np.ndarray
    qd_ref: np.ndarray
    qdd_ref: np.ndarray
    x_ref: float
    y_ref: float
    kappa_ref: float
    x: float
    y: float
    kappa: float
    error: np.ndarray
    active_model: str
    blend_weight: float
    saturated: tuple[bool, bool]
    saturation_count: tuple[int, int]
    steps: int
    fault: int
    fault_message: str
    mode_est: int
    mode_conf: float
    crossing_state: str
    mode_sensor: int
    mode_disagreements: int
    holding: bool
    mode_llr: float

    @classmethod
    def from_c(cls, o: FbcOutput) -> "StepOutput":
        a = lambda v: np.array(v[:], dtype=float)  # noqa: E731
        return cls(tau=a(o.tau), tau_demand=a(o.tau_demand), q_ref=a(o.q_ref),
                   qd_ref=a(o.qd_ref), qdd_ref=a(o.qdd_ref), x_ref=o.x_ref, y_ref=o.y_ref,
                   kappa_ref=o.kappa_ref, x=o.x, y=o.y, kappa=o.kappa, error=a(o.error),
                   active_model=MODELS.get(o.active_model, str(o.active_model)),
                   blend_weight=o.blend_weight,
                   saturated=(bool(o.saturated[0]), bool(o.saturated[1])),
                   saturation_count=(int(o.saturation_count[0]), int(o.saturation_count[1])),
                   steps=int(o.steps), fault=int(o.fault),
                   fault_message=(o.fault_message or b"").decode(), mode_est=int(o.mode_est),
                   mode_conf=float(o.mode_conf),
                   crossing_state=CROSSING_STATES.get(o.crossing_state, str(o.crossing_state)),
                   mode_sensor=int(o.mode_sensor), mode_disagreements=int(o.mode_disagreements),
                   holding=bool(o.holding), mode_llr=float(o.mode_llr))


class Controller:
    """The C controller: create with a Config and a Trajectory, then step()."""

    def __init__(self, config: Config, trajectory: Trajectory):
        self.config = config
        self.trajectory = trajectory  # kept alive: the C controller borrows it
        self._cfg = config.to_c()
        m = _msg()
        h = lib().fbc_create(C.byref(self._cfg), trajectory.handle, m, MSG_LEN)
        if not h:
            raise ControllerError(f"controller: {m.value.decode()}")
        self._h = h
        self._out = FbcOutput()
        self._q, self._qd = D2(), D2()

    def __del__(self) -> None:
        if getattr(self, "_h", None) and _lib is not None:
            _lib.fbc_destroy(self._h)
            self._h = None

    def step_raw(self, t: float, q: Sequence[float], qd: Sequence[float]) -> FbcOutput:
        """One step; returns the reused C output struct (fast path, no copy)."""
        self._q[0], self._q[1] = q[0], q[1]
        self._qd[0], self._qd[1] = qd[0], qd[1]
        lib().fbc_step(self._h, float(t), self._q, self._qd, C.byref(self._out))
        return self._out

    def step(self, t: float, q: Sequence[float], qd: Sequence[float]) -> StepOutput:
        """One step; returns a copy of the output."""
        return StepOutput.from_c(self.step_raw(t, q, qd))

    def reset(self) -> None:
        """Clear the latched fault, counters and switching state."""
        lib().fbc_reset(self._h)

    def set_passive_angle(self, phi1: float) -> None:
        """The passive-joint sensor's phi1 (rad) for the next step (passive_sensor on)."""
        lib().fbc_set_passive_angle(self._h, float(phi1))

    def set_applied_torque(self, tau: Sequence[float]) -> None:
        """The torque (N.m) that acted on the plant over the interval ending at the next step's t
        (the drives' torque actual value), for the estimator with mode.applied_torque on."""
        lib().fbc_set_applied_torque(self._h, D2(float(tau[0]), float(tau[1])))

    @property
    def fault(self) -> int:
        return int(lib().fbc_fault_code(self._h))

    @property
    def fault_message(self) -> str:
        return lib().fbc_fault_message(self._h).decode()


def fault_name(code: int) -> str:
    """Short name of a fault code, from the C library."""
    return lib().fbc_fault_name(int(code)).decode()


class ModeEstimator:
    """The assembly-mode estimator alone (fbc_mode_*): feed it measured q and the previous
    torque command (applied_torque = 1: the measured torque that acted over the interval ending
    at t), sample by sample."""

    def __init__(self, mode0: int, params: Params | None = None, **settings: float) -> None:
        self._cfg = mode_config_to_c(settings)
        m = _msg()
        if lib().fbc_mode_config_check(C.byref(self._cfg), m, MSG_LEN) != 0:
            raise ControllerError(f"estimator: {m.value.decode()}")
        self._par = _par(params)
        self._buf = C.create_string_buffer(int(lib().fbc_mode_estimator_size()))
        lib().fbc_mode_init(self._buf, C.byref(self._cfg), int(mode0))
        self._q, self._tau = D2(), D2()

    def update(self, t: float, q: Sequence[float], tau_cmd_prev: Sequence[float]) -> FbcModeOutput:
        """One sample; returns a copy of the estimate (mode, confidence, state, llr, ...)."""
        self._q[0], self._q[1] = q[0], q[1]
        self._tau[0], self._tau[1] = tau_cmd_prev[0], tau_cmd_prev[1]
        o = lib().fbc_mode_update(self._buf, C.byref(self._par), float(t), self._q, self._tau)
        out = FbcModeOutput()
        C.pointer(out)[0] = o[0]
        return out
