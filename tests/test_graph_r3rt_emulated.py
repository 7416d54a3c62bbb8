"""R3RT through the emulated hardware, lockstep (ros_ws/launch/r3rt_emulated_lockstep.sh), from its bag.

The scenario: mcu_emulator (firmware core, master/slave slip-ring link with its UART delay, ESCON
models, the R3RT with its rotors) + teensy_driver + estimator + inner and outer loop following the
quintic bend and roll of section 6.1.5; simulated time starts at rest when motor power is on
(graph.py's ``start_on_enable``).  Checked from the bag (mcap_ros2):

* every node ran and stopped with exit code 0; the driver never lost the link, no watchdog trip,
  no clamped set point; every controller status OK;
* the references are the quintic bend and roll (params/r3rt.yaml) at their stamps;
* tracking: the true state (the emulator's) stays within a tolerance derived from an independent
  loop of the same physics without ROS, firmware, link or estimator: the emulator's R3RT model
  (``R3rtTail``: rigid gear trains, rotor inertia, ESCONs, friction), the library's controller, the
  driver's current conversion and the ESCON current limit, exact state feedback, the bag's own
  references, started from the bag's true state.  That loop is run with the command delayed by one
  control period (what the slip-ring UART's 1 ms each way adds); the graph may exceed its error by
  one encoder LSB (the MA3's 10-bit quantization of the feedback) plus 10 % (speed-monitor noise and
  the quantized integrator);
* the motor currents stay within the ESCON peak current;
* determinism: the scenario run twice gives identical content on every recorded topic (the
  controller's measured compute_time, /diagnostics and the lifecycle transition events, all wall-clock
  figures, excepted), however loaded the machine.  Both runs come from the one module fixture, so the
  other checks read the first run and the suite runs the scenario twice, not once per test.
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from emulated_runs import (
    EMULATED_NODES,
    NOT_DETERMINISTIC,
    by_stamp,
    decode,
    diagnostics,
    differing_topics,
    run_scenario,
    summary,
    truth_at,
)
from tail_control.config import load_control_parameters, load_sensor_parameters
from tail_control.control.common import Reference
from tail_control.control.r3rt import R3rtController
from tail_control.estimation.estimate import EstimateFlag, StateEstimate
from tail_control.references import r3rt_bend_and_roll
from tail_drivers.emulator.plant import MotorCommand, emulated_tail
from tail_drivers.hardware.commands import setpoints
from tail_drivers.hardware.config import load_driver_config
from tail_drivers.transmission import load_transmission, reflected_inertia

from tail_dynamics import r3rt

DURATION = 1.0          # s simulated: bend and roll 0.2-0.7 s, then 0.3 s settling
PERIOD, DT = 0.002, 0.001
TARGET = np.array([np.pi / 2, np.radians(15.0), np.radians(15.0)])   # params/r3rt.yaml: roll, bend, bend


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    base = tmp_path_factory.mktemp("r3rt_emulated")
    out = []
    for name in ("a", "b"):
        run_scenario("r3rt_emulated_lockstep.sh", base / name, DURATION)
        out.append((base / name, decode(base / name)))
    return out


@pytest.fixture(scope="module")
def run(runs):
    return runs[0]


def _independent_loop(msgs, delay_periods: int):
    """Max |q - r| per coordinate of the loop of the module doc over the bag's references."""
    model = r3rt.load_r3rt()
    tr = load_transmission("r3rt", model=model)
    ctl = R3rtController(model, replace(load_control_parameters()[0], control_period=PERIOD),
                         reflected_inertia(tr))           # as graph.py gives the inner loop
    peak = np.asarray(load_driver_config("r3rt").peak_current)
    refs = sorted(by_stamp(msgs["/tail/reference"]).items())
    truth = by_stamp(msgs["/tail/true_joint_states"])
    tail = emulated_tail("r3rt")
    first = truth[refs[0][0]]
    tail.q, tail.qd = np.array(first.position), np.array(first.velocity)
    ok = np.ones(3, dtype=bool)
    queue = [np.zeros(3)] * delay_periods
    err = []
    for stamp, r in refs:
        ref = Reference(np.array(r.position), np.array(r.velocity), np.array(r.acceleration))
        err.append(np.abs(tail.q - ref.position))
        out = ctl.step(StateEstimate(stamp * 1e-9, tail.q.copy(), tail.qd.copy(), ok, ok, EstimateFlag.NONE), ref)
        queue.append(np.clip(setpoints(tr, "current", 1, out.u, tail.motor_speed), -peak, peak))
        current = queue.pop(0)
        for _ in range(round(PERIOD / DT)):
            tail.step(MotorCommand(np.ones(3, dtype=bool), np.zeros(3, dtype=int), current), DT)
    return np.max(err, axis=0)


def test_every_node_ran_and_the_link_held(run):
    out, msgs = run
    s = summary(out)
    assert s["failure"] is None and s["ended_by"] == "duration"
    assert EMULATED_NODES <= set(s["exit_codes"]) and all(c == 0 for c in s["exit_codes"].values()), s
    driver = diagnostics(msgs, "teensy_driver")
    # from its first active report on the driver stays active; only the stop's deactivate may end it (a report
    # of the I/O thread can land between the driver's deactivate and its shutdown)
    states = [d[3]["state"] for d in driver]
    assert "active" in states, states
    run_on = states[states.index("active"):]
    while run_on and run_on[-1] == "inactive":
        run_on.pop()
    assert set(run_on) == {"active"}, states
    for _, _, _, v in driver:
        assert v["link_losses"] == "0" and v["watchdog_trips"] == "0" and v["clamped_values"] == "0", v
    status = [m.status for m in msgs["/tail/controller_status"]]
    assert len(status) >= 0.9 * DURATION / PERIOD and status.count(0) == len(status)


def test_references_are_the_quintic_bend_and_roll(run):
    _, msgs = run
    refs = sorted(by_stamp(msgs["/tail/reference"]).items())
    t0 = refs[0][0]
    start, duration = 0.2, 0.5                      # params/r3rt.yaml outer_loop
    quintic = r3rt_bend_and_roll(TARGET, start, start + duration)
    for stamp, m in refs:
        r = quintic((stamp - t0) * 1e-9)
        assert np.allclose(m.position, r.position, atol=1e-12) and np.allclose(m.velocity, r.velocity, atol=1e-9)
    assert (refs[-1][0] - t0) * 1e-9 >= DURATION - 2 * PERIOD


def test_tail_tracks_within_the_independent_loop_bound(run):
    _, msgs = run
    refs = sorted(by_stamp(msgs["/tail/reference"]).items())
    stamps = [s for s, _ in refs]
    q = truth_at(msgs, stamps)
    err_graph = np.abs(q - np.array([m.position for _, m in refs])).max(axis=0)
    err_loop = np.maximum(_independent_loop(msgs, 0), _independent_loop(msgs, 1))
    sensors = load_sensor_parameters()[0]
    lsb = 2 * np.pi / sensors.encoder_counts_per_rev / np.array([sensors.roll_belt_ratio, 6.0, 6.0])
    assert np.all(err_graph <= 1.1 * err_loop + lsb), (np.degrees(err_graph), np.degrees(err_loop))
    # the bound is a tight one: a few degrees at most (a quarter of a period's motion would be far more)
    assert np.all(err_loop < np.radians(3.0)), np.degrees(err_loop)
    # and the tail ends at the target: within the bound's settled part plus one LSB
    assert np.all(np.abs(q[-1] - TARGET) <= np.radians(0.5) + lsb), np.degrees(q[-1] - TARGET)


def test_motor_currents_within_the_escon_peak(run):
    _, msgs = run
    peak = np.asarray(load_driver_config("r3rt").peak_current)
    current = np.array([m.effort for m in msgs["/tail/motor_states"]])
    assert current.shape[1] == 3 and np.all(np.abs(current) <= peak * (1 + 2.0 ** -10))


def test_the_two_runs_are_identical(runs):
    (_, a), (_, b) = runs
    assert {"/clock", "/tail/sensors/raw", "/tail/motor_states", "/tail/joint_states", "/tail/true_joint_states",
            "/tail/reference", "/tail/actuator_command", "/tail/controller_status"} <= set(a)
    # counted on the deterministic topics: a lifecycle transition event is published on the wall clock, as
    # soon as the transition happens, so how many the recorder has matched by then differs run to run
    assert {t: len(v) for t, v in a.items() if not NOT_DETERMINISTIC.search(t)} == \
        {t: len(v) for t, v in b.items() if not NOT_DETERMINISTIC.search(t)}
    assert not differing_topics(a, b)
