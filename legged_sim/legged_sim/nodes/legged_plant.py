"""``legged_plant``: the MuJoCo RMLeg quadruped or biped under the tail's base wrench (lifecycle).

Takes /tail/base_wrench (geometry_msgs/WrenchStamped, the load the tail puts on its base, tail
frame: from ``tail_plant``, the emulated hardware or the load cell), applies it at the tail
mount (:mod:`legged_sim.plant`), and publishes /body/state (nav_msgs/Odometry) after every plant
step and /diagnostics once a second (steps, wrenches, contacts per foot).

Time.  ``lockstep: false``: a wall-clock timer steps the plant every ``plant_period`` with the
latest wrench held (a tail on its own clock: hardware), or, with ``step_per_wrench: true``, one
step per wrench as below (a simulated tail in real time: both simulations stay in step when the
machine cannot keep the period; the wrench queue then holds ``qos.LOCKSTEP_DEPTH`` messages, so a
burst is stepped through, not dropped); best-effort QoS.  ``lockstep: true`` (reliable QoS): the plant
advances on each wrench message through every step that starts by the message's stamp (the
tail plant, which owns /clock, publishes one per step: exactly one step each; the load-cell
driver one per 2.5 ms sample: two or three), with that wrench held, stamps /body/state with the
end of each step, and counts a message not newer than the last one as late and drops it, so a
lockstep scenario is deterministic.  ``start_time`` (lockstep): the robot's t = 0 is that stamp
(a tail that first bends in; earlier wrenches are held, not stepped).  ``duration`` > 0 stops the node
cleanly after that simulated time.
"""
from __future__ import annotations

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import WrenchStamped
from nav_msgs.msg import Odometry
from rclpy.lifecycle import TransitionCallbackReturn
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
from tail_dynamics.params import ParameterError

from tail_control import converters as cv

from .. import scenarios
from ..converters import body_state_to_odometry, tail_wrench_from_msg
from ..plant import LeggedPlant, RollDisturbance
from ..tail_coupling import HeldWrench

ROBOTS = {"quadruped": ("r3rt", 3), "biped": ("usrt", 12)}
SETTINGS = {
    "robot": Setting("quadruped", "RMLeg robot (quadruped carries the R3RT, biped the USRT)",
                     choices=tuple(ROBOTS)),
    "gait": Setting("stand", "leg motion (legged_sim.scenarios.gait): stand, trot or trot_hop (quadruped), lift "
                             "or hop (biped)", choices=tuple(scenarios.GAITS)),
    "lockstep": Setting(False, "one plant step per /tail/base_wrench message (the tail plant owns /clock)"),
    "step_per_wrench": Setting(False, "real time: one plant step per wrench message, not a wall-clock timer"),
    "start_time": Setting(0.0, "stepping per wrench: stamp [s] of the robot's t = 0 (earlier wrenches are held, "
                          "not stepped)", low=0.0, high=1e6),
    "plant_period": Setting(0.001, "plant step [s]", low=1e-4, high=0.01),
    "control_period": Setting(0.002, "period of the tail's control loop [s] (wrench QoS deadline)", low=1e-4,
                              high=1.0),
    "tail_state": Setting([0.0], "tail configuration the rigid-body proxy stands for [rad] "
                                 "(R3RT 3, USRT 12 values; [0.0]: straight)"),
    "disturbance_moment": Setting(0.0, "roll moment M_delta [N m] (section 8.3)", low=-1000.0, high=1000.0),
    "disturbance_start": Setting(1.5, "start of M_delta [s]", low=0.0, high=1e6),
    "disturbance_duration": Setting(0.2, "duration of M_delta [s]", low=0.0, high=1e6),
    "duration": Setting(0.0, "simulated seconds to run, then stop (0: until stopped)", low=0.0, high=1e6),
}


class LeggedPlantNode(SteppedPlant):
    """ROS side of :class:`legged_sim.plant.LeggedPlant` with a live tail wrench."""

    def __init__(self, **kwargs):
        super().__init__("legged_plant", **kwargs)
        self.params = NodeParameters(self)
        self.params.declare_settings(LIFECYCLE_SETTINGS)
        self.params.declare_settings(SETTINGS)
        self.p = {k: self.params.get(k) for k in SETTINGS}
        self.tail, n = ROBOTS[self.p["robot"]]
        q = np.array(self.p["tail_state"], dtype=float)
        if q.shape == (1,) and q[0] == 0.0:
            q = np.zeros(n)
        if q.shape != (n,) or not np.all(np.isfinite(q)):
            raise ParameterError(f"node '{self.get_name()}': parameter 'tail_state' must hold {n} finite values "
                                 f"for the {self.tail}, got {self.p['tail_state']}")
        if self.p["robot"] not in scenarios.GAITS[self.p["gait"]]:
            raise ParameterError(f"node '{self.get_name()}': parameter 'gait' {self.p['gait']!r} does not fit the "
                                 f"{self.p['robot']}")
        self.q_tail = q
        self._entities = []
        self.stepping = False

    def on_configure(self, state) -> TransitionCallbackReturn:
        p = self.p
        lm = (scenarios.quadruped if self.tail == "r3rt" else scenarios.biped)(tuple(self.q_tail))
        reference = scenarios.proxy_wrench(self.tail, self.q_tail)
        lm.mj.opt.timestep = p["plant_period"]
        gait = scenarios.gait(p["gait"], p["robot"])
        disturbance = (RollDisturbance(p["disturbance_moment"], p["disturbance_start"], p["disturbance_duration"])
                       if p["disturbance_moment"] != 0.0 else None)
        self.source = HeldWrench(reference)
        self.plant = LeggedPlant(lm, gait, self.source, disturbance)
        self.dt_ns = round(p["plant_period"] * 1e9)
        self.end_step = round(p["duration"] / p["plant_period"]) if p["duration"] > 0 else None
        self.k, self.last_stamp_ns = 0, -1
        self.start_ns = round(p["start_time"] * 1e9)
        self.wrenches = self.late = self.bad = 0
        lock = p["lockstep"]
        self.per_wrench = lock or p["step_per_wrench"]
        self.state_pub = self.create_lifecycle_publisher(Odometry, "/body/state", qos.sensor(p["control_period"], lock))
        self.diag_pub = self.create_publisher(DiagnosticArray, "/diagnostics", qos.STATUS)
        wrench_qos = qos.sensor(p["control_period"], lock)
        if self.per_wrench:      # every wrench is a step: queue a real-time burst instead of keeping the last
            wrench_qos.depth = qos.LOCKSTEP_DEPTH
        self.wrench_sub = self.create_subscription(WrenchStamped, "/tail/base_wrench", self.on_wrench, wrench_qos)
        self._entities = [self.wrench_sub, self.create_timer(1.0, self.report)]
        self.get_logger().info(f"configured: {p['robot']} ({p['gait']}) at {1 / p['plant_period']:.0f} Hz"
                               f"{' (lockstep)' if lock else ''}")
        freeze_long_lived()      # built and warm: no full collector pass over it in the loops
        return TransitionCallbackReturn.SUCCESS

    def on_activate(self, state) -> TransitionCallbackReturn:
        ret = super().on_activate(state)
        self.stepping = True
        if not self.per_wrench:
            self._entities.append(self.create_timer(self.p["plant_period"], self._realtime_step))
        return ret

    def _step(self, stamp) -> None:
        self.plant.step()
        self.k += 1
        self.state_pub.publish(body_state_to_odometry(self.plant.state(), stamp))
        if self.end_step is not None and self.k >= self.end_step:
            self.stepping = False
            self.get_logger().info(f"duration reached at step {self.k}; stopping")
            request_stop()

    def _realtime_step(self) -> None:
        if self.stepping:
            self._step(self.get_clock().now().to_msg())

    def on_wrench(self, msg: WrenchStamped) -> None:
        try:
            self.source.set(tail_wrench_from_msg(msg))
        except ValueError as exc:
            self.bad += 1
            self.get_logger().warning(f"wrench dropped: {exc}", throttle_duration_sec=1.0)
            return
        self.wrenches += 1
        if not (self.per_wrench and self.stepping):
            return
        ns = cv.stamp_to_ns(msg.header.stamp)
        if ns <= self.last_stamp_ns:
            self.late += 1
            return
        self.last_stamp_ns = ns
        if not self.p["lockstep"]:      # real time (wall stamps): one step per wrench of the simulated tail
            self._step(cv.ns_to_stamp(ns + self.dt_ns))
            return
        while self.stepping and self.k * self.dt_ns <= ns - self.start_ns:   # the steps starting by this stamp
            self._step(cv.ns_to_stamp(self.start_ns + (self.k + 1) * self.dt_ns))

    def report(self) -> None:
        contacts = self.plant.contacts()
        level = WARN if (self.bad or self.late) else OK
        self.diag_pub.publish(diagnostic_array(
            self.get_clock().now().to_msg(), self.get_name(), level, "ok" if level == OK else "late or bad wrenches",
            {"step": self.k, "wrenches": self.wrenches, "late_wrenches": self.late, "bad_wrenches": self.bad,
             "toes_in_contact": " ".join(str(int(c)) for c in contacts)}))


main = main_for(LeggedPlantNode)
