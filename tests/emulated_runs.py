"""Helpers of the whole-graph tests (emulated and tail_plant scenarios): run a ros_ws/launch scenario script,
decode its bag, compare runs, replay a real-time run's control steps through the library controller.

The bag is decoded with the independent ``mcap_ros2`` reader (not the project's recorder code).
"""
from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np
from mcap_ros2.reader import read_ros2_messages
from tail_control.config import load_control_parameters
from tail_control.control.common import Reference
from tail_control.control.r3rt import R3rtController
from tail_control.control.usrt import MU, UsrtController
from tail_control.converters import joint_state_to_estimate
from tail_control.estimation.estimate import LastGoodHold

from tail_dynamics import r3rt, usrt

ROOT = Path(__file__).resolve().parents[1]
LAUNCH = ROOT / "ros_ws" / "launch"
# the nodes every emulated scenario runs (graph.py may add more, e.g. the load-cell pair)
EMULATED_NODES = {"recorder", "mcu_emulator", "teensy_driver", "state_estimator", "inner_loop", "outer_loop"}
# [s] a guard against a hung process, never a speed bound: under ``nice -n 19`` beside un-niced work a few
# CPU seconds took over 120 s of wall time (graph_summary.py, 2.7 s CPU), and graph.py waits up to its
# --startup-timeout (300 s) for each bring-up step
HANG_TIMEOUT = 1800.0
# what differs between two runs of one lockstep scenario: the wall-clock stamps of /diagnostics and of the
# lifecycle transition events, and the controller's measured compute time
NOT_DETERMINISTIC = re.compile(r"^/diagnostics$|/transition_event$")


def graph_env(**extra) -> dict:
    """The environment of one launched graph: this process's, on a DDS domain of the graph's own
    (conftest.launch_domain), plus ``extra``."""
    from conftest import launch_domain
    return dict(os.environ, ROS_DOMAIN_ID=str(launch_domain()), **extra)


def run_scenario(script: str, out: Path, duration: float, sets=(), args=(), timeout: float = HANG_TIMEOUT,
                 check: bool = True) -> subprocess.CompletedProcess:
    """Run ``ros_ws/launch/<script>`` into ``out`` for ``duration`` with ``--set`` items ``sets`` and further
    graph.py arguments ``args``; with ``check`` it must exit 0."""
    cmd = [str(LAUNCH / script), "--out", str(out), "--duration", str(duration), *args]
    for s in sets:
        cmd += ["--set", s]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, env=graph_env(), check=False)
    if check:
        assert proc.returncode == 0, proc.stdout + proc.stderr
    return proc


def summary(run: Path) -> dict:
    return json.loads((run / "summary.json").read_text())


def graph_summary(run: Path) -> subprocess.CompletedProcess:
    """ros_ws/scripts/graph_summary.py on the run folder (the main job's PNG summary); it must exit 0."""
    proc = subprocess.run([sys.executable, str(ROOT / "ros_ws" / "scripts" / "graph_summary.py"), str(run)],
                          capture_output=True, text=True, timeout=HANG_TIMEOUT, check=False)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    return proc


def decode(run: Path, with_log_time: bool = False) -> dict:
    """topic -> list of messages (or of (log_time_ns, message)), decoded by mcap_ros2."""
    out: dict = {}
    for m in read_ros2_messages(str(next((run / "bag").glob("*.mcap")))):
        out.setdefault(m.channel.topic, []).append((m.log_time_ns, m.ros_msg) if with_log_time else m.ros_msg)
    return out


def plain(msgs: dict) -> dict:
    """topic -> messages of a ``decode(..., with_log_time=True)``, without the log times."""
    return {t: [m for _, m in v] for t, v in msgs.items()}


def run_processes(run: Path) -> dict[str, int]:
    """{executable name: pid} of the node processes of the launched run ``run`` (their command lines name
    its parameter folder: "python .../lib/<pkg>/<exe> --ros-args ... <run>/params/<exe>.yaml")."""
    found = {}
    for d in Path("/proc").iterdir():
        try:
            cmd = (d / "cmdline").read_bytes().split(b"\0") if d.name.isdigit() else []
        except OSError:
            continue
        exe = [c for c in cmd[:2] if b"/lib/" in c]
        if exe and any(str(run).encode() in c for c in cmd):
            found[Path(exe[0].decode()).name] = int(d.name)
    return found


def process_ended(pid: int) -> bool:
    """The process has exited (gone, or a zombie nobody reaped yet)."""
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] in ("Z", "X")
    except FileNotFoundError:
        return True


def ns(stamp) -> int:
    return stamp.sec * 1_000_000_000 + stamp.nanosec


def by_stamp(messages) -> dict:
    """{stamp_ns: message}, the first message per stamp."""
    out = {}
    for m in messages:
        out.setdefault(ns(m.header.stamp), m)
    return out


def diagnostics(msgs: dict, name: str) -> list[tuple[int, int, str, dict]]:
    """(stamp_ns, level, message, {key: value}) of every /diagnostics status of node ``name``, in order."""
    return [(ns(a.header.stamp), int.from_bytes(s.level, "little") if isinstance(s.level, bytes) else int(s.level),
             s.message, {v.key: v.value for v in s.values})
            for a in msgs.get("/diagnostics", []) for s in a.status if s.name == name]


def truth_at(msgs: dict, stamps, field: str = "position") -> np.ndarray:
    """The true joint positions (or another JointState ``field``) at ``stamps`` [ns], linearly interpolated
    between the recorded ones."""
    truth = by_stamp(msgs["/tail/true_joint_states"])
    ts = np.array(sorted(truth))
    q = np.array([getattr(truth[s], field) for s in ts])
    return np.column_stack([np.interp(stamps, ts, q[:, j]) for j in range(q.shape[1])])


def content(msgs: dict, topic: str) -> list[str]:
    """The messages of ``topic`` as text, the controller's measured compute_time left out (a wall-clock figure)."""
    text = [repr(m) for m in msgs[topic]]
    if topic == "/tail/controller_status":
        text = [re.sub(r"compute_time=[^,)]*", "", t) for t in text]
    return text


def differing_topics(a: dict, b: dict) -> list[str]:
    """The topics of two decoded runs whose content differs (every topic but NOT_DETERMINISTIC's)."""
    topics = {t for t in (*a, *b) if not NOT_DETERMINISTIC.search(t)}
    return sorted(t for t in topics if t not in a or t not in b or content(a, t) != content(b, t))


def assert_loop_rates(msgs: dict, topics, floor_hz: float) -> None:
    """A real-time loop ran (``msgs``: topic -> messages): every topic of ``topics`` recorded at ``floor_hz`` or
    more over the references' span, the raw frames in strictly increasing stamp and device sequence (nothing
    duplicated or reordered)."""
    refs = sorted(by_stamp(msgs["/tail/reference"]))
    t0, t1 = refs[0], refs[-1]
    span = (t1 - t0) * 1e-9
    # the loop ran (how long depends on the load: discovery and bring-up eat into the wall duration)
    assert len(refs) >= 10 and span > 0
    for topic in topics:
        n = sum(1 for m in msgs[topic] if t0 <= ns(m.header.stamp) <= t1)
        assert n >= floor_hz * span, (topic, n, span)
    raw = msgs["/tail/sensors/raw"]
    assert all(np.diff([ns(m.header.stamp) for m in raw]) > 0)
    assert all(np.diff([m.sequence for m in raw]) > 0)


def assert_estimate_on_the_truths_clock(msgs: dict, reader: str, min_samples: int, sample: float,
                                        turn=None) -> None:
    """A real-time run's truth and references share one clock and the estimate agrees with the truth
    (test_graph_emulated_realtime.py's module doc): the references lie within the truth's span; at least
    ``min_samples`` valid joint states do, and in the median over them the estimate is within 0.5 deg of
    the truth interpolated to its stamp beyond what the truth moved in the frame's transport time (|q_dot|
    times the round-trip p99 the node ``reader`` that stamps the frames measured, at least ``sample`` [s]).
    ``turn`` [rad] per coordinate: compared modulo it (single-turn encoders)."""
    truth = sorted(by_stamp(msgs["/tail/true_joint_states"]))
    refs = sorted(by_stamp(msgs["/tail/reference"]))
    assert truth[0] <= refs[0] and refs[-1] <= truth[-1]
    js = by_stamp(msgs["/tail/joint_states"])
    stamps = [s for s in sorted(js) if truth[0] <= s <= truth[-1] and np.all(np.isfinite(js[s].position))]
    assert len(stamps) >= min_samples, (len(stamps), min_samples)
    diff = truth_at(msgs, stamps) - np.array([js[s].position for s in stamps])
    if turn is not None:
        diff = (diff + turn / 2) % turn - turn / 2
    # a frame is stamped when it is read, up to the measured round trip after the emulator sampled it
    trips = [float(v["roundtrip_us_p99"]) for *_, v in diagnostics(msgs, reader) if v["roundtrip_us_p99"] != "-"]
    tau = max([sample, *(t * 1e-6 for t in trips)])
    excess = (np.abs(diff) - np.abs(truth_at(msgs, stamps, "velocity")) * tau).max(axis=1)
    assert np.median(excess) <= np.radians(0.5), (np.degrees(np.median(excess)), tau)


def advanced(ref, age_s: float) -> Reference:
    """A real-time loop's reference at its sample (inner_loop, direct_loop's ReferenceFeed): the reference
    advanced by ``age_s`` [s] with its rates."""
    p, v, a = (np.array(x) for x in (ref.position, ref.velocity, ref.acceleration))
    return Reference(p + v * age_s + 0.5 * a * age_s * age_s, v + a * age_s, a)


@dataclass
class Replay:
    """What :func:`replay_control_steps` replayed."""

    steps: int = 0           #: control steps replayed (the bag's, up to a joint state the recorder missed)
    invalid: int = 0         #: of them on an invalid estimate (NaN in the joint state: the fallback, no law)
    whole: int = 0           #: steps (R3RT: valid ones) whose whole recorded command equals the replay's
    ages_ns: list = field(default_factory=list)   #: sample stamp - stamp of the reference used, valid steps


def assert_whole_commands(replay: Replay, compared: int) -> None:
    """The replay's whole command is in the bag for all but the share ``MISSED_JOINT_STATES`` of the ``compared``
    steps, plus one: commands are best effort, so the recorder may miss some, and a replay cut short by a missed
    joint state can be two steps long, where the share alone would allow no miss (fresh-clone CI: 1 of 2).  Not
    all the bag's commands of a step are its law's: the inner loop's safe command on a missed deadline or on
    deactivation carries the stamp of the step before."""
    assert replay.whole >= (1 - MISSED_JOINT_STATES) * compared - 1, replay


#: the share of best-effort joint states a starved recorder may miss in a real-time run (a sanity bound on
#: the recorder, not on the loop: measured 1.3 % (24 of 1853) and 4.2 % (63 of 1487) at 1 kHz, the direct
#: loop in fresh-clone CI at load 8, below 1 % at 500 Hz; none on an idle machine, bench recorder_lost_msgs)
MISSED_JOINT_STATES = 0.10


def replay_control_steps(tail: str, msgs: dict, period: float, reference_timeout: float,
                         actuator_mass=None) -> Replay:
    """Every control step of a real-time run's bag (``msgs``: topic -> messages), in order, through a fresh
    library controller (the class and control.yaml gains of the node, ``control_period`` = ``period``, its
    integrator and command hold carried from step to step) on the recorded joint state of its stamp and the
    reference the node used; AssertionError at the first step that differs (test_graph_emulated_realtime.py's
    module doc gives the rule and its reasons).

    The reference used is one of the recorded references at most ``reference_timeout`` [s] older than the
    sample, :func:`advanced` to it (the newest the node had), never older than the one of the step before
    (the newest is kept, references come in stamp order): which one is read from the status's tracking
    error, reference minus estimate, the one it fits best, to 1e-9 rad (the one used fits to rounding,
    1e-16; at the start of a motion an older one at rest can fit to 1e-10 with another velocity), the
    oldest of equal ones (a reference at rest).  The replay must give the status and the cable tensions of
    the status (USRT all six, R3RT
    T_1, T_2); the whole command is counted (``Replay.whole``), not asserted, since commands are best effort
    (:func:`assert_whole_commands`).
    A joint state the recorder missed (at most ``MISSED_JOINT_STATES`` of the steps) ends the replay there.
    ``actuator_mass``: the controller's reflected rotor inertia, as the node builds it (through the emulated
    hardware ``reflected_inertia`` of the transmission, which graph.py gives the inner loop and the direct loop
    takes itself; on the tail_plant: none).
    """
    control = replace(load_control_parameters()[0 if tail == "r3rt" else 1], control_period=period)
    model = r3rt.load_r3rt() if tail == "r3rt" else usrt.load_usrt()
    ctl = (R3rtController if tail == "r3rt" else UsrtController)(model, control, actuator_mass)
    hold = LastGoodHold(3 if tail == "r3rt" else 12)
    timeout_ns = round(reference_timeout * 1e9)
    joints = by_stamp(msgs["/tail/joint_states"])
    refs = sorted(by_stamp(msgs["/tail/reference"]).items())
    ref_stamps = np.array([s for s, _ in refs])
    commands: dict = {}
    for m in msgs["/tail/actuator_command"]:
        commands.setdefault(ns(m.header.stamp), []).append(np.array(m.values))
    answered = iter(sorted(set(commands) & set(joints)))    # the joint states the node acted on, in order
    steps = [m for m in msgs["/tail/controller_status"] if np.all(np.isfinite(m.tracking_error))]
    # the joint states are best effort as well: one the recorder missed ends the replay there (the
    # controller's state after it depends on the sample the bag lacks); the recorder may miss a few
    missing = [k for k, m in enumerate(steps) if ns(m.header.stamp) not in joints]
    assert len(missing) <= MISSED_JOINT_STATES * len(steps) + 1, (len(missing), len(steps))
    steps = steps[:missing[0]] if missing else steps
    assert steps, "the recorder missed the joint state of the first control step"
    out = Replay(steps=len(steps))
    first_valid = None
    newest = 0                       # index in refs of the reference the step before used
    for m in steps:
        stamp = ns(m.header.stamp)
        for s in answered:           # an invalid coordinate is held at its last value, as the node holds it
            if s >= stamp:
                break
            joint_state_to_estimate(joints[s], tail, hold)
        est = joint_state_to_estimate(joints[stamp], tail, hold)
        first_valid = est.valid if first_valid is None else first_valid
        lo = np.searchsorted(ref_stamps, stamp - timeout_ns, side="left")
        hi = np.searchsorted(ref_stamps, stamp, side="right")
        assert hi > lo, f"no reference within the timeout for the step at {stamp}"
        if est.valid:
            # the reference's position the node used: its tracking error + the estimate
            used = np.array(m.tracking_error) + (est.q if tail == "r3rt" else MU @ est.q)

            def misfit(k):
                return np.abs(advanced(refs[k][1], (stamp - refs[k][0]) * 1e-9).position - used).max()
            fit = min(range(max(lo, newest), hi), key=misfit, default=None)   # the first of equal ones
            if fit is None or misfit(fit) >= 1e-9:
                best = min(range(lo, hi), key=misfit)
                raise AssertionError(f"step at {stamp}: no reference of the window, from the one used before on, "
                                     f"fits the status (best: the reference of {refs[best][0]}, misfit "
                                     f"{misfit(best):.3g} rad; the step before used the one of {refs[newest][0]})")
            newest = fit
            ref = advanced(refs[newest][1], (stamp - refs[newest][0]) * 1e-9)
            out.ages_ns.append(stamp - refs[newest][0])
        else:                        # a NaN in the joint state: the estimate-invalid fallback, no law
            ref = advanced(refs[hi - 1][1], (stamp - refs[hi - 1][0]) * 1e-9)
            out.invalid += 1
        result = ctl.step(est, ref)
        assert result.status == m.status, (stamp, result.status, m.status)
        if est.valid or tail == "usrt":  # the R3RT fallback holds gravity at the held estimate: compared if valid
            cables = result.u[1:] if tail == "r3rt" else result.u
            np.testing.assert_allclose(m.tensions, cables, rtol=1e-9, atol=1e-9)
            out.whole += any(np.allclose(u, result.u, rtol=1e-9, atol=1e-9) for u in commands.get(stamp, ()))
    assert first_valid, "the first control step acted on an invalid estimate"
    return out
