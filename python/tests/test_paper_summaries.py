"""The Python face gives the CLI's numbers: for every paper scenario, the summary equals
summary.json bit for bit, the DataFrames equal the CSV files, and Run.to_dir writes the
CLI's bytes."""

from __future__ import annotations

from pathlib import Path

import pytest

import oosim

from conftest import PAPER, assert_frames_are_csv_files, assert_summary_is_summary_json, cli

SCENARIOS = sorted(PAPER.glob("*.toml"))


def test_there_are_paper_scenarios():
    assert len(SCENARIOS) >= 6


@pytest.mark.parametrize("path", SCENARIOS, ids=lambda p: p.stem)
def test_summary_equals_cli_summary_json_bit_for_bit(path: Path, oosim_bin, tmp_path):
    out = tmp_path / "cli"
    cli(oosim_bin, "run", str(path), "--out", str(out), "--reproducible", "--quiet")
    run = oosim.run(oosim.Scenario.from_file(path), reproducible=True)
    assert_summary_is_summary_json(run.summary, out)


@pytest.mark.parametrize("path", SCENARIOS, ids=lambda p: p.stem)
def test_dataframes_equal_cli_csv_files(path: Path, oosim_bin, tmp_path):
    out = tmp_path / "cli"
    cli(oosim_bin, "run", str(path), "--out", str(out), "--reproducible", "--quiet")
    assert_frames_are_csv_files(oosim.run(path, reproducible=True), out)


def test_to_dir_writes_the_cli_bytes(oosim_bin, tmp_path):
    path = PAPER / "fig11ac_pd_trapezoid.toml"
    cli(oosim_bin, "run", str(path), "--out", str(tmp_path / "cli"), "--reproducible", "--quiet")
    files = oosim.run(path, reproducible=True).to_dir(tmp_path / "py")
    assert sorted(files) == ["events.csv", "summary.json", "trajectory.csv"]
    for name in files:
        assert (tmp_path / "py" / name).read_bytes() == (tmp_path / "cli" / name).read_bytes(), name
