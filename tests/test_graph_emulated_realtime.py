"""Real time through the emulated hardware (usrt_emulated_realtime.sh, r3rt_emulated_realtime.sh), from the bag.

In real time every node, the emulator's 1 kHz thread included, runs on the wall clock, so on a shared
2-core machine the loop rate, the deadline misses and the tracking depend on the load (measured at load
12-23 under ``nice -n 19``: 35-105 raw frames/s, a real control step every 10-140 ms, median 17-28 ms,
never two steps within 6 ms in a row; the R3RT loop, designed for 500 Hz with a triple pole at 20 rad/s,
then goes unstable and its roll can spin through several turns).  So the assertions are what must hold
whatever the load:

* every node ran and stopped with exit code 0 (the scenario ended by its duration);
* the driver never lost the link, and while the loop ran (first control step to last command, wall
  clock) the firmware watchdog never tripped and motor power stayed on, given a link timeout and a
  watchdog timeout (2 s each) above the scheduling stalls of a loaded machine (0.3-1.7 s measured; with
  the hardware's 50 ms watchdog every loaded run lost motor power within 2-5 s of device time, before
  the motion started, and the tail hung unpowered through the run).  After the inner loop is stopped
  nothing feeds the watchdog until the driver is stopped (graph.py's STOP_ORDER), so a trip there is
  allowed;
* every loop topic was recorded at a plausible rate: at least 10 Hz over the run (a sanity floor, 3x
  below the slowest loaded figure), sensor frames in strictly increasing stamp and device sequence
  (nothing duplicated or reordered), control steps never closer than the control period (500 Hz at most);
* every command within its limits: USRT tensions in [T_min, T_max], R3RT motor currents within the
  ESCON peak;
* the run summary is meaningful: the emulator's truth and the references share one clock (the
  references lie within the truth's span; the estimate at a stamp agrees with the truth interpolated
  to it to 0.5 deg in the median, the sensing error, beyond what the truth moved in the frame's transport
  time (|q_dot| times the driver's measured round-trip p99: a frame is stamped when the driver reads it,
  measured 5-10 ms after the emulator sampled it at load 35), where mismatched time bases (simulated vs
  wall time, or seconds apart) would be far off; the
  R3RT compared modulo one turn of each single-turn encoder, roll and pulleys, which is all they read:
  at load 35 a diverged R3RT spun its roll 11 turns (the roll has no stop: slip ring) and, before the
  emulator's joint stops, its bends to 12000 deg), and the summary's tracking figures are finite;
* tracking, as the real-time loop does it (``test_every_control_step_is_the_librarys_law...``): the
  tracking error of a real-time run is set by the schedule the machine gave it, so it is checked against
  an independent replay of that schedule rather than against a fixed bound.  Every control step of the
  bag (a ControllerStatus with a finite tracking error) is replayed, in order, through a fresh library
  controller (the same class and control.yaml gains as the node, its integrator and command hold carried
  from step to step) on the recorded joint state of its stamp and the reference the node used: the
  newest recorded reference at most ``reference_timeout`` older than the sample, advanced to the
  sample's time with its rates (inner_loop's real-time rule; which reference it was is read from the
  status's tracking error, reference minus estimate, to 1e-9 rad, and it is never older than the one of the
  step before: ``emulated_runs.replay_control_steps``).  The replay must give the same status
  and the same cable tensions (USRT all six, R3RT T_1 and T_2: the status carries them), and the same
  whole command (the R3RT's roll torque too) on at least 90 % of the steps, less one (commands are best
  effort: the recorder may miss some on a starved machine, and a replay cut short can be two steps long;
  a joint state it missed, at most 10 % of the steps,
  ends the replay at that step, since the controller's state after it depends on that sample).  A joint
  state with NaN (a diverged tail out of the sensors' range) gives the estimate-invalid fallback, no
  law: its status and, for the USRT, its tensions are compared, the estimate held from the joint states
  the node answered (those with a command of their stamp), as the node holds it.  The first step acts on
  the tail at rest within the sensors' range (the reference starts where the tail is), so it must be
  valid; how many follow depends on the load (a starved R3RT diverged after 16 of 129 steps at load 16).
  The tolerance is float rounding (1e-9 relative),
  since the same arithmetic on the same inputs is exact.  A controller that pairs a sample with the wrong
  reference, does not advance it, mixes up the units or signs, runs other gains or loses its integrator
  state between steps fails this, whatever the load (checked on recorded bags: the reference not
  advanced, K0 x 1.05, the integrator off each fail; 16 bags of loads 10-35 pass).  A fixed tracking
  bound cannot hold here (the measured errors span 8-160 deg with the load); the lockstep tests bound
  the tracking itself.
"""
from __future__ import annotations

import functools
import json

import numpy as np
import pytest
from emulated_runs import (
    EMULATED_NODES,
    assert_estimate_on_the_truths_clock,
    assert_loop_rates,
    assert_whole_commands,
    decode,
    diagnostics,
    graph_summary,
    ns,
    plain,
    replay_control_steps,
    run_scenario,
    summary,
)
from tail_control.config import load_control_parameters, load_sensor_parameters
from tail_control.nodes.inner_loop import SETTINGS as INNER_LOOP_SETTINGS
from tail_drivers.hardware.config import load_driver_config
from tail_drivers.transmission import load_transmission, reflected_inertia

from tail_dynamics import usrt
from tail_dynamics.r3rt import JOINTS_PER_SEGMENT

DURATION = 3.0                 # wall seconds from the outer loop's start
PERIOD, SAMPLE = 0.002, 0.001  # control period, device sample period [s]
FLOOR_HZ = 10.0
# a link timeout, a reply timeout (HELLO at configure) and a firmware watchdog above a loaded machine's stalls
LOADED_MACHINE = ["teensy_driver.link_timeout=2.0", "teensy_driver.reply_timeout=2.0",
                  "teensy_driver.watchdog_timeout=2.0"]
LOOP_TOPICS = ("/tail/sensors/raw", "/tail/joint_states", "/tail/reference", "/tail/controller_status",
               "/tail/actuator_command")


@pytest.fixture(scope="module", params=["usrt", "r3rt"])
def run(request, tmp_path_factory):
    tail = request.param
    out = tmp_path_factory.mktemp(f"{tail}_realtime") / "run"
    run_scenario(f"{tail}_emulated_realtime.sh", out, DURATION, sets=LOADED_MACHINE)
    graph_summary(out)
    return tail, out, decode(out, with_log_time=True)


LOGGED = ("mcu_emulator", "teensy_driver")     # whose log tails a failure shows
LOG_LINES = 40


def _with_logs(test):
    """The test, its failure message followed by the tails of the emulator's and the driver's logs (a CI
    failure must say why: a dead emulator thread, a lost link)."""
    @functools.wraps(test)
    def wrapped(run, *args, **kwargs):
        try:
            return test(run, *args, **kwargs)
        except AssertionError as exc:
            tails = []
            for name in LOGGED:
                path = run[1] / "logs" / f"{name}.log"
                lines = path.read_text(errors="replace").splitlines()[-LOG_LINES:] if path.exists() else ["(no log)"]
                tails.append(f"--- last {LOG_LINES} lines of {path}:\n" + "\n".join(lines))
            raise AssertionError("\n".join([str(exc), *tails])) from exc
    return wrapped


@_with_logs
def test_every_node_ran_and_stopped_cleanly(run):
    _, out, _ = run
    s = summary(out)
    assert s["failure"] is None and s["ended_by"] == "duration" and not s["lockstep"]
    assert EMULATED_NODES <= set(s["exit_codes"]) and all(c == 0 for c in s["exit_codes"].values()), s


@_with_logs
def test_driver_kept_the_link_and_motor_power(run):
    _, out, msgs = run
    bare = plain(msgs)
    driver = diagnostics(bare, "teensy_driver")
    assert len(driver) >= 2
    for _, _, _, v in driver:
        assert v["link_losses"] == "0" and v["reconnects"] == "0" and v["link_up"] == "True", v
    assert "re-established" not in (out / "logs" / "teensy_driver.log").read_text()
    # while the loop ran (from its first control step to its last command, wall clock): no watchdog trip, power
    # on.  After the inner loop stops, nothing feeds the watchdog until the driver is stopped next (graph.py's
    # STOP_ORDER), so a trip there is the stop's order, not a fault of the run.
    first = min(t for t, m in msgs["/tail/controller_status"] if np.all(np.isfinite(m.tracking_error)))
    last = max(t for t, _ in msgs["/tail/actuator_command"])
    assert all(v["watchdog_trips"] == "0" for t, _, _, v in driver if t <= last), driver
    emulator = [v for t, _, _, v in diagnostics(bare, "mcu_emulator") if first <= t <= last]
    assert emulator and all(v["power"] == "True" for v in emulator), emulator


@_with_logs
def test_loop_topics_at_plausible_rates(run):
    _, _, msgs = run
    msgs = plain(msgs)
    assert_loop_rates(msgs, LOOP_TOPICS, FLOOR_HZ)
    # control steps (a deadline miss also reports ESTIMATE_INVALID, stamped now, with a NaN tracking error)
    steps = np.diff([ns(m.header.stamp) for m in msgs["/tail/controller_status"]
                     if np.all(np.isfinite(m.tracking_error))])
    assert steps.min() >= round((PERIOD - SAMPLE / 2) * 1e9)


@_with_logs
def test_commands_within_limits(run):
    tail, _, msgs = run
    msgs = plain(msgs)
    if tail == "usrt":
        model = usrt.load_usrt()
        t_max = load_control_parameters()[1].T_max
        u = np.array([m.values for m in msgs["/tail/actuator_command"]])
        assert u.shape[1] == 6 and u.min() >= model.T_min - 1e-9 and u.max() <= t_max
    else:
        peak = np.asarray(load_driver_config("r3rt").peak_current)
        current = np.array([m.effort for m in msgs["/tail/motor_states"]])
        assert current.shape[1] == 3 and np.all(np.abs(current) <= peak * (1 + 2.0 ** -10))


@_with_logs
def test_summary_matches_truth_and_references_on_one_clock(run):
    tail, out, msgs = run
    turn = None
    if tail == "r3rt":   # single-turn encoders: compared modulo one encoder turn, which is all they read
        sensors = load_sensor_parameters()[0]
        turn = 2 * np.pi / np.array([sensors.roll_belt_ratio, JOINTS_PER_SEGMENT, JOINTS_PER_SEGMENT])
    assert_estimate_on_the_truths_clock(plain(msgs), "teensy_driver", FLOOR_HZ * DURATION, SAMPLE, turn)
    s = json.loads((out / "summary.json").read_text())
    assert len(s["tracking_max_error_deg"]) == (4 if tail == "usrt" else 3)
    assert np.all(np.isfinite(s["tracking_max_error_deg"])) and (out / "summary.png").stat().st_size > 10_000


@_with_logs
def test_every_control_step_is_the_librarys_law_on_what_the_node_had(run):
    """The replay of the module doc: every real control step of the bag, through the library controller."""
    tail, _, msgs = run
    # graph.py gives the inner loop the rotors' inertia
    mass = reflected_inertia(load_transmission(tail))      # the R3RT's on the package's model, as graph.py's
    replay = replay_control_steps(tail, plain(msgs), PERIOD, INNER_LOOP_SETTINGS["reference_timeout"].default, mass)
    valid = replay.steps - replay.invalid   # a diverged, starved run reads out of the sensors' range (NaN) a while
    assert_whole_commands(replay, valid)
