"""Property-based FMI call-sequence fuzzing of the plant FMUs (FMI 2 and 3) and the controller FMU.

Each example is a random sequence of FMI calls, legal and illegal, with random values (NaN,
inf, huge, negative, unknown value references, wrong types, out-of-range parameters, garbage
FMU states), run on a fresh instance in a forked child and followed by Reset and a normal
simulation. Properties (fmi_ops.Oracle): the right status for every call the state machine or
the input checks forbid, an error log message with every error status, no fatal status, no
non-finite output after an OK status, normal simulation after Reset, and no crash or hang
(reported as a failure with the call sequence). Example counts: RELIABILITY_EXAMPLES; a fixed
seed unless RELIABILITY_RANDOM=1 (make fuzz).
"""
from __future__ import annotations

import math

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from reliability.tests.conftest import examples, fixed_seed
from reliability.tests.fmi_ops import (LOG_CATEGORIES, UNKNOWN_VR, FmuInfo, Oracle, check_sequence,
                                       recovery_ops, run_forked)

NASTY = [math.nan, math.inf, -math.inf, 1e300, -1e300, 1e-300, 5e-324, 0.0, -0.0, -1.0, 1.0e6]
reals = st.one_of(st.sampled_from(NASTY), st.floats(-10, 10), st.floats(allow_nan=True, allow_infinity=True))
finite = st.one_of(st.sampled_from([x for x in NASTY if math.isfinite(x)]), st.floats(-10, 10),
                   st.floats(allow_nan=False, allow_infinity=False))
ints = st.one_of(st.sampled_from([0, 1, -1, 2, -2, 2**31 - 1, -(2**31)]), st.integers(-(2**31), 2**31 - 1))
steps_h = st.one_of(st.just(1e-3), st.just(1e-3), st.sampled_from([0.0, -1e-3, math.nan, math.inf, 1e-12,
                                                                     0.05, 2.0]))
texts = st.one_of(st.text(max_size=40), st.sampled_from(["", "/nonexistent.csv", "file:///nonexistent/x.csv",
                                                     "../../x.csv", "file:", "a" * 5000, "\u00e9\u4e2d"]))
experiments = st.tuples(st.one_of(st.none(), st.sampled_from([1e-6, 0.0, -1.0, math.nan])),
                        st.sampled_from([0.0, 0.0, 1.5, -2.0, math.nan, math.inf]),
                        st.one_of(st.none(), st.sampled_from([10.0, -5.0, math.nan])))


def operations(info: FmuInfo) -> st.SearchStrategy[list]:
    """One FMI call with its arguments, as a JSON-able list (weighted towards calls that can
    succeed, so that sequences get deep into step mode)."""
    settable = [v for v in info.variables if v.causality in ("input", "parameter")]
    inputs = [v for v in settable if v.causality == "input"]
    every = info.variables
    any_var = st.sampled_from(every)

    def set_op(v, typ: str, vr: int, values: st.SearchStrategy) -> st.SearchStrategy[list]:
        vals = values if typ == "Real" else texts if typ == "String" else ints
        return vals.map(lambda x: ["set", typ, vr, x])

    good_set = st.sampled_from(settable).flatmap(lambda v: set_op(v, v.type, v.vr, finite))
    input_set = st.sampled_from(inputs).flatmap(lambda v: set_op(v, "Real", v.vr, st.floats(-2, 2)))
    bad_set = st.one_of(
        st.sampled_from(settable).flatmap(lambda v: set_op(v, v.type, v.vr, reals)),       # NaN, inf
        any_var.flatmap(lambda v: st.sampled_from(["Real", "Integer", "Boolean", "String"]).flatmap(
            lambda t: set_op(v, t, v.vr, reals))),                                           # wrong type
        any_var.flatmap(lambda v: set_op(v, v.type, UNKNOWN_VR, reals)))                     # unknown vr
    gets = st.lists(st.one_of(any_var.map(lambda v: (v.type, v.vr)), st.just(("Real", UNKNOWN_VR))),
                    min_size=1, max_size=4).map(lambda vs: ["get", vs[0][0], [vr for _, vr in vs]])
    outs = [v.vr for v in every if v.causality == "output" and v.type == "Real"]
    get_outputs = st.just(["get", "Real", outs])
    good_step = st.just(["step", "now", 1e-3])
    step = st.builds(lambda t, h: ["step", t, h], st.sampled_from(["now", "now", "later", math.nan]), steps_h)
    life = st.one_of(
        experiments.map(lambda e: ["setup", *e]) if info.fmi == 2 else experiments.map(lambda e: ["enter", *e]),
        st.just(["enter", None, 0.0, None]), st.just(["exit"]), st.just(["terminate"]), st.just(["reset"]))
    misc = st.one_of(
        st.lists(st.sampled_from(LOG_CATEGORIES + ["nope", ""]), max_size=3).map(lambda c: ["logging", c]),
        st.just(["getstate"]), st.integers(0, 5).map(lambda i: ["setstate", i]),
        st.integers(0, 5).map(lambda i: ["roundtrip", i]),
        st.binary(min_size=0, max_size=96).map(lambda b: ["garbage", b.hex()]))
    return st.one_of(good_set, good_set, input_set, input_set, bad_set, gets, get_outputs,
                     good_step, good_step, good_step, step, life, misc)


def init_ops(info: FmuInfo) -> list[list]:
    """A legal initialization (most sequences start with one to reach step mode)."""
    return ([["setup", None, 0.0, None]] if info.fmi == 2 else []) + [["enter", None, 0.0, None], ["exit"]]


def sequences(info: FmuInfo) -> st.SearchStrategy[list[list]]:
    return st.tuples(st.booleans(), st.lists(operations(info), min_size=1, max_size=40)).map(
        lambda a: (init_ops(info) if a[0] else []) + a[1])


def _fuzz(info: FmuInfo, n: int) -> None:
    # make test: a fixed seed (reproducible); make fuzz (RELIABILITY_RANDOM=1): random
    @settings(max_examples=n, deadline=None, database=None,
              derandomize=fixed_seed(),
              suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
    @given(ops=sequences(info))
    def run(ops: list[list]) -> None:
        faults = check_sequence(info, ops, timeout=60.0)
        assert not faults, "FMI call sequence:\n  " + "\n  ".join(map(repr, ops)) + \
            "\nfaults:\n  " + "\n  ".join(faults)

    run()


@pytest.mark.parametrize("key", ["plant2", "plant3", "controller", "controller3"])
def test_fmi_call_sequences(fmus: dict[str, FmuInfo], key: str) -> None:
    """Random legal and illegal FMI call sequences: right status, logged, finite, recoverable."""
    _fuzz(fmus[key], examples(400))


@pytest.mark.parametrize("key", ["plant2", "plant3", "controller", "controller3"])
def test_recovery_sequence_alone_is_clean(fmus: dict[str, FmuInfo], key: str) -> None:
    """The oracle's own baseline: a normal run after Reset passes with no fault."""
    info = fmus[key]
    assert check_sequence(info, []) == []
    out = run_forked(info, recovery_ops(info, steps=5))
    assert out.crashed is None and all(r["status"] == 0 for r in out.results)


def test_oracle_catches_a_wrong_answer(fmus: dict[str, FmuInfo]) -> None:
    """The oracle must be able to fail: an OK answer to an illegal call is a fault."""
    info = fmus["plant2"]
    o = Oracle(info)
    faults = o.judge(["step", 0.0, 1e-3], {"status": 0, "logged": 0, "values": [0.0]})
    assert faults and "expected an error" in faults[0]
    faults = o.judge(["get", "Real", [UNKNOWN_VR]], {"status": 3, "logged": 0, "values": None})
    assert faults and "without an error log message" in faults[0]
    out_vr = info.by_name("kappa").vr
    faults = o.judge(["get", "Real", [out_vr]], {"status": 0, "logged": 0, "values": [math.nan]})
    assert faults and "non-finite" in faults[0]


def test_crash_is_reported_not_fatal(fmus: dict[str, FmuInfo], monkeypatch: pytest.MonkeyPatch) -> None:
    """A child that dies by a signal is reported with the call where it died."""
    import faulthandler
    import os
    import signal

    import reliability.tests.fmi_ops as ops_mod

    def boom(info, ops, wfd):  # a crash inside the "FMU"
        faulthandler.disable()  # no traceback noise from the child
        os.kill(os.getpid(), signal.SIGSEGV)

    monkeypatch.setattr(ops_mod, "_child", boom)
    faults = check_sequence(fmus["plant2"], [["exit"]])
    # a plain run reports the signal; under ASan its handler turns the SEGV into exit status 1
    assert any("died at call 0" in f and ("SIGSEGV" in f or "exit status 1" in f) for f in faults), faults


@pytest.mark.parametrize("key", ["plant2", "controller"])
def test_reset_forgets_setup_experiment(fmus: dict[str, FmuInfo], key: str) -> None:
    """Found by the fuzzer: fmi2Reset kept the startTime of an earlier SetupExperiment, so the
    FMU's clock after Reset + EnterInitializationMode was not 0 (FMI 2.0: Reset = as instantiated)."""
    info = fmus[key]
    ops = [["setup", None, 1.5, None], ["reset"], ["enter", None, 0.0, None], ["exit"],
           ["get", "Real", [0]]]
    out = run_forked(info, ops)
    assert out.crashed is None
    assert out.results[-1]["status"] == 0 and out.results[-1]["values"] == [0.0]


@pytest.mark.parametrize("key", ["plant2", "plant3"])
def test_huge_initial_velocity_never_reads_nan_with_ok(fmus: dict[str, FmuInfo], key: str) -> None:
    """Found by the fuzzer (make fuzz): qd0[1] = 1e300, then GetReal of the outputs before
    initialization answered OK with energy.kinetic = lambda = NaN. Now: an error with a message."""
    info = fmus[key]
    outs = [v.vr for v in info.variables if v.causality == "output" and v.type == "Real"]
    ops = [["set", "Real", info.by_name("qd0[1]").vr, 1e300], ["get", "Real", outs]]
    assert check_sequence(info, ops) == []
    out = run_forked(info, ops)
    assert out.results[1]["status"] >= 3 or all(math.isfinite(x) for x in out.results[1]["values"])
