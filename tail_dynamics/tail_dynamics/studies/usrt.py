"""USRT case studies of section 6.2.5 (Figs. 6.8-6.15).

Each case plans the cable displacements kinematically (every joint at
phi_des, theta_des, Eq. 6.59), drives the spool-commanded plant with them at
1 kHz from the static equilibrium of the initial plan, and records the joint
angles and the load-cell wrench normalized to the extended tail (Eqs. 6.89-6.91).

* yaw bending: theta_des from 0 to 15 deg (90 deg tail bend) in T_0f = 0.3, 0.5, 0.7 s and
  to 25 deg (150 deg) in 0.5, 0.75, 1.0 s, sine acceleration (Eqs. 6.92-6.94);
* pitch bending: the same with phi and theta exchanged;
* rolling: kappa_des from kappa_0 to kappa_0 - 180 deg at beta_des = 15 deg
  (Eqs. 6.95-6.99) for kappa_0 = 0, 90, 180 deg in T_0f = 0.6, 0.8, 1.0 s.

Run with ``./ros_ws/run.sh reproduce usrt`` (outputs in out/usrt/).
"""
from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from ..trajectories import sine_acceleration
from ..usrt import (bending_plane_to_pitch_yaw, load_usrt, normalized_base_wrench,
                    static_equilibrium)
from ..usrt.cable_plant import simulate_spools
from ..usrt.planning import uniform_joint_plan
from .output import save_figure, subplots, write_csv, write_summary

DT = 1e-3          # plant and sample period (1 kHz)
T_START = 0.2      # motion starts after 0.2 s at rest
T_SETTLE = 0.6     # and is followed by 0.6 s of settling
BEND_SETS = {"90deg": (15.0, (0.3, 0.5, 0.7)), "150deg": (25.0, (0.5, 0.75, 1.0))}
ROLL_SETS = {"pos_pitch": 0.0, "neg_yaw": 90.0, "neg_pitch": 180.0}   # kappa_0 of Eqs. 6.97-6.99
ROLL_T0F = (0.6, 0.8, 1.0)
ROLL_BETA = 15.0
WRENCH = ("F_x", "F_y", "F_z", "M_x", "M_y", "M_z")
UNITS = ("N", "N", "N", "N m", "N m", "N m")


def bend_plan(t, axis: str, final_deg: float, T0f: float):
    """Desired (phi, theta) and rates of a pitch or yaw bend (Eqs. 6.92-6.94)."""
    x, xd, _ = sine_acceleration(t, T_START, T0f, 0.0, np.radians(final_deg))
    z = np.zeros_like(t)
    return (x, z, xd, z) if axis == "pitch" else (z, x, z, xd)


def roll_plan(t, kappa0_deg: float, T0f: float):
    """Desired (phi, theta) and rates of a -180 deg roll at fixed beta (Eqs. 6.95-6.99).

    Rates are central differences of the mapped angles on the 1 kHz grid.
    """
    k0 = np.radians(kappa0_deg)
    kappa, _, _ = sine_acceleration(t, T_START, T0f, k0, k0 - np.pi)
    phi, theta = bending_plane_to_pitch_yaw(kappa, np.radians(ROLL_BETA))
    return phi, theta, np.gradient(phi, t), np.gradient(theta, t)


def run_case(model, phi, theta, phid, thetad, t):
    """Simulate one planned motion; returns columns for the CSV."""
    plan = uniform_joint_plan(model, phi, theta, phid, thetad)
    q0 = static_equilibrium(model, plan.delta[0], plan.q[0])
    run = simulate_spools(model, t, plan.delta, plan.delta_dot, q0)
    W = np.array([normalized_base_wrench(model, q, qd, qdd)
                  for q, qd, qdd in zip(run.q, run.qd, run.qdd)])
    cols = {"t": t, "phi_des_deg": np.degrees(phi), "theta_des_deg": np.degrees(theta)}
    for j in range(6):
        cols[f"phi_{j + 1}_deg"] = np.degrees(run.q[:, j])
    for j in range(6):
        cols[f"theta_{j + 1}_deg"] = np.degrees(run.q[:, 6 + j])
    for c, name in enumerate(WRENCH):
        cols[name] = W[:, c]
    for k in range(6):
        cols[f"T_{k + 1}_N"] = run.tensions[:, k]
    return cols


def peaks(cols) -> dict:
    """Peak values of the wrench and joint angles of one case, for summary.json."""
    out = {f"{n}_{m}": float(f(cols[n])) for n in WRENCH for m, f in (("min", np.min), ("max", np.max))}
    for name in ("phi", "theta"):
        angles = np.array([cols[f"{name}_{j}_deg"] for j in range(1, 7)])
        out[f"{name}_final_deg"] = angles[:, -1].round(3).tolist()
        out[f"{name}_max_abs_deg"] = float(np.abs(angles).max())
    tensions = np.array([cols[f"T_{k}_N"] for k in range(1, 7)])
    out["tension_max_N"] = float(tensions.max())
    out["tension_min_N"] = float(tensions.min())
    return out


def plot_joints(path: Path, cols, title: str, which=("phi", "theta")):
    fig, axes = subplots(len(which), 1, figsize=(7, 2.6 * len(which)), sharex=True, squeeze=False)
    for ax, name in zip(axes[:, 0], which):
        for j in range(1, 7):
            ax.plot(cols["t"], cols[f"{name}_{j}_deg"], label=f"joint {j}")
        ax.plot(cols["t"], cols[f"{name}_des_deg"], "k--", label="planned")
        ax.set_ylabel(f"{'pitch' if name == 'phi' else 'yaw'} {name} (deg)")
        ax.grid(True, alpha=0.3)
    axes[0, 0].legend(ncol=4, fontsize=7)
    axes[0, 0].set_title(title)
    axes[-1, 0].set_xlabel("t (s)")
    save_figure(fig, path)


def plot_loading(path: Path, runs: dict, title: str, components=WRENCH):
    """Load-cell wrench components (rows of two: forces, moments) for several runs."""
    n = len(components)
    ncol = 3 if n == 6 else 1
    fig, axes = subplots(n // ncol, ncol, figsize=(4.2 * ncol, 2.2 * (n // ncol)), sharex=True,
                         squeeze=False)
    for ax, name in zip(axes.ravel(), components):
        for label, cols in runs.items():
            ax.plot(cols["t"], cols[name], label=label)
        ax.set_ylabel(f"{name} ({UNITS[WRENCH.index(name)]})")
        ax.grid(True, alpha=0.3)
    for ax in axes[-1]:
        ax.set_xlabel("t (s)")
    axes[0, 0].legend(fontsize=7)
    fig.suptitle(title)
    save_figure(fig, path)


def main(out_dir: Path) -> dict:
    out_dir = Path(out_dir)
    model = load_usrt()
    summary: dict = {"dt_s": DT, "t_start_s": T_START, "normalization": "extended tail, q = 0"}
    started = time.perf_counter()
    bends: dict = {}
    for axis in ("yaw", "pitch"):
        for set_name, (final_deg, durations) in BEND_SETS.items():
            runs = {}
            for T0f in durations:
                t = np.arange(0.0, T_START + T0f + T_SETTLE, DT)
                cols = run_case(model, *bend_plan(t, axis, final_deg, T0f), t)
                key = f"{axis}_{set_name}_T{T0f:g}s"
                write_csv(out_dir / f"{key}.csv", cols)
                summary[key] = peaks(cols)
                runs[f"T0f = {T0f:g} s"] = cols
            bends[(axis, set_name)] = runs
    plot_joints(out_dir / "fig6_08_yaw_joints_90deg_0.5s.png", bends[("yaw", "90deg")]["T0f = 0.5 s"],
                "USRT yaw bending 90 deg in 0.5 s: joint angles (cf. Fig. 6.8)")
    plot_loading(out_dir / "fig6_09_yaw_loading_90deg.png", bends[("yaw", "90deg")],
                 "USRT yaw bending 90 deg: load-cell wrench, normalized (cf. Fig. 6.9)")
    plot_loading(out_dir / "fig6_10_yaw_loading_150deg.png", bends[("yaw", "150deg")],
                 "USRT yaw bending 150 deg: load-cell wrench, normalized (cf. Fig. 6.10)")
    plot_joints(out_dir / "fig6_11_pitch_joints_90deg_0.5s.png",
                bends[("pitch", "90deg")]["T0f = 0.5 s"],
                "USRT pitch bending 90 deg in 0.5 s: pitch angles (cf. Fig. 6.11)", which=("phi",))
    fig, axes = subplots(3, 2, figsize=(9, 6.6), sharex="col")
    for col, set_name in enumerate(BEND_SETS):
        for row, name in enumerate(("F_x", "F_z", "M_y")):
            ax = axes[row, col]
            for label, cols in bends[("pitch", set_name)].items():
                ax.plot(cols["t"], cols[name], label=label)
            ax.set_ylabel(f"{name} ({UNITS[WRENCH.index(name)]})")
            ax.grid(True, alpha=0.3)
        axes[0, col].set_title(f"pitch bend {set_name.replace('deg', ' deg')}")
        axes[0, col].legend(fontsize=7)
        axes[-1, col].set_xlabel("t (s)")
    fig.suptitle("USRT pitch bending: load-cell wrench, normalized (cf. Fig. 6.12)")
    save_figure(fig, out_dir / "fig6_12_pitch_loading.png")
    for fig_no, (set_name, kappa0) in zip((13, 14, 15), ROLL_SETS.items()):
        runs = {}
        for T0f in ROLL_T0F:
            t = np.arange(0.0, T_START + T0f + T_SETTLE, DT)
            cols = run_case(model, *roll_plan(t, kappa0, T0f), t)
            key = f"roll_{set_name}_T{T0f:g}s"
            write_csv(out_dir / f"{key}.csv", cols)
            summary[key] = peaks(cols)
            runs[f"T0f = {T0f:g} s"] = cols
        plot_loading(out_dir / f"fig6_{fig_no}_roll_loading_{set_name}.png", runs,
                     f"USRT -180 deg roll at 90 deg bend from kappa_0 = {kappa0:g} deg "
                     f"(cf. Fig. 6.{fig_no})")
    summary["runtime_s"] = time.perf_counter() - started
    write_summary(out_dir / "summary.json", summary)
    return summary
