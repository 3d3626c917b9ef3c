"""The rest of the API: set and get, to_toml round trip, the numpy fallback without pandas,
the HTML of a run, Ctrl-C during a run."""

from __future__ import annotations

import textwrap

import numpy as np

import oosim
from oosim import _run

from conftest import PAPER, interrupted

TRAPEZOID = PAPER / "fig05_06_trapezoid.toml"


def test_set_integers_for_floats_and_get_back():
    sc = oosim.Scenario.from_file(TRAPEZOID).set("controller.gains", [1, 2, 3])
    assert sc.get("controller.gains") == [1.0, 2.0, 3.0]
    assert all(isinstance(g, float) for g in sc.get("controller.gains"))
    assert sc.get("thrusters.trigger") == 40.0
    assert sc.get("thrusters.isp") is None  # optional and unset


def figures(summary: dict) -> dict:
    """A summary without its provenance hash (which names the source text, not the run)."""
    return {k: v for k, v in summary.items() if k != "scenario_sha256"}


def test_set_changes_the_run_as_editing_the_file_does(tmp_path):
    edited = TRAPEZOID.read_text().replace("trigger = 40.0", "trigger = 30.0")
    assert edited != TRAPEZOID.read_text()
    by_hand = tmp_path / "t30.toml"
    by_hand.write_text(edited)
    a = oosim.run(oosim.Scenario.from_file(TRAPEZOID).set("thrusters.trigger", 30.0), reproducible=True)
    b = oosim.run(by_hand, reproducible=True)
    # Same figures; only the provenance differs (the two sources are different texts).
    assert figures(a.summary) == figures(b.summary)
    assert a.summary["scenario_sha256"] != b.summary["scenario_sha256"]
    assert figures(a.summary) != figures(oosim.run(TRAPEZOID, reproducible=True).summary)


def test_to_toml_round_trips_to_the_same_scenario_and_run():
    sc = oosim.Scenario.from_file(TRAPEZOID)
    again = oosim.Scenario.from_toml(sc.to_toml(), name="again.toml")
    assert again == sc and again.file == "again.toml"
    assert figures(oosim.run(again, reproducible=True).summary) == figures(
        oosim.run(sc, reproducible=True).summary
    )


def test_without_pandas_tables_are_numpy_arrays(monkeypatch):
    monkeypatch.setattr(_run, "_pd", None)
    run = oosim.run(TRAPEZOID)
    traj, ev = run.trajectory, run.events
    assert isinstance(traj, dict) and isinstance(traj["e0"], np.ndarray)
    assert traj["t"][0] == 0.0 and traj["t"][-1] == run.summary["t_end"]
    assert list(ev)[:4] == ["t", "kind", "actuator", "value"]
    assert len(ev["kind"]) == len(ev["t"]) > 0
    # The text columns are object arrays of the same str as the categoricals with pandas.
    monkeypatch.undo()
    frame = oosim.run(TRAPEZOID).events
    assert list(ev) == list(frame.columns)
    for col in ["kind", "actuator"]:
        assert ev[col].dtype == object and list(ev[col]) == frame[col].astype(str).tolist(), col


def test_repr_html_shows_the_summary_and_an_svg_of_the_body_error():
    run = oosim.run(TRAPEZOID)
    page = run._repr_html_()
    assert "<svg" in page and "<polyline" in page and "body error e0 (m)" in page
    assert f"{run.summary['thruster_impulse']:.6g}" in page
    # With output.step = 0 the run records no trajectory: the table, and a note instead of a plot.
    no_rows = oosim.run(oosim.Scenario.from_file(TRAPEZOID).set("output.step", 0.0))
    assert len(no_rows.trajectory) == 0
    page = no_rows._repr_html_()
    assert "no trajectory recorded" in page and "<svg" not in page and "max_abs_body_error" in page


def test_paper_writes_the_report(tmp_path):
    out = oosim.paper(tmp_path / "report", PAPER)
    assert out["failed"] == [] and out["runs"] >= 6
    html = (tmp_path / "report" / "report.html").read_text()
    assert html.startswith("<!DOCTYPE html>") or "<html" in html[:200]


def test_ctrl_c_interrupts_a_long_run():
    """SIGINT during `oosim.run` of a scenario far longer than the test (the paper's on-off PD
    limit cycle for 1e8 s: 0.17 s per 1e5 s measured, so some 170 s to the end) raises
    KeyboardInterrupt within a fraction of a second instead of running to the end."""
    scenario = PAPER / "fig03_pd_limit_cycle.toml"
    script = textwrap.dedent(
        f"""
        import sys, time, oosim
        s = oosim.Scenario.from_file({str(scenario)!r})
        s = s.set("duration", 1.0e8).set("output.step", 0.0)
        print("start", flush=True)
        try:
            oosim.run(s)
        except KeyboardInterrupt:
            print("interrupted", flush=True)
            sys.exit(3)
        print("finished", flush=True)
        """
    )
    status, out, waited = interrupted(script)
    assert status == 3, out
    assert out.strip() == "interrupted"
    assert waited < 5.0, waited


def test_ctrl_c_during_to_dir_leaves_the_directory_as_it_was(tmp_path):
    """SIGINT while `Run.to_dir` writes a long run (the limit cycle for 1e8 s, its events
    streaming to disk) raises KeyboardInterrupt within seconds, and the directory holds what
    it held before, byte for byte: an earlier run's complete outputs, no temporary,
    partial or lock file."""
    scenario = PAPER / "fig03_pd_limit_cycle.toml"
    out = tmp_path / "out"
    oosim.run(scenario).to_dir(out)
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    assert sorted(before) == ["events.csv", "scenario.toml", "summary.json", "trajectory.csv"]
    script = textwrap.dedent(
        f"""
        import sys, oosim
        s = oosim.Scenario.from_file({str(scenario)!r}).set("duration", 1.0e8)
        run = oosim.run(s.set("duration", 1.0))
        run.scenario = s  # to_dir runs the scenario again: now the long one
        print("start", flush=True)
        try:
            run.to_dir({str(out)!r})
        except KeyboardInterrupt:
            print("interrupted", flush=True)
            sys.exit(3)
        print("finished", flush=True)
        """
    )
    status, text, waited = interrupted(script)
    assert status == 3, text
    assert text.strip() == "interrupted"
    assert waited < 5.0, waited
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
