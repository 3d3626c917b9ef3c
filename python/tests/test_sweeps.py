"""Sweeps from Python give the rows of `oosim sweep`: in memory on threads, and as Dask tasks
on a dask.distributed LocalCluster with 2 workers (200-run Monte Carlo); Ctrl-C interrupts a
long sweep; the GIL is released while runs go on."""

from __future__ import annotations

import textwrap
import threading
import time
from pathlib import Path

import pandas as pd
import pytest

import oosim
from oosim.distributed import run_sweep, run_sweep_csv

from conftest import PAPER, ROOT, cli, interrupted

MC = ROOT / "scenarios" / "sweeps" / "robustness_mc.toml"
GRID = ROOT / "scenarios" / "sweeps" / "trigger_gain_grid.toml"


def monte_carlo(tmp_path: Path, runs: int) -> Path:
    """robustness_mc.toml with `runs` draws, the base given by its absolute path."""
    text = MC.read_text()
    text = text.replace('base = "../paper/', f'base = "{PAPER}/').replace("runs = 1000", f"runs = {runs}")
    assert f"runs = {runs}" in text and str(PAPER) in text
    p = tmp_path / f"mc{runs}.toml"
    p.write_text(text)
    return p


@pytest.fixture(scope="module")
def mc200(tmp_path_factory, oosim_bin):
    """The 200-run Monte Carlo and the runs.csv `oosim sweep` writes for it."""
    tmp = tmp_path_factory.mktemp("mc200")
    path = monte_carlo(tmp, 200)
    cli(oosim_bin, "sweep", str(path), "--out", str(tmp / "cli"), "--quiet")
    return path, (tmp / "cli" / "runs.csv").read_text()


def test_dask_local_cluster_gives_the_rows_of_oosim_sweep(mc200):
    from dask.distributed import Client, LocalCluster

    path, expected = mc200
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=False, dashboard_address=None) as cluster:
        with Client(cluster) as client:
            assert len(client.nthreads()) == 2
            text = run_sweep_csv(path, client, batch_size=16)
            frame = run_sweep(path, client)
    assert text == expected
    assert frame["run"].tolist() == list(range(200))
    pd.testing.assert_frame_equal(frame, oosim.read_runs(expected))
    assert (frame["status"] == "ok").sum() > 0


def test_sweep_in_memory_gives_the_rows_of_oosim_sweep_whatever_the_threads(mc200):
    path, expected = mc200
    assert oosim.sweep_csv(path, jobs=2) == expected
    small = oosim.SweepPlan.from_file(path)
    rows = small.run_rows([5, 3, 4], jobs=1)
    lines = expected.splitlines()
    assert small.csv(rows).splitlines() == [lines[0], lines[4], lines[5], lines[6]]


def test_grid_with_two_bases_equals_oosim_sweep(tmp_path, oosim_bin):
    cli(oosim_bin, "sweep", str(GRID), "--out", str(tmp_path / "cli"), "--quiet")
    expected = (tmp_path / "cli" / "runs.csv").read_text()
    frame = oosim.sweep(GRID)
    pd.testing.assert_frame_equal(frame, oosim.read_runs(expected))
    assert set(frame["base"]) == {"pd", "manipulators"}


def test_plan_rebuilt_from_sources_reads_no_file(tmp_path):
    path = monte_carlo(tmp_path, 4)
    plan = oosim.SweepPlan.from_file(path)
    file, text, bases = plan.sources()
    again = oosim.SweepPlan.from_sources(file, text, bases)
    assert again.fingerprint == plan.fingerprint
    assert again.emit(3) == plan.emit(3)


def test_emit_prints_what_the_cli_prints(tmp_path, oosim_bin):
    path = monte_carlo(tmp_path, 4)
    plan = oosim.SweepPlan.from_file(path)
    assert plan.emit(2) == cli(oosim_bin, "sweep", str(path), "--emit", "2").stdout


def test_sweep_from_a_dict(tmp_path):
    spec = {
        "name": "k_grid",
        "base": str(PAPER / "fig11ac_pd_trapezoid.toml"),
        "param": [{"name": "kp", "key": "controller.kp", "values": [400.0, 580.0]}],
    }
    frame = oosim.sweep(spec, jobs=1)
    assert list(frame["kp"]) == [400.0, 580.0]
    # Each row is the run of the base with that key set.
    base = oosim.Scenario.from_file(PAPER / "fig11ac_pd_trapezoid.toml")
    for kp, impulse in zip(frame["kp"], frame["thruster_impulse"]):
        assert oosim.run(base.set("controller.kp", kp)).summary["thruster_impulse"] == impulse


def test_bad_sweep_file_raises_scenario_error_with_line_and_key(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text(f'base = "{PAPER / "fig09_10_robust.toml"}"\nrunz = 5\n')
    with pytest.raises(oosim.ScenarioError) as info:
        oosim.sweep(path)
    assert (info.value.line, info.value.column, info.value.key) == (2, 1, "runz")


def test_ctrl_c_interrupts_a_long_sweep(tmp_path):
    path = monte_carlo(tmp_path, 1000)
    script = textwrap.dedent(
        f"""
        import sys, time, oosim
        print("start", flush=True)
        t = time.monotonic()
        try:
            oosim.sweep({str(path)!r}, jobs=1)
        except KeyboardInterrupt:
            print("interrupted after %.2f s" % (time.monotonic() - t), flush=True)
            sys.exit(3)
        print("finished", flush=True)
        """
    )
    status, out, _ = interrupted(script, timeout=60)
    assert status == 3, out
    assert out.startswith("interrupted after")


def test_gil_is_released_while_simulating(tmp_path):
    # A sweep runs on a worker thread; the main thread keeps counting in Python meanwhile.
    # Were the GIL held through the runs, the counter would stand still until they ended.
    plan = oosim.SweepPlan.from_file(monte_carlo(tmp_path, 8))
    worker = threading.Thread(target=plan.run_rows, args=(list(range(8)), 1))
    ticks_while_running = 0
    worker.start()
    while worker.is_alive():
        ticks_while_running += 1
        time.sleep(0.001)
    worker.join()
    assert ticks_while_running > 50
