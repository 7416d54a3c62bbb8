"""How far a tiny change carries in the quadruped stabilization study (why graph and in-process runs part).

``python -m legged_sim.sensitivity [--M-delta 18] [--runs 10]`` runs the study (section 8.3, the
trot with the 0.2 s roll moment from ``metrics.T_DISTURB``) with the settled robot's lateral velocity
perturbed by 1e-12, 1e-9 and 1e-6 m/s and with the tail's wrench one plant step late (a perturbation;
the lockstep graph has no such delay), each against the unperturbed run, for the stabilizing and the
held tail: when the roll difference first exceeds 1e-6, 0.1 and 1 deg, its largest value, the peak
roll after the moment; then the scatter of that peak roll over ``--runs`` random perturbations of
1e-7 to 1e-5 m/s, for the studies' tail and for each tail path of TAIL_PATHS (the lockstep graph's
parts: its sensor model and estimator, RK4, the controller's 2 ms period; with sensor noise each
perturbed run also draws its own noise, seeds 2..runs + 1; the unperturbed run has the graph's seed 1).
Results in legged_sim/doc/legged.md ("Why the two part").
"""
from __future__ import annotations

import argparse
import sys

import numpy as np

from . import metrics, scenarios

DEG = np.pi / 180
THRESHOLDS_DEG = (1e-6, 0.1, 1.0)
#: Tail paths between the R3RT and its controller (scenarios.quadruped_stabilization options), the
#: studies' first (true state, semi-implicit Euler); GRAPH_TAIL is the lockstep graph's.
TAIL_PATHS = {
    "studies' tail (true state, Euler)": {},
    "true state, RK4, 2 ms": {**scenarios.GRAPH_TAIL, "sensing": "true"},
    "sensors, Euler": {"sensing": "sensors"},
    "graph's tail path (sensors, RK4, 2 ms)": scenarios.GRAPH_TAIL,
    "graph's tail path with sensor noise": {**scenarios.GRAPH_TAIL, "sensing": "noisy_sensors"},
}


def divergence(rec: dict, ref: dict) -> dict:
    """First times [s] the roll of ``rec`` differs from ``ref``'s by more than each of THRESHOLDS_DEG
    (nan: never), the largest difference [deg] and ``rec``'s peak |roll| after the disturbance [deg]."""
    n = min(len(rec["t"]), len(ref["t"]))
    d = np.degrees(np.abs(rec["rpy"][:n, 0] - ref["rpy"][:n, 0]))
    first = [float(rec["t"][np.argmax(d > th)]) if (d > th).any() else float("nan") for th in THRESHOLDS_DEG]
    after = rec["t"] >= metrics.T_DISTURB
    return {"first_exceeds_s": first, "max_difference_deg": float(d.max()),
            "peak_roll_deg": float(np.degrees(np.abs(rec["rpy"][after, 0]).max()))}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--M-delta", type=float, default=18.0, help="roll moment [N m]")
    parser.add_argument("--runs", type=int, default=10, help="random perturbations for the peak-roll scatter")
    args = parser.parse_args(argv)
    rng = np.random.default_rng(1)
    scatter = rng.choice([-1.0, 1.0], args.runs) * 10 ** rng.uniform(-7, -5, args.runs)
    for active in (True, False):
        ref = scenarios.quadruped_stabilization(args.M_delta, active).arrays()
        cases = {f"lateral velocity {v:+g} m/s": {"lateral_velocity": v} for v in (1e-12, 1e-9, -1e-9, 1e-6)}
        cases["wrench one plant step late"] = {"wrench_delay": True}
        print(f"tail {'stabilizing' if active else 'held'}: nominal peak roll "
              f"{divergence(ref, ref)['peak_roll_deg']:.2f} deg")
        for name, kw in cases.items():
            d = divergence(scenarios.quadruped_stabilization(args.M_delta, active, **kw).arrays(), ref)
            print(f"  {name}: roll differs by {'/'.join(f'{t:g}' for t in THRESHOLDS_DEG)} deg from "
                  f"{'/'.join(f'{t:.3f}' for t in d['first_exceeds_s'])} s, at most {d['max_difference_deg']:.2f} deg;"
                  f" peak roll {d['peak_roll_deg']:.2f} deg", flush=True)
        for path, kw in TAIL_PATHS.items():
            nominal = divergence(scenarios.quadruped_stabilization(args.M_delta, active, **kw).arrays(), ref)
            peaks = np.array([divergence(scenarios.quadruped_stabilization(
                args.M_delta, active, lateral_velocity=float(v), noise_seed=i + 2, **kw).arrays(), ref)["peak_roll_deg"]
                for i, v in enumerate(scatter)])
            print(f"  {path}: peak roll {nominal['peak_roll_deg']:.2f} deg unperturbed, over {args.runs} "
                  f"perturbations of 1e-7..1e-5 m/s {peaks.mean():.2f} +- {peaks.std(ddof=1):.2f} deg "
                  f"({peaks.min():.2f}-{peaks.max():.2f}), past the tipping criterion "
                  f"{int((peaks > np.degrees(metrics.TIP_ROLL)).sum())}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
