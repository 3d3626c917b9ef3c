"""Overhead of the Python face: `oosim.run` on the paper trapezoid (Figs. 5-6, 100 s, output
every 0.1 s), DataFrames of the trajectory and the events built, against the same run called
from Rust in the same process (`oosim._oosim.rust_run_seconds`: `simulate` into a
`MemorySink`, no Python object made).

    python python/bench/overhead.py [REPEATS]

Prints the median and the minimum of each, and the ratio of the medians. The two are
interleaved, one Rust call then one Python call, so that load from other processes falls on
both alike.
"""

from __future__ import annotations

import statistics
import sys
import time
from pathlib import Path

import oosim
from oosim import _oosim

ROOT = Path(__file__).resolve().parents[2]


def main(repeats: int) -> None:
    sc = oosim.Scenario.from_file(ROOT / "scenarios" / "paper" / "fig05_06_trapezoid.toml")
    for _ in range(3):  # warm caches, allocator, pandas' first-call imports
        r = oosim.run(sc)
        r.trajectory, r.events
    rust, python, null = [], [], []
    for _ in range(repeats):
        rust += _oosim.rust_run_seconds(sc, 1)
        null += _oosim.rust_run_seconds(sc, 1, False)
        t = time.perf_counter()
        r = oosim.run(sc)
        traj, ev = r.trajectory, r.events
        python.append(time.perf_counter() - t)
    rows = len(traj), len(ev)
    m_rust, m_py, m_null = (statistics.median(x) for x in (rust, python, null))
    print(f"paper trapezoid, {repeats} repeats, {rows[0]} trajectory rows, {rows[1]} events")
    print(f"  Rust simulate, rows kept (MemorySink): median {m_rust * 1e3:.3f} ms  min {min(rust) * 1e3:.3f} ms")
    print(f"  Rust simulate, no rows (NullSink):     median {m_null * 1e3:.3f} ms  min {min(null) * 1e3:.3f} ms")
    print(f"  oosim.run + DataFrames:                median {m_py * 1e3:.3f} ms  min {min(python) * 1e3:.3f} ms")
    print(f"  overhead: {100 * (m_py / m_rust - 1):+.1f} % of the Rust call (median), {100 * (min(python) / min(rust) - 1):+.1f} % (min)")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 50)
