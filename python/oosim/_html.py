"""``Run._repr_html_``: the summary as a table and the body error as a small inline SVG."""

from __future__ import annotations

import html
from typing import Any, List, Tuple

import numpy as np

# Plot size (px) and the most points drawn (the line is thinned evenly beyond that).
WIDTH, HEIGHT, PAD, MAX_POINTS = 420, 160, 34, 800

# Summary rows shown, with units.
ROWS: List[Tuple[str, str]] = [
    ("status", ""),
    ("t_end", "s"),
    ("max_abs_body_error", "m"),
    ("rms_body_error", "m"),
    ("final_body_error", "m"),
    ("thruster_impulse", "N s"),
    ("firings", ""),
    ("thruster_work", "J"),
    ("manipulator_energy", "J"),
    ("within_reach", ""),
    ("steps", ""),
    ("events", ""),
]


def _fmt(v: Any) -> str:
    if isinstance(v, float):
        return f"{v:.6g}"
    if isinstance(v, list):
        return ", ".join(_fmt(x) for x in v)
    return str(v)


def svg_line(t: np.ndarray, y: np.ndarray, label: str) -> str:
    """A polyline of ``y`` against ``t`` with its axis ranges written on it."""
    if len(t) < 2 or not np.isfinite(y).any():
        return "<p><i>no trajectory recorded (output.step = 0)</i></p>"
    if len(t) > MAX_POINTS:
        idx = np.linspace(0, len(t) - 1, MAX_POINTS).astype(int)
        t, y = t[idx], y[idx]
    t0, t1 = float(t[0]), float(t[-1])
    lo, hi = float(np.nanmin(y)), float(np.nanmax(y))
    if hi <= lo:
        lo, hi = lo - 1.0, hi + 1.0
    sx = (WIDTH - 2 * PAD) / (t1 - t0 if t1 > t0 else 1.0)
    sy = (HEIGHT - 2 * PAD) / (hi - lo)
    pts = " ".join(
        f"{PAD + (a - t0) * sx:.1f},{HEIGHT - PAD - (b - lo) * sy:.1f}"
        for a, b in zip(t.tolist(), y.tolist())
        if np.isfinite(b)
    )
    zero = ""
    if lo < 0.0 < hi:
        z = HEIGHT - PAD - (0.0 - lo) * sy
        zero = f'<line x1="{PAD}" y1="{z:.1f}" x2="{WIDTH - PAD}" y2="{z:.1f}" stroke="#bbb"/>'
    return (
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{WIDTH}" height="{HEIGHT}" '
        f'font-family="sans-serif" font-size="10">'
        f'<rect x="{PAD}" y="{PAD}" width="{WIDTH - 2 * PAD}" height="{HEIGHT - 2 * PAD}" '
        f'fill="none" stroke="#888"/>{zero}'
        f'<polyline fill="none" stroke="#1f77b4" stroke-width="1.2" points="{pts}"/>'
        f'<text x="{PAD}" y="{PAD - 8}">{html.escape(label)}</text>'
        f'<text x="2" y="{PAD + 4}">{hi:.3g}</text>'
        f'<text x="2" y="{HEIGHT - PAD}">{lo:.3g}</text>'
        f'<text x="{PAD}" y="{HEIGHT - PAD + 14}">{t0:.3g} s</text>'
        f'<text x="{WIDTH - PAD - 30}" y="{HEIGHT - PAD + 14}">{t1:.3g} s</text>'
        "</svg>"
    )


def run_html(run: Any) -> str:
    """The HTML Jupyter shows for a run."""
    s = run.summary
    rows = "".join(
        f"<tr><td>{html.escape(k)}</td><td>{html.escape(_fmt(s[k]))}</td>"
        f"<td>{html.escape(u)}</td></tr>"
        for k, u in ROWS
        if k in s
    )
    raw = run._raw["trajectory"]
    names, n = raw["names"], raw["rows"]
    data = np.frombuffer(raw["data"], dtype="<f8").reshape(len(names), n)
    plot = svg_line(data[names.index("t")], data[names.index("e0")], "body error e0 (m)")
    title = html.escape(f"{s['name']} ({s['status']})")
    return (
        f"<div><b>oosim run {title}</b>"
        f'<div style="display:flex;gap:1em;align-items:flex-start">'
        f"<table>{rows}</table>{plot}</div></div>"
    )
