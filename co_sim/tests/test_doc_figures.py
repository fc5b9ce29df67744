"""The docs' result figures come from the code (issue 13): every generated block of the READMEs
is what docs/figures/figures.json renders, every image they show from docs/figures/ is the one
the figures step copied from a demo result, and figures.json holds what the code produces
today (the cheap experiments are run again)."""
from __future__ import annotations

import json
import re
import shutil
from pathlib import Path

import pytest

from co_sim import doc_figures as df


def test_every_doc_block_is_what_figures_json_renders():
    assert df.check() == []
    expected = {"README.md": {"experiments", "band-study", "workspace", "ideal-torques"},
                "co_sim/README.md": {"experiments", "band-study", "ideal-torques"},
                "trajectories/README.md": {"planner", "workspace", "ideal-torques"},
                "controller/README.md": {"failed-crossings"}}
    for doc in df.DOCS:
        assert expected[str(doc.relative_to(df.REPO_ROOT))] <= set(df.blocks_in(doc.read_text())), doc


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


def test_every_doc_image_is_the_one_copied_from_a_demo_result():
    assert df.image_problems() == []
    shown = {n for doc in df.IMAGE_DOCS for n in df.IMAGE_REF.findall(doc.read_text())}
    assert shown == set(df.IMAGES), "every image of docs/figures is shown by a README"


def test_an_image_typed_in_by_hand_or_not_from_the_demo_fails(tmp_path):
    figs = tmp_path / "figures"
    figs.mkdir()
    (figs / "figures.json").write_text(df.FIGURES_FILE.read_text())
    for name in df.IMAGES:
        shutil.copy(df.FIGURES_FILE.parent / name, figs / name)
    doc = tmp_path / "README.md"
    doc.write_text("![w](docs/figures/workspace.png)\n![x](docs/figures/extra.png)\n")
    (figs / "workspace.png").write_bytes(b"not the copied file")
    bad = df.image_problems((doc,), figs / "figures.json")
    assert any("extra.png is not written by the figures step" in b for b in bad), bad
    assert any("workspace.png is not the file the figures step copied" in b for b in bad), bad
    assert any("robust_kappa.png is referenced by no doc" in b for b in bad), bad


def test_the_figures_step_copies_each_image_from_what_the_demo_report_shows(tmp_path):
    results, dest = tmp_path / "results", tmp_path / "figures"
    dest.mkdir()
    for src in df.IMAGES.values():
        (results / src).parent.mkdir(parents=True, exist_ok=True)
        (results / src).write_bytes(src.encode())
    links = [f"![i]({src})" for src in df.IMAGES.values()]
    (results / "REPORT.md").write_text("\n".join(links[1:]))   # the first is not shown
    with pytest.raises(df.FiguresError, match=f"does not show {re.escape(list(df.IMAGES.values())[0])}"):
        df.copy_images(results, dest)
    (results / "REPORT.md").write_text("\n".join(links))
    rec = df.copy_images(results, dest)
    for name, src in df.IMAGES.items():
        if name == "montecarlo.png" and df.MONTECARLO_FULL.joinpath(name).is_file():
            continue
        assert (dest / name).read_bytes() == src.encode()
        assert rec[name]["source"].endswith(src)


@pytest.mark.parametrize("block", ["ideal-torques", "workspace"])
def test_a_changed_number_in_a_prose_block_fails(tmp_path, block):
    doc = tmp_path / "README.md"
    text = df.DOCS[2].read_text()                   # trajectories/README.md has both
    body = df.blocks_in(text)[block]
    number = re.search(r"\d\.\d+", body)[0]
    changed = number[:-1] + str((int(number[-1]) + 1) % 10)
    doc.write_text(text.replace(body, body.replace(number, changed, 1), 1))
    bad = df.check((doc,), df.FIGURES_FILE)
    assert len(bad) == 1 and repr(block) in bad[0], bad
