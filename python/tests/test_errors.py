"""Bad input raises ScenarioError with the file, line, column and key, and the message the
CLI prints for the same input; a run that fails part-way raises RunError with the partial
run."""

from __future__ import annotations

from pathlib import Path

import pytest

import oosim

from conftest import PAPER, ROOT, cli

HOLD = 'name = "hold"\nduration = 10.0\n\n[reference]\nkind = "hold"\nposition = 1.0\n'

# (file text, the key at fault, the text the diagnostic must point at)
BROKEN = {
    "unknown_key": (
        HOLD + '\n[thrusters]\nforce = 50.0\ntriger = 40.0\n',
        "thrusters.triger",
        "triger",
    ),
    "out_of_range": (
        HOLD.replace("duration = 10.0", "duration = -1.0"),
        "duration",
        "-1.0",
    ),
    "wrong_type": (
        HOLD + '\n[controller]\nkind = "pd_on_off"\nkp = "stiff"\nkd = 100.0\n',
        "controller.kp",
        '"stiff"',
    ),
}


def where(text: str, needle: str, key_line: str) -> tuple:
    """1-based line and column of `needle` on the first line that starts with `key_line`:
    found by hand, independently of the loader."""
    for n, line in enumerate(text.splitlines(), start=1):
        if line.startswith(key_line):
            return n, line.index(needle) + 1
    raise AssertionError(f"{key_line} not in the text")


@pytest.mark.parametrize("case", sorted(BROKEN))
def test_broken_file_error_names_file_line_column_key_like_the_cli(case, tmp_path, oosim_bin):
    text, key, needle = BROKEN[case]
    path = tmp_path / f"{case}.toml"
    path.write_text(text)
    with pytest.raises(oosim.ScenarioError) as info:
        oosim.Scenario.from_file(path)
    e = info.value
    line, column = where(text, needle, key.rsplit(".", 1)[-1])
    assert (e.file, e.line, e.column, e.key) == (str(path), line, column, key)
    assert str(e) == f"{path}:{line}:{column}: {e.message}"
    # The CLI prints the same headline (after its "x" marker) and the same help.
    stderr = cli(oosim_bin, "validate", str(path), expect=2).stderr
    assert f" {e}\n" in stderr
    assert e.report.strip().splitlines()[-1].strip() in stderr
    # The text form raises the same error, named as asked.
    with pytest.raises(oosim.ScenarioError) as info:
        oosim.Scenario.from_toml(text, name="given.toml")
    assert (info.value.file, info.value.line, info.value.key) == ("given.toml", line, key)


def test_unknown_key_error_suggests_the_closest_key(tmp_path):
    text, _, _ = BROKEN["unknown_key"]
    with pytest.raises(oosim.ScenarioError) as info:
        oosim.Scenario.from_toml(text)
    assert info.value.suggestion == "trigger"


def test_missing_file_is_a_scenario_error_naming_it(tmp_path):
    missing = tmp_path / "nope.toml"
    with pytest.raises(oosim.ScenarioError) as info:
        oosim.Scenario.from_file(missing)
    assert info.value.file == str(missing)
    assert info.value.line is None


def flatten(text: str) -> str:
    """Text without miette's wrapping: frame bars dropped, runs of white space as one."""
    return " ".join(text.replace("│", " ").split())


def sweep_file(tmp_path: Path, key: str) -> Path:
    base = PAPER / "fig09_10_robust.toml"
    p = tmp_path / "bad_key.toml"
    p.write_text(
        f'base = "{base}"\nruns = 2\n\n[[param]]\nname = "p"\nkey = "{key}"\n'
        "uniform = { low = 0.0, high = 0.01 }\n"
    )
    return p


@pytest.mark.parametrize(
    "key",
    [
        "sensor.velocity_noise_varience",  # a typo in the last key
        "controller.gains[7]",  # an index past the end
        "thrusters.lag.first",  # a path through an array
    ],
)
def test_set_rejects_a_bad_path_with_the_cli_sweep_message(key, tmp_path, oosim_bin):
    sc = oosim.Scenario.from_file(PAPER / "fig09_10_robust.toml")
    with pytest.raises(oosim.ScenarioError) as info:
        sc.set(key, 0.005)
    e = info.value
    assert e.key == key
    sweep = sweep_file(tmp_path, key)
    stderr = cli(oosim_bin, "sweep", str(sweep), "--out", str(tmp_path / "o"), expect=2).stderr
    # `oosim sweep` names the sweep file's line and wraps its lines; the message and the
    # help are the same words.
    flat = flatten(stderr)
    assert f": {e.message} ╭" in flat, flat
    if e.allowed or e.suggestion:
        help_text = [l for l in e.report.splitlines() if l.startswith("help: ")][0]
        assert f" {flatten(help_text)}" in flat, flat


def test_set_typo_suggests_the_full_key():
    sc = oosim.Scenario.from_file(PAPER / "fig09_10_robust.toml")
    with pytest.raises(oosim.ScenarioError) as info:
        sc.set("sensor.velocity_noise_varience", 0.01)
    assert info.value.suggestion == "sensor.velocity_noise_variance"


def test_set_out_of_range_raises_the_loader_error_at_that_key():
    sc = oosim.Scenario.from_file(PAPER / "fig05_06_trapezoid.toml")
    with pytest.raises(oosim.ScenarioError) as info:
        sc.set("thrusters.trigger", -5)
    e = info.value
    assert e.key == "thrusters.trigger"
    assert "out of range" in e.message and e.allowed == "> 0"
    # The line points into the edited tree, which to_toml() shows.
    assert e.line is not None and e.file.endswith("(with `thrusters.trigger` set)")


def test_run_fault_raises_run_error_with_the_partial_run(tmp_path, oosim_bin):
    # A ceiling of 10 steps on a 100 s run: the integrator stops part-way.
    text = (PAPER / "fig05_06_trapezoid.toml").read_text().replace("[solver]", "[solver]\nmax_steps = 10")
    path = tmp_path / "short.toml"
    path.write_text(text)
    sc = oosim.Scenario.from_file(path)
    with pytest.raises(oosim.RunError) as info:
        oosim.run(sc)
    run = info.value.run
    assert run.summary["status"] == "failed"
    assert 0.0 < run.summary["t_end"] < sc.duration
    assert run.summary["steps"] <= 10
    assert info.value.message == run.summary["error"]
    assert run.failure.startswith("more than 10 steps")
    stderr = cli(oosim_bin, "run", str(path), "--out", str(tmp_path / "o"), expect=1).stderr
    assert stderr.startswith(f"error: {info.value}\n"), stderr
    assert len(run.trajectory) > 0 and run.trajectory["t"].iloc[-1] <= run.summary["t_end"]


def test_root_is_the_repository():
    assert (ROOT / "Cargo.toml").is_file()


def test_scenario_error_survives_pickling_as_dask_sends_it():
    import pickle

    with pytest.raises(oosim.ScenarioError) as info:
        oosim.Scenario.from_toml(BROKEN["out_of_range"][0], name="bad.toml")
    e = pickle.loads(pickle.dumps(info.value))
    assert type(e) is oosim.ScenarioError and type(e).__module__ == "oosim"
    assert (str(e), e.file, e.line, e.column, e.key) == (
        str(info.value), "bad.toml", 2, 12, "duration"
    )


PLANAR = sorted((ROOT / "scenarios" / "planar").glob("*.toml"))


@pytest.mark.parametrize("path", PLANAR, ids=lambda p: p.stem)
def test_planar_file_is_a_scenario_error_saying_it_runs_from_the_cli(path):
    """Planar scenarios are run by the CLI only: loading one (or running it) from Python
    raises ScenarioError at its `[plant] kind = "planar"`, saying so, rather than the
    one-dimensional loader's complaint about the kind."""
    text = path.read_text()
    plant = text.index("[plant]")
    at = text.index('"planar"', plant)
    line = text.count("\n", 0, at) + 1
    for attempt in (lambda: oosim.Scenario.from_file(path), lambda: oosim.run(path),
                    lambda: oosim.Scenario.from_toml(text, name="p.toml")):
        with pytest.raises(oosim.ScenarioError) as info:
            attempt()
        e = info.value
        column = at - text.rfind("\n", 0, at)
        assert (e.key, e.line, e.column) == ("plant.kind", line, column)
        assert "command line only" in e.message and "`oosim run`" in e.message
        assert str(e).startswith(f"{e.file}:{line}:")
    assert len(PLANAR) >= 4
