"""The README's first-hour commands work, in the order shown, after `make` (issue 13).

The command lines are extracted from README.md itself (the indented block after "a first
hour in four commands"), so the test cannot drift from what a newcomer reads. They run in
a scratch folder that mirrors the repository (symlinks), so their runs/ stays out of it.
"""
from __future__ import annotations

import shlex
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
MARK = "a first hour in four commands"


def readme_commands(text: str) -> list[str]:
    """The indented command lines of the block after MARK (backslash continuations joined)."""
    after = text[text.index(MARK):].split("\n")
    lines, started = [], False
    for ln in after[1:]:
        if ln.startswith("    "):
            started = True
            lines.append(ln.strip())
        elif started and ln.strip():
            break
    cmds, cur = [], ""
    for ln in lines:
        cur += ln.rstrip("\\").strip() + " "
        if not ln.endswith("\\"):
            cmds.append(cur.split(" #")[0].strip())
            cur = ""
    return [c for c in cmds if c]


def test_the_block_is_found_and_runnable_as_written():
    cmds = readme_commands((ROOT / "README.md").read_text())
    assert len(cmds) == 4, cmds
    assert all("{" not in c and "FILE" not in c for c in cmds), "placeholders in the README's commands"


def test_the_readme_commands_run_in_order(tmp_path):
    for entry in ROOT.iterdir():
        if entry.name not in ("runs", ".git"):
            (tmp_path / entry.name).symlink_to(entry)
    for cmd in readme_commands((ROOT / "README.md").read_text()):
        r = subprocess.run(shlex.split(cmd), cwd=tmp_path, capture_output=True, text=True, timeout=300)
        assert r.returncode == 0, f"README command failed: {cmd}\n{r.stderr[-2000:]}"
    assert (tmp_path / "runs" / "robust" / "summary.json").is_file()
    assert (tmp_path / "runs" / "bench-plots" / "summary.json").is_file()
