"""Scenario files: the shipped ones parse; bad ones fail before any simulation, naming the key."""
from __future__ import annotations

import math
from pathlib import Path

import pytest

from co_sim import scenario as sc
from co_sim.__main__ import main

SCEN_DIR = Path(__file__).resolve().parent.parent / "scenarios"
SHIPPED = ("naive", "criterion-full", "robust-multimodel")

GOOD = """
name = "t"
[trajectory]
file = "traj.csv"
[controller]
variant = "multimodel"
"""


@pytest.fixture
def scen_dir(tmp_path: Path) -> Path:
    (tmp_path / "traj.csv").write_text("placeholder\n")
    return tmp_path


def write(d: Path, text: str) -> Path:
    p = d / "s.toml"
    p.write_text(text)
    return p


@pytest.mark.parametrize("name", SHIPPED)
def test_shipped_scenarios_parse(name: str) -> None:
    s = sc.load(SCEN_DIR / f"{name}.toml", check_files=False)
    assert s.name == name
    assert s.simulation["period"] == pytest.approx(1e-3)
    assert s.sensor["delay_steps"] == 1


def test_shipped_scenarios_share_errors() -> None:
    """Experiments 2 and 3 compare controllers on the same model error and sensors."""
    ss = [sc.load(SCEN_DIR / f"{n}.toml", check_files=False) for n in SHIPPED]
    assert len({s.model_error for s in ss}) == 1
    assert len({tuple(sorted(s.sensor.items())) for s in ss}) == 1
    assert len({tuple(sorted(s.montecarlo.items())) for s in ss}) == 1


def test_units_and_defaults(scen_dir: Path) -> None:
    s = sc.load(write(scen_dir, GOOD + '[simulation]\nperiod = "500 us"\n[model_error]\n'
                      'inertia = "-20 %"\nfriction = 0.3\n[sensor]\nnoise_std = "0.01 deg"\n'))
    assert s.simulation["period"] == pytest.approx(5e-4)
    assert s.model_error.inertia == pytest.approx(-0.2)
    assert s.model_error.friction == pytest.approx(0.3)
    assert s.sensor["noise_std"] == pytest.approx(0.01 * math.pi / 180)
    assert s.trajectory_file == scen_dir / "traj.csv"
    assert s.controller["implementation"] == "binding"


@pytest.mark.parametrize("extra, key", [
    ("[controller]\nvariant = 'full'\ngain = 3\n", None),  # duplicate table: TOML error
    ("[sensor]\nencoder_bits = 17\n", "[sensor] encoder_bits"),
    ("[simulaton]\nperiod = 0.001\n", "simulaton"),
    ("[simulation]\nperiod = '1 m'\n", "[simulation] period"),
    ("[simulation]\nperiod = '1 kg'\n", "[simulation] period"),
    ("[simulation]\nperiod = 0.0\n", "[simulation] period"),
    ("[simulation]\nsettle_time = -1.0\n", "[simulation] settle_time"),
    ("[sensor]\ndelay_steps = -1\n", "[sensor] delay_steps"),
    ("[sensor]\ndelay_steps = 1.5\n", "[sensor] delay_steps"),
    ("[sensor]\nnoise_std = '1 N.m'\n", "[sensor] noise_std"),
    ("[plant]\nfmi_version = 4\n", "[plant] fmi_version"),
    ("[model_error]\ninertia = '-95 %'\n", "[model_error] inertia"),
    ("[model_error]\npayload = 'lots'\n", "[model_error] payload"),
    ("[bounds]\nmax_tracking_error_mm = '2 s'\n", "[bounds] max_tracking_error_mm"),
    ("[actuator]\ntau_max = -1.0\n", "[actuator] tau_max"),
    ("[montecarlo]\nsamples = 0\n", "[montecarlo] samples"),
])
def test_bad_keys_and_values_are_named(scen_dir: Path, extra: str, key: str | None) -> None:
    with pytest.raises(sc.ScenarioError) as e:
        sc.load(write(scen_dir, GOOD + extra))
    assert str(scen_dir / "s.toml") in str(e.value)
    if key is not None:
        assert key in str(e.value)


def test_controller_checks(scen_dir: Path) -> None:
    with pytest.raises(sc.ScenarioError, match=r"\[controller\] variant"):
        sc.load(write(scen_dir, GOOD.replace("multimodel", "pid")))
    with pytest.raises(sc.ScenarioError, match=r"\[controller\] wn"):
        sc.load(write(scen_dir, GOOD + "wn = 0.0\n"))
    with pytest.raises(sc.ScenarioError, match=r"kappa_off"):
        sc.load(write(scen_dir, GOOD + "kappa_on = 0.1\nkappa_off = 0.2\n"))
    with pytest.raises(sc.ScenarioError, match=r"missing key \[controller\] variant"):
        sc.load(write(scen_dir, GOOD.replace('variant = "multimodel"', "")))


def test_trajectory_missing_or_ambiguous(scen_dir: Path) -> None:
    no_traj = GOOD.replace('[trajectory]\nfile = "traj.csv"\n', "")
    with pytest.raises(sc.ScenarioError, match=r"\[trajectory\] needs exactly one"):
        sc.load(write(scen_dir, no_traj))
    with pytest.raises(sc.ScenarioError, match=r"\[trajectory\] needs exactly one"):
        sc.load(write(scen_dir, GOOD.replace('file = "traj.csv"', 'file = "traj.csv"\nvariant = "naive"')))
    with pytest.raises(sc.ScenarioError, match=r"\[trajectory\] file .*nope.csv.* does not exist"):
        sc.load(write(scen_dir, GOOD.replace("traj.csv", "nope.csv")))
    with pytest.raises(sc.ScenarioError, match=r"\[trajectory\] variant"):
        sc.load(write(scen_dir, no_traj + '[trajectory]\nvariant = "fast"\n'))


def test_override_is_validated(scen_dir: Path) -> None:
    s = sc.load(write(scen_dir, GOOD))
    assert s.with_changes("plant", fmi_version=3).plant["fmi_version"] == 3
    with pytest.raises(sc.ScenarioError, match=r"\[plant\] fmi_version"):
        s.with_changes("plant", fmi_version=1)
    with pytest.raises(sc.ScenarioError, match=r"unknown key \[plant\] version"):
        s.with_changes("plant", version=3)


def test_cli_rejects_bad_scenario_before_simulating(scen_dir: Path, monkeypatch: pytest.MonkeyPatch,
                                                    capsys: pytest.CaptureFixture) -> None:
    import co_sim.master

    def no_sim(*a, **k):  # a bad file must never reach the simulation
        raise AssertionError("simulate() called for a bad scenario")

    monkeypatch.setattr(co_sim.master, "simulate", no_sim)
    bad = write(scen_dir, GOOD + "[sensor]\ndelay = 2\n")
    out = scen_dir / "out"
    assert main(["run", str(bad), "--out", str(out)]) == 2
    assert "[sensor] delay" in capsys.readouterr().err
    assert not out.exists()
