"""``inner_loop``: joint state + reference -> /tail/actuator_command + /tail/controller_status (lifecycle).

Lifecycle (NODES.md): ``on_configure`` loads the tail model, builds the
library's controller (R3RT Eq. 7.34, USRT Eqs. 7.36-7.45), compiles every
numba kernel on a warm-up step (then starts from a fresh controller) and makes
the publishers and subscriptions; ``on_activate`` lets commands out;
``on_deactivate`` puts out the safe command first (USRT: every cable at T_min;
R3RT: gravity hold at the last estimate), then stops; ``on_cleanup`` frees
everything, ``on_shutdown`` all but the publishers (the runner first waits
until reliable readers acknowledged the safe command).

Each control step (the joint states it acts on, :mod:`..node_support.timing`):
the joint state becomes a StateEstimate (NaN = invalid, held like the
estimator does), the reference is the one with the sample's stamp (lockstep)
or the newest one advanced to the sample's time with its rates (real time),
and ``controller.step`` gives the command, published with the sample's stamp
(so the plant and the latency measure know which sample it answers) together
with a ControllerStatus.  Until a first reference exists the safe command goes out
(real time; in lockstep with ``safe_until_reference``, for a driver that must be fed before the
outer loop starts; else a lockstep sample waits for the reference of its stamp).

The joint-state subscription requests a deadline of ``DEADLINE_PERIODS``
control periods (real time): when the stream stops, DDS raises
*requested deadline missed*, the safe command goes out at once (and again on
every further miss) with a ControllerStatus ESTIMATE_INVALID (stamped with the
node's clock, tracking error NaN: there is no estimate) and an ERROR goes to
/diagnostics (at most every ``MISS_REPORT_PERIOD``); control resumes with the
next joint state.
``/diagnostics`` (1 Hz): steps, fallbacks per status, deadline misses, worst
compute time.

Parameters: the tail's control schema of control.yaml (``K0``, ``K1`` live) and its control-law
switches (``law``, ``integral_action``, ``friction_feedforward``; read-only), see
:func:`.common.declare_control`.
"""
from __future__ import annotations

import math
import time

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.event_handler import SubscriptionEventCallbacks
from rclpy.lifecycle import LifecycleNode, TransitionCallbackReturn
from sensor_msgs.msg import JointState
from tail_dynamics.params import ParameterError

from tail_msgs.msg import ActuatorCommand, ControllerStatus, TailReference

from .. import converters as cv
from ..control.common import (
    NAME_OF_STATUS,
    NO_CABLE_SET,
    STATUS_ESTIMATE_INVALID,
    STATUS_OK,
    ControlOutput,
    Reference,
)
from ..control.r3rt import R3rtController
from ..control.safe import safe_command
from ..control.usrt import UsrtController
from ..estimation.estimate import EstimateFlag, LastGoodHold, StateEstimate
from ..node_support import (
    freeze_long_lived,
    LIFECYCLE_SETTINGS,
    NodeParameters,
    Setting,
    diagnostic_array,
    main_for,
    qos,
)
from ..node_support.diagnostics import ERROR, OK, WARN
from ..node_support.timing import acts_on
from .common import (
    PLANT_PERIOD,
    control_parameters,
    declare_control,
    declare_tail,
    load_model,
    set_live_gains,
)

SETTINGS = {
    "sample_period": Setting(PLANT_PERIOD, "sensor sample period [s] (decimation tolerance)", low=1e-6, high=1.0),
    "safe_until_reference": Setting(False, "lockstep: answer samples with the safe command until a first "
                                    "reference arrives (else a sample waits for its reference)"),
    "reference_timeout": Setting(0.1, "real time: a reference older than this [s] is not used (safe command)",
                                 low=1e-3, high=10.0),
    "actuator_mass": Setting([0.0], "the motor rotors' inertia on the law's coordinates, in its mass matrix: "
                             "USRT 6 values [kg] (per cable), R3RT 3 values [kg m^2] (per state coordinate) "
                             "(tail_drivers.transmission.reflected_inertia; graph.py sets it through the emulated "
                             "hardware); [0.0]: none (the tail_plant, driven by its inputs directly)"),
}
MISS_REPORT_PERIOD = 0.5   # s: a stream that keeps missing its deadline is reported at most this often


class InnerLoop(LifecycleNode):
    """Thin lifecycle shell around R3rtController / UsrtController."""

    def __init__(self, **kwargs):
        super().__init__("inner_loop", **kwargs)
        self.params = NodeParameters(self)
        self.params.declare_settings(LIFECYCLE_SETTINGS)
        self.tail = declare_tail(self.params)
        declare_control(self.params, self.tail)
        self.params.declare_settings(SETTINGS)
        self.control = control_parameters(self.params, self.tail)      # checked now: bad values stop the start
        self.actuator_mass = self._actuator_mass()
        self.params.on_change(self._gains_changed)
        self.lockstep = bool(self.get_parameter("use_sim_time").value)
        # lockstep: the EventsExecutor (node_support.runner); real time: the SingleThreadedExecutor, because
        # once in five real-time runs through the emulated hardware (load 26-35) the inner loop on the
        # EventsExecutor, with its missed-deadline event handler, did not end within 15 s of SIGTERM
        self.preferred_executor = "events" if self.lockstep else "single"
        self.controller = None
        self._entities = []
        self.active = False

    # --- lifecycle -------------------------------------------------------------------------------
    def on_configure(self, state) -> TransitionCallbackReturn:
        self.model = load_model(self.params)
        self.control = control_parameters(self.params, self.tail)
        n = 3 if self.tail == "r3rt" else 12
        self.n = n
        warm = self._new_controller()
        ok = np.ones(n, dtype=bool)
        warm.step(StateEstimate(0.0, np.zeros(n), np.zeros(n), ok, ok, EstimateFlag.NONE),
                  Reference(np.zeros(3 if n == 3 else 4), np.zeros(3 if n == 3 else 4), np.zeros(3 if n == 3 else 4)))
        self.controller = self._new_controller()
        self.hold = LastGoodHold(n)
        period = self.control.control_period
        self.period_ns = round(period * 1e9)
        self.sample_ns = round(self.params.get("sample_period") * 1e9)
        self.ref_timeout_ns = round(self.params.get("reference_timeout") * 1e9)
        self.cmd_pub = self.create_lifecycle_publisher(ActuatorCommand, "/tail/actuator_command",
                                                       qos.command(period, self.lockstep))
        self.status_pub = self.create_lifecycle_publisher(ControllerStatus, "/tail/controller_status", qos.STATUS)
        self.diag_pub = self.create_publisher(DiagnosticArray, "/diagnostics", qos.STATUS)
        events = SubscriptionEventCallbacks(deadline=self._deadline_missed) if not self.lockstep else None
        self._entities = [
            self.create_subscription(JointState, "/tail/joint_states", self.on_joint_state,
                                     qos.sensor(period, self.lockstep), event_callbacks=events),
            self.create_subscription(TailReference, "/tail/reference", self.on_reference, qos.REFERENCE),
            self.create_timer(1.0, self.report),
        ]
        self.refs: dict[int, Reference] = {}     # lockstep: reference by stamp
        self.pending: dict[int, JointState] = {}  # lockstep: samples waiting for their reference
        self.latest_ref = None                   # real time: (stamp_ns, Reference)
        self.referenced = False                  # a reference has arrived
        self.feed_early = self.params.get("safe_until_reference")
        self.last_ns = None
        self.last_stamp = None
        self.counts = {name: 0 for name in NAME_OF_STATUS.values()}
        self.steps = self.deadline_misses = self.bad_messages = 0
        self.window = {"misses": 0, "fallbacks": 0}
        self.worst_compute = 0.0
        self._last_miss_report = -MISS_REPORT_PERIOD
        self.get_logger().info(f"configured: {self.tail} inner loop at {1 / period:.0f} Hz"
                               f"{' (lockstep)' if self.lockstep else ''}, kernels compiled")
        freeze_long_lived()      # built and warm: no full collector pass over it in the loops
        return TransitionCallbackReturn.SUCCESS

    def on_activate(self, state) -> TransitionCallbackReturn:
        self.active = True
        return super().on_activate(state)

    def on_deactivate(self, state) -> TransitionCallbackReturn:
        self.publish_safe(self.last_stamp)
        self.active = False
        return super().on_deactivate(state)

    def on_cleanup(self, state) -> TransitionCallbackReturn:
        self._free()
        return TransitionCallbackReturn.SUCCESS

    def on_shutdown(self, state) -> TransitionCallbackReturn:
        if self.active:
            self.publish_safe(self.last_stamp)
            self.active = False
        self._free(publishers=False)   # they go with the node, after the runner saw the safe command acknowledged
        return TransitionCallbackReturn.SUCCESS

    def _free(self, publishers: bool = True):
        for e in self._entities:
            e.destroy()
        self._entities = []
        for name in ("cmd_pub", "status_pub", "diag_pub") if publishers else ():
            pub = getattr(self, name, None)
            if pub is not None:
                self.destroy_publisher(pub)
                setattr(self, name, None)

    # --- control -------------------------------------------------------------------------------
    def _new_controller(self):
        if self.tail == "usrt":
            return UsrtController(self.model, self.control, self.actuator_mass)
        return R3rtController(self.model, self.control, self.actuator_mass)

    def _actuator_mass(self):
        """``actuator_mass`` checked: None for [0.0], else the tail's 6 (USRT) or 3 (R3RT) finite values >= 0
        (ParameterError)."""
        value = [float(v) for v in self.params.get("actuator_mass")]
        if value == [0.0]:
            return None
        n, unit = (6, "kg") if self.tail == "usrt" else (3, "kg m^2")
        if len(value) != n or not all(math.isfinite(v) and v >= 0 for v in value):
            raise ParameterError(f"node '{self.get_name()}': parameter 'actuator_mass' must be [0.0] or, for the "
                                 f"{self.tail}, {n} finite values >= 0 [{unit}]; got {value}")
        return np.array(value)

    def _gains_changed(self, changed: dict) -> None:
        set_live_gains(self.controller, changed)

    def safe_command(self) -> np.ndarray:
        """The tail's safe command (control.safe) at the held estimate."""
        return safe_command(self.tail, self.model, self.hold.q)

    def publish_safe(self, stamp) -> None:
        if self.controller is None or self.cmd_pub is None:
            return
        stamp = stamp if stamp is not None else self.get_clock().now().to_msg()
        self.cmd_pub.publish(cv.command_to_msg(self.safe_command(), self.tail, stamp))

    def on_reference(self, msg: TailReference) -> None:
        try:
            ref = cv.reference_from_msg(msg, self.tail)
        except ValueError as exc:
            self.bad_messages += 1
            self.get_logger().warning(f"reference dropped: {exc}", throttle_duration_sec=1.0)
            return
        stamp = cv.stamp_to_ns(msg.header.stamp)
        self.referenced = True
        if self.lockstep:
            self.refs[stamp] = ref
            if stamp in self.pending:
                self._step(self.pending.pop(stamp), ref)
        else:
            self.latest_ref = (stamp, ref)

    def on_joint_state(self, msg: JointState) -> None:
        if not self.active:
            return
        stamp = cv.stamp_to_ns(msg.header.stamp)
        if not acts_on(stamp, self.last_ns, self.period_ns, self.lockstep, self.sample_ns):
            return
        self.last_ns = stamp
        if self.lockstep:
            ref = self.refs.pop(stamp, None)
            for old in [s for s in self.refs if s < stamp]:
                del self.refs[old]
            if ref is None and not self.referenced and self.feed_early:   # no outer loop yet: feed, safely
                self._safe_answer(msg)
                return
            if ref is None:
                self.pending[stamp] = msg
                return
            self._step(msg, ref)
            return
        if self.latest_ref is None or stamp - self.latest_ref[0] > self.ref_timeout_ns:
            self._safe_answer(msg)
            return
        age = (stamp - self.latest_ref[0]) * 1e-9
        r = self.latest_ref[1]
        self._step(msg, Reference(r.position + r.velocity * age + 0.5 * r.acceleration * age * age,
                                  r.velocity + r.acceleration * age, r.acceleration))

    def _safe_answer(self, msg: JointState) -> None:
        """Answer a sample without a usable reference with the safe command at its estimate.

        The sample's valid coordinates enter the held estimate first, so the R3RT's gravity hold is
        taken where the tail is (not at the straight pose a tail sagging before power-on has left).
        """
        try:
            cv.joint_state_to_estimate(msg, self.tail, self.hold)
        except ValueError as exc:
            self.bad_messages += 1
            self.get_logger().warning(f"joint state dropped: {exc}", throttle_duration_sec=1.0)
        self.last_stamp = msg.header.stamp
        self.publish_safe(msg.header.stamp)

    def _step(self, msg: JointState, ref: Reference) -> None:
        try:
            est = cv.joint_state_to_estimate(msg, self.tail, self.hold)
        except ValueError as exc:
            self.bad_messages += 1
            self.get_logger().warning(f"joint state dropped: {exc}", throttle_duration_sec=1.0)
            return
        t0 = time.perf_counter()
        out = self.controller.step(est, ref)
        elapsed = time.perf_counter() - t0
        self.last_stamp = msg.header.stamp
        self.cmd_pub.publish(cv.command_to_msg(out.u, self.tail, msg.header.stamp))
        self.status_pub.publish(cv.status_to_msg(out, self.tail, msg.header.stamp, elapsed))
        self.steps += 1
        self.counts[NAME_OF_STATUS[out.status]] += 1
        if out.status != STATUS_OK:
            self.window["fallbacks"] += 1
        self.worst_compute = max(self.worst_compute, elapsed)

    def _deadline_missed(self, info) -> None:
        if not self.active:
            return
        self.deadline_misses += 1
        self.window["misses"] += 1
        self.publish_safe(self.last_stamp)
        if self.status_pub is not None:       # no estimate to act on: ESTIMATE_INVALID, stamped now
            out = ControlOutput(self.safe_command(), STATUS_ESTIMATE_INVALID, NO_CABLE_SET,
                                np.full(3 if self.tail == "r3rt" else 4, np.nan))
            self.status_pub.publish(cv.status_to_msg(out, self.tail, self.get_clock().now().to_msg(), 0.0))
        now = time.monotonic()
        if now - self._last_miss_report >= MISS_REPORT_PERIOD:     # the first miss at once, then throttled
            self._last_miss_report = now
            self.diag_pub.publish(self._diagnostics(ERROR, f"joint states missed their deadline "
                                                           f"({info.total_count} in all): safe command out"))

    def _diagnostics(self, level, message):
        return diagnostic_array(self.get_clock().now().to_msg(), self.get_name(), level, message,
                                {"steps": self.steps, **self.counts, "deadline_misses": self.deadline_misses,
                                 "bad_messages": self.bad_messages,
                                 "worst_compute_time_us": round(self.worst_compute * 1e6, 1)})

    def report(self) -> None:
        level = ERROR if self.window["misses"] else (WARN if self.window["fallbacks"] else OK)
        text = {ERROR: "deadline missed", WARN: "fallbacks in the last second", OK: "ok"}[level]
        self.diag_pub.publish(self._diagnostics(level, text if self.active else "inactive"))
        self.window = {"misses": 0, "fallbacks": 0}


main = main_for(InnerLoop)
