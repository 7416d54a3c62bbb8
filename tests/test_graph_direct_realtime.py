"""Real time on the fastest path (ros_ws/launch/usrt_emulated_direct_realtime.sh), from the bag.

The emulated MCU runs on the wall clock (its 1 kHz thread); the direct_loop node owns its pty and runs
read -> estimate -> control -> write on its own thread at the script's 1 kHz; outer loop, load-cell pair,
markers and recorder run as their own processes.  As in test_graph_emulated_realtime.py (whose module doc
gives the reasons) the loop rate, the deadline misses and the tracking error depend on the load of the
machine, so the assertions are what must hold whatever the load.  Where the direct loop differs from the
topic graph it is said:

* every node ran and stopped with exit code 0, the scenario ended by its duration, real time, direct;
* the direct loop never lost the link (no link loss, no reconnect, link up in every /diagnostics of it),
  given a link timeout, a reply timeout (HELLO at configure) and a firmware watchdog of 2 s each, through
  the direct_loop's parameters, above the scheduling stalls of a loaded machine (the script's 1 s link
  timeout and driver.yaml's 50 ms watchdog are the ones a real MCU wants).  No watchdog trip at all, not
  even at the stop: unlike the topic graph (inner loop stopped before the driver), the node that feeds
  the watchdog is the one that powers off; once the outer loop stops, its last reference goes stale
  (``reference_timeout``) and every sample gets the safe command until the direct loop's own shutdown
  sends zero set points and powers off.  The emulator reports motor power on from the first control
  step to the last command (both by stamp: a command's stamp precedes its write, which precedes the
  power-off; an emulator /diagnostics stamp follows the reading of its values);
* every loop topic was recorded at a plausible rate (at least 10 Hz over the run, a sanity floor);
  raw frames in strictly increasing stamp and device sequence (nothing duplicated or reordered).
  Control steps are paced by the MCU's clock, not by the stamps: the direct loop decimates on the
  telemetry's device time (``node_support.timing.acts_on``), each read takes the newest frame (unread
  older ones are skipped: the sequence gaps of a late loop), and every raw frame it publishes is a
  control step's.  So consecutive control steps lie at least one control period of telemetry frames
  apart in device sequence (here 1 frame: no frame acted on twice).  Their stamps are the node's clock
  when the frame was taken and may lie closer than the period when the pty delivers two frames back to
  back (that is the device time of the later frame, not a faster loop);
* every USRT tension command within [T_min, T_max] (the safe commands included);
* the run summary is meaningful: truth and references on one clock, the estimate at a stamp agrees with
  the truth interpolated to it (test_graph_emulated_realtime.py's check, the frame's transport time
  bounded by the direct loop's own measured round-trip p99), finite tracking figures, a PNG summary;
* tracking: how the direct loop pairs a sample with a reference in real time
  (``tail_drivers.direct_loop.ReferenceFeed``): the sample is stamped with the node's clock as the loop
  takes it, and the newest reference (by stamp) is advanced with its rates to that stamp; with none, or
  the newest older than ``reference_timeout`` (0.1 s), the safe command goes out, no ControllerStatus,
  the controller is not stepped.  That is the inner_loop's rule (the newest received: the outer loop
  publishes in stamp order, so the same reference).  What differs is where the references come from:
  the outer loop makes one for each joint state the direct loop published after answering it, so a
  sample always gets the reference of an earlier sample (never its own), advanced by at least one step;
  the used reference's age (sample stamp - its stamp) is checked to lie in (0, reference_timeout].  Every
  control step of the bag is replayed by ``emulated_runs.replay_control_steps`` (the topic graph's
  replay: a fresh library UsrtController with the node's class and control.yaml gains at the 1 ms
  period, its integrator and command hold carried step to step, on the recorded joint state -- the
  loop's controller gets the estimator's StateEstimate, which the JointState carries exactly, invalid
  coordinates as NaN -- and the reference the node used, read from the status's tracking error and never
  older than the step before's) and must give the same status and the same six tensions to float
  rounding, and the same whole command on at least 90 % of the steps, less one (best effort: the recorder
  may miss some).  A controller fed the wrong reference (not advanced,
  the sample's own, a stale one), other gains or a lost integrator state fails this whatever the load.
"""
from __future__ import annotations

import json

import numpy as np
import pytest
from emulated_runs import (
    assert_estimate_on_the_truths_clock,
    assert_loop_rates,
    assert_whole_commands,
    decode,
    diagnostics,
    graph_summary,
    ns,
    replay_control_steps,
    run_scenario,
    summary,
)
from tail_control.config import load_control_parameters
from tail_drivers.nodes.direct_loop import SETTINGS as DIRECT_LOOP_SETTINGS
from tail_drivers.transmission import load_transmission, reflected_inertia

from tail_dynamics import usrt

DURATION = 2.5                 # wall seconds from the outer loop's start (the bend, then most of the roll)
PERIOD, SAMPLE = 0.001, 0.001  # the script's control period, the telemetry period [s]
FLOOR_HZ = 10.0
# a link timeout, a reply timeout (HELLO at configure) and a firmware watchdog above a loaded machine's stalls
LOADED_MACHINE = ["direct_loop.link_timeout=2.0", "direct_loop.reply_timeout=2.0",
                  "direct_loop.watchdog_timeout=2.0"]
NODES = {"recorder", "mcu_emulator", "load_cell_emulator", "load_cell_driver", "tail_markers", "outer_loop",
         "direct_loop"}
LOOP_TOPICS = ("/tail/sensors/raw", "/tail/joint_states", "/tail/reference", "/tail/controller_status",
               "/tail/actuator_command")
REFERENCE_TIMEOUT = DIRECT_LOOP_SETTINGS["reference_timeout"].default


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp("direct_realtime") / "run"
    run_scenario("usrt_emulated_direct_realtime.sh", out, DURATION, sets=LOADED_MACHINE)
    graph_summary(out)
    return out, decode(out)


def test_every_node_ran_and_stopped_cleanly(run):
    out, _ = run
    s = summary(out)
    assert s["failure"] is None and s["ended_by"] == "duration" and not s["lockstep"] and s["direct"] is True
    assert set(s["exit_codes"]) == NODES and all(c == 0 for c in s["exit_codes"].values()), s


def test_direct_loop_kept_the_link_and_motor_power(run):
    out, msgs = run
    loop = diagnostics(msgs, "direct_loop")
    assert len(loop) >= 2
    for _, _, _, v in loop:
        assert (v["link_losses"] == "0" and v["reconnects"] == "0" and v["link_up"] == "True"
                and v["watchdog_trips"] == "0"), v
    assert "re-established" not in (out / "logs" / "direct_loop.log").read_text()
    first = ns(msgs["/tail/controller_status"][0].header.stamp)
    last = max(ns(m.header.stamp) for m in msgs["/tail/actuator_command"])
    emulator = [v for t, _, _, v in diagnostics(msgs, "mcu_emulator") if first <= t <= last]
    assert emulator and all(v["power"] == "True" for v in emulator), emulator


def test_loop_topics_at_plausible_rates(run):
    _, msgs = run
    assert_loop_rates(msgs, LOOP_TOPICS, FLOOR_HZ)
    # every raw frame is a control step's: never two within one control period of telemetry frames
    assert np.diff([m.sequence for m in msgs["/tail/sensors/raw"]]).min() >= round(PERIOD / SAMPLE)
    assert all(np.diff([ns(m.header.stamp) for m in msgs["/tail/controller_status"]]) > 0)


def test_commands_within_limits(run):
    _, msgs = run
    t_min, t_max = usrt.load_usrt().T_min, load_control_parameters()[1].T_max
    u = np.array([m.values for m in msgs["/tail/actuator_command"]])
    assert u.shape[1] == 6 and u.min() >= t_min - 1e-9 and u.max() <= t_max


def test_summary_matches_truth_and_references_on_one_clock(run):
    out, msgs = run
    assert_estimate_on_the_truths_clock(msgs, "direct_loop", FLOOR_HZ * DURATION, SAMPLE)
    s = json.loads((out / "summary.json").read_text())
    assert len(s["tracking_max_error_deg"]) == 4
    assert np.all(np.isfinite(s["tracking_max_error_deg"])) and (out / "summary.png").stat().st_size > 10_000


def test_every_control_step_is_the_librarys_law_on_what_the_node_had(run):
    """The replay of the module doc: every control step of the bag, through the library controller."""
    _, msgs = run
    replay = replay_control_steps("usrt", msgs, PERIOD, REFERENCE_TIMEOUT,
                                  reflected_inertia(load_transmission("usrt")))   # the direct loop's controller
    assert_whole_commands(replay, replay.steps)
    ages = np.array(replay.ages_ns) * 1e-9
    assert ages.size and ages.min() > 0 and ages.max() <= REFERENCE_TIMEOUT, (ages.min(), ages.max())
