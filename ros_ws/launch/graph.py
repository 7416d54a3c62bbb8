"""Start a scenario's graph: every node its own process with its parameter files, then watch and stop it.

Used by the ``ros_ws/launch/*.sh`` scenario scripts (see ``common.sh``)::

    graph.py --name usrt_plant_lockstep --tail usrt --source plant --lockstep --duration 2.2

Steps: write the run folder (``params/``, ``logs/``); start the recorder, then
every other node (``<pkg>/lib/<pkg>/<exe> --ros-args --params-file ...``);
wait until every node is discovered; bring the lifecycle nodes up
(configure + activate through their ``change_state`` services, the plant /
hardware last, once the recorder reads every topic of the graph); run until
the plant's ``duration`` ends the scenario (it exits with 0), ``--wall-limit``
passes, or Ctrl-C / SIGTERM / SIGHUP (a closed terminal; during bring-up too); stop every node with
SIGTERM, one at a time (control first, so the safe command goes out while the plant or driver still listens;
recorder last; a node not ended ``STOP_WAIT`` later gets SIGUSR1, its tracebacks, then SIGKILL); write
``summary.json``.  Exit code 0 when every node ran and stopped
cleanly, 1 otherwise, with the tail of the failing node's log.  Every node runs in a session of its own
(Ctrl-C reaches this launcher only) and gets SIGTERM should the launcher itself end without stopping
it (SIGKILL, a crash: ``tail_control.node_support.lifetime``), so no node outlives its launcher.
"""
from __future__ import annotations

import argparse
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

WS = Path(__file__).resolve().parents[1]
ROOT = WS.parent
CHAIN_TOPICS = ("/tail/sensors/raw", "/tail/joint_states", "/tail/reference", "/tail/actuator_command")
RECORDED = (*CHAIN_TOPICS, "/tail/controller_status", "/tail/base_wrench", "/tail/true_joint_states", "/tail/markers",
            "/clock")   # what a composed lockstep plant waits for the recorder to read

# node name -> (package, executable, lifecycle)
NODES = {
    "recorder": ("tail_drivers", "recorder", False),
    "state_estimator": ("tail_control", "state_estimator", False),
    "outer_loop": ("tail_control", "outer_loop", False),
    "inner_loop": ("tail_control", "inner_loop", True),
    "tail_plant": ("legged_sim", "tail_plant", True),
}
# --legged STUDY: the chapter 8 robot under the tail's base wrench (legged_sim.graph_studies gives the parameters)
LEGGED = {"legged_plant": ("legged_sim", "legged_plant", True)}
LEGGED_READERS = {"/tail/base_wrench": ("legged_plant",), "/body/state": ("outer_loop",)}
COMPOSED = ("legged_sim", "tail_graph_composed")   # every node but the recorder in one process
# --source emulated: the driver issue's emulated MCU/ESCON/tail and load cell behind ptys, and the real drivers
EMULATED = {
    "recorder": ("tail_drivers", "recorder", False),
    "mcu_emulator": ("tail_drivers", "mcu_emulator", False),
    "load_cell_emulator": ("tail_drivers", "load_cell_emulator", False),
    "teensy_driver": ("tail_drivers", "teensy_driver", True),
    "load_cell_driver": ("tail_drivers", "load_cell_driver", True),
    "state_estimator": ("tail_control", "state_estimator", False),
    "tail_markers": ("tail_control", "tail_markers", False),
    "inner_loop": ("tail_control", "inner_loop", True),
    "outer_loop": ("tail_control", "outer_loop", False),
}
# --direct (with --source emulated): the direct_loop node owns the emulated MCU's port and runs read -> estimate ->
# control -> write on its own thread, in place of the teensy_driver -> state_estimator -> inner_loop topic chain
DIRECT = {**{n: e for n, e in EMULATED.items() if n not in ("teensy_driver", "state_estimator", "inner_loop")},
          "direct_loop": ("tail_drivers", "direct_loop", True)}
# topic -> the nodes that must read it before the plant or the emulator takes its first step (the recorder
# reads every topic besides); in lockstep a reader matched late misses the first samples for good
READERS = {
    "plant": {"/clock": ("outer_loop",), "/tail/sensors/raw": ("state_estimator",),
              "/tail/joint_states": ("inner_loop",), "/tail/reference": ("inner_loop",),
              "/tail/actuator_command": ("tail_plant",)},
    "emulated": {"/clock": ("outer_loop",), "/tail/sensors/raw": ("state_estimator",),
                 "/tail/joint_states": ("inner_loop", "tail_markers"), "/tail/reference": ("inner_loop",),
                 "/tail/actuator_command": ("teensy_driver",), "/emulator/base_wrench": ("load_cell_emulator",),
                 "/tail/base_wrench": ()},
    "direct": {"/clock": ("outer_loop",), "/tail/joint_states": ("tail_markers",), "/tail/reference": ("direct_loop",),
               "/emulator/base_wrench": ("load_cell_emulator",), "/tail/base_wrench": ()},
}
# lockstep through the emulator: a wait for the graph is never a lost link or a reason to step on a stale set
# point, so both timeouts are far above any stall of a loaded machine (the emulator counts its timeouts)
LOCKSTEP_WAIT = 30.0           # [s] the emulator's lockstep_timeout
LOCKSTEP_LINK_TIMEOUT = 120.0  # [s] the driver's link_timeout (also covers configure -> activate, no telemetry)
# real time through the emulator: started once motor power is on, so the motion does not play (and the inner
# loop does not integrate its error) while the driver is inactive and ignores the commands
REALTIME_LATE = ("outer_loop",)
SETTLE = 1.0                   # [s] after discovery, for the writers' side of every match
# stopped one at a time in this order: the control first, so the inner loop's safe command goes out while the plant
# or driver still listens; the drivers before the emulators that answer their disable; the recorder last (it drains
# and closes the bag).  One at a time, STOP_SETTLE apart, so that only one DDS participant leaves the domain at once:
# twice in fresh-clone CI a node that stopped together with its peers never ended, with nothing in its log (a
# load-cell driver stopped with four others, killed 15 s after its SIGTERM; a tail plant, when a killed launcher's
# nodes all got SIGTERM at once, still running 240 s later).  The suspected cause: Fast DDS has open reports of
# deadlocks between deleting a process's own endpoints and removing a departing peer (eProsima/Fast-DDS#6502, #6193).
STOP_ORDER = ("outer_loop", "inner_loop", "teensy_driver", "direct_loop", "tail_plant", "legged_plant",
              "load_cell_driver", "state_estimator", "tail_markers", "composed", "mcu_emulator", "load_cell_emulator",
              "recorder")
STOP_SETTLE = 0.1              # [s] after a node ended, for its peers to take in its leaving, before the next SIGTERM
# [s] a node has this long after its SIGTERM before it is killed: longer than a node's own stop deadline
# (tail_control.node_support.runner: STOP_GRACE after its drain), which ends it with its tracebacks; one stuck where
# that deadline cannot see (before its stop began) gets SIGUSR1 first and TRACEBACK_WAIT to write them
STOP_WAIT = 30.0
TRACEBACK_WAIT = 1.0


class GraphError(RuntimeError):
    pass


def executable(pkg: str, exe: str) -> Path:
    path = WS / "install" / pkg / "lib" / pkg / exe
    if not path.exists():
        raise GraphError(f"{path} is missing: run ./ros_ws/setup.sh")
    return path


def write_params(run: Path, name: str, lockstep: bool, duration: float, extra: dict, composed=None) -> Path:
    """The run's own parameter file of node ``name`` (mode settings; the scenario's files come first)."""
    import yaml
    p: dict = {}
    if name == "tail_plant":       # the plant keeps the wall clock: it publishes /clock
        p.update(lockstep=lockstep, duration=duration, wait_for_subscribers=2)
    elif name == "mcu_emulator":   # so does the emulator (its /diagnostics come every wall second)
        p["use_sim_time"] = False
    elif name != "recorder":
        p["use_sim_time"] = lockstep
    if name == "legged_plant":     # lockstep: steps per /tail/base_wrench (graph_studies sets the real-time way)
        p["lockstep"] = lockstep
    if composed and name in ("tail_plant", "inner_loop"):
        p["autostart"] = True
    if composed and name == "tail_plant":
        p["wait_for_recorder"] = list(RECORDED)
    if name == "mcu_emulator":
        p.update(mode="lockstep" if lockstep else "realtime", device_link=str(run / "tail_device"), seed=1)
        if lockstep:   # simulated time from motor power on to `duration`, no step on a stale set point
            p.update(start_on_enable=True, duration=duration, lockstep_timeout=LOCKSTEP_WAIT)
    if name in ("teensy_driver", "direct_loop"):
        p.update(port=str(run / "tail_device"))
        if name == "teensy_driver":
            p["lockstep"] = lockstep
        if lockstep:
            p["link_timeout"] = LOCKSTEP_LINK_TIMEOUT
    if name == "load_cell_emulator":
        p.update(device_link=str(run / "load_cell"), lockstep=lockstep, seed=2)
    if name == "load_cell_driver":
        p.update(port=str(run / "load_cell"), lockstep=lockstep)
    if name == "recorder":
        p.update(output=str(run / "bag"), exclude=["/parameter_events", "/rosout"])
    if name != "recorder":
        p.update(extra.get("/**", {}))
    p.update(extra.get(name, {}))
    path = run / "params" / f"{name}.yaml"
    path.write_text(yaml.safe_dump({name: {"ros__parameters": p}}, sort_keys=False))
    return path


def log_tail(path: Path, lines: int = 80) -> str:
    try:
        return "\n".join(path.read_text(errors="replace").splitlines()[-lines:])
    except OSError:
        return "(no log)"


def thread_states(pid: int) -> str:
    """One line per thread of process ``pid``: id, name and the kernel function it waits in (Linux /proc)."""
    lines = []
    for task in sorted(Path(f"/proc/{pid}/task").glob("*"), key=lambda t: int(t.name)):
        try:
            lines.append(f"{task.name} {(task / 'comm').read_text().strip()} {(task / 'wchan').read_text().strip()}")
        except OSError:
            continue
    return "\n".join(lines) or "(none readable)"


class Graph:
    def __init__(self, args):
        self.args = args
        self.run = Path(args.out).resolve()
        (self.run / "logs").mkdir(parents=True, exist_ok=True)
        (self.run / "params").mkdir(parents=True, exist_ok=True)
        self.procs: dict[str, subprocess.Popen] = {}
        self.stop_signal: list[int] = []        # signals received (handlers installed by main)
        self.exit_cpu: dict[str, float] = {}    # CPU seconds of the nodes that have ended (their rusage)
        self.stop_s: dict[str, float] = {}      # [s] from a node's SIGTERM to its end (see stop)
        self.logs: dict[str, Path] = {}
        self.stopping = False
        self.ended_by = None
        self.finish_by = None   # lockstep emulated: wall deadline for the last step's messages
        from tail_control.node_support.lifetime import end_with_parent
        self._end_with_launcher = end_with_parent()

    def start(self, name: str, files, exe_args=()) -> None:
        pkg, exe = COMPOSED if name == "composed" else {**NODES, **EMULATED, **DIRECT, **LEGGED}[name][:2]
        cmd = [str(executable(pkg, exe)), *exe_args, "--ros-args"]
        for f in files:
            cmd += ["--params-file", str(f)]
        if os.environ.get("ROS_SECURITY_ENABLE") == "true":     # SROS2 on a full install (launch/README.md)
            cmd += ["--enclave", f"/tail/{name}"]
        log = self.run / "logs" / f"{name}.log"
        self.logs[name] = log
        with open(log, "w") as out:
            out.write(" ".join(cmd) + "\n")
            out.flush()
            self.procs[name] = subprocess.Popen(cmd, stdout=out, stderr=subprocess.STDOUT, cwd=self.run,
                                                stdin=subprocess.DEVNULL, start_new_session=True,
                                                preexec_fn=self._end_with_launcher)

    def poll(self, name: str):
        """The node's exit code, or None while it runs; an ended node is reaped with its CPU time."""
        proc = self.procs[name]
        if proc.returncode is None:
            try:
                pid, status, usage = os.wait4(proc.pid, os.WNOHANG)
            except ChildProcessError:
                return proc.poll()
            if pid:
                proc.returncode = os.waitstatus_to_exitcode(status)
                self.exit_cpu[name] = usage.ru_utime + usage.ru_stime
        return proc.returncode

    def check_alive(self) -> None:
        for name in self.procs:
            code = self.poll(name)
            if code is None:
                continue
            if name in ("tail_plant", "composed") and code == 0 and not self.stopping:
                self.ended_by = self.ended_by or "duration"
                continue
            if not self.stopping:
                raise GraphError(f"node '{name}' died with exit code {code}; its log "
                                 f"({self.logs[name]}):\n{log_tail(self.logs[name])}")

    def wait(self, what: str, ready, timeout: float, helper=None) -> None:
        end = time.monotonic() + timeout
        while not ready():
            self.check_alive()
            if self.stop_signal:
                raise GraphError(f"stopped by {signal.Signals(self.stop_signal[0]).name} while waiting for {what}")
            if time.monotonic() > end:
                raise GraphError(f"timed out after {timeout:.0f} s waiting for {what}")
            if helper is not None:
                import rclpy
                rclpy.spin_once(helper, timeout_sec=0.1)
            else:
                time.sleep(0.1)

    def cpu_seconds(self) -> dict:
        """CPU time (user + system) each node process has used so far [s] (Linux /proc; an ended one: its rusage)."""
        out = {}
        for name, proc in self.procs.items():
            if self.poll(name) is not None:
                if name in self.exit_cpu:
                    out[name] = self.exit_cpu[name]
                continue
            try:
                fields = Path(f"/proc/{proc.pid}/stat").read_text().rsplit(")", 1)[1].split()
                out[name] = (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")
            except (OSError, IndexError, ValueError):
                continue
        return out

    def stop(self) -> dict:
        """SIGTERM one node at a time (:data:`STOP_ORDER`); the exit codes, and in ``stop_s`` how long each node
        took from its SIGTERM to its end [s]."""
        self.stopping = True
        codes = {}
        for name in (n for n in STOP_ORDER if n in self.procs):
            proc = self.procs[name]
            if self.poll(name) is None:
                proc.send_signal(signal.SIGTERM)
                sent = time.monotonic()
                while self.poll(name) is None and time.monotonic() < sent + STOP_WAIT:
                    time.sleep(0.01)
                if self.poll(name) is None:
                    proc.send_signal(signal.SIGUSR1)   # every thread's traceback into its log (node_support.runner)
                    time.sleep(TRACEBACK_WAIT)
                    with open(self.logs[name], "a") as log:
                        log.write(f"graph: not ended {STOP_WAIT:g} s after SIGTERM; its threads (id name wait):\n"
                                  f"{thread_states(proc.pid)}\n")
                    proc.kill()
                    proc.wait()
                    codes[name] = f"killed after {STOP_WAIT:g} s (its threads' tracebacks are in its log)"
                    continue
                self.stop_s[name] = round(time.monotonic() - sent, 2)
                time.sleep(STOP_SETTLE)
            codes[name] = proc.returncode
        return codes


def _readers_ready(helper, readers: dict) -> bool:
    """Every topic of ``readers`` has a writer and the named readers; the recorder reads every topic of the graph."""
    topics = {t for t, _ in helper.get_topic_names_and_types()
              if t.startswith(("/tail/", "/emulator/")) or t in ("/clock", "/diagnostics")}
    for topic in topics | set(readers):
        subs = {i.node_name for i in helper.get_subscriptions_info_by_topic(topic)}
        pubs = helper.count_publishers(topic)
        if topic in readers and not (pubs and set(readers[topic]) <= subs):
            return False
        if pubs and "recorder" not in subs:
            return False
    return True


def _wait_for_readers(graph, helper, readers: dict, lockstep: bool) -> None:
    import rclpy
    if not lockstep:          # /clock exists in lockstep only
        readers = {t: r for t, r in readers.items() if t != "/clock"}
    graph.wait("the recorder and the control chain to read every topic", lambda: _readers_ready(helper, readers),
               graph.args.startup_timeout, helper)
    end = time.monotonic() + SETTLE          # let the matches settle on the writers' side too
    while time.monotonic() < end:
        rclpy.spin_once(helper, timeout_sec=0.05)


class LastSamples:
    """Lockstep through the emulator: the stamps of the messages that end a run of ``duration`` seconds.

    The emulator stops stepping at t_N = ``duration``; the graph is done when the joint state of t_N,
    the command answering it (stamped within one control period before t_N) with its status, the markers
    of the last marker period and the load-cell sample of the last grid point t <= t_N have come out.
    Only then are the nodes stopped, so what a run records does not depend on how fast it was."""

    def __init__(self, helper, args, extra: dict):
        from geometry_msgs.msg import WrenchStamped
        from sensor_msgs.msg import JointState
        from tail_control.node_support import qos
        from tail_control.nodes.common import GRAPH_CONTROL_PERIOD
        from tail_control.nodes.tail_markers import SETTINGS as MARKER_SETTINGS
        from tail_drivers.load_cell import load_load_cell_parameters
        from visualization_msgs.msg import MarkerArray

        from tail_msgs.msg import ActuatorCommand, ControllerStatus
        import yaml
        files = [yaml.safe_load(Path(f).read_text()) or {}
                 for f in reversed([WS / "launch" / "params" / f"{args.tail}.yaml", *args.params])]

        def value(node, key, default):
            """The node's parameter as graph.py gives it: --set first, then the last parameter file naming it."""
            sources = [extra.get(node, {}), extra.get("/**", {})]
            for f in files:
                sources += [f.get(node, {}).get("ros__parameters", {}), f.get("/**", {}).get("ros__parameters", {})]
            for source in sources:
                if key in source:
                    return float(source[key])
            return float(default)
        t_n = round(args.duration * 1e9)
        control = round(value("direct_loop" if args.direct else "inner_loop", "control_period",
                              GRAPH_CONTROL_PERIOD) * 1e9)
        marker = round(value("tail_markers", "marker_period", MARKER_SETTINGS["marker_period"].default) * 1e9)
        rate = value("load_cell_driver", "rate", load_load_cell_parameters()["rate"])
        self.want = {"/tail/joint_states": t_n, "/tail/actuator_command": t_n - control + 1,
                     "/tail/controller_status": t_n - control + 1, "/tail/markers": t_n // marker * marker,
                     "/tail/base_wrench": round(int(t_n * rate // 1e9) * 1e9 / rate)}
        self.seen = dict.fromkeys(self.want, -1)
        stream = qos.sensor(control * 1e-9, True)
        for topic, cls, profile, stamp in (
                ("/tail/joint_states", JointState, stream, lambda m: m.header.stamp),
                ("/tail/actuator_command", ActuatorCommand, stream, lambda m: m.header.stamp),
                ("/tail/controller_status", ControllerStatus, qos.STATUS, lambda m: m.header.stamp),
                ("/tail/markers", MarkerArray, qos.STATUS, lambda m: m.markers[0].header.stamp),
                ("/tail/base_wrench", WrenchStamped, stream, lambda m: m.header.stamp)):
            helper.create_subscription(cls, topic, self._on(topic, stamp), profile)

    def _on(self, topic, stamp):
        def record(msg):
            t = stamp(msg)
            self.seen[topic] = max(self.seen[topic], t.sec * 1_000_000_000 + t.nanosec)
        return record

    def missing(self) -> dict:
        return {t: (self.seen[t], w) for t, w in self.want.items() if self.seen[t] < w}


def _bring_up_emulated(graph, helper, client, args, extra, start_late=None):
    """Emulated hardware: inner loop up, drivers configured on the emulators' ptys, load-cell driver active,
    every reader matched, then the MCU driver activated (motor power on).  In lockstep simulated time starts
    there (the emulator stands still until then) and ends at ``duration``.  Returns the end test."""
    from rosgraph_msgs.msg import Clock
    for device in ("tail_device", "load_cell"):
        graph.wait(f"the emulator's pty {device}", (graph.run / device).exists, args.startup_timeout,
                   helper)
    last = LastSamples(helper, args, extra) if args.lockstep else None
    clock = {"now": -1}
    helper.create_subscription(Clock, "/clock", lambda m: clock.update(now=m.clock.sec * 10**9 + m.clock.nanosec), 10)
    driver = "/direct_loop" if args.direct else "/teensy_driver"
    if not args.direct:
        client.bring_up("/inner_loop", args.startup_timeout)
    client.transition(driver, "configure", args.startup_timeout)
    client.bring_up("/load_cell_driver", args.startup_timeout)
    chain = READERS["direct" if args.direct else "emulated"]
    readers = chain if args.lockstep else {   # real time: the outer loop starts after power-on
        t: r for t, r in chain.items() if t != "/tail/reference"}
    if args.legged:      # steps on the load cell's wrench: up before the motor power (t = 0)
        client.bring_up("/legged_plant", args.startup_timeout)
        readers = {**readers, **LEGGED_READERS, "/body/state": ()}
    _wait_for_readers(graph, helper, readers, args.lockstep)
    client.transition(driver, "activate", args.startup_timeout)
    if not args.lockstep:
        if start_late is not None:     # the duration counts once the references can flow
            start_late()
            _wait_for_readers(graph, helper, {"/tail/reference": chain["/tail/reference"]}, args.lockstep)
        t_end = time.monotonic() + args.duration
        return lambda: time.monotonic() >= t_end

    def done():
        if clock["now"] < round(args.duration * 1e9):
            return False
        if not last.missing():
            return True
        if graph.finish_by is None:
            graph.finish_by = time.monotonic() + 60.0
        elif time.monotonic() > graph.finish_by:
            raise GraphError(f"the graph did not finish its last step within 60 s: (seen, wanted) stamps "
                             f"{last.missing()}")
        return False
    return done


def _bring_up_separate(graph, helper, client, args) -> None:
    """Lifecycle bring-up of the separate-process graph: inner loop, plant configured, recorder reading
    every topic and the chain matched, then the plant activated (it starts stepping)."""
    client.bring_up("/inner_loop", args.startup_timeout)
    client.transition("/tail_plant", "configure", args.startup_timeout)
    readers = READERS["plant"]
    if args.legged:      # steps on the wrench only: up before the tail plant steps
        client.bring_up("/legged_plant", args.startup_timeout)
        readers = {**readers, **LEGGED_READERS}
    _wait_for_readers(graph, helper, readers, args.lockstep)
    client.bring_up("/tail_plant", args.startup_timeout)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--name", required=True, help="scenario name (run folder prefix)")
    ap.add_argument("--tail", choices=("usrt", "r3rt"), required=True)
    ap.add_argument("--lockstep", action="store_true", help="simulated time on /clock (else real time)")
    ap.add_argument("--duration", type=float, default=None,
                    help="simulated seconds of the scenario (default 2.2; --legged: the study's)")
    ap.add_argument("--wall-limit", type=float, default=0.0, help="wall seconds before stopping (0: none)")
    ap.add_argument("--out", default="", help="run folder (default out/<name>_<UTC time>)")
    ap.add_argument("--params", action="append", default=[], help="extra parameter file (all nodes)")
    ap.add_argument("--set", action="append", default=[], metavar="NODE.KEY=YAML",
                    help="one parameter of one node (NODE /** for every node but the recorder), "
                         "e.g. inner_loop.K0=[100.0,100.0,100.0,100.0]")
    ap.add_argument("--startup-timeout", type=float, default=300.0)
    ap.add_argument("--source", choices=("plant", "emulated"), default="plant",
                    help="the simulated tail_plant, or the emulated MCU + ESCONs + tail with the teensy_driver")
    ap.add_argument("--direct", action="store_true",
                    help="--source emulated: the direct_loop node (hardware interface + estimator + inner loop on "
                         "one thread) in place of teensy_driver, state_estimator and inner_loop")
    ap.add_argument("--composed", choices=("single", "multi", "events"), default=None,
                    help="run every node but the recorder in one process on this executor")
    ap.add_argument("--legged", default=None, metavar="STUDY",
                    help="a chapter 8 study on the legged_plant (legged_sim.graph_studies.STUDIES)")
    ap.add_argument("--passive", action="store_true", help="--legged: the tail holds its start (no tail action)")
    args = ap.parse_args(argv)
    import yaml
    extra: dict = {}
    if args.legged:
        from legged_sim.graph_studies import EMULATED as EMULATED_STUDIES
        from legged_sim.graph_studies import STUDIES, node_parameters
        emulated = args.source == "emulated"
        if args.legged not in STUDIES or STUDIES[args.legged][1] != args.tail or args.composed \
                or emulated and args.legged not in EMULATED_STUDIES:
            ap.error(f"--legged {args.legged}: one of {list(STUDIES)} with its tail (through the emulated hardware: "
                     f"{list(EMULATED_STUDIES)}), not composed")
        extra = node_parameters(args.legged, tail_action=not args.passive, emulated=emulated)
        if args.duration is None:     # the emulated tail bends in first
            args.duration = STUDIES[args.legged][2] + (extra["legged_plant"].get("start_time", 0.0))
    if args.duration is None:
        args.duration = 2.2
    if args.direct and (args.source != "emulated" or args.composed):
        ap.error("--direct needs --source emulated and no --composed")
    if args.source == "emulated" and not args.direct:
        # motors on the tail: the law's mass matrix carries their rotors (the direct loop does it itself)
        from tail_drivers.transmission import load_transmission, reflected_inertia
        extra.setdefault("inner_loop", {})["actuator_mass"] = reflected_inertia(load_transmission(args.tail)).tolist()
    for item in args.set:
        key, _, value = item.partition("=")
        node, _, param = key.partition(".")
        extra.setdefault(node, {})[param] = yaml.safe_load(value)
    if not args.out:
        args.out = str(ROOT / "out" / f"{args.name}_{time.strftime('%Y%m%d_%H%M%S', time.gmtime())}")
    graph = Graph(args)
    stop_signal = graph.stop_signal
    for s in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
        signal.signal(s, lambda signum, _: stop_signal.append(signum))
    base = [WS / "launch" / "params" / f"{args.tail}.yaml", *map(Path, args.params)]
    failure, t_start, cpu_run = None, time.monotonic(), {}
    import rclpy
    from tail_control.node_support import BringupError, LifecycleClient
    rclpy.init(signal_handler_options=rclpy.signals.SignalHandlerOptions.NO)
    helper = rclpy.create_node(f"launch_{os.getpid()}")
    try:
        nodes = {**(DIRECT if args.direct else EMULATED if args.source == "emulated" else NODES),
                 **(LEGGED if args.legged else {})}
        late = set(REALTIME_LATE) if args.source == "emulated" and not args.lockstep and not args.composed else set()
        files = {name: write_params(graph.run, name, args.lockstep, args.duration, extra, args.composed)
                 for name in nodes}
        if args.composed:
            graph.start("recorder", [*base, files["recorder"]])
            graph.start("composed", [*base, *(f for n, f in files.items() if n != "recorder")],
                        ["--executor", args.composed])
        else:
            for name in [n for n in nodes if n not in late]:
                graph.start(name, [*base, files[name]])
        how = f" (composed: {args.composed})" if args.composed else ""
        print(f"graph: {len(nodes) - len(late)} nodes started{how}, logs in {graph.run / 'logs'}", flush=True)
        graph.wait("every node to appear in the graph",
                   lambda: set(nodes) - late <= set(helper.get_node_names()), args.startup_timeout, helper)

        def start_late():
            for name in late:
                graph.start(name, [*base, files[name]])
            graph.wait("the nodes started after power-on", lambda: late <= set(helper.get_node_names()),
                       args.startup_timeout, helper)
        client = LifecycleClient(helper)
        end_at = None
        if args.source == "emulated":
            end_at = _bring_up_emulated(graph, helper, client, args, extra, start_late)
        elif args.composed:   # brings itself up (autostart): the EventsExecutor did not serve lifecycle services
            graph.wait("the composed graph to start stepping",
                       lambda: helper.count_publishers("/tail/sensors/raw") > 0, args.startup_timeout, helper)
        else:
            _bring_up_separate(graph, helper, client, args)
        print(f"graph: up after {time.monotonic() - t_start:.1f} s "
              f"({'lockstep' if args.lockstep else 'real time'}, {args.duration:g} s scenario)", flush=True)
        t_run = time.monotonic()
        cpu_start = graph.cpu_seconds()
        while not stop_signal and graph.ended_by is None:
            graph.check_alive()
            if end_at is not None and end_at():
                graph.ended_by = "duration"
            if args.wall_limit and time.monotonic() - t_run > args.wall_limit:
                graph.ended_by = "wall limit"
            if end_at is None:
                time.sleep(0.05)
                continue
            until = time.monotonic() + 0.05      # take every message the helper reads as it comes
            while time.monotonic() < until:
                rclpy.spin_once(helper, timeout_sec=0.01)
        run_wall = time.monotonic() - t_run
        cpu_end = graph.cpu_seconds()
        cpu_run = {n: round(cpu_end[n] - cpu_start.get(n, 0.0), 3) for n in cpu_end}
        if stop_signal:
            graph.ended_by = f"signal {signal.Signals(stop_signal[0]).name}"
    except (GraphError, BringupError) as exc:
        failure = str(exc)
        node = getattr(exc, "node", "").lstrip("/")
        if node in graph.logs:      # a failed transition: say why from the node's own log
            failure += f"; its log ({graph.logs[node]}):\n{log_tail(graph.logs[node])}"
        run_wall = None
    finally:
        helper.destroy_node()
        rclpy.try_shutdown()
        codes = graph.stop()
    bad = {n: c for n, c in codes.items() if c != 0}
    if failure is None and bad:
        name = next(iter(bad))
        failure = (f"node '{name}' stopped with exit code {bad[name]}; its log ({graph.logs[name]}):\n"
                   f"{log_tail(graph.logs[name])}")
    summary = {"scenario": args.name, "tail": args.tail, "lockstep": args.lockstep, "duration_s": args.duration,
               "composed": args.composed, "legged": args.legged, "passive": args.passive,
               "source": args.source, "direct": args.direct, "ended_by": graph.ended_by, "run_wall_s": run_wall,
               "run_cpu_s": cpu_run,
               "exit_codes": codes, "stop_s": graph.stop_s, "failure": failure,
               "bag": str(graph.run / "bag"), "logs": str(graph.run / "logs")}
    (graph.run / "summary.json").write_text(json.dumps(summary, indent=2))
    if failure:
        print(f"graph: FAILED: {failure}", file=sys.stderr, flush=True)
        return 1
    print(f"graph: done ({graph.ended_by}, {run_wall:.1f} s wall); run folder {graph.run}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
