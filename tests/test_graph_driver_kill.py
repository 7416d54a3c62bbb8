"""Killing the teensy_driver mid-run (SIGKILL) through the emulated hardware: the graph sees it, the
inner loop goes to its safe command, and the emulated MCU's watchdog takes motor power off.

Mode: real time (usrt_emulated_realtime.sh).  That is what the issue means: the hardware keeps running
on its own clock when the driver process dies.  In lockstep the emulator steps only when the driver
answers its telemetry, so a dead driver stops the emulator clock: the firmware watchdog (device time)
would never run out and every node on /clock would stand still (DDS deadlines are off in lockstep).

The launcher is held (SIGSTOP) from just before the kill until the evidence is there, because it
stops the whole graph as soon as it sees a node die; the evidence is waited for on /diagnostics by a
subscriber of this test (conditions, with generous timeouts for a loaded machine).  Then the launcher
goes on, stops every node and exits 1 naming the driver.  Checked from the bag (mcap_ros2) and the
emulator's log:

* the launcher's summary names the driver (killed, -9) as the failure; every other node stopped
  cleanly (exit code 0);
* /diagnostics: the inner loop reports the joint states' missed deadline (ERROR) after the kill;
* ControllerStatus ESTIMATE_INVALID after the kill, and every command after it is the safe one
  (USRT: every cable at T_min);
* the emulated motors stop: the firmware powers off with a WATCHDOG fault, on the emulator's clock
  no later than the watchdog timeout (+ one device period) after the last set point it applied, and
  power stays off (the emulator's /diagnostics).
"""
from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import time

import numpy as np
import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from emulated_runs import EMULATED_NODES, LAUNCH, decode, diagnostics, graph_env, ns, run_processes
from tail_control.node_support import qos

from tail_dynamics import usrt

# [s] the firmware watchdog for this run (default 50 ms, which tripped in every loaded real-time run): long
# enough that no stall before the kill trips it (the one power-off must be the kill's), short enough that the
# last set point, held open loop until the trip, does not bend the USRT past its physical range (with 2 s it
# did, at load 35: the emulator's plant step raised at 60 deg and its thread died, so power never went off)
WATCHDOG = 0.5
DEVICE_PERIOD = 0.001  # [s]
WAIT = 240.0          # [s] upper limit of every wait (conditions, not durations)


def _wait(what: str, ready, node=None) -> None:
    end = time.monotonic() + WAIT
    while not ready():
        assert time.monotonic() < end, f"timed out waiting for {what}"
        if node is not None:
            rclpy.spin_once(node, timeout_sec=0.1)
        else:
            time.sleep(0.1)


def test_killed_driver_safe_command_and_watchdog(tmp_path):
    run = tmp_path / "run"
    cmd = [str(LAUNCH / "usrt_emulated_realtime.sh"), "--out", str(run), "--duration", "600",
           "--set", "teensy_driver.link_timeout=2.0", "--set", f"teensy_driver.watchdog_timeout={WATCHDOG}",
           "--set", "teensy_driver.command_timeout=1.0", "--set", "teensy_driver.reply_timeout=2.0"]
    log = (tmp_path / "launcher.log").open("w")
    env = graph_env()
    launcher = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, start_new_session=True, env=env)
    rclpy.init(domain_id=int(env["ROS_DOMAIN_ID"]))
    node = rclpy.create_node("driver_kill_test")
    seen = {"power_on": False, "steps": 0, "inner_error": False, "power_off": False}

    def on_diag(msg):
        for s in msg.status:
            values = {v.key: v.value for v in s.values}
            if s.name == "mcu_emulator":
                if values.get("power") == "True":
                    seen["power_on"] = True
                elif seen["power_on"] and values.get("power_off_device_s", "-") != "-":
                    seen["power_off"] = True
            elif s.name == "inner_loop":
                seen["steps"] = int(values.get("steps", 0))
                if killed and s.level == b"\x02" and "deadline" in s.message:
                    seen["inner_error"] = True
    killed = False
    node.create_subscription(DiagnosticArray, "/diagnostics", on_diag, qos.STATUS)
    try:
        _wait("the graph to come up", lambda: "graph: up" in (tmp_path / "launcher.log").read_text()
              or launcher.poll() is not None)
        assert launcher.poll() is None, (tmp_path / "launcher.log").read_text()
        _wait("motor power on and control steps", lambda: seen["power_on"] and seen["steps"] >= 20, node)
        driver = run_processes(run)["teensy_driver"]
        os.killpg(launcher.pid, signal.SIGSTOP)          # hold the launcher: it would stop the graph at once
        os.kill(driver, signal.SIGKILL)
        killed = True
        t_kill = node.get_clock().now().nanoseconds
        _wait("the inner loop's deadline ERROR and the emulator's power-off",
              lambda: seen["inner_error"] and seen["power_off"], node)
    finally:
        os.killpg(launcher.pid, signal.SIGCONT)
        node.destroy_node()
        rclpy.try_shutdown()
    assert launcher.wait(timeout=WAIT) == 1
    log.close()

    summary = json.loads((run / "summary.json").read_text())
    assert "teensy_driver" in summary["failure"] and summary["exit_codes"]["teensy_driver"] == -9
    others = {n: c for n, c in summary["exit_codes"].items() if n != "teensy_driver"}
    assert EMULATED_NODES - {"teensy_driver"} <= set(others) and all(c == 0 for c in others.values()), summary

    msgs = decode(run)
    last_frame = max(ns(m.header.stamp) for m in msgs["/tail/sensors/raw"])
    assert last_frame < t_kill                                   # the driver's frames end with it
    inner = [d for d in diagnostics(msgs, "inner_loop") if d[0] >= t_kill]
    assert any(level == 2 and "missed their deadline" in text for _, level, text, _ in inner), inner
    # after the kill, not after the bag's last frame: a starved recorder may miss the last best-effort frames
    # (fresh-clone CI), whose OK statuses (stamped with their frames) then come after the bag's last one
    after = [m for m in msgs["/tail/controller_status"] if ns(m.header.stamp) > t_kill]
    assert after and all(m.status == 3 for m in after)             # STATUS_ESTIMATE_INVALID
    t_min = usrt.load_usrt().T_min
    received = decode(run, with_log_time=True)["/tail/actuator_command"]
    safe = [np.array(m.values) for t, m in received if t > t_kill + 500_000_000]   # in-flight steps done
    assert safe and all(np.allclose(u, t_min, atol=1e-12) for u in safe)

    text = (run / "logs" / "mcu_emulator.log").read_text()
    events = re.findall(r"power off at device t = ([\d.]+) s \(faults (.*?)\); last set point at device t = "
                        r"([\d.]+) s", text)
    assert len(events) == 1, text[-2000:]                        # one power-off: the kill's, no trip before
    t_off, faults, t_last = events[0]
    assert "WATCHDOG" in faults
    assert 0.0 < float(t_off) - float(t_last) <= WATCHDOG + DEVICE_PERIOD + 1e-3   # the log's ms rounding
    emulator = diagnostics(msgs, "mcu_emulator")
    before = [v for t, _, _, v in emulator if t < t_kill]
    assert before[-1]["power"] == "True"
    assert emulator[-1][3]["power"] == "False" and "WATCHDOG" in emulator[-1][3]["faults"]
