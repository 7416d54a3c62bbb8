"""The emulators never die silently: a device thread that raises ends its node loudly, as a process.

The node executables run as processes (``failing_emulator.py``: the console script's ``main`` with a
fault injected once a trigger file exists).  Asserted: the traceback in the node's output, motor power
off through the firmware's e-stop (the MCU had been powered by a driver's ENABLE), an ERROR status on
/diagnostics naming the error, and exit code 1 (what graph.py reports as a dead node with its log tail).
Waits are on conditions with generous timeouts (a loaded machine starts a node in 5-30 s).
"""
import dataclasses
import os
import subprocess
import sys
import threading
import time
from pathlib import Path

import rclpy
import serial
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from tail_control.node_support import EXIT_ERROR, qos, stop_spinning
from tail_drivers.hardware.config import load_driver_config

from node_graph import power_on, private_domain, until

from tail_drivers import protocol as p

HERE = Path(__file__).resolve().parent
START = 120.0          # [s] wall time a node may take to come up on a loaded machine


class Statuses(Node):
    """Every /diagnostics status of one node, in arrival order."""

    def __init__(self, name: str):
        super().__init__("failure_probe")
        self.name, self.got, self._lock = name, [], threading.Lock()
        self.create_subscription(DiagnosticArray, "/diagnostics", self._on, qos.STATUS)

    def _on(self, msg):
        with self._lock:
            self.got += [s for s in msg.status if s.name == self.name]

    def last(self, where=lambda s: True):
        with self._lock:
            found = [s for s in self.got if where(s)]
        return found[-1] if found else None


def _values(status) -> dict:
    return {kv.key: kv.value for kv in status.values}


def _run_failing(which: str, tmp_path: Path, node_name: str, params: list[str], before_failure=None):
    """Start the node, wait for it (and ``before_failure(probe)``), touch the trigger; returns
    (probe statuses, the ERROR status, exit code, output)."""
    trigger = tmp_path / "fail"
    cmd = [sys.executable, str(HERE / "failing_emulator.py"), which, str(trigger), "--ros-args"]
    for param in params:
        cmd += ["-p", param]
    env = dict(os.environ, ROS_DOMAIN_ID=str(private_domain()))
    out = tmp_path / "node.log"
    rclpy.init(domain_id=private_domain())
    probe = Statuses(node_name)
    executor = SingleThreadedExecutor()
    executor.add_node(probe)
    spin = threading.Thread(target=executor.spin, daemon=True)
    spin.start()
    with open(out, "w") as log:
        proc = subprocess.Popen(cmd, env=env, stdout=log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL)
    try:
        if before_failure is not None:
            before_failure(probe)
        trigger.touch()
        assert until(lambda: probe.last(lambda s: s.level == DiagnosticStatus.ERROR) is not None, START), \
            out.read_text()
        code = proc.wait(timeout=START)
        return probe, probe.last(lambda s: s.level == DiagnosticStatus.ERROR), code, out.read_text()
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
        stop_spinning(executor, spin, [probe])


def test_mcu_emulator_whose_plant_fails_powers_off_reports_and_exits_non_zero(tmp_path):
    link = tmp_path / "ttyTAIL"
    port = []

    def powered(probe):
        """A driver's HELLO, CONFIGURE (watchdog at its maximum: no set points needed) and ENABLE."""
        assert until(lambda: link.exists() and probe.last() is not None, START)
        port.append(serial.Serial(str(link), 115200, timeout=0))
        config = dataclasses.replace(load_driver_config("usrt"), watchdog_timeout=p.MAX_WATCHDOG_MS * 1e-3)
        power_on(port[0], config, pause=0.05)
        assert until(lambda: _values(probe.last())["power"] == "True", 60.0), _values(probe.last())

    try:
        probe, error, code, output = _run_failing(
            "mcu", tmp_path, "mcu_emulator", ["tail:=usrt", f"device_link:={link}"], powered)
    finally:
        for s in port:
            s.close()
    assert "ValueError" in error.message and "physical range beta_max_state" in error.message, error.message
    values = _values(error)
    assert values["power"] == "False" and "ESTOP" in values["faults"], values
    assert code == EXIT_ERROR, output
    assert "Traceback" in output and "the device thread stopped: ValueError" in output, output
    assert "DeviceThreadError" in output, output        # the runner's fatal line: the node ended on it


def _publishing(probe, node_name: str) -> bool:
    return any(i.node_name == node_name for i in probe.get_publishers_info_by_topic("/diagnostics"))


def test_load_cell_emulator_whose_sampling_fails_reports_and_exits_non_zero(tmp_path):
    def discovered(probe):
        """The node's /diagnostics writer is known here (it publishes only on a failure), and matched."""
        assert until(lambda: _publishing(probe, "load_cell_emulator"), START)
        time.sleep(1.0)

    probe, error, code, output = _run_failing("load_cell", tmp_path, "load_cell_emulator", [], discovered)
    assert "OSError" in error.message and "stopped answering" in error.message, error.message
    assert code == EXIT_ERROR, output
    assert "Traceback" in output and "the device thread stopped: OSError" in output, output


def test_emergency_stop_powers_off_through_the_firmware_after_any_pc_frames():
    """EmulatedMcu.emergency_stop (the safe state above), stepped by hand: an ESTOP numbered after the
    newest frame the PC sent, so the core's sequence check (frames not newer than the last are dropped)
    takes it: power off at once, ESTOP latched (state FAULT), nothing rejected."""
    from tail_drivers.emulator.device import EmulatedMcu
    mcu = EmulatedMcu("usrt")
    port = serial.Serial(mcu.path, 115200, timeout=0)
    config = dataclasses.replace(load_driver_config("usrt"), watchdog_timeout=1.0)
    try:
        power_on(port, config, mcu.step)
        assert mcu.firmware.power and mcu.firmware.state == p.State.ACTIVE
        rejected = mcu.firmware.rejected_commands
        mcu.emergency_stop()
        assert not mcu.firmware.power and mcu.firmware.state == p.State.FAULT
        assert mcu.firmware.faults & p.Fault.ESTOP and mcu.firmware.rejected_commands == rejected
    finally:
        port.close()
        mcu.close()
