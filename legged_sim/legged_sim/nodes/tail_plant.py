"""``tail_plant``: the tail model stepped in time, for runs without the emulated hardware (lifecycle).

Publishes per plant step k (period ``plant_period``, 1 kHz by default): the raw
sensor frame of the true state through the library's sensor model
(/tail/sensors/raw, the same types the teensy_driver publishes), the load the
tail puts on its base over the step (/tail/base_wrench, see :mod:`tail_control.converters`;
published once the step is taken),
the true state (/tail/true_joint_states, simulation only), and, every
``marker_period``, the links as a MarkerArray (/tail/markers).  It takes
/tail/actuator_command (cable tensions; R3RT: tau, T_1, T_2), held over the
steps until the next one (zero-order hold).  Before the first command it
holds the tail's rest command (USRT: all cables at T_min; R3RT: gravity hold).

Dynamics: ``tail_control.closed_loop``'s plants (USRT: the model's
``plant_step``, implicit in the stiff loads; R3RT: RK4 of Eq. 6.4).

Time.  ``lockstep: false`` (real time): a wall-clock timer steps the plant,
stamps are the node's clock.  ``lockstep: true``: the plant publishes /clock
(rosgraph_msgs/Clock) = k * plant_period before step k's messages, stamps them
with exactly that time, and on every control step (k a multiple of
``control_period / plant_period``) waits for the command stamped with step
k's stamp before stepping on; every other node runs on ``use_sim_time``.  A
command that does not come within ``step_timeout`` (wall seconds) is counted,
logged and reported on /diagnostics, and the plant steps on with the held
command.  ``duration`` > 0 ends the scenario: once the messages of the step at that
simulated time are out (step N = duration / plant_period; it is not stepped past) and, in
lockstep on a control step, its command has come (so everything the graph computes for the
last step is published before the scenario ends), the node stops itself cleanly (exit code 0).
A run of N steps therefore publishes N + 1 frames, joint states and /clock ticks, N base
wrenches, and N / ratio + 1 control samples.  Activation in lockstep waits until the raw
frames have ``wait_for_subscribers`` readers and the recorder reads every topic of
``wait_for_recorder`` (a composed graph starts itself: nothing published before the recorder
listens is lost).
"""
from __future__ import annotations

import time

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import WrenchStamped
from rclpy.lifecycle import TransitionCallbackReturn
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from tail_control.closed_loop import R3rtPlant, UsrtPlant, r3rt_sensing, usrt_sensing
from tail_control.control.r3rt import gravity_hold
from tail_control.estimation.estimate import EstimateFlag, StateEstimate
from legged_sim.nodes.plant_lifecycle import SteppedPlant
from tail_control.node_support import (
    freeze_long_lived,
    LIFECYCLE_SETTINGS,
    NodeParameters,
    Setting,
    diagnostic_array,
    main_for,
    qos,
    request_stop,
)
from tail_control.node_support.diagnostics import OK, WARN
from tail_control.node_support.timing import steps_per_period
from tail_control.nodes.common import (
    GRAPH_CONTROL_PERIOD,
    PLANT_PERIOD,
    declare_sensors,
    declare_tail,
    load_model,
    sensor_parameters,
    usrt_geometry,
)
from tail_dynamics.params import ParameterError
from visualization_msgs.msg import MarkerArray

from tail_control import converters as cv
from tail_dynamics import r3rt, usrt
from tail_msgs.msg import ActuatorCommand

SETTINGS = {
    "lockstep": Setting(False, "simulated time on /clock, waiting for each control step's command"),
    "plant_period": Setting(PLANT_PERIOD, "plant step [s]", low=1e-5, high=0.1),
    "control_period": Setting(GRAPH_CONTROL_PERIOD, "inner-loop period [s] (a whole multiple of plant_period)",
                              low=1e-5, high=1.0),
    "step_timeout": Setting(1.0, "lockstep: wall seconds to wait for a command before stepping on", low=1e-3,
                            high=600.0),
    "duration": Setting(0.0, "simulated seconds to run, then stop (0: until stopped)", low=0.0, high=1e6),
    "sensor_noise": Setting(True, "add the sensor models' Gaussian noise"),
    "seed": Setting(1, "noise seed (a run is reproducible)", low=0, high=2**31 - 1),
    "initial_state": Setting([0.0], "initial q [rad] (R3RT 3, USRT 12 values; [0.0]: straight tail)"),
    "marker_period": Setting(0.02, "simulated seconds between /tail/markers", low=1e-3, high=10.0),
    "substeps": Setting(1, "integration sub-steps per plant step", low=1, high=100),
    "wait_for_subscribers": Setting(1, "lockstep: readers of /tail/sensors/raw needed before stepping",
                                    low=0, high=100),
    "wait_for_recorder": Setting([""], "lockstep: topics the node named 'recorder' must read before stepping "
                                       "(['']: none)"),
}


class TailPlant(SteppedPlant):
    """Simulated tail: state, held command, sensor model, base wrench."""

    def __init__(self, **kwargs):
        super().__init__("tail_plant", **kwargs)
        self.params = NodeParameters(self)
        self.params.declare_settings(LIFECYCLE_SETTINGS)
        self.tail = declare_tail(self.params)
        declare_sensors(self.params, self.tail)
        self.params.declare_settings(SETTINGS)
        self.p = {k: self.params.get(k) for k in SETTINGS}
        self.n = 3 if self.tail == "r3rt" else 12
        q0 = np.array(self.p["initial_state"], dtype=float)
        if q0.shape == (1,) and q0[0] == 0.0:
            q0 = np.zeros(self.n)
        if q0.shape != (self.n,) or not np.all(np.isfinite(q0)):
            raise ParameterError(f"node '{self.get_name()}': parameter 'initial_state' must hold {self.n} finite "
                                 f"values for the {self.tail}, got {self.p['initial_state']}")
        self.q0 = q0
        try:
            self.ratio = steps_per_period(self.p["control_period"], self.p["plant_period"])
        except ValueError as exc:
            raise ParameterError(f"node '{self.get_name()}': parameter 'control_period': {exc}") from exc
        self._entities = []
        self.stepping = False

    # --- lifecycle -------------------------------------------------------------------------------
    def on_configure(self, state) -> TransitionCallbackReturn:
        p = self.p
        self.model = load_model(self.params)
        sensors = sensor_parameters(self.params, self.tail)
        rng = np.random.default_rng(p["seed"]) if p["sensor_noise"] else None
        if self.tail == "usrt":
            geometry = usrt_geometry(self.model, sensors)
            def sensing(noise):
                return usrt_sensing(self.model, geometry, sensors, noise)
            self.plant = UsrtPlant(self.model, self.q0, substeps=p["substeps"])
        else:
            def sensing(noise):
                return r3rt_sensing(sensors, noise)
            self.plant = R3rtPlant(self.model, self.q0, substeps=p["substeps"])
        self.sensing = sensing(rng)
        self.u = self.rest_command(self.q0)
        self._warm(sensing(None))   # noise-free: the warm-up draws nothing from the run's noise
        self.dt_ns = round(p["plant_period"] * 1e9)
        self.marker_every = max(1, round(p["marker_period"] / p["plant_period"]))
        self.end_step = round(p["duration"] / p["plant_period"]) if p["duration"] > 0 else None
        lock, period = p["lockstep"], p["control_period"]
        self.frame_pub = self.create_lifecycle_publisher(cv.FRAME_TYPES[self.tail], "/tail/sensors/raw",
                                                         qos.sensor(period, lock))
        self.wrench_pub = self.create_lifecycle_publisher(WrenchStamped, "/tail/base_wrench",
                                                          qos.sensor(period, lock))
        self.truth_pub = self.create_lifecycle_publisher(JointState, "/tail/true_joint_states",
                                                         qos.sensor(period, lock))
        self.marker_pub = self.create_lifecycle_publisher(MarkerArray, "/tail/markers", qos.STATUS)
        self.clock_pub = self.create_publisher(Clock, "/clock", qos.CLOCK) if lock else None
        self.diag_pub = self.create_publisher(DiagnosticArray, "/diagnostics", qos.STATUS)
        self.cmd_sub = self.create_subscription(ActuatorCommand, "/tail/actuator_command", self.on_command,
                                                qos.command(period, lock))
        self._entities = [self.cmd_sub, self.create_timer(1.0, self.report)]
        self.k = 0
        self.waiting = None           # lockstep: (stamp_ns, wall time) of the control step awaiting its command
        self.timeouts = self.late_commands = self.bad_commands = self.commands = 0
        self.window_timeouts = 0
        self.get_logger().info(f"configured: {self.tail} plant at {1 / p['plant_period']:.0f} Hz, control every "
                               f"{self.ratio} steps{' (lockstep)' if lock else ''}")
        freeze_long_lived()      # built and warm: no full collector pass over it in the loops
        return TransitionCallbackReturn.SUCCESS

    def _warm(self, sensing):
        """Compile the plant, sensor-model and wrench kernels before the first step (``sensing``: a
        noise-free copy of the node's, so that frame 0 takes the seed's first noise sample)."""
        zero = np.zeros(self.n)
        warm = (UsrtPlant if self.tail == "usrt" else R3rtPlant)(self.model, self.q0)
        warm.step(self.u, self.p["plant_period"])
        sensing.measure(0.0, 0, zero, zero)
        self.wrench_on_tail(self.q0, zero, self.u)
        cv.link_points(self.model, self.q0)

    def on_activate(self, state) -> TransitionCallbackReturn:
        ret = super().on_activate(state)
        self.stepping = True
        if self.p["lockstep"]:
            self._entities.append(self.create_timer(0.01, self._lockstep_watch))
        else:
            self._entities.append(self.create_timer(self.p["plant_period"], self._realtime_step))
        return ret

    # --- model -----------------------------------------------------------------------------------
    def rest_command(self, q) -> np.ndarray:
        """USRT: every cable at T_min; R3RT: gravity hold at q."""
        if self.tail == "usrt":
            return np.full(6, float(self.model.T_min))
        return gravity_hold(self.model, q)

    def wrench_on_tail(self, q, qd, u, qdd=None) -> np.ndarray:
        """[F; M] the mount applies on the tail, tail frame, about its origin (Eqs. 6.33-6.35, 6.90-6.91).

        USRT: at the acceleration ``qdd`` when given (the step's mean acceleration), else the model's."""
        if self.tail == "r3rt":
            _, f, m = r3rt.forward_dynamics_and_base_wrench(self.model, q, qd, u)
            return np.concatenate([f, m])
        if qdd is None:
            qdd, _ = usrt.plant_acceleration(self.model, q, qd, tensions=u)
        w = usrt.base_wrench(self.model, q, qd, qdd)          # load-cell frame (Eq. 6.89)
        return np.concatenate([usrt.R_LC_T.T @ w[:3], usrt.R_LC_T.T @ w[3:]])

    # --- stepping --------------------------------------------------------------------------------
    def _publish_step(self, stamp) -> None:
        """Messages of the current state (step self.k) with ``stamp``."""
        q, qd = self.plant.q, self.plant.qd
        frame = self.sensing.measure(cv.stamp_to_seconds(stamp), self.k, q, qd)
        msg = cv.FRAME_TO_MSG[self.tail](frame)
        msg.header.stamp = stamp
        self.frame_pub.publish(msg)
        ok = np.ones(self.n, dtype=bool)
        truth = StateEstimate(0.0, q, qd, ok, ok, EstimateFlag.NONE)
        self.truth_pub.publish(cv.estimate_to_joint_state(truth, self.tail, stamp))
        self.stamp = stamp
        if self.k % self.marker_every == 0:
            self.marker_pub.publish(cv.link_markers(cv.link_points(self.model, q), self.tail, stamp))

    def _advance(self) -> None:
        """Step the plant under the held command; publish the base wrench of the step just taken.

        The USRT wrench uses the step's mean acceleration (qd_k+1 - qd_k) / dt, the one the
        implicit step applied (one model evaluation fewer per step); the R3RT's comes with its
        forward dynamics at the step's start."""
        q, qd, dt = self.plant.q, self.plant.qd, self.p["plant_period"]
        self.plant.step(self.u, dt)
        qdd = (self.plant.qd - qd) / dt if self.tail == "usrt" else None
        self.wrench_pub.publish(cv.base_wrench_to_msg(self.wrench_on_tail(q, qd, self.u, qdd), self.tail,
                                                      self.stamp))
        self.k += 1

    def _realtime_step(self) -> None:
        if not self.stepping:
            return
        self._publish_step(self.get_clock().now().to_msg())
        if self.end_step is not None and self.k >= self.end_step:
            self._finish()
            return
        self._advance()

    def _lockstep_run(self) -> None:
        """Publish steps until one awaits its command (or the run ends)."""
        while self.stepping:
            stamp = cv.ns_to_stamp(self.k * self.dt_ns)
            self.clock_pub.publish(Clock(clock=stamp))
            self._publish_step(stamp)
            if self.k % self.ratio == 0:     # the last step's command too: the graph's answer to it is complete
                self.waiting = (self.k * self.dt_ns, time.monotonic())
                return
            if self._at_end():
                return
            self._advance()

    def _at_end(self) -> bool:
        """Stop (and True) once the step at ``duration`` is out."""
        if self.end_step is not None and self.k >= self.end_step:
            self._finish()
            return True
        return False

    def _answered(self) -> None:
        """The awaited command came (or timed out): step on, unless this was the last step."""
        self.waiting = None
        if self._at_end():
            return
        self._advance()
        self._lockstep_run()

    def _lockstep_watch(self) -> None:
        """Start once readers are there; afterwards report and step past commands that time out."""
        if not self.stepping:
            return
        if self.waiting is None and self.k == 0:
            if self.frame_pub.get_subscription_count() >= self.p["wait_for_subscribers"] and self._recorder_ready():
                self._lockstep_run()
            return
        if self.waiting is not None and time.monotonic() - self.waiting[1] > self.p["step_timeout"]:
            self.timeouts += 1
            self.window_timeouts += 1
            self.get_logger().warning(f"step {self.k}: no command within {self.p['step_timeout']} s; "
                                      f"stepping on with the held command ({self.timeouts} timeouts)")
            self._answered()

    def _recorder_ready(self) -> bool:
        """Every topic of ``wait_for_recorder`` has the recorder among its readers."""
        return all(any(i.node_name == "recorder" for i in self.get_subscriptions_info_by_topic(t))
                   for t in self.p["wait_for_recorder"] if t)

    def on_command(self, msg: ActuatorCommand) -> None:
        try:
            u = cv.command_values(msg, self.tail)
        except ValueError as exc:
            self.bad_commands += 1
            self.get_logger().warning(f"command dropped: {exc}", throttle_duration_sec=1.0)
            return
        self.commands += 1
        if not self.p["lockstep"]:
            self.u = u
            return
        if self.waiting is None or cv.stamp_to_ns(msg.header.stamp) != self.waiting[0]:
            self.late_commands += 1          # answers a step already passed (after a timeout) or a safe command
            return
        self.u = u
        self._answered()

    def _finish(self) -> None:
        self.stepping = False
        self.get_logger().info(f"duration reached at step {self.k} "
                               f"(t = {self.k * self.p['plant_period']:.3f} s); stopping")
        request_stop()

    def report(self) -> None:
        level = WARN if (self.window_timeouts or self.bad_commands) else OK
        self.diag_pub.publish(diagnostic_array(
            self.get_clock().now().to_msg(), self.get_name(), level,
            "command timeouts" if self.window_timeouts else "ok",
            {"step": self.k, "commands": self.commands, "timeouts": self.timeouts,
             "late_commands": self.late_commands, "bad_commands": self.bad_commands}))
        self.window_timeouts = 0


main = main_for(TailPlant)
