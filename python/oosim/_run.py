"""``oosim.run`` and ``Run``: one simulation, its summary and its rows as DataFrames."""

from __future__ import annotations

import os
from typing import Any, Dict, List, Optional, Tuple, Union

import numpy as np

from . import _oosim
from ._html import run_html
from ._oosim import RunError, Scenario

try:  # pandas is optional: without it, tables are dicts of numpy arrays.
    import pandas as _pd
except ImportError:  # pragma: no cover - exercised only where pandas is absent
    _pd = None

PathLike = Union[str, "os.PathLike[str]"]


def _block(raw: Dict[str, Any]) -> np.ndarray:
    """The numeric columns of a raw table as one read-only (columns, rows) float64 array: a
    view of the bytes the extension made, no copy."""
    names: List[str] = raw["names"]
    return np.frombuffer(raw["data"], dtype="<f8").reshape(len(names), raw["rows"])


try:  # pandas >= 3: frames from ready-made blocks, without the constructor's inference.
    from pandas.api.internals import create_dataframe_from_blocks as _from_blocks
except ImportError:  # pragma: no cover - older pandas take the constructor's path
    _from_blocks = None

_DTYPES: Dict[Tuple[str, ...], Any] = {}
_LAYOUTS: Dict[Tuple[Any, ...], Tuple[Any, ...]] = {}


def _categorical(codes: bytes, categories: Tuple[str, ...]):
    """A text column from its codes (one byte per row, each below ``len(categories)``: the
    extension makes them so) and categories, as a pandas ``Categorical``: no string is
    looked at. The dtype of each set of categories is made once per process, so that every
    run's column has the same one."""
    dtype = _DTYPES.get(categories)
    if dtype is None:
        dtype = _DTYPES[categories] = _pd.CategoricalDtype(list(categories))
    codes = np.frombuffer(codes, dtype=np.int8)
    if _from_blocks is not None:  # pandas >= 3 has `validate`
        return _pd.Categorical.from_codes(codes, dtype=dtype, validate=False)
    return _pd.Categorical.from_codes(codes, dtype=dtype)


def _layout(raw: Dict[str, Any]) -> Tuple[Any, ...]:
    """The column order of a raw table (numeric names, text columns inserted at their
    places) as a pandas Index, and where the numeric block and each text column go in it:
    made once per layout and process (a handful of layouts exist)."""
    key = (tuple(raw["names"]), tuple((at, name) for at, name, _, _ in raw["coded"]))
    found = _LAYOUTS.get(key)
    if found is None:
        order = list(raw["names"])
        for at, name, _, _ in raw["coded"]:
            order.insert(at, name)
        numeric = np.array([order.index(n) for n in raw["names"]], dtype=np.intp)
        coded = [np.array([order.index(name)], dtype=np.intp) for _, name, _, _ in raw["coded"]]
        found = _LAYOUTS[key] = (_pd.Index(order), numeric, coded)
    return found


def _table(raw: Dict[str, Any]):
    """A raw table as a DataFrame in the CSV file's column order: the numeric columns one
    float64 block wrapped without a copy, the text columns ``Categorical``s at their
    places; assembled from those blocks directly where pandas allows (no inference, some
    20 us), else through the constructor. Without pandas: a dict of numpy arrays (text
    columns as object arrays of str)."""
    data = _block(raw)
    if _pd is None:
        cols: Dict[str, Any] = {name: data[i] for i, name in enumerate(raw["names"])}
        order = list(raw["names"])
        for at, name, codes, categories in raw["coded"]:
            order.insert(at, name)
            cols[name] = np.asarray(categories, dtype=object)[np.frombuffer(codes, dtype=np.int8)]
        return {name: cols[name] for name in order}
    if _from_blocks is not None:
        columns, numeric, coded = _layout(raw)
        blocks = [(data, numeric)]
        blocks += [(_categorical(c[2], c[3]), at) for c, at in zip(raw["coded"], coded)]
        return _from_blocks(blocks, _pd.RangeIndex(raw["rows"]), columns)
    frame = _pd.DataFrame(data.T, columns=raw["names"], copy=False)
    for at, name, codes, categories in raw["coded"]:
        frame.insert(at, name, _categorical(codes, categories))
    return frame


class Run:
    """The result of :func:`run`.

    Attributes:
        scenario: the :class:`Scenario` that ran.
        summary: the figures of ``summary.json`` (dict; SI units, see docs/outputs.md).
        failure: why the run stopped part-way, or ``None`` (then ``summary["status"]`` is
            ``"failed"`` and :func:`run` raised :class:`RunError` with this run attached).
    """

    def __init__(self, scenario: Scenario, raw: Dict[str, Any], stream: int, reproducible: bool):
        self.scenario = scenario
        self.summary: Dict[str, Any] = raw["summary"]
        self.failure: Optional[str] = raw["failure"]
        self._raw = raw
        self._stream = stream
        self._reproducible = reproducible
        self._events = None
        self._trajectory = None

    @property
    def trajectory(self):
        """trajectory.csv as a DataFrame (dict of numpy arrays without pandas).

        Columns (s, m, m/s, N): ``t``, the plant state (``x0, v0, x1, v1, x2, v2`` or
        ``x, v``), ``x_des``, ``e0``, ``d1, d2`` (free flyers), ``c1, c2`` (thrust commands),
        ``u1, u2`` (thrust), ``u10, u02`` (manipulator forces, free flyers), and for free
        flyers with stops ``contact1, contact2`` (each arm's contact state, categorical:
        ``stroke``, ``locked_0``, ``locked_reach``, ``open``) and ``lambda1, lambda2``
        (constraint forces of locked arms, N). Rows on the ``output.step`` grid and on both
        sides of every event.
        """
        if self._trajectory is None:
            self._trajectory = _table(self._raw["trajectory"])
        return self._trajectory

    @property
    def events(self):
        """events.csv as a DataFrame (dict of numpy arrays without pandas).

        Columns: ``t`` (s), ``kind`` (``thruster_on``, ``sliding_start``, ``impact``, ...),
        ``actuator``, ``value`` (kind-specific: N, N s, a duty fraction, s or m; NaN where
        none), with stops ``detail`` (a second kind-specific value: m/s or a count), then
        the plant state just after the event (m, m/s). ``kind`` and ``actuator`` are
        categorical (every kind, every actuator and ``""`` for none are the categories).
        """
        if self._events is None:
            self._events = _table(self._raw["events"])
        return self._events

    def to_dir(self, path: PathLike) -> Dict[str, str]:
        """Writes the CLI's files into ``path``, exactly as ``oosim run --out path`` does:
        ``events.csv``, ``trajectory.csv``, ``summary.json`` (``*.partial.csv`` for a run
        that failed part-way), each complete or absent.

        The rows are produced again by the Rust writer from the same scenario and noise
        stream (the integrator is deterministic); the figures written are checked against
        :attr:`summary`. Returns the paths written, by name.

        Ctrl-C stops the writing run and raises ``KeyboardInterrupt``: nothing is renamed
        into place, the temporary files are removed, and ``path`` holds what it held before.
        """
        summary, _failure, files = _oosim.run_to_dir(
            self.scenario, os.fspath(path), self._stream, self._reproducible
        )
        mine = {k: v for k, v in self.summary.items() if k != "solver_seconds"}
        theirs = {k: v for k, v in summary.items() if k != "solver_seconds"}
        if mine != theirs:  # pragma: no cover - would mean a non-deterministic integrator
            raise RuntimeError(f"the run written to {path} differs from this run")
        return {os.path.basename(str(f)): str(f) for f in files}

    def _repr_html_(self) -> str:
        return run_html(self)

    def __repr__(self) -> str:
        s = self.summary
        return (
            f"Run({s['name']!r}, status={s['status']!r}, t_end={s['t_end']} s, "
            f"max_abs_body_error={s['max_abs_body_error']:.6g} m, "
            f"thruster_impulse={s['thruster_impulse']:.6g} N s)"
        )


def run(
    scenario: Union[Scenario, PathLike],
    *,
    stream: int = 0,
    reproducible: bool = False,
) -> Run:
    """Runs a scenario (a :class:`Scenario` or the path of a scenario file) in memory.

    The GIL is released while the integrator runs, so threads run scenarios in parallel.
    ``stream`` picks the velocity-noise stream (a sweep's run index; 0 as ``oosim run``);
    ``reproducible`` writes ``solver_seconds = 0`` (as ``oosim run --reproducible``).

    Raises :class:`ScenarioError` for a scenario that cannot be assembled and
    :class:`RunError` (with ``.run``, the partial run) for one that fails part-way.
    """
    if not isinstance(scenario, Scenario):
        scenario = Scenario.from_file(os.fspath(scenario))
    raw = _oosim.simulate(scenario, stream, reproducible)
    result = Run(scenario, raw, stream, reproducible)
    if result.failure is not None:
        why = result.summary.get("error") or result.failure
        # The line `oosim run` prints for it, after its "error: ".
        err = RunError(f"{scenario.file}: the run failed: {why}")
        err.run = result
        err.message = why
        raise err
    return result
