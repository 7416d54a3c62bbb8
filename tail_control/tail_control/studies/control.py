"""Case study ``control``: sensing and inner-loop control of both tails (dissertation chapter 7).

``./ros_ws/run.sh reproduce control`` writes to out/control/:

* ``usrt_sensing_linearization.{csv,png}``: analytic vs linear joint angles over
  the joint workspace (the content of Fig. 7.2), with K_phi, K_theta and the
  error ranges at the boundary and mean magnitudes in summary.json;
* per closed-loop run ``<run>.{csv,png}``: tracking, commands (tensions) and
  controller status; runs are the R3RT quintic bend-and-roll and the USRT
  yaw-bending and rolling motions of section 6.2.5, each with the nominal
  plant, a plant with 10 % heavier links (USRT: without and with cable
  friction mu = 0.05, run 4 s, with the converged error against the rest
  state of ``usrt_rest_error``), and with the sensor models + estimators in
  the loop; a USRT friction sweep (mu = 0..0.1, 10 % heavier plant); plus the
  USRT step response against Eq. 7.46 at the loop period and a 4x faster one;
* ``summary.json``: the numbers quoted in tail_control/doc/control.md.
"""
from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
from scipy.linalg import expm
from tail_dynamics import r3rt, usrt
from tail_dynamics.studies.output import save_figure, subplots, write_csv, write_summary

from ..closed_loop import (R3rtPlant, UsrtPlant, r3rt_sensing, run_closed_loop, true_state, usrt_rest_error,
                           usrt_sensing)
from ..config import load_control_parameters, load_sensor_parameters
from ..control.common import STATUS_OK
from ..control.r3rt import R3rtController
from ..control.usrt import MU, UsrtController
from ..estimation.usrt_sensors import fit_linear_coefficients, linearization_error_map, sensor_geometry
from ..references import hold, r3rt_bend_and_roll, usrt_rolling, usrt_yaw_bending

USRT_FRICTION = 0.05   # belt-friction coefficient of the perturbed USRT plant
USRT_FRICTION_SWEEP = (0.0, 0.01, 0.02, 0.05, 0.1)
USRT_PERTURBED_T_END = 4.0   # s: perturbed runs continue 3.2-3.5 s after the motion to show convergence
MASS_ERROR = 0.10      # plant links/base 10 % heavier than the controller's model


def _heavier(model, extra_fields: dict):
    return replace(model, **{k: (1 + MASS_ERROR) * getattr(model, k) for k in extra_fields})


def linear_error_odes(K0, K1, t, e0, ed0):
    """Solution of e_dd + K1 e_d + K0 e = 0 per coordinate (Eqs. 7.35, 7.46)."""
    out = np.empty((len(t), len(K0)))
    for i in range(len(K0)):
        A = np.array([[0.0, 1.0], [-K0[i], -K1[i]]])
        out[:, i] = [(expm(A * tk) @ [e0[i], ed0[i]])[0] for tk in t]
    return out


def _sensing_study(out_dir: Path, model, sensors) -> dict:
    geometry = sensor_geometry(sensors, model.beta_lim)
    fit = fit_linear_coefficients(sensors.sensor_radius, sensors.sensor_length, model.beta_lim)
    emap = linearization_error_map(geometry, np.radians(0.5))
    write_csv(out_dir / "usrt_sensing_linearization.csv", {k: np.degrees(v) for k, v in emap.items()})
    boundary = emap["beta"] >= model.beta_lim - np.radians(1.0)
    fig, axes = subplots(1, 2, figsize=(11, 4.5))
    for ax, key, name in zip(axes, ("phi_linear_error", "theta_linear_error"), ("pitch", "yaw")):
        sc = ax.scatter(np.degrees(emap["theta"]), np.degrees(emap["phi"]), c=np.degrees(emap[key]), s=4,
                        cmap="coolwarm")
        fig.colorbar(sc, ax=ax, label=f"linear - analytic {name} [deg]")
        ax.set_xlabel("yaw theta_j [deg]")
        ax.set_ylabel("pitch phi_j [deg]")
        ax.set_title(f"Eq. 7.17 linearization error, {name}")
        ax.set_aspect("equal")
    save_figure(fig, out_dir / "usrt_sensing_linearization.png")

    def rng(key, mask):
        v = np.degrees(emap[key][mask])
        return [float(v.min()), float(v.max())]
    return {
        "sensor_radius_mm": sensors.sensor_radius * 1e3, "sensor_length_mm": sensors.sensor_length * 1e3,
        "A11_mm_per_rad": fit["A11"] * 1e3, "A21_mm_per_rad": fit["A21"] * 1e3,
        "A12_mm_per_rad": fit["A12"] * 1e3, "A22_mm_per_rad": fit["A22"] * 1e3,
        "K_phi_mm_per_rad": fit["k_phi"] * 1e3, "K_theta_mm_per_rad": fit["k_theta"] * 1e3,
        "pitch_linearization_error_at_boundary_deg": rng("phi_linear_error", boundary),
        "yaw_linearization_error_at_boundary_deg": rng("theta_linear_error", boundary),
        "pitch_linearization_error_mean_abs_deg": float(np.degrees(np.abs(emap["phi_linear_error"]).mean())),
        "yaw_linearization_error_mean_abs_deg": float(np.degrees(np.abs(emap["theta_linear_error"]).mean())),
        "analytic_vs_exact_max_deg": float(np.degrees(np.max(np.hypot(emap["phi_analytic_vs_true"],
                                                                      emap["theta_analytic_vs_true"])))),
        "workspace_samples": int(emap["phi"].size),
    }


def _plot_run(out_dir: Path, name: str, log, y, labels, tension_labels):
    fig, axes = subplots(3, 1, figsize=(9, 9), sharex=True)
    for i, lab in enumerate(labels):
        line, = axes[0].plot(log.t, np.degrees(y[:, i]), label=lab)
        axes[0].plot(log.t, np.degrees(log.ref[:, i]), "--", color=line.get_color(), lw=0.8)
    axes[0].set_ylabel("angle [deg] (dashed: reference)")
    axes[0].legend(ncol=4, fontsize=8)
    axes[0].set_title(name)
    for i, lab in enumerate(tension_labels):
        axes[1].plot(log.t, log.u[:, i], label=lab)
    axes[1].set_ylabel("command [N, N m]")
    axes[1].legend(ncol=6, fontsize=8)
    axes[2].step(log.t, log.status, where="post", label="status")
    axes[2].step(log.t, np.where(log.cable_set == 255, -1, log.cable_set), where="post", label="cable set (-1: none)")
    axes[2].set_ylabel("status / set")
    axes[2].set_xlabel("t [s]")
    axes[2].legend(fontsize=8)
    save_figure(fig, out_dir / f"{name}.png")


def _record(out_dir: Path, name: str, log, y, labels, tension_labels) -> dict:
    err = y - log.ref
    cols = {"t": log.t}
    for i, lab in enumerate(labels):
        cols[f"{lab}_deg"] = np.degrees(y[:, i])
        cols[f"{lab}_ref_deg"] = np.degrees(log.ref[:, i])
        cols[f"{lab}_err_deg"] = np.degrees(err[:, i])
    for i, lab in enumerate(tension_labels):
        cols[lab] = log.u[:, i]
    cols["status"] = log.status
    cols["cable_set"] = log.cable_set
    write_csv(out_dir / f"{name}.csv", cols)
    _plot_run(out_dir, name, log, y, labels, tension_labels)
    return {"max_abs_error_deg": np.degrees(np.abs(err).max(axis=0)).tolist(),
            "final_abs_error_deg": np.degrees(np.abs(err[-1])).tolist(),
            "rms_error_deg": np.degrees(np.sqrt((err**2).mean(axis=0))).tolist(),
            "min_command": float(log.u.min()), "max_command": float(log.u.max()),
            "steps_not_ok": int(np.sum(log.status != STATUS_OK)),
            "cable_sets_used": sorted(set(int(s) for s in log.cable_set)),
            "compute_time_median_us": float(np.median(log.compute_time) * 1e6),
            "compute_time_p99_us": float(np.percentile(log.compute_time, 99) * 1e6)}


def _r3rt_runs(out_dir: Path, model, control, sensors) -> dict:
    e0 = np.radians([5.0, -2.0, 3.0])
    ref = r3rt_bend_and_roll(np.radians([90.0, 15.0, 15.0]), 0.1, 0.6)
    heavy = _heavier(model, {"m_0", "m_link", "I_0", "I_link"})
    runs = {"r3rt_nominal": (model, true_state(3)), "r3rt_heavier_plant": (heavy, true_state(3)),
            "r3rt_estimated": (model, r3rt_sensing(sensors, np.random.default_rng(1)))}
    out = {}
    for name, (plant_model, sense) in runs.items():
        log = run_closed_loop(R3rtPlant(plant_model, e0), R3rtController(model, control), ref, sense, 1.2,
                              control.control_period)
        out[name] = _record(out_dir, name, log, log.q, ["phi", "beta_1", "beta_2"], ["tau", "T_1", "T_2"])
        e = log.q - log.ref
        pred = linear_error_odes(np.array(control.K0), np.array(control.K1), log.t, e0, np.zeros(3))
        out[name]["max_deviation_from_eq_7_35_deg"] = np.degrees(np.abs(e - pred).max(axis=0)).tolist()
    return out


def _usrt_run(model, plant_model, control, ref, sense, t_end):
    c = UsrtController(model, control)
    plant = UsrtPlant(plant_model, np.zeros(12))
    run_closed_loop(plant, c, hold(ref(0.0).position), true_state(12), 1.0, control.control_period)
    return run_closed_loop(plant, c, ref, sense, t_end, control.control_period)


def _convergence(model, plant_model, control, log, t_motion) -> dict:
    """Tracking error at the end of the motion and of the run, against the rest state of usrt_rest_error."""
    err = log.q @ MU.T - log.ref
    z_mass, band = usrt_rest_error(model, plant_model, control.K0, log.q[-1], log.u[-1])
    k = int(round(t_motion / control.control_period))
    return {"t_end_s": float(log.t[-1]), "error_at_end_of_motion_deg": np.degrees(err[k]).tolist(),
            "converged_error_deg": np.degrees(err[-1]).tolist(),
            "rest_mass_offset_deg": np.degrees(z_mass).tolist(),
            "rest_friction_band_deg": np.degrees(band).tolist(),
            "inside_rest_band": bool(np.all(np.abs(err[-1] - z_mass) <= band + 1e-9))}


def _usrt_runs(out_dir: Path, model, control, sensors) -> dict:
    geometry = sensor_geometry(sensors, model.beta_lim)
    heavier = _heavier(model, {"m_0", "m_link", "I_link"})
    perturbed = replace(heavier, mu_friction=USRT_FRICTION)
    motions = {"yaw": (usrt_yaw_bending(np.radians(15.0), 0.0, 0.5), 0.5, 1.5),
               "roll": (usrt_rolling(np.radians(15.0), 0.0, -np.pi, 0.0, 0.8), 0.8, 1.8)}
    labels = ["psi_1", "psi_2", "eta_1", "eta_2"]
    tensions = [f"T_{k}" for k in range(1, 7)]
    out = {}
    for motion, (ref, t_motion, t_end) in motions.items():
        variants = {"nominal": (model, true_state(12), t_end),
                    "heavier_plant": (heavier, true_state(12), USRT_PERTURBED_T_END),
                    "heavier_friction_plant": (perturbed, true_state(12), USRT_PERTURBED_T_END),
                    "estimated": (model, usrt_sensing(model, geometry, sensors, np.random.default_rng(2)), t_end)}
        for variant, (plant_model, sense, t_run) in variants.items():
            name = f"usrt_{motion}_{variant}"
            log = _usrt_run(model, plant_model, control, ref, sense, t_run)
            out[name] = _record(out_dir, name, log, log.q @ MU.T, labels, tensions)
            if plant_model is not model:
                out[name]["convergence"] = _convergence(model, plant_model, control, log, t_motion)
        # friction sweep (plant 10 % heavier): error vs mu
        sweep = {}
        for mu in USRT_FRICTION_SWEEP:
            plant_model = replace(heavier, mu_friction=mu)
            log = _usrt_run(model, plant_model, control, ref, true_state(12), USRT_PERTURBED_T_END)
            sweep[f"mu_{mu:g}"] = _convergence(model, plant_model, control, log, t_motion)
        out[f"usrt_{motion}_friction_sweep"] = sweep
    # Step response against Eq. 7.46, at the loop period and a 4x faster one (the deviation is structural).
    z_step = np.radians([10.0, 5.0, -10.0, 8.0])
    for dt in (control.control_period, control.control_period / 4):
        name = f"usrt_step_{dt * 1e3:g}ms"
        c = UsrtController(model, control)
        plant = UsrtPlant(model, np.zeros(12))
        run_closed_loop(plant, c, hold(np.zeros(4)), true_state(12), 1.0, dt)
        log = run_closed_loop(plant, c, hold(z_step), true_state(12), 0.8, dt)
        z = log.q @ MU.T
        e = z - log.ref
        pred = linear_error_odes(np.array(control.K0), np.array(control.K1), log.t, e[0], log.qd[0] @ MU.T)
        rec = _record(out_dir, name, log, z, labels, tensions)
        rec["max_deviation_from_eq_7_46_deg"] = np.degrees(np.abs(e - pred).max(axis=0)).tolist()
        rec["max_deviation_from_eq_7_46_fraction_of_step"] = float(np.abs(e - pred).max() / np.abs(z_step).max())
        fig, ax = subplots(figsize=(8, 4))
        for i, lab in enumerate(labels):
            line, = ax.plot(log.t, np.degrees(e[:, i]), label=f"{lab} simulated")
            ax.plot(log.t, np.degrees(pred[:, i]), "--", color=line.get_color(), label=f"{lab} Eq. 7.46")
        ax.set_xlabel("t [s]")
        ax.set_ylabel("z error [deg]")
        ax.set_title(f"{name}: z error vs Eq. 7.46")
        ax.legend(ncol=2, fontsize=8)
        save_figure(fig, out_dir / f"{name}_vs_eq_7_46.png")
        out[name] = rec
    return out


def main(out_dir: Path) -> dict:
    out_dir = Path(out_dir)
    r3rt_model, usrt_model = r3rt.load_r3rt(), usrt.load_usrt()
    r3rt_control, usrt_control = load_control_parameters()
    r3rt_sensors, usrt_sensors = load_sensor_parameters()
    summary = {
        "usrt_sensing": _sensing_study(out_dir, usrt_model, usrt_sensors),
        "r3rt": _r3rt_runs(out_dir, r3rt_model, r3rt_control, r3rt_sensors),
        "usrt": _usrt_runs(out_dir, usrt_model, usrt_control, usrt_sensors),
        "settings": {"mass_error": MASS_ERROR, "usrt_plant_friction": USRT_FRICTION,
                     "usrt_friction_velocity_m_per_s": usrt_model.friction_velocity,
                     "usrt_T_min_N": usrt_model.T_min, "control_period_s": usrt_control.control_period,
                     "r3rt_K0": r3rt_control.K0, "r3rt_K1": r3rt_control.K1,
                     "usrt_K0": usrt_control.K0, "usrt_K1": usrt_control.K1},
    }
    write_summary(out_dir / "summary.json", summary)
    return summary
