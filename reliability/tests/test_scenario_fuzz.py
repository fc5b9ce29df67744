"""Property-based fuzzing of co_sim's scenario reader (co_sim.scenario.parse / load).

Shipped scenarios are mutated (keys removed, values replaced by random TOML values of any
type, unknown keys added, whole sections replaced) and random text is fed to `load`. The
reader must either accept (a Scenario) or refuse with ScenarioError naming the file: never
another exception. Example counts: RELIABILITY_EXAMPLES.
"""
from __future__ import annotations

import copy
import math
import tomllib

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from co_sim import scenario
from reliability.tests.conftest import ROOT, examples, fixed_seed

SCEN_DIR = ROOT / "co_sim" / "scenarios"
SHIPPED = {p.name: tomllib.loads(p.read_text()) for p in sorted(SCEN_DIR.glob("*.toml"))}
WHERE = "fuzz-scenario.toml"

# values TOML can hold: 64-bit integers, floats with nan/inf, any text (NUL included via \u0000)
leaf = st.one_of(st.integers(-(2**63), 2**63 - 1), st.floats(allow_nan=True, allow_infinity=True),
                 st.booleans(), st.text(max_size=20),
                 st.sampled_from(["1 ms", "-1 ms", "60 rad/s", "20 %", "0.5 deg", "1 kg", "nan s",
                                  "inf ms", "1e999 ms", " ", "%", "robust", "multimodel", "fmu"]))
toml_value = st.recursive(leaf, lambda inner: st.one_of(st.lists(inner, max_size=3),
                                                       st.dictionaries(st.text(max_size=8), inner,
                                                                       max_size=3)), max_leaves=6)


@st.composite
def mutated(draw: st.DrawFn) -> dict:
    raw = copy.deepcopy(SHIPPED[draw(st.sampled_from(sorted(SHIPPED)))])
    for _ in range(draw(st.integers(1, 4))):
        sections = [k for k, v in raw.items() if isinstance(v, dict)]
        how = draw(st.sampled_from(["replace", "replace", "delete", "add", "section"]))
        if how == "section" or not sections:
            raw[draw(st.sampled_from(sorted(scenario.SCHEMA) + ["bogus", "name"]))] = draw(toml_value)
            continue
        sec = draw(st.sampled_from(sections))
        keys = sorted(set(raw[sec]) | set(scenario.SCHEMA.get(sec, {})))
        if how == "add" or not keys:
            raw[sec][draw(st.text(min_size=1, max_size=10))] = draw(toml_value)
        elif how == "delete":
            raw[sec].pop(draw(st.sampled_from(keys)), None)
        else:
            raw[sec][draw(st.sampled_from(keys))] = draw(toml_value)
    return raw


def _accepts_or_names_the_file(call) -> None:
    try:
        call()
    except scenario.ScenarioError as e:
        assert str(e).strip(), "empty ScenarioError message"


@settings(max_examples=examples(300), deadline=None, database=None, derandomize=fixed_seed(),
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(raw=mutated())
def test_mutated_scenarios_accept_or_raise_scenario_error(raw: dict) -> None:
    """Any other exception (TypeError, ValueError from pathlib, OverflowError, ...) fails."""
    def call() -> None:
        try:
            scenario.parse(raw, WHERE, base_dir=SCEN_DIR, check_files=True)
        except scenario.ScenarioError as e:
            assert WHERE in str(e), f"message does not name the file: {e}"
            raise
    _accepts_or_names_the_file(call)


@settings(max_examples=examples(150), deadline=None, database=None, derandomize=fixed_seed(),
          suppress_health_check=[HealthCheck.too_slow])
@given(text=st.one_of(st.text(max_size=200),
                      st.sampled_from(sorted(SHIPPED)).flatmap(
                          lambda n: st.integers(0, 400).map(
                              lambda k: (SCEN_DIR / n).read_text()[:k]))))
def test_random_and_truncated_files_accept_or_raise_scenario_error(tmp_path_factory, text: str) -> None:
    p = tmp_path_factory.mktemp("scen") / "s.toml"
    p.write_text(text)
    _accepts_or_names_the_file(lambda: scenario.load(p, check_files=False))


@pytest.mark.parametrize("name", sorted(SHIPPED))
def test_shipped_scenarios_still_parse(name: str) -> None:
    """Baseline of the mutations: every shipped file is valid (without the file checks)."""
    assert scenario.parse(copy.deepcopy(SHIPPED[name]), name, base_dir=SCEN_DIR, check_files=False)


@pytest.mark.parametrize("bad", ["robust\x00.csv", "\x00"])
def test_trajectory_file_with_nul_is_a_scenario_error(bad: str) -> None:
    """A TOML string may hold U+0000 ("\\u0000"): refused as a missing file, not a ValueError."""
    raw = copy.deepcopy(SHIPPED["robust-multimodel.toml"])
    raw["trajectory"] = {"file": bad}
    with pytest.raises(scenario.ScenarioError, match="trajectory"):
        scenario.parse(raw, WHERE, base_dir=SCEN_DIR, check_files=True)


def test_nan_and_inf_quantities_are_refused() -> None:
    raw = copy.deepcopy(SHIPPED["robust-multimodel.toml"])
    for v in (math.nan, math.inf, "nan ms", "1e999 ms"):
        raw["controller"]["wn"] = v
        with pytest.raises(scenario.ScenarioError, match="wn"):
            scenario.parse(raw, WHERE, base_dir=SCEN_DIR, check_files=False)
