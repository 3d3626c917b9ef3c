"""Fixtures: the repository, and the `oosim` command-line program the Python results are
checked against (the independent reference: the same crates through the CLI's own writers)."""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
PAPER = ROOT / "scenarios" / "paper"


@pytest.fixture(scope="session")
def oosim_bin() -> Path:
    """The CLI binary: $OOSIM_BIN, or target/debug/oosim brought up to date with cargo."""
    given = os.environ.get("OOSIM_BIN")
    if given:
        return Path(given)
    subprocess.run(
        ["cargo", "build", "--quiet", "--locked", "--bin", "oosim"], cwd=ROOT, check=True
    )
    target = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
    return target / "debug" / "oosim"


def cli(oosim_bin: Path, *args: str, expect: int = 0) -> subprocess.CompletedProcess:
    """Runs the CLI from the repository root; checks its exit status."""
    env = dict(os.environ, NO_COLOR="1")
    p = subprocess.run(
        [str(oosim_bin), *args], cwd=ROOT, capture_output=True, text=True, env=env
    )
    assert p.returncode == expect, f"oosim {' '.join(args)}: status {p.returncode}\n{p.stderr}"
    return p
