"""Runs with contacts and metrics from Python carry what the CLI writes: the contact columns
(`detail`; `contact1, contact2, lambda1, lambda2`), the summary's `contacts` block and
metrics, and the sweep's runs.csv columns, all equal to the CLI's files; the text columns
are categoricals with fixed categories (the sets docs/outputs.md lists)."""

from __future__ import annotations

import re
import numpy as np
import pandas as pd
import pytest

import oosim
from oosim import _run

from conftest import ROOT, assert_frames_are_csv_files, assert_summary_is_summary_json, cli

PUSH = ROOT / "scenarios" / "contact" / "push_trapezoid.toml"
WAYPOINTS = ROOT / "scenarios" / "examples" / "waypoints_sine.toml"
PRESSING = ROOT / "tests" / "fixtures" / "reach" / "pressing_stop.toml"
PUSH_SWEEP = ROOT / "scenarios" / "sweeps" / "push_preload.toml"
OUTPUTS_MD = ROOT / "docs" / "outputs.md"

CONTACT_COLUMNS = ["contact1", "contact2", "lambda1", "lambda2"]

# (file, key, value): the file with the key set (none: as it is). The push trapezoid with a
# 20 N preload loses and remakes its contacts (`contact_lost`, `contact_made`, `open`); the
# robot 0.01 m behind the body hits its stop and locks (`impact` with its `detail`,
# `stop_locked`, `locked_0` with its constraint force), sampled every 0.05 s.
CASES = {
    "push_trapezoid": (PUSH, None, None),
    "waypoints_sine": (WAYPOINTS, None, None),
    "push_preload_20": (PUSH, "controller.preload", 20.0),
    "pressing_stop": (PRESSING, "output.step", 0.05),
}


@pytest.fixture(scope="module", params=sorted(CASES))
def cli_and_python(request, oosim_bin, tmp_path_factory):
    """One case run by the CLI (into a directory) and by `oosim.run`, from the same file."""
    tmp = tmp_path_factory.mktemp(request.param)
    path, key, value = CASES[request.param]
    if key is not None:
        edited = tmp / f"{request.param}.toml"
        edited.write_text(oosim.Scenario.from_file(path).set(key, value).to_toml())
        path = edited
    out = tmp / "cli"
    cli(oosim_bin, "run", str(path), "--out", str(out), "--reproducible", "--quiet")
    return request.param, out, oosim.run(path, reproducible=True)


def test_summary_with_contacts_and_metrics_is_summary_json(cli_and_python):
    _, out, run = cli_and_python
    assert_summary_is_summary_json(run.summary, out)
    # The blocks under test are there (were a key missing on both sides, nothing would be
    # compared): the contacts block, and the metrics.
    for key in ["contacts", "settling_time", "overshoot", "peak_manipulator_force"]:
        assert key in run.summary, key
    assert set(run.summary["contacts"]) >= {"impacts", "time_locked", "contact_losses"}


def test_frames_with_contact_columns_are_the_csv_files(cli_and_python):
    _, out, run = cli_and_python
    assert_frames_are_csv_files(run, out)
    assert list(run.trajectory.columns[-4:]) == CONTACT_COLUMNS
    assert list(run.events.columns[:5]) == ["t", "kind", "actuator", "value", "detail"]


def test_to_dir_with_contacts_writes_the_cli_bytes(cli_and_python, tmp_path):
    _, out, run = cli_and_python
    files = run.to_dir(tmp_path / "py")
    for name in files:
        assert (tmp_path / "py" / name).read_bytes() == (out / name).read_bytes(), name


def test_contact_events_and_states_are_there(cli_and_python):
    """What the cases are for is in the frames under test (were it not, the comparisons
    with the files would compare nothing of it)."""
    case, _, run = cli_and_python
    ev, tr = run.events, run.trajectory
    kinds = set(ev["kind"])
    for k in (1, 2):
        # A constraint force only where an arm is locked.
        state, lam = tr[f"contact{k}"], tr[f"lambda{k}"]
        assert (lam[~state.isin(["locked_0", "locked_reach"])] == 0.0).all()
    if case == "push_preload_20":
        assert {"contact_lost", "contact_made"} <= kinds
        assert (tr["contact1"] == "open").any()
        made = ev[ev["kind"] == "contact_made"]
        assert (made["detail"] > 0).all()  # the closing speed (m/s)
    if case == "pressing_stop":
        assert {"impact", "stop_locked"} <= kinds
        impact = ev[ev["kind"] == "impact"].iloc[0]
        assert impact["actuator"] == "arm1" and impact["detail"] > 0
        locked = tr["contact1"] == "locked_0"
        assert locked.any() and (tr.loc[locked, "lambda1"] != 0).all()


def documented_kinds() -> list:
    """The event kinds of docs/outputs.md's table of kinds, in its order."""
    text = OUTPUTS_MD.read_text()
    table = text[text.index("| kind | when | value |") :].split("\n\n")[0].splitlines()[2:]
    kinds = []
    for line in table:
        first = line.split("|")[1]
        kinds += re.findall(r"`([a-z0-9_]+)`", re.sub(r"\(.*?\)", "", first))
    return kinds


def test_text_columns_have_the_documented_categories():
    kinds = documented_kinds()
    assert len(kinds) == 19 and "impact" in kinds and "contact_made" in kinds
    a, b = oosim.run(PUSH).events, oosim.run(PRESSING).events
    for frame in (a, b):
        assert list(frame["kind"].cat.categories) == kinds
        assert "" in frame["actuator"].cat.categories
    # Two runs' kinds share one dtype: they concatenate without turning into objects.
    both = pd.concat([a, b], ignore_index=True)
    assert isinstance(both["kind"].dtype, pd.CategoricalDtype)
    states = oosim.run(PUSH).trajectory["contact1"].cat.categories
    assert list(states) == ["stroke", "locked_0", "locked_reach", "open"]


def test_trajectory_block_is_the_extensions_bytes_without_a_copy():
    run = oosim.run(PUSH)
    raw = run._raw["trajectory"]
    frame = run.trajectory
    buffer = np.frombuffer(raw["data"], dtype="<f8")
    for col in raw["names"]:
        assert np.shares_memory(frame[col].to_numpy(), buffer), col


def test_sweep_with_contacts_gives_the_runs_csv_of_oosim_sweep(oosim_bin, tmp_path):
    """push_preload.toml (48 runs, two bases with contacts): the runs.csv text `oosim sweep`
    writes, with the contact and metric columns."""
    cli(oosim_bin, "sweep", str(PUSH_SWEEP), "--out", str(tmp_path / "cli"), "--quiet")
    expected = (tmp_path / "cli" / "runs.csv").read_text()
    header = expected.splitlines()[0].split(",")
    for col in ["settling_time", "overshoot", "contact_losses"]:
        assert any(h.startswith(col) for h in header), col
    assert oosim.sweep_csv(PUSH_SWEEP, jobs=2) == expected
    frame = oosim.sweep(PUSH_SWEEP, jobs=2)
    pd.testing.assert_frame_equal(frame, oosim.read_runs(expected))
    assert len(frame) == 48


def test_rigid_body_files_have_no_contact_columns():
    """The contact columns belong to free flyers with stops only: the rigid body's files
    have none, as the CLI's writer decides."""
    rigid = ROOT / "scenarios" / "paper" / "fig11ac_pd_trapezoid.toml"
    run = oosim.run(rigid)
    assert not set(CONTACT_COLUMNS) & set(run.trajectory.columns)
    assert "detail" not in run.events.columns


def test_frames_from_blocks_equal_the_constructors_frames(monkeypatch):
    """The two ways a frame is assembled (from blocks where pandas allows, else by the
    DataFrame constructor and inserts) give equal frames: columns, dtypes, values."""
    scenario = oosim.Scenario.from_file(PRESSING).set("output.step", 0.05)
    run = oosim.run(scenario)
    fast = (run.trajectory, run.events)
    monkeypatch.setattr(_run, "_from_blocks", None)
    again = oosim.run(scenario)
    for a, b in zip(fast, (again.trajectory, again.events)):
        assert len(a) > 0
        pd.testing.assert_frame_equal(a, b)
