"""Fixtures: the repository, and the `oosim` command-line program the Python results are
checked against (the independent reference: the same crates through the CLI's own writers)."""

from __future__ import annotations

import json
import math
import os
import signal
import struct
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest

import oosim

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


def bits(v):
    """A summary value with floats as their bit patterns, so that -0.0, NaN and the last
    ulp all count; lists and dicts (the `contacts` block) compared member by member."""
    if isinstance(v, float):
        return ("f64", struct.pack("<d", v))
    if isinstance(v, list):
        return [bits(x) for x in v]
    if isinstance(v, dict):
        return {k: bits(x) for k, x in v.items()}
    return (type(v).__name__, v)


def assert_summary_is_summary_json(summary: dict, out: Path) -> None:
    """`summary` holds the keys of `out/summary.json` in its order, each value bit for bit."""
    expected = json.loads((out / "summary.json").read_text())
    assert list(summary) == list(expected)
    for key, value in expected.items():
        assert bits(summary[key]) == bits(value), key
        if isinstance(value, dict):
            assert list(summary[key]) == list(value), key


def assert_frames_are_csv_files(run: "oosim.Run", out: Path) -> None:
    """`run.trajectory` and `run.events` hold the columns, rows and values of the CLI's
    trajectory.csv and events.csv in `out`: numbers equal (NaN where the file has an empty
    field), text columns categorical with the file's text ("" where the file's field is
    empty)."""
    for name, frame in [("trajectory", run.trajectory), ("events", run.events)]:
        ref = pd.read_csv(out / f"{name}.csv", **oosim.READ_CSV_EXACT)
        assert list(frame.columns) == list(ref.columns), name
        assert len(frame) == len(ref) > 0, name
        for col in ref.columns:
            a, b = frame[col], ref[col]
            if col in TEXT_COLUMNS:
                assert isinstance(a.dtype, pd.CategoricalDtype), (name, col)
                text = [str(x) if x == x else "" for x in b.tolist()]
                assert a.astype(str).tolist() == text, (name, col)
            else:
                assert a.dtype == "float64" and pd.api.types.is_numeric_dtype(b.dtype), (name, col)
                same = [(x == y) or (math.isnan(x) and math.isnan(y)) for x, y in zip(a, b)]
                assert all(same), (name, col)


#: The columns of events.csv and trajectory.csv that hold text (docs/outputs.md).
TEXT_COLUMNS = {"kind", "actuator", "contact1", "contact2"}


def interrupted(script: str, after: float = 1.0, timeout: float = 120.0):
    """Runs `script` in a fresh Python; once it prints its first line ("start"), waits
    `after` s and sends SIGINT (Ctrl-C). Returns (exit status, the rest of its output, s
    from the signal to its exit)."""
    p = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, text=True)
    assert p.stdout.readline().strip() == "start"
    time.sleep(after)
    sent = time.monotonic()
    p.send_signal(signal.SIGINT)
    out, _ = p.communicate(timeout=timeout)
    return p.returncode, out, time.monotonic() - sent
