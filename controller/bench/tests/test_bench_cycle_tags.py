"""Each cycle's TPDOs are tagged with the cycle of the window they arrived in, and the law never
gets a set that mixes cycles (cia402.c: take_cyclic, cia402_collect, cia402_stale_reason).

The compact TPDO (position i32 + velocity i32) is full: no counter fits in it. A TPDO is
cycle k's when it arrives in cycle k's window (after SYNC k, before the window closes); after
a stale cycle or a late frame the master waits for the window's end, and a second frame of the
same TPDO in one window means one of them answers an earlier SYNC: the axis is stale again.

The drives here (virtual_drives, --fault) misbehave once at t = 0.25 s, where both joints move
by several encoder counts per cycle: one drive answers one SYNC late (its TPDO leaves after
the next SYNC, just before that SYNC's own), or one drive skips a SYNC. They trace which SYNC's
position each TPDO carried; the log must pair, on every row, both joints of one SYNC. The
master reports the stale axis on its first miss (node, cycle, what arrived), holds the last
complete cycle, and with tpdo_max_missed = 1 stops there.

Not covered (no counter in the frame): a drive that stays one SYNC behind for good, each of
its windows holding exactly one frame, is indistinguishable from a drive on time; CiA 301's
synchronous window length 0x1007 ([cia402] sync_window), which the master writes, is what
makes a real drive drop a TPDO it could not send in time.
"""
from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from .harness import base_config, check_log_complete, crossed, run_on_drives

COUNTS = 131072
INJECT_AT = 0.25


def _run(tmp: Path, traj: Path, fault: str, max_missed: int = 3):
    cfg = base_config("cia402", "free")
    cfg["cia402"].update(tpdo_timeout="50 ms", tpdo_max_missed=max_missed)
    run, events = run_on_drives(tmp, cfg, traj, ["--fault", fault], "tags")
    trace = [e for e in events if e["event"] == "tpdo"]
    assert trace, "the drives traced no TPDO around the injection"
    return run, trace


def _by_sync(trace: list[dict], node: int) -> dict[int, int]:
    """SYNC number -> the position (counts) sampled at it, as drive `node` sent it."""
    return {e["sampled"]: e["position"] for e in trace if e["node"] == node}


def _assert_never_mixed(run, trace: list[dict]) -> int:
    """Every log row whose joint 1 is a traced sample carries joint 2 of the same SYNC; returns
    how many rows were checked."""
    p1, p2 = _by_sync(trace, 1), _by_sync(trace, 2)
    syncs = sorted(set(p1) & set(p2))
    assert len(syncs) >= 20, syncs
    # the check can fail: each SYNC's positions differ from the next one's on both joints
    for a, b in zip(syncs, syncs[1:]):
        assert p1[a] != p1[b] and p2[a] != p2[b], (a, b, p1[a], p1[b], p2[a], p2[b])
    sync_of = {p1[n]: n for n in syncs}
    log = run.log()
    c1 = np.round(log["q1"] * COUNTS / (2 * np.pi)).astype(np.int64)
    c2 = np.round(log["q2"] * COUNTS / (2 * np.pi)).astype(np.int64)
    checked = 0
    for row, (a, b) in enumerate(zip(c1, c2)):
        n = sync_of.get(int(a))
        if n is None:
            continue
        assert int(b) == p2[n], (f"row {row} (t = {log['t'][row]:.4f} s) mixes cycles: joint 1 of "
                                 f"SYNC {n}, joint 2 = {b}, SYNC {n}'s was {p2[n]}")
        checked += 1
    return checked


def _stale_notes(stderr: str) -> list[tuple[int, int, str]]:
    """(node, cycle, what arrived) of each stale note the master printed."""
    return [(int(m[1]), int(m[2]), m[3]) for m in
            re.finditer(r"stale, the law holds the last complete cycle: node (\d+): cycle (\d+): (.*)", stderr)]


# node 2 answers after node 1: the set looks complete once node 2's late frame is in, so only
# waiting for the window's end sees its second frame; node 1's second frame precedes node 2's
@pytest.mark.parametrize("node", [1, 2])
def test_drive_one_sync_late_detected_on_first_miss_never_mixed(crossing: Path, tmp_path: Path,
                                                                 node: int) -> None:
    run, trace = _run(tmp_path, crossing, f"tpdo-lag@{INJECT_AT}:{node}")
    assert run.returncode == 0, run.stderr
    log = check_log_complete(run)
    assert crossed(log)
    lag = [e for e in trace if e["sampled"] != e["sync"]]
    assert len(lag) == 1 and lag[0]["node"] == node and lag[0]["sync"] == lag[0]["sampled"] + 1, lag
    k = lag[0]["sampled"]
    assert _assert_never_mixed(run, trace) >= 20
    notes = _stale_notes(run.stderr)
    # the first miss is known in its own cycle; the next window holds two frames (the late one
    # and its own): stale too, as neither can be told apart; then the axis is back
    assert notes[:2] == [(node, k, "TPDO1: nothing arrived in the window"),
                         (node, k + 1, "TPDO1: 2 frames in one window (one answers an earlier SYNC)")], notes
    assert len(notes) == 2, notes
    stats = [ln for ln in run.trailer() if ln.startswith("stats cycles")][0]
    assert re.search(r"\bstale 2\b", stats), stats


def test_drive_skipping_a_sync_detected_on_first_miss_never_mixed(crossing: Path, tmp_path: Path) -> None:
    run, trace = _run(tmp_path, crossing, f"tpdo-loss@{INJECT_AT}:2x1")
    assert run.returncode == 0, run.stderr
    log = check_log_complete(run)
    assert crossed(log)
    sent2 = sorted(_by_sync(trace, 2))
    missing = sorted(set(range(sent2[0], sent2[-1] + 1)) - set(sent2))
    assert len(missing) == 1, missing
    notes = _stale_notes(run.stderr)
    assert notes == [(2, missing[0], "TPDO1: nothing arrived in the window")], notes
    stats = [ln for ln in run.trailer() if ln.startswith("stats cycles")][0]
    assert re.search(r"\bstale 1\b", stats), stats
    assert _assert_never_mixed(run, trace) >= 20


def test_first_miss_is_a_fault_with_tpdo_max_missed_1(crossing: Path, tmp_path: Path) -> None:
    run, trace = _run(tmp_path, crossing, f"tpdo-lag@{INJECT_AT}:2", max_missed=1)
    assert run.returncode == 1, run.stderr
    k = [e for e in trace if e["sampled"] != e["sync"]][0]["sampled"]
    assert (f"node 2: cycle {k}: TPDO1: nothing arrived in the window: missing or late for 1 "
            "consecutive cycles") in run.stderr, run.stderr
    log = check_log_complete(run)
    assert log["fault_code"][-1] == 103 and log["tau1"][-1] == 0.0 and log["tau2"][-1] == 0.0


RATED_NM = 1.5  # the virtual drives' rated torque (0x6076): 0x6077 is in per mille of it


@pytest.mark.parametrize("fault", ["tpdo-loss@0.23:2x1", "tpdo-lag@0.23:1"])
def test_stale_cycle_feeds_the_estimator_the_held_cycles_torque(crossing: Path, tmp_path: Path,
                                                                fault: str) -> None:
    """[estimator] applied_torque = true, pdo_layout = "full": 0x6077 is held in the last
    complete cycle's snapshot with the positions. On a stale cycle (one drive's TPDOs lost, or
    one SYNC late: two stale cycles) the estimator gets that cycle's torque on both axes, never
    the fresh frame the other drive sent in the stale window. The drives trace each TPDO's
    position and torque by the SYNC it sampled; the bench notes, per stale cycle, the applied
    torque it handed the estimator, and the log row the positions. The check can fail: the
    fresh frames' torque differs from the held cycle's (asserted)."""
    cfg = base_config("cia402", "free")
    cfg["cia402"].update(tpdo_timeout="50 ms", tpdo_max_missed=3, pdo_layout="full")
    cfg["estimator"] = {"enabled": True, "applied_torque": True}
    run, events = run_on_drives(tmp_path, cfg, crossing, ["--fault", fault], "applied")
    assert run.returncode == 0, run.stderr
    log = check_log_complete(run)
    assert crossed(log)
    trace = [e for e in events if e["event"] == "tpdo"]
    torque = {(e["node"], e["sampled"]): e["torque"] for e in trace}
    position = {(e["node"], e["sampled"]): e["position"] for e in trace}
    stale = _stale_notes(run.stderr)
    fed = [(float(m[1]), float(m[2]), float(m[3])) for m in re.finditer(
        r"t = ([0-9.]+) s: stale: the estimator's applied torque = \(([^,]+), ([^)]+)\) N.m", run.stderr)]
    assert stale and len(fed) == len(stale), (stale, fed)
    cycles = [c for _, c, _ in stale]
    assert cycles == list(range(cycles[0], cycles[0] + len(cycles))), cycles  # consecutive
    held = cycles[0] - 1  # the last complete cycle, held through them
    fresh_differs = 0
    for (node, cycle, _), (t, tau1, tau2) in zip(stale, fed):
        # what the estimator got: the held cycle's 0x6077 on both axes ...
        for axis, tau in ((1, tau1), (2, tau2)):
            assert abs(tau - torque[(axis, held)] * RATED_NM * 1e-3) < 1e-12, (
                f"stale cycle {cycle} (node {node}): axis {axis} torque {tau} N.m, the held cycle "
                f"{held}'s 0x6077 = {torque[(axis, held)]} per mille, the fresh frame's "
                f"{torque.get((axis, cycle))}")
        other = 2 if node == 1 else 1  # the drive whose frame of this SYNC came in time
        fresh_differs += torque[(other, cycle)] != torque[(other, held)]
        # ... with the held cycle's positions on the same row
        row = int(np.argmin(np.abs(log["t"] - t)))
        counts = [int(round(log[f"q{a}"][row] * COUNTS / (2 * np.pi))) for a in (1, 2)]
        assert counts == [position[(1, held)], position[(2, held)]], (row, counts, held)
    assert fresh_differs == len(stale), "a fresh frame carried the held cycle's torque: no test"
