"""The Python face gives the CLI's numbers: for every paper scenario, the summary equals
summary.json bit for bit, the DataFrames equal the CSV files, and Run.to_dir writes the
CLI's bytes."""

from __future__ import annotations

import json
import math
import struct
from pathlib import Path

import pandas as pd  # noqa: F401  (the DataFrames under test are pandas')
import pytest

import oosim

from conftest import PAPER, cli

SCENARIOS = sorted(PAPER.glob("*.toml"))


def bits(v):
    """A summary value with floats as their bit patterns, so that -0.0, NaN and the last
    ulp all count."""
    if isinstance(v, float):
        return ("f64", struct.pack("<d", v))
    if isinstance(v, list):
        return [bits(x) for x in v]
    return (type(v).__name__, v)


def test_there_are_paper_scenarios():
    assert len(SCENARIOS) >= 6


@pytest.mark.parametrize("path", SCENARIOS, ids=lambda p: p.stem)
def test_summary_equals_cli_summary_json_bit_for_bit(path: Path, oosim_bin, tmp_path):
    out = tmp_path / "cli"
    cli(oosim_bin, "run", str(path), "--out", str(out), "--reproducible", "--quiet")
    expected = json.loads((out / "summary.json").read_text())
    run = oosim.run(oosim.Scenario.from_file(path), reproducible=True)
    assert list(run.summary) == list(expected)
    for key, value in expected.items():
        assert bits(run.summary[key]) == bits(value), key


@pytest.mark.parametrize("path", SCENARIOS, ids=lambda p: p.stem)
def test_dataframes_equal_cli_csv_files(path: Path, oosim_bin, tmp_path):
    out = tmp_path / "cli"
    cli(oosim_bin, "run", str(path), "--out", str(out), "--reproducible", "--quiet")
    run = oosim.run(path, reproducible=True)
    for name, frame in [("trajectory", run.trajectory), ("events", run.events)]:
        ref = pd.read_csv(out / f"{name}.csv", **oosim.READ_CSV_EXACT)
        assert list(frame.columns) == list(ref.columns), name
        assert len(frame) == len(ref) > 0, name
        for col in ref.columns:
            a, b = frame[col].to_numpy(), ref[col].to_numpy()
            if a.dtype == object:
                assert a.tolist() == [str(x) if x == x else "" for x in b.tolist()], (name, col)
            else:
                same = [(x == y) or (math.isnan(x) and math.isnan(y)) for x, y in zip(a, b)]
                assert all(same), (name, col)


def test_to_dir_writes_the_cli_bytes(oosim_bin, tmp_path):
    path = PAPER / "fig11ac_pd_trapezoid.toml"
    cli(oosim_bin, "run", str(path), "--out", str(tmp_path / "cli"), "--reproducible", "--quiet")
    files = oosim.run(path, reproducible=True).to_dir(tmp_path / "py")
    assert sorted(files) == ["events.csv", "summary.json", "trajectory.csv"]
    for name in files:
        assert (tmp_path / "py" / name).read_bytes() == (tmp_path / "cli" / name).read_bytes(), name
