"""``oosim.sweep``, ``oosim.read_runs`` and ``oosim.paper``."""

from __future__ import annotations

import csv
import io
import os
from typing import Any, Dict, Optional, Union

import numpy as np

from . import _oosim
from ._oosim import SweepPlan

try:
    import pandas as _pd
except ImportError:  # pragma: no cover - exercised only where pandas is absent
    _pd = None

# pandas.read_csv options that read every number back to the exact f64 written: pandas 3
# parses exactly by default (and deprecates the option); older versions need "round_trip".
READ_CSV_EXACT: Dict[str, Any] = {}
if _pd is not None and int(_pd.__version__.split(".")[0]) < 3:
    READ_CSV_EXACT["float_precision"] = "round_trip"

PathLike = Union[str, "os.PathLike[str]"]
SweepLike = Union[SweepPlan, PathLike, Dict[str, Any]]


def plan(spec: SweepLike, base_dir: PathLike = ".") -> SweepPlan:
    """A :class:`SweepPlan` from a plan, the path of a sweep file, or a sweep as a dict (the
    keys of a sweep file, docs/sweeps.md; base paths relative to ``base_dir``)."""
    if isinstance(spec, SweepPlan):
        return spec
    if isinstance(spec, dict):
        text = _oosim.to_toml(spec)
        return SweepPlan.from_toml(text, f"{spec.get('name', 'sweep')}.toml", os.fspath(base_dir))
    return SweepPlan.from_file(os.fspath(spec))


def sweep_csv(path_or_spec: SweepLike, jobs: Optional[int] = None) -> str:
    """runs.csv of the sweep, the same bytes as ``oosim sweep`` writes, run in memory on
    ``jobs`` threads (default: all cores) with the GIL released. Ctrl-C stops it between runs
    (the runs in flight finish) and raises ``KeyboardInterrupt``."""
    p = plan(path_or_spec)
    rows = p.run_rows(list(range(p.runs)), jobs)
    return p.csv(rows)


def read_runs(source: str):
    """runs.csv (its text, or the path of a file) as a DataFrame, numbers read back to the
    exact ``f64`` written; without pandas, a dict of numpy arrays (float where a column is
    numeric, str otherwise)."""
    text = source
    if "\n" not in source:
        with open(source, encoding="utf-8") as f:
            text = f.read()
    if _pd is not None:
        return _pd.read_csv(io.StringIO(text), **READ_CSV_EXACT)
    rows = list(csv.reader(io.StringIO(text)))
    header, body = rows[0], rows[1:]
    out: Dict[str, np.ndarray] = {}
    for i, name in enumerate(header):
        col = [r[i] for r in body]
        try:
            out[name] = np.array([float(x) if x != "" else np.nan for x in col])
        except ValueError:
            out[name] = np.array(col, dtype=object)
    return out


def sweep(path_or_spec: SweepLike, jobs: Optional[int] = None):
    """Runs a grid or Monte Carlo sweep (a sweep file, a dict, or a :class:`SweepPlan`) and
    returns the rows of its runs.csv as a DataFrame: ``run``, ``sample``, ``base``, one
    column per parameter, ``status``, ``error``, then the summary metrics (SI units). Row
    ``k`` is the same as in ``oosim sweep``'s runs.csv, whatever ``jobs``."""
    return read_runs(sweep_csv(path_or_spec, jobs))


def paper(out: PathLike = "report", scenarios: PathLike = "scenarios/paper") -> Dict[str, Any]:
    """Reproduces the paper as ``oosim paper`` does: every scenario of ``scenarios`` (and
    the report's variants) into ``out/report.md`` and ``out/report.html``. Returns the two
    paths, the number of runs and the labels of runs that failed part-way."""
    return _oosim.paper(os.fspath(out), os.fspath(scenarios))
