"""The launched quadruped stabilization (section 8.3) is the in-process study with the graph's tail path.

ros_ws/launch/quadruped_stabilization_lockstep.sh (tail_plant with its R3RT sensor model and RK4,
state_estimator, inner_loop at 2 ms, outer_loop on /body/state, legged_plant, recorder) runs 1.7
simulated seconds (the 18 N m roll moment starts at 1.5 s), without and with the sensor noise.
``scenarios.quadruped_stabilization(..., **GRAPH_TAIL)`` (sensing "sensors", or "noisy_sensors" with
the tail_plant's seed) gives the graph's body roll at every plant step to 1e-9 deg (measured
4e-13 without noise, 2e-11 with, over the whole 3.5 s run): the graph's figures (22.5 deg peak,
tipping with noise) come from the sensing path, and its chain has no extra delay: the same study
with the wrench one plant step late, or with any one part of the tail path as in the studies (true
state, semi-implicit Euler, the controller's period stated as 1 ms), parts from it by degrees
within the 1.7 s (measured 2.4-13.7 deg; the trot is chaotic: doc/legged.md, "Why the two part").
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from emulated_runs import decode, ns, run_scenario, summary
from legged_sim import scenarios
from tail_control.behaviours.outer_loop import roll_pitch_yaw

DURATION = 1.7
M_DELTA = 18.0      # graph_studies.QUAD_M_DELTA


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    base = tmp_path_factory.mktemp("quadruped_sensing")
    out = {}
    for noise in (False, True):
        run = base / ("noise" if noise else "quiet")
        run_scenario("quadruped_stabilization_lockstep.sh", run, DURATION,
                     sets=[f"tail_plant.sensor_noise={'true' if noise else 'false'}"])
        assert summary(run)["failure"] is None
        out[noise] = run
    return out


def _roll(run: Path) -> tuple[np.ndarray, np.ndarray]:
    body = decode(run)["/body/state"]
    t = np.array([ns(m.header.stamp) * 1e-9 for m in body])
    o = [m.pose.pose.orientation for m in body]
    return t, np.array([roll_pitch_yaw(q.w, q.x, q.y, q.z)[0] for q in o])


def _roll_difference_deg(run: Path, **options) -> float:
    t, roll = _roll(run)
    rec = scenarios.quadruped_stabilization(M_DELTA, True, duration=DURATION, **options).arrays()
    assert len(t) == len(rec["t"]) == round(DURATION / 1e-3)
    np.testing.assert_allclose(t, rec["t"], atol=1e-9)
    return float(np.degrees(np.abs(rec["rpy"][:, 0] - roll).max()))


def test_the_graph_is_the_in_process_study_with_its_tail_path(runs):
    assert _roll_difference_deg(runs[False], **scenarios.GRAPH_TAIL) < 1e-9
    assert _roll_difference_deg(runs[True], **{**scenarios.GRAPH_TAIL, "sensing": "noisy_sensors"}) < 1e-9


@pytest.mark.parametrize("change", [{"wrench_delay": True}, {"sensing": "true"}, {"integrator": "euler"},
                                    {"controller_period": None}])
def test_every_part_of_the_tail_path_shows_in_the_graphs_roll(runs, change):
    assert _roll_difference_deg(runs[False], **{**scenarios.GRAPH_TAIL, **change}) > 0.5
