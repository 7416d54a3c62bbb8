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
