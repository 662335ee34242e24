"""The README's Python examples run as written, from the repository's root."""

import re
import subprocess
import sys

from conftest import REPO

HEADING = "### A recovery in ten lines"


def readme_blocks():
    """The Python blocks of the README's Python section, in order."""
    text = (REPO / "README.md").read_text().split(HEADING, 1)[1].split("\n## ", 1)[0]
    return re.findall(r"```python\n(.*?)```", text, re.S)


def run(code):
    out = subprocess.run([sys.executable, "-c", code], cwd=REPO, capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    return out.stdout


def test_the_ten_line_recovery_runs_as_written():
    recovery = readme_blocks()[0]
    assert len([line for line in recovery.splitlines() if line.strip()]) <= 10
    out = run(recovery)
    assert "[\"p_stone_t0 -> p_stone_t0'\"]" in out
    assert "place4 ['block: ee -> t0']" in out


def test_the_run_example_runs_after_it(tmp_path):
    recovery, example = readme_blocks()[:2]
    out = run(recovery + example.replace('"run.jsonl"', repr(str(tmp_path / "run.jsonl"))))
    assert "ok 3 ['place4', 'move3', 'move4', 'move5']" in out
    assert (tmp_path / "run.jsonl").exists()
