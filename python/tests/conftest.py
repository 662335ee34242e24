"""Shared paths and helpers: the repository's own data, and the `mend` CLI
built by `cargo build` (the byte-for-byte comparisons run it)."""

import os
import shutil
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
DATA = REPO / "tests" / "data"
EXAMPLES = REPO / "examples"


def mend_cli():
    """The CLI binary: $MEND_BIN, else the workspace's debug or release build."""
    for candidate in (os.environ.get("MEND_BIN"), REPO / "target/debug/mend", REPO / "target/release/mend"):
        if candidate and Path(candidate).is_file():
            return str(candidate)
    return shutil.which("mend")


@pytest.fixture(scope="session")
def cli():
    binary = mend_cli()
    if binary is None:
        pytest.fail("the mend CLI is not built: run `cargo build -p mend-cli` (or set MEND_BIN)")

    def run(*args, check=True):
        out = subprocess.run([binary, *map(str, args)], capture_output=True, text=True)
        if check and out.returncode != 0:
            raise AssertionError(f"mend {' '.join(map(str, args))} failed ({out.returncode}):\n{out.stderr}")
        return out

    return run
