"""The chapter 8 case studies as plain functions of their parameters (one simulation each).

Every function builds its robot, tail and behaviour, runs the plant and returns a
:class:`Record` of time series.  They take only numbers, so a sweep can ship them to Dask
workers (:mod:`.sweeps`).  Outer loops run at the inner loop's period (2 ms); the plant
and the tail model at 1 kHz (shared decisions of the team).
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace
from functools import lru_cache

import numpy as np
from tail_control.behaviours.biped_stabilization import (
    BipedStabilizer,
    rolling_reference,
)
from tail_control.behaviours.maneuvering import displacement_per_peak, maneuver
from tail_control.behaviours.roll_stabilization import (
    RollStabilizationParameters,
    RollStabilizer,
)
from tail_control.closed_loop import r3rt_sensing
from tail_control.config import load_control_parameters, load_sensor_parameters
from tail_control.control.common import Reference
from tail_control.control.r3rt import R3rtController
from tail_control.control.usrt import UsrtController
from tail_control.maneuvering import r3rt_maneuver, usrt_maneuver
from tail_control.references import hold

from tail_dynamics import r3rt, usrt

from .gaits import BipedHop, BipedLift, Hop, Stand, Trot
from .model import BIPED, QUADRUPED, build
from .plant import LeggedPlant, RollDisturbance
from .tail_body import r3rt_rigid_body, usrt_rigid_body
from .tail_coupling import R3rtTail, UsrtTail

DEG = np.pi / 180
#: Quadruped gait timing: trot from rest (stride ramp 0.5 s), the hop pushes at t = 2 s
#: (a gait-cycle boundary: 3 cycles at 1.5 Hz).
TROT_RAMP = 0.5
QUAD_HOP = {"t_start": 2.0, "push_time": 0.35, "speed_gain": 1.2}        # airborne ~0.45-0.5 s
#: Biped hop: shorter flight (0.3 s) than the quadruped's; see doc/legged.md.
BIPED_HOP = {"t_start": 0.3, "push_time": 0.5, "speed_gain": 1.2, "airborne_time": 0.3}
#: Constant-power bend times t_A..t_D after its start t_0 [s] (t_H = 2 t_D): within the flight.
QUAD_SPANS = (0.03, 0.07, 0.15, 0.20)
BIPED_SPANS = (0.02, 0.05, 0.10, 0.13)
#: Full bend of the maneuvering studies: beta_H = 15 deg per R3RT joint (90 deg segments), eta_H = 90 deg
#: per USRT segment [rad].
FULL_BEND = {"quadruped": 15 * DEG, "biped": 90 * DEG}
#: Biped lift gait: T_AE = 1 s (legs swap every 0.5 s, section 8.5), 20 mm lift, from t = 0.5 s.
BIPED_GAIT = {"lift": 0.02, "period": 1.0, "t0": 0.5}


def full_bend_peak(robot: str) -> float:
    """beta_dd_pk (eta_dd_pk) [rad/s^2] of the constant-power bend to FULL_BEND over the study's spans."""
    return FULL_BEND[robot] / displacement_per_peak(QUAD_SPANS if robot == "quadruped" else BIPED_SPANS)


def quadruped_hop() -> Hop:
    """The quadruped maneuvering hop (QUAD_HOP)."""
    return Hop(h_S=QUADRUPED.stand_height, **QUAD_HOP)


def biped_hop() -> Hop:
    """The biped maneuvering hop (BIPED_HOP)."""
    return Hop(h_S=BIPED.stand_height, **BIPED_HOP)


#: The studies' gaits by name, with the robot each is for (the legged_plant node's ``gait`` choices).
GAITS = {"stand": ("quadruped", "biped"), "trot": ("quadruped",), "trot_hop": ("quadruped",),
         "lift": ("biped",), "hop": ("biped",)}


def gait(name: str, robot: str):
    """Gait ``name`` of the studies for ``robot``: stand; trot from rest (stride ramp TROT_RAMP); trot_hop
    (the trot, then the hop of QUAD_HOP); lift (the biped lift gait of BIPED_GAIT); hop (BIPED_HOP)."""
    if robot not in GAITS.get(name, ()):
        raise ValueError(f"gait {name!r} is not for the {robot} (gaits: "
                         f"{[g for g, r in GAITS.items() if robot in r]})")
    spec = QUADRUPED if robot == "quadruped" else BIPED
    if name == "stand":
        return Stand(spec.stand_height, len(spec.legs))
    if name == "trot":
        return Trot(spec.stand_height, ramp=TROT_RAMP)
    if name == "trot_hop":
        return Trot(spec.stand_height, ramp=TROT_RAMP, hop=quadruped_hop())
    if name == "lift":
        return BipedLift(spec.stand_height, **BIPED_GAIT)
    return BipedHop(biped_hop())


@dataclass
class Record:
    """Time series of one run (row k after plant step k)."""

    t: list = field(default_factory=list)
    position: list = field(default_factory=list)
    rpy: list = field(default_factory=list)
    velocity: list = field(default_factory=list)
    contacts: list = field(default_factory=list)
    tail_q: list = field(default_factory=list)
    tail_qd: list = field(default_factory=list)      # the simulated tail's rates, inputs u and accelerations
    tail_u: list = field(default_factory=list)       # over the step (empty rows for a recorded wrench)
    tail_qdd: list = field(default_factory=list)
    wrench: list = field(default_factory=list)       # on the robot, world frame [F; M about the mount]
    tail_wrench: list = field(default_factory=list)  # the tail model's (F_T, M_T), tail frame
    qpos: list = field(default_factory=list)         # MuJoCo generalized positions (for rendering)
    kappa: list = field(default_factory=list)

    def arrays(self) -> dict:
        return {k: np.asarray(v) for k, v in self.__dict__.items()}


@lru_cache(maxsize=8)
def _r3rt_model():
    return r3rt.load_r3rt()


@lru_cache(maxsize=8)
def _usrt_model():
    return usrt.load_usrt()


@lru_cache(maxsize=4)
def _control_parameters():
    return load_control_parameters()


@lru_cache(maxsize=16)
def quadruped(q_tail: tuple, tail_mass_scale: float = 1.0):
    """Quadruped with the R3RT proxy at q_tail (balanced for the straight tail)."""
    model = _scaled_r3rt(tail_mass_scale)
    return build(QUADRUPED, r3rt_rigid_body(model, np.array(q_tail)), r3rt_rigid_body(model, np.zeros(3)))


@lru_cache(maxsize=16)
def biped(q_tail: tuple):
    """Biped with the USRT proxy (moving links) at q_tail, balanced for that configuration (the
    biped has no fore legs: its COM must sit over the feet for the tail it walks with)."""
    return build(BIPED, usrt_rigid_body(_usrt_model(), np.array(q_tail)))


@lru_cache(maxsize=16)
def _scaled_r3rt(scale: float):
    m = _r3rt_model()
    if scale == 1.0:
        return m
    return replace(m, m_0=m.m_0 * scale, m_link=m.m_link * scale, I_0=m.I_0 * scale, I_link=m.I_link * scale,
                   m_RH=m.m_RH * scale)


def proxy_wrench(tail: str, q) -> np.ndarray:
    """[F; M] (tail frame, tail-model sign) of the tail at rest at q: what the robot's rigid-body proxy
    carries, the reference of a live or recorded wrench (R3RT Eq. 6.33-6.35, USRT Eq. 6.89 at qd = qdd = 0)."""
    q = np.asarray(q, dtype=float)
    if tail == "r3rt":
        return np.concatenate(r3rt.static_base_wrench(_r3rt_model(), q))
    z = np.zeros(12)
    w = usrt.base_wrench(_usrt_model(), q, z, z)
    return np.concatenate([usrt.R_LC_T.T @ w[:3], usrt.R_LC_T.T @ w[3:]])


#: How the R3RT controller of :func:`r3rt_tail` sees the tail: the true state, or the sensor model
#: (quantized encoders, ESCON speed voltages) and estimator of the graph's tail_plant and
#: state_estimator, without or with the sensor noise.
SENSING = ("true", "sensors", "noisy_sensors")


def r3rt_tail(reference, q0, plant_model=None, controller_model=None, gains=1.0, sensing: str = "true",
              integrator: str = "euler", controller_period: float | None = None, noise_seed: int = 1):
    """R3RT tail source: plant model (default Table 6.1) under R3rtController (control.yaml), the inner
    loop every 2 ms.

    ``sensing``: one of SENSING (sensors.yaml; noise from ``noise_seed``, the tail_plant's ``seed``);
    ``integrator``: :class:`R3rtTail`'s; ``controller_period``: the period the controller's parameters
    state (None: control.yaml's 1 ms, as the studies ran; the graph's inner_loop states its 2 ms)."""
    if sensing not in SENSING:
        raise ValueError(f"r3rt_tail: sensing must be one of {SENSING}, got {sensing!r}")
    params = _scaled_gains(_control_parameters()[0], gains)
    period = params.control_period * 2
    if controller_period is not None:
        params = replace(params, control_period=float(controller_period))
    plant_model = plant_model or _r3rt_model()
    controller = R3rtController(controller_model or plant_model, params)
    sense = None if sensing == "true" else r3rt_sensing(
        _sensor_parameters()[0], np.random.default_rng(noise_seed) if sensing == "noisy_sensors" else None)
    return R3rtTail(plant_model, controller, reference, q0, control_period=period, sensing=sense,
                    integrator=integrator)


@lru_cache(maxsize=1)
def _sensor_parameters():
    return load_sensor_parameters()


def _scaled_gains(params, gains: float):
    """Inner-loop gains for ``gains`` times the natural frequency: K0 * gains^2, K1 * gains (Eq. 7.34/7.45)."""
    if gains == 1.0:
        return params
    return replace(params, K0=tuple(np.array(params.K0) * gains ** 2), K1=tuple(np.array(params.K1) * gains))


def usrt_tail(reference, q0, plant_mu: float | None = None, controller_mu: float | None = None, gains=1.0):
    """USRT tail source: plant model (default Table 6.2) under UsrtController (control.yaml).

    ``plant_mu``: the plant's belt-friction coefficient (Eq. 6.87; default the model's, 0);
    ``controller_mu``: the controller's estimate of it (friction feedforward, default control.yaml's);
    a difference of the two is a friction mismatch; ``gains`` scales the natural frequency."""
    model = _usrt_model()
    params = _scaled_gains(_control_parameters()[1], gains)
    if controller_mu is not None:
        params = replace(params, friction_feedforward=controller_mu > 0, friction_coefficient=float(controller_mu))
    plant_model = model if plant_mu is None or plant_mu == model.mu_friction else replace(model, mu_friction=plant_mu)
    return UsrtTail(plant_model, UsrtController(model, params), reference, q0,
                    control_period=params.control_period * 2)


def run(plant: LeggedPlant, duration: float, outer=None, outer_period: float = 0.002,
        stop_roll: float = 60 * DEG, progress=None) -> Record:
    """Step ``plant`` for ``duration``; ``outer(t, state)`` runs every ``outer_period``.

    Stops early once |roll| or |pitch| exceeds ``stop_roll`` (the robot has tipped over).
    """
    rec = Record()
    n = round(duration / plant.dt)
    every = max(1, round(outer_period / plant.dt))
    state = plant.state()
    for k in range(n):
        if outer is not None and k % every == 0:
            outer(plant.t, state)
        plant.step()
        state = plant.state()
        rec.t.append(plant.t)
        rec.position.append(state.position)
        rec.rpy.append(state.rpy)
        rec.velocity.append(state.velocity)
        rec.contacts.append(state.contacts)
        simulated = hasattr(plant.tail, "q")
        rec.tail_q.append(plant.tail.q.copy() if simulated else np.zeros(0))
        rec.tail_qd.append(plant.tail.qd.copy() if simulated else np.zeros(0))
        rec.tail_u.append(np.array(plant.tail.u, dtype=float) if simulated else np.zeros(0))
        rec.tail_qdd.append(plant.tail.qdd.copy() if simulated else np.zeros(0))
        rec.wrench.append(plant.wrench_on_robot.copy())
        rec.tail_wrench.append(plant.tail_wrench.copy())
        rec.qpos.append(plant.data.qpos.copy())
        rec.kappa.append(getattr(outer, "kappa", 0.0))
        if progress is not None and k % 500 == 0:
            progress(k / n)
        if max(abs(state.rpy[0]), abs(state.rpy[1])) > stop_roll:
            break
    return rec


class _Stabilization:
    """Outer loop of section 7.2.2 feeding the R3RT reference (active) or holding q_0 (passive)."""

    def __init__(self, params: RollStabilizationParameters, active: bool, dt: float):
        self.behaviour = RollStabilizer(params, dt)
        self.active = active
        self.ref = self.behaviour.nominal()
        self.kappa = 0.0

    def __call__(self, t, state):
        if self.active:
            self.ref = self.behaviour.step(float(state.rpy[0]))
            self.kappa = self.behaviour.kappa

    def reference(self, t) -> Reference:
        return self.ref


#: The lockstep graph's tail path (sensor noise off) as :func:`quadruped_stabilization` options.
GRAPH_TAIL = {"sensing": "sensors", "integrator": "rk4", "controller_period": 0.002}


class DelayedWrench:
    """A tail source whose wrench reaches the robot one plant step late (a perturbation of the study;
    the first step gets its own).  The lockstep graph has no such delay: there, as in process, the
    wrench of tail step k drives body step k (doc/legged.md, "Why the two part")."""

    def __init__(self, tail):
        self.tail, self.reference, self._last = tail, tail.reference, None

    def step(self, t: float, dt: float):
        w = self.tail.step(t, dt)
        out = self._last if self._last is not None else w
        self._last = (w[0].copy(), w[1].copy())
        return out


def quadruped_stabilization(M_delta: float, active: bool, duration: float = 3.5, t_disturb: float = 1.5,
                            tail_mass_scale: float = 1.0, gains: float = 1.0, progress=None,
                            lateral_velocity: float = 0.0, wrench_delay: bool = False, sensing: str = "true",
                            integrator: str = "euler", controller_period: float | None = None,
                            noise_seed: int = 1) -> Record:
    """Section 8.3: roll moment M_delta [N m] for 0.2 s during the trot, tail passive or stabilizing.

    ``tail_mass_scale`` scales the plant tail's masses (the controller keeps Table 6.1: a model
    mismatch), ``gains`` scales the inner-loop natural frequency (robustness map);
    ``lateral_velocity`` [m/s] is added to the settled robot's (a perturbation), ``wrench_delay``
    applies the tail's wrench one plant step late (:class:`DelayedWrench`): the sensitivity study
    (:mod:`legged_sim.sensitivity`).  ``sensing``, ``integrator``, ``controller_period``, ``noise_seed``:
    the tail's (:func:`r3rt_tail`); "sensors", "rk4" and 0.002 s are the lockstep graph's tail_plant,
    state_estimator and inner_loop (:data:`GRAPH_TAIL`; seed 1 is the tail_plant's).
    """
    params = RollStabilizationParameters()
    q0 = np.array(params.q_0)
    lm = quadruped(tuple(q0), tail_mass_scale)
    outer = _Stabilization(params, active, 0.002)
    tail = r3rt_tail(outer.reference, q0, plant_model=_scaled_r3rt(tail_mass_scale),
                     controller_model=_r3rt_model(), gains=gains, sensing=sensing, integrator=integrator,
                     controller_period=controller_period, noise_seed=noise_seed)
    plant = LeggedPlant(lm, gait("trot", "quadruped"), DelayedWrench(tail) if wrench_delay else tail,
                        RollDisturbance(M_delta, t_disturb))
    plant.data.qvel[1] += lateral_velocity
    return run(plant, duration, outer, progress=progress)


def quadruped_maneuver(beta_dd_pk: float, duration: float = 3.2, progress=None, wrench=None) -> Record:
    """Section 8.2: trot, hop at 2 s, one constant-power bend (phi = 90 deg) from take-off.

    ``wrench``: a recorded tail wrench (hardware in the loop) in place of the simulated tail."""
    q0 = np.array([90 * DEG, 0.0, 0.0])
    lm = quadruped(tuple(q0))
    reference = (r3rt_maneuver(maneuver(beta_dd_pk, quadruped_hop().takeoff, QUAD_SPANS)) if beta_dd_pk > 0
                 else hold(q0))
    plant = LeggedPlant(lm, gait("trot_hop", "quadruped"), r3rt_tail(reference, q0) if wrench is None else wrench)
    return run(plant, duration, progress=progress)


def biped_stabilizer():
    """The biped behaviour on the BIPED_GAIT clock and the USRT joint angles of its start reference
    (segment 1 bent by 90 deg, equal joints: least squares through the reduced state matrix)."""
    g = BIPED_GAIT
    stabilizer = BipedStabilizer(_usrt_model(), g["t0"], g["period"])
    q0 = np.linalg.lstsq(usrt.reduced_state_matrix(), stabilizer.reference(0.0).position, rcond=None)[0]
    return stabilizer, q0


def biped_stabilization(with_tail: bool, duration: float = 2.5, progress=None, wrench=None,
                        plant_mu: float | None = None, controller_mu: float | None = None,
                        gains: float = 1.0) -> Record:
    """Section 8.5: lift gait; the USRT rolls its 90 deg bent segment 1 (Eqs. 7.28-7.33) or holds it.

    ``wrench``: a recorded tail wrench (hardware in the loop) in place of the simulated tail;
    ``plant_mu``, ``controller_mu``, ``gains``: friction mismatch and gain scale of :func:`usrt_tail`
    (robustness map)."""
    stabilizer, q0 = biped_stabilizer()
    start = stabilizer.reference(0.0)
    lm = biped(tuple(q0))
    reference = stabilizer.reference if with_tail else hold(start.position)
    tail = usrt_tail(reference, q0, plant_mu, controller_mu, gains) if wrench is None else wrench
    plant = LeggedPlant(lm, gait("lift", "biped"), tail)
    return run(plant, duration, progress=progress)


def biped_maneuver(eta_dd_pk: float, duration: float = 1.4, progress=None, wrench=None) -> Record:
    """Section 8.4: stand, hop, one constant-power yaw bend (psi = 0) of both segments from take-off.

    ``wrench``: a recorded tail wrench (hardware in the loop) in place of the simulated tail."""
    q0 = np.zeros(12)
    lm = biped(tuple(q0))
    reference = (usrt_maneuver(maneuver(eta_dd_pk, biped_hop().takeoff, BIPED_SPANS)) if eta_dd_pk > 0
                 else hold(np.zeros(4)))
    plant = LeggedPlant(lm, gait("hop", "biped"), usrt_tail(reference, q0) if wrench is None else wrench)
    return run(plant, duration, progress=progress)


__all__ = [
    "Record",
    "biped_maneuver",
    "biped_stabilization",
    "quadruped_maneuver",
    "quadruped_stabilization",
    "rolling_reference",
    "run",
]
