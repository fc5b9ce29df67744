"""The docs' result figures come from the code (issue 13): every generated block of README.md
and co_sim/README.md is what docs/figures/figures.json renders, and figures.json holds what
the code produces today (the cheap experiments are run again)."""
from __future__ import annotations

import json
import re
import shutil
from pathlib import Path

import pytest

from co_sim import doc_figures as df


def test_every_doc_block_is_what_figures_json_renders():
    assert df.check() == []
    expected = {"README.md": {"experiments", "band-study"}, "trajectories": {"planner"}}
    for doc in df.DOCS:
        want = expected["trajectories" if doc.parent.name == "trajectories" else "README.md"]
        assert want <= set(df.blocks_in(doc.read_text())), doc


def test_the_check_fails_on_a_deliberately_changed_number(tmp_path):
    figs = json.loads(df.FIGURES_FILE.read_text())
    exp3 = df.EXPERIMENTS[2].cells(figs["experiment_3"])
    doc = tmp_path / "README.md"
    shutil.copy(df.DOCS[0], doc)
    text = doc.read_text()
    err = exp3[4]                                    # e.g. "0.343 mm"
    assert f"| {err} |" in text
    number = re.match(r"[\d.]+", err)[0]
    changed = number[:-1] + str((int(number[-1]) + 1) % 10)
    doc.write_text(text.replace(f"| {err} |", f"| {changed} mm |", 1))
    bad = df.check((doc,), df.FIGURES_FILE)
    assert len(bad) == 1 and "experiments" in bad[0] and str(doc) in bad[0]


def test_rewrite_restores_the_block_and_refuses_an_unknown_one(tmp_path):
    figs = json.loads(df.FIGURES_FILE.read_text())
    blocks = df.render_blocks(figs)
    empty = "x\n<!-- generated:experiments begin -->\n<!-- generated:experiments end -->\ny\n"
    assert df.blocks_in(df.rewrite(empty, blocks, "t"))["experiments"] == blocks["experiments"]
    with pytest.raises(df.FiguresError, match="unknown generated block 'nope'"):
        df.rewrite("<!-- generated:nope begin -->\n<!-- generated:nope end -->", blocks, "t")


@pytest.mark.slow
def test_the_committed_figures_are_what_the_code_produces(planner_trajectories):
    assert df.rerun_differences() == []
