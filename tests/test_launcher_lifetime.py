"""No node outlives its launcher.  The scenario launcher starts every node in a session of its own (so
that Ctrl-C reaches only the launcher, which stops the nodes in order); a launcher killed outright
(SIGKILL, a crash) runs no clean-up, and one whose terminal closes gets SIGHUP.  Either way the
nodes must stop, a controller among them (on hardware it would go on commanding the tail with nobody
watching), and the recorder must leave a readable bag.

Scenario: usrt_plant_lockstep.sh with a long duration (it runs until stopped).  Checked: every node
process of the run ends; SIGKILL: each got SIGTERM (graph.py's children end with it) and the bag
decodes with mcap_ros2; SIGHUP: the launcher stops the graph as on Ctrl-C (every node exit code 0,
``ended_by`` names the signal).
"""
from __future__ import annotations

import json
import os
import signal
import subprocess
import time

from emulated_runs import LAUNCH, decode, graph_env, process_ended, run_processes

NODES = {"recorder", "state_estimator", "outer_loop", "inner_loop", "tail_plant"}
WAIT = 240.0          # [s] upper limit of every wait (conditions, not durations)


def _wait(what: str, ready) -> None:
    end = time.monotonic() + WAIT
    while not ready():
        assert time.monotonic() < end, f"timed out waiting for {what}"
        time.sleep(0.1)


def _launch(tmp_path):
    """The scenario's launcher, running, with every node up; (launcher, run folder, {node: pid}, log)."""
    run, log = tmp_path / "run", tmp_path / "launcher.log"
    with log.open("w") as out:
        launcher = subprocess.Popen([str(LAUNCH / "usrt_plant_lockstep.sh"), "--out", str(run), "--duration", "600"],
                                    stdout=out, stderr=subprocess.STDOUT, start_new_session=True, env=graph_env())
    _wait("the graph to come up", lambda: "graph: up" in log.read_text() or launcher.poll() is not None)
    assert launcher.poll() is None, log.read_text()
    pids = run_processes(run)
    assert NODES <= set(pids), pids
    return launcher, run, pids, log


def test_nodes_end_when_the_launcher_is_killed(tmp_path):
    launcher, run, pids, _ = _launch(tmp_path)
    _wait("recorded joint states", lambda: any((run / "bag").glob("*.mcap")))
    time.sleep(3.0)                                   # some of the scenario in the bag
    os.kill(launcher.pid, signal.SIGKILL)             # the script's process is graph.py (exec): no clean-up runs
    launcher.wait(30)
    try:
        _wait("every node to end", lambda: all(process_ended(p) for p in pids.values()))
    finally:
        for pid in pids.values():
            if not process_ended(pid):
                os.kill(pid, signal.SIGKILL)
    assert not (run / "summary.json").exists()       # the launcher really ran no clean-up
    log = (run / "logs" / "recorder.log").read_text()
    assert "Traceback" not in log, log
    msgs = decode(run)                                # closed properly on its SIGTERM: the bag decodes
    assert len(msgs["/tail/joint_states"]) > 10 and len(msgs["/tail/actuator_command"]) > 10
    assert (run / "bag" / "metadata.yaml").exists()


def test_sighup_stops_the_graph_as_ctrl_c_does(tmp_path):
    launcher, run, pids, log = _launch(tmp_path)
    os.kill(launcher.pid, signal.SIGHUP)              # the terminal closed
    assert launcher.wait(WAIT) == 0, log.read_text()
    summary = json.loads((run / "summary.json").read_text())
    assert summary["ended_by"] == "signal SIGHUP" and summary["failure"] is None, summary
    assert NODES <= set(summary["exit_codes"]) and all(c == 0 for c in summary["exit_codes"].values()), summary
    assert all(process_ended(p) for p in pids.values())


STUCK = """
import faulthandler, signal, sys, time
signal.signal(signal.SIGTERM, signal.SIG_IGN)          # a node whose stop never begins
faulthandler.register(signal.SIGUSR1, file=sys.stderr, all_threads=True)   # as node_support.runner does
print("up", flush=True)
time.sleep(600)
"""


def test_a_node_that_does_not_stop_is_killed_with_its_tracebacks(tmp_path, monkeypatch):
    """graph.Graph.stop: a node still running STOP_WAIT after its SIGTERM gets SIGUSR1 (its threads'
    tracebacks into its log), then SIGKILL, with its thread states in its log and an exit code that says
    so; the next node gets its SIGTERM only then, and its exit code and stop time are noted."""
    import argparse
    import importlib.util
    import sys
    spec = importlib.util.spec_from_file_location("graph_launcher", LAUNCH / "graph.py")
    graph = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(graph)
    monkeypatch.setattr(graph, "STOP_ORDER", ("stuck", "willing"))
    monkeypatch.setattr(graph, "STOP_WAIT", 2.0)
    g = graph.Graph(argparse.Namespace(out=str(tmp_path / "run")))
    for name, code in (("stuck", STUCK), ("willing", "import time; print('up', flush=True); time.sleep(600)")):
        g.logs[name] = g.run / "logs" / f"{name}.log"
        with g.logs[name].open("w") as out:
            g.procs[name] = subprocess.Popen([sys.executable, "-c", code], stdout=out, stderr=subprocess.STDOUT)
    _wait("both children up", lambda: all(g.logs[n].read_text().startswith("up") for n in g.procs))
    started = time.monotonic()
    codes = g.stop()
    took = time.monotonic() - started
    assert 2.0 + graph.TRACEBACK_WAIT <= took < 2.0 + graph.TRACEBACK_WAIT + 10.0, took
    assert codes["willing"] == -signal.SIGTERM and g.stop_s["willing"] < 2.0, (codes, g.stop_s)
    assert codes["stuck"].startswith("killed after 2 s") and "stuck" not in g.stop_s, codes
    log = g.logs["stuck"].read_text()
    assert "Current thread" in log and 'File "<string>", line 6' in log, log      # the SIGUSR1 tracebacks
    assert "not ended 2 s after SIGTERM" in log and " python" in log, log      # the thread list (main thread's name)


def test_a_failed_bring_up_names_the_node_and_shows_its_log(tmp_path):
    """A lifecycle node whose configure fails (a port that does not exist): the launcher exits 1 naming the
    node and the transition, with the node's own reason from its log, and every node ends."""
    from emulated_runs import run_scenario
    run = tmp_path / "run"
    proc = run_scenario("r3rt_emulated_lockstep.sh", run, 1.0, sets=["teensy_driver.port=/nonexistent/tty"],
                        check=False)
    assert proc.returncode == 1, proc.stdout + proc.stderr
    assert "node '/teensy_driver': configure failed" in proc.stderr, proc.stderr
    assert "cannot open /nonexistent/tty" in proc.stderr, proc.stderr          # the tail of the node's log
    summary = json.loads((run / "summary.json").read_text())
    assert all(c == 0 for c in summary["exit_codes"].values()), summary      # the others stopped cleanly
