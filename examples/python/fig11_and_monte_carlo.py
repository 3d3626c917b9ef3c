# %% [markdown]
# # oosim from Python: Fig. 11 and a Monte Carlo histogram
#
# A notebook-style script (cells marked `# %%`, as Jupyter, VS Code and jupytext read them).
# Run it from the repository root after `pip install ./python` and `pip install matplotlib`:
#
#     python examples/python/fig11_and_monte_carlo.py [OUT_DIR]
#
# It writes `fig11.png` and `monte_carlo.png` into OUT_DIR (default `out/python`).

# %%
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # files, no window; drop this line in a notebook
import matplotlib.pyplot as plt
import numpy as np

import oosim

OUT = Path(sys.argv[1] if len(sys.argv) > 1 else "out/python")
OUT.mkdir(parents=True, exist_ok=True)
PAPER = Path("scenarios/paper")

# %% [markdown]
# ## Fig. 11: on-off PD of the rigid assembly against backstepping with manipulators
#
# The same trapezoidal motion (0.05 m/s² for 10 s, cruise at 0.5 m/s for 40 s, brake),
# (a, b) the body error e0 = x0 − xd, (c, d) the cumulative energies: thruster work
# ∫|u1 v1| + |u2 v2| dt and, with manipulators, ∫max(P1,0) + max(P2,0) dt with
# P1 = u10 (v1 − v0), P2 = u02 (v2 − v0).

# %%
pd_run = oosim.run(PAPER / "fig11ac_pd_trapezoid.toml")
bs_run = oosim.run(PAPER / "fig11bd_manipulators_trapezoid.toml")


def cumulative(t, p):
    """Running trapezoidal integral of p(t) (rows at one instant add nothing)."""
    return np.concatenate([[0.0], np.cumsum(0.5 * (p[1:] + p[:-1]) * np.diff(t))])


def energies(run):
    tr = run.trajectory
    t = tr["t"].to_numpy()
    if "x0" in tr:  # free flyers: robots 1 and 2 carry the thrusters
        work = np.abs(tr["u1"] * tr["v1"]) + np.abs(tr["u2"] * tr["v2"])
        p1 = tr["u10"] * (tr["v1"] - tr["v0"])
        p2 = tr["u02"] * (tr["v2"] - tr["v0"])
        manip = np.maximum(p1, 0.0) + np.maximum(p2, 0.0)
        return t, cumulative(t, work.to_numpy()), cumulative(t, manip.to_numpy())
    work = (np.abs(tr["u1"]) + np.abs(tr["u2"])) * np.abs(tr["v"])
    return t, cumulative(t, work.to_numpy()), None


fig, ax = plt.subplots(2, 2, figsize=(11, 7), sharex=True)
for col, (run, title) in enumerate([(pd_run, "(a) on-off PD, rigid assembly"), (bs_run, "(b) backstepping with manipulators")]):
    tr = run.trajectory
    ax[0, col].plot(tr["t"], tr["e0"], lw=1)
    ax[0, col].set_title(title)
    ax[0, col].set_ylabel("body error e0 (m)")
    t, work, manip = energies(run)
    ax[1, col].plot(t, work, label="thruster work")
    if manip is not None:
        ax[1, col].plot(t, manip, label="manipulators, no recuperation")
        ax[1, col].plot(t, work + manip, label="total")
    ax[1, col].set_title("(c)" if col == 0 else "(d)")
    ax[1, col].set_xlabel("t (s)")
    ax[1, col].set_ylabel("energy (J)")
    ax[1, col].legend(fontsize=8)
    # The running integral ends near the summary's exact quadrature.
    print(f"{run.summary['name']}: thruster work {run.summary['thruster_work']:.4f} J (trapezoid on the rows: {work[-1]:.4f} J)")
fig.tight_layout()
fig.savefig(OUT / "fig11.png", dpi=120)
print("wrote", OUT / "fig11.png")

# %% [markdown]
# ## Monte Carlo: the robustness case over random model errors
#
# `scenarios/sweeps/robustness_mc.toml` draws the mass estimate errors, the velocity noise,
# the lag of thruster 1 and the efficiency of the left manipulator (docs/sweeps.md). Its 1000
# runs take a few seconds per core; `oosim.sweep` returns runs.csv as a DataFrame.

# %%
runs = oosim.sweep("scenarios/sweeps/robustness_mc.toml")
ok = runs[runs["status"] == "ok"]
print(f"{len(runs)} runs, {len(ok)} ok, {int((~ok['within_reach']).sum())} left the reach")

fig, ax = plt.subplots(1, 2, figsize=(11, 4))
ax[0].hist(ok["max_abs_body_error"] * 1e3, bins=40)
ax[0].set_xlabel("max |e0| (mm)")
ax[0].set_ylabel("runs")
ax[0].set_title("max body error over the Monte Carlo")
ax[1].scatter(ok["noise_variance"], ok["thruster_impulse"], s=4)
ax[1].set_xlabel("velocity noise variance (m²/s²)")
ax[1].set_ylabel("thruster impulse (N s)")
ax[1].set_title("propellant proxy against the noise")
fig.tight_layout()
fig.savefig(OUT / "monte_carlo.png", dpi=120)
print("wrote", OUT / "monte_carlo.png")
