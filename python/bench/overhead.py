"""Overhead of the Python face: `oosim.run` on the paper trapezoid (Figs. 5-6, 100 s, output
every 0.1 s), DataFrames of the trajectory and the events built, against the same run called
from Rust in the same process (`oosim._oosim.rust_run_seconds`: `simulate` into a
`MemorySink`, no Python object made).

    python python/bench/overhead.py [REPEATS]

Prints the median and the minimum of each, by the wall clock and by the calling thread's CPU
time (which leaves out the time the thread waits for a core on a loaded machine; the run
happens on the calling thread in both cases), and the ratios. The calls are interleaved, so
that load from other processes falls on all alike. Both are timed from Python, the Rust call
through its one-line binding. Then the stages of the Python call, one at a time.
"""

from __future__ import annotations

import statistics
import sys
import time
from pathlib import Path

import oosim
from oosim import _oosim, _run

ROOT = Path(__file__).resolve().parents[2]


def main(repeats: int) -> None:
    sc = oosim.Scenario.from_file(ROOT / "scenarios" / "paper" / "fig05_06_trapezoid.toml")
    for _ in range(3):  # warm caches, allocator, pandas' first-call imports
        r = oosim.run(sc)
        r.trajectory, r.events
    wall = {"rust": [], "null": [], "python": []}
    cpu = {"rust": [], "null": [], "python": []}

    def timed(name, f):
        c, t = time.thread_time(), time.perf_counter()
        out = f()
        wall[name].append(time.perf_counter() - t)
        cpu[name].append(time.thread_time() - c)
        return out

    def python_run():
        r = oosim.run(sc)
        return r, r.trajectory, r.events

    for _ in range(repeats):
        timed("rust", lambda: _oosim.rust_run_seconds(sc, 1))
        timed("null", lambda: _oosim.rust_run_seconds(sc, 1, False))
        _, traj, ev = timed("python", python_run)
    print(f"paper trapezoid, {repeats} repeats, {len(traj)} trajectory rows, {len(ev)} events")
    labels = {
        "rust": "Rust simulate, rows kept (MemorySink)",
        "null": "Rust simulate, no rows (NullSink)    ",
        "python": "oosim.run + both DataFrames          ",
    }
    for clock, data in [("wall", wall), ("cpu", cpu)]:
        for k, label in labels.items():
            x = data[k]
            print(f"  {clock:4s} {label}: median {statistics.median(x) * 1e3:.3f} ms  min {min(x) * 1e3:.3f} ms")
        ratio_med = statistics.median(data["python"]) / statistics.median(data["rust"]) - 1
        ratio_min = min(data["python"]) / min(data["rust"]) - 1
        print(f"  {clock:4s} overhead of the Python call: {100 * ratio_med:+.1f} % (medians), {100 * ratio_min:+.1f} % (minima)")
    stages(sc, repeats)


def stages(sc, repeats: int) -> None:
    """Where the Python call's time goes, one stage at a time (CPU time of the thread): the
    bindings' run into columns, then each DataFrame built from the tables it returned."""
    raw = _oosim.simulate(sc)
    parts = {
        "bindings' simulate (columns, summary dict)": lambda: _oosim.simulate(sc),
        "trajectory DataFrame from its table      ": lambda: _run._table(raw["trajectory"]),
        "events DataFrame from its table          ": lambda: _run._table(raw["events"]),
    }
    print("  stages (cpu):")
    for label, f in parts.items():
        x = []
        for _ in range(repeats):
            c = time.thread_time()
            f()
            x.append(time.thread_time() - c)
        print(f"    {label}: median {statistics.median(x) * 1e3:.3f} ms  min {min(x) * 1e3:.3f} ms")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 50)
