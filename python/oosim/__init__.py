"""oosim from Python: scenarios, runs, sweeps and the paper report of the oosim simulator.

The numerics are the Rust crates' own (the same loader, integrator and writers as the
``oosim`` command), compiled into ``oosim._oosim``; this package turns their results into
pandas DataFrames (numpy arrays where pandas is not installed).

>>> import oosim
>>> sc = oosim.Scenario.from_file("scenarios/paper/fig05_06_trapezoid.toml")
>>> run = oosim.run(sc.set("controller.gains", [1.5, 0.8, 0.8]))
>>> run.summary["max_abs_body_error"]            # m
>>> run.trajectory[["t", "e0"]]                  # s, m

Units are SI throughout: s, m, m/s, N, N s, J, kg (docs/outputs.md lists every column).
"""

from __future__ import annotations

from ._oosim import RunError, ScenarioError, Scenario, SweepPlan, __version__
from ._run import Run, run
from ._sweep import READ_CSV_EXACT, paper, read_runs, sweep, sweep_csv

__all__ = [
    "READ_CSV_EXACT",
    "Run",
    "RunError",
    "Scenario",
    "ScenarioError",
    "SweepPlan",
    "__version__",
    "paper",
    "read_runs",
    "run",
    "sweep",
    "sweep_csv",
]
