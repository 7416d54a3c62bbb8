"""teensy_driver: the tail's MCU (Teensy in front of the ESCON 50/5 drivers) as a lifecycle node.

configure: open the port, check HELLO (protocol version, tail kind, motor count), send CONFIGURE;
activate: motor power on; deactivate: zero set points, then power off; cleanup/shutdown: close.

Publishes ``/tail/sensors/raw`` (tail_msgs/UsrtSensorFrame or R3rtEncoderFrame, the types the
simulated tail_plant publishes), ``/tail/motor_states`` (sensor_msgs/JointState: shaft angle
[rad], speed [rad/s], and the motor current [A] in ``effort``) and ``/diagnostics``; subscribes
``/tail/actuator_command``; services ``~/enable``, ``~/disable``, ``~/estop``, ``~/clear``
(std_srvs/Trigger).  A dedicated I/O thread reads the telemetry and answers every frame with the
newest command while it is younger than ``command_timeout`` (so a 500 Hz controller feeds a
1 kHz MCU, and a lockstep emulator gets the set point answering each frame); a command is also
written at once when it arrives.  After ``command_timeout`` without commands nothing is sent and
the firmware watchdog takes power off.  The link is reopened every ``reconnect_period`` while
it is lost; a command received before the loss is never sent after it, and power stays off
after a reconnect until ``~/enable``.

In ``lockstep`` (simulation: the emulator publishes ``/clock`` and steps only when the set point
answering its latest telemetry has arrived) every raw frame and motor state is stamped with the
sample's device time (the MCU clock of the telemetry, unwrapped), which is exactly the ``/clock``
time the emulator published for that sample (the node's own ``now()`` on ``/clock`` may repeat
between samples).  A command answers the sample of its stamp; a frame is answered with it only
while that sample lies within one ``control_period`` before the frame (a 500 Hz controller on a
1 kHz MCU: its command answers two frames), else the frame waits for the controller's next
command, so the emulator never steps ahead of the controller on a stale set point.  In real
time frames carry the node clock's ``now()`` and a command is sent again until ``command_timeout``.
``realtime_priority`` runs the I/O thread under SCHED_FIFO (tail_drivers.realtime; doc/driver.md,
"Benchmark").  With ``reply_telemetry`` the MCU confirms each set point with a REPLY telemetry frame at once
(protocol.md): the round trip on /diagnostics is then the transport's; REPLY frames are neither
published nor answered.
"""
from __future__ import annotations

import threading
import time

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.lifecycle import LifecycleNode, TransitionCallbackReturn
from sensor_msgs.msg import JointState
from tail_control.config import load_sensor_parameters
from tail_control.converters import (
    FRAME_TO_MSG,
    FRAME_TYPES,
    frame_id,
    ns_to_stamp,
    seconds_to_stamp,
    stamp_to_ns,
    stamp_to_seconds,
)
from tail_control.node_support import (
    freeze_long_lived,
    LIFECYCLE_SETTINGS,
    NodeParameters,
    Setting,
    diagnostic_array,
    main_for,
    qos,
)

from tail_msgs.msg import ActuatorCommand

from ..hardware.commands import CommandRefused, setpoints
from ..hardware.interface import HardwareError, HardwareState, TailHardware
from ..hardware.readings import DeviceTime, MotorStates, raw_frame
from ..realtime import set_fifo_priority
from ..transmission import load_transmission
from .hardware_node import (
    Reconnect,
    declare_link,
    hardware_services,
    link_level,
    link_values,
    open_hardware,
    power_off,
)

SETTINGS = {
    **LIFECYCLE_SETTINGS,
    "tail": Setting("usrt", "which tail the MCU drives", choices=("r3rt", "usrt")),
    "control_period": Setting(0.002, "period of the controller sending commands [s] (QoS deadlines)",
                              low=1e-4, high=1.0),
    "command_timeout": Setting(0.02, "a command older than this [s] is not sent again (real time)",
                               low=1e-3, high=1.0),
    "lockstep": Setting(False, "reliable lockstep QoS (simulation on /clock)"),
}   # and the link settings and driver limits of .hardware_node


class TeensyDriver(LifecycleNode):
    """ROS side of :class:`~tail_drivers.hardware.interface.TailHardware` (module doc)."""

    def __init__(self, **kwargs):
        super().__init__("teensy_driver", **kwargs)
        self.params = NodeParameters(self)
        self.params.declare_settings(SETTINGS)
        self.tail = self.params.get("tail")
        declare_link(self.params, self.tail)
        self.hw: TailHardware | None = None
        self._lock = threading.RLock()
        self._stop = threading.Event()
        self._thread = None
        self._command = None                # (set points, generation, monotonic time received, stamp [ns])
        self._refused = {"mode": 0, "tail": 0, "stale": 0}
        self._last_refusal = ""
        self._connected_at = 0.0
        self._reconnect = Reconnect(self.params.get("reconnect_period"))
        self._ros = []
        self._device_time = DeviceTime()
        self._sample_ns = 0                 # lockstep: device time of the newest telemetry [ns]

    # --- lifecycle ----------------------------------------------------------------------------------

    def on_configure(self, state) -> TransitionCallbackReturn:
        g = self.params.get
        self.transmission = load_transmission(self.tail)
        self.hw = open_hardware(self.params, self.tail)
        try:
            self.hw.configure()
        except HardwareError as exc:
            self.get_logger().error(f"configure failed: {exc}")
            self.hw = None
            return TransitionCallbackReturn.FAILURE
        self.motor_states = MotorStates(self.tail, self.hw.hello.encoder_counts_per_rev, load_sensor_parameters()[0],
                                        self.hw.config.current_monitor_full_scale)
        self._connected_at = self._now()
        period, lockstep = g("control_period"), g("lockstep")
        self.raw_pub = self.create_publisher(FRAME_TYPES[self.tail], "/tail/sensors/raw", qos.sensor(period, lockstep))
        self.motor_pub = self.create_publisher(JointState, "/tail/motor_states", qos.sensor(period, lockstep))
        self.diag_pub = self.create_publisher(DiagnosticArray, "/diagnostics", qos.STATUS)
        self.command_sub = self.create_subscription(ActuatorCommand, "/tail/actuator_command", self._on_command,
                                                    qos.command(period, lockstep))
        self._ros = [(self.destroy_publisher, e) for e in (self.raw_pub, self.motor_pub, self.diag_pub)]
        self._ros.append((self.destroy_subscription, self.command_sub))
        self._ros += [(self.destroy_service, s) for s in hardware_services(self, lambda: self.hw, self._lock,
                                                                             self._drop_command)]
        self._stop.clear()
        self._thread = threading.Thread(target=self._io_loop, name="teensy_driver_io", daemon=True)
        self._thread.start()
        self.get_logger().info(f"configured {self.tail} on {g('port')}: firmware "
                               f"{'.'.join(map(str, self.hw.hello.firmware_version))}, device {self.hw.state.value}")
        freeze_long_lived()      # built and warm: no full collector pass over it in the loops
        return TransitionCallbackReturn.SUCCESS

    def on_activate(self, state) -> TransitionCallbackReturn:
        try:
            with self._lock:
                self.hw.enable()
        except HardwareError as exc:
            self.get_logger().error(f"activate failed: {exc}")
            return TransitionCallbackReturn.FAILURE
        return super().on_activate(state)

    def on_deactivate(self, state) -> TransitionCallbackReturn:
        self._safe_off()
        return super().on_deactivate(state)

    def on_cleanup(self, state) -> TransitionCallbackReturn:
        self._teardown()
        return TransitionCallbackReturn.SUCCESS

    def on_shutdown(self, state) -> TransitionCallbackReturn:
        self._safe_off()
        self._teardown()
        return TransitionCallbackReturn.SUCCESS

    def _safe_off(self) -> None:
        """Zero set points, then power off (the safe command), if the device can be reached."""
        self._drop_command()
        power_off(self.hw, self._lock, self.get_logger())

    def _drop_command(self) -> None:
        self._command = None

    def _teardown(self) -> None:
        self._stop.set()
        if self._thread is not None:
            self._thread.join(2.0)
            self._thread = None
        for destroy, entity in self._ros:
            destroy(entity)
        self._ros = []
        if self.hw is not None:
            self.hw.close()
            self.hw = None

    # --- commands -------------------------------------------------------------------------------------

    def _now(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9


    def _on_command(self, msg: ActuatorCommand) -> None:
        hw = self.hw
        if hw is None:
            return
        if msg.tail and msg.tail != self.tail:
            self._refuse("tail", f"command for tail '{msg.tail}', this driver drives '{self.tail}'")
            return
        if stamp_to_seconds(msg.header.stamp) < self._connected_at:
            self._refuse("stale", "command answers a sample from before the link was (re)established")
            return
        speed = None
        if hw.telemetry is not None:
            speed = np.array([m.speed_V for m in hw.telemetry.motors]) * self.motor_states.speed_per_volt
        try:
            values = setpoints(self.transmission, hw.config.mode, msg.mode, msg.values, speed)
        except CommandRefused as exc:
            self._refuse("mode", str(exc))
            return
        with self._lock:
            self._command = (values, hw.generation, time.monotonic(), stamp_to_ns(msg.header.stamp))
            hw.write(values, hw.generation)

    def _refuse(self, kind: str, why: str) -> None:
        self._refused[kind] += 1
        self._last_refusal = why

    # --- the I/O thread ------------------------------------------------------------------------------

    def _io_loop(self) -> None:
        policy = set_fifo_priority(self.params.get("realtime_priority"))
        self.get_logger().info(f"I/O thread scheduling: {policy}")
        next_diag = time.monotonic()
        while not self._stop.is_set():
            hw = self.hw
            if hw is None:
                return
            hw.link.wait(0.005)
            with self._lock:
                telemetry = hw.read()
                if telemetry is not None:
                    self._sample_ns = self._device_time(telemetry.device_time_us)
                    self._answer(hw)
                elif not hw.link_up:
                    self._command = None
                    self._try_reconnect(hw)
            if telemetry is not None:
                self._publish(hw, telemetry)
            if time.monotonic() >= next_diag:
                next_diag = time.monotonic() + self.params.get("diagnostics_period")
                self.diag_pub.publish(self._diagnostics(hw))

    def _answer(self, hw: TailHardware) -> None:
        command = self._command
        if command is None or hw.state is not HardwareState.ACTIVE:
            return
        values, generation, received, stamp_ns = command
        if self.params.get("lockstep"):      # its sample within the control period before this frame
            if not 0 <= self._sample_ns - stamp_ns < round(self.params.get("control_period") * 1e9):
                return
        elif time.monotonic() - received > self.params.get("command_timeout"):
            self._command = None
            return
        hw.write(values, generation)

    def _try_reconnect(self, hw: TailHardware) -> None:
        if self._reconnect(hw):
            self._connected_at = self._now()
            self.get_logger().warning(f"link to {self.params.get('port')} re-established; device "
                                      f"{hw.state.value}, faults {hw.device_faults!r}; power stays off until ~/enable")

    def _publish(self, hw: TailHardware, telemetry) -> None:
        lockstep = self.params.get("lockstep")
        stamp = self._sample_ns * 1e-9 if lockstep else self._now()
        msg = FRAME_TO_MSG[self.tail](raw_frame(self.tail, telemetry, stamp, hw.telemetry_seq))
        msg.header.frame_id = frame_id(self.tail)
        if lockstep:
            msg.header.stamp = ns_to_stamp(self._sample_ns)      # exact, not through float seconds
        self.raw_pub.publish(msg)
        angle, speed, current = self.motor_states(telemetry)
        js = JointState()
        js.header.stamp = msg.header.stamp
        js.name = [f"motor_{k + 1}" for k in range(len(angle))]
        js.position, js.velocity, js.effort = angle.tolist(), speed.tolist(), current.tolist()
        self.motor_pub.publish(js)

    def _diagnostics(self, hw: TailHardware) -> DiagnosticArray:
        values = {**link_values(hw), "port": self.params.get("port"), "refused_mode": self._refused["mode"],
                  "refused_tail": self._refused["tail"],
                  "refused_stale": self._refused["stale"] + hw.stats.refused_stale, "last_refusal": self._last_refusal}
        level, text = link_level(hw)
        return diagnostic_array(seconds_to_stamp(self._now()), self.get_name(), level, text, values,
                                hardware_id=self.params.get("port"))


main = main_for(TeensyDriver)
