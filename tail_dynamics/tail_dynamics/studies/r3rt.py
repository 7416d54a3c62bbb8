"""R3RT base-loading case studies of section 6.1.5 (Figs. 6.3 and 6.4).

Case 1 (bending): both segments bend beta = psi, 0 -> 90 deg in 0.5 s (quintic,
Eqs. 6.36-6.37), at fixed roll phi in {0, 45, 90} deg.
Case 2 (rolling): phi = psi, 0 -> 90 deg in 0.5 s, at fixed segment bends
(beta_1, beta_2) in {(45, 45), (90, 90), (-21.75, 90)} deg.

Angles in the text are bends of a whole segment; the model state holds the
angle at each of the segment's six joints (one sixth, Eq. 6.5).  The motion
is prescribed (q, q_d, q_dd from the quintic) and fed to the base wrench of
Eqs. 6.33-6.35; the static wrench at q = 0 is subtracted, as in the text.
Writes one CSV per case line, ``bending.png`` and ``rolling.png`` (six wrench
components, 2x3), and ``summary.json`` (peaks per component and case, the
roll-case force ratios).  The rolling study adds one dashed case: the segment-1
bend at which this model's COM of links 0..12 lies on the roll axis (with
segment 2 at 90 deg), where the base force vanishes.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
from scipy.optimize import brentq

from ..r3rt import (R3rtModel, base_wrench, link_kinematics, load_r3rt, segment_bend_to_joint_angle,
                    static_base_wrench)
from ..trajectories import quintic
from .output import save_figure, subplots, write_csv, write_summary

T_START, T_END, DURATION = 0.0, 0.5, 0.75      # s: motion window and simulated span
N_SAMPLES = 751
PSI_END = np.deg2rad(90.0)
BENDING_ROLLS_DEG = (0.0, 45.0, 90.0)
ROLLING_BENDS_DEG = ((45.0, 45.0), (90.0, 90.0), (-21.75, 90.0))
COMPONENTS = ("F_x", "F_y", "F_z", "M_x", "M_y", "M_z")
UNITS = ("N", "N", "N", "N m", "N m", "N m")


def case_wrench(model: R3rtModel, q, qd, qdd) -> np.ndarray:
    """(n, 6) base wrench [F_T, M_T] along a prescribed motion, static load at q = 0 removed."""
    F0, M0 = static_base_wrench(model, np.zeros(3))
    out = np.empty((len(q), 6))
    for k, state in enumerate(zip(q, qd, qdd)):
        F, M = base_wrench(model, *state)
        out[k, :3], out[k, 3:] = F - F0, M - M0
    return out


def bending_motion(t, roll):
    """q, q_d, q_dd (n, 3) for both segments bending psi at fixed roll [rad]."""
    psi, dpsi, ddpsi = (segment_bend_to_joint_angle(v) for v in quintic(t, T_START, T_END, 0.0, PSI_END))
    zero = np.zeros_like(t)
    return (np.column_stack([np.full_like(t, roll), psi, psi]), np.column_stack([zero, dpsi, dpsi]),
            np.column_stack([zero, ddpsi, ddpsi]))


def rolling_motion(t, bend1, bend2):
    """q, q_d, q_dd (n, 3) for roll psi at fixed segment bends [rad]."""
    psi, dpsi, ddpsi = quintic(t, T_START, T_END, 0.0, PSI_END)
    b1, b2 = segment_bend_to_joint_angle([bend1, bend2])
    zero = np.zeros_like(t)
    return (np.column_stack([psi, np.full_like(t, b1), np.full_like(t, b2)]),
            np.column_stack([dpsi, zero, zero]), np.column_stack([ddpsi, zero, zero]))


def first_moment_about_roll_axis(model: R3rtModel, bend1, bend2) -> float:
    """sum_i m_i x_i [kg m] of links 0..12 at phi = 0 (x from the roll axis, link 0 frame)."""
    kin = link_kinematics(model, [0.0, *segment_bend_to_joint_angle([bend1, bend2])])
    return float(model.masses @ (kin.p_com[:, 0] - model.p_T0_jnt[0]))


def _columns(t, q, wrench):
    cols = {"t_s": t, "phi_deg": np.rad2deg(q[:, 0])}
    for l in (1, 2):
        cols[f"beta{l}_joint_deg"] = np.rad2deg(q[:, l])
        cols[f"beta{l}_segment_deg"] = 6.0 * np.rad2deg(q[:, l])
    for k, (name, unit) in enumerate(zip(COMPONENTS, UNITS)):
        cols[f"{name}_{unit.replace(' ', '')}"] = wrench[:, k]
    return cols


def _peaks(wrench):
    return {name: {"max": float(wrench[:, k].max()), "min": float(wrench[:, k].min()),
                   "peak_abs": float(np.abs(wrench[:, k]).max())}
            for k, name in enumerate(COMPONENTS)}


def _figure(path, title, t, curves, dashed=()):
    fig, axes = subplots(2, 3, figsize=(13, 7), sharex=True)
    for label, wrench in curves.items():
        for k, ax in enumerate(axes.ravel()):
            ax.plot(t, wrench[:, k], label=label, ls="--" if label in dashed else "-")
    for k, ax in enumerate(axes.ravel()):
        ax.set_title(f"$({COMPONENTS[k][0]}_T)_{COMPONENTS[k][-1]}$")
        ax.set_ylabel(f"{COMPONENTS[k]} [{UNITS[k]}]")
        ax.grid(True, alpha=0.3)
        ax.axvline(T_END, color="0.6", lw=0.8, ls=":")
    for ax in axes[1]:
        ax.set_xlabel("t [s]")
    handles, labels = axes[0, 0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=2, fontsize=9)
    fig.suptitle(title + "  (static load at q = 0 subtracted; tail frame)")
    fig.tight_layout(rect=(0, 0.04 + 0.025 * ((len(labels) + 1) // 2), 1, 1))
    save_figure(fig, path)


def main(out_dir: Path) -> dict:
    out_dir = Path(out_dir)
    model = load_r3rt()
    t = np.linspace(0.0, DURATION, N_SAMPLES)
    d = np.pi / 180.0
    summary: dict = {"convention": "segment bend = 6 x joint angle (state beta_l is per joint, Eq. 6.5)",
                     "static_wrench_q0": dict(zip(COMPONENTS, np.concatenate(
                         static_base_wrench(model, np.zeros(3))).tolist())),
                     "bending": {}, "rolling": {}}

    bending = {}
    for roll in BENDING_ROLLS_DEG:
        q, qd, qdd = bending_motion(t, roll * d)
        wrench = case_wrench(model, q, qd, qdd)
        name = f"bending_phi{roll:g}"
        write_csv(out_dir / f"{name}.csv", _columns(t, q, wrench))
        bending[f"phi = {roll:g} deg"] = wrench
        summary["bending"][name] = _peaks(wrench)
    _figure(out_dir / "bending.png", "R3RT bending beta 0->90 deg per segment (15 deg per joint) "
            "in 0.5 s at fixed roll (cf. Fig. 6.3)", t, bending)

    com_case = ROLLING_BENDS_DEG[2]
    # Where this model (Table 6.1 values) puts the COM of links 0..12 exactly on the roll axis.
    bend_on_axis = brentq(lambda b1: first_moment_about_roll_axis(model, b1 * d, com_case[1] * d), -90.0, 0.0)
    summary["segment1_bend_for_com_on_axis_deg"] = bend_on_axis
    rolling, force_peak, dashed = {}, {}, []
    for b1, b2 in (*ROLLING_BENDS_DEG, (bend_on_axis, com_case[1])):
        q, qd, qdd = rolling_motion(t, b1 * d, b2 * d)
        wrench = case_wrench(model, q, qd, qdd)
        extra = (b1, b2) not in ROLLING_BENDS_DEG
        name = "rolling_com_on_axis" if extra else f"rolling_b{b1:g}_{b2:g}"
        write_csv(out_dir / f"{name}.csv", _columns(t, q, wrench))
        label = (f"(beta1, beta2) = ({b1:.4g}, {b2:g}) deg segment = ({b1 / 6:.4g}, {b2 / 6:g}) deg/joint"
                 + (": COM on roll axis in this model" if extra else ""))
        rolling[label] = wrench
        if extra:
            dashed.append(label)
        summary["rolling"][name] = _peaks(wrench)
        force_peak[(b1, b2)] = float(np.linalg.norm(wrench[:, :3], axis=1).max())
    _figure(out_dir / "rolling.png", "R3RT roll phi 0->90 deg in 0.5 s at fixed segment bends "
            "(cf. Fig. 6.4)", t, rolling, dashed)

    moments = {c: first_moment_about_roll_axis(model, c[0] * d, c[1] * d) for c in ROLLING_BENDS_DEG}
    summary["rolling_peak_force_N"] = {f"{c[0]:.4g},{c[1]:g}": v for c, v in force_peak.items()}
    summary["rolling_force_ratio_com_case"] = {
        f"vs {c[0]:g},{c[1]:g}": force_peak[com_case] / force_peak[c] for c in ROLLING_BENDS_DEG[:2]}
    summary["first_moment_about_roll_axis_kg_m"] = {f"{c[0]:g},{c[1]:g}": v for c, v in moments.items()}
    write_summary(out_dir / "summary.json", summary)
    return summary
