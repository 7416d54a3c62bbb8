"""direct_loop: the tail's inner loop owning the hardware interface, as a lifecycle node (the fastest path).

rclpy has no intra-process transport, so the graph's chain teensy_driver -> state_estimator ->
inner_loop -> teensy_driver costs three DDS hops per control step.  This node runs the library's
:class:`~tail_drivers.direct_loop.DirectLoop` instead: one thread reads the MCU's telemetry, estimates
(section 7.1), runs the inner-loop law (R3RT Eq. 7.34, USRT Eqs. 7.36-7.45) and writes the set points
(through the transmission) on its own deadline, as ros2_control's controller manager runs read ->
update -> write on its thread while an executor spins the ROS side.  Topics are only for what
enters and leaves the loop:

* subscribes ``/tail/reference`` (tail_msgs/TailReference, from the outer loop);
* publishes, stamped with each control sample's time, ``/tail/joint_states`` (the estimate, as the
  state_estimator), ``/tail/actuator_command`` (the inputs u it sent, as the inner_loop),
  ``/tail/controller_status`` (per control-law step) and, with ``publish_raw``, ``/tail/sensors/raw``
  (the frame it estimated from, as the teensy_driver); ``/diagnostics`` every ``diagnostics_period``:
  the link (.hardware_node), control steps, fallbacks per status, deadline misses, safe commands,
  worst compute time;
* services ``~/enable``, ``~/disable``, ``~/estop``, ``~/clear`` (std_srvs/Trigger), the
  teensy_driver's (:func:`.hardware_node.hardware_services`).

Lifecycle: configure builds estimator and controller from the parameters, compiles every kernel on a
synthetic step, opens the port and checks HELLO + CONFIGURE (as the teensy_driver), starts the
hardware thread (it keeps reading the telemetry while inactive, so the link stays up); activate powers
the motors and starts the loop; deactivate stops the loop, sends zero set points, then powers off;
cleanup/shutdown close the port.  A lost link ends the loop; the link is reopened every
``reconnect_period`` and power stays off until ``~/enable`` (the loop then starts again).

Time: in lockstep (``use_sim_time``, the emulator publishes ``/clock``) a sample is stamped with its
device time, which is the /clock tick of that sample; the loop waits for the outer loop's reference of
exactly that stamp, so the run is deterministic.  In real time a sample is stamped with the node's
clock when it was read, the newest reference is advanced to it, and a sample missing for
``deadline_periods`` control periods is answered with the safe command (counted, ERROR on /diagnostics).

Publishing (``publish_from``): ``loop`` builds and publishes the messages on the loop's thread in its idle
time, after the set point went out and while no frame waits (:class:`~tail_drivers.direct_loop.IdlePublisher`:
a sample that arrives meanwhile is answered first; none is dropped); ``executor`` hands each sample to the
executor's thread (a guard condition), which publishes it.  The benchmark ``direct`` measures both
(tail_drivers/doc/direct_loop.md).
"""
from __future__ import annotations

import sys
import threading

from diagnostic_msgs.msg import DiagnosticArray
from rclpy.clock import Clock, ClockType
from rclpy.lifecycle import LifecycleNode, TransitionCallbackReturn
from sensor_msgs.msg import JointState
from tail_control import converters as cv
from tail_control.config import load_sensor_parameters
from tail_control.node_support import (
    freeze_long_lived,
    LIFECYCLE_SETTINGS,
    NodeParameters,
    Setting,
    diagnostic_array,
    main_for,
    qos,
)
from tail_control.node_support.diagnostics import ERROR, OK, WARN
from tail_control.control.common import NAME_OF_STATUS
from tail_control.nodes.common import (
    control_parameters,
    declare_control,
    declare_sensors,
    declare_tail,
    load_model,
    sensor_parameters,
    set_live_gains,
)

from tail_msgs.msg import ActuatorCommand, ControllerStatus, TailReference

from ..direct_loop import DirectLoop, IdlePublisher, ReferenceFeed, loop_parts
from ..hardware.interface import HardwareError, HardwareState, TailHardware
from ..realtime import set_fifo_priority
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
    "method": Setting("exact", "USRT joint-angle inversion (Eqs. 7.5-7.17)", choices=("exact", "analytic", "linear")),
    "deadline_periods": Setting(3.0, "real time: a sample missing this many control periods gets the safe command",
                                low=1.0, high=1000.0),
    "reference_timeout": Setting(0.1, "real time: a reference older than this [s] is not used (safe command)",
                                 low=1e-3, high=10.0),
    "safe_until_reference": Setting(False, "lockstep: answer samples with the safe command until a first "
                                    "reference arrives (else a sample waits for its reference)"),
    "publish_from": Setting("loop", "thread that publishes each sample's messages (loop: in its idle time)",
                            choices=("loop", "executor")),
    "publish_raw": Setting(True, "also publish the raw frames on /tail/sensors/raw"),
    "gil_switch_interval": Setting(5e-3, "the interpreter's thread switch interval [s] (sys.setswitchinterval, "
                                   "process-wide): how long a thread holds the GIL another one waits for; shorter "
                                   "makes the loop's thread drop it mid-step (5 ms, Python's default, measured best "
                                   "publishing from the loop; 0.2 ms publishing from the executor: "
                                   "doc/direct_loop.md)", low=1e-6, high=0.1),
}


class DirectLoopNode(LifecycleNode):
    """ROS side of :class:`~tail_drivers.direct_loop.DirectLoop` on a :class:`TailHardware` (module doc)."""

    def __init__(self, **kwargs):
        super().__init__("direct_loop", **kwargs)
        self.params = NodeParameters(self)
        self.params.declare_settings(LIFECYCLE_SETTINGS)
        self.tail = declare_tail(self.params)
        declare_control(self.params, self.tail)          # K0, K1 live: the loop's controller takes them
        self.params.on_change(self._gains_changed)
        declare_sensors(self.params, self.tail)
        declare_link(self.params, self.tail)
        self.params.declare_settings(SETTINGS)
        self.control = control_parameters(self.params, self.tail)     # checked now: bad values stop the start
        self.sensors = sensor_parameters(self.params, self.tail)
        self.lockstep = bool(self.get_parameter("use_sim_time").value)
        # the SingleThreadedExecutor (node_support.runner): on the EventsExecutor the lockstep scenario
        # (usrt_emulated_direct_lockstep.sh) lost its first control step every time (no answer to the
        # t = 0 sample, an emulator lockstep timeout, the reference of t = 0 missing from the bag)
        self.preferred_executor = "single"
        self.hw: TailHardware | None = None
        self.loop: DirectLoop | None = None
        self._lock = threading.Lock()
        self._stop = threading.Event()          # the hardware thread ends
        self._halt = threading.Event()          # the control loop stops (deactivate, stop)
        self._halt.set()
        self._idle = threading.Event()          # the hardware thread is outside the control loop
        self._thread = None
        self._entities = []
        self._publishers = []
        self._outbox: IdlePublisher | None = None     # samples waiting to be published (configure)
        self.counts = dict.fromkeys(NAME_OF_STATUS.values(), 0)
        self._reported = (0, 0)                 # deadline misses and fallbacks at the last report
        self._guard = None
        self.record = False                     # keep the loop's per-step records (the benchmark sets it)

    # --- lifecycle ----------------------------------------------------------------------------------

    def on_configure(self, state) -> TransitionCallbackReturn:
        g = self.params.get
        self.model = load_model(self.params)
        self.parts = loop_parts(self.tail, self.model, self.control, self.sensors, load_sensor_parameters()[0],
                                g("method"))
        self.hw = open_hardware(self.params, self.tail)
        try:
            self.hw.configure()
        except HardwareError as exc:
            self.get_logger().error(f"configure failed: {exc}")
            self.hw = None
            return TransitionCallbackReturn.FAILURE
        period = self.control.control_period
        self.feed = ReferenceFeed(self.lockstep, g("reference_timeout"), self._halt, g("safe_until_reference"))
        self.raw_pub = (self.create_publisher(cv.FRAME_TYPES[self.tail], "/tail/sensors/raw",
                                              qos.sensor(period, self.lockstep)) if g("publish_raw") else None)
        self.joint_pub = self.create_publisher(JointState, "/tail/joint_states", qos.sensor(period, self.lockstep))
        self.cmd_pub = self.create_publisher(ActuatorCommand, "/tail/actuator_command",
                                             qos.command(period, self.lockstep))
        self.status_pub = self.create_publisher(ControllerStatus, "/tail/controller_status", qos.STATUS)
        self.diag_pub = self.create_publisher(DiagnosticArray, "/diagnostics", qos.STATUS)
        self._publishers = [p for p in (self.raw_pub, self.joint_pub, self.cmd_pub, self.status_pub, self.diag_pub)
                            if p is not None]
        self._entities = [
            (self.destroy_subscription,
             self.create_subscription(TailReference, "/tail/reference", self._on_reference, qos.REFERENCE)),
            # on the wall clock: in lockstep /clock stands still once the emulator stops stepping
            (self.destroy_timer, self.create_timer(g("diagnostics_period"), self._report,
                                                   clock=Clock(clock_type=ClockType.STEADY_TIME))),
            *((self.destroy_service, srv) for srv in hardware_services(self, lambda: self.hw, self._lock)),
        ]
        executor = g("publish_from") == "executor"
        # loop: at most 4 samples (4 control periods) wait for the loop's idle time; executor: its thread takes all
        self._outbox = IdlePublisher(self._publish, sys.maxsize if executor else 4)
        self._guard = self.create_guard_condition(self._outbox.drain) if executor else None
        if self._guard is not None:
            self._entities.append((self.destroy_guard_condition, self._guard))
        self._reconnect = Reconnect(g("reconnect_period"))
        sys.setswitchinterval(g("gil_switch_interval"))
        self._stop.clear()
        self._thread = threading.Thread(target=self._hardware_thread, name="direct_loop", daemon=True)
        self._thread.start()
        self.get_logger().info(f"configured {self.tail} on {g('port')}: firmware "
                               f"{'.'.join(map(str, self.hw.hello.firmware_version))}, control at "
                               f"{1 / period:.0f} Hz{' (lockstep)' if self.lockstep else ''}, kernels compiled")
        freeze_long_lived()      # built and warm: no full collector pass over it in the loops
        return TransitionCallbackReturn.SUCCESS

    def on_activate(self, state) -> TransitionCallbackReturn:
        try:
            with self._lock:      # one hold: the hardware thread sees the loop start with the first powered sample
                self._halt.clear()
                self.hw.enable()
        except HardwareError as exc:
            self._halt.set()
            self.get_logger().error(f"activate failed: {exc}")
            return TransitionCallbackReturn.FAILURE
        return super().on_activate(state)

    def on_deactivate(self, state) -> TransitionCallbackReturn:
        self._halt_loop()
        power_off(self.hw, self._lock, self.get_logger())
        self._report()      # the final counts: the periodic report may be up to a period older
        return super().on_deactivate(state)

    def on_cleanup(self, state) -> TransitionCallbackReturn:
        self._teardown()
        for pub in self._publishers:
            self.destroy_publisher(pub)
        self._publishers = []
        return TransitionCallbackReturn.SUCCESS

    def on_shutdown(self, state) -> TransitionCallbackReturn:
        self._halt_loop()
        power_off(self.hw, self._lock, self.get_logger())
        self._teardown()      # the publishers go with the node, after the runner saw the last messages acknowledged
        return TransitionCallbackReturn.SUCCESS

    def _halt_loop(self) -> None:
        self._halt.set()
        if self._thread is not None:
            self._idle.wait(2.0)

    def _teardown(self) -> None:
        self._halt.set()
        self._stop.set()
        if self._thread is not None:
            self._thread.join(2.0)
            self._thread = None
        if self._outbox is not None:
            self._outbox.drain()
        for destroy, entity in self._entities:
            destroy(entity)
        self._entities = []
        if self.hw is not None:
            self.hw.close()
            self.hw = None

    # --- the hardware thread ----------------------------------------------------------------------

    def _stamp(self, device_ns: int) -> int:
        """A sample's stamp [ns]: its device time in lockstep (= its /clock tick), else the node's clock."""
        return device_ns if self.lockstep else self.get_clock().now().nanoseconds

    def _hardware_thread(self) -> None:
        """Run the control loop while active and the device is powered; else keep the link read and up."""
        hw = self.hw
        self.get_logger().info(f"hardware thread scheduling: {set_fifo_priority(self.params.get('realtime_priority'))}")
        while not self._stop.is_set():
            with self._lock:
                run = hw.state is HardwareState.ACTIVE and not self._halt.is_set()
                if run:
                    self._idle.clear()
                telemetry = None if run else hw.read()     # idle: keep the link read (a sample to answer stays)
                if not run and telemetry is None and not hw.link_up and self._reconnect(hw):
                    self.get_logger().warning(f"link to {self.params.get('port')} re-established; device "
                                              f"{hw.state.value}, faults {hw.device_faults!r}; power stays off "
                                              f"until ~/enable")
            if run:
                p = self.parts
                self.loop = DirectLoop(hw, p.transmission, p.estimate, p.controller, self.feed, p.safe_command,
                                       p.speed_per_volt, self.control.control_period,
                                       None if self.lockstep else self.params.get("deadline_periods"),
                                       stamp=self._stamp, lockstep=self.lockstep, lock=self._lock,
                                       record=self.record)
                try:
                    self.loop.run(self._halt, self._on_step, None if self._guard is not None else self._outbox)
                finally:
                    if self._guard is None:
                        self._outbox.drain()       # the last samples, before deactivate powers off
                    self._idle.set()
                continue
            self._idle.set()
            hw.link.wait(0.005)

    def _on_step(self, loop: DirectLoop, sample) -> None:
        if sample.output is not None:
            self.counts[NAME_OF_STATUS[sample.output.status]] += 1
        self._outbox.add(sample)
        if self._guard is not None:
            self._guard.trigger()

    def _publish(self, sample) -> None:
        stamp = cv.ns_to_stamp(sample.stamp_ns)
        if self.raw_pub is not None:
            raw = cv.FRAME_TO_MSG[self.tail](sample.frame)
            raw.header.stamp, raw.header.frame_id = stamp, cv.frame_id(self.tail)
            self.raw_pub.publish(raw)
        self.joint_pub.publish(cv.estimate_to_joint_state(sample.estimate, self.tail, stamp))
        self.cmd_pub.publish(cv.command_to_msg(sample.u, self.tail, stamp))
        if sample.output is not None:
            self.status_pub.publish(cv.status_to_msg(sample.output, self.tail, stamp, sample.compute))

    # --- the ROS side -----------------------------------------------------------------------------

    def _gains_changed(self, changed: dict) -> None:
        parts = getattr(self, "parts", None)       # set in configure
        set_live_gains(parts.controller if parts is not None else None, changed)

    def _on_reference(self, msg: TailReference) -> None:
        try:
            ref = cv.reference_from_msg(msg, self.tail)
        except ValueError as exc:
            self.get_logger().warning(f"reference dropped: {exc}", throttle_duration_sec=1.0)
            return
        self.feed.put(cv.stamp_to_ns(msg.header.stamp), ref)

    def _report(self) -> None:
        hw = self.hw
        if hw is None:
            return
        with self._lock:
            values = {**link_values(hw), "port": self.params.get("port")}
            level, text = link_level(hw)
        st = self.loop.stats if self.loop is not None else None
        if st is not None:
            values.update(steps=st.steps, **self.counts, deadline_misses=st.deadline_misses,
                          safe_commands=st.safe_commands, no_reference=st.no_reference,
                          held_answers=st.held_answers, refused_writes=st.refused_writes,
                          worst_compute_time_us=round(st.worst_compute * 1e6, 1))
            fallbacks = sum(self.counts.values()) - self.counts["ok"]
            misses, old = st.deadline_misses, self._reported
            if misses > old[0] and level == OK:
                level, text = ERROR, f"{misses - old[0]} deadline misses: safe command out"
            elif fallbacks > old[1] and level == OK:
                level, text = WARN, f"{fallbacks - old[1]} control-law fallbacks (safe command)"
            self._reported = (misses, fallbacks)
        self.diag_pub.publish(diagnostic_array(self.get_clock().now().to_msg(), self.get_name(), level, text,
                                               values, hardware_id=self.params.get("port")))


main = main_for(DirectLoopNode)
